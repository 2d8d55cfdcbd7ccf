//! Solver parameters, each with its SI unit, validated once at construction.

use nalgebra::SVector;

use super::air::AirDrag;
use super::dfsph::PressureSolver;
use super::error::{SolverError, invalid};
use super::float::{SolverFloat, lit, to_f64};

/// The viscosity model of the momentum equation, Eq. (5)'s `ν ∇²u` term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Viscosity<T> {
    /// Monaghan's (1992) artificial viscosity `Π_ij = −α c h μ_ij / ρ̄_ij` for approaching pairs,
    /// `μ_ij = u_ij·x_ij / (|x_ij|² + 0.01 h²)`, with the spiky gradient; α dimensionless
    /// (0.01–0.1). The default: it damps the acoustic noise of WCSPH and conserves momentum
    /// exactly; it acts like a kinematic viscosity `ν ≈ α c h / (2 (D + 2))` in m²/s.
    Artificial {
        /// α (dimensionless).
        alpha: T,
    },
    /// Müller et al. (2003): `a_i += ν Σ_j m_j 2 (u_j − u_i)/(ρ_i + ρ_j) ∇²W_v(r_ij)` with the
    /// viscosity kernel's Laplacian; ν is the kinematic viscosity in m²/s (1.0e-6 for water at
    /// 20 °C, usually too small to damp WCSPH noise at practical resolutions).
    Laplacian {
        /// Kinematic viscosity ν, m²/s.
        kinematic: T,
    },
}

/// How the walls act on the fluid tangentially (issue 16). The normal part is always the
/// boundary pressure of Akinci et al. 2012 with Adami et al.'s 2012 hydrostatic term (see
/// [`Wall`](super::Wall)); with [`Viscosity::Artificial`], [`WallModel::FreeSlip`] and
/// [`WallModel::NoSlip`] add Monaghan's artificial viscosity on the velocity *normal* to the
/// wall only, `u_i·n_k n_k` with the wall normal n_k of each boundary particle (it damps
/// impacts, no friction: a particle sliding along a wall feels none). A particle that still
/// crosses a wall face is put back by the leak guard
/// ([`Solver::wall_corrections`](super::Solver::wall_corrections) counts those).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallModel<T> {
    /// No tangential force: the walls are frictionless (free-slip). No parameter.
    FreeSlip,
    /// A no-slip wall with a physical kinematic viscosity ν (m²/s; water at 20 °C: 1.0e-6):
    /// the laminar viscosity of Morris, Fox & Zhu (1997), J. Comput. Phys. 136:214, Eq. (8),
    /// `a_i += Σ_j m_j (μ_i + μ_j)/(ρ_i ρ_j) (x_ij·∇W_ij)/(r_ij² + 0.01h²) u_ij`, between each
    /// fluid particle and the wall particles (u_k = 0, `m_k/ρ_k = ψ_k/ρ0`, μ = ρ0 ν):
    /// `a_i += 2ν Σ_k (ψ_k/ρ_i) (x_ik·∇W_p(x_ik))/(r_ik² + 0.01h²) u_i`. Its effect is the
    /// physical wall shear, so it vanishes as ν does and does not grow with h.
    NoSlip {
        /// Kinematic viscosity ν, m²/s.
        kinematic: T,
    },
    /// The fluid's own [`Viscosity`] applied with u_k = 0 (the `wall_friction = true` of
    /// version 0.2): with [`Viscosity::Artificial`] the wall friction is `∝ α c h` (m²/s), a
    /// numerical friction that converges only slowly with h (issue 16: the dam-break front
    /// sped up at every refinement). Kept for comparison.
    FluidViscosity,
}

impl<T: SolverFloat> WallModel<T> {
    /// The no-slip wall with water's kinematic viscosity at 20 °C, ν = 1.0e-6 m²/s.
    pub fn water_no_slip() -> Self {
        WallModel::NoSlip {
            kinematic: lit(1.0e-6),
        }
    }
}

/// Which particles feel the air drag of Eqs. (9)–(10).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DragScope {
    /// Every water-stream particle, as Eq. (9) is written in the paper.
    AllParticles,
    /// Free-surface and isolated particles only (those in contact with the air).
    ExposedOnly,
}

