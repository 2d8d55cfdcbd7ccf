//! Hydrostatic column at rest (2D, default parameters): over the second half of 1 s the
//! time-averaged mid-depth pressure is within 5 % of ρ0 g h and the particles stay within a
//! fraction of Δx of their rest positions. (A snapshot is not a fair measure: the acoustic mode
//! of the weakly compressible column, period 4H/c, is undamped by the frictionless and no-slip
//! walls of issue 16 and swings the mid-depth pressure by about ±8 %; the wall friction of the
//! old default damped it.)
//!
//! Analytic answer: p(z) = ρ0 g (z_top − z). The column starts at hydrostatic equilibrium
//! (`Scene::hydrostatic_block`) in a box open at the top.

use std::collections::HashMap;

use waterfall_sph::nalgebra::Vector2;
use waterfall_sph::solver::{PressureSolver, Scene, Solver, SolverParams, StepSize};

struct Outcome {
    /// Relative error of the mid-depth pressure (averaged over the middle row and over the
    /// second half of the run).
    pressure_error: f64,
    /// Relative L2 error of p(z) against ρ0 g (z_top − z) over the interior (more than 2h from
    /// the side walls, the bottom and the free surface).
    profile_error: f64,
    /// As `profile_error`, for the time average over the second half of the run, in bands of
    /// height Δx.
    mean_profile_error: f64,
    max_displacement: f64,
    interior_mean_displacement: f64,
    wall_mean_displacement: f64,
}

/// A column `width` × `height` (m) at Δx = `dx` (m), at rest in a box open at the top, with
/// the default parameters but the pressure solver `solver` (also the DFSPH tests' column).
pub(crate) fn column_scene(
    dx: f64,
    width: f64,
    height: f64,
    solver: PressureSolver<f64>,
) -> Solver<f64, 2> {
    let g = 9.81;
    let mut params = SolverParams::<f64, 2>::water(dx, (2.0 * g * height).sqrt());
    params.pressure_solver = solver;
    Scene::new(
        params,
        Vector2::new(-0.2, -0.2),
        Vector2::new(width + 0.2, 2.0 * height + 0.2),
    )
    .hydrostatic_block(Vector2::zeros(), Vector2::new(width, height))
    .box_walls(Vector2::zeros(), Vector2::new(width, 1.5 * height), true)
    .build()
    .unwrap()
}

fn column(dx: f64, width: f64, height: f64, t_end: f64) -> Outcome {
    let g = 9.81;
    let mut s = column_scene(dx, width, height, PressureSolver::Wcsph);
    let rest: HashMap<u64, Vector2<f64>> = s
        .ids()
        .iter()
        .zip(s.positions())
        .map(|(&i, &x)| (i, x))
        .collect();
    // Time average over the second half of the run of the interior pressure profile, in
    // horizontal bands of height Δx: the acoustic oscillations of the weakly compressible
    // fluid (period 4H/c, undamped but for the artificial viscosity) average out.
    let bands = (height / dx).ceil() as usize + 4;
    let (mut p_band, mut exact_band, mut n_band) =
        (vec![0.0; bands], vec![0.0; bands], vec![0usize; bands]);
    let (mut mid_sum, mut mid_exact) = (0.0, 0.0);
    while s.time() < t_end {
        s.step(StepSize::Adaptive).unwrap();
        if s.time() >= 0.5 * t_end && s.steps() % 4 == 0 {
            let h = s.support_radius();
            let top = s.positions().iter().map(|x| x.y).fold(f64::MIN, f64::max) + 0.5 * dx;
            let y_mid = 0.5 * height;
            let (mut sum, mut cnt) = (0.0, 0);
            for (x, p) in s.positions().iter().zip(s.pressures()) {
                if (x.y - y_mid).abs() < 0.5 * dx && x.x > 0.25 * width && x.x < 0.75 * width {
                    sum += p;
                    cnt += 1;
                }
            }
            mid_sum += sum / cnt.max(1) as f64;
            mid_exact += 1000.0 * g * (top - y_mid);
            for (x, p) in s.positions().iter().zip(s.pressures()) {
                if x.x > 2.0 * h && x.x < width - 2.0 * h && x.y > 2.0 * h && x.y < top - 2.0 * h {
                    let b = ((x.y / dx) as usize).min(bands - 1);
                    p_band[b] += p;
                    exact_band[b] += 1000.0 * g * (top - x.y);
                    n_band[b] += 1;
                }
            }
        }
    }
    let (mut ea, mut pa) = (0.0, 0.0);
    for b in 0..bands {
        if n_band[b] > 0 {
            let (pm, em) = (
                p_band[b] / n_band[b] as f64,
                exact_band[b] / n_band[b] as f64,
            );
            ea += (pm - em).powi(2);
            pa += em * em;
        }
    }
    let mean_profile_error = (ea / pa).sqrt();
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
    let h = s.support_radius();
    let (mut e2, mut p2) = (0.0, 0.0);
    for (x, p) in s.positions().iter().zip(s.pressures()) {
        if x.x > 2.0 * h && x.x < width - 2.0 * h && x.y > 2.0 * h && x.y < top - 2.0 * h {
            let exact = 1000.0 * g * (top - x.y);
            e2 += (p - exact).powi(2);
            p2 += exact * exact;
        }
    }
    let profile_error = (e2 / p2).sqrt();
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
        pressure_error: (mid_sum - mid_exact).abs() / mid_exact,
        profile_error,
        mean_profile_error,
        max_displacement: max_d,
        interior_mean_displacement: interior.0 / interior.1 as f64,
        wall_mean_displacement: wall.0 / wall.1 as f64,
    };
    eprintln!(
        "dx = {dx} m: time-averaged mid-depth pressure error {:.2} %; at the end p_mid = {p_mid:.1} Pa, rho0 g h = {expected:.1} Pa; \
         profile L2 error {:.2} % (time-averaged {:.2} %); displacement / dx: interior mean {:.3}, next to walls mean \
         {:.3}, max {:.3}; {} steps",
        100.0 * o.pressure_error,
        100.0 * o.profile_error,
        100.0 * o.mean_profile_error,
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

/// The same column at Δx = 2, 1 and 0.5 cm (1 s each): the interior pressure profile,
/// time-averaged over the second half second, stays within 5 % of ρ0 g (z_top − z) at every
/// resolution.
///
/// This is not a convergence test, and says so: measured, the errors are 3.2 %, 1.6 % and
/// 2.1 %. A weakly compressible column does not converge in pressure with Δx alone: acoustic
/// waves (period 4H/c) and the wall layers leave an error of a few percent at every
/// resolution, and a stiffer equation of state (density error bound η = 0.25 % instead of 1 %
/// at Δx = 1 cm) gave 2.9 %, more rather than less. The snapshot error at t = 0.5 s grew with
/// refinement (5.9 %, 6.5 %, 10.9 %): the averaging is what makes the test meaningful.
#[test]
fn hydrostatic_profile_at_three_resolutions() {
    let errs: Vec<f64> = [0.02, 0.01, 0.005]
        .iter()
        .map(|&dx| column(dx, 0.2, 0.4, 1.0).mean_profile_error)
        .collect();
    eprintln!("time-averaged profile errors {errs:?}");
    assert!(errs.iter().all(|&e| e < 0.05), "{errs:?}");
}
