//! Running the stages with outputs, progress, checkpoints and resumption.
//!
//! Output tree of a run, `out/<scene>/`:
//!
//! ```text
//! scene.toml                resolved scene
//! stage_a/record.wfr        stage-A record (format: waterfall_coupling::record)
//! vtk/stream_000042.vtu     stream particles of frame 42 (+ stream.pvd series)
//! vtk/spray_000042.vtu      spray drops of frame 42 (+ spray.pvd)
//! vtk/cloud_000042.vti      cloud grid of frame 42 (+ cloud.pvd)
//! ply/stream_000042.ply     binary PLY (Z up) of the same particles, for Blender
//! ply/spray_000042.ply
//! ledger.csv                water-mass ledger, one row per stage-B frame
//! summary.toml              what `waterfall info` prints
//! checkpoint/stage_a.toml   while stage A is unfinished
//! checkpoint/stage_b.toml   while stage B is unfinished
//! ```
//!
//! Checkpoints: the physics crates do not expose a way to restore their internal state (the
//! SPH solver's cell lists and emitters, the cloud solver's pressure warm start and vapour age),
//! so a checkpoint stores the step count, the record position and a digest of the state;
//! resuming re-simulates deterministically to that step without writing anything, checks
//! that the digest matches, and continues. The result is bit-for-bit the uninterrupted run's.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use waterfall_coupling::record::{Event, Record, RecordWriter, encode_event, fnv1a64};
use waterfall_coupling::stage_b::StepSummary;
use waterfall_coupling::{Ledger, RecordSource, Scene, StageA, StageB};

use crate::output::{Array, ply_bytes, pvd_bytes, vti_bytes, vtu_bytes, write_atomic};

/// How a stage is run.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// No progress bars or log lines.
    pub quiet: bool,
    /// Log lines per frame.
    pub verbose: bool,
    /// Set by Ctrl-C: the stage writes a checkpoint and stops.
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Stop (as if interrupted) after this many steps of the stage (for tests).
    pub stop_after_steps: Option<u64>,
    /// Ignore an existing checkpoint and start over.
    pub fresh: bool,
}

impl Options {
    fn interrupted(&self, steps: u64) -> bool {
        self.interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::SeqCst))
            || self.stop_after_steps.is_some_and(|n| steps >= n)
    }
}

/// Paths of a run's outputs.
#[derive(Debug, Clone)]
pub struct RunDir {
    /// The run folder.
    pub root: PathBuf,
}

impl RunDir {
    /// The folder `root`.
    pub fn new(root: &Path) -> Self {
        Self {
            root: root.to_path_buf(),
        }
    }
    /// The stage-A record.
    pub fn record(&self) -> PathBuf {
        self.root.join("stage_a").join("record.wfr")
    }
    fn ckpt(&self, stage: &str) -> PathBuf {
        self.root.join("checkpoint").join(format!("{stage}.toml"))
    }
    /// The ledger CSV.
    pub fn ledger(&self) -> PathBuf {
        self.root.join("ledger.csv")
    }
    /// The summary.
    pub fn summary(&self) -> PathBuf {
        self.root.join("summary.toml")
    }
    /// A frame file `vtk/<kind>_000042.<ext>` or `ply/...`.
    pub fn frame(&self, folder: &str, kind: &str, k: u64, ext: &str) -> PathBuf {
        self.root.join(folder).join(format!("{kind}_{k:06}.{ext}"))
    }
}

/// How a stage ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    /// It reached its duration.
    Finished,
    /// It was interrupted and left a checkpoint.
    Interrupted,
}

