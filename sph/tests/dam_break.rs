//! Validation: the water-column collapse of Koshizuka & Oka (1996), run in 2D (coarse, Δx = L/20).
//!
//! Column L wide and 2L high against the left wall of a tank 4L wide; surge front
//! Z = x_front/L and column height H = h/(2L) against T = t sqrt(2g/L), compared with the
//! digitised experiment at every measured point (both digitisations of the front). The finer
//! run and the error table are in `examples/dam_break.rs` and `docs/sph-solver.md`.

#[path = "common/dam_break.rs"]
mod common;
use common::{L, interpolate, read_csv, run, scene};

/// Runs the collapse at Δx = L/`cells_per_l` to `t_max` (dimensionless T).
fn collapse(cells_per_l: usize, t_max: f64) -> Vec<(f64, f64, f64)> {
    run(&mut scene(cells_per_l), L / cells_per_l as f64, t_max)
}

#[test]
fn dam_break_front_and_height_match_koshizuka_oka() {
    let front = read_csv("dam_break_koshizuka_oka_1996_surge_front.csv");
    let height = read_csv("dam_break_koshizuka_oka_1996_column_height.csv");
    let sim = collapse(20, 3.2);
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
