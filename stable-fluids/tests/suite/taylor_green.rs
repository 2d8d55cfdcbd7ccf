//! The 2D Taylor–Green vortex: u = sin x cos y, v = −cos x sin y decays as exp(−2νk²t), k = 1.
use super::common::periodic_2d;
use std::f64::consts::TAU;
use waterfall_stable_fluids::{nalgebra::Vector3, *};

fn tg(x: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(x.x.sin() * x.y.cos(), -x.x.cos() * x.y.sin(), 0.0)
}

/// Amplitude of the Taylor–Green mode in the current velocity (least squares over faces).
fn amplitude(f: &StableFluids) -> f64 {
    let g = f.grid();
    let (mut num, mut den) = (0.0, 0.0);
    for a in 0..2 {
        let c = f.velocity().component(a);
        for j in 0..c.n[1] {
            for i in 0..c.n[0] {
                let p = g.origin
                    + g.cell_size
                        * Vector3::new(i as f64 + c.offset[0], j as f64 + c.offset[1], 0.5);
                let s = tg(&p)[a];
                num += c.at(i, j, 0) * s;
                den += s * s;
            }
        }
    }
    num / den
}

fn run(n: usize, nu: f64, scheme: AdvectionScheme, t_end: f64, cfl: f64) -> (f64, StableFluids) {
    let mut f = periodic_2d(n, TAU, nu, scheme);
    f.set_velocity_fn(tg);
    f.project();
    let a0 = amplitude(&f);
    let h = TAU / n as f64;
    let steps = (t_end / (cfl * h)).ceil() as usize;
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        f.step(dt).unwrap();
    }
    (amplitude(&f) / a0, f)
}

/// At 64² with ν = 0.1 m²/s and MacCormack advection, the amplitude after 1 s matches
/// exp(−2νk²t) within 1 %.
#[test]
fn taylor_green_decays_as_exp_minus_2_nu_k2_t() {
    let nu = 0.1;
    let (ratio, _) = run(64, nu, AdvectionScheme::MacCormack, 1.0, 0.5);
    let exact = (-2.0 * nu * 1.0f64).exp();
    let err = (ratio - exact).abs() / exact;
    println!(
        "TG 64^2 MacCormack: amplitude ratio {ratio:.5} vs exp(-2 nu t) {exact:.5}: error {:.3} %",
        err * 100.0
    );
    assert!(err < 0.01);
    // Stam's linear semi-Lagrangian step adds numerical viscosity: reported, not hidden
    let (r_sl, _) = run(64, nu, AdvectionScheme::SemiLagrangian, 1.0, 0.5);
    println!(
        "TG 64^2 semi-Lagrangian: amplitude ratio {r_sl:.5}: error {:.3} %",
        (r_sl - exact).abs() / exact * 100.0
    );
    assert!(r_sl < ratio);
}

/// At ν = 0 the vortex is a steady Euler solution: any decay is numerical dissipation. It
/// must fall with resolution (first order for semi-Lagrangian, faster for MacCormack).
#[test]
fn taylor_green_numerical_dissipation_decreases_with_resolution() {
    for scheme in [
        AdvectionScheme::SemiLagrangian,
        AdvectionScheme::MacCormack,
        AdvectionScheme::MacCormackUnlimited,
        AdvectionScheme::Bfecc,
    ] {
        let mut loss = vec![];
        for n in [16, 32, 64] {
            let (_, f) = run(n, 0.0, scheme, 1.0, 0.5);
            let mut g = periodic_2d(n, TAU, 0.0, scheme);
            g.set_velocity_fn(tg);
            g.project();
            let e0 = g.kinetic_energy();
            loss.push(1.0 - f.kinetic_energy() / e0);
        }
        let p = super::common::orders(&loss);
        println!(
            "TG nu=0 {scheme:?}: kinetic-energy loss after 1 s at 16/32/64: {loss:?}, orders {p:.2?}"
        );
        assert!(loss[0] > loss[1] && loss[1] > loss[2], "{loss:?}");
        assert!(
            loss.iter().all(|&l| l >= -1e-12),
            "energy must not grow: {loss:?}"
        );
    }
}
