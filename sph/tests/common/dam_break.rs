//! The Koshizuka & Oka (1996) water-column collapse shared by `tests/dam_break.rs` (coarse, in
//! `cargo test`) and `examples/dam_break.rs` (finer, prints the error table): the scene, the
//! measured front and height, and the validation data.
//!
//! Column L wide and 2L high against the left wall of a tank 4L wide; surge front
//! Z = x_front/L and column height H = h/(2L) against T = t sqrt(2g/L).

use waterfall_sph::nalgebra::Vector2;
use waterfall_sph::solver::{Scene, Solver, SolverParams, StepSize};

/// Gravity (m/s²).
pub const G: f64 = 9.81;
/// Column width L (m) of the experiment.
pub const L: f64 = 0.146;

/// Rows of a validation CSV in `tests/data/` (header skipped), each split at commas.
pub fn read_csv(name: &str) -> Vec<Vec<String>> {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(path)
        .expect("validation csv")
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|s| s.trim().to_string()).collect())
        .collect()
}

/// The collapse at Δx = L / `cells_per_l`.
pub fn scene(cells_per_l: usize) -> Solver<f64, 2> {
    let dx = L / cells_per_l as f64;
    let params = SolverParams::<f64, 2>::water(dx, (2.0 * G * 2.0 * L).sqrt());
    Scene::new(
        params,
        Vector2::new(-0.1, -0.1),
        Vector2::new(4.0 * L + 0.1, 3.0 * L + 0.1),
    )
    .fluid_block(Vector2::zeros(), Vector2::new(L, 2.0 * L), Vector2::zeros())
    .box_walls(Vector2::zeros(), Vector2::new(4.0 * L, 3.0 * L), false)
    .build()
    .expect("dam-break scene")
}

/// Steps `s` (particle spacing `dx`, m) to the dimensionless time `t_max` and returns the
/// (T, Z, H) samples, one per step.
pub fn run(s: &mut Solver<f64, 2>, dx: f64, t_max: f64) -> Vec<(f64, f64, f64)> {
    let scale = (2.0 * G / L).sqrt();
    let mut out = Vec::new();
    loop {
        let t = s.time() * scale;
        let front = s.positions().iter().map(|x| x.x).fold(f64::MIN, f64::max) + 0.5 * dx;
        let height = s
            .positions()
            .iter()
            .filter(|x| x.x < 2.0 * dx)
            .map(|x| x.y)
            .fold(0.0, f64::max)
            + 0.5 * dx;
        out.push((t, front / L, height / (2.0 * L)));
        if t >= t_max {
            break;
        }
        s.step(StepSize::Adaptive).expect("stable run");
    }
    out
}

/// Linear interpolation of the (Z, H) samples at the dimensionless time `t`.
pub fn interpolate(samples: &[(f64, f64, f64)], t: f64) -> (f64, f64) {
    let k = samples
        .partition_point(|s| s.0 < t)
        .clamp(1, samples.len() - 1);
    let (a, b) = (samples[k - 1], samples[k]);
    let w = (t - a.0) / (b.0 - a.0);
    (a.1 + w * (b.1 - a.1), a.2 + w * (b.2 - a.2))
}
