//! Smoothing kernels W(r, h) with compact support radius h (m), for D = 1, 2, 3.
//!
//! Every kernel here is radial, `W(x) = W(|x|)`, vanishes for `r ≥ h` and is
//! normalised so that `∫ W dV = 1` in its dimension `D` (checked by quadrature
//! in `tests/kernels.rs`). `h` is the **support radius** (Müller et al. 2003's
//! convention), not the smoothing length of Monaghan's `2h` convention.
//!
//! | kernel | use in Mukai et al. 2018 | W(r) for r < h | σ_1 | σ_2 | σ_3 |
//! |---|---|---|---|---|---|
//! | [`Poly6`] | W_d, density | σ (h² − r²)³ | 35/(32h⁷) | 4/(πh⁸) | 315/(64πh⁹) |
//! | [`Spiky`] | W_p, pressure gradient | σ (h − r)³ | 2/h⁴ | 10/(πh⁵) | 15/(πh⁶) |
//! | [`Viscosity`] | W_v, viscosity Laplacian | ∇²W = σ_L (h − r) | σ_L = 12/h⁴ | 40/(πh⁵) | 45/(πh⁶) |
//! | [`CubicSpline`] | comparison | σ {6(q³−q²)+1, q ≤ ½; 2(1−q)³} | 4/(3h) | 40/(7πh²) | 8/(πh³) |
//! | [`WendlandC2`] | comparison | σ (1−q)⁴(1+4q) (1D: (1−q)³(1+3q)) | 5/(4h) | 7/(πh²) | 21/(2πh³) |
//!
//! with `q = r/h`. Sources: Müller, Charypar & Gross (2003), "Particle-based fluid
//! simulation for interactive applications", SCA, Eqs. (20)–(22); Monaghan (1992),
//! "Smoothed particle hydrodynamics", ARAA 30, with support h as in SPlisHSPlasH;
//! Wendland (1995) and Dehnen & Aly (2012), MNRAS 425, Table 1.
//! The 1D and 2D constants of the Müller kernels are derived in `docs/sph.md`.

use crate::Real;
use crate::error::{Result, check_dim, check_positive};
use nalgebra::SVector;

/// A radial smoothing kernel with compact support radius `h` (m) in `D` dimensions.
///
/// `w` has units of 1/m^D, `dw_dr` of 1/m^(D+1), `laplacian_w` of 1/m^(D+2).
/// Implementors provide `h`, `w`, `dw_dr` and `d2w_dr2`; the gradient and the
/// Laplacian follow from them (`∇W = W'(r) x/r`, `∇²W = W'' + (D−1) W'/r`).
pub trait Kernel<T: Real, const D: usize>: Send + Sync {
    /// The support radius h (m): `W(r) = 0` for `r ≥ h`.
    fn h(&self) -> T;

    /// The kernel value W(r) (1/m^D) at distance `r ≥ 0` (m).
    fn w(&self, r: T) -> T;

    /// The radial derivative dW/dr (1/m^(D+1)) at `r ≥ 0` (m).
    fn dw_dr(&self, r: T) -> T;

    /// The second radial derivative d²W/dr² (1/m^(D+2)) at `r ≥ 0` (m).
    fn d2w_dr2(&self, r: T) -> T;

    /// The gradient ∇_i W(x_i − x_j) (1/m^(D+1)) with respect to `x_i`, given
    /// `rij = x_i − x_j` (m) and `r = |rij|` (m).
    ///
    /// It equals `W'(r) rij / r`; for a kernel decreasing in `r` it points from
    /// `x_i` towards `x_j`. It is zero for `r ≥ h` and at `r = 0` (where the
    /// direction is undefined and the antisymmetric sums need a zero).
    #[inline(always)]
    fn grad_w(&self, rij: &SVector<T, D>, r: T) -> SVector<T, D> {
        if r > T::zero() && r < self.h() {
            rij * (self.dw_dr(r) / r)
        } else {
            SVector::zeros()
        }
    }

