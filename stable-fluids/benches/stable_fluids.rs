//! One full Stable Fluids step (buoyancy + advection + projection + scalar transport) of a
//! rising warm, moist plume at 64³, 80³ (the paper's grid) and 128³ for each pressure solver.
//!
//! Short run: `cargo bench -p waterfall-stable-fluids -- --measurement-time 5 --warm-up-time 1 --sample-size 10`.
//! Each configuration prints the final relative residual of its pressure solve.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use waterfall_stable_fluids::{nalgebra::Vector3, *};

fn scene(n: usize, kind: SolverKind) -> StableFluids {
    let h = 80.0 / n as f64; // an 80 m cube whatever the resolution
    let grid = GridSpec::new([n, n, n], h, Vector3::zeros()).unwrap();
    let mut cfg = FluidConfig::new(grid);
    cfg.boundaries = Boundaries::open_sky();
    cfg.pressure_solver = kind;
    let c = Vector3::new(40.0, 40.0, 12.0);
    cfg.sources = vec![
        Source::Vapour {
            position: c,
            rate: 0.5,
        },
        Source::Temperature {
            position: c,
            temperature: 330.0,
        },
    ];
    let mut f = StableFluids::new(cfg).unwrap();
    f.set_velocity_fn(|x| {
        Vector3::new(
            (x.y / 13.0).sin(),
            (x.z / 16.0).cos(),
            0.5 * (x.x / 11.0).sin(),
        )
    });
    f.set_temperature_fn(|x| {
        if (x - c).norm() < 12.0 {
            303.15
        } else {
            293.15
        }
    })
    .unwrap();
    f.set_vapour_fn(|x| if (x - c).norm() < 12.0 { 0.005 } else { 0.0 })
        .unwrap();
    f.project();
    f
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("stable_fluids_step");
    group.sample_size(10);
    let dt = 0.5;
    for n in [64usize, 80, 128] {
        let kinds: Vec<SolverKind> = if n == 128 {
            vec![SolverKind::GaussSeidel { sweeps: 20 }, SolverKind::MgPcg]
        } else {
            vec![
                SolverKind::GaussSeidel { sweeps: 20 },
                SolverKind::MicCg,
                SolverKind::MgPcg,
            ]
        };
        for kind in kinds {
            let mut f = scene(n, kind);
            let r = f.step(dt).unwrap();
            let name = f.solver_name();
            eprintln!(
                "{n}^3 {name}: {} iterations, final relative residual {:.2e}, {:.1} ms (project {:.1} ms, advect {:.1} ms, scalars {:.1} ms)",
                r.pressure.iterations,
                r.pressure.relative_residual,
                1e3 * (r.timings.forces
                    + r.timings.advect_velocity
                    + r.timings.diffuse_velocity
                    + r.timings.project
                    + r.timings.scalars),
                1e3 * r.timings.project,
                1e3 * r.timings.advect_velocity,
                1e3 * r.timings.scalars
            );
            group.bench_function(BenchmarkId::new(name, format!("{n}^3")), |b| {
                b.iter(|| black_box(f.step(dt).unwrap().pressure.relative_residual))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
