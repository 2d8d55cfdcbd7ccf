//! The crate is generic over the float type: f32 results agree with f64 to single precision.

use waterfall_droplet::nalgebra::Vector3;
use waterfall_droplet::{CliftGauvin, Drag, Integrator, Model, NewDrop, Spray, UniformWind};

fn laws<T: waterfall_droplet::Real>() -> Vec<Drag<T>> {
    vec![
        Drag::constant(waterfall_droplet::nalgebra::convert(0.44)).unwrap(),
        Drag::Stokes,
        Drag::SchillerNaumann,
        Drag::CliftGauvin(CliftGauvin::classic()),
        Drag::Morrison,
        Drag::deformed(Drag::Morrison),
    ]
}

/// Terminal velocities in f32 within 2·10⁻⁶ of f64 (f32 rounding is 6·10⁻⁸), and 200 steps of a
/// spray in a wind within 10⁻⁴ (relative to the speed scale).
#[test]
fn f32_agrees_with_f64() {
    for (l32, l64) in laws::<f32>().into_iter().zip(laws::<f64>()) {
        let m32 = Model::water_in_air(l32);
        let m64 = Model::water_in_air(l64);
        for &d in &[10e-6, 0.1e-3, 1e-3, 5e-3] {
            let v32 = m32.terminal_velocity(d as f32).unwrap() as f64;
            let v64 = m64.terminal_velocity(d).unwrap();
            assert!(
                (v32 / v64 - 1.0).abs() < 2e-6,
                "{:?} D {d}: {v32} vs {v64}",
                m64.law()
            );
        }
        for integ in [Integrator::ImplicitEuler, Integrator::ExponentialMidpoint] {
            let mut s32 = Spray::new(m32.clone(), integ);
            let mut s64 = Spray::new(m64.clone(), integ);
            for i in 0..50 {
                let f = i as f64;
                let d = 1e-5 * 300f64.powf(f / 50.0);
                let v = Vector3::new(3.0 * (f * 0.3).sin(), 2.0, 4.0 * (f * 0.7).cos());
                s64.spawn(NewDrop {
                    position: Vector3::zeros(),
                    velocity: v,
                    diameter: d,
                    lifetime: 10.0,
                })
                .unwrap();
                s32.spawn(NewDrop {
                    position: Vector3::zeros(),
                    velocity: v.cast::<f32>(),
                    diameter: d as f32,
                    lifetime: 10.0,
                })
                .unwrap();
            }
            for _ in 0..200 {
                s32.step(&UniformWind(Vector3::new(1.0f32, -0.5, 0.0)), 2e-3)
                    .unwrap();
                s64.step(&UniformWind(Vector3::new(1.0f64, -0.5, 0.0)), 2e-3)
                    .unwrap();
            }
            for (a, b) in s32.velocities().iter().zip(s64.velocities()) {
                assert!(
                    (a.cast::<f64>() - b).norm() < 1e-4 * (1.0 + b.norm()),
                    "{:?} {integ:?}: {a} vs {b}",
                    m64.law()
                );
            }
        }
    }
}
