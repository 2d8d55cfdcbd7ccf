//! Stage B with `cloud.coupling = "two-way"` (issue 12, item 1): the drops' drag goes back to
//! the air exactly, the plunge zone's air moves, the default one-way run leaves it at rest, and
//! the water ledger still balances.

use waterfall_coupling::air_coupling::AirCoupling;
use waterfall_coupling::cloud::Cloud;
use waterfall_coupling::event::{Cause, Class, Event, ParticleEvent, StepTotals};
use waterfall_coupling::nalgebra::Vector3;
use waterfall_coupling::scene::CloudCoupling;
use waterfall_coupling::spray::{Origin, SprayPhase};
use waterfall_coupling::{RecordSource, Scene, StageB};

/// The default scene on a small grid (12 m × 10 m × 20 m, h = 1 m), C_a = 0.01 so the
/// impacts make ~1500 kg/s of spray, drop lifetime 10 s (no vapour within the test), every
/// drop tracked (`mist_at_birth` off: no mist loads the air, so one-way air stays at rest).
fn small_scene(coupling: CloudCoupling) -> Scene {
    let mut s = Scene::default_scene();
    s.cloud.mist_at_birth = false;
    s.cloud.cells = [12, 10, 20];
    s.cloud.cell_size = 1.0;
    s.cloud.origin = [-6.0, 0.0, 0.0];
    s.cloud.coupling = coupling;
    s.spray.attenuation = 0.01;
    s.spray.lifetime = 10.0;
    s.run.duration = 2.0;
    s.validate().expect("valid scene");
    s
}

/// 20 basin impacts of 10 kg at 30 m/s per 0.04 s step over 2 s, deterministic positions in
/// x ∈ [−1, 1] m, y ∈ [2, 4] m; every removed particle accounted in the stage-A totals.
pub(crate) fn impacts(steps: usize, dt: f64) -> Vec<Event> {
    let mut ev = Vec::new();
    let mut id = 0u64;
    let mut total = 0.0;
    for n in 1..=steps {
        let t = n as f64 * dt;
        for k in 0..20 {
            let (a, b) = ((k % 5) as f64 / 4.0, (k / 5) as f64 / 3.0);
            let p = ParticleEvent {
                id,
                time: t - 0.5 * dt,
                position: Vector3::new(-1.0 + 2.0 * a, 2.0 + 2.0 * b, 0.0),
                velocity: Vector3::new(0.0, 0.5, -30.0),
                mass: 10.0,
                class: Class::MainStream,
            };
            id += 1;
            total += p.mass;
            ev.push(Event::Removal(p, Cause::Basin));
        }
        ev.push(Event::Step(StepTotals {
            step: n as u64,
            time: t,
            dt,
            emitted: total,
            stream: 0.0,
            basin: total,
            left_domain: 0.0,
            handed_over: 0.0,
            particles: 0,
        }));
    }
    ev
}

fn peak_air_speed(b: &StageB) -> f64 {
    let f = b.fluid();
    let g = f.grid().clone();
    let mut peak = 0.0f64;
    for k in 0..g.dims[2] {
        for j in 0..g.dims[1] {
            for i in 0..g.dims[0] {
                peak = peak.max(f.sample_velocity(&g.cell_centre(i, j, k)).norm());
            }
        }
    }
    peak
}

fn run(coupling: CloudCoupling) -> (f64, f64, usize) {
    let scene = small_scene(coupling);
    let dt = scene.run.dt;
    let steps = (scene.run.duration / dt).round() as usize;
    let mut src = RecordSource::new(impacts(steps, dt));
    let mut b = StageB::new(&scene).expect("stage B");
    let mut drops = 0;
    for _ in 0..steps {
        drops = drops.max(b.step(&mut src).expect("step").drops);
    }
    (peak_air_speed(&b), b.max_relative_residual(), drops)
}

#[test]
fn two_way_moves_the_plunge_air_one_way_leaves_it_at_rest_ledger_balances() {
    let (one, r1, d1) = run(CloudCoupling::OneWay);
    let (two, r2, d2) = run(CloudCoupling::TwoWay);
    eprintln!(
        "peak air one-way {one} m/s, two-way {two} m/s; drops {d1} / {d2}; residual {r1:e} / {r2:e}"
    );
    assert!(d1 > 100 && d2 > 100, "the impacts made spray: {d1}, {d2}");
    assert!(
        one < 1e-12,
        "one-way: the air stays at rest, peak {one} m/s"
    );
    assert!(two > 0.5, "two-way: peak air speed {two} m/s after 2 s");
    assert!(r1 < 1e-12 && r2 < 1e-12, "ledger residuals {r1:e}, {r2:e}");
}

