//! Properties (proptest): no overshoot of the terminal speed from rest, no growth of the kinetic
//! energy relative to a uniform wind without gravity, and results that do not depend on a drop's
//! index or on the number of threads.

use proptest::prelude::*;
use waterfall_droplet::nalgebra::Vector3;
use waterfall_droplet::{
    AirField, AirFns, Drag, Integrator, Model, NewDrop, Spray, StillAir, UniformWind,
};

use super::{water, weightless};

/// A non-uniform wind with a density that varies with height (±10 %), for the
/// order- and thread-independence properties.
fn swirl() -> impl AirField<f64> {
    AirFns {
        velocity: |x: &Vector3<f64>| {
            Vector3::new(
                2.0 * (0.5 * x.z).sin(),
                (0.3 * x.x).cos(),
                0.5 * (0.2 * x.y).sin(),
            )
        },
        density: |x: &Vector3<f64>| 1.204 * (1.0 - 0.01 * (x.z - 10.0)).clamp(0.9, 1.1),
    }
}

fn law(i: usize) -> Drag<f64> {
    super::properties_law(i)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Released from rest in still air, a drop never exceeds its terminal speed: implicit Euler
    /// at any step (0.01 τ … 10⁴ τ), explicit Euler and the exponential midpoint for steps up to
    /// τ (the exponential midpoint also at any step for Stokes drag, where it is exact).
    #[test]
    fn from_rest_never_exceeds_terminal_speed(
        law_i in 0usize..7,
        log_d in (10e-6f64).ln()..(5.8e-3f64).ln(),
        log_dt_tau in (0.01f64).ln()..(1.0e4f64).ln(),
    ) {
        let m = water(law(law_i));
        let d = log_d.exp();
        let vt = m.terminal_velocity(d).unwrap();
        let tau = m.relaxation_time(d, vt).unwrap();
        let dt = log_dt_tau.exp() * tau;
        let mut integs = vec![Integrator::ImplicitEuler];
        if dt <= tau || law_i == 1 {
            integs.push(Integrator::ExponentialMidpoint);
        }
        if dt <= tau {
            integs.push(Integrator::ExplicitEuler);
        }
        let steps = ((20.0 * tau / dt).ceil() as usize).clamp(5, 2000);
        for integ in integs {
            let (mut x, mut v) = (Vector3::zeros(), Vector3::zeros());
            for _ in 0..steps {
                integ.step(&m, &StillAir, &mut x, &mut v, d, dt).unwrap();
                prop_assert!(v.norm() <= vt * (1.0 + 1e-12), "{:?}: {} > {}", integ, v.norm(), vt);
            }
        }
    }

    /// Without gravity, |u_p − u_a|² (the kinetic energy per unit mass relative to a uniform
    /// wind, times 2) never grows (beyond a few ulps of the velocities), for the stable integrators at any step and explicit Euler
    /// below its bound 2τ (τ at the initial slip).
    #[test]
    fn without_gravity_relative_kinetic_energy_never_grows(
        law_i in 0usize..7,
        log_d in (10e-6f64).ln()..(5.8e-3f64).ln(),
        log_dt in (1e-6f64).ln()..(10.0f64).ln(),
        w in prop::array::uniform3(-20.0f64..20.0),
        v0 in prop::array::uniform3(-30.0f64..30.0),
    ) {
        let m = weightless(law(law_i));
        let d = log_d.exp();
        let dt = log_dt.exp();
        let wind = Vector3::from(w);
        let v0 = Vector3::from(v0);
        let tau0 = m.relaxation_time(d, (v0 - wind).norm()).unwrap();
        let mut integs = vec![Integrator::ImplicitEuler, Integrator::ExponentialMidpoint];
        if dt < 2.0 * tau0 {
            integs.push(Integrator::ExplicitEuler);
        }
        // Rounding of u_p near u_a: a few ulps of the velocities' magnitude.
        let floor = 1e-14 * (wind.norm() + v0.norm());
        for integ in integs {
            let (mut x, mut v) = (Vector3::zeros(), v0);
            let mut e = (v - wind).norm_squared();
            for _ in 0..50 {
                integ.step(&m, &UniformWind(wind), &mut x, &mut v, d, dt).unwrap();
                let e1 = (v - wind).norm_squared();
                prop_assert!(
                    e1.sqrt() <= e.sqrt() * (1.0 + 1e-12) + floor, "{:?}: {} > {}", integ, e1, e);
                e = e1;
            }
        }
    }
}

