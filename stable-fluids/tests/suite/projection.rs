//! Eq. (15): the discrete projection.
use super::common::wavy;
use waterfall_stable_fluids::{nalgebra::Vector3, *};

fn box_case(n: usize, boundaries: Boundaries, solver: SolverKind, sphere: bool) -> StableFluids {
    let l = 1.0;
    let grid = GridSpec::new([n, n, n], l / n as f64, Vector3::zeros()).unwrap();
    let mut cfg = FluidConfig::new(grid);
    cfg.boundaries = boundaries;
    cfg.pressure_solver = solver;
    cfg.tolerance = 1e-11;
    cfg.max_iterations = 2000;
    let mut f = StableFluids::new(cfg).unwrap();
    if sphere {
        let c = Vector3::new(0.45, 0.5, 0.4);
        f.set_solid_sdf(|x| (x - c).norm() - 0.2).unwrap();
    }
    f.set_velocity_fn(|x| wavy(x, l));
    f
}

fn rel_div_after_projection(f: &mut StableFluids) -> (f64, SolveStats) {
    let before = f.max_abs_divergence();
    let s = f.project();
    (f.max_abs_divergence() / before, s)
}

/// A converged solve leaves |∇·u| ≤ 1e-8 of what it was, for both Krylov solvers, for the
/// all-Neumann closed box (null space removed), an open top (Dirichlet) and a solid sphere.
#[test]
fn converged_projection_leaves_divergence_below_1e_minus_8() {
    use Boundary::*;
    let open_top = Boundaries {
        faces: [Wall, Wall, Wall, Wall, Wall, Open],
    };
    let inflow = Boundaries {
        faces: [
            Inflow(Vector3::new(0.5, 0.0, 0.0)),
            Open,
            Wall,
            Wall,
            Wall,
            Wall,
        ],
    };
    for solver in [SolverKind::MgPcg, SolverKind::MicCg] {
        for (name, b) in [
            ("closed", Boundaries::closed_box()),
            ("open top", open_top),
            ("inflow/outflow", inflow),
        ] {
            for sphere in [false, true] {
                let mut f = box_case(20, b, solver, sphere);
                let (r, s) = rel_div_after_projection(&mut f);
                println!(
                    "{solver:?} {name} sphere={sphere}: max|div| after/before = {r:.2e}, {} it, residual {:.2e}",
                    s.iterations, s.relative_residual
                );
                assert!(r <= 1e-8, "{solver:?} {name} sphere={sphere}: {r:e}");
                // no flow through the sphere's faces
                if sphere {
                    let c = Vector3::new(0.45, 0.5, 0.4);
                    assert!(f.sample_velocity(&c).norm() < 1e-12);
                }
            }
        }
    }
}

/// Stam's 20 Gauss–Seidel sweeps do not converge: the remaining residual is measured and
/// reported (docs/stable-fluids.md), here at 32³ in a closed box.
#[test]
fn gauss_seidel_20_sweeps_leaves_a_large_residual() {
    let mut f = box_case(
        32,
        Boundaries::closed_box(),
        SolverKind::GaussSeidel { sweeps: 20 },
        false,
    );
    let (r, s) = rel_div_after_projection(&mut f);
    println!(
        "GS-20 at 32^3: relative residual {:.3}, max|div| after/before {:.3}",
        s.relative_residual, r
    );
    assert!(
        s.relative_residual > 0.1 && s.relative_residual < 1.0,
        "{}",
        s.relative_residual
    );
    assert_eq!(s.iterations, 20);
    // and the converged solver on the same field
    let mut g = box_case(32, Boundaries::closed_box(), SolverKind::MgPcg, false);
    let (_, sg) = rel_div_after_projection(&mut g);
    println!(
        "MGPCG at 32^3: {} iterations, relative residual {:.2e}",
        sg.iterations, sg.relative_residual
    );
    assert!(sg.relative_residual <= 1e-11);
}

