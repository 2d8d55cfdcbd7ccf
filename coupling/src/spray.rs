//! The spray phase of stage B (steps B2–B4): the drop parcels made by the splash rules
//! ([`crate::splash`], Eq. 4), moved by `waterfall-droplet` (Eqs. 11–13) in an air field, and
//! taken out when their fate is decided ([`Fate`]).
//!
//! Parcels whose Stokes relaxation time is below `spray.tracer_tau_fraction × run.dt` move as
//! tracers of the air (air velocity plus the settling velocity), the others are integrated by
//! the droplet crate with `spray.integrator` and `spray.drag`.

use nalgebra::Vector3;
use waterfall_droplet::{
    Air, AirField, Drag, DropletError, Liquid, Model, NewDrop, Spray as DropSet,
};

use waterfall_stable_fluids::StableFluids;

use crate::air_coupling::{AirCoupling, StarAir};
use crate::breakup::{DropSizes, Parcel as BreakUpParcel, split};
use crate::cloud::CloudAir;
use crate::curtain::HANDOVER_KIND;
use crate::error::CouplingError;
use crate::rng::SplitMix64;
use crate::scene::{DropDrag, Scene};
use crate::splash::{Parcel, ParcelRecipe};
use crate::subgrid::{Subgrid, well_mixed_drift};
use crate::two_way::ParcelState;

/// What made a spray parcel; each origin draws from its own random stream
/// ([`SplitMix64::for_event`]), so the numbers do not depend on the processing order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Origin {
    /// A stream particle striking the basin (the proposed method, Eq. 4 and the wall rule).
    BasinImpact,
    /// A particle's first classification as isolated (the previous method): the parcels
    /// leave with the particle's velocity, no cone.
    Isolation,
    /// A parcel of the broken-up curtain striking the basin (issue 11): Eq. (4) and the wall
    /// rule as for [`Origin::BasinImpact`], seeded by the parcel's own id.
    CurtainImpact,
}

impl Origin {
    /// The event kind mixed into the random stream of the event (1 and 2, as in every run
    /// since the first record; 3 for curtain impacts).
    pub fn rng_kind(self) -> u64 {
        match self {
            Origin::BasinImpact => 1,
            Origin::Isolation => 2,
            Origin::CurtainImpact => 3,
        }
    }
}

/// How a parcel leaves the spray (step B4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fate {
    /// Older than `spray.lifetime` inside the cloud grid: becomes cloud vapour.
    Vapour,
    /// Fell below the basin surface: back to the basin.
    Basin,
    /// Expired outside the grid, or left it with `spray.cull_outside_grid`.
    LeftGrid,
}

/// A parcel taken out of the spray, with its fate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Removed {
    /// Its fate.
    pub fate: Fate,
    /// Position (m).
    pub position: Vector3<f64>,
    /// Velocity (m/s).
    pub velocity: Vector3<f64>,
    /// Parcel mass (kg).
    pub mass: f64,
    /// Diameter of the real drops it stands for (m).
    pub diameter: f64,
    /// The parcel's own id: for a curtain parcel `particle id × parcels_per_particle + k`
    /// (unique over the run, the seed of its impact's random stream); 0 for spray.
    pub source: u64,
}

/// Per-drop data kept beside the droplet crate's arrays (same order).
#[derive(Debug, Clone, Copy, PartialEq)]
struct DropMeta {
    mass: f64,
    birth: f64,
    source: u64,
}

/// A drop moving as a tracer of the air (the `tracer_tau_fraction` shortcut).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tracer {
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    diameter: f64,
    settling: f64,
    meta: DropMeta,
    /// Seen sub-grid fluctuation of the air (m/s; [`crate::subgrid`]); `None` until first
    /// drawn.
    seen: Option<Vector3<f64>>,
}

/// The sub-grid eddies a step's parcels see, and the random stream of their fluctuations
/// (drawn in store order, so a run is the same with any thread count).
pub struct Turbulence<'a> {
    /// The eddies of the cloud grid's cells.
    pub eddies: &'a Subgrid,
    /// The step's random stream.
    pub rng: &'a mut SplitMix64,
}

