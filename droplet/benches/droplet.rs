//! Stepping 1,000,000 drops: still air and a sampled wind field, f64 and f32.
//!
//! Run: `cargo bench -p waterfall-droplet -- --measurement-time 3 --warm-up-time 1`.
//! Throughput is reported in drop-steps per second (elements/s).
//!
//! `baseline/*` is the memory-bound reference measured in the same run: one parallel pass over
//! the same 1,000,000-drop arrays that reads positions, velocities and diameters and writes
//! positions and velocities (the bytes a step moves), with almost no arithmetic. Each
//! integrator's rate divided by it is robust to the load on a shared machine.

use std::hint::black_box;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main};
use rayon::prelude::*;
use waterfall_droplet::{
    AirField, AirFns, DeformedDrop, Drag, DragLaw, Integrator, Model, MorrisonTable, NewDrop, Real,
    Spray, StillAir, nalgebra::Vector3,
};

const N: usize = 1_000_000;

fn lit<T: Real>(x: f64) -> T {
    waterfall_droplet::nalgebra::convert(x)
}

/// 1,000,000 drops, diameters log-spaced 10 µm – 2 mm, scattered over a 10 m box.
fn spray<T: Real>(law: Drag<T>, integ: Integrator) -> Spray<T> {
    let mut s = Spray::new(Model::water_in_air(law), integ);
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..N {
        let d = 1.0e-5 * (200.0f64).powf(rnd());
        s.spawn(NewDrop {
            position: Vector3::new(lit(10.0 * rnd()), lit(10.0 * rnd()), lit(10.0 * rnd())),
            velocity: Vector3::new(lit(rnd() - 0.5), lit(rnd() - 0.5), lit(-rnd())),
            diameter: lit(d),
            lifetime: lit(f64::INFINITY),
        })
        .expect("valid drop");
    }
    s
}

fn wind<T: Real>() -> impl AirField<T> {
    |x: &Vector3<T>| {
        Vector3::new(
            (x.y * lit(0.7)).sin() * lit(2.0),
            (x.x * lit(0.5)).cos() * lit(2.0),
            (x.z * lit(0.3)).sin() * lit(0.5),
        )
    }
}

fn bench_case<T: Real, A: AirField<T>>(
    c: &mut Criterion,
    name: &str,
    law: Drag<T>,
    integ: Integrator,
    air: A,
) {
    let mut s = spray(law, integ);
    let dt = lit::<T>(1.0e-3);
    let mut group = c.benchmark_group("step_1M_drops");
    group.throughput(Throughput::Elements(N as u64));
    group.sample_size(10);
    group.bench_function(name, |b| {
        b.iter(|| {
            let out = s.step(black_box(&air), dt).expect("step");
            black_box(out);
        })
    });
    group.finish();
}

/// The memory-bound baseline: x += v dt, v += g' D dt/D₀ over the arrays of a 1M-drop spray,
/// in the spray's chunks of 4096 drops per rayon task.
fn bench_baseline<T: Real>(c: &mut Criterion, name: &str) {
    let mut group = c.benchmark_group("step_1M_drops");
    group.throughput(Throughput::Elements(N as u64));
    group.sample_size(10);
    memory_pass::<T>(&mut group, name);
    group.finish();
}

/// [`bench_baseline`]'s pass as a case of `group`.
fn memory_pass<T: Real>(group: &mut BenchmarkGroup<'_, WallTime>, name: &str) {
    let s = spray::<T>(Drag::Stokes, Integrator::ImplicitEuler);
    let mut pos = s.positions().to_vec();
    let mut vel = s.velocities().to_vec();
    let diam = s.diameters().to_vec();
    let dt = lit::<T>(1.0e-3);
    let g = Vector3::new(T::zero(), T::zero(), lit::<T>(-9.8e3) * dt);
    group.bench_function(name, |b| {
        b.iter(|| {
            pos.par_chunks_mut(4096)
                .zip(vel.par_chunks_mut(4096))
                .zip(diam.par_chunks(4096))
                .for_each(|((xs, vs), ds)| {
                    for ((x, v), d) in xs.iter_mut().zip(vs.iter_mut()).zip(ds) {
                        *x += *v * dt;
                        *v += g * *d;
                    }
                });
            black_box(&mut pos);
        })
    });
}

fn benches(c: &mut Criterion) {
    let em = Integrator::ExponentialMidpoint;
    bench_baseline::<f64>(c, "f64/baseline/memory_pass");
    bench_baseline::<f32>(c, "f32/baseline/memory_pass");
    bench_case::<f64, _>(
        c,
        "f64/still/constant_cr/exp_midpoint",
        Drag::constant(0.44).unwrap(),
        em,
        StillAir,
    );
    bench_case::<f64, _>(
        c,
        "f64/wind/constant_cr/exp_midpoint",
        Drag::constant(0.44).unwrap(),
        em,
        wind::<f64>(),
    );
    bench_case::<f32, _>(
        c,
        "f32/still/constant_cr/exp_midpoint",
        Drag::constant(0.44).unwrap(),
        em,
        StillAir,
    );
    bench_case::<f32, _>(
        c,
        "f32/wind/constant_cr/exp_midpoint",
        Drag::constant(0.44).unwrap(),
        em,
        wind::<f32>(),
    );
    bench_case::<f64, _>(
        c,
        "f64/still/constant_cr/implicit_euler",
        Drag::constant(0.44).unwrap(),
        Integrator::ImplicitEuler,
        StillAir,
    );
    bench_case::<f32, _>(
        c,
        "f32/still/constant_cr/implicit_euler",
        Drag::constant(0.44).unwrap(),
        Integrator::ImplicitEuler,
        StillAir,
    );
    bench_case::<f64, _>(
        c,
        "f64/still/schiller_naumann/exp_midpoint",
        Drag::SchillerNaumann,
        em,
        StillAir,
    );
    bench_case::<f64, _>(
        c,
        "f64/still/morrison/exp_midpoint",
        Drag::Morrison,
        em,
        StillAir,
    );
    // Issues 16 and 17: every drag law against the memory pass, one group, one run.
    bench_drag_laws(c);
    bench_dense_air(c);
}

