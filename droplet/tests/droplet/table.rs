//! The tabulated Morrison law behind `Drag::spray_default` against the exact formula, and the
//! stepping loop's lane-wise Newton solve against the scalar one.

use std::sync::Arc;

use waterfall_droplet::nalgebra::Vector3;
use waterfall_droplet::{
    AirField, AirFns, DeformedDrop, Drag, DragLaw, Integrator, Morrison, MorrisonTable, NewDrop,
    Spray, StillAir,
};

use super::water;

/// Every Re of the table's range: a dense log-spaced sweep from 2⁻⁴⁰ to 2⁴⁰, every node and
/// cell midpoint (64 cells per octave), both sides of every octave boundary, and Re = 0 and
/// below the table.
fn reynolds_numbers() -> Vec<f64> {
    let mut re: Vec<f64> = (0..=2_000_000)
        .map(|i| 2f64.powf(-40.0 + 80.0 * i as f64 / 2e6))
        .collect();
    for e in -40..40 {
        for j in 0..128 {
            let x = 2f64.powi(e) * (1.0 + j as f64 / 128.0);
            re.extend([x.next_down(), x, x.next_up()]);
        }
    }
    re.extend([0.0, 1e-300, 1e-20, 2f64.powi(-41), 2f64.powi(40)]);
    re.retain(|&r| r <= 2f64.powi(40));
    re
}

/// C_d·Re within `MAX_RELATIVE_ERROR` of the exact Morrison formula and the slope
/// Re d(C_d Re)/dRe within `MAX_SLOPE_ERROR` · C_d·Re for 0 ≤ Re ≤ 10⁴, within the `_CRISIS`
/// bounds up to 2⁴⁰ (the drag crisis near Re = 3·10⁵ is the sharpest feature); the same for the
/// deformed-drop law over both (the deformation factor is exact arithmetic on top).
#[test]
fn morrison_table_within_its_stated_bound() {
    let (tab, exact) = (MorrisonTable::new(), Morrison);
    let (mut worst_c, mut worst_s, mut at_c, mut at_s) = (0f64, 0f64, 0.0, 0.0);
    // Up to Re = 10⁴ (every water drop falling or thrown in air: Re < 4000 at terminal speed).
    let (mut low_c, mut low_s) = (0f64, 0f64);
    for re in reynolds_numbers() {
        let (c, s) = DragLaw::<f64>::cd_re(&tab, re, 0.0);
        let (ce, se) = DragLaw::<f64>::cd_re(&exact, re, 0.0);
        let (ec, es) = ((c / ce - 1.0).abs(), (s - se).abs() / ce);
        if re <= 1e4 {
            (low_c, low_s) = (low_c.max(ec), low_s.max(es));
        }
        if ec > worst_c {
            (worst_c, at_c) = (ec, re);
        }
        if es > worst_s {
            (worst_s, at_s) = (es, re);
        }
    }
    println!("MorrisonTable: worst C {worst_c:e} at Re {at_c:e}, slope {worst_s:e} at Re {at_s:e}");
    println!("MorrisonTable, Re <= 1e4: worst C {low_c:e}, slope {low_s:e}");
    assert!(
        low_c <= MorrisonTable::MAX_RELATIVE_ERROR && low_s <= MorrisonTable::MAX_SLOPE_ERROR,
        "Re <= 1e4: C_d Re error {low_c:e}, slope error {low_s:e}"
    );
    assert!(
        worst_c <= MorrisonTable::MAX_RELATIVE_ERROR_CRISIS,
        "C_d Re at Re = {at_c:e}: relative error {worst_c:e}"
    );
    assert!(
        worst_s <= MorrisonTable::MAX_SLOPE_ERROR_CRISIS,
        "slope at Re = {at_s:e}: error {worst_s:e} of C_d Re"
    );
    // Deformed: water drops of 0.1–6 mm in standard air, We/Re² = μ²/(ρ_a D σ).
    let (dt, de) = (DeformedDrop::new(tab), DeformedDrop::new(exact));
    for d in [1e-4, 1e-3, 3e-3, 6e-3] {
        let w = 1.813e-5f64.powi(2) / (1.204 * d * 0.0728);
        for i in 0..=10_000 {
            let re = 10f64.powf(-3.0 + 7.0 * i as f64 / 1e4);
            let ((c, s), (ce, se)) = (dt.cd_re(re, w), de.cd_re(re, w));
            assert!((c / ce - 1.0).abs() <= MorrisonTable::MAX_RELATIVE_ERROR);
            // The factor 1 + 2.632 y and its slope 2 · 2.632 y add at most 3 × the bounds.
            assert!((s - se).abs() <= 3.0 * MorrisonTable::MAX_SLOPE_ERROR * ce);
        }
    }
}