/// A copy of the drops' state for output.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DropsView {
    /// Positions (m).
    pub positions: Vec<Vector3<f64>>,
    /// Velocities (m/s).
    pub velocities: Vec<Vector3<f64>>,
    /// Diameters (m).
    pub diameters: Vec<f64>,
    /// Parcel masses (kg).
    pub masses: Vec<f64>,
    /// Ages (s).
    pub ages: Vec<f64>,
}

/// The drops of stage B: integrated parcels, tracer parcels, and how new ones are made.
#[derive(Debug, Clone)]
pub struct SprayPhase {
    drops: DropSet<f64>,
    meta: Vec<DropMeta>,
    /// Seen sub-grid fluctuation of the air per integrated drop (m/s), same order; `None`
    /// until first drawn (then from the stationary distribution of its cell's eddies).
    seen: Vec<Option<Vector3<f64>>>,
    tracers: Vec<Tracer>,
    model: Model<f64>,
    recipe: ParcelRecipe,
    parcels: Vec<Parcel>,
    tracers_made: u64,
    tau_limit: f64,
    suspended_below: f64,
    lifetime: f64,
    basin_height: f64,
    cull_outside_grid: bool,
}

impl SprayPhase {
    /// The drop model of `scene` (drag law, background air of Eq. 16, water of
    /// `spray.surface_tension`, gravity along −z) and no drops: the splash spray.
    ///
    /// # Errors
    /// [`CouplingError::Droplet`] if the droplet crate refuses a parameter.
    pub fn new(scene: &Scene) -> Result<Self, CouplingError> {
        let p = &scene.spray;
        let law = match p.drag {
            DropDrag::Constant => Drag::constant(p.drag_coefficient)?,
            DropDrag::Stokes => Drag::Stokes,
            DropDrag::SchillerNaumann => Drag::SchillerNaumann,
            DropDrag::DeformedMorrison => Drag::spray_default(),
        };
        let mut spray = Self::with(scene, law, p.lifetime, p.tracer_tau_fraction * scene.run.dt)?;
        let c = &scene.cloud;
        if c.mist && c.mist_at_birth {
            spray.suspended_below = c.mist_cutoff_diameter;
        }
        Ok(spray)
    }

    /// The drop parcels of the broken-up curtain (issue 11): the deformed-drop Morrison law
    /// (`Drag::spray_default`: within 8 % of Gunn & Kinzer's terminal speeds up to 5.8 mm, where
    /// rigid-sphere laws over-predict by 15–39 %), no lifetime (curtain water does not turn into
    /// vapour), no tracer shortcut (millimetre drops do not follow the air), the scene's
    /// integrator and cull rule. Parcels enter by [`SprayPhase::handover_parcels`] and
    /// [`SprayPhase::spawn_parcel`].
    ///
    /// # Errors
    /// [`CouplingError::Droplet`] if the droplet crate refuses a parameter.
    pub fn curtain(scene: &Scene) -> Result<Self, CouplingError> {
        Self::with(scene, Drag::spray_default(), f64::INFINITY, 0.0)
    }

    fn with(
        scene: &Scene,
        law: Drag<f64>,
        lifetime: f64,
        tau_limit: f64,
    ) -> Result<Self, CouplingError> {
        let p = &scene.spray;
        let air = Air::new(scene.air_density(), Air::<f64>::STANDARD_VISCOSITY)?;
        let liquid = Liquid::new(Scene::WATER_DENSITY, p.surface_tension)?;
        let model = Model::new(law, air, liquid, Vector3::new(0.0, 0.0, -scene.air.gravity))?;
        let drops = DropSet::new(model.clone(), p.integrator.into());
        let recipe = ParcelRecipe {
            diameter_median: p.diameter_median,
            diameter_spread: p.diameter_spread,
            diameter_min: p.diameter_min,
            diameter_max: p.diameter_max,
            cone_half_angle: p.cone_half_angle.to_radians(),
            parcels: p.parcels_per_event,
        };
        Ok(Self {
            drops,
            meta: Vec::new(),
            seen: Vec::new(),
            tracers: Vec::new(),
            model,
            recipe,
            parcels: Vec::new(),
            tracers_made: 0,
            tau_limit,
            suspended_below: 0.0,
            lifetime,
            basin_height: scene.basin.surface_height,
            cull_outside_grid: p.cull_outside_grid,
        })
    }

