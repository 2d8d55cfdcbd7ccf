//! The floating-point type of the crate: one [`Real`] trait for `f32` and `f64`.
//!
//! After `splashsurf_lib`: a single trait with a blanket implementation instead
//! of `f32`/`f64` Cargo features, so two dependents choosing different
//! precisions never clash.

use nalgebra::RealField;

/// A real number the SPH code can compute with: `f32` or `f64`.
///
/// It is [`nalgebra::RealField`] (so `sqrt`, `abs`, `floor`, `max`, `pi`, …
/// come from there) plus `Copy + Send + Sync + 'static`. It deliberately does
/// **not** require `num_traits::Float` as a supertrait as well: with both in
/// the bounds every call such as `x.sqrt()` becomes ambiguous in generic code.
/// The conversions that `Float` would give are the two methods below.
///
/// A blanket implementation covers every type that satisfies the bounds.
pub trait Real: RealField + Copy + Default + Send + Sync + 'static {
    /// Converts an `f64` literal or parameter into `Self` (rounding for `f32`).
    #[inline(always)]
    fn of(x: f64) -> Self {
        nalgebra::convert::<f64, Self>(x)
    }

    /// Converts `self` into an `f64` (exact for `f32` and `f64`).
    #[inline(always)]
    fn to_f64(self) -> f64 {
        nalgebra::try_convert::<Self, f64>(self).unwrap_or(f64::NAN)
    }

    /// Converts a count or index into `Self`.
    #[inline(always)]
    fn of_usize(n: usize) -> Self {
        Self::of(n as f64)
    }
}

impl<T> Real for T where T: RealField + Copy + Default + Send + Sync + 'static {}

#[cfg(test)]
mod tests {
    use super::Real;

    #[test]
    fn conversions_round_trip() {
        assert_eq!(f64::of(0.25), 0.25);
        assert_eq!(f32::of(0.25), 0.25f32);
        assert_eq!(0.5f32.to_f64(), 0.5);
        assert_eq!(f64::of_usize(7), 7.0);
    }
}
