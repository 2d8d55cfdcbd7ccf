//! One frame of `waterfall render`, with its cost per parcel and per ray-march sample:
//! - `water/N`: a falling sheet of N streaks (the default run's stream at 10 s is about 3,000
//!   parcels plus its spray), no cloud; throughput in parcels;
//! - `mist/n³`: an n³ cloud grid filled with a smooth plume, no water; throughput in view-ray
//!   march samples (counted by the renderer), so the cost per sample shows whether the march
//!   or the per-frame light grid dominates as the grid grows;
//! - `frame_per_streak/1280x720`, `frame_per_march_sample/1280x720`: one frame with both at the
//!   default run's sizes (3,000 parcels, 40 × 30 × 80 cells) at 1280×720, supersample 2, timed
//!   twice with the throughput in the streaks it drew and in the view-ray march samples it read
//!   (both counted by the renderer and printed), so the cost per streak and per sample of a
//!   whole frame shows, and how the renderer scales with the scene.
//!
//! Each frame is drawn over a background ray-cast once ([`Backdrop`]), as `waterfall render`
//! draws a run's frames. `cargo bench -p waterfall-cli --bench render`; `cargo test --benches` runs each once.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use waterfall_cli::render::water::WaterLook;
use waterfall_cli::render::{
    Backdrop, Camera, DensityGrid, Environment, Frame, ParticleClass, RenderSettings, render_on,
};

fn camera(width: u32, height: u32) -> Camera {
    Camera {
        position: [30.0, 60.0, 12.0],
        look_at: [0.0, 0.0, 10.0],
        width,
        height,
        fov_deg: 45.0,
        ..Camera::default()
    }
}

fn sheet(n: usize) -> Frame {
    let look = WaterLook {
        spacing: 0.15,
        lip_speed: 0.32,
        particle_scale: 2.0,
        curtain_drop_diameter: 4e-3,
        max_stretch: 400.0,
        spray_radius: 0.15,
    };
    let mut f = Frame::default();
    let across = 47;
    for k in 0..n {
        let t = (k / across) as f64 * 0.47 * 3000.0 / n as f64;
        let x = -3.5 + 0.15 * (k % across) as f64;
        let v = [0.0, 0.32, -9.81 * t];
        let (r, ell, a) = look.stream(v);
        let p = [x, 0.32 * t, 20.0 - 0.5 * 9.81 * t * t];
        f.particles
            .push_streak(p, v, ParticleClass::Main, r, ell, a);
    }
    f
}

fn plume(cells: [usize; 3], h: f64) -> DensityGrid {
    DensityGrid::from_fn([-24.0, 0.0, 0.0], h, cells, |p| {
        let r2 = p[0] * p[0] + (p[1] - 10.0).powi(2) + (0.5 * p[2]).powi(2);
        1e-3 * (-r2 / 80.0).exp()
    })
}

fn bench(c: &mut Criterion) {
    let env = Environment::default();
    let settings = RenderSettings::default();
    // As `waterfall render` does: the background ray-cast once, every frame drawn over it.
    let small = Backdrop::new(&camera(640, 360), &env, &settings).unwrap();
    let large = Backdrop::new(&camera(1280, 720), &env, &settings).unwrap();
    let mut g = c.benchmark_group("water");
    for n in [1_000usize, 10_000, 100_000] {
        let frame = sheet(n);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &frame, |b, f| {
            b.iter(|| render_on(&small, f, &settings).unwrap())
        });
    }
    g.finish();
    let mut g = c.benchmark_group("mist");
    g.sample_size(10);
    for n in [20usize, 40, 80] {
        let h = 48.0 / n as f64;
        let frame = Frame {
            cloud: Some(plume([n, n, n], h)),
            ..Frame::default()
        };
        let samples = render_on(&small, &frame, &settings)
            .unwrap()
            .stats
            .march_samples;
        g.throughput(Throughput::Elements(samples.max(1)));
        g.bench_with_input(BenchmarkId::from_parameter(n), &frame, |b, f| {
            b.iter(|| render_on(&small, f, &settings).unwrap())
        });
    }
    g.finish();
    let frame = Frame {
        cloud: Some(plume([40, 30, 80], 1.2)),
        ..sheet(3000)
    };
    let stats = render_on(&large, &frame, &settings).unwrap().stats;
    eprintln!(
        "frame 1280x720: {} streaks, {} fragments, {} march samples, {} light samples",
        stats.streaks, stats.fragments, stats.march_samples, stats.light_samples
    );
    for (group, count) in [
        ("frame_per_streak", stats.streaks),
        ("frame_per_march_sample", stats.march_samples),
    ] {
        let mut g = c.benchmark_group(group);
        g.sample_size(10);
        g.throughput(Throughput::Elements(count.max(1)));
        g.bench_function("1280x720", |b| {
            b.iter(|| render_on(&large, &frame, &settings).unwrap())
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