/// The law of `Drag::spray_default` with the default `lane_newton` (false): the stepping loop
/// then solves the predictor drop by drop with the scalar Newton iteration.
struct Scalar(DeformedDrop<MorrisonTable>);

impl DragLaw<f64> for Scalar {
    fn cd_re(&self, re: f64, w: f64) -> (f64, f64) {
        self.0.cd_re(re, w)
    }
    fn name(&self) -> String {
        "scalar".into()
    }
}

/// 4,000 drops of 10 µm – 6 mm, thrown in any direction at up to 20 m/s.
fn drops(law: Drag<f64>) -> Spray<f64> {
    many_drops(law, 4000)
}

/// `n` drops as [`drops`].
fn many_drops(law: Drag<f64>, n: usize) -> Spray<f64> {
    let mut s = Spray::new(water(law), Integrator::ExponentialMidpoint);
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..n {
        let d = 1e-5 * 600f64.powf(rnd());
        let v = Vector3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 40.0;
        s.spawn(NewDrop {
            position: Vector3::new(rnd(), rnd(), rnd()),
            velocity: v,
            diameter: d,
            lifetime: f64::INFINITY,
        })
        .unwrap();
    }
    s
}

/// The lane-wise predictor solve of the stepping loop (a fixed number of Newton iterations on
/// a block, the unconverged drops finished by the scalar solve) gives the bits of the scalar
/// solve, at steps from 0.1 ms to 1 s (where most drops need more than the fixed iterations),
/// in still air (sampled once per block) and in a varying wind (sampled per drop).
/// The largest |v_a − v_b| / |v_b| over the drops of two sprays of the same drops.
fn worst_relative_velocity_gap(a: &Spray<f64>, b: &Spray<f64>) -> f64 {
    a.velocities()
        .iter()
        .zip(b.velocities())
        .map(|(x, y)| (x - y).norm() / y.norm())
        .fold(0.0, f64::max)
}

#[test]
fn lane_newton_gives_the_bits_of_the_scalar_solve() {
    let wind = |x: &Vector3<f64>| Vector3::new((3.0 * x.y).sin() * 5.0, x.x * 2.0, -x.z);
    for dt in [1e-4, 1e-3, 1e-2, 0.1, 1.0] {
        // `Drag::spray_default` itself now looks the half step up in a table (see
        // `slip_table_*` below); the lane-wise Newton solve runs for the same law given as a
        // `Custom` one.
        let mut a = drops(Drag::Custom(Arc::new(DeformedDrop::new(
            MorrisonTable::new(),
        ))));
        let mut b = drops(Drag::Custom(Arc::new(Scalar(DeformedDrop::new(
            MorrisonTable::new(),
        )))));
        for k in 0..6 {
            if k % 2 == 0 {
                a.step(&StillAir, dt).unwrap();
                b.step(&StillAir, dt).unwrap();
            } else {
                a.step(&wind, dt).unwrap();
                b.step(&wind, dt).unwrap();
            }
        }
        assert_eq!(a.positions(), b.positions(), "dt = {dt}");
        assert_eq!(a.velocities(), b.velocities(), "dt = {dt}");
    }
}

/// `Drag::spray_default` (deformed tabulated Morrison) against the exact deformed Morrison
/// law: terminal velocities of 0.05–6 mm drops within 10⁻⁹ relative, and 200 steps of 1 ms of
/// the drops above within 10⁻⁵ relative in velocity — the stated bound of the table of the
/// exponential midpoint's half step (`slip::SlipTable::MAX_RELATIVE_ERROR`, 10⁻⁵ on C* and the
/// drag rate; measured here 4.1·10⁻⁶). Before that table (the Newton solve on the tabulated law)
/// this was < 10⁻⁸.
#[test]
fn spray_default_tracks_the_exact_deformed_morrison_law() {
    let (fast, exact) = (
        water(Drag::spray_default()),
        water(Drag::deformed(Drag::Morrison)),
    );
    for i in 0..=60 {
        let d = 5e-5 * 120f64.powf(i as f64 / 60.0);
        let (vf, ve) = (
            fast.terminal_velocity(d).unwrap(),
            exact.terminal_velocity(d).unwrap(),
        );
        assert!((vf / ve - 1.0).abs() < 1e-9, "D = {d:e}: {vf} vs {ve}");
    }
    let (mut a, mut b) = (
        drops(Drag::spray_default()),
        drops(Drag::deformed(Drag::Morrison)),
    );
    for _ in 0..200 {
        a.step(&StillAir, 1e-3).unwrap();
        b.step(&StillAir, 1e-3).unwrap();
    }
    let worst = worst_relative_velocity_gap(&a, &b);
    println!("spray_default vs exact deformed Morrison after 200 steps: {worst:e}");
    assert!(worst < 1e-5, "{worst:e}");
}

