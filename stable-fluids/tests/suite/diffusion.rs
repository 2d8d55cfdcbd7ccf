//! Implicit diffusion (the ν∇²u term of Eq. 14, and κ∇² of the scalars): heat kernel.
use waterfall_stable_fluids::{nalgebra::Vector3, *};

/// Run a 2D Gaussian (returns also the field) of σ0 = 0.05 m through diffusion with κ = 2e-3 m²/s for 1 s;
/// returns (measured variance per axis, analytic σ0² + 2κt, relative peak error vs the heat
/// kernel peak σ0²/σ²).
fn heat(n: usize, steps: usize) -> (f64, f64, f64, Vec<f64>) {
    let l = 1.0;
    let grid = GridSpec::new([n, n, 1], l / n as f64, Vector3::zeros()).unwrap();
    let mut cfg = FluidConfig::new(grid);
    cfg.boundaries = Boundaries::periodic();
    cfg.buoyancy = Buoyancy::None;
    cfg.viscosity = 0.0;
    let kappa = 2e-3;
    cfg.scalar_diffusivity = kappa;
    let mut f = StableFluids::new(cfg).unwrap();
    let (s0, c) = (0.05, Vector3::new(0.5, 0.5, 0.0));
    f.set_vapour_fn(|x| (-((x - c).xy().norm_squared()) / (2.0 * s0 * s0)).exp())
        .unwrap();
    let m0: f64 = f.vapour_field().values.iter().sum();
    let t = 1.0;
    for _ in 0..steps {
        f.step(t / steps as f64).unwrap();
    }
    let g = f.grid().clone();
    let v = f.vapour_field().values;
    let (mut m, mut mx) = (0.0, 0.0);
    for j in 0..n {
        for i in 0..n {
            let x = g.cell_centre(i, j, 0);
            let w = v[g.index(i, j, 0)];
            m += w;
            mx += w * (x.x - c.x).powi(2);
        }
    }
    assert!(
        (m - m0).abs() <= 1e-12 * m0,
        "diffusion must conserve the scalar: {m} vs {m0}"
    );
    let var = mx / m;
    let exact = s0 * s0 + 2.0 * kappa * t;
    let peak = v.iter().cloned().fold(0.0, f64::max);
    // the sampled initial peak is 1; the kernel's peak is σ0²/σ² in 2D
    (
        var,
        exact,
        (peak - s0 * s0 / exact).abs() / (s0 * s0 / exact),
        v.to_vec(),
    )
}

/// σ² = σ0² + 2κt: the discrete second moment grows exactly (the 5-point Laplacian preserves
/// it under backward Euler), so the variance matches to 0.1 %; the peak matches the heat
/// kernel's σ0²/σ² within 1 %; and the time error of backward Euler is first order in Δt
/// (measured from the differences between runs with 10, 20 and 40 steps on the same grid).
#[test]
fn gaussian_diffuses_as_the_heat_kernel() {
    let mut time_errs = vec![];
    let mut last_peak = 1.0;
    let mut prev: Option<Vec<f64>> = None;
    for steps in [10, 20, 40] {
        let (var, exact, pe, v) = heat(64, steps);
        println!(
            "{steps} steps: variance {var:.6e} vs σ0²+2κt {exact:.6e} (rel {:.2e}); peak error vs kernel {pe:.3e}",
            (var - exact).abs() / exact
        );
        assert!((var - exact).abs() <= 1e-3 * exact);
        if let Some(p) = prev {
            time_errs.push(
                v.iter()
                    .zip(&p)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max),
            );
        }
        prev = Some(v);
        last_peak = pe;
    }
    println!("max |u(dt) - u(dt/2)|: {time_errs:?}");
    assert!(last_peak < 0.01, "{last_peak}");
    let p = super::common::orders(&time_errs);
    println!("time-error orders: {p:.2?}");
    assert!(p.iter().all(|&o| o > 0.8 && o < 1.2), "{p:?}");
}
