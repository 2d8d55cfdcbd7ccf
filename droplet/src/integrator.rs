//! Time integrators for Eq. (11).
//!
//! Write the slip w = u_p − u_a. In air of uniform velocity the equation of motion is
//! dw/dt = g' − k(|w|) w with g' = (1 − ρ_a/ρ_p) g and the drag rate k of [`crate::drag`].
//! Its linearisation decays at the rate λ = 1/τ of [`crate::Model::relaxation_time`]; a 10 µm
//! water drop has τ ≈ 0.3 ms, a 1 mm drop τ ≈ 0.2 s, while a scene steps in milliseconds.
//!
//! | integrator | order | stability | at dt ≫ τ |
//! |---|---|---|---|
//! | [`Integrator::ExplicitEuler`] | 1 | dt < 2τ | diverges (the baseline that fails) |
//! | [`Integrator::ImplicitEuler`] | 1 | every dt (L-stable) | lands on terminal velocity, monotone, never overshoots |
//! | [`Integrator::ExponentialMidpoint`] | 2 | every dt | exact for a frozen drag rate (Stokes drops at any dt); with a nonlinear law it overshoots v_t by at most ≈ 3τ/dt on the first step from rest, then lands on it |

use nalgebra::Vector3;

use crate::air::AirField;
use crate::drag::{DragLaw, DragScales, dispatch};
use crate::error::{DropletError, positive};
use crate::model::Model;
use crate::real::{Real, lit, to_f64};

/// A time integrator for the drops' equation of motion (see the [module](self) docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Explicit (forward) Euler: v ← v + dt a(x, v), x ← x + dt v_old. First order; unstable
    /// for dt > 2τ. Kept as the baseline that fails.
    ExplicitEuler,
    /// Drag-implicit (backward) Euler: w_{n+1} = w_n + dt (g' − k(|w_{n+1}|) w_{n+1}) with the air
    /// sampled at x_n, solved exactly (w_{n+1} is parallel to w_n + dt g', leaving one scalar
    /// equation for its length: closed form for constant and Stokes drag, safeguarded Newton
    /// otherwise); then x ← x + dt v_{n+1}. First order, L-stable, and monotone: a drop released
    /// from rest approaches its terminal speed from below.
    ImplicitEuler,
    /// Exponential midpoint (a Magnus-type integrator for quasilinear problems, González,
    /// Ostermann & Thalhammer 2006): a drag-implicit Euler half step predicts the midpoint
    /// state; with the drag rate k and the air (u_a, ρ_a) frozen at the midpoint, the linear
    /// equation dv/dt = −k v + (k u_a + g') is integrated exactly over the whole step:
    /// v ← e^{−k dt} v + dt φ₁(k dt) b, x ← x + dt (φ₁ v + dt φ₂ b), with b = k u_a + g',
    /// φ₁(z) = (1 − e^{−z})/z, φ₂(z) = (1 − φ₁(z))/z. Second order; exact at any dt while the
    /// drag rate does not change (Stokes drops in uniform air).
    #[default]
    ExponentialMidpoint,
}

impl Integrator {
    /// Every integrator.
    pub const ALL: [Integrator; 3] = [
        Integrator::ExplicitEuler,
        Integrator::ImplicitEuler,
        Integrator::ExponentialMidpoint,
    ];

    /// Theoretical order of convergence.
    pub fn order(&self) -> u32 {
        match self {
            Integrator::ExplicitEuler | Integrator::ImplicitEuler => 1,
            Integrator::ExponentialMidpoint => 2,
        }
    }

    /// A short name for tables.
    pub fn name(&self) -> &'static str {
        match self {
            Integrator::ExplicitEuler => "explicit Euler",
            Integrator::ImplicitEuler => "implicit Euler",
            Integrator::ExponentialMidpoint => "exponential midpoint",
        }
    }

    /// Advances one drop of diameter `d` (m) at position `x` (m) and velocity `v` (m/s) by `dt`
    /// (s) in the air field `air`. A convenience for single drops; a [`crate::Spray`] steps
    /// many drops in parallel with the same arithmetic (bitwise identical results).
    ///
    /// # Errors
    /// [`DropletError::InvalidParameter`] for a bad `d` or `dt`, or a local air density outside
    /// 0 < ρ_a < ρ_p.
    pub fn step<T: Real, A: AirField<T>>(
        &self,
        model: &Model<T>,
        air: &A,
        x: &mut Vector3<T>,
        v: &mut Vector3<T>,
        d: T,
        dt: T,
    ) -> Result<(), DropletError> {
        positive("diameter (m)", to_f64(d))?;
        positive("time step (s)", to_f64(dt))?;
        let c = Consts::new(model, dt);
        let integ = *self;
        dispatch!(model.law(), law => advance(integ, law, &c, air, x, v, d))
    }
}

