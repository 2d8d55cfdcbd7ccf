//! DFSPH (issue 17; Bender & Koschier 2015/2017, `waterfall_sph::solver::PressureSolver::Dfsph`):
//! a 2D hydrostatic column at rest (pressure profile, density error, velocity divergence,
//! iterations) and the dam break of Koshizuka & Oka (1996) against the data and against WCSPH
//! at the same resolution. Figures in `docs/sph-solver.md`, "DFSPH (session 6)".

use waterfall_sph::solver::{PressureSolver, Scene, Solver, SolverParams, StepSize, WallModel};
use waterfall_sph::validation::dam_break::{
    self, column_height, interpolate, run, scene_from, spacing, surge_front, tank,
};

/// A column `width` × `height` (m) at Δx = `dx` (m), at rest in a box open at the top, DFSPH.
fn column(dx: f64, width: f64, height: f64) -> Solver<f64, 2> {
    crate::hydrostatic::column_scene(dx, width, height, PressureSolver::dfsph())
}

/// Hydrostatic column 0.2 m × 0.4 m at Δx = 1 cm (800 particles), 1 s. Analytic pressure
/// p(z) = ρ0 g (z_top − z). Measured over the second half second (every step):
///
/// * the time-averaged interior pressure (more than 2h from the walls, the bottom and the free
///   surface), in bands of Δx, against ρ0 g (z_top − z): relative L2 error;
/// * the average density error `⟨max(ρ − ρ0, 0)⟩/ρ0` of every step (target ≤ 0.1 %);
/// * the mean |∇·u| of the interior particles, 1/s;
/// * the constant-density iterations per step (converged below its tolerance in every step).
#[test]
fn dfsph_hydrostatic_column() {
    let (dx, w, hgt, t_end) = (0.01, 0.2, 0.4, 1.0);
    let mut s = column(dx, w, hgt);
    let g = 9.81;
    let bands = (hgt / dx) as usize + 4;
    let (mut p_band, mut e_band) = (vec![0.0; bands], vec![0.0; bands]);
    let (mut worst_density, mut worst_iterations, mut unconverged) = (0.0f64, 0u32, 0u32);
    let (mut div_sum, mut div_n, mut speed_sum, mut speed_n) = (0.0, 0usize, 0.0, 0usize);
    let mut measured_steps = 0;
    while s.time() < t_end {
        s.step(StepSize::Adaptive).expect("stable step");
        if s.time() < 0.5 * t_end {
            continue;
        }
        measured_steps += 1;
        let st = s.dfsph_stats().expect("DFSPH");
        worst_density = worst_density.max(s.average_density_error());
        worst_iterations = worst_iterations.max(st.density_iterations);
        unconverged += u32::from(!st.density_converged);
        let h = s.support_radius();
        let top = s.positions().iter().map(|x| x.y).fold(f64::MIN, f64::max) + 0.5 * dx;
        let div = s.velocity_divergence();
        for ((x, p), (d, v)) in s
            .positions()
            .iter()
            .zip(s.pressures())
            .zip(div.iter().zip(s.velocities()))
        {
            speed_sum += v.norm();
            speed_n += 1;
            if x.x > 2.0 * h && x.x < w - 2.0 * h && x.y > 2.0 * h && x.y < top - 2.0 * h {
                let b = ((x.y / dx) as usize).min(bands - 1);
                p_band[b] += p;
                e_band[b] += 1000.0 * g * (top - x.y);
                div_sum += d.abs();
                div_n += 1;
            }
        }
    }
    let (mut e2, mut p2) = (0.0, 0.0);
    for b in 0..bands {
        e2 += (p_band[b] - e_band[b]).powi(2);
        p2 += e_band[b].powi(2);
        if e_band[b] > 0.0 {
            eprintln!("band {b}: p/exact {:.4}", p_band[b] / e_band[b]);
        }
    }
    let profile = (e2 / p2).sqrt();
    let mean_div = div_sum / div_n as f64;
    let mean_speed = speed_sum / speed_n as f64;
    let total = s.dfsph_stats().unwrap();
    eprintln!(
        "DFSPH column: {} steps ({} measured), profile L2 error {:.3} %, worst average density error {:.4} %, \
         mean interior |div u| {mean_div:.4} 1/s, mean speed {mean_speed:.2e} m/s, worst iterations {worst_iterations}, \
         unconverged steps {unconverged}, mean iterations {:.1}",
        s.steps(),
        measured_steps,
        100.0 * profile,
        100.0 * worst_density,
        total.total_density_iterations as f64 / s.steps() as f64
    );
    // Measured (2 cores): profile 0.942 % (the target, 1 %, is the bound: 6 % margin; with the
    // lattice gradient moment instead of the local one it read 3.23 %), density error 0.050 %,
    // mean |div u| 0.023 1/s, mean speed 6.1e-3 m/s, at most 33 iterations (26.9 on average),
    // none unconverged.
    assert!(profile <= 0.01, "pressure profile error {profile}");
    assert!(worst_density <= 1.0e-3, "density error {worst_density}");
    assert!(mean_div < 0.5, "mean |div u| {mean_div} 1/s");
    assert!(mean_speed < 0.02, "mean speed {mean_speed} m/s");
    assert_eq!(unconverged, 0, "density solver stopped at its bound");
    assert!(worst_iterations <= 60, "{worst_iterations} iterations");
}

