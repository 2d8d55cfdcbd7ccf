//! The broken-up curtain below the hand-over: the drop parcels made from handed-over SPH
//! particles ([`crate::breakup::split`]), falling under Eqs. (11)–(13) of the paper with the
//! deformed-drop drag law (Morrison 2013 with the flattening correction, the `droplet` crate's
//! [`Drag::deformed`]; rigid-sphere laws over-predict the terminal speed of drops above 4 mm by
//! 15–39 %), until they strike the basin surface.
//!
//! This is the curtain in **still air** with its own mass ledger, used to validate the stream
//! (break-up, spread, the water in every height band) without the spray cloud; stage B moves
//! the same parcels in the cloud's air.
//!
//! What strikes the basin is booked by class, by mass: SPH particles of any class that reach
//! the basin and parcels of drops at least [`WATER_MASS_DIAMETER`] across are **main stream**
//! (coherent water and water masses, the paper's trigger of Eq. 4); smaller drops are
//! **free-surface / isolated spray**.

use nalgebra::Vector3;
use waterfall_droplet::{Air, Drag, Integrator, Liquid, Model, NewDrop, Spray, StillAir};

use crate::breakup::{DropSizes, split};
use crate::error::CouplingError;
use crate::event::ParticleEvent;
use crate::rng::SplitMix64;
use crate::scene::Scene;

/// Diameter (m) from which a drop counts as a water mass (main stream) at the basin: 2 mm
/// drops fall at 6.5 m/s (Gunn & Kinzer 1949) and have a Stokes relaxation time of ~0.7 s, so
/// they cross the fall as part of the curtain, not of the air's spray.
pub const WATER_MASS_DIAMETER: f64 = 0.002;

/// Kind of the random stream of a hand-over ([`SplitMix64::for_event`]).
pub(crate) const HANDOVER_KIND: u64 = 0x4841_4e44; // "HAND"

/// Mass that struck the basin, by class (kg).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Impacts {
    /// Main stream: water masses (parcels of drops ≥ [`WATER_MASS_DIAMETER`]).
    pub main: f64,
    /// Free-surface / isolated spray: smaller drops.
    pub spray: f64,
}

/// The drop parcels of the curtain in still air.
#[derive(Debug, Clone)]
pub struct Curtain {
    spray: Spray<f64>,
    masses: Vec<f64>,
    weights: Vec<f64>,
    seed: u64,
    parcels: u32,
    scene: Scene,
    air_density: f64,
    diameter_min: f64,
    basin_z: f64,
    received: f64,
    impacts: Impacts,
    time: f64,
}

impl Curtain {
    /// An empty curtain for `scene` (still air of the scene's density, the deformed-drop
    /// Morrison drag, the basin surface as the floor).
    ///
    /// # Errors
    /// [`CouplingError::Droplet`] if the droplet crate refuses the air or the water.
    pub fn new(scene: &Scene) -> Result<Self, CouplingError> {
        let d = CouplingError::Droplet;
        let air = Air::new(scene.air_density(), Air::<f64>::STANDARD_VISCOSITY).map_err(d)?;
        let liquid =
            Liquid::new(Scene::WATER_DENSITY, crate::breakup::SURFACE_TENSION).map_err(d)?;
        let model = Model::new(
            Drag::spray_default(),
            air,
            liquid,
            Vector3::new(0.0, 0.0, -scene.air.gravity),
        )
        .map_err(d)?;
        Ok(Self {
            spray: Spray::new(model, Integrator::ExponentialMidpoint),
            masses: Vec::new(),
            weights: Vec::new(),
            seed: scene.seed,
            parcels: scene.stream.parcels_per_particle,
            scene: scene.clone(),
            air_density: scene.air_density(),
            diameter_min: scene.spray.diameter_min,
            basin_z: scene.basin.surface_height,
            received: 0.0,
            impacts: Impacts::default(),
            time: 0.0,
        })
    }

