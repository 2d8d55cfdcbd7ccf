//! `waterfall charts`: accuracy against cost, stability maps, validation and scaling charts,
//! computed by calling the physics crates' public APIs at several resolutions and step sizes.
//!
//! Every number on a chart is measured when the command runs, except the peers' figures drawn
//! as labelled reference points on the scaling charts (SPlisHSPlasH, salva, a C port of Stam's
//! solver, fluid-engine-dev, as measured on this machine and quoted in the project's issues).
//! Wall times are from whatever machine runs the command.
//!
//! `waterfall charts --quick` runs a small configuration of every chart (used by a test so
//! the charts cannot silently rot); the full run writes `charts/*.png` and
//! `charts/summary.txt` (`--out docs/charts` for the committed ones) (the key numbers as text).
//! `waterfall charts --runs RUN...` instead charts the cloud of finished runs ([`cloud`]).

pub mod cloud;
pub mod curtain;
pub mod data;
pub mod droplet;
pub mod fluids;
pub mod font;
pub mod plot;
pub mod sph;

use std::path::{Path, PathBuf};

use crate::error::{CliError, Result};

/// Arguments of `waterfall charts`.
#[derive(Debug, Clone, clap::Args)]
pub struct ChartsArgs {
    /// Folder the charts are written into (relative to where the command runs).
    #[arg(long, default_value = "charts")]
    pub out: std::path::PathBuf,
    /// A small configuration (coarse resolutions, few steps) that runs in seconds.
    #[arg(long)]
    pub quick: bool,
    /// Only the charts whose file name contains this text.
    #[arg(long)]
    pub only: Option<String>,
    /// Instead of the crate charts: the cloud of these finished run folders side by side
    /// (`cloud_runs.png`: mass, top and plunge-zone air against time; each folder holds the
    /// run's `scene.toml` and `cloud.csv`), and, for folders with curtain frames, the curtain's
    /// width and depth against height at the last frame (`curtain_runs.png`).
    #[arg(long, num_args = 1..)]
    pub runs: Vec<PathBuf>,
}

/// The size of the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Config {
    /// Small resolutions and few steps.
    pub quick: bool,
}

/// What a chart group produced.
#[derive(Debug, Clone, Default)]
pub struct Outcome {
    /// The PNG files written.
    pub files: Vec<PathBuf>,
    /// Key numbers, one line each (also written to `summary.txt`).
    pub summary: Vec<String>,
}

type ChartFn = fn(&Config, &Path) -> Result<Outcome>;

/// Every chart group: `(file stem, function)`.
pub fn groups() -> Vec<(&'static str, ChartFn)> {
    vec![
        ("droplet_cost_accuracy", droplet::cost_accuracy as ChartFn),
        ("droplet_stability", droplet::stability),
        ("droplet_validation", droplet::validation),
        ("sph_cost_accuracy", |c, p| sph::cost_accuracy(c, p)),
        ("sph_neighbour_scaling", |c, p| sph::neighbour_scaling(c, p)),
        ("sph_step_scaling", |c, p| sph::step_scaling(c, p)),
        ("sph_stability", |c, p| sph::stability(c, p)),
        ("sph_dam_break", |c, p| sph::dam_break(c, p)),
        ("fluids_cost_accuracy", fluids::cost_accuracy),
        ("fluids_stability", fluids::stability),
        ("fluids_scaling", fluids::scaling),
    ]
}

/// Writes the charts into `args.out` and the key numbers into `args.out/summary.txt`.
///
/// # Errors
/// The first chart group that fails, named, or an I/O error naming the file.
pub fn run(args: &ChartsArgs) -> Result<()> {
    let cfg = Config { quick: args.quick };
    std::fs::create_dir_all(&args.out).map_err(CliError::write(&args.out))?;
    if !args.runs.is_empty() {
        let outcome = cloud::from_runs(&args.runs, &args.out)?;
        let path = args.out.join("cloud_runs.txt");
        let text = outcome.summary.join("\n") + "\n";
        std::fs::write(&path, text).map_err(CliError::write(&path))?;
        eprintln!(
            "wrote {} and {}",
            outcome.files[0].display(),
            path.display()
        );
        if let Some(c) = curtain::from_runs(&args.runs, &args.out)? {
            let path = args.out.join("curtain_runs.txt");
            let text = c.summary.join("\n") + "\n";
            std::fs::write(&path, text).map_err(CliError::write(&path))?;
            eprintln!("wrote {} and {}", c.files[0].display(), path.display());
        }
        return Ok(());
    }
    let mut summary = Vec::new();
    for (name, f) in groups() {
        if let Some(o) = &args.only
            && !name.contains(o.as_str())
        {
            continue;
        }
        let t = std::time::Instant::now();
        let outcome = f(&cfg, &args.out).map_err(|e| CliError::Chart {
            name,
            source: Box::new(e),
        })?;
        eprintln!(
            "chart {name}: {} file(s) in {:.1} s",
            outcome.files.len(),
            t.elapsed().as_secs_f64()
        );
        summary.push(format!("## {name}"));
        summary.extend(outcome.summary);
    }
    let path = args.out.join("summary.txt");
    std::fs::write(&path, summary.join("\n") + "\n").map_err(CliError::write(&path))?;
    Ok(())
}