/// The dam break at N = 20 with DFSPH against Koshizuka & Oka (the tolerances of the WCSPH
/// test, `tests/sph/dam_break.rs`) and against WCSPH at the same resolution and wall model.
#[test]
fn dfsph_dam_break_against_data_and_wcsph() {
    let n = 20;
    let wall = WallModel::water_no_slip();
    let mut pd = dam_break::params(n, wall);
    pd.pressure_solver = PressureSolver::dfsph();
    let mut d = scene_from(pd).expect("DFSPH dam break");
    let sim = run(&mut d, spacing(n), 3.2).expect("stable DFSPH run");
    let (lo, hi) = tank();
    assert_eq!(d.count_outside(&lo, &hi), 0, "leak");
    let st = d.dfsph_stats().unwrap();
    let mut w = scene_from(dam_break::params(n, wall)).expect("WCSPH dam break");
    let wsim = run(&mut w, spacing(n), 3.2).expect("stable WCSPH run");
    eprintln!(
        "DFSPH {} steps ({:.1} density + {:.1} divergence iterations per step, {} unconverged), WCSPH {} steps",
        d.steps(),
        st.total_density_iterations as f64 / d.steps() as f64,
        st.total_divergence_iterations as f64 / d.steps() as f64,
        st.unconverged_density_steps,
        w.steps()
    );
    let mut worst = [0.0f64; 2];
    for p in &surge_front() {
        let (zs, _) = interpolate(&sim, p.t).unwrap();
        let k = usize::from(p.dataset == "KO96_via_pysph");
        worst[k] = worst[k].max((zs - p.z).abs());
    }
    let mut worst_h: f64 = 0.0;
    for p in column_height().iter().filter(|p| p.t <= 3.2) {
        let (_, hs) = interpolate(&sim, p.t).unwrap();
        worst_h = worst_h.max((hs - p.h).abs());
    }
    let (mut dz, mut dh) = (0.0f64, 0.0f64);
    for t in [0.5, 1.0, 1.5, 2.0, 2.5, 3.0] {
        let (zd, hd) = interpolate(&sim, t).unwrap();
        let (zw, hw) = interpolate(&wsim, t).unwrap();
        eprintln!("T = {t}: Z DFSPH {zd:.3} WCSPH {zw:.3}; H DFSPH {hd:.3} WCSPH {hw:.3}");
        dz = dz.max((zd - zw).abs());
        dh = dh.max((hd - hw).abs());
    }
    eprintln!(
        "DFSPH vs data: worst |Z error| {:.3} (SmoothedParticles.jl), {:.3} (pysph), |H error| {worst_h:.3}; \
         vs WCSPH: max |dZ| {dz:.3}, max |dH| {dh:.3}",
        worst[0], worst[1]
    );
    // Measured 0.238 and 0.511 (WCSPH at this resolution: 0.160 and 0.422): DFSPH's front
    // leads WCSPH's by up to 0.10 L (its ρ0 is held, WCSPH's column is 1 % compressed and
    // starts slower) and so leads the experiments further; bounds with 25 % and 10 % margin.
    assert!(worst[0] < 0.3, "front off by {} L", worst[0]);
    assert!(worst[1] < 0.56, "front off by {} L", worst[1]);
    assert!(worst_h < 0.05, "height off by {worst_h}");
    // Measured max |dZ| 0.103 L, |dH| 0.018. The bound on Z: the WCSPH front's own change
    // from N = 20 to 40 is up to 0.114 L (and DFSPH at N = 20 is within 0.015 L of WCSPH at
    // N = 40, `dfsph_dam_break_resolution`), so a difference of that order is within the
    // discretisation error; 0.15 L. H: 0.05, twice its quantum Δx/(2L).
    assert!(dz < 0.15, "DFSPH and WCSPH fronts differ by {dz} L");
    assert!(dh < 0.05, "DFSPH and WCSPH heights differ by {dh}");
}

