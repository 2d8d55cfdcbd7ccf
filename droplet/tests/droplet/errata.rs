//! The sign of the paper's printed equations against a falling drop.
//! Eq. (10) as printed accelerates the drop; Eqs. (12) and (13) are right.

use waterfall_droplet::equations::{
    eq10_air_resistance_as_printed, eq10_air_resistance_corrected, eq11_acceleration,
    eq12_drag_force, eq13_gravity_buoyancy_force,
};
use waterfall_droplet::nalgebra::Vector3;
use waterfall_droplet::{Drag, Integrator, StillAir};

use super::water;

const D: f64 = 2e-3;
const RHO_A: f64 = 1.204;
const RHO_P: f64 = 998.2;
const CR: f64 = 0.44;

/// Integrates f = g + F_air/(ρ_p V_p) (Eq. 9) with the given Eq. (10) from 5 m/s downwards for
/// 0.5 s (explicit Euler, 0.1 ms) and returns the final downward speed.
fn fall_with(f_air: impl Fn(&Vector3<f64>) -> Vector3<f64>) -> f64 {
    let g = Vector3::new(0.0, 0.0, -9.80665);
    let m = RHO_P * std::f64::consts::PI * D.powi(3) / 6.0;
    let mut v = Vector3::new(0.0, 0.0, -5.0);
    for _ in 0..5000 {
        v += (g + f_air(&v) / m) * 1e-4;
    }
    -v.z
}

/// Eq. (10) as printed, F_air = ½π(D/2)²ρ_a C_r |u_p| u_p, points along the motion: a falling
/// drop goes faster than in free fall. The corrected form opposes the motion and the drop tends
/// to its terminal speed.
#[test]
fn eq10_as_printed_accelerates_a_falling_drop() {
    let u = Vector3::new(0.0, 0.0, -5.0);
    let printed = eq10_air_resistance_as_printed(D, RHO_A, CR, &u);
    let corrected = eq10_air_resistance_corrected(D, RHO_A, CR, &u);
    assert!(
        printed.dot(&u) > 0.0,
        "printed Eq. (10) does positive work on the drop"
    );
    assert!(corrected.dot(&u) < 0.0);
    let free_fall = 5.0 + 9.80665 * 0.5;
    let v_printed = fall_with(|v| eq10_air_resistance_as_printed(D, RHO_A, CR, v));
    let v_corrected = fall_with(|v| eq10_air_resistance_corrected(D, RHO_A, CR, v));
    let vt = water(Drag::constant(CR).unwrap())
        .terminal_velocity(D)
        .unwrap();
    println!(
        "after 0.5 s: printed {v_printed:.2} m/s, free fall {free_fall:.2}, corrected {v_corrected:.2}, v_t {vt:.2}"
    );
    // dv/dt = g + c v² blows up at t = (π/2 − atan(5/v_t)) v_t/g' ≈ 0.68 s; at 0.5 s the drop
    // is already several times faster than in free fall.
    assert!(
        v_printed > 2.0 * free_fall,
        "printed form speeds the drop up: {v_printed}"
    );
    assert!(v_corrected > 5.0 && v_corrected < vt);
}

/// Eq. (12) with u_a − u_p opposes the fall in still air and pushes a drop along with a wind;
/// Eq. (13) points along g; Eq. (11) solved for the acceleration equals the model's.
#[test]
fn eq12_and_eq13_signs_are_right_for_a_falling_drop() {
    let g = Vector3::new(0.0, 0.0, -9.80665);
    let u_p = Vector3::new(0.0, 0.0, -5.0);
    let still = Vector3::zeros();
    let fr = eq12_drag_force(D, RHO_A, CR, &u_p, &still);
    assert!(fr.z > 0.0 && fr.dot(&u_p) < 0.0, "drag opposes the fall");
    let wind = Vector3::new(3.0, 0.0, 0.0);
    assert!(
        eq12_drag_force(D, RHO_A, CR, &Vector3::zeros(), &wind).x > 0.0,
        "a wind drags the drop along"
    );
    let fb = eq13_gravity_buoyancy_force(D, RHO_P, RHO_A, &g);
    assert!(
        fb.z < 0.0
            && (fb.z / (-(RHO_P - RHO_A) * std::f64::consts::PI * D.powi(3) / 6.0 * 9.80665) - 1.0)
                .abs()
                < 1e-14
    );
    let m = water(Drag::constant(CR).unwrap());
    let a_paper = eq11_acceleration(D, RHO_P, RHO_A, CR, &u_p, &wind, &g);
    let a_model = m.acceleration(D, &u_p, &wind, RHO_A);
    assert!((a_paper - a_model).norm() < 1e-12 * a_model.norm());
    let f_model = m.drag_force(D, &u_p, &wind, RHO_A) + m.gravity_buoyancy_force(D, RHO_A);
    assert!(
        (f_model - (eq12_drag_force(D, RHO_A, CR, &u_p, &wind) + fb)).norm()
            < 1e-12 * f_model.norm()
    );
    // Stepping a falling drop with Eqs. (11)-(13) slows it towards v_t.
    let (mut x, mut v) = (Vector3::zeros(), Vector3::new(0.0, 0.0, -20.0));
    Integrator::ExponentialMidpoint
        .step(&m, &StillAir, &mut x, &mut v, D, 0.01)
        .unwrap();
    assert!(-v.z < 20.0);
}
