//! One full solver step (neighbour lists, density, forces, integration, classification) of a
//! 3D block of 64³ = 262,144 water particles resting in a box open at the top, f64 and f32.
//!
//! `cargo bench -p waterfall-sph --bench solver -- --measurement-time 5 --warm-up-time 1 --sample-size 10`
//! Divide the time per iteration by 262,144 for ns per particle-step.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use waterfall_sph::solver::StepSize;

#[path = "common/block.rs"]
mod block;
use block::{SIDE, block};

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("solver_step_262144");
    group.throughput(Throughput::Elements((SIDE * SIDE * SIDE) as u64));
    let mut s64 = block::<f64>();
    group.bench_function("f64", |b| {
        b.iter(|| s64.step(StepSize::Adaptive).expect("stable step"))
    });
    let mut s32 = block::<f32>();
    group.bench_function("f32", |b| {
        b.iter(|| s32.step(StepSize::Adaptive).expect("stable step"))
    });
    group.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
