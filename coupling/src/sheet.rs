//! The scene's stream physics: the spacing the solver uses for a hydraulic lip, the hand-over
//! plane, the expected top speed of the SPH region and the Mach-margin check that
//! [`Scene::validate`] runs ([`crate::hydraulics`] for the formulas, [`crate::breakup`] for the
//! hand-over rule).

use crate::breakup::HandOver;
use crate::hydraulics::Brink;
use crate::scene::{LipModel, Scene, SceneError};

/// Largest expected Mach number |v|/c of the SPH stream for a hand-over scene: a margin of 2
/// (the density error grows as Mach², Monaghan 1994; at 0.5 it is 25 × the design η).
pub const MACH_MARGIN: f64 = 0.5;

/// The design relative density error η of the stream, as `SolverParams::water` sets it
/// (c = sound_speed_scale / √η).
pub const DENSITY_ERROR: f64 = 0.01;

impl Scene {
    /// The brink of the scene's lip (q, y_c, y_b, v_b).
    ///
    /// # Errors
    /// As [`Brink::new`].
    pub fn brink(&self) -> Result<Brink, SceneError> {
        Brink::new(
            self.stream.flow_rate,
            self.stream.lip_width,
            self.air.gravity,
        )
    }

    /// Thickness of the sheet the emitter releases (m): y_b for a hydraulic lip, else
    /// `stream.lip_thickness`.
    pub fn sheet_thickness(&self) -> f64 {
        match (self.stream.lip, self.brink()) {
            (LipModel::Hydraulic, Ok(b)) => b.depth,
            _ => self.stream.lip_thickness,
        }
    }

    /// The SPH spacing Δx the solver uses (m): `stream.particle_spacing`, or for a hydraulic
    /// lip y_b/k with k = ⌈y_b / particle_spacing⌉ (k particles through the brink sheet; a
    /// spacing within 10⁻⁶ above y_b/k counts as y_b/k).
    pub fn spacing(&self) -> f64 {
        let dx = self.stream.particle_spacing;
        match (self.stream.lip, self.brink()) {
            (LipModel::Hydraulic, Ok(b)) if dx > 0.0 => {
                b.depth / (b.depth / dx - 1e-6).ceil().max(1.0)
            }
            _ => dx,
        }
    }

    /// Particles through the brink sheet, y_b/Δx rounded.
    pub fn particles_through_sheet(&self) -> usize {
        ((self.sheet_thickness() / self.spacing()).round() as usize).max(1)
    }

    /// Where the stream hands over to drop parcels, for a scene with `stream.handover`.
    pub fn hand_over(&self) -> Option<HandOver> {
        if !self.stream.handover {
            return None;
        }
        let b = self.brink().ok()?;
        Some(HandOver::new(
            &b,
            self.spacing(),
            self.stream.thin_sheet_fraction,
        ))
    }

    /// Height z of the hand-over plane (m): the lip height minus the hand-over fall.
    pub fn hand_over_height(&self) -> Option<f64> {
        self.hand_over().map(|h| self.lip_center()[2] - h.fall)
    }

    /// Expected number of SPH particles once the SPH region is full: the water volume above
    /// the hand-over plane (Q × the drag-free fall time to it, or to the basin) over Δx³.
    pub fn expected_sph_particles(&self) -> f64 {
        let s = &self.stream;
        let fall = self
            .hand_over()
            .map_or(s.fall_height, |h| h.fall.min(s.fall_height));
        let t = (2.0 * fall / self.air.gravity).sqrt().min(s.duration);
        s.flow_rate * t / self.spacing().powi(3)
    }

    /// Numerical sound speed of the stream, c = sound_speed_scale / √η (m/s).
    pub fn sound_speed(&self) -> f64 {
        self.stream.sound_speed_scale / DENSITY_ERROR.sqrt()
    }

    /// Expected top speed of the SPH stream (m/s): the lip speed falling through the SPH region
    /// (to the hand-over plane, or the whole fall) under Eq. (10)'s quadratic drag on the
    /// solver's sphere of volume Δx³, v² = v_t² + (v_0² − v_t²) exp(−2 g z / v_t²) (the
    /// vertical-fall solution; free fall √(v_0² + 2 g z) without drag).
    pub fn expected_top_speed(&self) -> f64 {
        let s = &self.stream;
        let fall = self
            .hand_over()
            .map_or(s.fall_height, |h| h.fall.min(s.fall_height));
        let v0 = self.lip_velocity();
        let g = self.air.gravity;
        if s.air_drag_coefficient > 0.0 {
            let d = (6.0 / std::f64::consts::PI).cbrt() * self.spacing();
            let vt2 = 4.0 * Scene::WATER_DENSITY * g * d
                / (3.0 * s.air_drag_coefficient * self.air_density());
            (vt2 + (v0 * v0 - vt2) * (-2.0 * g * fall / vt2).exp()).sqrt()
        } else {
            (v0 * v0 + 2.0 * g * fall).sqrt()
        }
    }