    /// The parcels of one SPH particle handed over at the hand-over plane (`h`: crossing time,
    /// position, velocity, mass): `n` parcels by [`crate::breakup::split`] (diameters from the
    /// sheet thickness `thickness` (m) at the particle's speed in air of `air_density` (kg/m³),
    /// drops below `diameter_min` (m) redrawn; velocity dispersion `dispersion(|v|)` (m/s,
    /// [`Scene::handover_dispersion`])), drawn
    /// from the random stream of (`seed`, `h.id`, the hand-over kind). Each parcel is moved
    /// ballistically from the crossing time to `now` (s), the start of the stage-B step that
    /// takes it, so the curtain has no step-sized layers. Mass and momentum are the particle's
    /// to round-off. The parcel ids are `h.id × n + k`.
    #[allow(clippy::too_many_arguments)]
    pub fn handover_parcels(
        &self,
        seed: u64,
        h: &crate::event::ParticleEvent,
        n: u32,
        thickness: f64,
        air_density: f64,
        diameter_min: f64,
        dispersion: impl Fn(f64) -> f64,
        now: f64,
    ) -> Vec<(u64, BreakUpParcel)> {
        let speed = h.velocity.norm();
        let sizes = DropSizes::new(thickness, speed, air_density, diameter_min);
        let mut rng = SplitMix64::for_event(seed, h.id, HANDOVER_KIND);
        let late = now - h.time;
        let g = self.model.gravity();
        let n64 = u64::from(n.max(1));
        split(
            h.position,
            h.velocity,
            h.mass,
            n,
            &sizes,
            dispersion(speed),
            Scene::WATER_DENSITY,
            &mut rng,
        )
        .into_iter()
        .enumerate()
        .map(|(k, mut p)| {
            p.position += p.velocity * late + g * (0.5 * late * late);
            p.velocity += g * late;
            (h.id.wrapping_mul(n64).wrapping_add(k as u64), p)
        })
        .collect()
    }

    /// Adds a curtain parcel `p` with id `id` born at `now` (s), with no lifetime and its
    /// real-drop count as the droplet crate's weight. Nothing for a parcel without mass.
    ///
    /// # Errors
    /// [`DropletError`] if the droplet crate refuses it.
    pub fn spawn_parcel(
        &mut self,
        id: u64,
        p: &BreakUpParcel,
        now: f64,
    ) -> Result<(), DropletError> {
        if p.mass <= 0.0 {
            return Ok(());
        }
        self.drops.spawn_weighted(
            NewDrop {
                position: p.position,
                velocity: p.velocity,
                diameter: p.diameter,
                lifetime: f64::INFINITY,
            },
            p.weight,
        )?;
        self.meta.push(DropMeta {
            mass: p.mass,
            birth: now,
            source: id,
        });
        self.seen.push(None);
        Ok(())
    }

    /// Makes the parcels of `mass` (kg) of spray of the stream particle `id`, leaving `x` (m)
    /// at the speed of `v` (m/s) at time `now` (s), drawn from the random stream of
    /// (`seed`, `id`, `origin`). Nothing for `mass ≤ 0`.
    ///
    /// With `cloud.mist_at_birth` (and `cloud.mist`), parcels of drops of at most
    /// `cloud.mist_cutoff_diameter` are not tracked: they are appended to `suspended`, for the
    /// caller to put into the mist ([`crate::cloud::Cloud::expire`]). Such drops stay
    /// suspended in the turbulent air over the basin (the Rouse number `v_s / (κ u*)` of a
    /// 100 µm drop, v_s = 0.27 m/s, in a wall jet of friction velocity u* ≳ 1 m/s is ≲ 0.7;
    /// Rouse 1937), which a tracked drop in the grid's smooth interpolated air cannot do: with
    /// no sub-grid dispersion it is carried into the surface by the resolved downdraft. Their
    /// Stokes relaxation time (≤ 31 ms) is below a cell-crossing time of the air, the
    /// equilibrium-Eulerian limit (Ferry & Balachandar 2001, Int. J. Multiphase Flow 27:1199)
    /// in which the mist's transport (air velocity plus settling) is the drops' motion.
    ///
    /// # Errors
    /// [`DropletError`] if the droplet crate refuses a parcel.
    #[allow(clippy::too_many_arguments)]
    pub fn emit(
        &mut self,
        seed: u64,
        id: u64,
        origin: Origin,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
        mass: f64,
        now: f64,
        suspended: &mut Vec<Parcel>,
    ) -> Result<(), DropletError> {
        if mass <= 0.0 {
            return Ok(());
        }
        let mut rng = SplitMix64::for_event(seed, id, origin.rng_kind());
        let mut recipe = self.recipe;
        if origin == Origin::Isolation {
            recipe.cone_half_angle = 0.0;
        }
        let mut parcels = std::mem::take(&mut self.parcels);
        parcels.clear();
        recipe.make(x, v, mass, &mut rng, &mut parcels);
        if self.suspended_below > 0.0 {
            let d_c = self.suspended_below;
            suspended.extend(parcels.iter().filter(|p| p.diameter <= d_c));
            parcels.retain(|p| p.diameter > d_c);
        }
        let r = self.spawn(&parcels, now);
        self.parcels = parcels;
        r
    }

