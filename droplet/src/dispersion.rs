//! Turbulent dispersion of drops by eddies the air field does not resolve: the velocity
//! fluctuation of the air *seen* by a drop, u′ (m/s), as a Langevin (Ornstein–Uhlenbeck)
//! process, and the drop's drag response to it.
//!
//! **Model.** Each component of u′ is a stationary Gaussian process of variance σ² (m²/s²)
//! and exponential autocorrelation e^{−s/T} (the simplified Langevin model; Pope 2000,
//! *Turbulent Flows*, §12.3; for sub-grid dispersion in LES, Pozorski & Apte 2009, Int. J.
//! Multiphase Flow 35:118), with the time scale the drop sees shortened by its slip through
//! the eddies (crossing trajectories: Csanady 1963, J. Atmos. Sci. 20:201, along the slip
//! `T∥ = T / √(1 + β² w²/σ²)`, across it `T⊥ = T / √(1 + 4 β² w²/σ²)`, β = 1). Over a step dt
//! the process is advanced exactly, `u′ ← a u′ + σ √(1 − a²) ξ + (1 − a) T d` with
//! `a = e^{−dt/T}`, ξ standard normal and d an optional drift acceleration (m/s², for example
//! the well-mixed drift of inhomogeneous turbulence, Thomson 1987, J. Fluid Mech. 180:529), so
//! the variance stays σ² at any step.
//!
//! **Response.** A drop with a linear drag rate k (1/s) toward the air relaxes toward the
//! held u′ exactly: `Δv = (1 − e^{−k dt}) u′`, `Δx = (dt − (1 − e^{−k dt})/k) u′`
//! ([`drag_response`]). Added to a step of the mean motion (operator splitting), this is the
//! drop's equation of motion (Eq. 11 of the paper) with the air velocity `u_a + u′`, linearised
//! in the fluctuation.
//!
//! **Verification** (tests below): the update keeps the stationary variance and the
//! autocorrelation at any dt; propagated exactly (covariances through the very functions used),
//! the mean-square displacement of tracers converges to Taylor's (1921) law at second order in
//! dt, that of heavy drops to the closed form for linear drag ([`mean_square_displacement`]) at
//! first order once dt resolves their relaxation time; the drop's velocity variance tends to
//! `σ² T/(T + τ)` (Tchen 1947; Reeks 1977).

use nalgebra::Vector3;

use crate::real::{Real, lit};

/// `x > 0` (false for NaN).
#[inline(always)]
fn positive<T: Real>(x: T) -> bool {
    x > T::zero()
}

/// Unresolved eddies at a point: the rms velocity of one component and the Lagrangian
/// integral time scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eddies<T: Real> {
    /// σ (m/s): rms of one component of the fluctuation (σ² = 2k/3 for isotropic turbulence of
    /// kinetic energy k).
    pub sigma: T,
    /// T_L (s): Lagrangian integral time scale of a fluid particle.
    pub time_scale: T,
}

impl<T: Real> Eddies<T> {
    /// Kolmogorov's constant of the Lagrangian structure function, C₀ ≈ 2.1 (Pope 2000,
    /// §12.3; Sawford 1991).
    pub const C0: f64 = 2.1;

    /// The eddies of isotropic turbulence of kinetic energy `k` (m²/s²) and dissipation rate
    /// `epsilon` (m²/s³): σ² = 2k/3, T_L = (½ + ¾ C₀)⁻¹ k/ε (the simplified Langevin model,
    /// Pope 2000 Eq. 12.100). `k ≤ 0` or `epsilon ≤ 0` give no eddies (σ = 0).
    pub fn from_energy(k: T, epsilon: T) -> Self {
        if !(positive(k) && positive(epsilon)) {
            return Self {
                sigma: T::zero(),
                time_scale: T::one(),
            };
        }
        let c0: T = lit(Self::C0);
        Self {
            sigma: (k * lit::<T>(2.0 / 3.0)).sqrt(),
            time_scale: k / epsilon / (lit::<T>(0.5) + lit::<T>(0.75) * c0),
        }
    }

    /// The time scales (s) seen by a drop slipping through the eddies at `slip` (m/s): along
    /// and across the slip (Csanady 1963, β = 1). Both are `time_scale` at zero slip.
    pub fn seen_time_scales(&self, slip: T) -> (T, T) {
        if !positive(self.sigma) {
            return (self.time_scale, self.time_scale);
        }
        let r = slip / self.sigma;
        let r2 = r * r;
        (
            self.time_scale / (T::one() + r2).sqrt(),
            self.time_scale / (T::one() + lit::<T>(4.0) * r2).sqrt(),
        )
    }

