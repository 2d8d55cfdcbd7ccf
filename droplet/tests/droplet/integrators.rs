//! Observed order of every integrator, the stability bound of explicit Euler, and the stable
//! integrators at dt = 1000 τ.

use waterfall_droplet::nalgebra::Vector3;
use waterfall_droplet::{AirField, Drag, DragLaw, Integrator, Model, StillAir};

use super::{observed_order, water};

/// A wind that varies in space, so that the midpoint sampling matters (m/s).
fn wind(x: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        1.0 + 0.8 * (2.0 * x.z).sin(),
        0.5 * (1.5 * x.x).cos(),
        0.3 * x.y.sin(),
    )
}

/// Reference solution of dx/dt = v, dv/dt = a(x, v) by classical RK4 with a tiny step.
fn rk4(
    m: &Model<f64>,
    d: f64,
    x0: Vector3<f64>,
    v0: Vector3<f64>,
    t_end: f64,
    n: usize,
) -> (Vector3<f64>, Vector3<f64>) {
    let rho = m.air().density();
    let f = |x: &Vector3<f64>, v: &Vector3<f64>| (*v, m.acceleration(d, v, &wind(x), rho));
    let (mut x, mut v) = (x0, v0);
    let h = t_end / n as f64;
    for _ in 0..n {
        let (k1x, k1v) = f(&x, &v);
        let (k2x, k2v) = f(&(x + k1x * (h / 2.0)), &(v + k1v * (h / 2.0)));
        let (k3x, k3v) = f(&(x + k2x * (h / 2.0)), &(v + k2v * (h / 2.0)));
        let (k4x, k4v) = f(&(x + k3x * h), &(v + k3v * h));
        x += (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * (h / 6.0);
        v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
    }
    (x, v)
}

/// 3D flight of a 0.3 mm drop (τ ≈ 0.1 s) thrown into a spatially varying wind, for 0.3 s, with
/// each Reynolds-dependent law. Error at dt = T/10 … T/160 against RK4 with 20,000 steps; the
/// observed order must match the theory (1, 1, 2) within 0.15.
#[test]
fn observed_order_of_each_integrator_matches_theory() {
    let d = 0.3e-3;
    let x0 = Vector3::new(0.0, 0.0, 1.0);
    let v0 = Vector3::new(4.0, -2.0, 3.0);
    let t_end = 0.3;
    for law in [
        Drag::SchillerNaumann,
        Drag::Morrison,
        Drag::constant(0.44).unwrap(),
    ] {
        let m = water(law);
        let (xr, vr) = rk4(&m, d, x0, v0, t_end, 20_000);
        for integ in Integrator::ALL {
            let mut dts = Vec::new();
            let mut errs = Vec::new();
            for n in [10, 20, 40, 80, 160] {
                let dt = t_end / n as f64;
                let (mut x, mut v) = (x0, v0);
                for _ in 0..n {
                    integ.step(&m, &wind, &mut x, &mut v, d, dt).unwrap();
                }
                dts.push(dt);
                errs.push((v - vr).norm() + (x - xr).norm());
            }
            let p = observed_order(&dts, &errs);
            println!(
                "{} / {}: errors {:?}, observed order {p:.3}",
                m.law().name(),
                integ.name(),
                errs.iter().map(|e| format!("{e:.2e}")).collect::<Vec<_>>()
            );
            assert!(
                (p - integ.order() as f64).abs() < 0.15,
                "{} / {}: order {p}",
                m.law().name(),
                integ.name()
            );
        }
    }
}

/// Whether explicit Euler keeps a perturbation of the terminal velocity from growing over
/// `steps` steps of size `dt`.
fn euler_stable(m: &Model<f64>, d: f64, dt: f64, rel_perturbation: f64, steps: usize) -> bool {
    let vt = m.terminal_velocity(d).unwrap();
    let v_start = -vt * (1.0 + rel_perturbation);
    let (mut x, mut v) = (Vector3::zeros(), Vector3::new(0.0, 0.0, v_start));
    for _ in 0..steps {
        if Integrator::ExplicitEuler
            .step(m, &StillAir, &mut x, &mut v, d, dt)
            .is_err()
        {
            return false; // the state became non-finite
        }
    }
    (v.z + vt).abs() <= (v_start + vt).abs()
}

/// Bisection for the largest stable explicit Euler step in [lo, hi].
fn largest_stable_step(
    m: &Model<f64>,
    d: f64,
    mut lo: f64,
    mut hi: f64,
    pert: f64,
    steps: usize,
) -> f64 {
    assert!(euler_stable(m, d, lo, pert, steps) && !euler_stable(m, d, hi, pert, steps));
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if euler_stable(m, d, mid, pert, steps) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Linearised drag: explicit Euler amplifies a perturbation by |1 − dt/τ|, so the largest
/// stable step is 2τ. Found numerically for a Stokes drop (τ = ρ_p D²/18μ) and for the
/// paper's quadratic drag about terminal velocity (τ = 1/(2k), `Model::relaxation_time`).
#[test]
fn explicit_euler_largest_stable_step_is_two_tau() {
    let d = 10e-6;
    let m = water(Drag::Stokes);
    let tau = m.stokes_relaxation_time(d);
    let dt_max = largest_stable_step(&m, d, 0.5 * tau, 4.0 * tau, 0.5, 400);
    println!(
        "Stokes D = 10 um: tau = {tau:.4e} s, largest stable explicit Euler step = {:.5} tau",
        dt_max / tau
    );
    assert!(
        (dt_max / (2.0 * tau) - 1.0).abs() < 0.01,
        "dt_max = {} tau",
        dt_max / tau
    );

    let d = 1.0e-3;
    let m = water(Drag::constant(0.44).unwrap());
    let vt = m.terminal_velocity(d).unwrap();
    let tau = m.relaxation_time(d, vt).unwrap();
    let dt_max = largest_stable_step(&m, d, 0.5 * tau, 4.0 * tau, 1e-6, 400);
    println!(
        "constant C_r D = 1 mm: tau = {tau:.4e} s, largest stable explicit Euler step = {:.5} tau",
        dt_max / tau
    );
    assert!(
        (dt_max / (2.0 * tau) - 1.0).abs() < 0.02,
        "dt_max = {} tau",
        dt_max / tau
    );

    // The same for Schiller–Naumann at 0.2 mm, where τ comes from the slope of C_d Re.
    let d = 0.2e-3;
    let m = water(Drag::SchillerNaumann);
    let vt = m.terminal_velocity(d).unwrap();
    let tau = m.relaxation_time(d, vt).unwrap();
    let dt_max = largest_stable_step(&m, d, 0.5 * tau, 4.0 * tau, 1e-6, 400);
    println!(
        "Schiller-Naumann D = 0.2 mm: tau = {tau:.4e} s, largest stable step = {:.5} tau",
        dt_max / tau
    );
    assert!(
        (dt_max / (2.0 * tau) - 1.0).abs() < 0.02,
        "dt_max = {} tau",
        dt_max / tau
    );
}

/// Speeds of a drop released from rest in still air over `n` steps of `dt`.
fn fall_speeds(
    m: &Model<f64>,
    integ: Integrator,
    air: &impl AirField<f64>,
    d: f64,
    dt: f64,
    n: usize,
) -> Vec<f64> {
    let (mut x, mut v) = (Vector3::zeros(), Vector3::zeros());
    (0..n)
        .map(|_| {
            integ.step(m, air, &mut x, &mut v, d, dt).unwrap();
            -v.z
        })
        .collect()
}

/// At dt = 1000 τ the implicit Euler lands on the terminal velocity in one step and never
/// overshoots; the exponential midpoint (exact for Stokes drag) overshoots a nonlinear law by at
/// most about 3τ/dt on its first step and then lands on it; explicit Euler blows up.
#[test]
fn stable_integrators_at_dt_1000_tau_land_on_terminal_velocity() {
    let cases = [
        (Drag::Stokes, 10e-6),
        (Drag::SchillerNaumann, 30e-6),
        (Drag::Morrison, 0.1e-3),
        (Drag::constant(0.44).unwrap(), 1.0e-3),
        (Drag::deformed(Drag::Morrison), 3.0e-3),
    ];
    for (law, d) in cases {
        let m = water(law);
        let vt = m.terminal_velocity(d).unwrap();
        let tau = m.relaxation_time(d, vt).unwrap();
        let dt = 1000.0 * tau;
        let ie = fall_speeds(&m, Integrator::ImplicitEuler, &StillAir, d, dt, 5);
        for (i, s) in ie.iter().enumerate() {
            assert!(
                *s <= vt * (1.0 + 1e-14),
                "{}: implicit Euler overshoots at step {i}: {s} > {vt}",
                m.law().name()
            );
        }
        assert!(
            (ie[0] / vt - 1.0).abs() < 2e-3,
            "{}: first step {} vs {vt}",
            m.law().name(),
            ie[0]
        );
        assert!(
            (ie[4] / vt - 1.0).abs() < 1e-9,
            "{}: fifth step {} vs {vt}",
            m.law().name(),
            ie[4]
        );

        let em = fall_speeds(&m, Integrator::ExponentialMidpoint, &StillAir, d, dt, 5);
        let overshoot = em.iter().map(|s| s / vt - 1.0).fold(f64::MIN, f64::max);
        println!(
            "{} D = {d:e}: tau = {tau:.3e} s, exp. midpoint overshoot {overshoot:.2e}, after 5 steps {:.2e}",
            m.law().name(),
            em[4] / vt - 1.0
        );
        assert!(
            overshoot < 3.0 * tau / dt,
            "{}: overshoot {overshoot}",
            m.law().name()
        );
        assert!((em[4] / vt - 1.0).abs() < 1e-9);
        if matches!(m.law(), Drag::Stokes) {
            assert!(
                (em[0] / vt - 1.0).abs() < 1e-12,
                "Stokes is exact: {}",
                em[0] / vt - 1.0
            );
        }

        let ee = fall_speeds(&m, Integrator::ExplicitEuler, &StillAir, d, dt, 3);
        assert!(
            !ee[2].is_finite() || (ee[2] - vt).abs() > 100.0 * vt,
            "{}: explicit Euler {ee:?}",
            m.law().name()
        );
    }
}