    fn spawn(&mut self, parcels: &[Parcel], now: f64) -> Result<(), DropletError> {
        let tau_limit = self.tau_limit;
        for p in parcels {
            let meta = DropMeta {
                mass: p.mass,
                birth: now,
                source: 0,
            };
            if tau_limit > 0.0 && self.model.stokes_relaxation_time(p.diameter) < tau_limit {
                let settling = self.model.terminal_velocity(p.diameter)?;
                self.tracers_made += 1;
                self.tracers.push(Tracer {
                    position: p.position,
                    velocity: p.velocity,
                    diameter: p.diameter,
                    settling,
                    meta,
                    seen: None,
                });
                continue;
            }
            self.drops.spawn(NewDrop {
                position: p.position,
                velocity: p.velocity,
                diameter: p.diameter,
                lifetime: f64::INFINITY,
            })?;
            self.meta.push(meta);
            self.seen.push(None);
        }
        Ok(())
    }

    /// B3: every parcel moves for `dt` (s) in `air`: integrated drops by Eqs. (11)–(13),
    /// tracers at the air velocity less their settling velocity.
    ///
    /// # Errors
    /// [`DropletError`] from the integrator.
    ///
    /// With `turbulence` ([`crate::subgrid`]), each parcel then responds to its seen sub-grid
    /// fluctuation of the air ([`SprayPhase::disperse`]).
    pub fn step<A: AirField<f64>>(
        &mut self,
        air: &A,
        dt: f64,
        mut turbulence: Option<Turbulence<'_>>,
    ) -> Result<(), DropletError> {
        self.drops.step(air, dt)?;
        if let Some(t) = turbulence.as_mut() {
            self.disperse(t, air, dt);
        }
        self.move_tracers(air, dt, turbulence);
        Ok(())
    }

    /// Tracers move at the air velocity (plus their seen fluctuation) less their settling.
    fn move_tracers<A: AirField<f64>>(
        &mut self,
        air: &A,
        dt: f64,
        mut turbulence: Option<Turbulence<'_>>,
    ) {
        for t in &mut self.tracers {
            let u = air.velocity(&t.position);
            let settle = Vector3::new(0.0, 0.0, t.settling);
            let seen = match turbulence.as_mut() {
                Some(turb) => advance_seen(turb, &t.position, t.seen, &settle, dt),
                None => Vector3::zeros(),
            };
            t.seen = Some(seen);
            t.velocity = u + seen - settle;
            t.position += t.velocity * dt;
        }
    }

    /// The linearised drag rate (1/s) of a drop of diameter `d` (m) at velocity `v` (m/s) in
    /// air moving at `u` (m/s) of density `rho` (kg/m³): the component of its drag
    /// acceleration along the slip per unit slip, or the Stokes rate at zero slip.
    fn drag_rate(&self, d: f64, v: &Vector3<f64>, u: &Vector3<f64>, rho: f64) -> f64 {
        let g = self.model.reduced_gravity(rho);
        let w = u - v;
        if w.norm_squared() > 1e-24 {
            ((self.model.acceleration(d, v, u, rho) - g).dot(&w) / w.norm_squared()).max(0.0)
        } else {
            1.0 / self.model.stokes_relaxation_time(d)
        }
    }

