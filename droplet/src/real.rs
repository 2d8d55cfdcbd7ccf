//! The floating-point type the crate is generic over.

use nalgebra::RealField;

/// A real number type usable for drop states: `f32` or `f64`.
///
/// One trait with a blanket implementation (after splashsurf_lib's `Real`) instead of
/// precision features: every `nalgebra::RealField + Copy` type that is `Send + Sync`
/// qualifies, so two dependents choosing different precisions never clash.
pub trait Real: RealField + Copy + Send + Sync + std::fmt::Debug + 'static {}

impl<T: RealField + Copy + Send + Sync + std::fmt::Debug + 'static> Real for T {}

/// Converts an `f64` constant into `T` (exact for `f64`, rounded for `f32`).
#[inline(always)]
pub(crate) fn lit<T: Real>(x: f64) -> T {
    nalgebra::convert::<f64, T>(x)
}

/// Converts a `T` into `f64` (exact for both `f32` and `f64`).
#[inline(always)]
pub(crate) fn to_f64<T: Real>(x: T) -> f64 {
    x.to_subset().unwrap_or(f64::NAN)
}
