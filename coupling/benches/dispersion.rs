//! What the air's sub-grid eddies cost stage B (`cloud.subgrid_dispersion`, docs/stream.md §10):
//! one step of 20,000 curtain parcels in the cloud grid's air, without eddies (the baseline,
//! session 6's step) and with them (the Langevin update, three normal draws and the drag
//! response per parcel), in one group; and the per-step sub-grid estimate over the default
//! scene's 40 × 30 × 80 cells beside the cloud solver's own step on the same grid.
//!
//! `cargo bench -p waterfall-coupling --bench dispersion`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use waterfall_coupling::Scene;
use waterfall_coupling::breakup::Parcel;
use waterfall_coupling::rng::SplitMix64;
use waterfall_coupling::spray::{SprayPhase, Turbulence};
use waterfall_coupling::stage_b::CloudAir;
use waterfall_coupling::subgrid::Subgrid;
use waterfall_stable_fluids::StableFluids;

/// The default scene's cloud with a curtain-like downdraft: 30 m/s down in a 7 m × 1.2 m
/// column at the fall, still air elsewhere.
fn sheared_cloud(scene: &Scene) -> StableFluids {
    let mut fluid =
        StableFluids::new(waterfall_coupling::stage_b::fluid_config(scene).unwrap()).unwrap();
    let g = fluid.grid().clone();
    let [nx, ny, nz] = g.dims;
    fluid.edit_velocity(|[_, _, w]| {
        for k in 0..=nz {
            for j in 0..ny {
                for i in 0..nx {
                    let c = g.cell_centre(i, j, k.min(nz - 1));
                    if c.x.abs() < 3.5 && c.y < 6.0 && c.y > 3.6 {
                        w[i + nx * (j + ny * k)] = -30.0;
                    }
                }
            }
        }
    });
    fluid
}

fn parcels(scene: &Scene, n: usize) -> SprayPhase {
    let mut s = SprayPhase::curtain(scene).unwrap();
    let mut rng = SplitMix64::new(3);
    for i in 0..n {
        let d = 2e-3 + 4e-3 * rng.uniform();
        let mass = 0.05;
        let p = Parcel {
            position: Vector3::new(
                -3.5 + 7.0 * rng.uniform(),
                4.0 + 1.5 * rng.uniform(),
                5.0 + 85.0 * rng.uniform(),
            ),
            velocity: Vector3::new(0.0, 0.0, -9.0),
            diameter: d,
            mass,
            weight: mass / (1000.0 * std::f64::consts::PI * d * d * d / 6.0),
        };
        s.spawn_parcel(i as u64, &p, 0.0).unwrap();
    }
    s
}

fn bench(c: &mut Criterion) {
    let scene = Scene::default_scene();
    let fluid = sheared_cloud(&scene);
    let mut eddies = Subgrid::new(fluid.grid());
    eddies.update(fluid.velocity());
    let dt = scene.run.dt;
    let n = 20_000;
    let mut group = c.benchmark_group("curtain_step_20k");
    group.throughput(Throughput::Elements(n as u64));
    group.sample_size(20);
    let mut plain = parcels(&scene, n);
    group.bench_function("grid air only (baseline)", |b| {
        b.iter(|| plain.step(&CloudAir { fluid: &fluid }, dt, None).unwrap())
    });
    let mut turbulent = parcels(&scene, n);
    let mut rng = SplitMix64::new(11);
    group.bench_function("grid air + sub-grid eddies", |b| {
        b.iter(|| {
            let t = Turbulence {
                eddies: &eddies,
                rng: &mut rng,
            };
            turbulent
                .step(&CloudAir { fluid: &fluid }, dt, Some(t))
                .unwrap()
        })
    });
    group.finish();

    let mut group = c.benchmark_group("subgrid_vs_cloud_step_40x30x80");
    group.sample_size(10);
    group.throughput(Throughput::Elements(fluid.grid().cell_count() as u64));
    let mut e = Subgrid::new(fluid.grid());
    group.bench_function("sub-grid estimate", |b| {
        b.iter(|| e.update(fluid.velocity()))
    });
    let mut f = sheared_cloud(&scene);
    group.bench_function("cloud solver step (baseline)", |b| {
        b.iter(|| f.step(dt).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