    /// The Laplacian ∇²W (1/m^(D+2)) at distance `r` (m): `W'' + (D−1) W'/r`.
    ///
    /// Zero for `r ≥ h`. At `r = 0` the limit `D W''(0)` is returned for kernels
    /// with `W'(0) = 0`; see each kernel for singular cases.
    #[inline(always)]
    fn laplacian_w(&self, r: T) -> T {
        if r >= self.h() {
            return T::zero();
        }
        let dm1 = T::of_usize(D - 1);
        if r > T::zero() {
            self.d2w_dr2(r) + dm1 * self.dw_dr(r) / r
        } else {
            T::of_usize(D) * self.d2w_dr2(r)
        }
    }
}

/// Validates `h` and `D` and returns h as `T`.
fn validate<T: Real, const D: usize>(h: T) -> Result<T> {
    check_dim(D)?;
    check_positive("h", h)?;
    Ok(h)
}

/// π as `T`.
#[inline(always)]
fn pi<T: Real>() -> T {
    T::pi()
}

/// The poly6 kernel of Müller et al. (2003), Eq. (20): `W = σ (h² − r²)³`.
///
/// The paper's W_d, used for the density summation. Smooth (`W'(0) = 0`), so
/// its Laplacian is finite everywhere; its gradient vanishes at `r = 0`, which
/// is why it is a poor choice for pressure (particles cluster).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Poly6<T, const D: usize> {
    h: T,
    h2: T,
    sigma: T,
}

impl<T: Real, const D: usize> Poly6<T, D> {
    /// A poly6 kernel of support radius `h` (m). Errors unless `h` is finite and
    /// `> 0` and `D` is 1, 2 or 3.
    pub fn new(h: T) -> Result<Self> {
        let h = validate::<T, D>(h)?;
        let sigma = match D {
            1 => T::of(35.0 / 32.0) / h.powi(7),
            2 => T::of(4.0) / (pi::<T>() * h.powi(8)),
            _ => T::of(315.0 / 64.0) / (pi::<T>() * h.powi(9)),
        };
        Ok(Self {
            h,
            h2: h * h,
            sigma,
        })
    }

    /// The normalisation σ (1/m^(D+6)) such that `∫ W dV = 1`.
    pub fn sigma(&self) -> T {
        self.sigma
    }

    /// W from the squared distance `r2 = r²` (m²), which avoids a square root
    /// in the density summation.
    #[inline(always)]
    pub fn w_r2(&self, r2: T) -> T {
        if r2 < self.h2 {
            let d = self.h2 - r2;
            self.sigma * d * d * d
        } else {
            T::zero()
        }
    }
}

impl<T: Real, const D: usize> Kernel<T, D> for Poly6<T, D> {
    #[inline(always)]
    fn h(&self) -> T {
        self.h
    }
    #[inline(always)]
    fn w(&self, r: T) -> T {
        self.w_r2(r * r)
    }
    #[inline(always)]
    fn dw_dr(&self, r: T) -> T {
        if r < self.h {
            let d = self.h2 - r * r;
            -T::of(6.0) * self.sigma * r * d * d
        } else {
            T::zero()
        }
    }
    #[inline(always)]
    fn d2w_dr2(&self, r: T) -> T {
        if r < self.h {
            let r2 = r * r;
            let d = self.h2 - r2;
            self.sigma * (T::of(24.0) * r2 * d - T::of(6.0) * d * d)
        } else {
            T::zero()
        }
    }
}

/// The spiky kernel of Müller et al. (2003), Eq. (21): `W = σ (h − r)³`.
///
/// The paper's W_p, used for the pressure gradient: its gradient does not
/// vanish as `r → 0`, so pressure keeps particles apart. Its Laplacian is
/// singular at `r = 0` in 2D and 3D (returned as −∞ there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spiky<T, const D: usize> {
    h: T,
    sigma: T,
}

impl<T: Real, const D: usize> Spiky<T, D> {
    /// A spiky kernel of support radius `h` (m). Errors unless `h` is finite
    /// and `> 0` and `D` is 1, 2 or 3.
    pub fn new(h: T) -> Result<Self> {
        let h = validate::<T, D>(h)?;
        let sigma = match D {
            1 => T::of(2.0) / h.powi(4),
            2 => T::of(10.0) / (pi::<T>() * h.powi(5)),
            _ => T::of(15.0) / (pi::<T>() * h.powi(6)),
        };
        Ok(Self { h, sigma })
    }

