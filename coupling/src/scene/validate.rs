//! Scene validation: every field against a range from physics and resources, the fields that
//! must fit together, and estimates of the stream's particle count, the memory and the output
//! size checked against the scene's own `[limits]` before anything runs (issue 15, items 3, 5
//! and 6). Errors name the scene field, its value in short scientific form and the range.

use super::{CloudBuoyancy, Scene, SceneError};
use crate::num::ShortFloat;

/// Largest duration of either stage (s).
pub const MAX_DURATION: f64 = 1e5;
/// Largest number of stage-B steps (`run.duration / run.dt`).
pub const MAX_STAGE_B_STEPS: f64 = 1e7;
/// Largest number of stage-A steps the estimate may reach (`stream.duration` over the SPH
/// step bound, [`Estimate::stage_a_steps`]); the default scene makes about 6,700.
pub const MAX_STAGE_A_STEPS: f64 = 1e7;
/// Largest lip speed the emitter may need (m/s), far above any waterfall's lip (a few m/s).
pub const MAX_LIP_SPEED: f64 = 100.0;
/// Bytes per stream particle in the estimate: the SPH arrays and a neighbour list of ~50
/// entries.
pub const BYTES_PER_PARTICLE: u64 = 1024;
/// Bytes per cloud cell and frame in the output estimate (a `.vti` of the vapour, velocity and
/// age as f64, with the framing).
pub const OUTPUT_BYTES_PER_CELL: u64 = 48;
/// Bytes per stream particle and frame in the output estimate (VTU and PLY).
pub const OUTPUT_BYTES_PER_PARTICLE: u64 = 128;

struct V<'a> {
    section: &'a str,
}

impl V<'_> {
    fn err(&self, name: &str, value: f64, unit: &'static str, allowed: &str) -> SceneError {
        SceneError::OutOfRange {
            field: format!("{}.{}", self.section, name),
            value: ShortFloat(value).to_string(),
            unit,
            allowed: allowed.into(),
        }
    }
    fn pos(&self, name: &str, v: f64, unit: &'static str) -> Result<(), SceneError> {
        if v > 0.0 && v.is_finite() {
            Ok(())
        } else {
            Err(self.err(name, v, unit, "> 0"))
        }
    }
    fn finite(&self, name: &str, v: f64, unit: &'static str) -> Result<(), SceneError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.err(name, v, unit, "finite"))
        }
    }
    /// `v` in `(lo, hi]` (`open_lo`) or `[lo, hi]`.
    fn range(
        &self,
        name: &str,
        v: f64,
        unit: &'static str,
        lo: f64,
        hi: f64,
        open_lo: bool,
    ) -> Result<(), SceneError> {
        let ok_lo = if open_lo { v > lo } else { v >= lo };
        if ok_lo && v <= hi && v.is_finite() {
            Ok(())
        } else {
            let l = if open_lo { "(" } else { "[" };
            Err(self.err(
                name,
                v,
                unit,
                &format!("in {l}{}, {}]", ShortFloat(lo), ShortFloat(hi)),
            ))
        }
    }
}

fn inconsistent(field: &str, message: String) -> SceneError {
    SceneError::Inconsistent {
        field: field.into(),
        message,
    }
}

/// What a scene will cost, estimated before the run (see [`Scene::estimate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Largest number of stream particles in flight: the lip's particle rate Q/Δx³ times the
    /// shorter of `stream.duration` and 1.5 × the free-fall time (drag slows the fall).
    pub stream_particles: f64,
    /// Memory of the stream and the cloud grid (bytes).
    pub memory_bytes: f64,
    /// Output frames of stage B.
    pub frames: f64,
    /// Size of the outputs (bytes): per frame, the cloud grid (when `run.cloud_frames`) and
    /// the stream particles.
    pub output_bytes: f64,
    /// Stage-A steps, at least: `stream.duration / dt`, with `dt` the smaller of
    /// `stream.max_dt` and the SPH solver's CFL bound `C_cfl h / c` (waterfall-sph's
    /// `SolverParams::water`: `C_cfl` = 0.2, `h = smoothing_ratio × Δx`,
    /// `c = sound_speed_scale / √0.01`); the real step is shorter once the stream moves.
    pub stage_a_steps: f64,
    /// Stage-B steps: `run.duration / run.dt`.
    pub stage_b_steps: f64,
    /// Stage A's work: steps × stream particles (the SPH neighbour sums dominate).
    pub stage_a_particle_steps: f64,
    /// Stage B's work: steps × cloud cells (the pressure solve dominates).
    pub stage_b_cell_steps: f64,
}