/// The measured average density error of WCSPH on the dam break (N = 20, first 0.05 s) for
/// several bounds η, beside DFSPH's: which WCSPH setting is at DFSPH's density error (for the
/// bench's ratio). `cargo test -p waterfall-sph --test sph -- --ignored wcsph_density_error --nocapture`
#[test]
#[ignore = "measurement for docs/sph-solver.md (about a minute)"]
fn wcsph_density_error_against_bound() {
    // (steps, worst and mean average density error) over the first 0.05 s of the dam break
    let errors = |p| {
        let mut s = scene_from(p).unwrap();
        let (mut worst, mut sum, mut n) = (0.0f64, 0.0, 0);
        while s.time() < 0.05 {
            s.step(StepSize::Adaptive).unwrap();
            let e = s.average_density_error();
            worst = worst.max(e);
            sum += e;
            n += 1;
        }
        (s.steps(), 100.0 * worst, 100.0 * sum / n as f64)
    };
    let mut wcsph = Vec::new();
    for eta in [1.0e-2, 5.0e-3, 3.0e-3, 1.0e-3] {
        let mut p = dam_break::params(20, WallModel::water_no_slip());
        p.density_error = eta;
        let (steps, worst, mean) = errors(p);
        eprintln!(
            "WCSPH eta {eta}: {steps} steps, average density error worst {worst:.4} %, mean {mean:.4} %"
        );
        wcsph.push(worst);
    }
    let mut p = dam_break::params(20, WallModel::water_no_slip());
    p.pressure_solver = PressureSolver::dfsph();
    let (steps, worst, mean) = errors(p);
    eprintln!("DFSPH: {steps} steps, average density error worst {worst:.4} %, mean {mean:.4} %");
    // a tighter WCSPH bound gives a smaller error; DFSPH holds 0.1 %
    assert!(wcsph.windows(2).all(|w| w[1] <= w[0]), "{wcsph:?}");
    assert!(worst <= 0.1, "DFSPH worst {worst} %");
}

/// The WCSPH path's emitter, sink and air drag with DFSPH: a 2D lip (0.1 m, U = 2 m/s,
/// Q = 0.2 m²/s) 1 m above a sink (y < 0) in still air, 0.6 s. Every particle is accounted for
/// (count = emitted − removed, all removals by the sink, none left the domain), the sheet falls
/// (the sink receives it), and the solver holds its tolerance in every step.
#[test]
fn dfsph_stream_with_emitter_sink_and_drag() {
    use waterfall_sph::solver::{AirDrag, LipEmitter, RemovalCause, Sink};
    let mut p = SolverParams::<f64, 2>::water(0.01, 10.0);
    p.pressure_solver = PressureSolver::dfsph();
    p.air_drag = Some(AirDrag::still_air());
    let e = LipEmitter::new([0.0, 1.0], [2.0, 0.0], [0.0, 1.0], 0.1, 0.0, 0.2);
    let mut s = Scene::new(p, [-3.0, -3.0], [3.0, 3.0])
        .emitter(e)
        .sink(Sink::cuboid([-3.0, -3.0], [3.0, 0.0]))
        .build()
        .expect("scene");
    let (mut removed, mut by_sink, mut unconverged) = (0usize, 0usize, 0u64);
    while s.time() < 0.6 {
        let r = s.step(StepSize::Adaptive).expect("stable step");
        removed += r.removed.len();
        by_sink += r
            .removed
            .iter()
            .filter(|e| e.cause == RemovalCause::Sink(0))
            .count();
        unconverged += u64::from(!s.dfsph_stats().unwrap().density_converged);
    }
    eprintln!(
        "DFSPH stream: {} steps, {} emitted, {removed} removed ({by_sink} by the sink), {} now, \
         average density error {:.4} %, {unconverged} unconverged steps",
        s.steps(),
        s.emitted_particles(),
        s.len(),
        100.0 * s.average_density_error()
    );
    assert_eq!(s.len() as u64, s.emitted_particles() - removed as u64);
    assert_eq!(by_sink, removed);
    assert!(by_sink > 0, "the sheet never reached the sink");
    assert_eq!(s.left_domain(), 0);
    assert_eq!(unconverged, 0);
}