    /// The normalisation σ (1/m^(D+3)) such that `∫ W dV = 1`.
    pub fn sigma(&self) -> T {
        self.sigma
    }
}

impl<T: Real, const D: usize> Kernel<T, D> for Spiky<T, D> {
    #[inline(always)]
    fn h(&self) -> T {
        self.h
    }
    #[inline(always)]
    fn w(&self, r: T) -> T {
        if r < self.h {
            let d = self.h - r;
            self.sigma * d * d * d
        } else {
            T::zero()
        }
    }
    #[inline(always)]
    fn dw_dr(&self, r: T) -> T {
        if r < self.h {
            let d = self.h - r;
            -T::of(3.0) * self.sigma * d * d
        } else {
            T::zero()
        }
    }
    #[inline(always)]
    fn d2w_dr2(&self, r: T) -> T {
        if r < self.h {
            T::of(6.0) * self.sigma * (self.h - r)
        } else {
            T::zero()
        }
    }
    #[inline(always)]
    fn laplacian_w(&self, r: T) -> T {
        if r >= self.h {
            T::zero()
        } else if r > T::zero() || D == 1 {
            let dm1 = T::of_usize(D - 1);
            let d = self.h - r;
            let first = if D == 1 {
                T::zero()
            } else {
                -dm1 * T::of(3.0) * d * d / r
            };
            self.sigma * (T::of(6.0) * d + first)
        } else {
            -T::one() / T::zero()
        }
    }
}

/// The viscosity kernel of Müller et al. (2003), Eq. (22), whose Laplacian is
/// `∇²W = σ_L (h − r) ≥ 0`: the paper's W_v.
///
/// In 3D `W = 15/(2πh³) (−r³/(2h³) + r²/h² + h/(2r) − 1)` and
/// `σ_L = 45/(πh⁶)`. The 2D and 1D versions are the radial functions with
/// `∇²W = σ_L (h − r)`, `W(h) = W'(h) = 0` and `∫ W dV = 1`:
/// 2D `W = σ_L (h r²/4 − r³/9 − 5h³/36 − (h³/6) ln(r/h))`, `σ_L = 40/(πh⁵)`;
/// 1D `W = σ_L (h − r)³/6`, `σ_L = 12/h⁴` (derivation in `docs/sph.md`).
/// W itself is singular at `r = 0` in 2D and 3D (integrably; `w(0)` is +∞):
/// use only its Laplacian, as Müller et al. and the paper do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viscosity<T, const D: usize> {
    h: T,
    /// The Laplacian's normalisation σ_L (1/m^(D+3)).
    sigma_l: T,
}

impl<T: Real, const D: usize> Viscosity<T, D> {
    /// A viscosity kernel of support radius `h` (m). Errors unless `h` is
    /// finite and `> 0` and `D` is 1, 2 or 3.
    pub fn new(h: T) -> Result<Self> {
        let h = validate::<T, D>(h)?;
        let sigma_l = match D {
            1 => T::of(12.0) / h.powi(4),
            2 => T::of(40.0) / (pi::<T>() * h.powi(5)),
            _ => T::of(45.0) / (pi::<T>() * h.powi(6)),
        };
        Ok(Self { h, sigma_l })
    }

    /// The Laplacian's normalisation σ_L (1/m^(D+3), see the table above):
    /// `∇²W = σ_L (h − r)`.
    pub fn sigma_laplacian(&self) -> T {
        self.sigma_l
    }
}

