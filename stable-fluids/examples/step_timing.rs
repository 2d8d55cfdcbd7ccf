//! CPU time per Stable Fluids step (on-CPU time of all threads, robust on a shared machine).
//! `RAYON_NUM_THREADS=1 cargo run --release -p waterfall-stable-fluids --example step_timing -- 80 mg` (`gs`, `mic`, `mg`).
use waterfall_stable_fluids::{nalgebra::Vector3, *};

/// CPU time of the whole process (s): the sum over its threads of the on-CPU nanoseconds in
/// `/proc/self/task/*/schedstat` (nanosecond resolution, not the 10 ms clock ticks of
/// `/proc/self/stat`).
fn cpu() -> f64 {
    let mut ns = 0u64;
    for t in std::fs::read_dir("/proc/self/task").unwrap() {
        let p = t.unwrap().path().join("schedstat");
        if let Ok(s) = std::fs::read_to_string(p) {
            ns += s.split_whitespace().next().unwrap().parse::<u64>().unwrap();
        }
    }
    ns as f64 * 1e-9
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(80);
    let which = std::env::args().nth(2).unwrap_or_else(|| "mg".into());
    let kind = match which.as_str() {
        "gs" => SolverKind::GaussSeidel { sweeps: 20 },
        "mic" => SolverKind::MicCg,
        _ => SolverKind::MgPcg,
    };
    let h = 80.0 / n as f64;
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
    let steps = 6;
    let mut tot = [0.0; 5];
    let c0 = cpu();
    for _ in 0..steps {
        let r = f.step(0.5).unwrap();
        let t = r.timings;
        for (a, b) in tot.iter_mut().zip([
            t.forces,
            t.advect_velocity,
            t.diffuse_velocity,
            t.project,
            t.scalars,
        ]) {
            *a += b;
        }
        println!(
            "{n}^3 {}: it {} res0 {:.2e} res {:.2e} cfl {:.2} viscous {:?}",
            f.solver_name(),
            r.pressure.iterations,
            r.pressure.initial_relative_residual,
            r.pressure.relative_residual,
            r.cfl,
            r.viscosity.map(|v| (
                v.iterations,
                v.initial_relative_residual,
                v.relative_residual
            ))
        );
    }
    let c1 = cpu();
    println!(
        "{n}^3 {}: CPU {:.1} ms/step; wall split (ms/step) forces {:.1} advect {:.1} diffuse {:.1} project {:.1} scalars {:.1}",
        f.solver_name(),
        (c1 - c0) * 1e3 / steps as f64,
        tot[0] * 1e3 / steps as f64,
        tot[1] * 1e3 / steps as f64,
        tot[2] * 1e3 / steps as f64,
        tot[3] * 1e3 / steps as f64,
        tot[4] * 1e3 / steps as f64
    );
}
