//! Bad input is refused at construction with an error naming the field, the value and the
//! allowed range — never a panic or a NaN later.

use waterfall_droplet::nalgebra::Vector3;
use waterfall_droplet::{
    Air, AirFns, ConstantCr, Drag, DropletError, Integrator, Liquid, Model, NewDrop, Spray,
    StillAir,
};

fn field_of(e: &DropletError) -> &'static str {
    match e {
        DropletError::InvalidParameter { field, .. } => field,
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

fn assert_refused<T: std::fmt::Debug>(r: Result<T, DropletError>, field: &str, value: f64) {
    let e = r.expect_err("must be refused");
    assert!(
        field_of(&e).starts_with(field),
        "field {:?} for {field}",
        field_of(&e)
    );
    let msg = e.to_string();
    assert!(
        msg.contains(field) && msg.contains("allowed"),
        "message: {msg}"
    );
    if let DropletError::InvalidParameter { value: v, .. } = e {
        assert!(
            v.to_bits() == value.to_bits() || v == value,
            "value {v} vs {value}"
        );
    }
}

const BAD: [f64; 5] = [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

#[test]
fn bad_air_liquid_and_drag_parameters() {
    for b in BAD {
        assert_refused(Air::new(b, 1.8e-5), "air density", b);
        assert_refused(Air::new(1.2, b), "air viscosity", b);
        assert_refused(Liquid::new(b, 0.07), "drop density", b);
        assert_refused(Liquid::new(998.0, b), "surface tension", b);
        assert_refused(ConstantCr::new(b), "drag coefficient", b);
        assert_refused(Drag::constant(b), "drag coefficient", b);
    }
}

#[test]
fn air_at_or_above_drop_density_is_refused() {
    let g = Vector3::new(0.0, 0.0, -9.81);
    for rho_a in [998.2, 1200.0] {
        let air = Air::new(rho_a, 1.8e-5).unwrap();
        let e = Model::new(Drag::Stokes, air, Liquid::water(), g).unwrap_err();
        assert_eq!(field_of(&e), "air density (kg/m^3)");
        assert!(e.to_string().contains("< the drop density 998.2"), "{e}");
    }
    let m = Model::water_in_air(Drag::Stokes);
    assert_refused(m.terminal_velocity_in(1e-3, 998.2), "air density", 998.2);
    assert_refused(
        Model::new(
            Drag::Stokes,
            Air::standard(),
            Liquid::water(),
            Vector3::new(0.0, f64::NAN, 0.0),
        ),
        "gravity",
        f64::NAN,
    );
}

#[test]
fn bad_drops_and_steps() {
    let m = Model::water_in_air(Drag::SchillerNaumann);
    let mut s = Spray::new(m.clone(), Integrator::ExponentialMidpoint);
    let ok = NewDrop {
        position: Vector3::zeros(),
        velocity: Vector3::zeros(),
        diameter: 1e-4,
        lifetime: 1.0,
    };
    s.spawn(ok).unwrap();
    for b in BAD {
        assert_refused(s.spawn(NewDrop { diameter: b, ..ok }), "diameter", b);
        assert_refused(m.terminal_velocity(b), "diameter", b);
        assert_refused(m.relaxation_time(b, 1.0), "diameter", b);
        if b.is_nan() || b <= 0.0 {
            assert_refused(s.spawn(NewDrop { lifetime: b, ..ok }), "lifetime", b);
        }
        assert_refused(s.step(&StillAir, b), "time step", b);
        let (mut x, mut v) = (Vector3::zeros(), Vector3::zeros());
        assert_refused(
            Integrator::ImplicitEuler.step(&m, &StillAir, &mut x, &mut v, 1e-4, b),
            "time step",
            b,
        );
        assert_refused(
            Integrator::ImplicitEuler.step(&m, &StillAir, &mut x, &mut v, b, 1e-3),
            "diameter",
            b,
        );
    }
    assert_refused(
        s.spawn(NewDrop {
            position: Vector3::new(f64::NAN, 0.0, 0.0),
            ..ok
        }),
        "position",
        f64::NAN,
    );
    assert_refused(
        s.spawn(NewDrop {
            velocity: Vector3::new(0.0, f64::INFINITY, 0.0),
            ..ok
        }),
        "velocity",
        f64::INFINITY,
    );
    // An infinite lifetime is allowed; refused steps leave the drops and the clock untouched.
    s.spawn(NewDrop {
        lifetime: f64::INFINITY,
        ..ok
    })
    .unwrap();
    assert_eq!(s.len(), 2);
    assert_eq!(s.time(), 0.0);
    assert!(s.velocities().iter().all(|v| *v == Vector3::zeros()));
    // A local air density from the field that is not in (0, rho_p) stops the step with an error.
    for rho in [0.0, -1.0, f64::NAN, 998.2, 2000.0] {
        let air = AirFns {
            velocity: |_: &Vector3<f64>| Vector3::zeros(),
            density: move |_: &Vector3<f64>| rho,
        };
        assert_refused(s.step(&air, 1e-3), "local air density", rho);
    }
    // Explicit Euler far past its bound ends in a clear error, not NaN drops.
    let mut e = Spray::new(m, Integrator::ExplicitEuler);
    e.spawn(NewDrop {
        diameter: 10e-6,
        velocity: Vector3::new(5.0, 0.0, 0.0),
        ..ok
    })
    .unwrap();
    let mut err = None;
    for _ in 0..2000 {
        if let Err(x) = e.step(&StillAir, 0.1) {
            err = Some(x);
            break;
        }
    }
    let err = err.expect("explicit Euler at 300 tau must fail");
    assert!(matches!(err, DropletError::Unstable { .. }), "{err:?}");
    assert!(err.to_string().contains("explicit Euler"), "{err}");
}