impl<T: Real, const D: usize> Kernel<T, D> for Viscosity<T, D> {
    #[inline(always)]
    fn h(&self) -> T {
        self.h
    }
    fn w(&self, r: T) -> T {
        if r >= self.h {
            return T::zero();
        }
        let h = self.h;
        let s = self.sigma_l;
        match D {
            1 => {
                let d = h - r;
                s * d * d * d / T::of(6.0)
            }
            2 => {
                s * (h * r * r / T::of(4.0)
                    - r * r * r / T::of(9.0)
                    - T::of(5.0 / 36.0) * h * h * h
                    - h * h * h / T::of(6.0) * (r / h).ln())
            }
            _ => {
                // 15/(2πh³) = σ_L h³ / 6.
                let c = s * h * h * h / T::of(6.0);
                let h3 = h * h * h;
                c * (-r * r * r / (T::of(2.0) * h3) + r * r / (h * h) + h / (T::of(2.0) * r)
                    - T::one())
            }
        }
    }
    fn dw_dr(&self, r: T) -> T {
        if r >= self.h {
            return T::zero();
        }
        let h = self.h;
        let s = self.sigma_l;
        match D {
            1 => {
                let d = h - r;
                -s * d * d / T::of(2.0)
            }
            2 => s * (h * r / T::of(2.0) - r * r / T::of(3.0) - h * h * h / (T::of(6.0) * r)),
            _ => {
                let c = s * h * h * h / T::of(6.0);
                let h3 = h * h * h;
                c * (-T::of(3.0) * r * r / (T::of(2.0) * h3) + T::of(2.0) * r / (h * h)
                    - h / (T::of(2.0) * r * r))
            }
        }
    }
    fn d2w_dr2(&self, r: T) -> T {
        if r >= self.h {
            return T::zero();
        }
        let h = self.h;
        let s = self.sigma_l;
        match D {
            1 => s * (h - r),
            2 => {
                s * (h / T::of(2.0) - T::of(2.0) * r / T::of(3.0)
                    + h * h * h / (T::of(6.0) * r * r))
            }
            _ => {
                let c = s * h * h * h / T::of(6.0);
                let h3 = h * h * h;
                c * (-T::of(3.0) * r / h3 + T::of(2.0) / (h * h) + h / (r * r * r))
            }
        }
    }
    /// `∇²W_v = σ_L (h − r)` for `r < h` (the closed form, finite at `r = 0`).
    #[inline(always)]
    fn laplacian_w(&self, r: T) -> T {
        if r < self.h {
            self.sigma_l * (self.h - r)
        } else {
            T::zero()
        }
    }
}

/// The cubic B-spline of Monaghan (1992) with support radius h (q = r/h):
/// `W = σ (6(q³ − q²) + 1)` for `q ≤ ½`, `σ 2(1 − q)³` for `½ < q < 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubicSpline<T, const D: usize> {
    h: T,
    inv_h: T,
    sigma: T,
}

impl<T: Real, const D: usize> CubicSpline<T, D> {
    /// A cubic spline of support radius `h` (m). Errors unless `h` is finite
    /// and `> 0` and `D` is 1, 2 or 3.
    pub fn new(h: T) -> Result<Self> {
        let h = validate::<T, D>(h)?;
        let sigma = match D {
            1 => T::of(4.0 / 3.0) / h,
            2 => T::of(40.0 / 7.0) / (pi::<T>() * h * h),
            _ => T::of(8.0) / (pi::<T>() * h * h * h),
        };
        Ok(Self {
            h,
            inv_h: T::one() / h,
            sigma,
        })
    }

    /// The normalisation σ (1/m^D) such that `∫ W dV = 1`.
    pub fn sigma(&self) -> T {
        self.sigma
    }
}

impl<T: Real, const D: usize> Kernel<T, D> for CubicSpline<T, D> {
    #[inline(always)]
    fn h(&self) -> T {
        self.h
    }
    #[inline(always)]
    fn w(&self, r: T) -> T {
        let q = r * self.inv_h;
        let half = T::of(0.5);
        if q <= half {
            self.sigma * (T::of(6.0) * (q * q * q - q * q) + T::one())
        } else if q < T::one() {
            let d = T::one() - q;
            self.sigma * T::of(2.0) * d * d * d
        } else {
            T::zero()
        }
    }
    #[inline(always)]
    fn dw_dr(&self, r: T) -> T {
        let q = r * self.inv_h;
        let s = self.sigma * self.inv_h;
        if q <= T::of(0.5) {
            s * (T::of(18.0) * q * q - T::of(12.0) * q)
        } else if q < T::one() {
            let d = T::one() - q;
            -s * T::of(6.0) * d * d
        } else {
            T::zero()
        }
    }
    #[inline(always)]
    fn d2w_dr2(&self, r: T) -> T {
        let q = r * self.inv_h;
        let s = self.sigma * self.inv_h * self.inv_h;
        if q <= T::of(0.5) {
            s * (T::of(36.0) * q - T::of(12.0))
        } else if q < T::one() {
            s * T::of(12.0) * (T::one() - q)
        } else {
            T::zero()
        }
    }
}