    /// Advances the seen fluctuation `u` (m/s) over `dt` (s) for a drop slipping at `slip`
    /// (m/s, air minus drop; its direction sets which components see T∥ and which T⊥), with
    /// the standard normal draws `xi` and the drift acceleration `drift` (m/s²). Exact for
    /// the Ornstein–Uhlenbeck process with constant coefficients over the step.
    pub fn advance(
        &self,
        u: &Vector3<T>,
        slip: &Vector3<T>,
        dt: T,
        xi: &Vector3<T>,
        drift: &Vector3<T>,
    ) -> Vector3<T> {
        if !positive(self.sigma) {
            return Vector3::zeros();
        }
        let w = slip.norm();
        let (t_par, t_perp) = self.seen_time_scales(w);
        let step = |t: T, u: T, xi: T, d: T| -> T {
            let a = (-dt / t).exp();
            u * a
                + self.sigma * (T::one() - a * a).max(T::zero()).sqrt() * xi
                + d * t * (T::one() - a)
        };
        if w > T::zero() && t_par != t_perp {
            // Components along ê = slip/|slip| and across it.
            let e = slip / w;
            let (u_par, xi_par, d_par) = (u.dot(&e), xi.dot(&e), drift.dot(&e));
            let (u_perp, xi_perp, d_perp) = (u - e * u_par, xi - e * xi_par, drift - e * d_par);
            let a = (-dt / t_perp).exp();
            let b = self.sigma * (T::one() - a * a).max(T::zero()).sqrt();
            e * step(t_par, u_par, xi_par, d_par)
                + u_perp * a
                + xi_perp * b
                + d_perp * (t_perp * (T::one() - a))
        } else {
            Vector3::new(
                step(t_perp, u.x, xi.x, drift.x),
                step(t_perp, u.y, xi.y, drift.y),
                step(t_perp, u.z, xi.z, drift.z),
            )
        }
    }
}

/// Response over `dt` (s) of a drop with linear drag rate `rate` (1/s) to the seen fluctuation
/// `u` (m/s) held over the step: the change of its velocity (m/s) and of its position (m),
/// `Δv = (1 − e^{−k dt}) u`, `Δx = (dt − (1 − e^{−k dt})/k) u`. A rate of zero (or not finite
/// and positive) gives no response.
pub fn drag_response<T: Real>(u: &Vector3<T>, rate: T, dt: T) -> (Vector3<T>, Vector3<T>) {
    if !positive(rate) || !positive(dt) {
        return (Vector3::zeros(), Vector3::zeros());
    }
    let kdt = rate * dt;
    // 1 − e^{−x} and x − (1 − e^{−x}) without cancellation for small x.
    let one_minus = -((-kdt).exp_m1());
    let lag = if kdt < lit(1e-4) {
        kdt * kdt * (lit::<T>(0.5) - kdt / lit::<T>(6.0))
    } else {
        kdt - one_minus
    };
    (u * one_minus, u * (lag / rate))
}

/// Mean-square displacement (m²) along one axis after `t` (s) of a drop with linear drag
/// relaxation time `tau` (s) in stationary eddies of rms `sigma` (m/s) and time scale `t_l`
/// (s), starting in equilibrium with them (no crossing trajectories):
/// `2σ²T/(T² − τ²) [T(T t − T²(1 − e^{−t/T})) − τ(τ t − τ²(1 − e^{−t/τ}))]`, which is
/// Taylor's (1921) `2σ²T²(t/T − 1 + e^{−t/T})` at τ = 0 and grows as `2σ²T t` at long times
/// for every τ. From the drop's velocity autocorrelation `σ²T(T e^{−s/T} − τ e^{−s/τ})/(T² − τ²)`.
pub fn mean_square_displacement(sigma: f64, t_l: f64, tau: f64, t: f64) -> f64 {
    let g = |a: f64| {
        if a > 0.0 {
            a * t - a * a * (-(-t / a).exp_m1())
        } else {
            0.0
        }
    };
    let tau = if (tau - t_l).abs() < 1e-9 * t_l {
        t_l * (1.0 + 1e-6)
    } else {
        tau
    };
    2.0 * sigma * sigma * t_l / (t_l * t_l - tau * tau) * (t_l * g(t_l) - tau * g(tau))
}