    /// Turns hand-overs into parcels at the curtain's current time: each particle is split by
    /// [`split`] (sizes from the local sheet thickness `thickness` (m) at its speed, velocity
    /// dispersion u' = Tu |v|) and moved ballistically from its crossing time to now.
    ///
    /// # Errors
    /// [`CouplingError::Droplet`] if a parcel is refused.
    pub fn add(
        &mut self,
        handovers: &[ParticleEvent],
        thickness: f64,
    ) -> Result<(), CouplingError> {
        for h in handovers {
            let speed = h.velocity.norm();
            let sizes = DropSizes::new(thickness, speed, self.air_density, self.diameter_min);
            let mut rng = SplitMix64::for_event(self.seed, h.id, HANDOVER_KIND);
            // Ballistic from the crossing to the curtain's clock (either way, within one step).
            let late = self.time - h.time;
            let g = self.spray.model().gravity();
            for p in split(
                h.position,
                h.velocity,
                h.mass,
                self.parcels,
                &sizes,
                self.scene.handover_dispersion(speed),
                Scene::WATER_DENSITY,
                &mut rng,
            ) {
                self.spray
                    .spawn(NewDrop {
                        position: p.position + p.velocity * late + g * (0.5 * late * late),
                        velocity: p.velocity + g * late,
                        diameter: p.diameter,
                        lifetime: f64::INFINITY,
                    })
                    .map_err(CouplingError::Droplet)?;
                self.masses.push(p.mass);
                self.weights.push(p.weight);
            }
            self.received += h.mass;
        }
        Ok(())
    }

    /// Advances the parcels by `dt` (s) in still air; parcels below the basin surface are
    /// removed and booked by class.
    ///
    /// # Errors
    /// [`CouplingError::Droplet`] if the droplet crate refuses the step.
    pub fn step(&mut self, dt: f64) -> Result<(), CouplingError> {
        self.spray
            .step(&StillAir, dt)
            .map_err(CouplingError::Droplet)?;
        self.time += dt;
        let z = self.basin_z;
        let mut gone = Vec::new();
        let removed = self.spray.remove_where(|v| {
            let out = v.position.z < z;
            if out {
                gone.push(v.index);
            }
            out
        });
        if !removed.is_empty() {
            let mut keep = vec![true; self.masses.len()];
            for (i, r) in gone.iter().zip(&removed) {
                keep[*i] = false;
                if r.diameter >= WATER_MASS_DIAMETER {
                    self.impacts.main += self.masses[*i];
                } else {
                    self.impacts.spray += self.masses[*i];
                }
            }
            let mut k = 0;
            self.masses.retain(|_| {
                k += 1;
                keep[k - 1]
            });
            let mut k = 0;
            self.weights.retain(|_| {
                k += 1;
                keep[k - 1]
            });
        }
        Ok(())
    }

    /// Curtain time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sets the curtain clock (s), e.g. to stage A's time before the first parcels arrive.
    pub fn set_time(&mut self, t: f64) {
        self.time = t;
    }

    /// The parcels (positions m, velocities m/s, diameters m).
    pub fn spray(&self) -> &Spray<f64> {
        &self.spray
    }

    /// Water mass of each parcel (kg), in the order of [`Curtain::spray`].
    pub fn masses(&self) -> &[f64] {
        &self.masses
    }

    /// Real drops each parcel stands for, in the order of [`Curtain::spray`].
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Mass received from hand-overs since the start (kg).
    pub fn received(&self) -> f64 {
        self.received
    }

    /// Mass that struck the basin, by class (kg).
    pub fn impacts(&self) -> Impacts {
        self.impacts
    }

    /// Mass balance (kg): received − (in the air + struck the basin).
    pub fn residual(&self) -> f64 {
        let air: f64 = self.masses.iter().sum();
        self.received - (air + self.impacts.main + self.impacts.spray)
    }
}

/// The largest vertical gap (m) in the water column between `bottom` and `top` (m): the longest
/// stretch of height holding no point of `heights` (heights outside the range are ignored).
pub fn largest_gap(heights: impl IntoIterator<Item = f64>, bottom: f64, top: f64) -> f64 {
    let mut z: Vec<f64> = heights
        .into_iter()
        .filter(|h| *h >= bottom && *h <= top)
        .collect();
    z.sort_by(f64::total_cmp);
    let mut gap = 0.0f64;
    let mut last = bottom;
    for h in z {
        gap = gap.max(h - last);
        last = h;
    }
    gap.max(top - last)
}

