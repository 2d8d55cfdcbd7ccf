//! Analytic solutions of Eq. (11): terminal velocity, fall from rest (tanh), horizontal
//! deceleration v0/(1 + K v0 t), Stokes relaxation exp(−t/τ).

use std::sync::Arc;

use waterfall_droplet::nalgebra::Vector3;
use waterfall_droplet::{ConstantCr, Drag, Integrator, StillAir, UniformWind};

use super::{observed_order, reduced_g, water, weightless};

/// v_t = sqrt(4 g D (ρ_p − ρ_a) / (3 ρ_a C_r)) for the constant coefficient, from the closed
/// form and from the generic bracketed root solve (the same law behind `Drag::Custom`).
#[test]
fn constant_cr_terminal_velocity_matches_closed_form() {
    for &cr in &[0.44, 0.54, 1.0] {
        let m = water(Drag::constant(cr).unwrap());
        let generic = water(Drag::Custom(Arc::new(ConstantCr::new(cr).unwrap())));
        for &d in &[1e-5, 1e-4, 1e-3, 5.8e-3] {
            let exact = (4.0 * 9.80665 * d * (998.2 - 1.204) / (3.0 * 1.204 * cr)).sqrt();
            let v = m.terminal_velocity(d).unwrap();
            assert!(
                (v / exact - 1.0).abs() < 1e-13,
                "closed form {v} vs {exact}"
            );
            let vg = generic.terminal_velocity(d).unwrap();
            assert!(
                (vg / exact - 1.0).abs() < 1e-13,
                "root solve {vg} vs {exact}"
            );
        }
    }
}

/// Fall from rest with quadratic drag: v(t) = v_t tanh(g' t / v_t),
/// z(t) = −(v_t²/g') ln cosh(g' t / v_t). Exponential midpoint: observed order 2.
#[test]
fn fall_from_rest_follows_tanh() {
    let m = water(Drag::constant(0.44).unwrap());
    let d = 1.0e-3;
    let vt = m.terminal_velocity(d).unwrap();
    let g = reduced_g();
    let t_end = 1.0;
    let v_exact = vt * (g * t_end / vt).tanh();
    let z_exact = -(vt * vt / g) * (g * t_end / vt).cosh().ln();
    let mut dts = Vec::new();
    let mut errs = Vec::new();
    for n in [20, 40, 80, 160, 320] {
        let dt = t_end / n as f64;
        let (mut x, mut v) = (Vector3::zeros(), Vector3::zeros());
        for _ in 0..n {
            Integrator::ExponentialMidpoint
                .step(&m, &StillAir, &mut x, &mut v, d, dt)
                .unwrap();
        }
        let e = ((v.z + v_exact) / v_exact)
            .abs()
            .max(((x.z - z_exact) / z_exact).abs());
        assert!(v.x == 0.0 && v.y == 0.0 && x.x == 0.0);
        dts.push(dt);
        errs.push(e);
    }
    let p = observed_order(&dts, &errs);
    assert!(
        (p - 2.0).abs() < 0.15,
        "observed order {p}, errors {errs:?}"
    );
    assert!(errs[4] < 1e-5, "error at dt = T/320: {}", errs[4]);
}

/// Horizontal motion without gravity: v(t) = v0 / (1 + K v0 t), x(t) = ln(1 + K v0 t)/K with
/// K = 3 ρ_a C_r / (4 ρ_p D). Implicit Euler: order 1; exponential midpoint: order 2.
#[test]
fn horizontal_deceleration_follows_hyperbola() {
    let cr = 0.44;
    let m = weightless(Drag::constant(cr).unwrap());
    let d = 0.5e-3;
    let k = 3.0 * 1.204 * cr / (4.0 * 998.2 * d);
    let v0 = 20.0;
    let t_end = 0.5;
    let v_exact = v0 / (1.0 + k * v0 * t_end);
    let x_exact = (1.0 + k * v0 * t_end).ln() / k;
    for (integ, order) in [
        (Integrator::ImplicitEuler, 1.0),
        (Integrator::ExponentialMidpoint, 2.0),
        (Integrator::ExplicitEuler, 1.0),
    ] {
        let mut dts = Vec::new();
        let mut errs = Vec::new();
        for n in [50, 100, 200, 400] {
            let dt = t_end / n as f64;
            let (mut x, mut v) = (Vector3::zeros(), Vector3::new(v0, 0.0, 0.0));
            for _ in 0..n {
                integ.step(&m, &StillAir, &mut x, &mut v, d, dt).unwrap();
            }
            dts.push(dt);
            errs.push(
                ((v.x - v_exact) / v_exact)
                    .abs()
                    .max(((x.x - x_exact) / x_exact).abs()),
            );
        }
        let p = observed_order(&dts, &errs);
        assert!(
            (p - order).abs() < 0.15,
            "{}: order {p}, errors {errs:?}",
            integ.name()
        );
    }
}

/// Stokes drag, no gravity, uniform wind: v(t) = u_a + (v0 − u_a) exp(−t/τ), τ = ρ_p D²/(18 μ).
/// The exponential midpoint is exact at any step (here up to dt = 10 τ); implicit and explicit
/// Euler converge with order 1.
#[test]
fn stokes_drop_relaxes_exponentially() {
    let m = weightless(Drag::Stokes);
    let d = 20e-6;
    let tau = 998.2 * d * d / (18.0 * 1.813e-5);
    assert!((m.stokes_relaxation_time(d) / tau - 1.0).abs() < 1e-14);
    assert!((m.relaxation_time(d, 0.3).unwrap() / tau - 1.0).abs() < 1e-14);
    let ua = Vector3::new(2.0, -1.0, 0.5);
    let v0 = Vector3::new(-3.0, 4.0, 1.0);
    let t_end = 5.0 * tau;
    let exact_v = ua + (v0 - ua) * (-t_end / tau).exp();
    let exact_x = ua * t_end + (v0 - ua) * tau * (1.0 - (-t_end / tau).exp());
    for n in [1usize, 2, 5, 50, 500] {
        let dt = t_end / n as f64;
        let (mut x, mut v) = (Vector3::zeros(), v0);
        for _ in 0..n {
            Integrator::ExponentialMidpoint
                .step(&m, &UniformWind(ua), &mut x, &mut v, d, dt)
                .unwrap();
        }
        assert!(
            (v - exact_v).norm() < 1e-13,
            "dt = {} tau: v error {}",
            dt / tau,
            (v - exact_v).norm()
        );
        assert!(
            (x - exact_x).norm() < 1e-13 * exact_x.norm().max(1e-6),
            "x error {}",
            (x - exact_x).norm()
        );
    }
    for integ in [Integrator::ImplicitEuler, Integrator::ExplicitEuler] {
        let mut dts = Vec::new();
        let mut errs = Vec::new();
        for n in [50, 100, 200, 400] {
            let dt = t_end / n as f64;
            let (mut x, mut v) = (Vector3::zeros(), v0);
            for _ in 0..n {
                integ
                    .step(&m, &UniformWind(ua), &mut x, &mut v, d, dt)
                    .unwrap();
            }
            dts.push(dt);
            errs.push((v - exact_v).norm());
        }
        let p = observed_order(&dts, &errs);
        assert!((p - 1.0).abs() < 0.1, "{}: order {p}", integ.name());
    }
}