/// What stage A did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageASummary {
    /// Wall time of this invocation (s).
    pub wall_seconds: f64,
    /// Simulated time (s).
    pub simulated_seconds: f64,
    /// SPH steps.
    pub steps: u64,
    /// Particles in the stream at the end.
    pub particles: u64,
    /// Mass emitted at the lip (kg).
    pub emitted_kg: f64,
    /// Mass that struck the basin (kg).
    pub basin_kg: f64,
    /// Records written.
    pub records: u64,
    /// Stream mass balance residual (kg).
    pub residual_kg: f64,
    /// Frames written.
    pub frames: u64,
    /// Whether the stage resumed from a checkpoint.
    pub resumed: bool,
}

/// What stage B did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageBSummary {
    /// Wall time of this invocation (s).
    pub wall_seconds: f64,
    /// Simulated time (s).
    pub simulated_seconds: f64,
    /// Steps.
    pub steps: u64,
    /// Drops (parcels) alive at the end.
    pub drops: u64,
    /// Cloud vapour mass at the end (kg).
    pub cloud_kg: f64,
    /// Spray mass at the end (kg).
    pub spray_kg: f64,
    /// Largest relative ledger residual over all steps.
    pub max_relative_residual: f64,
    /// Cloud mass first born within the basin zone (kg).
    pub cloud_from_basin_kg: f64,
    /// Cloud mass first born higher, beside the stream (kg).
    pub cloud_beside_stream_kg: f64,
    /// Fraction beside the stream.
    pub beside_stream_fraction: f64,
    /// Frames written.
    pub frames: u64,
    /// Whether the stage resumed from a checkpoint.
    pub resumed: bool,
    /// The final ledger row (CSV, see `ledger.csv`'s header).
    pub final_ledger: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Checkpoint {
    stage: String,
    scene_hash: u64,
    steps: u64,
    time: f64,
    digest: u64,
    record_bytes: u64,
    record_records: u64,
    record_crc: u32,
    frame_times: Vec<f64>,
}

/// The whole summary file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Summary {
    /// Scene name.
    pub scene: String,
    /// Spray method.
    pub method: String,
    /// Stage A.
    pub stage_a: Option<StageASummary>,
    /// Stage B.
    pub stage_b: Option<StageBSummary>,
}

fn bar(opts: &Options, len: u64, label: &str) -> ProgressBar {
    if opts.quiet {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template(&format!(
            "{{spinner}} {label} [{{bar:36}}] {{pos}}/{{len}} ms simulated  {{msg}}  ETA {{eta}}"
        ))
        .expect("a valid template")
        .progress_chars("=> "),
    );
    pb
}

fn log(pb: &ProgressBar, opts: &Options, msg: &str) {
    if opts.verbose && !opts.quiet {
        pb.suspend(|| eprintln!("{msg}"));
    }
}

fn save_toml<T: Serialize>(path: &Path, v: &T) -> Result<(), String> {
    let t = toml::to_string(v).map_err(|e| e.to_string())?;
    write_atomic(path, t.as_bytes())
}