/// Whether every band `[bottom + k w, bottom + (k+1) w)` of width `w` (m) up to `top` holds at
/// least one of `heights`; returns the lowest empty band's lower edge if not.
pub fn first_empty_band(
    heights: impl IntoIterator<Item = f64>,
    bottom: f64,
    top: f64,
    w: f64,
) -> Option<f64> {
    let n = ((top - bottom) / w).floor() as usize;
    let mut filled = vec![false; n];
    for h in heights {
        let k = ((h - bottom) / w).floor();
        if k >= 0.0 && (k as usize) < n {
            filled[k as usize] = true;
        }
    }
    filled
        .iter()
        .position(|f| !f)
        .map(|k| bottom + k as f64 * w)
}

/// The curtain's extent in one band of height (the measures of `summary.toml`'s
/// `curtain_width_*` and docs/stream.md §10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandExtent {
    /// Lower edge of the band (m).
    pub bottom: f64,
    /// Parcels in the band.
    pub parcels: usize,
    /// Their mass (kg).
    pub mass: f64,
    /// Width across the fall (m): the 1st to the 99th percentile of x, weighted by mass.
    pub across: f64,
    /// Depth away from the cliff (m): the 1st to the 99th percentile of y, weighted by mass.
    pub depth: f64,
}

/// The mass-weighted `q`-quantile (q in [0, 1]) of `v` (value, weight) pairs, sorted here;
/// linear between the midpoints of the cumulative weights. `None` if the weights sum to 0.
pub fn weighted_quantile(v: &mut [(f64, f64)], q: f64) -> Option<f64> {
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = v.iter().map(|p| p.1).sum();
    if total.is_nan() || total <= 0.0 {
        return None;
    }
    let mut acc = 0.0;
    let mut prev: Option<(f64, f64)> = None;
    for &(x, w) in v.iter() {
        let mid = (acc + 0.5 * w) / total;
        acc += w;
        if mid >= q {
            return Some(match prev {
                Some((px, pm)) if mid > pm => px + (x - px) * (q - pm) / (mid - pm),
                _ => x,
            });
        }
        prev = Some((x, mid));
    }
    prev.map(|p| p.0)
}

/// The extent of the water at `positions` (m) of `masses` (kg) in bands of `band` (m) from
/// `bottom` up to `top` (m); bands with fewer than `min_parcels` parcels are left out.
pub fn band_extents(
    positions: &[Vector3<f64>],
    masses: &[f64],
    bottom: f64,
    top: f64,
    band: f64,
    min_parcels: usize,
) -> Vec<BandExtent> {
    let n = ((top - bottom) / band).ceil().max(0.0) as usize;
    let mut xs: Vec<Vec<(f64, f64)>> = vec![Vec::new(); n];
    let mut ys: Vec<Vec<(f64, f64)>> = vec![Vec::new(); n];
    for (p, &m) in positions.iter().zip(masses) {
        let k = ((p.z - bottom) / band).floor();
        if k >= 0.0 && (k as usize) < n && m > 0.0 {
            xs[k as usize].push((p.x, m));
            ys[k as usize].push((p.y, m));
        }
    }
    let mut out = Vec::new();
    for k in 0..n {
        if xs[k].len() < min_parcels.max(1) {
            continue;
        }
        let mass = xs[k].iter().map(|p| p.1).sum();
        let spread = |v: &mut Vec<(f64, f64)>| {
            let lo = weighted_quantile(v, 0.01).unwrap_or(0.0);
            let hi = weighted_quantile(v, 0.99).unwrap_or(0.0);
            hi - lo
        };
        out.push(BandExtent {
            bottom: bottom + k as f64 * band,
            parcels: xs[k].len(),
            mass,
            across: spread(&mut xs[k]),
            depth: spread(&mut ys[k]),
        });
    }
    out
}