impl Scene {
    /// The estimate of particle count, memory and output size of this scene.
    pub fn estimate(&self) -> Estimate {
        let s = &self.stream;
        let rate = s.flow_rate / s.particle_spacing.powi(3);
        // With the hand-over the SPH stream ends at the hand-over plane (sheet.rs).
        let stream_particles = match self.hand_over() {
            Some(_) if s.handover => self.expected_sph_particles(),
            _ => rate * s.duration.min(1.5 * self.free_fall_time()),
        };
        let cells: f64 = self.cloud.cells.iter().map(|&n| n as f64).product();
        let grid =
            waterfall_stable_fluids::estimate_bytes(self.cloud.cells.map(|n| n.min(1 << 20)));
        let memory_bytes = stream_particles * BYTES_PER_PARTICLE as f64 + grid as f64;
        let frames = (self.run.duration / self.run.frame_interval).ceil() + 1.0;
        let cloud = if self.run.cloud_frames {
            cells * OUTPUT_BYTES_PER_CELL as f64
        } else {
            0.0
        };
        let output_bytes = frames * (cloud + stream_particles * OUTPUT_BYTES_PER_PARTICLE as f64);
        let p = waterfall_sph::solver::SolverParams::<f64, 3>::water(
            s.particle_spacing,
            s.sound_speed_scale,
        );
        // DFSPH's step follows the flow speed only (no sound speed).
        let c = match s.solver {
            crate::stream_fields::StreamSolver::Wcsph => p.max_speed / p.density_error.sqrt(),
            crate::stream_fields::StreamSolver::Dfsph => p.max_speed,
        };
        let dt_a = s
            .max_dt
            .min(p.cfl_number * s.smoothing_ratio * s.particle_spacing / c);
        let stage_a_steps = s.duration / dt_a;
        let stage_b_steps = self.run.duration / self.run.dt;
        Estimate {
            stream_particles,
            memory_bytes,
            frames,
            output_bytes,
            stage_a_steps,
            stage_b_steps,
            stage_a_particle_steps: stage_a_steps * stream_particles,
            stage_b_cell_steps: stage_b_steps * cells,
        }
    }

