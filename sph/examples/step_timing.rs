//! Wall time per phase of a solver step on the bench scene (64³ = 262,144 particles at rest in
//! a box), and the CPU time of all threads, which is less sensitive to a shared machine's load.
//!
//! `cargo run --release -p waterfall-sph --example step_timing -- f64 10 64` (`f32` or `f64`,
//! steps, particles per side of the block)
use std::time::Instant;

use waterfall_sph::Real;
use waterfall_sph::solver::{StepSize, StepTimings};

#[path = "../benches/common/block.rs"]
mod block;

/// CPU time of the whole process (s): the sum over its threads of the on-CPU nanoseconds in
/// `/proc/self/task/*/schedstat` (0 where that file does not exist).
fn cpu() -> f64 {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return 0.0;
    };
    let mut ns = 0u64;
    for t in dir.flatten() {
        if let Ok(s) = std::fs::read_to_string(t.path().join("schedstat")) {
            ns += s
                .split_whitespace()
                .next()
                .and_then(|v| v.parse::<u64>().ok())
                .unwrap_or(0);
        }
    }
    ns as f64 * 1e-9
}

/// A phase's name and how to read its time from the timings.
type Phase = (&'static str, fn(&StepTimings) -> f64);

fn run<T: Real>(steps: usize, side: usize) {
    let mut s = block::block_of::<T>(side);
    let n = s.len();
    s.step(StepSize::Adaptive).expect("stable step"); // warm-up
    let mut all: Vec<StepTimings> = Vec::with_capacity(steps);
    let (c0, w0) = (cpu(), Instant::now());
    for _ in 0..steps {
        all.push(s.step(StepSize::Adaptive).expect("stable step").timings);
    }
    let (wall, cpu_s) = (w0.elapsed().as_secs_f64(), cpu() - c0);
    let k = 1e3 / steps as f64;
    println!(
        "{n} particles, {steps} steps: wall {:.1} ms/step ({:.0} ns per particle-step), CPU {:.1} ms/step",
        wall * k,
        wall * 1e9 / (steps * n) as f64,
        cpu_s * k
    );
    // Mean and minimum over the steps of each phase (the minimum is the least disturbed by
    // other work on a shared machine).
    let phases: [Phase; 7] = [
        ("drift, sinks, emit", |t| t.drift_sinks_emit),
        ("sort", |t| t.sort),
        ("neighbours + density", |t| t.neighbours_density),
        ("pressure, class", |t| t.pressure),
        ("forces", |t| t.forces),
        ("final kick", |t| t.kick),
        ("total", |t| t.total()),
    ];
    println!("  {:<22} {:>9} {:>9}", "phase", "mean ms", "min ms");
    for (name, f) in phases {
        let mean = all.iter().map(f).sum::<f64>() * k;
        let min = all.iter().map(f).fold(f64::INFINITY, f64::min) * 1e3;
        println!("  {name:<22} {mean:9.2} {min:9.2}");
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let precision = args.next().unwrap_or_else(|| "f64".into());
    let steps = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let side = args
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or(block::SIDE);
    match precision.as_str() {
        "f32" => run::<f32>(steps, side),
        _ => run::<f64>(steps, side),
    }
}
