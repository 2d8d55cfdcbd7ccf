//! Errors: every bad input is refused where it enters, naming the field, its value and the
//! allowed range.

use thiserror::Error;

/// What can go wrong when building or stepping drops.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DropletError {
    /// A parameter or a drop attribute is out of its physical range (zero, negative, NaN,
    /// infinite, or an air density at or above the drop's).
    #[error("invalid {field} = {value:e}: allowed range is {allowed}")]
    InvalidParameter {
        /// Which quantity, with its unit (for example `"diameter (m)"`).
        field: &'static str,
        /// The value that was given, in the field's SI unit.
        value: f64,
        /// The allowed range, in words.
        allowed: String,
    },
    /// A drop's velocity or position became NaN or infinite during a step: the integrator is
    /// unstable at this step (explicit Euler needs dt < 2τ, see
    /// [`crate::Model::relaxation_time`]).
    #[error(
        "drop state became non-finite with {integrator} at dt = {dt:e} s for diameter {diameter:e} m: explicit Euler needs dt < 2 tau (Model::relaxation_time); use ImplicitEuler or ExponentialMidpoint"
    )]
    Unstable {
        /// The integrator's name.
        integrator: &'static str,
        /// The time step (s).
        dt: f64,
        /// The drop's diameter (m).
        diameter: f64,
    },
    /// The terminal-velocity root solve found no bracket: the drag law's force never balances
    /// gravity below the given speed (m/s).
    #[error(
        "no terminal velocity below {max_speed:e} m/s for diameter {diameter:e} m: the drag law never balances gravity"
    )]
    NoTerminalVelocity {
        /// Drop diameter (m).
        diameter: f64,
        /// Largest speed tried (m/s).
        max_speed: f64,
    },
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), DropletError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DropletError::InvalidParameter {
            field,
            value,
            allowed: "finite and > 0".into(),
        })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<(), DropletError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(DropletError::InvalidParameter {
            field,
            value,
            allowed: "finite".into(),
        })
    }
}

/// Checks an air density against the drop (liquid) density: `0 < rho_a < rho_p`.
pub(crate) fn air_density(field: &'static str, rho_a: f64, rho_p: f64) -> Result<(), DropletError> {
    if rho_a.is_finite() && rho_a > 0.0 && rho_a < rho_p {
        Ok(())
    } else {
        Err(DropletError::InvalidParameter {
            field,
            value: rho_a,
            allowed: format!("finite, > 0 and < the drop density {rho_p} kg/m^3"),
        })
    }
}
