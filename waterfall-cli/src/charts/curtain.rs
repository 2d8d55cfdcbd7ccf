//! The falling curtain of finished runs, side by side (issue 11, docs/stream.md §10): with
//! `waterfall charts --runs RUN...`, each run folder holding curtain frames
//! (`vtk/curtain_K.vtu`) adds `curtain_runs.png`: the curtain's width across the fall and its
//! depth away from the cliff (1st–99th percentile by mass, [`band_extents`]) against height in
//! 10 m bands at the last frame, beside the jet-spread law of Ervine, Falvey & Withers (1997)
//! for the scene's lip (lip width + 2ξ(L), [`efw_half_spread`]). Nothing is simulated here.

use std::path::{Path, PathBuf};

use waterfall_coupling::Scene;
use waterfall_coupling::curtain::{BandExtent, band_extents, efw_half_spread};
use waterfall_coupling::nalgebra::Vector3;

use super::Outcome;
use super::plot::{Chart, Legend, Series, Style, colour, draw};
use crate::error::{CliError, Result};
use crate::render::reader::Vtk;
use crate::scene_file;

/// One run's curtain at its last frame.
struct RunCurtain {
    label: String,
    time: f64,
    bands: Vec<BandExtent>,
    scene: Scene,
}

fn label(scene: &Scene) -> String {
    let eddies = if scene.cloud.subgrid_dispersion {
        "sub-grid eddies on"
    } else {
        "sub-grid eddies off"
    };
    let mut l = format!("{:?}, {eddies}", scene.cloud.coupling).to_lowercase();
    if scene.cloud.velocity_advection != waterfall_coupling::scene::CloudAdvection::default() {
        l.push_str(&format!(", {:?} air", scene.cloud.velocity_advection).to_lowercase());
    }
    l
}

/// The last curtain frame of `dir` (`vtk/curtain_K.vtu` with the largest K), or `None`.
fn last_frame(dir: &Path) -> Option<(usize, PathBuf)> {
    let rd = std::fs::read_dir(dir.join("vtk")).ok()?;
    rd.filter_map(|e| {
        let name = e.ok()?.file_name().into_string().ok()?;
        let k = name
            .strip_prefix("curtain_")?
            .strip_suffix(".vtu")?
            .parse::<usize>()
            .ok()?;
        Some((k, dir.join("vtk").join(name)))
    })
    .max_by_key(|(k, _)| *k)
}

fn read_run(dir: &Path) -> Result<Option<RunCurtain>> {
    let Some((k, path)) = last_frame(dir) else {
        return Ok(None);
    };
    let scene = scene_file::read(Some(&dir.join("scene.toml")))?;
    let bad = |e: crate::render::error::RenderError| CliError::Read {
        path: path.clone(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, e.to_string()),
    };
    let vtk = Vtk::read(&path).map_err(bad)?;
    let points: Vec<Vector3<f64>> = vtk
        .points()
        .map_err(bad)?
        .into_iter()
        .map(Vector3::from)
        .collect();
    let masses = vtk.array("mass").map_err(bad)?;
    // Frame k is written at t = k × run.frame_interval (frame 0 at the start).
    let time = k as f64 * scene.run.frame_interval;
    let zb = scene.basin.surface_height;
    let top = zb + scene.stream.fall_height;
    Ok(Some(RunCurtain {
        label: label(&scene),
        time,
        bands: band_extents(&points, &masses, zb, top, 10.0, 20),
        scene,
    }))
}