/// The allowed kernel support radius over particle spacing, h/Δx (dimensionless): below 1.2
/// a lattice particle has too few neighbours for the sums, above 4 the cost grows as (h/Δx)^D
/// for no gain. [`SolverParams::validate`] checks `smoothing_ratio` against it.
pub const SMOOTHING_RATIO_RANGE: std::ops::RangeInclusive<f64> = 1.2..=4.0;

/// Parameters of the weakly compressible SPH solver (Eqs. 1–3, 5, 9–10 of Mukai et al. 2018).
///
/// Build them with [`SolverParams::water`] and change fields; [`SolverParams::validate`] (called
/// by the scene builder) checks each field against its allowed range.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverParams<T, const D: usize> {
    /// Particle spacing Δx of the initial lattice and of the emitters, m.
    pub particle_spacing: T,
    /// Kernel support radius over spacing, h/Δx (dimensionless), in [`SMOOTHING_RATIO_RANGE`]
    /// = [1.2, 4]. Default 2.
    pub smoothing_ratio: T,
    /// Rest density of water ρ0, kg/m³ (1000). In 2D the masses are per unit depth.
    pub rest_density: T,
    /// Largest flow speed expected in the scene, m/s (e.g. `sqrt(2 g H)` for a fall of H m);
    /// sets the numerical sound speed `c = max_speed / sqrt(density_error)`.
    pub max_speed: T,
    /// Allowed relative density error η (dimensionless), default 0.01 (1 %).
    pub density_error: T,
    /// Tait exponent γ (dimensionless), default 7.
    pub gamma: T,
    /// Viscosity model.
    pub viscosity: Viscosity<T>,
    /// The walls' tangential action ([`WallModel`]); default
    /// [`WallModel::water_no_slip`] (ν = 1.0e-6 m²/s).
    pub wall: WallModel<T>,
    /// Gravitational acceleration g, m/s² (the last axis points up: `(0, −9.81)` in 2D).
    pub gravity: SVector<T, D>,
    /// Air resistance of Eqs. (9)–(10); `None` for none.
    pub air_drag: Option<AirDrag<T, D>>,
    /// Which particles feel the air drag.
    pub drag_scope: DragScope,
    /// α_free of Eq. (1) (dimensionless), default 0.9.
    pub alpha_free: T,
    /// α_iso of Eq. (2) (dimensionless), default 0.35: a particle alone has ρ/ρ0 = 0.31 (2D)
    /// or 0.19 (3D) at h = 2Δx, one with a neighbour at Δx about 0.45.
    pub alpha_iso: T,
    /// CFL number C_cfl in `dt ≤ C_cfl h/(c + v_max)` (dimensionless, h the support radius),
    /// default 0.2, allowed (0, 1].
    pub cfl_number: T,
    /// Force number C_force in `dt ≤ C_force sqrt(h/|a|_max)`, default 0.25, allowed (0, 1].
    pub force_number: T,
    /// Viscous number C_visc in `dt ≤ C_visc h²/ν`, default 0.125, allowed (0, 1].
    pub viscous_number: T,
    /// Largest step the adaptive control takes, s (e.g. the output interval).
    pub max_dt: T,
    /// Blow-up detector: a step whose largest density exceeds this multiple of ρ0 fails
    /// (dimensionless, > 1), default 1.5 (a 50 % compression in a model built for 1 %).
    pub max_density_ratio: T,
    /// The pressure solver: [`PressureSolver::Wcsph`] (the default, the Tait equation of
    /// state) or [`PressureSolver::Dfsph`] (divergence-free SPH, Bender & Koschier 2015/2017).
    pub pressure_solver: PressureSolver<T>,
}

impl<T: SolverFloat, const D: usize> SolverParams<T, D> {
    /// Water at 1000 kg/m³ with spacing `particle_spacing` (m) and expected maximum speed
    /// `max_speed` (m/s); gravity −9.81 m/s² along the last axis; artificial viscosity α = 0.1;
    /// no-slip walls with water's ν = 1.0e-6 m²/s ([`WallModel::water_no_slip`]); no air drag;
    /// α_free = 0.9, α_iso = 0.35.
    pub fn water(particle_spacing: T, max_speed: T) -> Self {
        let mut g = SVector::<T, D>::zeros();
        g[D - 1] = lit(-9.81);
        SolverParams {
            particle_spacing,
            smoothing_ratio: lit(2.0),
            rest_density: lit(1000.0),
            max_speed,
            density_error: lit(0.01),
            gamma: lit(7.0),
            viscosity: Viscosity::Artificial { alpha: lit(0.1) },
            wall: WallModel::water_no_slip(),
            gravity: g,
            air_drag: None,
            drag_scope: DragScope::AllParticles,
            alpha_free: lit(0.9),
            alpha_iso: lit(0.35),
            cfl_number: lit(0.2),
            force_number: lit(0.25),
            viscous_number: lit(0.125),
            max_dt: lit(0.01),
            max_density_ratio: lit(1.5),
            pressure_solver: PressureSolver::Wcsph,
        }
    }

