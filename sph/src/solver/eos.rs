//! The Tait equation of state of weakly compressible SPH (Monaghan 1994; Becker & Teschner 2007).

use super::error::{SolverError, invalid};
use super::float::{SolverFloat, lit, to_f64};

/// Tait equation of state `p = B ((ρ/ρ0)^γ − 1)` with `B = ρ0 c² / γ`.
///
/// The speed of sound c is numerical, not physical: it is chosen from the largest expected flow
/// speed so that the density error stays within a bound η, `c = v_max / sqrt(η)` (Monaghan 1994:
/// the relative density variation scales like the Mach number squared, `|Δρ|/ρ0 ≈ (v/c)²`).
/// Negative pressures are clamped to zero ([`TaitEos::pressure`]), the usual cure of the tensile
/// instability at a free surface where the summed density falls below ρ0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaitEos<T> {
    /// Rest density ρ0, kg/m³ (kg/m² in 2D).
    pub rest_density: T,
    /// Numerical speed of sound c, m/s.
    pub sound_speed: T,
    /// Exponent γ (dimensionless), 7 for water.
    pub gamma: T,
    /// Stiffness B = ρ0 c²/γ, Pa (N/m in 2D).
    pub stiffness: T,
}

impl<T: SolverFloat> TaitEos<T> {
    /// The equation of state for rest density `rest_density` (kg/m³), exponent `gamma`, and a
    /// sound speed chosen from the expected maximum speed `max_speed` (m/s) and the allowed
    /// relative density error `density_error` (dimensionless, e.g. 0.01 for 1 %):
    /// `c = max_speed / sqrt(density_error)`.
    pub fn from_max_speed(
        rest_density: T,
        max_speed: T,
        density_error: T,
        gamma: T,
    ) -> Result<Self, SolverError> {
        if !(rest_density > T::zero()) || !rest_density.is_finite() {
            return Err(invalid(
                "rest_density",
                to_f64(rest_density),
                "must be finite and > 0 kg/m^3",
            ));
        }
        if !(max_speed > T::zero()) || !max_speed.is_finite() {
            return Err(invalid(
                "max_speed",
                to_f64(max_speed),
                "must be finite and > 0 m/s",
            ));
        }
        if !(density_error > T::zero() && density_error < lit(0.5)) {
            return Err(invalid(
                "density_error",
                to_f64(density_error),
                "must be in (0, 0.5) (a fraction: 0.01 = 1 %)",
            ));
        }
        if !(gamma >= T::one() && gamma <= lit(15.0)) {
            return Err(invalid("gamma", to_f64(gamma), "must be in [1, 15]"));
        }
        let c = max_speed / density_error.sqrt();
        Ok(TaitEos {
            rest_density,
            sound_speed: c,
            gamma,
            stiffness: rest_density * c * c / gamma,
        })
    }

    /// (ρ/ρ0)^γ; for water's γ = 7 by three multiplications, x⁷ = x·x²·x⁴ (within 2 ulp of
    /// `powf`, and several times cheaper).
    #[inline(always)]
    fn power(&self, rho: T) -> T {
        let x = rho / self.rest_density;
        if self.gamma == lit(7.0) {
            let x2 = x * x;
            x * x2 * (x2 * x2)
        } else {
            x.powf(self.gamma)
        }
    }

    /// Pressure p(ρ) = max(0, B((ρ/ρ0)^γ − 1)), Pa, for density `rho` in kg/m³.
    #[inline]
    pub fn pressure(&self, rho: T) -> T {
        let p = self.stiffness * (self.power(rho) - T::one());
        if p > T::zero() { p } else { T::zero() }
    }

    /// Pressure without the clamp at zero, Pa (the Tait curve itself).
    #[inline]
    pub fn pressure_unclamped(&self, rho: T) -> T {
        self.stiffness * (self.power(rho) - T::one())
    }

    /// Density for a given (non-negative) pressure `p` in Pa: the inverse of the Tait curve.
    pub fn density(&self, p: T) -> T {
        self.rest_density * (p / self.stiffness + T::one()).powf(T::one() / self.gamma)
    }
}