    /// Turbulent dispersion of the integrated drops over `dt` (s), after their mean step in
    /// `air`: each drop's seen fluctuation u′ advances by the Langevin model of its cell's
    /// eddies (`waterfall_droplet::dispersion`, crossing trajectories, Thomson's well-mixed
    /// drift) and the drop relaxes toward it at its linearised drag rate:
    /// `Δv = (1 − e^{−k dt}) u′`, `Δx = (dt − (1 − e^{−k dt})/k) u′`. Outside the grid u′ = 0.
    pub fn disperse<A: AirField<f64>>(&mut self, turb: &mut Turbulence<'_>, air: &A, dt: f64) {
        let n = self.drops.len();
        for i in 0..n {
            let x = self.drops.positions()[i];
            let v = self.drops.velocities()[i];
            let d = self.drops.diameters()[i];
            let u = air.velocity(&x);
            let rho = air.density(&x).unwrap_or(self.model.air().density());
            let seen = advance_seen(turb, &x, self.seen[i], &(u - v), dt);
            self.seen[i] = Some(seen);
            if seen == Vector3::zeros() {
                continue;
            }
            let rate = self.drag_rate(d, &v, &u, rho);
            let (dv, dx) = waterfall_droplet::drag_response(&seen, rate, dt);
            self.drops.velocities_mut()[i] += dv;
            self.drops.positions_mut()[i] += dx;
        }
    }

    /// B3 with `cloud.coupling = "two-way"` ([`crate::air_coupling`]): tracers move as in
    /// [`SprayPhase::step`] in the air of the last step; the integrated drops give their
    /// start-of-step states to `coupling`, are stepped by the scene's integrator in the
    /// predicted air `u*`, and their impulses go back to `fluid` exactly.
    ///
    /// # Errors
    /// [`DropletError`] from the integrator.
    pub fn step_two_way(
        &mut self,
        coupling: &mut AirCoupling,
        fluid: &mut StableFluids,
        dt: f64,
        mut turbulence: Option<Turbulence<'_>>,
    ) -> Result<(), DropletError> {
        {
            let air = CloudAir { fluid };
            coupling.states.clear();
            let (xs, vs, ds) = (
                self.drops.positions(),
                self.drops.velocities(),
                self.drops.diameters(),
            );
            for (i, (x, v)) in xs.iter().zip(vs).enumerate() {
                let (mass, rho) = match air.density(x) {
                    Some(rho) => (self.meta[i].mass, rho),
                    None => (0.0, self.model.air().density()),
                };
                let u = air.velocity(x);
                let g = self.model.reduced_gravity(rho);
                let rate = self.drag_rate(ds[i], v, &u, rho);
                coupling.states.push(ParcelState {
                    position: *x,
                    velocity: *v,
                    mass,
                    rate,
                    gravity: g,
                });
            }
        }
        {
            let air = CloudAir { fluid };
            let tracer_turb = turbulence.as_mut().map(|t| Turbulence {
                eddies: t.eddies,
                rng: &mut *t.rng,
            });
            self.move_tracers(&air, dt, tracer_turb);
        }
        coupling.predict(fluid, dt);
        let star = StarAir {
            exchange: coupling.exchange(),
            fluid,
        };
        self.drops.step(&star, dt)?;
        let moved = self.drops.velocities().to_vec();
        coupling.finish(fluid, &moved, dt);
        // The response to the seen eddies is exchanged with the unresolved eddies (zero on
        // average), not with the resolved air: returned to the grid, the heavy curtain's
        // fluctuating impulses (tonnes of water against ~2 kg of air per cell) fed the strain
        // that sets the eddies and the air diverged (to 2·10⁴ m/s in the default scene).
        if let Some(t) = turbulence.as_mut() {
            self.disperse(t, &CloudAir { fluid }, dt);
        }
        Ok(())
    }

