//! End-to-end: both stages of a small scene, the ledger, record vs one pass, resumption.

use waterfall_cli::run::{self, Ending, Options, RunDir, state_digest};
use waterfall_coupling::{LiveSource, Record, StageB};
use waterfall_tests::{scratch, small_scene};

fn quiet() -> Options {
    Options {
        quiet: true,
        ..Default::default()
    }
}

#[test]
fn small_scene_runs_both_stages_and_the_ledger_balances_at_every_step() {
    let scene = small_scene("e2e");
    let dir = RunDir::new(&scratch("both").join("e2e"));
    let (a, end) = run::stage_a(&scene, &dir, &quiet()).unwrap();
    assert_eq!(end, Ending::Finished);
    // The stream's own balance: emitted = stream + basin + left-domain (kg).
    assert!(a.residual_kg.abs() < 1e-9 * a.emitted_kg.max(1.0), "{a:?}");
    // With the hand-over (the default since issue 11) the SPH stream ends above the basin:
    // its water leaves as drop parcels.
    assert!(a.handed_over_kg > 0.0, "water was handed over: {a:?}");
    let (b, end, stage) = run::stage_b(&scene, &dir.record(), &dir, &quiet()).unwrap();
    assert_eq!(end, Ending::Finished);
    // Round-off balance at every step (StageB refuses a step above 1e-9 relative).
    assert!(
        b.max_relative_residual < 1e-12,
        "{}",
        b.max_relative_residual
    );
    let l = stage.ledger();
    assert!(l.entered > 0.0);
    assert!(l.cloud > 0.0, "spray became cloud vapour: {l:?}");
    assert!(l.basin > 0.0 && l.spray_to_basin >= 0.0);
    // Outputs: zero-padded frames, series, ledger, resolved scene, no temporary files.
    for f in [
        "vtk/stream_000000.vtu",
        "vtk/stream.pvd",
        "vtk/spray_000003.vtu",
        "vtk/cloud_000003.vti",
        "vtk/spray.pvd",
        "vtk/cloud.pvd",
        "ply/spray_000003.ply",
        "ply/stream_000003.ply",
        "ledger.csv",
        "scene.toml",
        "summary.toml",
    ] {
        assert!(dir.root.join(f).exists(), "{f} missing");
    }
    let ledger = std::fs::read_to_string(dir.ledger()).unwrap();
    assert_eq!(ledger.lines().count() as u64, b.frames + 1);
    let resolved = std::fs::read_to_string(dir.root.join("scene.toml")).unwrap();
    assert_eq!(
        waterfall_coupling::Scene::from_toml_str(&resolved).unwrap(),
        scene
    );
    let tmp = walk(&dir.root)
        .into_iter()
        .filter(|p| p.ends_with(".tmp"))
        .count();
    assert_eq!(tmp, 0);
    assert!(!dir.root.join("checkpoint/stage_a.toml").exists());
}

fn walk(d: &std::path::Path) -> Vec<String> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(d).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(walk(&p));
        } else {
            v.push(p.display().to_string());
        }
    }
    v
}

#[test]
fn stage_b_from_a_saved_record_equals_stage_b_in_one_pass_with_stage_a() {
    let scene = small_scene("onepass");
    let dir = RunDir::new(&scratch("onepass").join("onepass"));
    run::stage_a(&scene, &dir, &quiet()).unwrap();
    let (_, _, from_file) = run::stage_b(&scene, &dir.record(), &dir, &quiet()).unwrap();
    // One pass: stage A stepped on demand as stage B asks for its events, no file between.
    let mut live = LiveSource::new(&scene).unwrap();
    let mut b = StageB::new(&scene).unwrap();
    while !b.done() {
        b.step(&mut live).unwrap();
    }
    assert_eq!(b.ledger(), from_file.ledger());
    assert_eq!(state_digest(&b), state_digest(&from_file));
    assert_eq!(b.cloud_origin(), from_file.cloud_origin());
    assert!(b.ledger().cloud > 0.0);
}