/// A spray of `n` drops with mixed sizes, positions and velocities (deterministic), optionally
/// in reverse order.
fn mixed_spray(model: &Model<f64>, integ: Integrator, n: usize, reverse: bool) -> Spray<f64> {
    let mut drops: Vec<NewDrop<f64>> = (0..n)
        .map(|i| {
            let f = i as f64;
            NewDrop {
                position: Vector3::new(
                    (f * 0.37).sin() * 5.0,
                    (f * 0.11).cos() * 5.0,
                    10.0 + (f * 0.07).sin(),
                ),
                velocity: Vector3::new(
                    (f * 1.3).cos() * 8.0,
                    (f * 0.7).sin() * 8.0,
                    -(f * 0.3).cos().abs() * 10.0,
                ),
                diameter: 1e-5 * 300f64.powf((f * 0.618).fract()),
                lifetime: 0.002 + 0.2 * (f * 0.414).fract(),
            }
        })
        .collect();
    if reverse {
        drops.reverse();
    }
    let mut s = Spray::new(model.clone(), integ);
    s.spawn_all(drops).unwrap();
    s
}

/// Steps a spray 40 times in a wind with a varying air density, in a rayon pool of `threads`;
/// returns the final state and the expired drops.
fn run(s: &mut Spray<f64>, threads: usize) -> Vec<waterfall_droplet::RemovedDrop<f64>> {
    let dt = step_of(s.integrator());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let air = swirl();
    let mut expired = Vec::new();
    pool.install(|| {
        for _ in 0..40 {
            expired.extend(s.step(&air, dt).unwrap());
        }
    });
    expired
}

/// 5 ms, or 0.1 ms for explicit Euler (stable for D ≥ 10 µm, 2τ ≥ 0.6 ms).
fn step_of(integ: Integrator) -> f64 {
    if integ == Integrator::ExplicitEuler {
        1e-4
    } else {
        5e-3
    }
}

fn bits(v: &Vector3<f64>) -> [u64; 3] {
    [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
}

/// 10,000 drops (three rayon chunks) stepped with 1 and with 2 threads give bitwise identical
/// positions, velocities and expired drops; stored in reverse order they give the same drops in
/// reverse; and each equals the single-drop `Integrator::step` of the same drop.
#[test]
fn results_do_not_depend_on_index_or_thread_count() {
    for law_i in [0, 2, 5] {
        let model = water(law(law_i));
        for integ in Integrator::ALL {
            let n = 10_000;
            let mut a = mixed_spray(&model, integ, n, false);
            let mut b = mixed_spray(&model, integ, n, false);
            let mut r = mixed_spray(&model, integ, n, true);
            let ea = run(&mut a, 1);
            let eb = run(&mut b, 2);
            let er = run(&mut r, 2);
            assert_eq!(er.len(), ea.len());
            assert!(
                !ea.is_empty() && !a.is_empty(),
                "some drops expire, some remain"
            );
            assert_eq!(a.len(), b.len());
            assert_eq!(a.len(), r.len());
            for i in 0..a.len() {
                assert_eq!(bits(&a.positions()[i]), bits(&b.positions()[i]));
                assert_eq!(bits(&a.velocities()[i]), bits(&b.velocities()[i]));
                let j = r.len() - 1 - i;
                assert_eq!(bits(&a.positions()[i]), bits(&r.positions()[j]));
                assert_eq!(bits(&a.velocities()[i]), bits(&r.velocities()[j]));
            }
            assert_eq!(ea.len(), eb.len());
            for (x, y) in ea.iter().zip(&eb) {
                assert_eq!(bits(&x.position), bits(&y.position));
                assert_eq!(x.mass.to_bits(), y.mass.to_bits());
            }
            // Single-drop stepping gives the same bits as the parallel loop.
            let mut one = mixed_spray(&model, integ, 3, false);
            one.remove_where(|d| d.index != 2);
            let (mut x, mut v) = (one.positions()[0], one.velocities()[0]);
            let d = one.diameters()[0];
            let mut longer = Spray::new(model.clone(), integ);
            longer
                .spawn(NewDrop {
                    position: x,
                    velocity: v,
                    diameter: d,
                    lifetime: f64::INFINITY,
                })
                .unwrap();
            run(&mut longer, 2);
            let air = swirl();
            for _ in 0..40 {
                integ
                    .step(&model, &air, &mut x, &mut v, d, step_of(integ))
                    .unwrap();
            }
            assert_eq!(bits(&x), bits(&longer.positions()[0]));
            assert_eq!(bits(&v), bits(&longer.velocities()[0]));
        }
    }
}
