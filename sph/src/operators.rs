//! The SPH operators of Eqs. (6)–(8) of Mukai et al. (2018), with the
//! consistent and conservative variants used in practice.
//!
//! All operators take the particle set as [`Particles`] (positions x (m),
//! masses m (kg), densities ρ (kg/m³)), a [`NeighbourList`] (self included,
//! see [`crate::neighbours`]), a [`Kernel`] and a field φ, and return one value
//! per particle, computed in parallel. `V_j = m_j/ρ_j` (m^D) is the volume of
//! particle j, `x_ij = x_i − x_j` and `∇W_ij = ∇_i W(x_ij)`.
//!
//! | function | formula | source |
//! |---|---|---|
//! | [`interpolate`] | Σ V_j φ_j W_ij | Eq. (6) |
//! | [`gradient_eq7`] | Σ V_j φ_j ∇W_ij | Eq. (7), as printed |
//! | [`gradient_difference`] | Σ V_j (φ_j − φ_i) ∇W_ij | Monaghan (1992), Eq. (2.9) / Price (2012) |
//! | [`gradient_corrected`] | L_i Σ V_j (φ_j − φ_i) ∇W_ij, L_i = (Σ V_j ∇W_ij ⊗ (x_j − x_i))⁻¹ | Bonet & Lok (1999) |
//! | [`gradient_symmetric`] | ρ_i Σ m_j (φ_i/ρ_i² + φ_j/ρ_j²) ∇W_ij | Monaghan (1992), Eq. (3.3) |
//! | [`laplacian_eq8`] | Σ V_j (φ_j − φ_i) (x_j − x_i)/\|x_j − x_i\| · ∇W_ij | Eq. (8), as printed (see Errata) |
//! | [`laplacian_brookshaw`] | 2 Σ V_j (φ_i − φ_j) x_ij·∇W_ij / (\|x_ij\|² + η²), η = 0.01h | Brookshaw (1985), Monaghan (2005) |
//! | [`laplacian_muller`] | Σ V_j (φ_j − φ_i) ∇²W_ij | Müller et al. (2003), Eq. (14) |
//!
//! The forces of the momentum equation (5) in their momentum-conserving
//! (pairwise antisymmetric) forms are [`pressure_accelerations`],
//! [`viscosity_accelerations_morris`] and [`viscosity_accelerations_muller`].
//!
//! **Eq. (8) as printed is not a Laplacian**: it has the units of φ/m, and on a
//! regular lattice it scales like h ∇²φ (it tends to zero as h → 0 instead of
//! converging to ∇²φ); near a free surface it picks up the first derivative.
//! It lacks the factor `2/|x_ij|`. See `docs/sph.md`, "Errata", and the test
//! `eq8_as_printed_scales_like_h_not_laplacian` in `tests/operators.rs`.

use crate::kernels::Kernel;
use crate::neighbours::NeighbourList;
use crate::{Real, Result, SphError};
use nalgebra::{SMatrix, SVector};
use num_traits::Zero;
use rayon::prelude::*;
use std::ops::{Add, AddAssign, Mul, Sub};

/// The ratio η/h of the Brookshaw regularisation `η = 0.01 h` (Monaghan 2005).
pub const BROOKSHAW_ETA_OVER_H: f64 = 0.01;

/// A field value that the operators can sum: a scalar `T` or a vector
/// `SVector<T, D>` (e.g. a velocity, m/s).
pub trait Field<T>:
    Copy
    + Send
    + Sync
    + Zero
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<T, Output = Self>
    + AddAssign
{
}

impl<T, F> Field<T> for F where
    F: Copy
        + Send
        + Sync
        + Zero
        + Add<Output = F>
        + Sub<Output = F>
        + Mul<T, Output = F>
        + AddAssign
{
}

/// A read-only view of a particle set: positions (m), masses (kg) and
/// densities (kg/m³), all of one length.
#[derive(Debug, Clone, Copy)]
pub struct Particles<'a, T: Real, const D: usize> {
    /// Positions x_i (m).
    pub x: &'a [SVector<T, D>],
    /// Masses m_i (kg).
    pub m: &'a [T],
    /// Densities ρ_i (kg/m³), each > 0.
    pub rho: &'a [T],
}

