//! The stepping loop works on blocks of drops: a uniform field (sampled once per block) gives
//! the bits of the same field sampled at every drop, and a bad drop in the middle of a block
//! stops the step exactly where a drop-by-drop loop would.

use waterfall_droplet::nalgebra::Vector3;
use waterfall_droplet::{AirFns, DropletError, Integrator, NewDrop, Spray, StillAir, UniformWind};

use super::water;

fn bits(v: &Vector3<f64>) -> [u64; 3] {
    [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
}

/// 300 drops (several blocks and a partial one), 10 µm – 3 mm, moving in all directions.
fn drops(n: usize) -> Vec<NewDrop<f64>> {
    (0..n)
        .map(|i| {
            let f = i as f64;
            NewDrop {
                position: Vector3::new(f * 0.01, (f * 0.3).sin(), 1.0),
                velocity: Vector3::new((f * 1.3).cos() * 6.0, (f * 0.7).sin(), -(f * 0.2).cos()),
                diameter: 1e-5 * 300f64.powf((f * 0.618).fract()),
                lifetime: f64::INFINITY,
            }
        })
        .collect()
}

/// StillAir and UniformWind (declared uniform, sampled once per block) against the same fields
/// written as closures (sampled at every drop): bitwise identical after 30 steps, for every
/// integrator and the constant, Schiller–Naumann and deformed-drop laws.
#[test]
fn uniform_fields_give_the_bits_of_per_drop_sampling() {
    let w = Vector3::new(1.5, -0.5, 0.25);
    for law in [0, 2, 6] {
        let model = water(super::properties_law(law));
        for integ in Integrator::ALL {
            let dt = if integ == Integrator::ExplicitEuler {
                1e-5
            } else {
                2e-3
            };
            let mut a = Spray::new(model.clone(), integ);
            let mut b = Spray::new(model.clone(), integ);
            let mut c = Spray::new(model.clone(), integ);
            let mut e = Spray::new(model.clone(), integ);
            for s in [&mut a, &mut b, &mut c, &mut e] {
                s.spawn_all(drops(300)).unwrap();
            }
            for _ in 0..30 {
                a.step(&StillAir, dt).unwrap();
                b.step(&|_: &Vector3<f64>| Vector3::zeros(), dt).unwrap();
                c.step(&UniformWind(w), dt).unwrap();
                e.step(&move |_: &Vector3<f64>| w, dt).unwrap();
            }
            for i in 0..300 {
                assert_eq!(
                    bits(&a.positions()[i]),
                    bits(&b.positions()[i]),
                    "{integ:?} {i}"
                );
                assert_eq!(bits(&a.velocities()[i]), bits(&b.velocities()[i]));
                assert_eq!(
                    bits(&c.positions()[i]),
                    bits(&e.positions()[i]),
                    "{integ:?} {i}"
                );
                assert_eq!(bits(&c.velocities()[i]), bits(&e.velocities()[i]));
            }
            assert!(a.velocities()[7] != c.velocities()[7], "the wind matters");
        }
    }
}

/// A local air density out of range only for x > 1.495 m: drop 150 (x = 1.50 m), in the middle
/// of the third block of 64, is the first refused. The error names its density; drops 0–149
/// are stepped exactly as single drops, drops 150–299 are untouched. For the exponential
/// midpoint a density that is bad only at the midpoint is refused the same way.
#[test]
fn a_bad_drop_inside_a_block_stops_the_step_where_a_drop_loop_would() {
    let model = water(super::properties_law(0));
    let dt = 1e-3;
    let air = AirFns {
        velocity: |x: &Vector3<f64>| Vector3::new(0.0, x.x, 0.0),
        density: |x: &Vector3<f64>| if x.x > 1.495 { 1200.0 } else { 1.2 },
    };
    for integ in Integrator::ALL {
        let mut s = Spray::new(model.clone(), integ);
        s.spawn_all(drops(300)).unwrap();
        let before = s.clone();
        let err = s.step(&air, dt).expect_err("drop 150 is refused");
        match &err {
            DropletError::InvalidParameter { field, value, .. } => {
                assert!(field.starts_with("local air density"), "{field}");
                assert_eq!(*value, 1200.0);
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(s.time(), 0.0);
        for i in 0..300 {
            let (mut x, mut v) = (before.positions()[i], before.velocities()[i]);
            if i < 150 {
                integ
                    .step(&model, &air, &mut x, &mut v, before.diameters()[i], dt)
                    .unwrap();
            }
            assert_eq!(bits(&s.positions()[i]), bits(&x), "{integ:?} drop {i}");
            assert_eq!(bits(&s.velocities()[i]), bits(&v), "{integ:?} drop {i}");
        }
    }
    // Bad only at the midpoint: drop 0 starts at x = 0 moving at +6 m/s in x, so its midpoint
    // after 1 ms is at x ≈ 3 mm; a density bad above x = 1 mm refuses it there.
    let mid_air = AirFns {
        velocity: |_: &Vector3<f64>| Vector3::zeros(),
        density: |x: &Vector3<f64>| if x.x > 1e-3 && x.x < 0.005 { -1.0 } else { 1.2 },
    };
    let mut s = Spray::new(model.clone(), Integrator::ExponentialMidpoint);
    s.spawn_all(drops(1)).unwrap();
    let err = s.step(&mid_air, 1e-3).expect_err("refused at the midpoint");
    assert!(matches!(err, DropletError::InvalidParameter { value, .. } if value == -1.0));
    assert_eq!(s.positions()[0], Vector3::new(0.0, 0.0, 1.0), "untouched");
}

/// A drop that becomes non-finite in the middle of a block (explicit Euler far beyond its
/// stability bound for the 10 µm drops only) is reported as unstable with its diameter.
#[test]
fn a_non_finite_drop_inside_a_block_is_reported_with_its_diameter() {
    let model = water(super::properties_law(0));
    let mut s = Spray::new(model, Integrator::ExplicitEuler);
    let mut ds = drops(100);
    for (i, d) in ds.iter_mut().enumerate() {
        d.diameter = if i == 70 { 10e-6 } else { 2e-3 };
    }
    s.spawn_all(ds).unwrap();
    let mut err = None;
    for _ in 0..3000 {
        if let Err(e) = s.step(&StillAir, 0.02) {
            err = Some(e);
            break;
        }
    }
    match err.expect("explicit Euler at dt = 60 tau diverges") {
        DropletError::Unstable { diameter, dt, .. } => {
            assert_eq!(diameter, 10e-6);
            assert_eq!(dt, 0.02);
        }
        other => panic!("{other:?}"),
    }
    assert!(s.velocities()[69].norm().is_finite() && !s.velocities()[70].norm().is_finite());
}