    /// Support radius h = smoothing_ratio × Δx, m.
    pub fn support_radius(&self) -> T {
        self.smoothing_ratio * self.particle_spacing
    }

    /// Checks every field; the error names the field, its value and the allowed range.
    pub fn validate(&self) -> Result<(), SolverError> {
        if D != 2 && D != 3 {
            return Err(invalid("D", D, "the solver runs in 2 or 3 dimensions"));
        }
        let pos = |name: &'static str, x: T, unit: &str| -> Result<(), SolverError> {
            if x > T::zero() && x.is_finite() {
                Ok(())
            } else {
                Err(invalid(
                    name,
                    to_f64(x),
                    &format!("must be finite and > 0 {unit}"),
                ))
            }
        };
        let unit_interval = |name: &'static str, x: T| -> Result<(), SolverError> {
            if x > T::zero() && x <= T::one() {
                Ok(())
            } else {
                Err(invalid(name, to_f64(x), "must be in (0, 1]"))
            }
        };
        pos("particle_spacing", self.particle_spacing, "m")?;
        let (lo, hi) = (*SMOOTHING_RATIO_RANGE.start(), *SMOOTHING_RATIO_RANGE.end());
        if !(self.smoothing_ratio >= lit(lo) && self.smoothing_ratio <= lit(hi)) {
            return Err(invalid(
                "smoothing_ratio",
                to_f64(self.smoothing_ratio),
                &format!("h/dx must be in [{lo}, {hi}]"),
            ));
        }
        pos("rest_density", self.rest_density, "kg/m^3")?;
        pos("max_speed", self.max_speed, "m/s")?;
        if !(self.density_error > T::zero() && self.density_error < lit(0.5)) {
            return Err(invalid(
                "density_error",
                to_f64(self.density_error),
                "must be in (0, 0.5) (0.01 = 1 %)",
            ));
        }
        if !(self.gamma >= T::one() && self.gamma <= lit(15.0)) {
            return Err(invalid("gamma", to_f64(self.gamma), "must be in [1, 15]"));
        }
        match self.viscosity {
            Viscosity::Artificial { alpha } => {
                if !(alpha >= T::zero() && alpha <= T::one()) {
                    return Err(invalid(
                        "viscosity.alpha",
                        to_f64(alpha),
                        "must be in [0, 1]",
                    ));
                }
            }
            Viscosity::Laplacian { kinematic } => {
                if !(kinematic >= T::zero()) || !kinematic.is_finite() {
                    return Err(invalid(
                        "viscosity.kinematic",
                        to_f64(kinematic),
                        "must be finite and >= 0 m^2/s",
                    ));
                }
            }
        }
        if let WallModel::NoSlip { kinematic } = self.wall
            && (!(kinematic >= T::zero()) || !kinematic.is_finite())
        {
            return Err(invalid(
                "wall.kinematic",
                to_f64(kinematic),
                "must be finite and >= 0 m^2/s",
            ));
        }
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return Err(invalid("gravity", "non-finite", "must be finite (m/s^2)"));
        }
        if let Some(a) = &self.air_drag {
            a.validate()?;
        }
        super::classify::Classifier::new(self.rest_density, self.alpha_free, self.alpha_iso)?;
        unit_interval("cfl_number", self.cfl_number)?;
        unit_interval("force_number", self.force_number)?;
        unit_interval("viscous_number", self.viscous_number)?;
        pos("max_dt", self.max_dt, "s")?;
        if !(self.max_density_ratio > T::one()) || !self.max_density_ratio.is_finite() {
            return Err(invalid(
                "max_density_ratio",
                to_f64(self.max_density_ratio),
                "must be finite and > 1",
            ));
        }
        if let PressureSolver::Dfsph(d) = &self.pressure_solver {
            d.validate()?;
        }
        Ok(())
    }
}