impl<'a, T: Real, const D: usize> Particles<'a, T, D> {
    /// A view of `x` (m), `m` (kg) and `rho` (kg/m³). Errors when the lengths
    /// differ or a density is not finite and positive.
    pub fn new(x: &'a [SVector<T, D>], m: &'a [T], rho: &'a [T]) -> Result<Self> {
        for (name, len) in [("m", m.len()), ("rho", rho.len())] {
            if len != x.len() {
                return Err(SphError::LengthMismatch {
                    name,
                    got: len,
                    expected: x.len(),
                });
            }
        }
        if let Some(bad) = rho
            .iter()
            .find(|r| !(r.to_f64() > 0.0 && r.to_f64().is_finite()))
        {
            return Err(SphError::invalid(
                "rho",
                bad.to_f64(),
                "finite and > 0 kg/m^3",
            ));
        }
        Ok(Self { x, m, rho })
    }

    /// The number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The volume V_i = m_i/ρ_i (m^D).
    #[inline(always)]
    pub fn volume(&self, i: usize) -> T {
        self.m[i] / self.rho[i]
    }
}

/// Checks the lengths of the neighbour list and of a field.
fn check<T: Real, const D: usize>(
    p: &Particles<'_, T, D>,
    nl: &NeighbourList,
    field_len: usize,
) -> Result<()> {
    if nl.len() != p.len() {
        return Err(SphError::LengthMismatch {
            name: "neighbour list",
            got: nl.len(),
            expected: p.len(),
        });
    }
    if field_len != p.len() {
        return Err(SphError::LengthMismatch {
            name: "phi",
            got: field_len,
            expected: p.len(),
        });
    }
    Ok(())
}

/// Sums `f(i, j, x_ij, r)` over the neighbours of every particle `i`, in parallel.
fn pair_sum<T, F, const D: usize, G>(p: &Particles<'_, T, D>, nl: &NeighbourList, f: G) -> Vec<F>
where
    T: Real,
    F: Send + Zero + AddAssign,
    G: Fn(usize, usize, &SVector<T, D>, T) -> F + Sync,
{
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let xi = p.x[i];
            let mut acc = F::zero();
            for &j in nl.neighbours(i) {
                let j = j as usize;
                let xij = xi - p.x[j];
                let r = xij.norm();
                acc += f(i, j, &xij, r);
            }
            acc
        })
        .collect()
}

/// The SPH interpolant of Eq. (6): `φ(x_i) = Σ_j m_j φ_j/ρ_j W(x_i − x_j)`
/// (units of φ). Errors on length mismatches.
pub fn interpolate<T: Real, F: Field<T>, K: Kernel<T, D>, const D: usize>(
    p: &Particles<'_, T, D>,
    nl: &NeighbourList,
    kernel: &K,
    phi: &[F],
) -> Result<Vec<F>> {
    check(p, nl, phi.len())?;
    Ok(pair_sum(p, nl, |_, j, _, r| {
        phi[j] * (p.volume(j) * kernel.w(r))
    }))
}

/// The gradient of Eq. (7) as printed: `∇φ_i = Σ_j m_j φ_j/ρ_j ∇W_ij`
/// (units of φ/m).
///
/// Not zero for a constant field where the neighbourhood is incomplete
/// (surfaces) or irregular; prefer [`gradient_difference`] or [`gradient_symmetric`].
pub fn gradient_eq7<T: Real, K: Kernel<T, D>, const D: usize>(
    p: &Particles<'_, T, D>,
    nl: &NeighbourList,
    kernel: &K,
    phi: &[T],
) -> Result<Vec<SVector<T, D>>> {
    check(p, nl, phi.len())?;
    Ok(pair_sum(p, nl, |_, j, xij, r| {
        kernel.grad_w(xij, r) * (p.volume(j) * phi[j])
    }))
}

/// The difference form of the gradient: `∇φ_i = Σ_j m_j/ρ_j (φ_j − φ_i) ∇W_ij`
/// (units of φ/m). Zero for a constant field on any particle distribution.
pub fn gradient_difference<T: Real, K: Kernel<T, D>, const D: usize>(
    p: &Particles<'_, T, D>,
    nl: &NeighbourList,
    kernel: &K,
    phi: &[T],
) -> Result<Vec<SVector<T, D>>> {
    check(p, nl, phi.len())?;
    Ok(pair_sum(p, nl, |i, j, xij, r| {
        kernel.grad_w(xij, r) * (p.volume(j) * (phi[j] - phi[i]))
    }))
}