/// Step constants shared by all drops.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Consts<T> {
    rho_p: T,
    g: Vector3<T>,
    g_eff: Vector3<T>,
    dt: T,
    /// 3 μ / (4 ρ_p): α = ca / D².
    ca: T,
    /// 1/μ.
    inv_mu: T,
    /// ρ_a/μ of the background air: β = cb D.
    cb: T,
    /// μ²/σ: We/Re² = cw / (ρ_a D).
    cw: T,
    /// μ²/(σ ρ_a) of the background air.
    cw_bg: T,
}

impl<T: Real> Consts<T> {
    pub(crate) fn new(model: &Model<T>, dt: T) -> Self {
        let rho_a = model.air().density();
        let rho_p = model.liquid().density();
        let mu = model.air().viscosity();
        let cw = mu * mu / model.liquid().surface_tension();
        Self {
            rho_p,
            g: model.gravity(),
            g_eff: model.reduced_gravity(rho_a),
            dt,
            ca: lit::<T>(0.75) * mu / rho_p,
            inv_mu: T::one() / mu,
            cb: rho_a / mu,
            cw,
            cw_bg: cw / rho_a,
        }
    }

    /// Drag scales and reduced gravity of a drop of diameter `d` at `x` (`inv_d` = 1/d).
    #[inline(always)]
    fn local<A: AirField<T>>(
        &self,
        air: &A,
        x: &Vector3<T>,
        d: T,
        inv_d: T,
    ) -> Result<(DragScales<T>, Vector3<T>), DropletError> {
        let alpha = self.ca * inv_d * inv_d;
        match air.density(x) {
            None => Ok((
                DragScales {
                    alpha,
                    beta: self.cb * d,
                    we_per_re2: self.cw_bg * inv_d,
                },
                self.g_eff,
            )),
            Some(r) => {
                if r > T::zero() && r < self.rho_p {
                    let sc = DragScales {
                        alpha,
                        beta: r * self.inv_mu * d,
                        we_per_re2: self.cw * inv_d / r,
                    };
                    Ok((sc, self.g * (T::one() - r / self.rho_p)))
                } else {
                    Err(DropletError::InvalidParameter {
                        field: "local air density from the air field (kg/m^3)",
                        value: to_f64(r),
                        allowed: format!(
                            "finite, > 0 and < the drop density {} kg/m^3",
                            to_f64(self.rho_p)
                        ),
                    })
                }
            }
        }
    }
}

/// φ₁(z) = (1 − e^{−z})/z and φ₂(z) = (1 − φ₁(z))/z for z ≥ 0, with e^{−z}; accurate to
/// rounding for every z (Taylor series of φ₂ below z = 0.1; above, the closed forms lose at
/// most 2ε/z² ≤ 2·10⁻¹⁴ relative to cancellation in f64).
#[inline(always)]
pub(crate) fn phi12<T: Real>(z: T) -> (T, T, T) {
    let e = (-z).exp();
    if z < lit(0.1) {
        // φ₂(z) = Σ_k (−z)^k / (k+2)!, 9 terms: truncation below 1e-16 for z < 0.1.
        const C: [f64; 9] = [
            1.0 / 2.0,
            -1.0 / 6.0,
            1.0 / 24.0,
            -1.0 / 120.0,
            1.0 / 720.0,
            -1.0 / 5040.0,
            1.0 / 40320.0,
            -1.0 / 362880.0,
            1.0 / 3628800.0,
        ];
        // Estrin's scheme: a short dependency chain instead of sequential multiply-adds.
        let c = |i: usize| lit::<T>(C[i]);
        let z2 = z * z;
        let z4 = z2 * z2;
        let q0 = (c(0) + c(1) * z) + (c(2) + c(3) * z) * z2;
        let q1 = (c(4) + c(5) * z) + (c(6) + c(7) * z) * z2;
        let p2 = q0 + (q1 + c(8) * z4) * z4;
        (e, T::one() - z * p2, p2)
    } else {
        let iz = T::one() / z;
        let p1 = (T::one() - e) * iz;
        (e, p1, (T::one() - p1) * iz)
    }
}

/// One step of one drop.
#[inline(always)]
pub(crate) fn advance<T: Real, L: DragLaw<T> + ?Sized, A: AirField<T>>(
    integ: Integrator,
    law: &L,
    c: &Consts<T>,
    air: &A,
    x: &mut Vector3<T>,
    v: &mut Vector3<T>,
    d: T,
) -> Result<(), DropletError> {
    match integ {
        Integrator::ExplicitEuler => explicit_euler(law, c, air, x, v, d),
        Integrator::ImplicitEuler => implicit_euler(law, c, air, x, v, d),
        Integrator::ExponentialMidpoint => exponential_midpoint(law, c, air, x, v, d),
    }
}

