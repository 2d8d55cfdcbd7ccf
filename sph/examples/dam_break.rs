//! The water-column collapse of Koshizuka & Oka (1996) in 2D at Δx = L/N (default N = 60):
//! prints the surge front Z = x_front/L and the column height H = h/(2L) against
//! T = t sqrt(2g/L) at every measured point, with the error against both digitisations of the
//! front, and the start-up time shift that minimises the RMS front error.
//!
//! `cargo run --release -p waterfall-sph --example dam_break [-- N]`

use std::time::Instant;

use waterfall_sph::nalgebra::Vector2;

#[path = "../tests/common/dam_break.rs"]
mod common;
use common::{L, interpolate, read_csv, run, scene};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("N: particles per L"))
        .unwrap_or(60);
    let dx = L / n as f64;
    let mut s = scene(n);
    println!(
        "Koshizuka & Oka (1996) dam break, 2D: L = {L} m, dx = L/{n} = {dx:.5} m, {} fluid and {} boundary particles, c = {:.2} m/s",
        s.len(),
        s.boundary_positions().len(),
        s.eos().sound_speed
    );
    let t_max = 3.3;
    let start = Instant::now();
    let sim = run(&mut s, dx, t_max);
    let wall = start.elapsed().as_secs_f64();
    println!(
        "{} steps in {wall:.1} s ({:.0} ns per particle-step); leaks: {}",
        s.steps(),
        wall * 1e9 / (s.steps() as f64 * s.len() as f64),
        s.count_outside(&Vector2::zeros(), &Vector2::new(4.0 * L, 3.0 * L))
    );

    let front = read_csv("dam_break_koshizuka_oka_1996_surge_front.csv");
    let height = read_csv("dam_break_koshizuka_oka_1996_column_height.csv");
    println!("\n| digitisation | T | Z experiment | Z simulation | error |");
    println!("|---|---|---|---|---|");
    for set in ["KO96_via_pysph", "KO96_via_SmoothedParticles"] {
        let mut sq = 0.0;
        let mut worst: f64 = 0.0;
        let mut count = 0;
        for row in front.iter().filter(|r| r[0] == set) {
            let t: f64 = row[1].parse().unwrap();
            let z: f64 = row[2].parse().unwrap();
            let (zs, _) = interpolate(&sim, t);
            println!("| {set} | {t:.3} | {z:.3} | {zs:.3} | {:+.3} |", zs - z);
            sq += (zs - z).powi(2);
            worst = worst.max((zs - z).abs());
            count += 1;
        }
        // Start-up shift: the simulation delayed by dT (gate removal in the experiment).
        let mut best = (0.0, f64::MAX);
        for k in -40..=40 {
            let shift = k as f64 * 0.01;
            let e: f64 = front
                .iter()
                .filter(|r| r[0] == set)
                .map(|r| {
                    let t: f64 = r[1].parse().unwrap();
                    let z: f64 = r[2].parse().unwrap();
                    (interpolate(&sim, (t - shift).max(0.0)).0 - z).powi(2)
                })
                .sum();
            if e < best.1 {
                best = (shift, e);
            }
        }
        println!(
            "| {set} | RMS {:.3}, max {worst:.3} | | best shift dT = {:+.2}: RMS {:.3} | |",
            (sq / count as f64).sqrt(),
            best.0,
            (best.1 / count as f64).sqrt()
        );
    }
    println!("\n| T | H experiment | H simulation | error |");
    println!("|---|---|---|---|");
    for row in &height {
        let t: f64 = row[0].parse().unwrap();
        let h: f64 = row[1].parse().unwrap();
        if t > t_max {
            continue;
        }
        let (_, hs) = interpolate(&sim, t);
        println!("| {t:.3} | {h:.3} | {hs:.3} | {:+.3} |", hs - h);
    }
}
