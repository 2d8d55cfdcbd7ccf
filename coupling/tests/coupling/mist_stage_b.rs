//! Stage B with `cloud.mist` (issue 12, item 2): expired drops become mist, the mist evaporates
//! into the vapour, settles onto the basin and the water ledger balances to round-off with the
//! mist lines; without mist the paper's B4 (vapour at once) is unchanged.

use waterfall_coupling::nalgebra::Vector3;
use waterfall_coupling::scene::{CloudBuoyancy, CloudCoupling};
use waterfall_coupling::spray::{Origin, SprayPhase};
use waterfall_coupling::{Ledger, RecordSource, Scene, StageB};

use crate::two_way_stage_b::impacts;

/// The default scene on a 12 m × 10 m × 20 m grid (h = 1 m), C_a = 0.01 (~1500 kg/s of spray
/// from 20 impacts of 10 kg at 30 m/s per 0.04 s), drop lifetime 0.3 s so drops expire
/// within the 2 s run.
fn small_scene(mist: bool, buoyancy: CloudBuoyancy) -> Scene {
    let mut s = Scene::default_scene();
    s.cloud.cells = [12, 10, 20];
    s.cloud.cell_size = 1.0;
    s.cloud.origin = [-6.0, 0.0, 0.0];
    s.cloud.coupling = CloudCoupling::OneWay;
    s.cloud.mist = mist;
    s.cloud.buoyancy = buoyancy;
    s.spray.attenuation = 0.01;
    s.spray.lifetime = 0.3;
    s.run.duration = 2.0;
    s.validate().expect("valid scene");
    s
}

fn run(scene: &Scene) -> (Ledger, f64, StageB) {
    let dt = scene.run.dt;
    let steps = (scene.run.duration / dt).round() as usize;
    let mut src = RecordSource::new(impacts(steps, dt));
    let mut b = StageB::new(scene).expect("stage B");
    for _ in 0..steps {
        b.step(&mut src).expect("step");
    }
    (b.ledger(), b.max_relative_residual(), b)
}

#[test]
fn mist_on_balances_the_ledger_and_makes_evaporates_and_deposits_mist() {
    let (l, r, b) = run(&small_scene(true, CloudBuoyancy::Parcel));
    eprintln!(
        "mist {:.4e} kg, evaporated {:.4e}, deposited {:.4e}, out {:.4e}, vapour {:.4e}, \
         residual {r:e}",
        l.mist, l.evaporated, l.mist_deposited, l.mist_outflow, l.cloud
    );
    assert!(r <= 1e-9, "max relative ledger residual {r:e}");
    assert!(l.mist > 0.0, "mist made: {} kg", l.mist);
    // ambient 10 hPa at 15 °C is 59 % RH: the mist evaporates, and the vapour is what it lost
    assert!(l.evaporated > 0.0, "evaporated {}", l.evaporated);
    assert!(
        l.cloud > 0.0 && l.cloud <= l.evaporated * (1.0 + 1e-9),
        "{l:?}"
    );
    assert!(l.mist_deposited > 0.0, "mist settled onto the basin: {l:?}");
    // the field itself agrees with its ledger line and is finite and non-negative
    let m = b.mist().expect("mist field");
    assert!(m.mass.iter().all(|x| x.is_finite() && *x >= 0.0));
    assert!((m.total_mass() - l.mist).abs() <= 1e-12 * l.mist);
    // the mist's weight pulls the loaded air down: its mean vertical air speed is negative
    let f = b.fluid();
    let g = f.grid();
    let [nx, ny, _] = g.dims;
    let (mut wm, mut mm) = (0.0, 0.0);
    for (idx, rho_m) in m.mass.iter().enumerate() {
        let c = g.cell_centre(idx % nx, (idx / nx) % ny, idx / (nx * ny));
        wm += rho_m * f.sample_velocity(&c).z;
        mm += rho_m;
    }
    assert!(wm / mm < 0.0, "mist-weighted w = {} m/s", wm / mm);
}

#[test]
fn mist_off_is_the_papers_b4_and_every_buoyancy_model_balances() {
    let (l, r, b) = run(&small_scene(false, CloudBuoyancy::Eq17));
    assert!(r <= 1e-9, "{r:e}");
    assert!(b.mist().is_none());
    assert_eq!((l.mist, l.evaporated, l.mist_deposited), (0.0, 0.0, 0.0));
    assert!(l.cloud > 0.0, "expired drops became vapour at once: {l:?}");
    for model in [
        CloudBuoyancy::Eq17,
        CloudBuoyancy::None,
        CloudBuoyancy::Boussinesq {
            alpha_t: 9.81 / 288.15,
            alpha_v: 0.0,
        },
    ] {
        let (l, r, _) = run(&small_scene(true, model));
        assert!(r <= 1e-9 && l.mist > 0.0, "{model:?}: {r:e}, {l:?}");
    }
}