/// Refuses a non-finite new state.
#[inline(always)]
fn check_finite<T: Real>(
    integ: Integrator,
    c: &Consts<T>,
    x: &Vector3<T>,
    v: &Vector3<T>,
    d: T,
) -> Result<(), DropletError> {
    if (x.sum() + v.sum()).is_finite() {
        Ok(())
    } else {
        Err(DropletError::Unstable {
            integrator: integ.name(),
            dt: to_f64(c.dt),
            diameter: to_f64(d),
        })
    }
}

#[inline(always)]
pub(crate) fn explicit_euler<T: Real, L: DragLaw<T> + ?Sized, A: AirField<T>>(
    law: &L,
    c: &Consts<T>,
    air: &A,
    x: &mut Vector3<T>,
    v: &mut Vector3<T>,
    d: T,
) -> Result<(), DropletError> {
    let (sc, g_eff) = c.local(air, x, d, T::one() / d)?;
    let ua = air.velocity(x);
    let w = ua - *v;
    let k = sc.rate(law, w.norm());
    let a = w * k + g_eff;
    *x += *v * c.dt;
    *v += a * c.dt;
    check_finite(Integrator::ExplicitEuler, c, x, v, d)
}

#[inline(always)]
pub(crate) fn implicit_euler<T: Real, L: DragLaw<T> + ?Sized, A: AirField<T>>(
    law: &L,
    c: &Consts<T>,
    air: &A,
    x: &mut Vector3<T>,
    v: &mut Vector3<T>,
    d: T,
) -> Result<(), DropletError> {
    let (sc, g_eff) = c.local(air, x, d, T::one() / d)?;
    let ua = air.velocity(x);
    let b = *v - ua + g_eff * c.dt;
    *v = ua + b * law.implicit_slip_ratio(b.norm(), c.dt, &sc);
    *x += *v * c.dt;
    check_finite(Integrator::ImplicitEuler, c, x, v, d)
}

#[inline(always)]
pub(crate) fn exponential_midpoint<T: Real, L: DragLaw<T> + ?Sized, A: AirField<T>>(
    law: &L,
    c: &Consts<T>,
    air: &A,
    x: &mut Vector3<T>,
    v: &mut Vector3<T>,
    d: T,
) -> Result<(), DropletError> {
    let h = c.dt * lit(0.5);
    // Predictor: drag-implicit Euler over dt/2 with the air at x_n.
    let inv_d = T::one() / d;
    let (sc0, g0) = c.local(air, x, d, inv_d)?;
    let ua0 = air.velocity(x);
    let b = *v - ua0 + g0 * h;
    let v_mid = ua0 + b * law.implicit_slip_ratio(b.norm(), h, &sc0);
    let x_mid = *x + v_mid * h;
    // Drag rate and air frozen at the midpoint; exact solution of the frozen linear equation.
    let (scm, g_m) = c.local(air, &x_mid, d, inv_d)?;
    let ua_m = air.velocity(&x_mid);
    let k = scm.rate(law, (v_mid - ua_m).norm());
    let (e, p1, p2) = phi12(k * c.dt);
    let forcing = ua_m * k + g_m;
    let v0 = *v;
    *v = v0 * e + forcing * (c.dt * p1);
    *x += (v0 * p1 + forcing * (c.dt * p2)) * c.dt;
    check_finite(Integrator::ExponentialMidpoint, c, x, v, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_functions_match_their_definitions() {
        for &z in &[
            0.0f64, 1e-8, 1e-3, 0.09, 0.1, 0.11, 0.49, 0.5, 2.0, 50.0, 1e6,
        ] {
            let (e, p1, p2) = phi12(z);
            assert_eq!(e, (-z).exp());
            if z > 1e-3 {
                let p1d = -(-z).exp_m1() / z;
                assert!((p1 - p1d).abs() <= 1e-15 * p1d.max(1e-300), "phi1({z})");
            }
            if z >= 0.1 {
                assert!((p2 - (1.0 - p1) / z).abs() <= 1e-15);
            }
            // φ₂ from its series to 30 terms (exact enough for z ≤ 2).
            if z <= 2.0 {
                let (mut term, mut sum) = (0.5f64, 0.0f64);
                for k in 0..30 {
                    sum += term;
                    term *= -z / (k as f64 + 3.0);
                }
                assert!((p2 - sum).abs() <= 3e-14 * sum, "phi2({z}) = {p2} vs {sum}");
            }
            assert!(p1 <= 1.0 && p1 > 0.0 && p2 <= 0.5 && p2 > 0.0);
        }
        // Continuity across the series switch at z = 0.1.
        let (_, a1, a2) = phi12(0.1 - 1e-16);
        let (_, b1, b2) = phi12(0.1f64);
        assert!((a1 - b1).abs() < 1e-14 && (a2 - b2).abs() < 3e-14);
        // φ₂(0) = 1/2, φ₁(0) = 1.
        assert_eq!(phi12(0.0f64), (1.0, 1.0, 0.5));
    }
}