/// The corrected difference gradient of Bonet & Lok (1999):
/// `∇φ_i = L_i Σ_j V_j (φ_j − φ_i) ∇W_ij` with
/// `L_i = (Σ_j V_j ∇W_ij ⊗ (x_j − x_i))⁻¹` (units of φ/m).
///
/// Exact for linear fields on any distribution where `L_i` exists; where the
/// correction matrix is singular (fewer than D + 1 non-coplanar neighbours,
/// e.g. an isolated particle) the uncorrected difference form is returned.
pub fn gradient_corrected<T: Real, K: Kernel<T, D>, const D: usize>(
    p: &Particles<'_, T, D>,
    nl: &NeighbourList,
    kernel: &K,
    phi: &[T],
) -> Result<Vec<SVector<T, D>>> {
    check(p, nl, phi.len())?;
    Ok((0..p.len())
        .into_par_iter()
        .map(|i| {
            let xi = p.x[i];
            let mut b = SMatrix::<T, D, D>::zeros();
            let mut g = SVector::<T, D>::zeros();
            for &j in nl.neighbours(i) {
                let j = j as usize;
                let xij = xi - p.x[j];
                let r = xij.norm();
                let gw = kernel.grad_w(&xij, r) * p.volume(j);
                b -= gw * xij.transpose();
                g += gw * (phi[j] - phi[i]);
            }
            match b.try_inverse() {
                Some(l) if l.iter().all(|v| v.to_f64().is_finite()) => l * g,
                _ => g,
            }
        })
        .collect())
}

/// The symmetric (momentum-conserving) gradient:
/// `∇φ_i = ρ_i Σ_j m_j (φ_i/ρ_i² + φ_j/ρ_j²) ∇W_ij` (units of φ/m).
///
/// With φ = p it gives the pairwise antisymmetric pressure force of
/// [`pressure_accelerations`]. Not zero for a constant field (an O(1)
/// discretisation error that pushes particles towards regular order).
pub fn gradient_symmetric<T: Real, K: Kernel<T, D>, const D: usize>(
    p: &Particles<'_, T, D>,
    nl: &NeighbourList,
    kernel: &K,
    phi: &[T],
) -> Result<Vec<SVector<T, D>>> {
    check(p, nl, phi.len())?;
    Ok(pair_sum(p, nl, |i, j, xij, r| {
        let (ri, rj) = (p.rho[i], p.rho[j]);
        kernel.grad_w(xij, r) * (ri * p.m[j] * (phi[i] / (ri * ri) + phi[j] / (rj * rj)))
    }))
}

/// Eq. (8) exactly as printed:
/// `Σ_j m_j (φ_j − φ_i)/ρ_j · (x_j − x_i)/|x_j − x_i| · ∇W(x_i − x_j)`.
///
/// **Erratum**: this has units of φ/m (not φ/m²) and is not a Laplacian; on a
/// regular lattice it equals `c(h/Δx) · h · ∇²φ` to leading order, so it tends to
/// zero as h → 0 (see `docs/sph.md`). Kept to document the erratum; use
/// [`laplacian_brookshaw`]. Self pairs (`r = 0`) contribute nothing.
pub fn laplacian_eq8<T: Real, F: Field<T>, K: Kernel<T, D>, const D: usize>(
    p: &Particles<'_, T, D>,
    nl: &NeighbourList,
    kernel: &K,
    phi: &[F],
) -> Result<Vec<F>> {
    check(p, nl, phi.len())?;
    Ok(pair_sum(p, nl, |i, j, xij, r| {
        if r > T::zero() {
            // (x_j − x_i)/|x_j − x_i| = −x_ij/r.
            let proj = -(xij.dot(&kernel.grad_w(xij, r))) / r;
            (phi[j] - phi[i]) * (p.volume(j) * proj)
        } else {
            F::zero()
        }
    }))
}

/// The Brookshaw (1985) / Monaghan (2005) Laplacian:
/// `∇²φ_i = 2 Σ_j V_j (φ_i − φ_j) x_ij·∇W_ij / (|x_ij|² + η²)`, `η = 0.01 h`
/// (units of φ/m²).
///
/// Since `x_ij·∇W_ij = r W'(r) ≤ 0`, a field with a minimum at i gives a
/// positive value: the sign of +∇². Second order on a regular lattice up to the
/// lattice error of the kernel's second moment.
pub fn laplacian_brookshaw<T: Real, F: Field<T>, K: Kernel<T, D>, const D: usize>(
    p: &Particles<'_, T, D>,
    nl: &NeighbourList,
    kernel: &K,
    phi: &[F],
) -> Result<Vec<F>> {
    check(p, nl, phi.len())?;
    let eta = T::of(BROOKSHAW_ETA_OVER_H) * kernel.h();
    let eta2 = eta * eta;
    let two = T::of(2.0);
    Ok(pair_sum(p, nl, |i, j, xij, r| {
        let s = xij.dot(&kernel.grad_w(xij, r)) / (r * r + eta2);
        (phi[i] - phi[j]) * (two * p.volume(j) * s)
    }))
}

