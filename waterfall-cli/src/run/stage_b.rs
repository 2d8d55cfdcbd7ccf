//! The stage-B loop: spray and cloud from a stage-A record, their frames, the ledger and
//! checkpoints.

use std::path::Path;
use std::time::Instant;

use waterfall_coupling::plume::Plume;
use waterfall_coupling::record::fnv1a64;
use waterfall_coupling::{RecordSource, Scene, StageB};

use super::checkpoint::{Checkpoint, StageBCheckpoint, check_frames};
use super::dir::RunDir;
use super::frames::{write_b_frame, write_ledger, write_pvd, write_rows, write_scene};
use super::options::{Ending, Options};
use super::progress::{bar, log};
use super::summary::{StageBSummary, write_summary};
use crate::error::{CliError, Result};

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

/// Runs (or resumes) stage B of `scene` from the record at `record` into `dir`.
///
/// # Errors
/// The record's or the coupling's error, an I/O error naming the file, or a checkpoint that
/// does not re-simulate to its state.
pub fn stage_b(
    scene: &Scene,
    record: &Path,
    dir: &RunDir,
    opts: &Options,
) -> Result<(StageBSummary, Ending, StageB)> {
    let start = Instant::now();
    let events = waterfall_coupling::read_record(scene, record)?;
    write_scene(dir, scene)?;
    let mut src = RecordSource::new(events);
    let mut b = StageB::new(scene)?;
    let ck_path = dir.ckpt("stage_b");
    let hash = fnv1a64(scene.to_toml_string().as_bytes());
    let ck = if opts.fresh {
        None
    } else {
        Checkpoint::load(&ck_path)?
    };
    let ck = match ck {
        Some(Checkpoint::StageB(c)) if c.scene_hash == hash => Some(c),
        _ => None,
    };
    let pb = bar(opts, (scene.run.duration * 1000.0) as u64, "stage B");
    if let Some(c) = &ck {
        check_frames(
            &ck_path,
            c.time,
            &c.frame_times,
            scene.run.frame_interval,
            scene.run.duration,
            |k| dir.frame("vtk", "spray", k as u64, "vtu"),
        )?;
    }
    let resumed = ck.is_some();
    let mut frame_times: Vec<f64> = Vec::new();
    let mut rows: Vec<String> = Vec::new();
    let mut plumes: Vec<String> = Vec::new();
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
        while b.steps() < c.steps && !b.done() {
            b.step(&mut src)?;
            pb.set_position((b.time() * 1000.0) as u64);
        }
        if b.steps() != c.steps {
            return Err(CliError::ResumeMismatch {
                stage: 'B',
                what: " (its step count is beyond the end of the stage)",
            });
        }
        if state_digest(&b) != c.digest {
            return Err(CliError::ResumeMismatch {
                stage: 'B',
                what: "",
            });
        }
        frame_times = c.frame_times.clone();
        let text = std::fs::read_to_string(dir.ledger()).map_err(CliError::read(dir.ledger()))?;
        rows = text
            .lines()
            .skip(1)
            .take(frame_times.len())
            .map(String::from)
            .collect();
        if rows.len() != frame_times.len() {
            return Err(CliError::LedgerRows {
                path: dir.ledger(),
                found: rows.len(),
                expected: frame_times.len(),
            });
        }
        let p = dir.cloud_csv();
        let text = std::fs::read_to_string(&p).map_err(CliError::read(p.clone()))?;
        plumes = text
            .lines()
            .skip(1)
            .take(frame_times.len())
            .map(String::from)
            .collect();
        if plumes.len() != frame_times.len() {
            return Err(CliError::LedgerRows {
                path: p,
                found: plumes.len(),
                expected: frame_times.len(),
            });
        }
    }
    let fi = scene.run.frame_interval;
    let ci = scene.run.checkpoint_interval;
    let mut next_ckpt = (b.time() / ci + 1e-9).floor() * ci + ci;
    let frame = |b: &StageB,
                 frame_times: &mut Vec<f64>,
                 rows: &mut Vec<String>,
                 plumes: &mut Vec<String>|
     -> Result<()> {
        let k = frame_times.len() as u64;
        write_b_frame(dir, scene, b, k)?;
        frame_times.push(b.time());
        rows.push(b.ledger().csv_row());
        plumes.push(plume(b, scene).csv_row());
        write_rows(&dir.cloud_csv(), Plume::CSV_HEADER, plumes)?;
        write_pvd(dir, "spray", "vtu", frame_times)?;
        write_pvd(dir, "curtain", "vtu", frame_times)?;
        if scene.run.cloud_frames {
            write_pvd(dir, "cloud", "vti", frame_times)?;
        }
        write_ledger(dir, rows)
    };
    if frame_times.is_empty() {
        frame(&b, &mut frame_times, &mut rows, &mut plumes)?;
    }
    // A stage-B checkpoint: where the run is and a digest of its state (no record position).
    let checkpoint = |b: &StageB, frame_times: &[f64]| {
        Checkpoint::StageB(StageBCheckpoint {
            scene_hash: hash,
            steps: b.steps(),
            time: b.time(),
            digest: state_digest(b),
            frame_times: frame_times.to_vec(),
        })
    };
    let mut ending = Ending::Finished;
    let mut steps_here = 0u64;
    while !b.done() {
        if opts.interrupted(steps_here) {
            checkpoint(&b, &frame_times).save(&ck_path)?;
            ending = Ending::Interrupted;
            break;
        }
        let s = b.step(&mut src)?;
        steps_here += 1;
        if b.time() >= frame_times.len() as f64 * fi - 1e-9 {
            frame(&b, &mut frame_times, &mut rows, &mut plumes)?;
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
            checkpoint(&b, &frame_times).save(&ck_path)?;
            next_ckpt += ci;
        }
        pb.set_position((b.time() * 1000.0) as u64);
        pb.set_message(format!("{} drops, cloud {:.3} kg", s.drops, s.ledger.cloud));
    }
    if ending == Ending::Finished {
        let _ = std::fs::remove_file(&ck_path);
    }
    pb.finish_and_clear();
    let l = b.ledger();
    let o = b.cloud_origin();
    let im = b.impacts();
    let last = plume(&b, scene);
    let over = |f: fn(&Plume) -> f64| {
        plumes
            .iter()
            .filter_map(|r| Plume::parse_csv_row(r))
            .map(|p| f(&p))
            .fold(0.0, f64::max)
    };
    let view = b.curtain();
    let zb = scene.basin.surface_height;
    let top = view.positions.iter().map(|p| p.z).fold(zb, f64::max);
    let bands = waterfall_coupling::curtain::band_extents(
        &view.positions,
        &view.masses,
        zb,
        top + 1e-9,
        10.0,
        20,
    );
    let foot = bands.first().filter(|e| e.bottom <= zb + 1e-9);
    let head = bands.last();
    let summary = StageBSummary {
        wall_seconds: start.elapsed().as_secs_f64(),
        simulated_seconds: b.time(),
        steps: b.steps(),
        drops: b.drop_count() as u64,
        cloud_kg: l.cloud,
        spray_kg: l.spray,
        mist_kg: l.mist,
        mist_deposited_kg: l.mist_deposited,
        mist_outflow_kg: l.mist_outflow,
        evaporated_kg: l.evaporated,
        mist_at_birth_kg: b.mist_at_birth_kg(),
        max_relative_residual: b.max_relative_residual(),
        cloud_from_basin_kg: o.from_basin,
        cloud_beside_stream_kg: o.beside_stream,
        beside_stream_fraction: o.beside_fraction(),
        frames: frame_times.len() as u64,
        resumed,
        curtain_parcels: b.curtain_count() as u64,
        impact_main_stream_kg: im.main_stream,
        impact_free_surface_kg: im.free_surface,
        impact_isolated_kg: im.isolated,
        eq4_impacts: im.evaluated,
        eq4_floor_share: im.floor_share(),
        eq4_max_air_speed: im.max_air_speed,
        cloud_top_m: last.top,
        cloud_spread_m: last.spread,
        cloud_top_max_m: over(|p| p.top),
        peak_air_speed_m_s: over(|p| p.peak_air_speed),
        plunge_air_speed_m_s: over(|p| p.plunge_air_speed),
        curtain_width_foot_m: foot.map_or(0.0, |e| e.across),
        curtain_width_head_m: head.map_or(0.0, |e| e.across),
        curtain_depth_foot_m: foot.map_or(0.0, |e| e.depth),
        curtain_depth_head_m: head.map_or(0.0, |e| e.depth),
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

/// The cloud's measures of this frame (`cloud.csv`): the spray vapour above the basin.
/// The frame's plume measures of the visible cloud: the mist (`cloud.mist`, issue 12: "the
/// highest cells above 1 % of the peak mist density"), else the vapour (the paper's cloud).
fn plume(b: &StageB, scene: &Scene) -> Plume {
    let f = b.fluid();
    let density = match b.mist() {
        Some(m) => &m.mass[..],
        None => f.vapour_field().values,
    };
    Plume::measure(f, density, scene.basin.surface_height, b.time())
}