/// Projecting a projected field changes it by round-off only.
#[test]
fn projection_is_idempotent() {
    let mut f = box_case(16, Boundaries::open_sky(), SolverKind::MgPcg, true);
    f.project();
    let once = f.velocity().clone();
    let s = f.project();
    let twice = f.velocity();
    let mut diff = 0.0f64;
    let mut scale = 0.0f64;
    for a in 0..3 {
        for (p, q) in once.component(a).data.iter().zip(&twice.component(a).data) {
            diff = diff.max((p - q).abs());
            scale = scale.max(p.abs());
        }
    }
    println!(
        "second projection: {} it, max change {:.2e} of max speed {:.2}",
        s.iterations, diff, scale
    );
    assert!(diff <= 1e-9 * scale);
}

/// The Krylov solvers agree with a dense LU solve by faer of the same 6³ operator.
#[test]
fn solvers_match_dense_faer_reference() {
    use faer::Mat;
    use faer::linalg::solvers::Solve;
    let n = 6;
    let dims = [n, n, n];
    let cells = n * n * n;
    let mut active = vec![true; cells];
    active[2 + n * (3 + n * 2)] = false; // one solid cell
    active[3 + n * (3 + n * 2)] = false;
    for (shift, coef, dirichlet) in [
        (0.0, 1.0, [false, false, false, false, false, true]),
        (1.0, 0.7, [false; 6]),
    ] {
        let st = Stencil::from_mask(dims, [false; 3], &active, dirichlet, shift, coef);
        let mut a = Mat::<f64>::zeros(cells, cells);
        let mut e = vec![0.0; cells];
        let mut col = vec![0.0; cells];
        for j in 0..cells {
            e.iter_mut().for_each(|v| *v = 0.0);
            e[j] = 1.0;
            solvers::apply_operator(&st, &e, &mut col);
            for i in 0..cells {
                a[(i, j)] = col[i];
            }
            if !active[j] {
                a[(j, j)] = 1.0; // identity row for the solid cells (x = 0)
            }
        }
        let b: Vec<f64> = (0..cells)
            .map(|i| {
                if active[i] {
                    ((i * 37 % 11) as f64 - 5.0) * 0.1
                } else {
                    0.0
                }
            })
            .collect();
        let rhs = Mat::<f64>::from_fn(cells, 1, |i, _| b[i]);
        let x_ref = a.partial_piv_lu().solve(&rhs);
        for kind in [SolverKind::MgPcg, SolverKind::MicCg] {
            let mut s = kind.build();
            let mut x = vec![0.0; cells];
            let st_ = s.solve(&st, &b, &mut x, 1e-13, 1000);
            let err = (0..cells)
                .map(|i| (x[i] - x_ref[(i, 0)]).abs())
                .fold(0.0, f64::max);
            let scale = (0..cells).map(|i| x_ref[(i, 0)].abs()).fold(0.0, f64::max);
            println!(
                "{kind:?} shift {shift}: {} it, max error vs faer LU {:.2e} (scale {:.2})",
                st_.iterations, err, scale
            );
            assert!(err <= 1e-9 * scale, "{kind:?}: {err:e}");
        }
    }
}

/// MGPCG needs far fewer iterations than MICCG, and its count barely grows with the grid
/// (measured here at 16³ and 32³).
#[test]
fn multigrid_iterations_are_nearly_grid_independent() {
    let mut its = vec![];
    for n in [16, 32] {
        let mut f = box_case(n, Boundaries::open_sky(), SolverKind::MgPcg, false);
        f.set_tolerance(1e-8, 500).unwrap();
        let s = f.project();
        let mut g = box_case(n, Boundaries::open_sky(), SolverKind::MicCg, false);
        g.set_tolerance(1e-8, 500).unwrap();
        let t = g.project();
        println!(
            "{n}^3: MGPCG {} it, MICCG {} it",
            s.iterations, t.iterations
        );
        assert!(s.iterations < t.iterations);
        its.push(s.iterations);
    }
    assert!(its[1] <= its[0] + 4, "{its:?}");
}