/// A 3D block of 8³ particles (Δx = 2 cm) at rest in a box open at the top, 0.3 s with DFSPH:
/// the 3D path (neighbour threshold 20, kernel constants) holds the density error within
/// 0.1 % and converges in every step.
#[test]
fn dfsph_3d_block_at_rest() {
    use waterfall_sph::nalgebra::Vector3;
    let (dx, side): (f64, f64) = (0.02, 0.16);
    let mut p = SolverParams::<f64, 3>::water(dx, (2.0 * 9.81 * side).sqrt());
    p.pressure_solver = PressureSolver::dfsph();
    let lo = Vector3::zeros();
    let hi = Vector3::new(side, side, 1.5 * side);
    let mut s = Scene::new(p, Vector3::repeat(-0.1), hi + Vector3::repeat(0.1))
        .fluid_block(lo, Vector3::repeat(side), Vector3::zeros())
        .box_walls(lo, hi, true)
        .build()
        .expect("scene");
    let (mut worst, mut worst_it, mut unconverged) = (0.0f64, 0u32, 0u32);
    while s.time() < 0.3 {
        s.step(StepSize::Adaptive).expect("stable step");
        let st = s.dfsph_stats().unwrap();
        worst = worst.max(s.average_density_error());
        worst_it = worst_it.max(st.density_iterations);
        unconverged += u32::from(!st.density_converged);
    }
    let speed = s.velocities().iter().map(|v| v.norm()).sum::<f64>() / s.len() as f64;
    eprintln!(
        "DFSPH 3D block: {} steps, worst average density error {:.4} %, worst iterations {worst_it}, \
         {unconverged} unconverged, mean speed {speed:.2e} m/s",
        s.steps(),
        100.0 * worst
    );
    assert!(worst <= 1.0e-3, "density error {worst}");
    assert_eq!(unconverged, 0);
    assert_eq!(s.count_outside(&lo, &hi), 0);
}

/// DFSPH at N = 20 and 40 against WCSPH at N = 40 (the finer WCSPH run as the reference
/// curve): the front and height differences at T = 0.5 … 3. Figures in docs/sph-solver.md.
/// `cargo test -p waterfall-sph --test sph -- --ignored dfsph_dam_break_resolution --nocapture`
#[test]
#[ignore = "measurement for docs/sph-solver.md (about a minute)"]
fn dfsph_dam_break_resolution() {
    let wall = WallModel::water_no_slip();
    let mut w = scene_from(dam_break::params(40, wall)).unwrap();
    let reference = run(&mut w, spacing(40), 3.2).unwrap();
    for n in [20, 40] {
        let mut p = dam_break::params(n, wall);
        p.pressure_solver = PressureSolver::dfsph();
        let mut d = scene_from(p).unwrap();
        let sim = run(&mut d, spacing(n), 3.2).unwrap();
        let (mut dz, mut dh) = (0.0f64, 0.0f64);
        for t in [0.5, 1.0, 1.5, 2.0, 2.5, 3.0] {
            let (zd, hd) = interpolate(&sim, t).unwrap();
            let (zw, hw) = interpolate(&reference, t).unwrap();
            dz = dz.max((zd - zw).abs());
            dh = dh.max((hd - hw).abs());
            eprintln!("N = {n} T = {t}: Z DFSPH {zd:.3} WCSPH(40) {zw:.3}; H {hd:.3} {hw:.3}");
        }
        eprintln!("DFSPH N = {n} vs WCSPH N = 40: max |dZ| {dz:.3}, max |dH| {dh:.3}");
    }
}