#[test]
fn mist_options_parse_and_the_cut_off_is_range_checked() {
    let d = Scene::default_scene();
    assert!(d.cloud.mist, "the default scene turns mist on");
    assert_eq!(d.cloud.buoyancy, CloudBuoyancy::Parcel);
    assert_eq!(d.cloud.mist_cutoff_diameter, 1.0e-4);
    let s = Scene::from_toml_str("[cloud]\nmist = false\nbuoyancy = \"eq17\"\n").unwrap();
    assert!(!s.cloud.mist);
    assert_eq!(s.cloud.buoyancy, CloudBuoyancy::Eq17);
    for bad in ["0.0", "-1e-5", "5e-4", "nan"] {
        let e = Scene::from_toml_str(&format!("[cloud]\nmist_cutoff_diameter = {bad}\n"))
            .expect_err(bad)
            .to_string();
        assert!(
            e.starts_with("scene.cloud.mist_cutoff_diameter") && e.contains("(0, 0.0002]"),
            "{bad}: {e}"
        );
    }
    let e = Scene::from_toml_str("[cloud]\nmist = \"yes\"\n").expect_err("a bool");
    assert!(e.to_string().contains("mist"), "{e}");
}

/// Φ(x), the standard normal distribution function, by Simpson's rule on the density from x
/// to 0 (4000 intervals: error below 1e-12 for |x| ≤ 4).
fn normal_cdf(x: f64) -> f64 {
    let n = 4000;
    let h = -x / n as f64;
    let pdf = |t: f64| (-0.5 * t * t).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let mut sum = pdf(x) + pdf(0.0);
    for k in 1..n {
        sum += pdf(x + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    0.5 - sum * h / 3.0
}

/// `events` basin impacts of 1 kg of spray each at one point, launched at 30 m/s: the tracked
/// spray and the parcels set aside as mist at birth.
fn splash(scene: &Scene, events: u64) -> (SprayPhase, Vec<waterfall_coupling::splash::Parcel>) {
    let mut spray = SprayPhase::new(scene).expect("spray");
    let (x, v) = (Vector3::new(0.0, 5.0, 0.0), Vector3::new(3.0, 0.0, 30.0));
    let mut fine = Vec::new();
    for id in 0..events {
        spray
            .emit(
                scene.seed,
                id,
                Origin::BasinImpact,
                &x,
                &v,
                1.0,
                0.0,
                &mut fine,
            )
            .expect("emit");
    }
    (spray, fine)
}

#[test]
fn fine_splash_drops_are_mist_at_birth_in_the_share_the_log_normal_gives() {
    // The default scene: drops of D ≤ d_c = 100 µm are mist when made. Parcels carry equal
    // masses and log-normal diameters (median 250 µm, σ_g 1.6, clamped to [50 µm, 3 mm]), so
    // the suspended share of the spray mass is Φ(ln(d_c/D_50)/ln σ_g) = 0.0256.
    let scene = Scene::default_scene();
    assert!(scene.cloud.mist && scene.cloud.mist_at_birth);
    let sp = &scene.spray;
    let d_c = scene.cloud.mist_cutoff_diameter;
    let share = normal_cdf((d_c / sp.diameter_median).ln() / sp.diameter_spread.ln());
    let (spray, fine) = splash(&scene, 5000);
    let events = 5000u64;
    let suspended: f64 = fine.iter().map(|p| p.mass).sum();
    let tracked = spray.mass();
    assert!(
        ((suspended + tracked) - events as f64).abs() < 1e-9,
        "mass kept: {suspended} + {tracked}"
    );
    assert!(fine.iter().all(|p| p.diameter <= d_c));
    assert!(spray.view(0.0).diameters.iter().all(|d| *d > d_c));
    // binomial sampling error of the share over the parcels, 4 σ
    let parcels = (events * u64::from(sp.parcels_per_event)) as f64;
    let sigma = (share * (1.0 - share) / parcels).sqrt();
    let got = suspended / events as f64;
    eprintln!("suspended share {got:.5}, log-normal {share:.5} ± {sigma:.5}");
    assert!((share - 0.0256).abs() < 1e-3, "Φ = {share}");
    assert!(
        (got - share).abs() < 4.0 * sigma,
        "{got} against {share} ± {sigma}"
    );

    // Off: every parcel is tracked.
    let mut off = scene.clone();
    off.cloud.mist_at_birth = false;
    let (spray, fine) = splash(&off, 100);
    assert!(fine.is_empty() && (spray.mass() - 100.0).abs() < 1e-9);
}

#[test]
fn mist_at_birth_puts_fine_splash_into_the_mist_and_the_ledger_balances() {
    let mut at_birth = small_scene(true, CloudBuoyancy::Parcel);
    at_birth.spray.lifetime = 10.0; // no drop expires within the 2 s run
    let mut tracked = at_birth.clone();
    tracked.cloud.mist_at_birth = false;
    let (l1, r1, b1) = run(&at_birth);
    let (l0, r0, b0) = run(&tracked);
    eprintln!(
        "at birth: {:.4e} kg made, mist {:.4e}; tracked: mist {:.4e}; residuals {r1:e} {r0:e}",
        b1.mist_at_birth_kg(),
        l1.mist,
        l0.mist
    );
    assert!(r1 <= 1e-9 && r0 <= 1e-9, "{r1:e} {r0:e}");
    assert_eq!(b0.mist_at_birth_kg(), 0.0);
    assert_eq!(
        l0.mist + l0.mist_deposited + l0.mist_outflow + l0.evaporated,
        0.0
    );
    let made = b1.mist_at_birth_kg();
    assert!(made > 0.0);
    let accounted = l1.mist + l1.mist_deposited + l1.mist_outflow + l1.evaporated;
    assert!(
        (accounted - made).abs() <= 1e-9 * made,
        "mist made {made} kg, accounted {accounted} kg"
    );
    // the Fig. 4 book-keeping: all of it was born at the basin
    assert!(b1.cloud_origin().beside_fraction() == 0.0);
}