#[test]
fn exchange_step_conserves_drop_plus_air_momentum_up_to_gravity_and_walls() {
    let scene = small_scene(CloudCoupling::TwoWay);
    let dt = scene.run.dt;
    let mut spray = SprayPhase::new(&scene).expect("spray");
    let mut cloud = Cloud::new(&scene).expect("cloud");
    let mut ex = AirCoupling::new(cloud.fluid(), scene.air_density()).expect("exchange");
    // drops inside the grid, next to the cliff wall (y = 0) so wall shares occur
    for (k, z) in [5.0, 8.0, 12.0, 15.0].into_iter().enumerate() {
        let x = Vector3::new(-0.3, 0.6, z);
        let v = Vector3::new(2.0, 1.0, -3.0);
        spray
            .emit(
                scene.seed,
                k as u64,
                Origin::BasinImpact,
                &x,
                &v,
                50.0,
                0.0,
                &mut Vec::new(),
            )
            .expect("emit");
    }
    let momentum = |spray: &SprayPhase, cloud: &Cloud, ex: &AirCoupling| {
        let d = spray.view(0.0);
        let p: Vector3<f64> = d
            .velocities
            .iter()
            .zip(&d.masses)
            .map(|(v, m)| v * *m)
            .sum();
        p + ex.air_momentum(cloud.fluid())
    };
    for step in 0..6 {
        let p0 = momentum(&spray, &cloud, &ex);
        let w0 = ex.wall_momentum();
        spray
            .step_two_way(&mut ex, cloud.fluid_mut(), dt, None)
            .expect("step");
        let gravity: Vector3<f64> = ex.states().iter().map(|s| s.gravity * (s.mass * dt)).sum();
        assert!(ex.states().iter().all(|s| s.mass > 0.0), "all drops inside");
        let p1 = momentum(&spray, &cloud, &ex);
        let wall = ex.wall_momentum() - w0;
        let err = (p1 - p0 - gravity + wall).norm();
        eprintln!("step {step}: wall {:?} defect {err:e}", wall.as_slice());
        let scale = gravity.norm() + (p0 - p1).norm();
        assert!(
            err <= 1e-11 * scale,
            "step {step}: momentum defect {err:e} of {scale:e} kg m/s"
        );
        // the air moves the drops' way
        cloud.step(dt).expect("cloud step");
    }
}

#[test]
fn coupling_option_defaults_to_two_way_and_rejects_unknown_values() {
    // the default scene is two-way since issue 12 (the curtain's downdraft drives the cloud)
    assert_eq!(Scene::default_scene().cloud.coupling, CloudCoupling::TwoWay);
    let line = Scene::DEFAULT_TOML
        .lines()
        .find(|l| l.starts_with("coupling = "))
        .expect("the default scene names its coupling");
    let one = Scene::DEFAULT_TOML.replace(line, "coupling = \"one-way\"");
    let s = Scene::from_toml_str(&one).expect("one-way parses");
    assert_eq!(s.cloud.coupling, CloudCoupling::OneWay);
    for (text, want) in [
        ("two-way-drops", CloudCoupling::TwoWayDrops),
        ("two-way-drops-and-stream", CloudCoupling::TwoWay),
        ("two-way", CloudCoupling::TwoWay),
    ] {
        let t = Scene::DEFAULT_TOML.replace(line, &format!("coupling = \"{text}\""));
        assert_eq!(Scene::from_toml_str(&t).expect(text).cloud.coupling, want);
    }
    let bad = Scene::DEFAULT_TOML.replace(line, "coupling = \"three-way\"");
    let e = Scene::from_toml_str(&bad).expect_err("unknown coupling refused");
    assert!(
        e.to_string().contains("three-way"),
        "error names the value: {e}"
    );
}

#[test]
fn velocity_advection_option_reaches_the_cloud_solver_and_rejects_unknown_values() {
    use waterfall_coupling::scene::CloudAdvection;
    use waterfall_coupling::waterfall_stable_fluids::AdvectionScheme;
    let s = Scene::default_scene();
    assert_eq!(s.cloud.velocity_advection, CloudAdvection::Maccormack);
    let line = Scene::DEFAULT_TOML
        .lines()
        .find(|l| l.starts_with("velocity_advection = "))
        .expect("the default scene names its velocity advection");
    for (text, want) in [
        ("semi-lagrangian", AdvectionScheme::SemiLagrangian),
        ("maccormack", AdvectionScheme::MacCormack),
        ("bfecc", AdvectionScheme::Bfecc),
    ] {
        let t = Scene::DEFAULT_TOML.replace(line, &format!("velocity_advection = \"{text}\""));
        let scene = Scene::from_toml_str(&t).expect(text);
        let cfg = waterfall_coupling::stage_b::fluid_config(&scene).unwrap();
        assert_eq!(cfg.advection, want, "{text}");
    }
    let bad = Scene::DEFAULT_TOML.replace(line, "velocity_advection = \"upwind\"");
    let e = Scene::from_toml_str(&bad).expect_err("unknown scheme refused");
    assert!(
        e.to_string().contains("upwind"),
        "error names the value: {e}"
    );
}
