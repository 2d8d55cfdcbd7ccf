//! Validation: the water-column collapse of Koshizuka & Oka (1996), run in 2D (coarse, Δx = L/20).
//!
//! Column L wide and 2L high against the left wall of a tank 4L wide; surge front
//! Z = x_front/L and column height H = h/(2L) against T = t sqrt(2g/L), compared with the
//! digitised experiment at every measured point (both digitisations of the front). The finer
//! run and the error table are in `examples/dam_break.rs` and `docs/sph-solver.md`.

use waterfall_sph::nalgebra::Vector2;
use waterfall_sph::solver::{Scene, SolverParams, StepSize};

const G: f64 = 9.81;
const L: f64 = 0.146;

fn read_csv(name: &str) -> Vec<Vec<String>> {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|s| s.trim().to_string()).collect())
        .collect()
}

/// Runs the collapse to `t_max` (dimensionless T) and returns (T, Z, H) samples.
fn run(cells_per_l: usize, t_max: f64) -> Vec<(f64, f64, f64)> {
    let dx = L / cells_per_l as f64;
    let params = SolverParams::<f64, 2>::water(dx, (2.0 * G * 2.0 * L).sqrt());
    let mut s = Scene::new(
        params,
        Vector2::new(-0.1, -0.1),
        Vector2::new(4.0 * L + 0.1, 3.0 * L + 0.1),
    )
    .fluid_block(Vector2::zeros(), Vector2::new(L, 2.0 * L), Vector2::zeros())
    .box_walls(Vector2::zeros(), Vector2::new(4.0 * L, 3.0 * L), false)
    .build()
    .unwrap();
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
        s.step(StepSize::Adaptive).unwrap();
    }
    out
}

fn interpolate(samples: &[(f64, f64, f64)], t: f64) -> (f64, f64) {
    let k = samples
        .partition_point(|s| s.0 < t)
        .clamp(1, samples.len() - 1);
    let (a, b) = (samples[k - 1], samples[k]);
    let w = (t - a.0) / (b.0 - a.0);
    (a.1 + w * (b.1 - a.1), a.2 + w * (b.2 - a.2))
}

#[test]
fn dam_break_front_and_height_match_koshizuka_oka() {
    let front = read_csv("dam_break_koshizuka_oka_1996_surge_front.csv");
    let height = read_csv("dam_break_koshizuka_oka_1996_column_height.csv");
    let sim = run(20, 3.2);
    let mut worst_front: f64 = 0.0;
    for row in &front {
        let t: f64 = row[1].parse().unwrap();
        let z: f64 = row[2].parse().unwrap();
        let (zs, _) = interpolate(&sim, t);
        eprintln!(
            "{:>26} T = {t:.3}: Z exp {z:.3} sim {zs:.3} error {:+.3}",
            row[0],
            zs - z
        );
        worst_front = worst_front.max((zs - z).abs());
    }
    let mut worst_height: f64 = 0.0;
    for row in &height {
        let t: f64 = row[0].parse().unwrap();
        let h: f64 = row[1].parse().unwrap();
        if t > 3.2 {
            continue;
        }
        let (_, hs) = interpolate(&sim, t);
        eprintln!(
            "height T = {t:.3}: H exp {h:.3} sim {hs:.3} error {:+.3}",
            hs - h
        );
        worst_height = worst_height.max((hs - h).abs());
    }
    eprintln!("worst |Z error| {worst_front:.3}, worst |H error| {worst_height:.3}");
    // Tolerances of this coarse run (800 particles): 0.3 L on the front (the two digitisations
    // differ by up to 0.2 L; measured worst 0.25 L), 0.1 on H (measured worst 0.09).
    assert!(worst_front < 0.3, "surge front off by {worst_front} L");
    assert!(
        worst_height < 0.1,
        "column height off by {worst_height} (2L)"
    );
}