fn load_toml<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<Option<T>, String> {
    match std::fs::read_to_string(path) {
        Ok(t) => toml::from_str(&t)
            .map(Some)
            .map_err(|e| format!("{}: {e}", path.display())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// Reads the summary of a run (empty if there is none).
///
/// # Errors
/// A malformed summary file.
pub fn read_summary(dir: &RunDir) -> Result<Summary, String> {
    Ok(load_toml(&dir.summary())?.unwrap_or_default())
}

fn write_summary(dir: &RunDir, f: impl FnOnce(&mut Summary)) -> Result<(), String> {
    let mut s = read_summary(dir)?;
    f(&mut s);
    save_toml(&dir.summary(), &s)
}

fn f32v(v: &waterfall_coupling::nalgebra::Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn write_stream_frame(dir: &RunDir, scene: &Scene, a: &StageA, k: u64) -> Result<(), String> {
    let s = a.solver();
    let pts: Vec<[f64; 3]> = s.positions().iter().map(|p| [p.x, p.y, p.z]).collect();
    let arrays = vec![
        Array::vector("velocity", s.velocities().iter().map(f32v).collect()),
        Array::scalar("density", s.densities().iter().map(|d| *d as f32).collect()),
        Array::scalar(
            "class",
            s.classes().iter().map(|c| *c as u8 as f32).collect(),
        ),
        Array::scalar("id", s.ids().iter().map(|i| *i as f32).collect()),
    ];
    write_atomic(
        &dir.frame("vtk", "stream", k, "vtu"),
        &vtu_bytes(&pts, &arrays),
    )?;
    if scene.run.ply {
        write_atomic(
            &dir.frame("ply", "stream", k, "ply"),
            &ply_bytes(&pts, &arrays),
        )?;
    }
    Ok(())
}

fn write_pvd(dir: &RunDir, kind: &str, ext: &str, times: &[f64]) -> Result<(), String> {
    let entries: Vec<(f64, String)> = times
        .iter()
        .enumerate()
        .map(|(k, t)| (*t, format!("{kind}_{k:06}.{ext}")))
        .collect();
    write_atomic(
        &dir.root.join("vtk").join(format!("{kind}.pvd")),
        &pvd_bytes(&entries),
    )
}

/// Writes the resolved scene beside the outputs.
///
/// # Errors
/// I/O.
pub fn write_scene(dir: &RunDir, scene: &Scene) -> Result<(), String> {
    let mut t = String::from("# The resolved scene of this run (every field, as used).\n");
    t.push_str(&scene.to_toml_string());
    write_atomic(&dir.root.join("scene.toml"), t.as_bytes())
}

/// Runs (or resumes) stage A of `scene` into `dir`.
///
/// # Errors
/// A message naming what failed.
pub fn stage_a(
    scene: &Scene,
    dir: &RunDir,
    opts: &Options,
) -> Result<(StageASummary, Ending), String> {
    let start = Instant::now();
    write_scene(dir, scene)?;
    let hash = scene.stream_hash();
    let mut a = StageA::new(scene).map_err(|e| e.to_string())?;
    let ck_path = dir.ckpt("stage_a");
    let ck: Option<Checkpoint> = if opts.fresh {
        None
    } else {
        load_toml(&ck_path)?
    };
    let ck = ck.filter(|c| c.scene_hash == hash && c.stage == "a");
    std::fs::create_dir_all(dir.root.join("stage_a")).map_err(|e| e.to_string())?;
    let pb = bar(opts, (scene.stream.duration * 1000.0) as u64, "stage A");
    let mut frame_times: Vec<f64> = Vec::new();
    let resumed = ck.is_some();
    let mut writer = if let Some(c) = &ck {
        pb.set_message("re-simulating to the checkpoint");
        log(
            &pb,
            opts,
            &format!(
                "resuming stage A from step {} (t = {:.3} s)",
                c.steps, c.time
            ),
        );
        let mut h = crc32fast::Hasher::new();
        while a.steps() < c.steps {
            for e in a.step().map_err(|e| e.to_string())? {
                h.update(&encode_event(e));
            }
            pb.set_position((a.time() * 1000.0) as u64);
        }
        if h.finalize() != c.record_crc {
            return Err("stage A did not re-simulate to the checkpoint's state (the records differ): start over with --fresh".into());
        }
        frame_times = c.frame_times.clone();
        RecordWriter::resume(
            &dir.record(),
            c.record_bytes,
            c.record_records,
            c.record_crc,
        )
        .map_err(|e| e.to_string())?
    } else {
        RecordWriter::create(&dir.record(), &a.header()).map_err(|e| e.to_string())?
    };
    let fi = scene.run.frame_interval;
    let ci = scene.run.checkpoint_interval;
    let mut next_ckpt = (a.time() / ci).floor() * ci + ci;
    if frame_times.is_empty() {
        write_stream_frame(dir, scene, &a, 0)?;
        frame_times.push(a.time());
    }
    let save_ck = |a: &StageA, w: &mut RecordWriter, frames: &[f64]| -> Result<(), String> {
        let bytes = w.flush_chunk().map_err(|e| e.to_string())?;
        save_toml(
            &ck_path,
            &Checkpoint {
                stage: "a".into(),
                scene_hash: hash,
                steps: a.steps(),
                time: a.time(),
                digest: 0,
                record_bytes: bytes,
                record_records: w.records(),
                record_crc: w.digest(),
                frame_times: frames.to_vec(),
            },
        )
    };
    let mut ending = Ending::Finished;
    let mut steps_here = 0u64;
    while !a.done() {
        if opts.interrupted(steps_here) {
            save_ck(&a, &mut writer, &frame_times)?;
            ending = Ending::Interrupted;
            break;
        }
        let ev = a.step().map_err(|e| e.to_string())?;
        for e in ev {
            writer.push(e).map_err(|e| e.to_string())?;
        }
        steps_here += 1;
        let t = a.time();
        if t >= frame_times.len() as f64 * fi - 1e-9 {
            let k = frame_times.len() as u64;
            write_stream_frame(dir, scene, &a, k)?;
            frame_times.push(t);
            write_pvd(dir, "stream", "vtu", &frame_times)?;
            log(
                &pb,
                opts,
                &format!(
                    "stage A frame {k}: t = {t:.3} s, {} particles",
                    a.solver().len()
                ),
            );
        }
        if t >= next_ckpt {
            save_ck(&a, &mut writer, &frame_times)?;
            next_ckpt += ci;
        }
        pb.set_position((t * 1000.0) as u64);
        pb.set_message(format!("{} particles", a.solver().len()));
    }
    write_pvd(dir, "stream", "vtu", &frame_times)?;
    let records = writer.records();
    if ending == Ending::Finished {
        writer.finish().map_err(|e| e.to_string())?;
        let _ = std::fs::remove_file(&ck_path);
    }
    pb.finish_and_clear();
    let t = a.totals();
    let summary = StageASummary {
        wall_seconds: start.elapsed().as_secs_f64(),
        simulated_seconds: a.time(),
        steps: a.steps(),
        particles: t.particles,
        emitted_kg: t.emitted,
        basin_kg: t.basin,
        records,
        residual_kg: a.residual(),
        frames: frame_times.len() as u64,
        resumed,
    };
    if ending == Ending::Finished {
        let s2 = summary.clone();
        write_summary(dir, |s| {
            s.scene = scene.name.clone();
            s.stage_a = Some(s2);
        })?;
    }
    Ok((summary, ending))
}

fn write_b_frame(dir: &RunDir, scene: &Scene, b: &StageB, k: u64) -> Result<(), String> {
    let d = b.drops();
    let pts: Vec<[f64; 3]> = d.positions.iter().map(|p| [p.x, p.y, p.z]).collect();
    let arrays = vec![
        Array::vector("velocity", d.velocities.iter().map(f32v).collect()),
        Array::scalar("diameter", d.diameters.iter().map(|x| *x as f32).collect()),
        Array::scalar("mass", d.masses.iter().map(|x| *x as f32).collect()),
        Array::scalar("age", d.ages.iter().map(|x| *x as f32).collect()),
    ];
    write_atomic(
        &dir.frame("vtk", "spray", k, "vtu"),
        &vtu_bytes(&pts, &arrays),
    )?;
    if scene.run.ply {
        write_atomic(
            &dir.frame("ply", "spray", k, "ply"),
            &ply_bytes(&pts, &arrays),
        )?;
    }
    if scene.run.cloud_frames {
        let f = b.fluid();
        let g = f.grid();
        let vap = f.vapour_field();
        let [nx, ny, nz] = g.dims;
        let mut vel = Vec::with_capacity(nx * ny * nz);
        for k3 in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    vel.push(f32v(&f.sample_velocity(&g.cell_centre(i, j, k3))));
                }
            }
        }
        let arrays = vec![
            Array::scalar(
                "vapour_density",
                vap.values.iter().map(|x| *x as f32).collect(),
            ),
            Array::vector("velocity", vel),
        ];
        let o = g.origin;
        write_atomic(
            &dir.frame("vtk", "cloud", k, "vti"),
            &vti_bytes(g.dims, [o.x, o.y, o.z], g.cell_size, &arrays),
        )?;
    }
    Ok(())
}

/// A digest of stage B's state: ledger, drops and the vapour field, bit for bit.
pub fn state_digest(b: &StageB) -> u64 {
    let mut bytes = Vec::new();
    bytes.extend_from_slice(b.ledger().csv_row().as_bytes());
    let d = b.drops();
    for (p, v) in d.positions.iter().zip(&d.velocities) {
        for c in p.iter().chain(v.iter()) {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    for x in b.fluid().vapour_field().values {
        bytes.extend_from_slice(&x.to_le_bytes());
    }
    fnv1a64(&bytes)
}

fn write_ledger(dir: &RunDir, rows: &[String]) -> Result<(), String> {
    let mut t = String::from(Ledger::CSV_HEADER);
    t.push('\n');
    for r in rows {
        t.push_str(r);
        t.push('\n');
    }
    write_atomic(&dir.ledger(), t.as_bytes())
}

/// Reads and checks a stage-A record for `scene`.
///
/// # Errors
/// The record's error (version, truncation, corruption) or a scene mismatch.
pub fn read_record(scene: &Scene, path: &Path) -> Result<Vec<Event>, String> {
    let r = Record::read(path).map_err(|e| e.to_string())?;
    if r.header.scene_hash != scene.stream_hash() {
        return Err(waterfall_coupling::CouplingError::SceneMismatch {
            found: r.header.scene_hash,
            expected: scene.stream_hash(),
        }
        .to_string());
    }
    Ok(r.events)
}

/// Runs (or resumes) stage B of `scene` from the record at `record` into `dir`.
///
/// # Errors
/// A message naming what failed.
pub fn stage_b(
    scene: &Scene,
    record: &Path,
    dir: &RunDir,
    opts: &Options,
) -> Result<(StageBSummary, Ending, StageB), String> {
    let start = Instant::now();
    let events = read_record(scene, record)?;
    write_scene(dir, scene)?;
    let mut src = RecordSource::new(events);
    let mut b = StageB::new(scene).map_err(|e| e.to_string())?;
    let ck_path = dir.ckpt("stage_b");
    let hash = fnv1a64(scene.to_toml_string().as_bytes());
    let ck: Option<Checkpoint> = if opts.fresh {
        None
    } else {
        load_toml(&ck_path)?
    };
    let ck = ck.filter(|c| c.scene_hash == hash && c.stage == "b");
    let pb = bar(opts, (scene.run.duration * 1000.0) as u64, "stage B");
    let resumed = ck.is_some();
    let mut frame_times: Vec<f64> = Vec::new();
    let mut rows: Vec<String> = Vec::new();
    if let Some(c) = &ck {
        pb.set_message("re-simulating to the checkpoint");
        log(
            &pb,
            opts,
            &format!(
                "resuming stage B from step {} (t = {:.3} s)",
                c.steps, c.time
            ),
        );
        while b.steps() < c.steps {
            b.step(&mut src).map_err(|e| e.to_string())?;
            pb.set_position((b.time() * 1000.0) as u64);
        }
        if state_digest(&b) != c.digest {
            return Err(
                "stage B did not re-simulate to the checkpoint's state: start over with --fresh"
                    .into(),
            );
        }
        frame_times = c.frame_times.clone();
        let text = std::fs::read_to_string(dir.ledger()).map_err(|e| e.to_string())?;
        rows = text
            .lines()
            .skip(1)
            .take(frame_times.len())
            .map(String::from)
            .collect();
        if rows.len() != frame_times.len() {
            return Err(format!(
                "{} has {} rows, the checkpoint expects {}: start over with --fresh",
                dir.ledger().display(),
                rows.len(),
                frame_times.len()
            ));
        }
    }
    let fi = scene.run.frame_interval;
    let ci = scene.run.checkpoint_interval;
    let mut next_ckpt = (b.time() / ci + 1e-9).floor() * ci + ci;
    let frame =
        |b: &StageB, frame_times: &mut Vec<f64>, rows: &mut Vec<String>| -> Result<(), String> {
            let k = frame_times.len() as u64;
            write_b_frame(dir, scene, b, k)?;
            frame_times.push(b.time());
            rows.push(b.ledger().csv_row());
            write_pvd(dir, "spray", "vtu", frame_times)?;
            if scene.run.cloud_frames {
                write_pvd(dir, "cloud", "vti", frame_times)?;
            }
            write_ledger(dir, rows)
        };
    if frame_times.is_empty() {
        frame(&b, &mut frame_times, &mut rows)?;
    }
    // A stage-B checkpoint: where the run is and a digest of its state (no record position).
    let checkpoint = |b: &StageB, frame_times: &[f64]| Checkpoint {
        stage: "b".into(),
        scene_hash: hash,
        steps: b.steps(),
        time: b.time(),
        digest: state_digest(b),
        record_bytes: 0,
        record_records: 0,
        record_crc: 0,
        frame_times: frame_times.to_vec(),
    };
    let mut ending = Ending::Finished;
    let mut steps_here = 0u64;
    let mut last: Option<StepSummary> = None;
    while !b.done() {
        if opts.interrupted(steps_here) {
            save_toml(&ck_path, &checkpoint(&b, &frame_times))?;
            ending = Ending::Interrupted;
            break;
        }
        let s = b.step(&mut src).map_err(|e| e.to_string())?;
        steps_here += 1;
        last = Some(s);
        if b.time() >= frame_times.len() as f64 * fi - 1e-9 {
            frame(&b, &mut frame_times, &mut rows)?;
            log(
                &pb,
                opts,
                &format!(
                    "stage B frame {}: t = {:.2} s, {} drops, cloud {:.4} kg, ledger residual {:.2e}",
                    frame_times.len() - 1,
                    b.time(),
                    s.drops,
                    s.ledger.cloud,
                    s.ledger.relative_residual()
                ),
            );
        }
        if b.time() >= next_ckpt - 1e-9 {
            save_toml(&ck_path, &checkpoint(&b, &frame_times))?;
            next_ckpt += ci;
        }
        pb.set_position((b.time() * 1000.0) as u64);
        pb.set_message(format!("{} drops, cloud {:.3} kg", s.drops, s.ledger.cloud));
    }
    let _ = last;
    if ending == Ending::Finished {
        let _ = std::fs::remove_file(&ck_path);
    }
    pb.finish_and_clear();
    let l = b.ledger();
    let o = b.cloud_origin();
    let summary = StageBSummary {
        wall_seconds: start.elapsed().as_secs_f64(),
        simulated_seconds: b.time(),
        steps: b.steps(),
        drops: b.drop_count() as u64,
        cloud_kg: l.cloud,
        spray_kg: l.spray,
        max_relative_residual: b.max_relative_residual(),
        cloud_from_basin_kg: o.from_basin,
        cloud_beside_stream_kg: o.beside_stream,
        beside_stream_fraction: o.beside_fraction(),
        frames: frame_times.len() as u64,
        resumed,
        final_ledger: l.csv_row(),
    };
    if ending == Ending::Finished {
        let s2 = summary.clone();
        write_summary(dir, |s| {
            s.scene = scene.name.clone();
            s.method = format!("{:?}", scene.spray.method);
            s.stage_b = Some(s2);
        })?;
    }
    Ok((summary, ending, b))
}
