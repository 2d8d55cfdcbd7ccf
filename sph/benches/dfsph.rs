//! DFSPH against WCSPH per simulated second on the same 2D dam break (Koshizuka & Oka 1996,
//! `waterfall_sph::validation::dam_break`, N = 20, 800 particles, no-slip walls), both in one
//! criterion group so that their ratio is measured in the same run.
//!
//! Each iteration advances a fresh collapse over the first 0.25 s of simulated time (T = 2.9, the surge before it reaches the far wall)
//! with adaptive steps; the time per iteration × 4 is the cost per simulated second. The
//! density errors: DFSPH with its default tolerance η_ρ = 0.05 %; WCSPH (sound speed
//! `max_speed / sqrt(η)`) at η = 0.1 %, whose measured error is just below DFSPH's (the
//! equal-error comparison), and at η = 0.5 %. The measured worst average density errors
//! `⟨max(ρ − ρ0, 0)⟩/ρ0` are printed once before the measurement.
//!
//! `cargo bench -p waterfall-sph --bench dfsph -- --measurement-time 10 --sample-size 10`

use criterion::{Criterion, criterion_group, criterion_main};
use waterfall_sph::solver::{PressureSolver, Solver, StepSize, WallModel};
use waterfall_sph::validation::dam_break::{params, scene_from};

/// Simulated time per iteration, s.
const T_SIM: f64 = 0.25;

fn wcsph_at(eta: f64) -> Solver<f64, 2> {
    let mut p = params(20, WallModel::water_no_slip());
    p.density_error = eta;
    scene_from(p).expect("WCSPH dam break")
}

/// WCSPH at the bound η = 0.5 % (measured worst average density error over the 0.25 s:
/// 0.149 %, 2.7× DFSPH's 0.055 %).
fn wcsph_loose() -> Solver<f64, 2> {
    wcsph_at(5.0e-3)
}

/// WCSPH at the bound η = 0.1 % (measured 0.041 %, just below DFSPH's 0.055 %: the
/// equal-error comparison, slightly in WCSPH's favour).
fn wcsph() -> Solver<f64, 2> {
    wcsph_at(1.0e-3)
}

fn dfsph() -> Solver<f64, 2> {
    let mut p = params(20, WallModel::water_no_slip());
    p.pressure_solver = PressureSolver::dfsph();
    scene_from(p).expect("DFSPH dam break")
}

/// Advances `s` to `T_SIM`; returns the largest average density error of its steps.
fn advance(s: &mut Solver<f64, 2>) -> f64 {
    let mut worst = 0.0f64;
    while s.time() < T_SIM {
        s.step(StepSize::Adaptive).expect("stable step");
        worst = worst.max(s.average_density_error());
    }
    worst
}

fn bench_dam_break(c: &mut Criterion) {
    for (name, make) in [
        ("wcsph eta 0.5 %", wcsph_loose as fn() -> Solver<f64, 2>),
        ("wcsph eta 0.1 %", wcsph),
        ("dfsph", dfsph),
    ] {
        let mut s = make();
        let worst = advance(&mut s);
        let iters = s
            .dfsph_stats()
            .map(|d| {
                format!(
                    ", {:.1} density iterations per step",
                    d.total_density_iterations as f64 / s.steps() as f64
                )
            })
            .unwrap_or_default();
        eprintln!(
            "{name}: {} steps to {T_SIM} s, worst average density error {:.4} %{iters}",
            s.steps(),
            100.0 * worst
        );
    }
    let mut group = c.benchmark_group("dam_break_n20_per_0.25s");
    group.sample_size(10);
    group.bench_function("wcsph_eta_0.5pct", |b| {
        b.iter_batched(
            wcsph_loose,
            |mut s| advance(&mut s),
            criterion::BatchSize::LargeInput,
        )
    });
    group.bench_function("wcsph_eta_0.1pct", |b| {
        b.iter_batched(
            wcsph,
            |mut s| advance(&mut s),
            criterion::BatchSize::LargeInput,
        )
    });
    group.bench_function("dfsph_eta_0.05pct", |b| {
        b.iter_batched(
            dfsph,
            |mut s| advance(&mut s),
            criterion::BatchSize::LargeInput,
        )
    });
    group.finish();
}

criterion_group!(benches, bench_dam_break);
criterion_main!(benches);