    /// Checks every field; the first bad one is returned.
    ///
    /// # Errors
    /// [`SceneError`] naming the field, its value and the allowed range.
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.name.is_empty()
            || self.name.len() > 64
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(inconsistent(
                "name",
                format!(
                    "{:?} must be a folder name of 1 to 64 ASCII letters, digits, '-' and '_'",
                    self.name
                ),
            ));
        }
        self.validate_stream()?;
        let v = V { section: "basin" };
        v.range(
            "surface_height",
            self.basin.surface_height,
            " m",
            -1e4,
            1e4,
            false,
        )?;
        v.range("depth", self.basin.depth, " m", 0.0, 1e3, false)?;
        let a = &self.air;
        let v = V { section: "air" };
        v.range("temperature", a.temperature, " degC", -60.0, 60.0, false)?;
        v.range("pressure", a.pressure, " hPa", 300.0, 1200.0, false)?;
        v.range(
            "vapour_pressure",
            a.vapour_pressure,
            " hPa",
            0.0,
            100.0,
            false,
        )?;
        v.range("gravity", a.gravity, " m/s^2", 0.0, 100.0, true)?;
        self.validate_spray()?;
        self.validate_cloud()?;
        self.validate_run()?;
        let v = V { section: "fig4" };
        v.range(
            "basin_zone_height",
            self.fig4.basin_zone_height,
            " m",
            0.0,
            1e4,
            false,
        )?;
        self.validate_limits()?;
        self.validate_stream_physics()
    }

    fn validate_stream(&self) -> Result<(), SceneError> {
        let s = &self.stream;
        let v = V { section: "stream" };
        v.range("fall_height", s.fall_height, " m", 0.0, 1e3, true)?;
        v.range("lip_width", s.lip_width, " m", 0.0, 1e3, true)?;
        v.range("lip_thickness", s.lip_thickness, " m", 0.0, 100.0, true)?;
        v.range("flow_rate", s.flow_rate, " m^3/s", 0.0, 1e5, true)?;
        v.range(
            "particle_spacing",
            s.particle_spacing,
            " m",
            1e-3,
            10.0,
            false,
        )?;
        // The SPH solver's range (waterfall-sph SolverParams::validate).
        v.range("smoothing_ratio", s.smoothing_ratio, "", 1.2, 4.0, false)?;
        v.range(
            "sound_speed_scale",
            s.sound_speed_scale,
            " m/s",
            0.0,
            1e3,
            true,
        )?;
        v.range("alpha_iso", s.alpha_iso, "", 0.0, 1.0, true)?;
        if !(s.alpha_free > s.alpha_iso && s.alpha_free < 1.0) {
            return Err(v.err(
                "alpha_free",
                s.alpha_free,
                "",
                &format!("in (alpha_iso = {}, 1) (Eq. 3)", ShortFloat(s.alpha_iso)),
            ));
        }
        v.range(
            "air_drag_coefficient",
            s.air_drag_coefficient,
            "",
            0.0,
            10.0,
            false,
        )?;
        v.range("max_dt", s.max_dt, " s", 1e-7, 0.1, false)?;
        v.range("duration", s.duration, " s", 0.0, MAX_DURATION, true)?;
        v.range("domain_margin", s.domain_margin, " m", 0.0, 1e4, false)?;
        if s.particle_spacing > s.lip_width {
            return Err(inconsistent(
                "stream.particle_spacing",
                format!(
                    "{} m is wider than the lip ({} m): at least one particle must fit across",
                    ShortFloat(s.particle_spacing),
                    ShortFloat(s.lip_width)
                ),
            ));
        }
        let (nw, nt) = self.lip_lattice();
        let n = (nw * nt) as f64;
        if n > self.limits.max_stream_particles as f64 {
            return Err(inconsistent(
                "stream.lip_width",
                format!(
                    "the lip of {} m × {} m at spacing {} m has {} lattice points, more than limits.max_stream_particles = {}",
                    ShortFloat(s.lip_width),
                    ShortFloat(s.lip_thickness),
                    ShortFloat(s.particle_spacing),
                    ShortFloat(n),
                    self.limits.max_stream_particles
                ),
            ));
        }
        let u = self.lip_velocity();
        if u > MAX_LIP_SPEED {
            return Err(inconsistent(
                "stream.flow_rate",
                format!(
                    "{} m^3/s over {} lattice points of {} m needs a lip speed of {} m/s, above {MAX_LIP_SPEED} m/s: lower the flow rate or widen the lip",
                    ShortFloat(s.flow_rate),
                    ShortFloat(n),
                    ShortFloat(s.particle_spacing),
                    ShortFloat(u)
                ),
            ));
        }
        if s.particle_spacing / u > s.duration {
            return Err(inconsistent(
                "stream.flow_rate",
                format!(
                    "{} m^3/s gives a lip speed of {} m/s: the first layer of particles leaves the lip after {} s, later than stream.duration = {} s (raise the flow rate, or narrow the lip)",
                    ShortFloat(s.flow_rate),
                    ShortFloat(u),
                    ShortFloat(s.particle_spacing / u),
                    ShortFloat(s.duration)
                ),
            ));
        }
        Ok(())
    }

    fn validate_spray(&self) -> Result<(), SceneError> {
        let p = &self.spray;
        let v = V { section: "spray" };
        v.range("attenuation", p.attenuation, "", 0.0, 1.0, false)?;
        v.range(
            "air_speed_floor",
            p.air_speed_floor,
            " m/s",
            0.0,
            100.0,
            true,
        )?;
        v.range("restitution", p.restitution, "", 0.0, 1.0, false)?;
        v.range(
            "cone_half_angle",
            p.cone_half_angle,
            " deg",
            0.0,
            90.0,
            false,
        )?;
        v.range(
            "isolated_fraction",
            p.isolated_fraction,
            "",
            0.0,
            1.0,
            false,
        )?;
        v.range("diameter_median", p.diameter_median, " m", 0.0, 0.01, true)?;
        v.range("diameter_spread", p.diameter_spread, "", 1.0, 10.0, false)?;
        v.range("diameter_min", p.diameter_min, " m", 0.0, 0.01, true)?;
        if !(p.diameter_max >= p.diameter_min && p.diameter_max <= 0.01) {
            return Err(v.err(
                "diameter_max",
                p.diameter_max,
                " m",
                &format!("in [diameter_min = {}, 0.01]", ShortFloat(p.diameter_min)),
            ));
        }
        if !(1..=1000).contains(&p.parcels_per_event) {
            return Err(v.err(
                "parcels_per_event",
                p.parcels_per_event as f64,
                "",
                "in [1, 1000]",
            ));
        }
        v.range("lifetime", p.lifetime, " s", 0.0, MAX_DURATION, true)?;
        v.range("drag_coefficient", p.drag_coefficient, "", 0.0, 100.0, true)?;
        v.range("surface_tension", p.surface_tension, " N/m", 0.0, 1.0, true)?;
        v.range(
            "tracer_tau_fraction",
            p.tracer_tau_fraction,
            "",
            0.0,
            1.0,
            false,
        )
    }

    fn validate_cloud(&self) -> Result<(), SceneError> {
        let c = &self.cloud;
        let v = V { section: "cloud" };
        for (k, n) in c.cells.iter().enumerate() {
            if !(2..=512).contains(n) {
                return Err(SceneError::OutOfRange {
                    field: format!("cloud.cells[{k}]"),
                    value: n.to_string(),
                    unit: "",
                    allowed: "in [2, 512]".into(),
                });
            }
        }
        v.range("cell_size", c.cell_size, " m", 1e-3, 1e3, false)?;
        let extent = c.cells.iter().copied().max().unwrap_or(0) as f64 * c.cell_size;
        if extent > 1e5 {
            return Err(inconsistent(
                "cloud.cell_size",
                format!(
                    "{} m × {} cells spans {} m, more than 1e5 m",
                    ShortFloat(c.cell_size),
                    c.cells.iter().max().unwrap_or(&0),
                    ShortFloat(extent)
                ),
            ));
        }
        for (k, o) in c.origin.iter().enumerate() {
            v.range(&format!("origin[{k}]"), *o, " m", -1e5, 1e5, false)?;
        }
        v.range("lifetime", c.lifetime, " s", 0.0, MAX_DURATION, true)?;
        v.range("viscosity", c.viscosity, " m^2/s", 0.0, 1e3, false)?;
        if let CloudBuoyancy::Boussinesq { alpha_t, alpha_v } = c.buoyancy {
            v.finite("buoyancy.alpha_t", alpha_t, " m/s^2/K")?;
            v.finite("buoyancy.alpha_v", alpha_v, " m^4/kg/s^2")?;
        }
        v.range(
            "mist_cutoff_diameter",
            c.mist_cutoff_diameter,
            " m",
            0.0,
            2e-4,
            true,
        )?;
        Ok(())
    }

    fn validate_run(&self) -> Result<(), SceneError> {
        let r = &self.run;
        let v = V { section: "run" };
        v.range("dt", r.dt, " s", 1e-5, 1.0, false)?;
        v.range("duration", r.duration, " s", 0.0, MAX_DURATION, true)?;
        v.pos("frame_interval", r.frame_interval, " s")?;
        v.pos("checkpoint_interval", r.checkpoint_interval, " s")?;
        if r.duration / r.dt > MAX_STAGE_B_STEPS {
            return Err(inconsistent(
                "run.dt",
                format!(
                    "{} s over run.duration = {} s makes {} steps, more than {}",
                    ShortFloat(r.dt),
                    ShortFloat(r.duration),
                    ShortFloat(r.duration / r.dt),
                    ShortFloat(MAX_STAGE_B_STEPS)
                ),
            ));
        }
        if r.frame_interval < r.dt {
            return Err(v.err(
                "frame_interval",
                r.frame_interval,
                " s",
                &format!(">= run.dt = {} s", ShortFloat(r.dt)),
            ));
        }
        if r.checkpoint_interval < r.frame_interval {
            return Err(v.err(
                "checkpoint_interval",
                r.checkpoint_interval,
                " s",
                &format!(">= run.frame_interval = {} s", ShortFloat(r.frame_interval)),
            ));
        }
        Ok(())
    }

    fn validate_limits(&self) -> Result<(), SceneError> {
        let l = &self.limits;
        let e = self.estimate();
        if !e.stage_a_steps.is_finite() || e.stage_a_steps > MAX_STAGE_A_STEPS {
            return Err(inconsistent(
                "stream.max_dt",
                format!(
                    "stream.duration = {} s at steps of at most {} s (stream.max_dt, or the CFL bound of stream.sound_speed_scale = {} m/s) makes at least {} SPH steps, more than {}",
                    ShortFloat(self.stream.duration),
                    ShortFloat(self.stream.duration / e.stage_a_steps),
                    ShortFloat(self.stream.sound_speed_scale),
                    ShortFloat(e.stage_a_steps.round()),
                    ShortFloat(MAX_STAGE_A_STEPS)
                ),
            ));
        }
        if e.stream_particles > l.max_stream_particles as f64 {
            return Err(inconsistent(
                "stream.particle_spacing",
                format!(
                    "{} m makes about {} stream particles in flight ({} m^3/s / spacing^3 × {} s), more than limits.max_stream_particles = {}",
                    ShortFloat(self.stream.particle_spacing),
                    ShortFloat(e.stream_particles.round()),
                    ShortFloat(self.stream.flow_rate),
                    ShortFloat(self.stream.duration.min(1.5 * self.free_fall_time())),
                    l.max_stream_particles
                ),
            ));
        }
        if e.memory_bytes > l.memory_limit_bytes as f64 {
            return Err(inconsistent(
                "limits.memory_limit_bytes",
                format!(
                    "the stream and the cloud grid need about {} bytes ({:.2} GiB), more than {} bytes",
                    ShortFloat(e.memory_bytes.round()),
                    e.memory_bytes / (1u64 << 30) as f64,
                    l.memory_limit_bytes
                ),
            ));
        }
        if e.output_bytes > l.output_limit_bytes as f64 {
            return Err(inconsistent(
                "limits.output_limit_bytes",
                format!(
                    "{} frames (run.duration / run.frame_interval) of about {} bytes each make {} bytes ({:.2} GiB), more than {} bytes: raise run.frame_interval or set run.cloud_frames = false",
                    ShortFloat(e.frames),
                    ShortFloat((e.output_bytes / e.frames).round()),
                    ShortFloat(e.output_bytes.round()),
                    e.output_bytes / (1u64 << 30) as f64,
                    l.output_limit_bytes
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 15, attack finding 2 (a run of hours): stage A's step count is bounded like stage
    /// B's. `stream.max_dt = 1e-6` over 20 s is 2e7 steps, refused naming `stream.max_dt`;
    /// over 5 s (5e6 steps) it passes.
    #[test]
    fn no_wall_time_bound_stage_a_steps_are_bounded() {
        let mut s = Scene::default_scene();
        let e = s.estimate();
        // The default's step bound is the CFL one, 0.2 h / c with h = smoothing_ratio × Δx and
        // c = sound_speed_scale / √0.01 (0.2 × 2 × 0.0913 m / 20 m/s = 1.83 ms).
        let st = &s.stream;
        let cfl = 0.2 * st.smoothing_ratio * st.particle_spacing / (st.sound_speed_scale / 0.1);
        assert!(cfl < st.max_dt, "the CFL bound decides for the default");
        assert!((st.duration / e.stage_a_steps - cfl).abs() < 1e-12 * cfl);
        assert!((e.stage_b_steps - 375.0).abs() < 1e-9);
        assert!((e.stage_b_cell_steps - 375.0 * 96_000.0).abs() < 1e-3);
        s.stream.max_dt = 1e-6;
        s.stream.duration = 20.0;
        let err = s.validate().unwrap_err().to_string();
        assert!(err.starts_with("scene.stream.max_dt"), "{err}");
        assert!(err.contains("2e7 SPH steps"), "{err}");
        s.stream.duration = 5.0;
        s.validate().unwrap();
    }

    /// Issue 15, attack finding 3: `limits.max_stream_particles = 5e-294` was refused with
    /// serde's full decimal of the float (300 digits).
    #[test]
    fn toml_integer_errors_print_no_300_digit_numbers() {
        for v in [5e-294, 8.6e-291, 1e300, -3.5e40, 1.5e-30] {
            let scene = format!("name = \"x\"\n[limits]\nmax_stream_particles = {v:e}\n");
            let e = Scene::from_toml_str(&scene).unwrap_err().to_string();
            let short = crate::num::short_quoted_numbers(&e);
            assert!(e.len() > short.len() || !e.contains("0000000000"), "{e}");
            assert!(
                !short
                    .chars()
                    .collect::<Vec<_>>()
                    .windows(25)
                    .any(|w| w.iter().all(|c| c.is_ascii_digit() || *c == '.')),
                "{short}"
            );
            assert!(short.contains(&format!("`{}`", ShortFloat(v))), "{short}");
            assert!(short.contains("max_stream_particles"), "{short}");
            assert!(short.contains("expected u64"), "{short}");
        }
    }
}
