//! One full Stable Fluids step (buoyancy + advection + projection + scalar transport) of a
//! rising warm, moist plume at 64³, 80³ (the paper's grid) and 128³ for each pressure solver.
//!
//! Short run: `cargo bench -p waterfall-stable-fluids -- --measurement-time 5 --warm-up-time 1 --sample-size 10`.
//! Each configuration prints the final relative residual of its pressure solve.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use waterfall_stable_fluids::*;

#[path = "common/plume.rs"]
mod plume;
use plume::scene;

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
