//! Stability where methods fail: CFL 10.
use super::common::periodic_2d;
use std::f64::consts::TAU;
use waterfall_stable_fluids::{nalgebra::Vector3, *};

fn case() -> (StableFluids, f64) {
    let n = 32;
    let mut f = periodic_2d(n, TAU, 0.0, AdvectionScheme::SemiLagrangian);
    f.set_velocity_fn(|x| Vector3::new(x.x.sin() * x.y.cos(), -x.x.cos() * x.y.sin(), 0.0));
    f.project();
    let c = Vector3::new(2.0, 3.0, 0.0);
    f.set_vapour_fn(|x| (-(x - c).xy().norm_squared() / 0.3).exp())
        .unwrap();
    let h = TAU / n as f64;
    let umax = 1.0;
    (f, 10.0 * h / umax) // dt at CFL 10
}

/// Semi-Lagrangian at CFL 10: the scalar never exceeds its initial maximum (nor goes below 0)
/// and the kinetic energy never grows; explicit forward-Euler central advection of the same
/// scalar in the same flow blows up.
#[test]
fn semi_lagrangian_is_bounded_at_cfl_10_while_forward_euler_blows_up() {
    let (mut f, dt) = case();
    let max0 = f.vapour_field().values.iter().cloned().fold(0.0, f64::max);
    let mut e = f.kinetic_energy();
    for s in 0..30 {
        let r = f.step(dt).unwrap();
        if s == 0 {
            assert!(r.cfl > 9.0, "the case must start at CFL 10: {}", r.cfl);
        }
        let v = f.vapour_field().values;
        let mx = v.iter().cloned().fold(f64::MIN, f64::max);
        let mn = v.iter().cloned().fold(f64::MAX, f64::min);
        assert!(
            mx <= max0 * (1.0 + 1e-12) && mn >= 0.0,
            "step {s}: max {mx} (initial {max0}), min {mn}"
        );
        let e1 = f.kinetic_energy();
        assert!(
            e1 <= e * (1.0 + 1e-12),
            "step {s}: kinetic energy grew {e} -> {e1}"
        );
        e = e1;
    }
    let (mut g, dt) = case();
    let mut grew = 0.0;
    for _ in 0..30 {
        g.advect_vapour_forward_euler(dt).unwrap();
        grew = g
            .vapour_field()
            .values
            .iter()
            .cloned()
            .fold(0.0, |m: f64, x| m.max(x.abs()))
            / max0;
    }
    println!(
        "CFL 10, 30 steps: semi-Lagrangian max/initial <= 1, energy non-increasing; forward Euler max/initial = {grew:.3e}"
    );
    assert!(
        grew > 1e6 || !grew.is_finite(),
        "forward Euler should blow up: {grew}"
    );
}