/// 60,000 drops (15 chunks of 4,096, so the work is split among threads) stepped with 1, 2 and
/// 3 rayon threads, in still air, in a varying wind and in a varying wind with a local density
/// (the density table), with `step` and `step_exchange`: the
/// states and the exchange are bit-identical (each drop's arithmetic does not depend on which
/// thread or chunk runs it, and the runtime-dispatched SIMD path is chosen per CPU, not per
/// thread).
#[test]
fn results_are_bit_identical_across_thread_counts() {
    let wind = |x: &Vector3<f64>| Vector3::new((3.0 * x.y).sin() * 5.0, x.x * 2.0, -x.z);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut s = many_drops(Drag::spray_default(), 60_000);
            let mut ex = waterfall_droplet::Exchange::new();
            let dense = dense_air(0.05);
            for k in 0..6 {
                match k % 3 {
                    0 => drop(s.step(&StillAir, 1e-3).unwrap()),
                    1 => s.step_exchange(&wind, 1e-3, &mut ex).unwrap(),
                    _ => s.step_exchange(&dense, 1e-3, &mut ex).unwrap(),
                }
            }
            (s.positions().to_vec(), s.velocities().to_vec(), ex)
        })
    };
    let one = run(1);
    assert_eq!(one.0.len(), 60_000);
    for threads in [2, 3] {
        let other = run(threads);
        assert!(one.0 == other.0 && one.1 == other.1, "{threads} threads");
        assert_eq!(one.2, other.2, "{threads} threads: exchange");
    }
}

/// Where `Drag::spray_default`'s step cannot use the table of the half step (a drop of 9 mm,
/// beyond its 7.8 mm; a drop of 7 µm, below 7.6 µm; a slip of 80 m/s, beyond 64 m/s; a 4 mm drop
/// at 30 m/s, where the deformation's cap y = 1 is reachable), it takes the Newton path on the
/// tabulated law: the bits of the same law given as a `Custom` one (no table), in still air and
/// in a wind; and a drop inside the table does not (the test can tell the paths apart).
#[test]
fn slip_table_falls_back_to_the_newton_path_outside_its_range() {
    let newton = || Drag::Custom(Arc::new(DeformedDrop::new(MorrisonTable::new())));
    let wind = |x: &Vector3<f64>| Vector3::new((3.0 * x.y).sin() * 5.0, x.x * 2.0, -x.z);
    let run = |law: Drag<f64>, d: f64, v: f64, windy: bool| {
        let mut s = Spray::new(water(law), Integrator::ExponentialMidpoint);
        s.spawn(NewDrop {
            position: Vector3::new(0.1, 0.2, 0.3),
            velocity: Vector3::new(v, 0.0, 0.0),
            diameter: d,
            lifetime: f64::INFINITY,
        })
        .unwrap();
        if windy {
            s.step(&wind, 1e-3).unwrap();
        } else {
            s.step(&StillAir, 1e-3).unwrap();
        }
        (s.positions()[0], s.velocities()[0])
    };
    for windy in [false, true] {
        for (d, v) in [(9e-3, 1.0), (7e-6, 0.1), (1e-4, 80.0), (4e-3, 30.0)] {
            let (a, b) = (
                run(Drag::spray_default(), d, v, windy),
                run(newton(), d, v, windy),
            );
            assert_eq!(a, b, "D = {d:e}, v = {v}, wind: {windy}");
        }
        let (a, b) = (
            run(Drag::spray_default(), 1e-3, 1.0, windy),
            run(newton(), 1e-3, 1.0, windy),
        );
        assert_ne!(a, b, "inside the table, wind: {windy}");
        assert!((a.1 - b.1).norm() < 1e-5 * b.1.norm(), "{a:?} {b:?}");
    }
}

/// A wind with a local density 1.2 kg/m³ + `amp` · (a smooth variation with position), as the
/// coupled cloud grid returns one.
fn dense_air(amp: f64) -> impl AirField<f64> {
    AirFns {
        velocity: |x: &Vector3<f64>| Vector3::new((3.0 * x.y).sin() * 5.0, x.x * 2.0, -x.z),
        density: move |x: &Vector3<f64>| 1.2 + amp * (2.0 * x.x + x.z).sin(),
    }
}

