//! The spray cloud of finished runs, side by side: `waterfall charts --runs RUN...`.
//!
//! Each run folder's `cloud.csv` (one row per frame, [`Plume`]) gives the cloud's mass (kg:
//! the mist when the run has `cloud.mist`, else the vapour), its top above the basin (m: the upper face of the highest cell above
//! 1 % of the frame's peak density) and the fastest air within 10 m of the basin (m/s); the
//! run's `scene.toml` names it by what the comparison varies: `cloud.coupling`,
//! `spray.attenuation` (C_a of Eq. 4) and `cloud.mist_at_birth`. Nothing is simulated here:
//! the chart shows the runs as they were made (docs/cloud.md lists the commands).

use std::path::{Path, PathBuf};

use waterfall_coupling::Scene;
use waterfall_coupling::plume::Plume;

use super::Outcome;
use super::plot::{Chart, Legend, Series, colour, draw};
use crate::error::{CliError, Result};
use crate::scene_file;

/// One run's frames and its label.
struct RunCloud {
    label: String,
    frames: Vec<Plume>,
}

fn label(scene: &Scene) -> String {
    let coupling = match scene.cloud.coupling {
        waterfall_coupling::scene::CloudCoupling::OneWay => "one-way",
        waterfall_coupling::scene::CloudCoupling::TwoWayDrops => "two-way drops",
        waterfall_coupling::scene::CloudCoupling::TwoWay => "two-way drops + stream",
    };
    let mut l = format!("{coupling}, C_a {:.1e}", scene.spray.attenuation);
    if scene.cloud.mist && !scene.cloud.mist_at_birth {
        l.push_str(", no mist at birth");
    }
    l
}

fn read_run(dir: &Path) -> Result<RunCloud> {
    let scene = scene_file::read(Some(&dir.join("scene.toml")))?;
    let path = dir.join("cloud.csv");
    let text = std::fs::read_to_string(&path).map_err(CliError::read(&path))?;
    let frames: Vec<Plume> = text
        .lines()
        .skip(1)
        .filter_map(Plume::parse_csv_row)
        .collect();
    if frames.is_empty() {
        return Err(CliError::Read {
            path,
            source: std::io::Error::new(std::io::ErrorKind::InvalidData, "no frame rows"),
        });
    }
    Ok(RunCloud {
        label: label(&scene),
        frames,
    })
}

