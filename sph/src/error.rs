//! The error type of the crate.

use thiserror::Error;

/// Everything that can go wrong in `waterfall-sph`: invalid parameters are
/// rejected when a kernel, searcher or solver is constructed (naming the field,
/// the value and the allowed range), never turned into a panic or a NaN later.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SphError {
    /// A parameter lies outside its allowed range.
    #[error("invalid parameter `{name}` = {value}: allowed {allowed}")]
    InvalidParameter {
        /// The name of the field or argument.
        name: &'static str,
        /// The value that was passed, formatted.
        value: String,
        /// A human-readable description of the allowed range.
        allowed: &'static str,
    },
    /// The spatial dimension `D` is not supported (only 1, 2 and 3 are).
    #[error("unsupported spatial dimension D = {dim}: allowed 1, 2 or 3")]
    UnsupportedDimension {
        /// The dimension asked for.
        dim: usize,
    },
    /// A particle position is NaN or infinite.
    #[error("non-finite position of particle {index} (field `{field}`)")]
    NonFinitePosition {
        /// The index of the particle in the slice passed.
        index: usize,
        /// Which input slice held it (e.g. `points`, `queries`).
        field: &'static str,
    },
    /// Two slices that must have the same length do not.
    #[error("length mismatch: `{name}` has {got} entries, expected {expected}")]
    LengthMismatch {
        /// The name of the slice.
        name: &'static str,
        /// Its length.
        got: usize,
        /// The length it must have.
        expected: usize,
    },
    /// More particles than a `u32` neighbour index can address.
    #[error("too many particles: {count} (at most {max})")]
    TooManyParticles {
        /// The number of particles passed.
        count: usize,
        /// The largest number supported.
        max: usize,
    },
    /// The KD-tree could not be built.
    #[error("kd-tree construction failed: {0}")]
    KdTree(String),
}

impl SphError {
    /// Shorthand for [`SphError::InvalidParameter`].
    pub fn invalid(
        name: &'static str,
        value: impl std::fmt::Display,
        allowed: &'static str,
    ) -> Self {
        SphError::InvalidParameter {
            name,
            value: value.to_string(),
            allowed,
        }
    }
}

/// The result type of the crate.
pub type Result<T, E = SphError> = std::result::Result<T, E>;

/// Checks that a length `h` (m) is finite and strictly positive.
pub(crate) fn check_positive<T: crate::Real>(name: &'static str, h: T) -> Result<()> {
    let v = h.to_f64();
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SphError::invalid(name, v, "finite and > 0"))
    }
}

/// Checks that a parameter is finite and `≥ 0`.
pub(crate) fn check_non_negative<T: crate::Real>(name: &'static str, x: T) -> Result<()> {
    let v = x.to_f64();
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(SphError::invalid(name, v, "finite and >= 0"))
    }
}

/// Checks that `D` is 1, 2 or 3.
pub(crate) fn check_dim(dim: usize) -> Result<()> {
    if (1..=3).contains(&dim) {
        Ok(())
    } else {
        Err(SphError::UnsupportedDimension { dim })
    }
}
