//! Hydrostatic column at rest (2D, default parameters): after 1 s the mid-depth pressure is
//! within 5 % of ρ0 g h and the particles stay within a fraction of Δx of their rest positions.
//!
//! Analytic answer: p(z) = ρ0 g (z_top − z). The column starts at hydrostatic equilibrium
//! (`Scene::hydrostatic_block`) in a box open at the top.

use std::collections::HashMap;

use waterfall_sph::nalgebra::Vector2;
use waterfall_sph::solver::{Scene, SolverParams, StepSize};

struct Outcome {
    pressure_error: f64,
    max_displacement: f64,
    interior_mean_displacement: f64,
    wall_mean_displacement: f64,
}

fn column(dx: f64, width: f64, height: f64, t_end: f64) -> Outcome {
    let g = 9.81;
    let params = SolverParams::<f64, 2>::water(dx, (2.0 * g * height).sqrt());
    let mut s = Scene::new(
        params,
        Vector2::new(-0.2, -0.2),
        Vector2::new(width + 0.2, 2.0 * height + 0.2),
    )
    .hydrostatic_block(Vector2::zeros(), Vector2::new(width, height))
    .box_walls(Vector2::zeros(), Vector2::new(width, 1.5 * height), true)
    .build()
    .unwrap();
    let rest: HashMap<u64, Vector2<f64>> = s
        .ids()
        .iter()
        .zip(s.positions())
        .map(|(&i, &x)| (i, x))
        .collect();
    while s.time() < t_end {
        s.step(StepSize::Adaptive).unwrap();
    }
    // Mid-depth pressure: the middle row, away from the side walls.
    let top = s.positions().iter().map(|x| x.y).fold(f64::MIN, f64::max) + 0.5 * dx;
    let y_mid = 0.5 * height;
    let (mut sum, mut cnt) = (0.0, 0);
    for (x, p) in s.positions().iter().zip(s.pressures()) {
        if (x.y - y_mid).abs() < 0.5 * dx && x.x > 0.25 * width && x.x < 0.75 * width {
            sum += p;
            cnt += 1;
        }
    }
    assert!(cnt > 0);
    let p_mid = sum / cnt as f64;
    let expected = 1000.0 * g * (top - y_mid);
    let (mut max_d, mut interior, mut wall) = (0.0f64, (0.0, 0), (0.0, 0));
    for (i, x) in s.ids().iter().zip(s.positions()) {
        let r = rest[i];
        let d = (x - r).norm() / dx;
        max_d = max_d.max(d);
        let band = if r.x < 2.0 * dx || r.x > width - 2.0 * dx {
            &mut wall
        } else {
            &mut interior
        };
        band.0 += d;
        band.1 += 1;
    }
    let o = Outcome {
        pressure_error: (p_mid - expected).abs() / expected,
        max_displacement: max_d,
        interior_mean_displacement: interior.0 / interior.1 as f64,
        wall_mean_displacement: wall.0 / wall.1 as f64,
    };
    eprintln!(
        "dx = {dx} m: p_mid = {p_mid:.1} Pa, rho0 g h = {expected:.1} Pa (error {:.2} %); \
         displacement / dx: interior mean {:.3}, next to walls mean {:.3}, max {:.3}; {} steps",
        100.0 * o.pressure_error,
        o.interior_mean_displacement,
        o.wall_mean_displacement,
        o.max_displacement,
        s.steps()
    );
    o
}

#[test]
fn hydrostatic_column_keeps_pressure_and_positions() {
    let o = column(0.01, 0.2, 0.4, 1.0);
    assert!(
        o.pressure_error < 0.05,
        "mid-depth pressure error {}",
        o.pressure_error
    );
    assert!(
        o.interior_mean_displacement < 0.5,
        "interior mean displacement {} dx",
        o.interior_mean_displacement
    );
    assert!(
        o.wall_mean_displacement < 0.5,
        "mean displacement next to the walls {} dx",
        o.wall_mean_displacement
    );
    assert!(
        o.max_displacement < 1.5,
        "max displacement {} dx",
        o.max_displacement
    );
}