/// Air of one density everywhere, sampled once per block (`is_uniform`).
struct UniformDense(f64);

impl AirField<f64> for UniformDense {
    fn velocity(&self, _: &Vector3<f64>) -> Vector3<f64> {
        Vector3::zeros()
    }
    fn density(&self, _: &Vector3<f64>) -> Option<f64> {
        Some(self.0)
    }
    fn is_uniform(&self) -> bool {
        true
    }
}

/// In air with a local density inside the density table's band (0.8–1.5 kg/m³: a varying field
/// of 1.2 ± 0.05 kg/m³ and ± 0.25 kg/m³, and uniform air of 0.85 and 1.45 kg/m³),
/// `Drag::spray_default` against the exact deformed Morrison law: 200 steps of 1 ms of the
/// 4,000 drops within 10⁻⁵ relative in velocity (the table's stated bound on C*), as in still air.
#[test]
fn spray_default_tracks_the_exact_law_in_air_of_a_local_density() {
    let compare = |step: &dyn Fn(&mut Spray<f64>), what: &str| {
        let (mut a, mut b) = (
            drops(Drag::spray_default()),
            drops(Drag::deformed(Drag::Morrison)),
        );
        for _ in 0..200 {
            step(&mut a);
            step(&mut b);
        }
        let worst = worst_relative_velocity_gap(&a, &b);
        println!("{what}: spray_default vs exact deformed Morrison after 200 steps: {worst:e}");
        assert!(worst < 1e-5, "{what}: {worst:e}");
    };
    for amp in [0.05, 0.25] {
        let air = dense_air(amp);
        compare(
            &|s| drop(s.step(&air, 1e-3).unwrap()),
            &format!("1.2 ± {amp}"),
        );
    }
    for rho in [0.85, 1.45] {
        let air = UniformDense(rho);
        compare(
            &|s| drop(s.step(&air, 1e-3).unwrap()),
            &format!("uniform {rho}"),
        );
    }
}

/// With a local density outside the density table's band (0.5, 0.8, 1.6 and 3 kg/m³, varying
/// and uniform), `Drag::spray_default`'s step takes the Newton path: the bits of the same law
/// given as a `Custom` one (no table), for all 4,000 drops over 5 steps, with `step` and
/// `step_exchange`; inside the band it does not (the test can tell the paths apart).
#[test]
fn density_table_falls_back_to_the_newton_path_outside_its_band() {
    let newton = || Drag::Custom(Arc::new(DeformedDrop::new(MorrisonTable::new())));
    let run = |law: Drag<f64>,
               air: &dyn Fn(&mut Spray<f64>, &mut waterfall_droplet::Exchange<f64>)| {
        let mut s = drops(law);
        let mut ex = waterfall_droplet::Exchange::new();
        for _ in 0..5 {
            air(&mut s, &mut ex);
        }
        (s.positions().to_vec(), s.velocities().to_vec(), ex)
    };
    for base in [0.5, 0.8, 1.6, 3.0] {
        let varying = AirFns {
            velocity: |x: &Vector3<f64>| Vector3::new((3.0 * x.y).sin() * 5.0, x.x * 2.0, -x.z),
            // 0.8 itself is outside (the band is 0.8 < ρ_a ≤ 1.5); stay on the outside.
            density: move |x: &Vector3<f64>| {
                base + if base < 1.0 { -0.05 } else { 0.05 } * (2.0 * x.x + x.z).sin().abs()
            },
        };
        let step = |s: &mut Spray<f64>, ex: &mut waterfall_droplet::Exchange<f64>| {
            s.step_exchange(&varying, 1e-3, ex).unwrap();
            s.step(&UniformDense(base), 1e-3).unwrap();
        };
        let (a, b) = (run(Drag::spray_default(), &step), run(newton(), &step));
        assert!(a.0 == b.0 && a.1 == b.1, "density {base}");
        assert_eq!(a.2, b.2, "density {base}: exchange");
    }
    let inside = dense_air(0.05);
    let step = |s: &mut Spray<f64>, _: &mut waterfall_droplet::Exchange<f64>| {
        s.step(&inside, 1e-3).unwrap();
    };
    let (a, b) = (run(Drag::spray_default(), &step), run(newton(), &step));
    assert!(a.1 != b.1, "inside the band");
}