/// Müller et al.'s (2003) Laplacian with the viscosity kernel's ∇²W:
/// `∇²φ_i = Σ_j V_j (φ_j − φ_i) ∇²W_ij` (units of φ/m²).
///
/// Known to be inaccurate (it is not consistent: the kernel's second moment
/// is wrong); measured in `tests/operators.rs`.
pub fn laplacian_muller<T: Real, F: Field<T>, K: Kernel<T, D>, const D: usize>(
    p: &Particles<'_, T, D>,
    nl: &NeighbourList,
    kernel: &K,
    phi: &[F],
) -> Result<Vec<F>> {
    check(p, nl, phi.len())?;
    Ok(pair_sum(p, nl, |i, j, _, r| {
        (phi[j] - phi[i]) * (p.volume(j) * kernel.laplacian_w(r))
    }))
}

/// The symmetric pressure acceleration of Eq. (5)'s `−∇p/ρ`:
/// `a_i = −Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij` (m/s², p in Pa).
///
/// Pairwise antisymmetric (`m_i a_ij = −m_j a_ji`), so it conserves linear
/// momentum exactly; with a positive pressure it pushes pairs apart.
pub fn pressure_accelerations<T: Real, K: Kernel<T, D>, const D: usize>(
    p: &Particles<'_, T, D>,
    nl: &NeighbourList,
    kernel: &K,
    pressure: &[T],
) -> Result<Vec<SVector<T, D>>> {
    check(p, nl, pressure.len())?;
    Ok(pair_sum(p, nl, |i, j, xij, r| {
        let (ri, rj) = (p.rho[i], p.rho[j]);
        kernel.grad_w(xij, r) * (-p.m[j] * (pressure[i] / (ri * ri) + pressure[j] / (rj * rj)))
    }))
}

/// The viscous acceleration `ν∇²u` of Eq. (5) in the momentum-conserving form
/// of Morris, Fox & Zhu (1997) with Brookshaw's Laplacian:
/// `a_i = Σ_j m_j ν (ρ_i + ρ_j)/(ρ_i ρ_j) (x_ij·∇W_ij)/(|x_ij|² + η²) (u_i − u_j)`
/// (m/s², ν the kinematic viscosity in m²/s, u in m/s, η = 0.01h).
///
/// For uniform density it equals `ν` times [`laplacian_brookshaw`] of u.
pub fn viscosity_accelerations_morris<T: Real, K: Kernel<T, D>, const D: usize>(
    p: &Particles<'_, T, D>,
    nl: &NeighbourList,
    kernel: &K,
    nu: T,
    u: &[SVector<T, D>],
) -> Result<Vec<SVector<T, D>>> {
    check(p, nl, u.len())?;
    crate::error::check_non_negative("nu", nu)?;
    let eta = T::of(BROOKSHAW_ETA_OVER_H) * kernel.h();
    let eta2 = eta * eta;
    Ok(pair_sum(p, nl, |i, j, xij, r| {
        let (ri, rj) = (p.rho[i], p.rho[j]);
        let s = xij.dot(&kernel.grad_w(xij, r)) / (r * r + eta2);
        (u[i] - u[j]) * (p.m[j] * nu * (ri + rj) / (ri * rj) * s)
    }))
}

/// Müller et al.'s (2003) viscous acceleration with the viscosity kernel:
/// `a_i = (μ/ρ_i) Σ_j m_j (u_j − u_i)/ρ_j ∇²W_v(r_ij)` (m/s², μ the dynamic
/// viscosity in Pa·s, u in m/s). Pairwise antisymmetric: conserves momentum.
pub fn viscosity_accelerations_muller<T: Real, K: Kernel<T, D>, const D: usize>(
    p: &Particles<'_, T, D>,
    nl: &NeighbourList,
    kernel: &K,
    mu: T,
    u: &[SVector<T, D>],
) -> Result<Vec<SVector<T, D>>> {
    check(p, nl, u.len())?;
    crate::error::check_non_negative("mu", mu)?;
    Ok(pair_sum(p, nl, |i, j, _, r| {
        (u[j] - u[i]) * (mu / p.rho[i] * p.volume(j) * kernel.laplacian_w(r))
    }))
}