/// The Wendland C2 kernel (Wendland 1995; Dehnen & Aly 2012) with support
/// radius h (q = r/h): `W = σ (1 − q)⁴ (1 + 4q)` in 2D and 3D,
/// `σ (1 − q)³ (1 + 3q)` in 1D.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WendlandC2<T, const D: usize> {
    h: T,
    inv_h: T,
    sigma: T,
}

impl<T: Real, const D: usize> WendlandC2<T, D> {
    /// A Wendland C2 kernel of support radius `h` (m). Errors unless `h` is
    /// finite and `> 0` and `D` is 1, 2 or 3.
    pub fn new(h: T) -> Result<Self> {
        let h = validate::<T, D>(h)?;
        let sigma = match D {
            1 => T::of(5.0 / 4.0) / h,
            2 => T::of(7.0) / (pi::<T>() * h * h),
            _ => T::of(21.0 / 2.0) / (pi::<T>() * h * h * h),
        };
        Ok(Self {
            h,
            inv_h: T::one() / h,
            sigma,
        })
    }

    /// The normalisation σ (1/m^D) such that `∫ W dV = 1`.
    pub fn sigma(&self) -> T {
        self.sigma
    }
}

impl<T: Real, const D: usize> Kernel<T, D> for WendlandC2<T, D> {
    #[inline(always)]
    fn h(&self) -> T {
        self.h
    }
    #[inline(always)]
    fn w(&self, r: T) -> T {
        let q = r * self.inv_h;
        if q >= T::one() {
            return T::zero();
        }
        let d = T::one() - q;
        if D == 1 {
            self.sigma * d * d * d * (T::one() + T::of(3.0) * q)
        } else {
            self.sigma * d * d * d * d * (T::one() + T::of(4.0) * q)
        }
    }
    #[inline(always)]
    fn dw_dr(&self, r: T) -> T {
        let q = r * self.inv_h;
        if q >= T::one() {
            return T::zero();
        }
        let d = T::one() - q;
        let s = self.sigma * self.inv_h;
        if D == 1 {
            -s * T::of(12.0) * q * d * d
        } else {
            -s * T::of(20.0) * q * d * d * d
        }
    }
    #[inline(always)]
    fn d2w_dr2(&self, r: T) -> T {
        let q = r * self.inv_h;
        if q >= T::one() {
            return T::zero();
        }
        let d = T::one() - q;
        let s = self.sigma * self.inv_h * self.inv_h;
        if D == 1 {
            s * T::of(12.0) * d * (T::of(3.0) * q - T::one())
        } else {
            s * T::of(20.0) * d * d * (T::of(4.0) * q - T::one())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_h_and_dimension_are_rejected() {
        assert!(Poly6::<f64, 3>::new(0.0).is_err());
        assert!(Spiky::<f64, 2>::new(f64::NAN).is_err());
        assert!(matches!(
            WendlandC2::<f64, 4>::new(1.0),
            Err(crate::SphError::UnsupportedDimension { dim: 4 })
        ));
    }

    #[test]
    fn viscosity_closed_form_laplacian_matches_derivatives() {
        let k2 = Viscosity::<f64, 2>::new(1.0).unwrap();
        let k3 = Viscosity::<f64, 3>::new(1.0).unwrap();
        for &r in &[0.1, 0.3, 0.7, 0.95] {
            let l2 = k2.d2w_dr2(r) + k2.dw_dr(r) / r;
            let l3 = k3.d2w_dr2(r) + 2.0 * k3.dw_dr(r) / r;
            assert!((l2 - k2.laplacian_w(r)).abs() < 1e-10 * k2.laplacian_w(r).abs().max(1.0));
            assert!((l3 - k3.laplacian_w(r)).abs() < 1e-10 * k3.laplacian_w(r).abs().max(1.0));
        }
    }
}