/// Stationary velocity variance (m²/s²) of one component of a drop with linear drag
/// relaxation time `tau` (s) in eddies of rms `sigma` (m/s) and time scale `t_l` (s):
/// `σ² T/(T + τ)` (Tchen 1947; Reeks 1977, J. Fluid Mech. 83:529).
pub fn drop_velocity_variance(sigma: f64, t_l: f64, tau: f64) -> f64 {
    sigma * sigma * t_l / (t_l + tau)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    const SIGMA: f64 = 1.5;
    const T_L: f64 = 0.4;

    fn eddies() -> Eddies<f64> {
        Eddies {
            sigma: SIGMA,
            time_scale: T_L,
        }
    }

    /// The x component of one Langevin update of a fluctuation u along x, draw ξ, no slip.
    fn advance_x(u: f64, xi: f64, dt: f64) -> f64 {
        eddies()
            .advance(
                &Vector3::new(u, 0.0, 0.0),
                &Vector3::zeros(),
                dt,
                &Vector3::new(xi, 0.0, 0.0),
                &Vector3::zeros(),
            )
            .x
    }

    /// One step of the scheme the coupling uses, on the x components of (x, v, u′): u′ first,
    /// then the drop's exact linear response to it. Linear in (state, ξ).
    fn step(s: Vector3<f64>, xi: f64, tau: f64, dt: f64) -> Vector3<f64> {
        let [x, v, u] = [s[0], s[1], s[2]];
        let u1 = advance_x(u, xi, dt);
        if tau == 0.0 {
            // A tracer: moves with the seen velocity.
            return Vector3::new(x + u1 * dt, u1, u1);
        }
        // Mean motion with zero air velocity (exact decay), then the response to u′.
        let k = 1.0 / tau;
        let decay = (-k * dt).exp();
        let (x_mean, v_mean) = (x + v * (1.0 - decay) / k, v * decay);
        let (dv, dx) = drag_response(&Vector3::new(u1, 0.0, 0.0), k, dt);
        Vector3::new(x_mean + dx.x, v_mean + dv.x, u1)
    }

    /// The covariance of (x, v, u′) after `t`, propagated exactly through `step` (its matrix
    /// and noise vector are read off by applying it to the basis vectors), from the
    /// stationary state at x = 0.
    fn covariance_after(tau: f64, dt: f64, t: f64) -> Matrix3<f64> {
        let mut a = Matrix3::zeros();
        for c in 0..3 {
            let mut e = Vector3::zeros();
            e[c] = 1.0;
            a.set_column(c, &step(e, 0.0, tau, dt));
        }
        let b = step(Vector3::zeros(), 1.0, tau, dt);
        let var_v = if tau == 0.0 {
            SIGMA * SIGMA
        } else {
            drop_velocity_variance(SIGMA, T_L, tau)
        };
        let mut p = Matrix3::new(0.0, 0.0, 0.0, 0.0, var_v, var_v, 0.0, var_v, SIGMA * SIGMA);
        let n = (t / dt).round() as usize;
        for _ in 0..n {
            p = a * p * a.transpose() + b * b.transpose();
        }
        p
    }

    fn observed_orders(errors: &[f64]) -> Vec<f64> {
        errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
    }

    #[test]
    fn the_update_keeps_the_stationary_variance_and_the_autocorrelation_at_any_step() {
        for dt in [1e-3, 0.05, 0.4, 3.0] {
            // Var(a u + b ξ) = a²σ² + b² must stay σ²; Cov(u_{n+1}, u_n)/σ² = e^{−dt/T}.
            let u1 = |u: f64, xi: f64| advance_x(u, xi, dt);
            let (a, b) = (u1(1.0, 0.0), u1(0.0, 1.0));
            let var = a * a * SIGMA * SIGMA + b * b;
            assert!(
                (var / (SIGMA * SIGMA) - 1.0).abs() < 1e-12,
                "dt {dt}: {var}"
            );
            assert!((a - (-dt / T_L).exp()).abs() < 1e-14, "dt {dt}: a = {a}");
        }
    }

    #[test]
    fn crossing_trajectories_shorten_the_seen_time_scale_as_csanady() {
        let e = eddies();
        assert_eq!(e.seen_time_scales(0.0), (T_L, T_L));
        let w = 100.0 * SIGMA;
        let (par, perp) = e.seen_time_scales(w);
        // Large slip: T∥ → T σ/w, T⊥ → T σ/(2w).
        assert!((par / (T_L * SIGMA / w) - 1.0).abs() < 1e-4, "{par}");
        assert!(
            (perp / (T_L * SIGMA / (2.0 * w)) - 1.0).abs() < 1e-4,
            "{perp}"
        );
        // Along a slip on z, the z component decorrelates with T∥, x and y with T⊥.
        let slip = Vector3::new(0.0, 0.0, 3.0);
        let (par, perp) = e.seen_time_scales(3.0);
        let dt = 0.1;
        let u = e.advance(
            &Vector3::new(1.0, 1.0, 1.0),
            &slip,
            dt,
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        assert!((u.z - (-dt / par).exp()).abs() < 1e-14);
        assert!((u.x - (-dt / perp).exp()).abs() < 1e-14);
        assert!((u.y - u.x).abs() < 1e-15);
    }

    #[test]
    fn a_constant_drift_shifts_the_mean_by_drift_times_t() {
        let e = eddies();
        let d = Vector3::new(0.5, -0.2, 0.0);
        let mut u = Vector3::zeros();
        for _ in 0..2000 {
            u = e.advance(&u, &Vector3::zeros(), 0.01, &Vector3::zeros(), &d);
        }
        assert!((u - d * T_L).norm() < 1e-12, "{u}");
    }

    #[test]
    fn tracer_dispersion_converges_to_taylor_at_second_order() {
        // Analytic: Taylor (1921), <X²>(t) = 2σ²T²(t/T − 1 + e^{−t/T}). Expected order 2: the
        // end-of-step u′ held over the step is the exact process sampled at the step's end, and
        // the sum of such samples is the integral's rectangle rule on a smooth covariance.
        let t = 4.0 * T_L;
        let exact = mean_square_displacement(SIGMA, T_L, 0.0, t);
        let taylor = 2.0 * SIGMA * SIGMA * T_L * T_L * (t / T_L - 1.0 + (-t / T_L).exp());
        assert!((exact / taylor - 1.0).abs() < 1e-12);
        let errors: Vec<f64> = [8.0, 16.0, 32.0, 64.0]
            .iter()
            .map(|n| (covariance_after(0.0, T_L / n, t)[(0, 0)] - exact).abs() / exact)
            .collect();
        let orders = observed_orders(&errors);
        assert!(errors[3] < 0.02, "{errors:?}");
        for p in &orders {
            assert!(
                (p - 2.0).abs() < 0.1,
                "orders {orders:?}, errors {errors:?}"
            );
        }
    }

    #[test]
    fn heavy_drop_dispersion_converges_to_the_closed_form_at_first_order() {
        // Expected order 1 (the drop's response to the held u′ lags by half a step) once the step
        // resolves the drop's relaxation time τ: for τ = T/10 from dt = τ/3.2 on.
        for (tau, steps) in [
            (0.1 * T_L, [128.0, 256.0, 512.0, 1024.0]),
            (2.5 * T_L, [8.0, 16.0, 32.0, 64.0]),
        ] {
            let t = 6.0 * T_L;
            let exact = mean_square_displacement(SIGMA, T_L, tau, t);
            let errors: Vec<f64> = steps
                .iter()
                .map(|n| (covariance_after(tau, T_L / n, t)[(0, 0)] - exact).abs() / exact)
                .collect();
            let orders = observed_orders(&errors);
            for p in &orders {
                assert!((p - 1.0).abs() < 0.2, "tau {tau}: {orders:?}, {errors:?}");
            }
            // The drop's velocity variance stays Tchen's σ²T/(T + τ) to O(dt).
            let p = covariance_after(tau, T_L / steps[3], t);
            let var = drop_velocity_variance(SIGMA, T_L, tau);
            assert!(
                (p[(1, 1)] / var - 1.0).abs() < 0.03,
                "tau {tau}: {} vs {var}",
                p[(1, 1)]
            );
        }
        // Long times: every drop spreads like the fluid, <X²> → 2σ²T t.
        let t = 400.0 * T_L;
        let msd = mean_square_displacement(SIGMA, T_L, 3.0 * T_L, t);
        assert!((msd / (2.0 * SIGMA * SIGMA * T_L * t) - 1.0).abs() < 0.02);
    }

    #[test]
    fn the_response_is_the_exact_linear_relaxation_and_vanishes_without_drag() {
        let u = Vector3::new(2.0, -1.0, 0.5);
        let (k, dt) = (3.0_f64, 0.2_f64);
        let (dv, dx) = drag_response(&u, k, dt);
        // Closed form of dv/dt = k (u − v), v(0) = 0, and its integral.
        let e = (-k * dt).exp();
        assert!((dv - u * (1.0 - e)).norm() < 1e-15);
        assert!((dx - u * (dt - (1.0 - e) / k)).norm() < 1e-15);
        // Tiny k dt: the series branch agrees with the limit k u dt²/2.
        let (_, dx) = drag_response(&u, 1e-7, 0.01);
        assert!((dx - u * (1e-7 * 0.01 * 0.01 / 2.0)).norm() < 1e-20);
        assert_eq!(
            drag_response(&u, 0.0, dt),
            (Vector3::zeros(), Vector3::zeros())
        );
        assert_eq!(
            drag_response(&u, f64::NAN, dt),
            (Vector3::zeros(), Vector3::zeros())
        );
    }

    #[test]
    fn turbulence_of_given_energy_has_the_langevin_time_scale() {
        let (k, eps) = (1.5_f64, 2.0_f64);
        let e = Eddies::from_energy(k, eps);
        assert!((e.sigma - 1.0).abs() < 1e-15);
        assert!((e.time_scale - k / eps / (0.5 + 0.75 * 2.1)).abs() < 1e-15);
        assert_eq!(Eddies::from_energy(0.0, eps).sigma, 0.0);
        assert_eq!(Eddies::<f64>::from_energy(f64::NAN, eps).sigma, 0.0);
    }
}