#[test]
fn a_resumed_run_equals_an_uninterrupted_one() {
    let scene = small_scene("resume");
    let whole = RunDir::new(&scratch("whole").join("resume"));
    run::stage_a(&scene, &whole, &quiet()).unwrap();
    let (bw, _, _) = run::stage_b(&scene, &whole.record(), &whole, &quiet()).unwrap();

    let cut = RunDir::new(&scratch("cut").join("resume"));
    // Interrupted stage A: finished chunks stay sound, the record is unfinished.
    let mut stop = quiet();
    stop.stop_after_steps = Some(700);
    let (_, end) = run::stage_a(&scene, &cut, &stop).unwrap();
    assert_eq!(end, Ending::Interrupted);
    let err = Record::read(&cut.record()).unwrap_err().to_string();
    assert!(err.contains("unfinished"), "{err}");
    let (_, end) = run::stage_a(&scene, &cut, &quiet()).unwrap();
    assert_eq!(end, Ending::Finished);
    // The same records (the chunk framing differs: a checkpoint closes a chunk early).
    let (rc, rw) = (
        Record::read(&cut.record()).unwrap(),
        Record::read(&whole.record()).unwrap(),
    );
    assert!(
        rc == rw,
        "the resumed record holds the uninterrupted one's records"
    );
    assert!(rw.events.len() > 1000);
    // Interrupted stage B, twice.
    let mut stop = quiet();
    stop.stop_after_steps = Some(23);
    let (_, end, _) = run::stage_b(&scene, &cut.record(), &cut, &stop).unwrap();
    assert_eq!(end, Ending::Interrupted);
    let (_, end, _) = run::stage_b(&scene, &cut.record(), &cut, &stop).unwrap();
    assert_eq!(end, Ending::Interrupted);
    let (bc, end, _) = run::stage_b(&scene, &cut.record(), &cut, &quiet()).unwrap();
    assert_eq!(end, Ending::Finished);
    assert!(bc.resumed);
    assert_eq!(bc.final_ledger, bw.final_ledger);
    assert!(
        std::fs::read(cut.ledger()).unwrap() == std::fs::read(whole.ledger()).unwrap(),
        "ledger.csv of the resumed run is the uninterrupted one's"
    );
    for k in [0, bw.frames / 2, bw.frames - 1] {
        let f = format!("vtk/spray_{k:06}.vtu");
        assert!(
            std::fs::read(cut.root.join(&f)).unwrap()
                == std::fs::read(whole.root.join(&f)).unwrap(),
            "{f} differs"
        );
    }
}

/// `stream.solver = "dfsph"` (issue 17): the small scene's stream by divergence-free SPH runs
/// both stages, its water balance holds, and it hands over the same water as WCSPH within 5 %.
#[test]
fn dfsph_stream_runs_both_stages_and_hands_over_the_water_of_wcsph() {
    let wcsph = small_scene("e2e-wcsph");
    let mut dfsph = small_scene("e2e-dfsph");
    dfsph.stream.solver = waterfall_coupling::scene::StreamSolver::Dfsph;
    let text = dfsph.to_toml_string();
    assert!(text.contains("solver = \"dfsph\""), "written out");
    assert_eq!(
        waterfall_coupling::Scene::from_toml_str(&text).unwrap(),
        dfsph
    );
    let mut handed = Vec::new();
    for s in [&wcsph, &dfsph] {
        let dir = RunDir::new(&scratch("solver").join(&s.name));
        let (a, end) = run::stage_a(s, &dir, &quiet()).unwrap();
        assert_eq!(end, Ending::Finished);
        assert!(a.residual_kg.abs() < 1e-9 * a.emitted_kg.max(1.0), "{a:?}");
        let (b, end, _) = run::stage_b(s, &dir.record(), &dir, &quiet()).unwrap();
        assert_eq!(end, Ending::Finished);
        assert!(
            b.max_relative_residual < 1e-12,
            "{}",
            b.max_relative_residual
        );
        handed.push(a.handed_over_kg);
    }
    assert!(handed[0] > 0.0);
    assert!(
        (handed[1] - handed[0]).abs() <= 0.05 * handed[0],
        "handed over: WCSPH {} kg, DFSPH {} kg",
        handed[0],
        handed[1]
    );
}