/// Draws `cloud_runs.png` in `out` from the run folders `runs` (each holding `scene.toml` and
/// `cloud.csv`): cloud mass, top and plunge-zone air speed against time, one series per run.
///
/// # Errors
/// A run folder without a readable scene or `cloud.csv`, or the chart cannot be written.
pub fn from_runs(runs: &[PathBuf], out: &Path) -> Result<Outcome> {
    let runs: Vec<RunCloud> = runs.iter().map(|d| read_run(d)).collect::<Result<_>>()?;
    // One legend, in panel (a), above the data: its mass axis reaches 30 times the largest
    // cloud.
    let series = |f: fn(&Plume) -> f64, legend: bool| -> Vec<Series> {
        runs.iter()
            .enumerate()
            .map(|(i, r)| {
                let pts = r.frames.iter().map(|p| (p.time, f(p))).collect();
                let label = if legend {
                    r.label.clone()
                } else {
                    String::new()
                };
                Series::new(label, pts, colour(i))
            })
            .collect()
    };
    let t_end = runs
        .iter()
        .filter_map(|r| r.frames.last())
        .map(|p| p.time)
        .fold(0.0, f64::max);
    let panel = |title: &str, y: &str, log_y: bool, s: Vec<Series>| Chart {
        title: title.into(),
        x_label: "time of stage B (s)".into(),
        y_label: y.into(),
        log_y,
        series: s,
        x_range: Some((0.0, t_end)),
        legend: Legend::UpperLeft,
        ..Chart::default()
    };
    let m_max = runs
        .iter()
        .flat_map(|r| r.frames.iter().map(|p| p.mass))
        .fold(0.0, f64::max);
    let m_min = runs
        .iter()
        .flat_map(|r| r.frames.iter().map(|p| p.mass))
        .filter(|m| *m > 0.0)
        .fold(f64::INFINITY, f64::min);
    let mut mass = panel(
        "(a) cloud in the grid (mist with cloud.mist, else vapour)",
        "kg",
        true,
        series(|p| p.mass, true),
    );
    if m_max > 0.0 && m_min.is_finite() {
        mass.y_range = Some((m_min / 2.0, 30.0 * m_max));
    }
    let charts = [
        mass,
        panel(
            "(b) its top above the basin (cells over 1 % of the peak)",
            "m",
            false,
            series(|p| p.top, false),
        ),
        panel(
            "(c) fastest air within 10 m of the basin",
            "m/s",
            false,
            series(|p| p.plunge_air_speed, false),
        ),
    ];
    let file = out.join("cloud_runs.png");
    draw(&file, (1500, 500), &charts, 3)?;
    let summary = runs
        .iter()
        .map(|r| {
            let last = r.frames.last().copied().unwrap_or_default();
            let peak = r.frames.iter().map(|p| p.plunge_air_speed).fold(0.0, f64::max);
            format!(
                "{}: at {:.1} s cloud {:.4e} kg, top {:.1} m, spread {:.1} m; plunge air up to {:.1} m/s",
                r.label, last.time, last.mass, last.top, last.spread, peak
            )
        })
        .collect();
    Ok(Outcome {
        files: vec![file],
        summary,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two run folders written by hand (the default scene, one-way and C_a = 8e-3), one chart,
    /// one summary line per run with its last frame and its fastest plunge air.
    #[test]
    fn charts_the_cloud_of_run_folders_and_names_them_by_coupling_and_c_a() {
        let root = std::env::temp_dir().join(format!("wf-cloud-chart-{}", std::process::id()));
        let mut dirs = Vec::new();
        for (name, edit, scale) in [
            (
                "a",
                ("coupling = \"two-way\"", "coupling = \"one-way\""),
                1.0,
            ),
            ("b", ("attenuation = 2.0e-3", "attenuation = 8.0e-3"), 4.0),
        ] {
            let d = root.join(name);
            std::fs::create_dir_all(&d).unwrap();
            let line = Scene::DEFAULT_TOML
                .lines()
                .find(|l| l.starts_with(edit.0))
                .expect("the default scene has the line");
            let toml = Scene::DEFAULT_TOML.replace(line, edit.1);
            std::fs::write(d.join("scene.toml"), toml).unwrap();
            let mut csv = vec![Plume::CSV_HEADER.to_string()];
            for k in 0..=10 {
                let t = k as f64;
                let p = Plume {
                    time: t,
                    mass: scale * 0.1 * t,
                    peak_density: 1e-4,
                    top: 4.0 * t,
                    spread: 2.0 * t,
                    peak_air_speed: 3.0 * t,
                    plunge_air_speed: 30.0 - t,
                };
                csv.push(p.csv_row());
            }
            std::fs::write(d.join("cloud.csv"), csv.join("\n") + "\n").unwrap();
            dirs.push(d);
        }
        let out = from_runs(&dirs, &root).expect("chart");
        assert!(out.files[0].is_file());
        assert_eq!(out.summary.len(), 2, "{:?}", out.summary);
        assert!(
            out.summary[0].starts_with("one-way, C_a 2.0e-3"),
            "{}",
            out.summary[0]
        );
        assert!(
            out.summary[1].starts_with("two-way drops + stream, C_a 8.0e-3"),
            "{}",
            out.summary[1]
        );
        assert!(
            out.summary[1].contains("cloud 4.0000e0 kg, top 40.0 m")
                && out.summary[1].contains("up to 30.0 m/s"),
            "{}",
            out.summary[1]
        );
        // a folder without cloud.csv is refused, naming the file
        std::fs::remove_file(dirs[0].join("cloud.csv")).unwrap();
        let e = from_runs(&dirs, &root)
            .expect_err("no cloud.csv")
            .to_string();
        assert!(e.contains("cloud.csv"), "{e}");
        let _ = std::fs::remove_dir_all(&root);
    }
}