/// A cheap sheared wind with a local air density 1.2 kg/m³ + 0.005 kg/m⁴ · (z − 5 m) (the
/// coupled cloud grid's case: its moist-air density is 1.15–1.25 kg/m³ in the default scene),
/// linear in position so that the field's cost does not hide the drag law's.
fn dense_wind() -> impl AirField<f64> {
    AirFns {
        velocity: |x: &Vector3<f64>| Vector3::new(0.2 * x.z, -0.1 * x.x, 0.0),
        density: |x: &Vector3<f64>| 1.2 + 0.005 * (x.z - 5.0),
    }
}

/// Group `dense_air`: in [`dense_wind`] (an air field with a local density), f64, exponential
/// midpoint, dt = 1 ms: [`Drag::spray_default`] (its half step from the density table), the
/// same law on the Newton path (given as a `Custom` law: the default's step before the density
/// table), and the constant law; then the default and the constant law in the same wind without
/// a local density (the background air's table); beside the memory pass (at the start and the
/// end).
fn bench_dense_air(c: &mut Criterion) {
    let em = Integrator::ExponentialMidpoint;
    let air = dense_wind();
    let laws: Vec<(&str, Drag<f64>)> = vec![
        ("f64/dense_wind/spray_default", Drag::spray_default()),
        (
            "f64/dense_wind/newton_path",
            Drag::Custom(std::sync::Arc::new(DeformedDrop::new(MorrisonTable::new()))),
        ),
        ("f64/dense_wind/constant_cr", Drag::constant(0.44).unwrap()),
    ];
    // The same wind without a local density (the background air's table).
    let plain = |x: &Vector3<f64>| Vector3::new(0.2 * x.z, -0.1 * x.x, 0.0);
    let mut group = c.benchmark_group("dense_air");
    group.throughput(Throughput::Elements(N as u64));
    group.sample_size(10);
    memory_pass::<f64>(&mut group, "f64/baseline/memory_pass");
    for (name, law) in laws {
        let mut s = spray::<f64>(law, em);
        group.bench_function(name, |b| {
            b.iter(|| {
                let out = s.step(black_box(&air), 1.0e-3).expect("step");
                black_box(out);
            })
        });
    }
    for (name, law) in [
        ("f64/plain_wind/spray_default", Drag::spray_default()),
        ("f64/plain_wind/constant_cr", Drag::constant(0.44).unwrap()),
    ] {
        let mut s = spray::<f64>(law, em);
        group.bench_function(name, |b| {
            b.iter(|| {
                let out = s.step(black_box(&plain), 1.0e-3).expect("step");
                black_box(out);
            })
        });
    }
    memory_pass::<f64>(&mut group, "f64/baseline/memory_pass_end");
    group.finish();
}

/// Every law of [`Drag::all`] (the order of the evidence; the first is [`Drag::spray_default`],
/// deformed tabulated Morrison), the exact deformed Morrison law and the tabulated sphere law,
/// f64, exponential midpoint (the default integrator), still air, dt = 1 ms, beside the memory
/// pass, in group `drag_laws`: each law's throughput over the memory pass's is its cost ratio
/// (`docs/droplet.md`, drag-law table; issue 17's target ≥ 0.5 for the default).
fn bench_drag_laws(c: &mut Criterion) {
    let em = Integrator::ExponentialMidpoint;
    let mut laws: Vec<(String, Drag<f64>)> = Drag::all(0.44)
        .expect("C_r = 0.44 is valid")
        .into_iter()
        .enumerate()
        .map(|(i, d)| (format!("f64/{i}/{}", DragLaw::<f64>::name(&d)), d))
        .collect();
    laws.push((
        "f64/exact/deformed Morrison".into(),
        Drag::deformed(Drag::Morrison),
    ));
    laws.push(("f64/table/Morrison (tabulated)".into(), Drag::MorrisonTable));
    let mut group = c.benchmark_group("drag_laws");
    group.throughput(Throughput::Elements(N as u64));
    group.sample_size(10);
    memory_pass::<f64>(&mut group, "f64/baseline/memory_pass");
    for (name, law) in laws {
        let mut s = spray::<f64>(law, em);
        group.bench_function(name.replace(['(', ')', ',', ' '], "_"), |b| {
            b.iter(|| {
                let out = s.step(black_box(&StillAir), 1.0e-3).expect("step");
                black_box(out);
            })
        });
    }
    // The memory pass again at the end: the spread of the two brackets the load's drift.
    memory_pass::<f64>(&mut group, "f64/baseline/memory_pass_end");
    group.finish();
}

criterion_group!(droplet, benches);
criterion_main!(droplet);