    /// The checks of the stream's physics beyond each field's range: the hand-over fields,
    /// a hydraulic lip the lattice can carry, and the Mach margin.
    pub(crate) fn validate_stream_physics(&self) -> Result<(), SceneError> {
        let s = &self.stream;
        let range = |field: &str, v: f64, lo: f64, hi: f64, open_lo: bool| {
            let ok = (if open_lo { v > lo } else { v >= lo }) && v <= hi;
            if ok {
                Ok(())
            } else {
                Err(SceneError::OutOfRange {
                    field: format!("stream.{field}"),
                    value: format!("{v}"),
                    unit: "",
                    allowed: format!("in {}{lo}, {hi}]", if open_lo { "(" } else { "[" }),
                })
            }
        };
        range("thin_sheet_fraction", s.thin_sheet_fraction, 0.0, 1.0, true)?;
        range(
            "turbulence_intensity",
            s.turbulence_intensity,
            0.0,
            0.3,
            false,
        )?;
        range(
            "parcels_per_particle",
            s.parcels_per_particle as f64,
            1.0,
            64.0,
            false,
        )?;
        if s.lip == LipModel::Hydraulic {
            let b = self.brink()?;
            let u = self.lip_velocity();
            if (u / b.speed - 1.0).abs() > 0.02 {
                return Err(SceneError::Inconsistent {
                    field: "stream.lip_width".into(),
                    message: format!(
                        "{} m is not close to a multiple of the spacing {:.5} m (y_b = {:.5} m \
                         over k = {}): the emitter would release the brink sheet at {:.4} m/s, \
                         more than 2 % off v_b = {:.4} m/s; use {:.5} m",
                        s.lip_width,
                        self.spacing(),
                        b.depth,
                        self.particles_through_sheet(),
                        u,
                        b.speed,
                        (s.lip_width / self.spacing()).round().max(1.0) * self.spacing()
                    ),
                });
            }
        }
        let top = self.expected_top_speed();
        let c = self.sound_speed();
        let limit = if s.handover { MACH_MARGIN } else { 1.0 };
        // DFSPH has no equation of state, so no Mach limit (its step follows the flow speed).
        let wcsph = s.solver == crate::stream_fields::StreamSolver::Wcsph;
        if wcsph && top > limit * c {
            return Err(SceneError::Inconsistent {
                field: "stream.sound_speed_scale".into(),
                message: format!(
                    "{} m/s gives the sound speed c = {c} m/s, but the stream is expected to \
                     reach {top:.2} m/s in the SPH region (Mach {:.3} > {limit}): raise \
                     sound_speed_scale to at least {:.2} m/s{}",
                    s.sound_speed_scale,
                    top / c,
                    top / limit * DENSITY_ERROR.sqrt(),
                    if s.handover {
                        ""
                    } else {
                        ", or set stream.handover = true to end the SPH region at the break-up"
                    }
                ),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default scene (a hydraulic lip with hand-over since issue 11).
    fn handover_default() -> Scene {
        let s = Scene::default_scene();
        assert_eq!(s.stream.lip, LipModel::Hydraulic);
        assert!(s.stream.handover);
        s
    }

    /// The default scene before issue 11: a lattice lip 0.45 m thick of 0.15 m particles, the
    /// whole fall in SPH, c = 40 m/s.
    pub(crate) fn old_default() -> Scene {
        let mut s = Scene::default_scene();
        s.stream.lip = LipModel::Lattice;
        s.stream.handover = false;
        s.stream.particle_spacing = 0.15;
        s.stream.sound_speed_scale = 4.0;
        s.stream.duration = 10.0;
        s
    }

    #[test]
    fn hydraulic_lip_spacing_is_y_b_over_k() {
        let mut s = handover_default();
        s.validate().unwrap();
        let yb = s.brink().unwrap().depth;
        assert_eq!(s.spacing(), yb);
        assert_eq!(s.particles_through_sheet(), 1);
        // 1.56 m/s over 77 x 1 lattice points: within 0.4 % of v_b.
        assert!((s.lip_velocity() / s.brink().unwrap().speed - 1.0).abs() < 0.005);
        s.stream.particle_spacing = 0.05;
        assert!((s.spacing() - yb / 2.0).abs() < 1e-15);
        // Twice the flow: y_b = 0.145 m, two particles of 0.0725 m through it.
        let mut d = handover_default();
        d.stream.flow_rate = 2.0;
        d.validate().unwrap();
        assert_eq!(d.particles_through_sheet(), 2);
    }

    #[test]
    fn a_lip_the_lattice_cannot_carry_names_the_width() {
        let mut s = handover_default();
        s.stream.lip_width = 0.5;
        s.stream.flow_rate = 0.021;
        let e = s.validate().unwrap_err().to_string();
        assert!(
            e.starts_with("scene.stream.lip_width: 0.5 m is not close"),
            "{e}"
        );
    }

    #[test]
    fn mach_margin_refuses_naming_sound_speed_scale() {
        let mut s = handover_default();
        // The SPH region ends 1.26 m below the lip: 5.2 m/s expected.
        assert!(
            (s.expected_top_speed() - 5.20).abs() < 0.01,
            "{}",
            s.expected_top_speed()
        );
        s.stream.sound_speed_scale = 1.0; // c = 10 m/s: Mach 0.52 > 0.5
        let e = s.validate().unwrap_err().to_string();
        assert!(
            e.starts_with("scene.stream.sound_speed_scale: 1 m/s"),
            "{e}"
        );
        // The old default, the whole 97 m in SPH: 39.2 m/s expected with Eq. (10)'s drag
        // against c = 40 m/s (it ran at 39.996 m/s); twice the gravity is refused at load.
        let mut old = old_default();
        assert!(
            (old.expected_top_speed() - 39.2).abs() < 0.3,
            "{}",
            old.expected_top_speed()
        );
        old.validate().unwrap();
        old.air.gravity = 2.0 * 9.81;
        let e = old.validate().unwrap_err().to_string();
        assert!(
            e.contains("stream.sound_speed_scale") && e.contains("handover"),
            "{e}"
        );
    }

    /// The shipped paper-scale scene: six particles through the sheet, the hand-over at
    /// Horeni's L_b, and about the paper's 262,144 particles in the near field.
    #[test]
    fn paper_scale_scene_spends_the_budget_near_the_lip() {
        let s = Scene::from_toml_str(include_str!("../data/paper_scale_scene.toml")).unwrap();
        assert_eq!(s.particles_through_sheet(), 6);
        let h = s.hand_over().unwrap();
        assert_eq!(h.by, crate::breakup::HandOverBy::BreakUpLength);
        let n = s.expected_sph_particles();
        assert!((200_000.0..262_144.0).contains(&n), "{n}");
        assert!(s.expected_top_speed() < 0.5 * s.sound_speed());
    }

    /// Stage A of the paper-scale scene for `PAPER_SECONDS` (default 0.3) simulated seconds:
    /// wall time, steps and particles (`docs/stream.md` §8):
    /// `cargo test -p waterfall-coupling --lib -- --ignored --nocapture paper_scale_stage_a`
    #[test]
    #[ignore]
    fn paper_scale_stage_a_cost() {
        let mut s = Scene::from_toml_str(include_str!("../data/paper_scale_scene.toml")).unwrap();
        s.stream.duration = std::env::var("PAPER_SECONDS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(0.3);
        let mut a = crate::stage_a::StageA::new(&s).unwrap();
        let t0 = std::time::Instant::now();
        let mut marks = Vec::new();
        while !a.done() {
            a.step().unwrap();
            if a.steps().is_multiple_of(200) {
                marks.push((a.time(), a.solver().len(), t0.elapsed().as_secs_f64()));
            }
        }
        println!(
            "paper scale: {} steps, {:.3} s simulated, {} particles at the end, {:.1} s wall; \
             (time, particles, wall): {marks:.3?}",
            a.steps(),
            a.time(),
            a.solver().len(),
            t0.elapsed().as_secs_f64()
        );
    }

    /// An older scene (no new `[stream]` fields) keeps its text and hash; the new fields
    /// round-trip when set.
    #[test]
    fn new_stream_fields_leave_older_scenes_unchanged() {
        let s = old_default();
        let t = s.to_toml_string();
        assert!(!t.contains("handover") && !t.contains("lip = "), "{t}");
        let mut h = s.clone();
        h.stream.lip = LipModel::Hydraulic;
        h.stream.handover = true;
        h.stream.parcels_per_particle = 8;
        h.stream.particle_spacing = 0.0913;
        h.stream.sound_speed_scale = 2.0;
        let back = Scene::from_toml_str(&h.to_toml_string()).unwrap();
        assert_eq!(back, h);
        assert_ne!(back.stream_hash(), s.stream_hash());
    }
}
