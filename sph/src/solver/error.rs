//! Errors of the solver: invalid parameters at construction, and stability failures at run time.

use std::fmt;

/// A stability limit on the time step of an explicit weakly compressible SPH solver.
///
/// The limits are those of Monaghan (1992) and Morris, Fox & Zhu (1997) as used by
/// SPlisHSPlasH and most WCSPH codes; the constants are parameters of
/// [`SolverParams`](super::SolverParams).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StabilityLimit {
    /// Courant–Friedrichs–Lewy: `dt ≤ C_cfl h / (c + v_max)`.
    Cfl,
    /// Viscous diffusion: `dt ≤ C_visc h² / ν` (ν in m²/s).
    Viscous,
    /// Body force: `dt ≤ C_force sqrt(h / |a|_max)`.
    Force,
    /// No time-step limit was exceeded: the state failed a blow-up check anyway.
    None,
}

impl fmt::Display for StabilityLimit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            StabilityLimit::Cfl => "CFL limit dt <= C_cfl h / (c + v_max)",
            StabilityLimit::Viscous => "viscous limit dt <= C_visc h^2 / nu",
            StabilityLimit::Force => "force limit dt <= C_force sqrt(h / |a|_max)",
            StabilityLimit::None => "no time-step limit (adaptive step)",
        };
        f.write_str(s)
    }
}

/// Errors returned by the solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    /// A parameter is outside its allowed range.
    #[error("invalid parameter `{field}` = {value}: {allowed}")]
    InvalidParameter {
        /// The parameter's name, as spelled in the parameter struct.
        field: &'static str,
        /// The value given, formatted.
        value: String,
        /// The allowed range or the rule broken.
        allowed: String,
    },
    /// The scene cannot be built (no fluid, a block outside the domain, ...).
    #[error("invalid scene: {0}")]
    InvalidScene(String),
    /// A step produced a state that failed a blow-up check (non-finite values, density ratio,
    /// Mach number). The state of the step is discarded: the solver keeps the last good state.
    #[error(
        "unstable step at t = {time} s with dt = {dt} s: {detector}; violated limit: {limit} \
         (allowed dt = {allowed_dt} s; h = {h} m, c = {sound_speed} m/s, v_max = {max_speed} m/s, \
         |a|_max = {max_accel} m/s^2)"
    )]
    Unstable {
        /// The time-step limit the step exceeded ([`StabilityLimit::None`] if none).
        limit: StabilityLimit,
        /// Time at the start of the failed step, s.
        time: f64,
        /// The step taken, s.
        dt: f64,
        /// The most restrictive limit's allowed step, s.
        allowed_dt: f64,
        /// Kernel support radius h, m.
        h: f64,
        /// Numerical speed of sound c, m/s.
        sound_speed: f64,
        /// Largest particle speed at the start of the step, m/s.
        max_speed: f64,
        /// Largest particle acceleration at the start of the step, m/s².
        max_accel: f64,
        /// Which blow-up check fired, with its value.
        detector: String,
    },
    /// A step was requested after an earlier step failed.
    #[error("the solver stopped after an earlier unstable step")]
    Stopped,
}

/// Shorthand for an invalid-parameter error.
pub(crate) fn invalid(field: &'static str, value: impl fmt::Display, allowed: &str) -> SolverError {
    SolverError::InvalidParameter {
        field,
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}