    /// B4: takes out, at time `now` (s), the parcels whose fate is decided: below the basin
    /// surface → [`Fate::Basin`]; older than the lifetime → [`Fate::Vapour`] when `inside`
    /// the grid, else [`Fate::LeftGrid`]; outside the grid with the cull shortcut →
    /// [`Fate::LeftGrid`]. Integrated drops first (in store order), then tracers.
    pub fn remove_finished<F: Fn(&Vector3<f64>) -> bool>(
        &mut self,
        now: f64,
        inside: F,
    ) -> Vec<Removed> {
        let (zb, life, cull) = (self.basin_height, self.lifetime, self.cull_outside_grid);
        let fate_of = |x: &Vector3<f64>, m: &DropMeta| -> Option<Fate> {
            if x.z < zb {
                Some(Fate::Basin)
            } else if now - m.birth >= life - 1e-9 {
                Some(if inside(x) {
                    Fate::Vapour
                } else {
                    Fate::LeftGrid
                })
            } else if cull && !inside(x) {
                Some(Fate::LeftGrid)
            } else {
                None
            }
        };
        let mut fates: Vec<(usize, Fate)> = Vec::new();
        let mut applied: Vec<Removed> = Vec::new();
        let meta = &self.meta;
        let removed = self
            .drops
            .remove_where(|d| match fate_of(&d.position, &meta[d.index]) {
                Some(f) => {
                    fates.push((d.index, f));
                    true
                }
                None => false,
            });
        debug_assert_eq!(removed.len(), fates.len());
        let mut gone = vec![false; meta.len()];
        for (k, (i, f)) in fates.iter().enumerate() {
            gone[*i] = true;
            let r = &removed[k];
            applied.push(Removed {
                fate: *f,
                position: r.position,
                velocity: r.velocity,
                mass: meta[*i].mass,
                diameter: r.diameter,
                source: meta[*i].source,
            });
        }
        let mut kept_meta = Vec::with_capacity(meta.len() - fates.len());
        let mut kept_seen = Vec::with_capacity(meta.len() - fates.len());
        for (i, m) in meta.iter().enumerate() {
            if !gone[i] {
                kept_meta.push(*m);
                kept_seen.push(self.seen[i]);
            }
        }
        let mut kept = Vec::with_capacity(self.tracers.len());
        for t in &self.tracers {
            match fate_of(&t.position, &t.meta) {
                Some(fate) => applied.push(Removed {
                    fate,
                    position: t.position,
                    velocity: t.velocity,
                    mass: t.meta.mass,
                    diameter: t.diameter,
                    source: t.meta.source,
                }),
                None => kept.push(*t),
            }
        }
        self.meta = kept_meta;
        self.seen = kept_seen;
        self.tracers = kept;
        applied
    }

    /// Mass in the parcels (kg): integrated drops, then tracers.
    pub fn mass(&self) -> f64 {
        0.0 + self.meta.iter().map(|m| m.mass).sum::<f64>()
            + self.tracers.iter().map(|t| t.meta.mass).sum::<f64>()
    }

    /// Parcels alive.
    pub fn len(&self) -> usize {
        self.drops.len() + self.tracers.len()
    }

    /// Whether no parcel is alive.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Parcels made into tracers so far (the `tracer_tau_fraction` shortcut).
    pub fn tracers_made(&self) -> u64 {
        self.tracers_made
    }

    /// The parcels at time `now` (s): integrated drops first, then tracers.
    pub fn view(&self, now: f64) -> DropsView {
        let mut v = DropsView::default();
        for i in 0..self.drops.len() {
            v.positions.push(self.drops.positions()[i]);
            v.velocities.push(self.drops.velocities()[i]);
            v.diameters.push(self.drops.diameters()[i]);
            v.masses.push(self.meta[i].mass);
            v.ages.push(now - self.meta[i].birth);
        }
        for t in &self.tracers {
            v.positions.push(t.position);
            v.velocities.push(t.velocity);
            v.diameters.push(t.diameter);
            v.masses.push(t.meta.mass);
            v.ages.push(now - t.meta.birth);
        }
        v
    }
}