/// Draws `curtain_runs.png` in `out` from those of `runs` that hold curtain frames; `None`
/// when none does.
///
/// # Errors
/// A curtain frame or scene that cannot be read, or the chart cannot be written.
pub fn from_runs(runs: &[PathBuf], out: &Path) -> Result<Option<Outcome>> {
    let mut read = Vec::new();
    for d in runs {
        if let Some(r) = read_run(d)? {
            read.push(r);
        }
    }
    if read.is_empty() {
        return Ok(None);
    }
    let mid = |b: &BandExtent| b.bottom + 5.0;
    let series = |f: fn(&BandExtent) -> f64| -> Vec<Series> {
        read.iter()
            .enumerate()
            .map(|(i, r)| {
                let pts = r.bands.iter().map(|b| (f(b), mid(b))).collect();
                Series::new(format!("{} (t = {:.1} s)", r.label, r.time), pts, colour(i))
            })
            .collect()
    };
    // The jet law for the first run's lip: the lip width plus the spread of both faces.
    let s = &read[0].scene;
    let zb = s.basin.surface_height;
    let lip = zb + s.stream.fall_height;
    let efw: Vec<(f64, f64)> = match s.brink() {
        Ok(b) => (0..=20)
            .map(|k| {
                let fall = s.stream.fall_height * k as f64 / 20.0;
                let xi = efw_half_spread(s.stream.turbulence_intensity, b.speed, b.gravity, fall);
                (s.stream.lip_width + 2.0 * xi, lip - fall)
            })
            .collect(),
        Err(_) => Vec::new(),
    };
    let mut across = series(|b| b.across);
    across.push(
        Series::new(
            "Ervine, Falvey & Withers 1997: lip width + 2ξ(L)",
            efw,
            colour(read.len()),
        )
        .style(Style::Bold),
    );
    let panel = |title: &str, x: &str, s: Vec<Series>| Chart {
        title: title.into(),
        x_label: x.into(),
        y_label: "height above the basin (m)".into(),
        series: s,
        y_range: Some((zb, lip + 5.0)),
        legend: Legend::UpperRight,
        ..Chart::default()
    };
    let charts = [
        panel(
            "(a) width across the fall, 1st-99th percentile by mass",
            "m",
            across,
        ),
        panel(
            "(b) depth away from the cliff, 1st-99th percentile by mass",
            "m",
            series(|b| b.depth),
        ),
    ];
    let file = out.join("curtain_runs.png");
    draw(&file, (1200, 600), &charts, 2)?;
    let summary = read
        .iter()
        .map(|r| {
            let row = |b: &BandExtent| {
                format!(
                    "{:.0}-{:.0} m: {:.2} x {:.2} m",
                    b.bottom,
                    b.bottom + 10.0,
                    b.across,
                    b.depth
                )
            };
            let rows: Vec<String> = r.bands.iter().rev().map(row).collect();
            format!(
                "{} at {:.1} s, width x depth per band from the top: {}",
                r.label,
                r.time,
                rows.join("; ")
            )
        })
        .collect();
    Ok(Some(Outcome {
        files: vec![file],
        summary,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vtk::{Array, vtu_bytes};

    /// A run folder written by hand: the default scene and one curtain frame of 2,000 parcels
    /// spread evenly 7 m across and 1 m deep in the lowest 20 m; one chart, its bands measured
    /// (0.98 of the spans for the 1st-99th percentile of an even spread), the upper bands empty.
    #[test]
    fn charts_the_curtain_of_run_folders_band_by_band() {
        let root = std::env::temp_dir().join(format!("wf-curtain-chart-{}", std::process::id()));
        let d = root.join("run");
        std::fs::create_dir_all(d.join("vtk")).unwrap();
        std::fs::write(d.join("scene.toml"), Scene::DEFAULT_TOML).unwrap();
        let n = 2000;
        let pts: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let f = (i as f64 + 0.5) / n as f64;
                [
                    -3.5 + 7.0 * f,
                    4.0 + f,
                    20.0 * ((i * 7919) % n) as f64 / n as f64,
                ]
            })
            .collect();
        let bytes = vtu_bytes(&pts, &[Array::scalar("mass", vec![0.5; n])], 3.0);
        std::fs::write(d.join("vtk").join("curtain_000015.vtu"), bytes).unwrap();
        let out = from_runs(std::slice::from_ref(&d), &root)
            .expect("chart")
            .expect("a run with curtain frames");
        assert!(out.files[0].is_file());
        assert_eq!(out.summary.len(), 1);
        let s = &out.summary[0];
        assert!(s.contains("at 3.0 s"), "{s}");
        // 0.98 × 7 m = 6.86 m to within the spacing of the ~1,000 parcels of a band.
        for band in ["0-10 m: ", "10-20 m: "] {
            let at = s.find(band).expect("band listed") + band.len();
            let w: f64 = s[at..at + 4].parse().expect("a width");
            let d: f64 = s[at + 7..at + 11].parse().expect("a depth");
            assert!((w - 6.86).abs() < 0.05 && (d - 0.98).abs() < 0.01, "{s}");
        }
        assert!(!s.contains("20-30 m"), "{s}");
        // A folder without curtain frames charts nothing.
        let empty = root.join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        assert!(from_runs(&[empty], &root).unwrap().is_none());
    }
}