/// The turbulent half-spread ξ (m) of a free-falling jet at a fall `fall` (m) below its
/// issuance (Ervine, Falvey & Withers 1997, J. Hydraul. Res.; SECONDARY, as given in
/// `coupling/data/nappe_spread_and_issuance_turbulence.csv`):
///
/// `ξ = 1.14 Tu V_i²/g [√(1 + 2 g L / V_i²) − 1] = 1.14 Tu V_i t(L)`,
///
/// with `tu` the issuance turbulence intensity (dimensionless), `v_i` the issuance speed (m/s),
/// `g` (m/s²) and t(L) the drag-free time of the fall: each face moves out at the constant
/// lateral speed 1.14 u′ of the lip's turbulence. For a jet leaving at a speed that changes
/// little over L this is a cone, δ/L → 1.14 Tu (Ervine & Falvey 1987 are quoted with
/// 0.38 Tu); a nappe leaving a
/// lip at 1–2 m/s and falling 100 m accelerates twenty-fold, so its spread **per metre of fall**
/// falls with the fall (1.6 % at 5 m, 0.4 % at 92 m for the default scene at Tu = 0.05).
pub fn efw_half_spread(tu: f64, v_i: f64, g: f64, fall: f64) -> f64 {
    1.14 * tu * v_i * v_i / g * ((1.0 + 2.0 * g * fall / (v_i * v_i)).sqrt() - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_extents_measure_a_uniform_sheet_and_skip_thin_bands() {
        // 1,000 parcels evenly across x in [−3, 3], y in [0, 1], z in [0, 10): one band; the
        // 1–99 % width of a uniform spread is 0.98 of it.
        let mut pos = Vec::new();
        for i in 0..1000 {
            let f = (i as f64 + 0.5) / 1000.0;
            pos.push(Vector3::new(
                -3.0 + 6.0 * f,
                f,
                10.0 * ((i * 7) % 1000) as f64 / 1000.0,
            ));
        }
        pos.push(Vector3::new(50.0, 0.0, 15.0)); // alone in the second band
        let m = vec![2.0; pos.len()];
        let b = band_extents(&pos, &m, 0.0, 20.0, 10.0, 20);
        assert_eq!(b.len(), 1);
        assert_eq!(b[0].parcels, 1000);
        assert!((b[0].mass - 2000.0).abs() < 1e-9);
        assert!((b[0].across - 0.98 * 6.0).abs() < 0.01, "{}", b[0].across);
        assert!((b[0].depth - 0.98).abs() < 0.01, "{}", b[0].depth);
        // Weighted: one heavy point sets the quantile.
        let mut v = vec![(0.0, 1.0), (1.0, 98.0), (2.0, 1.0)];
        assert_eq!(weighted_quantile(&mut v, 0.5), Some(1.0));
        assert_eq!(weighted_quantile(&mut [(1.0, 0.0)], 0.5), None);
    }
    use crate::scene::LipModel;
    use crate::stage_a::StageA;

    /// The default scene with the hydraulic lip and the hand-over, one particle through the
    /// sheet, shortened to a `fall` m drop lasting `duration` s.
    pub(crate) fn handover_scene(fall: f64, duration: f64) -> Scene {
        let mut s = Scene::default_scene();
        s.stream.lip = LipModel::Hydraulic;
        s.stream.handover = true;
        s.stream.particle_spacing = 0.0913;
        s.stream.sound_speed_scale = 2.0;
        s.stream.fall_height = fall;
        s.stream.duration = duration;
        s.validate().unwrap();
        s
    }

    /// Stage A with the curtain: every 1 m band between the lip and the basin holds water at
    /// every 0.2 s frame after the water first reaches the basin; the mass balances to
    /// round-off with the hand-over line. Returns the largest gap per frame.
    #[allow(clippy::type_complexity)]
    fn run(scene: &Scene, curtain_dt: f64) -> (Vec<f64>, f64, Impacts, Vec<(f64, f64, usize)>) {
        let mut a = StageA::new(scene).unwrap();
        let mut c = Curtain::new(scene).unwrap();
        let ho = scene.hand_over().unwrap();
        let (zb, zl) = (scene.basin.surface_height, scene.lip_center()[2]);
        let mut pending: Vec<ParticleEvent> = Vec::new();
        let mut next_frame = 0.2;
        let mut gaps = Vec::new();
        let mut worst_residual = 0.0f64;
        while !a.done() {
            a.step().unwrap();
            pending.extend_from_slice(a.handovers());
            while c.time() + curtain_dt <= a.time() {
                c.add(&pending, ho.thickness).unwrap();
                pending.clear();
                c.step(curtain_dt).unwrap();
            }
            // The ledger: emitted = SPH + basin + left domain + handed over (stage A) and
            // handed over = waiting + received = waiting + in the air + struck (curtain).
            let pend: f64 = pending.iter().map(|p| p.mass).sum();
            let emitted = a.totals().emitted.max(1.0);
            for r in [
                a.residual(),
                c.residual(),
                a.handed_over() - pend - c.received(),
            ] {
                worst_residual = worst_residual.max(r.abs() / emitted);
            }
            if a.time() >= next_frame {
                next_frame += 0.2;
                let reached = c.impacts().main + c.impacts().spray > 0.0;
                if reached {
                    let z = a
                        .solver()
                        .positions()
                        .iter()
                        .map(|p| p.z)
                        .chain(c.spray().positions().iter().map(|p| p.z));
                    let zs: Vec<f64> = z.collect();
                    assert_eq!(
                        first_empty_band(zs.iter().copied(), zb, zl, 1.0),
                        None,
                        "t = {} s: an empty 1 m band",
                        a.time()
                    );
                    gaps.push(largest_gap(zs, zb, zl));
                }
            }
        }
        let spread = spread_per_side(scene, &a, &c);
        (gaps, worst_residual, c.impacts(), spread)
    }

    /// Outer lateral spread per side (m per m of fall) in 10 bins of fall below the lip: the
    /// 99th percentile of |x| minus the outermost lip particle's |x| = (b − Δx)/2, over the
    /// fall at the bin's middle.
    fn spread_per_side(scene: &Scene, a: &StageA, c: &Curtain) -> Vec<(f64, f64, usize)> {
        let zl = scene.lip_center()[2];
        let h = scene.stream.fall_height;
        let nb = 10;
        let mut bins: Vec<Vec<f64>> = vec![Vec::new(); nb];
        for p in a.solver().positions().iter().chain(c.spray().positions()) {
            let f = zl - p.z;
            let k = (f / h * nb as f64).floor();
            if k >= 0.0 && (k as usize) < nb {
                bins[k as usize].push(p.x.abs());
            }
        }
        bins.iter_mut()
            .enumerate()
            .map(|(k, b)| {
                let fall = (k as f64 + 0.5) * h / nb as f64;
                if b.is_empty() {
                    return (fall, f64::NAN, 0);
                }
                b.sort_by(f64::total_cmp);
                let e = b[((b.len() - 1) as f64 * 0.99) as usize];
                let edge0 = 0.5 * (scene.stream.lip_width - scene.spacing());
                (fall, (e - edge0) / fall, b.len())
            })
            .collect()
    }

    #[test]
    fn shortened_curtain_fills_every_band_and_balances() {
        let s = handover_scene(12.0, 3.0);
        let (gaps, residual, impacts, _) = run(&s, 0.01);
        assert!(gaps.len() >= 4, "{gaps:?}");
        let worst = gaps.iter().copied().fold(0.0, f64::max);
        assert!(worst < 1.0, "{gaps:?}");
        assert!(residual < 1e-12, "{residual}");
        eprintln!("largest gap per frame (m): {gaps:?}; impacts {impacts:?}");
        assert!(impacts.main > 0.0);
    }

    /// Issue 11 item 3: the curtain spreads at the rate measured for falling jets. Shortened
    /// default (12 m fall, 3 s): the outer spread per side (99th percentile of |x| beyond the
    /// lip's outermost particle), over the tenths of the fall from three hand-over falls down,
    /// is on average within a factor 2 of Ervine, Falvey & Withers' ξ(L)/L at the scene's Tu
    /// (0.05) and brink speed. Before issue 11 the SPH sheet did not spread at all (0.0 at
    /// every fall: the test fails).
    #[test]
    fn curtain_spreads_like_falling_jets() {
        let s = handover_scene(12.0, 3.0);
        let (_, _, _, spread) = run(&s, 0.01);
        let b = s.brink().unwrap();
        let tu = s.stream.turbulence_intensity;
        let ho = s.hand_over().unwrap();
        let mut checked = Vec::new();
        for (fall, sp, n) in spread {
            // Below the hand-over, where the water is drop parcels: the SPH sheet above it
            // spreads only as much as its emitter's turbulence lets it, and the parcels catch
            // up within about twice the hand-over fall (docs/stream.md).
            if n < 50 || fall < 3.0 * ho.fall {
                continue;
            }
            let efw = efw_half_spread(tu, b.speed, s.air.gravity, fall) / fall;
            let ratio = sp / efw;
            checked.push((fall, sp, efw, ratio));
        }
        eprintln!(
            "hand-over at {:.2} m; (fall m, spread/side, EFW97 xi/L, ratio): {checked:.4?}",
            ho.fall
        );
        assert!(checked.len() >= 5, "{checked:?}");
        // The frozen lip turbulence makes the sheet flap in eddies of its own thickness, so the
        // edge of a 3 s, 12 m curtain scatters bin to bin (0.28–1.27 of EFW at seed 1): the
        // mean over the bins is held to the factor 2, each bin to a factor 5.
        let mean = checked.iter().map(|c| c.3).sum::<f64>() / checked.len() as f64;
        assert!(
            (0.5..=2.0).contains(&mean),
            "mean ratio {mean:.2}: {checked:.4?}"
        );
        for &(fall, sp, efw, ratio) in &checked {
            assert!(
                (0.2..=5.0).contains(&ratio),
                "fall {fall:.2} m: spread per side {sp:.4}, EFW 1997 {efw:.4} (ratio {ratio:.2})"
            );
        }
    }

    #[test]
    fn efw_half_spread_is_the_lip_turbulence_times_the_fall_time() {
        // ξ = 1.14 Tu V_i t with t the drag-free fall time: (√(V² + 2gL) − V)/g.
        let (tu, v, g, l): (f64, f64, f64, f64) = (0.05, 1.5647, 9.81, 92.15);
        let t = ((v * v + 2.0 * g * l).sqrt() - v) / g;
        assert!((efw_half_spread(tu, v, g, l) - 1.14 * tu * v * t).abs() < 1e-12);
        // A fast jet barely accelerates: ξ/L → 1.14 Tu, a cone (three times the 0.38 Tu quoted
        // for Ervine & Falvey 1987: the two secondary sources differ there; docs/stream.md).
        let fast = efw_half_spread(tu, 1e4, g, 1.0);
        assert!((fast - 1.14 * tu).abs() < 1e-6, "{fast}");
    }

    #[test]
    fn gaps_and_bands() {
        let z = [0.5, 1.2, 3.9, 4.5];
        assert!((largest_gap(z, 0.0, 5.0) - 2.7).abs() < 1e-12);
        assert_eq!(first_empty_band(z, 0.0, 5.0, 1.0), Some(2.0));
        assert_eq!(first_empty_band([0.5, 1.5, 2.5], 0.0, 3.0, 1.0), None);
        assert_eq!(largest_gap([], 0.0, 2.0), 2.0);
    }

    /// The edits of the default scene with the hand-over, shortened to 1.2 s of
    /// stage A: a 150 m fall, zero air drag, twice the flow. Each runs, hands water over and
    /// keeps its ledger to round-off.
    #[test]
    fn realistic_edits_run() {
        type Edit = (&'static str, fn(&mut Scene));
        let edits: [Edit; 3] = [
            ("150 m fall", |s| s.stream.fall_height = 150.0),
            ("zero air drag", |s| s.stream.air_drag_coefficient = 0.0),
            ("double flow", |s| s.stream.flow_rate = 2.0),
        ];
        for (name, edit) in edits {
            let mut s = handover_scene(97.0, 1.2);
            edit(&mut s);
            s.validate().unwrap();
            let mut a = StageA::new(&s).unwrap();
            while !a.done() {
                a.step().unwrap_or_else(|e| panic!("{name}: {e}"));
            }
            assert!(a.handed_over() > 0.0, "{name}");
            let emitted = a.totals().emitted;
            assert!(a.residual().abs() < 1e-12 * emitted, "{name}");
        }
    }

    /// The measurements of `docs/stream.md` (release build, a few seconds each):
    /// `cargo test -p waterfall-coupling --release --lib -- --ignored --nocapture curtain_measure`
    #[test]
    #[ignore]
    fn curtain_measurements() {
        let kegon = std::env::var_os("SKIP_KEGON").is_none();
        for (name, s) in [
            ("kegon k=1", handover_scene(97.0, 15.0)),
            ("kegon k=2", {
                let mut s = handover_scene(97.0, 6.0);
                s.stream.particle_spacing = s.brink().unwrap().depth / 2.0;
                s
            }),
        ] {
            if !kegon {
                break;
            }
            s.validate().unwrap();
            let ho = s.hand_over().unwrap();
            let t0 = std::time::Instant::now();
            let (gaps, residual, impacts, spread) = run(&s, 0.01);
            let wall = t0.elapsed().as_secs_f64();
            let worst = gaps.iter().copied().fold(0.0, f64::max);
            println!(
                "{name}: dx = {:.5} m, hand-over {:?} after {:.3} m (L_b {:.3} m, thin {:.3} m), \
                 top speed {:.2} m/s, c = {} m/s; wall {wall:.1} s for {} s; frames with the \
                 basin reached {}, largest gap {worst:.3} m (per frame {gaps:.2?}); residual \
                 {residual:.2e}; basin main {:.1} kg, spray {:.1} kg",
                s.spacing(),
                ho.by,
                ho.fall,
                ho.breakup_length,
                ho.thin_fall,
                s.expected_top_speed(),
                s.sound_speed(),
                s.stream.duration,
                gaps.len(),
                impacts.main,
                impacts.spray
            );
            for (f, sp, n) in spread {
                println!("  fall {f:6.2} m: spread per side {:.4} ({n} points)", sp);
            }
        }
        for q in [0.024, 0.042, 0.06, 0.078, 0.096] {
            for k in [1.0, 2.0] {
                let mut s = handover_scene(2.0, 2.0);
                s.stream.lip_width = 0.5;
                s.stream.flow_rate = q * 0.5;
                s.stream.domain_margin = 0.5;
                let dx = s.brink().unwrap().depth / k;
                s.stream.particle_spacing = dx;
                // A lip width holding a whole number of particles (about 0.5 m).
                s.stream.lip_width = (0.5 / dx).round() * dx;
                s.stream.flow_rate = q * s.stream.lip_width;
                s.stream.max_dt = 0.001;
                if s.validate().is_err() {
                    println!("q = {q}, k = {k}: {}", s.validate().unwrap_err());
                    continue;
                }
                let b = s.brink().unwrap();
                let ho = s.hand_over().unwrap();
                let (_, residual, _, spread) = run(&s, 0.005);
                println!(
                    "lab q = {q} m2/s, k = {k}: y_b {:.4} m v_b {:.3} m/s, L_b {:.3} m, thin {:.3} m \
                     -> hand-over {:?} at {:.3} m; residual {residual:.1e}; spread per side at \
                     fall 0.5/1.0/1.5/1.9 m: {:.4} {:.4} {:.4} {:.4}",
                    b.depth,
                    b.speed,
                    ho.breakup_length,
                    ho.thin_fall,
                    ho.by,
                    ho.fall,
                    spread[2].1,
                    spread[4].1,
                    spread[7].1,
                    spread[9].1
                );
            }
        }
    }
}