/// Advances a parcel's seen fluctuation `u` (m/s) at `x` (m), slipping at `slip` (m/s, air
/// minus parcel), over `dt` (s): three standard normal draws from the step's stream, the
/// Langevin update of its cell's eddies with Thomson's drift; for a parcel that has none yet
/// (`None`: just made), a draw from the stationary distribution (a drop born into turbulent
/// air sees its eddies at once); zero outside the grid.
fn advance_seen(
    turb: &mut Turbulence<'_>,
    x: &Vector3<f64>,
    u: Option<Vector3<f64>>,
    slip: &Vector3<f64>,
    dt: f64,
) -> Vector3<f64> {
    let Some((eddies, grad)) = turb.eddies.at(x) else {
        return Vector3::zeros();
    };
    if eddies.sigma.is_nan() || eddies.sigma <= 0.0 {
        return Vector3::zeros();
    }
    let xi = Vector3::new(turb.rng.normal(), turb.rng.normal(), turb.rng.normal());
    let Some(u) = u else {
        return xi * eddies.sigma;
    };
    let drift = well_mixed_drift(&u, eddies.sigma * eddies.sigma, &grad);
    eddies.advance(&u, slip, dt, &xi, &drift)
}

#[cfg(test)]
mod tests {
    use super::*;
    use waterfall_droplet::dispersion::mean_square_displacement;
    use waterfall_stable_fluids::{FluidConfig, GridSpec};

    /// Drops of 50 µm (Stokes relaxation time 7.6 ms) released at one point in air sheared
    /// uniformly along x (u = γ (z − 4 m), at rest at the release height) spread across the shear (y) as the closed form of
    /// `waterfall_droplet::dispersion` says for the eddies of that shear: the coupling's
    /// sub-grid energy, Langevin step and drag response together. Without turbulence they do
    /// not spread at all.
    #[test]
    fn drops_in_a_uniform_shear_spread_as_the_langevin_closed_form() {
        let (n, h, gamma) = (16usize, 0.5, 2.0);
        let grid = GridSpec::new([n, n, n], h, Vector3::zeros()).unwrap();
        let mut fluid = StableFluids::new(FluidConfig::new(grid.clone())).unwrap();
        fluid.edit_velocity(|[u, _, _]| {
            for k in 0..n {
                for j in 0..n {
                    for i in 0..=n {
                        u[i + (n + 1) * (j + n * k)] = gamma * ((k as f64 + 0.5) * h - 4.0);
                    }
                }
            }
        });
        let mut eddies = Subgrid::new(&grid);
        eddies.update(fluid.velocity());
        let centre = Vector3::new(4.0, 4.0, 4.0);
        let (e, _) = eddies.at(&centre).unwrap();
        let scene = Scene::default_scene();
        let (dt, steps, count) = (0.02, 50, 4000);
        let run = |turbulent: bool| -> f64 {
            let mut spray = SprayPhase::new(&scene).unwrap();
            spray.suspended_below = 0.0;
            let parcels: Vec<Parcel> = (0..count)
                .map(|_| Parcel {
                    position: centre,
                    velocity: Vector3::zeros(),
                    diameter: 5e-5,
                    mass: 1e-9,
                })
                .collect();
            spray.spawn(&parcels, 0.0).unwrap();
            let mut rng = SplitMix64::new(7);
            for _ in 0..steps {
                let turb = if turbulent {
                    Some(Turbulence {
                        eddies: &eddies,
                        rng: &mut rng,
                    })
                } else {
                    None
                };
                spray.step(&CloudAir { fluid: &fluid }, dt, turb).unwrap();
            }
            let ys: Vec<f64> = spray.drops.positions().iter().map(|x| x.y).collect();
            let mean = ys.iter().sum::<f64>() / ys.len() as f64;
            ys.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / ys.len() as f64
        };
        let tau = spray_tau(&scene, 5e-5);
        let t = dt * steps as f64;
        // The settling speed (0.07 m/s) shortens the seen time scale across it (Csanady).
        let (_, t_perp) = e.seen_time_scales(0.07);
        let expected = mean_square_displacement(e.sigma, t_perp, tau, t);
        let measured = run(true);
        // Sampling error of a variance over 4000 drops: √(2/4000) = 2.2 %; 4σ plus 3 % for dt.
        assert!(
            (measured / expected - 1.0).abs() < 0.12,
            "<Y²> {measured} m² against {expected} m² (σ {} m/s, T⊥ {t_perp} s)",
            e.sigma
        );
        assert!(expected > 1e-3, "the test spreads by {expected} m² only");
        assert!(run(false) < 1e-20);
    }

    fn spray_tau(scene: &Scene, d: f64) -> f64 {
        SprayPhase::new(scene)
            .unwrap()
            .model
            .stokes_relaxation_time(d)
    }
}
