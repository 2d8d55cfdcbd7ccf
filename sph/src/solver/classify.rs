//! Classification of water-stream particles by density, Eqs. (1)–(3) of Mukai et al. (2018).

use super::error::{SolverError, invalid};
use super::float::{SolverFloat, to_f64};

/// The three kinds of water-stream particle of the paper's Fig. 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum ParticleClass {
    /// Inside the stream: ρ ≥ ρ_free = α_free ρ0.
    MainStream = 0,
    /// At the surface of the stream: ρ_iso ≤ ρ < ρ_free.
    FreeSurface = 1,
    /// Detached from the stream: ρ < ρ_iso = α_iso ρ0 (few or no neighbours).
    Isolated = 2,
}

/// The density thresholds of Eqs. (1)–(2): `ρ_free = α_free ρ0`, `ρ_iso = α_iso ρ0`, with
/// Eq. (3), `0 < α_iso < α_free < 1`, checked at construction.
///
/// A particle whose summed density (poly6, including the boundary contribution) is
/// `ρ ≥ α_free ρ0` is [`ParticleClass::MainStream`], `α_iso ρ0 ≤ ρ < α_free ρ0` is
/// [`ParticleClass::FreeSurface`], `ρ < α_iso ρ0` is [`ParticleClass::Isolated`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Classifier<T> {
    /// ρ_free = α_free ρ0, kg/m³.
    pub rho_free: T,
    /// ρ_iso = α_iso ρ0, kg/m³.
    pub rho_iso: T,
}

impl<T: SolverFloat> Classifier<T> {
    /// Thresholds for rest density `rho0` (kg/m³) and ratios α_free, α_iso (dimensionless).
    pub fn new(rho0: T, alpha_free: T, alpha_iso: T) -> Result<Self, SolverError> {
        if !(alpha_iso > T::zero() && alpha_iso < T::one()) {
            return Err(invalid(
                "alpha_iso",
                to_f64(alpha_iso),
                "Eq. (3): must satisfy 0 < alpha_iso < alpha_free < 1",
            ));
        }
        if !(alpha_free > alpha_iso && alpha_free < T::one()) {
            return Err(invalid(
                "alpha_free",
                to_f64(alpha_free),
                &format!(
                    "Eq. (3): must satisfy 0 < alpha_iso ({}) < alpha_free < 1",
                    to_f64(alpha_iso)
                ),
            ));
        }
        Ok(Classifier {
            rho_free: alpha_free * rho0,
            rho_iso: alpha_iso * rho0,
        })
    }

    /// The class of a particle of density `rho` (kg/m³).
    #[inline]
    pub fn classify(&self, rho: T) -> ParticleClass {
        if rho >= self.rho_free {
            ParticleClass::MainStream
        } else if rho >= self.rho_iso {
            ParticleClass::FreeSurface
        } else {
            ParticleClass::Isolated
        }
    }
}
