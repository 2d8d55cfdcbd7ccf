//! The software renderer: ray-cast environment and sky, depth-tested particle splats, and a
//! ray-marched spray-cloud volume with Beer–Lambert absorption.
//!
//! Per pixel, in order:
//! 1. the primary ray meets the nearest of the ground plane and the environment boxes, or the
//!    sky (a vertical gradient); the hit fills the depth buffer;
//! 2. every particle is splatted as a shaded sphere impostor of its world radius; a fragment
//!    replaces the pixel only if it is nearer (the depth test);
//! 3. the cloud is marched from the eye to the depth in the buffer with step `s` (a fraction of
//!    the cell size h): each step of length s at density ρ has optical depth `τ = k ρ s`
//!    (`k`, m²/kg, the mass extinction coefficient), lets through `T = exp(−τ)` of the light
//!    behind it (Beer–Lambert) and adds `T_acc (1 − T) c L` of the cloud colour `c`, lit by
//!    `L = a + (1 − a) T_sun` where `T_sun` is the transmittance from the sample to the sun
//!    through the cloud (precomputed per cell, a single-scattering approximation) and `a` the
//!    ambient share.

use rayon::prelude::*;

use super::RenderError;
use super::camera::{Camera, CameraFrame};
use super::scene::{DensityGrid, Environment, Frame, Material};
use super::vec3::{V3, add, dot, mix, norm, normalize, scale, sub};

/// How a frame is drawn (everything except the camera and the data).
#[derive(Debug, Clone, PartialEq)]
pub struct RenderSettings {
    /// Colour of the spray cloud, linear RGB (default the paper's green of Fig. 4).
    pub cloud_colour: [f32; 3],
    /// Mass extinction coefficient k of the cloud vapour, m²/kg (optical depth per metre is
    /// `k ρ_v`). `None`: chosen per frame so that ten cells of the densest vapour have optical
    /// depth 2 (a display normalisation; the real droplet-laden air is far more opaque).
    pub extinction: Option<f64>,
    /// Ray-march step as a fraction of the cloud cell size, in (0, 2].
    pub step_fraction: f64,
    /// Ambient share of the cloud lighting, in [0, 1].
    pub cloud_ambient: f32,
    /// Supersampling factor per axis, 1–4 (the image is rendered that much larger and averaged).
    pub supersample: u32,
    /// Distance over which the aerial haze takes 63 % of a surface's colour, m.
    pub haze_distance: f64,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            cloud_colour: CLOUD_GREEN,
            extinction: None,
            step_fraction: 0.5,
            cloud_ambient: 0.45,
            supersample: 1,
            haze_distance: 3000.0,
        }
    }
}

/// The paper's display green for the spray cloud (Fig. 4: "colored in green for easy recognition").
pub const CLOUD_GREEN: [f32; 3] = [0.30, 0.92, 0.38];
/// A white cloud, as seen in nature.
pub const CLOUD_WHITE: [f32; 3] = [0.96, 0.97, 0.98];

/// A rendered image in linear RGB with its per-pixel cloud opacity and depth.
#[derive(Debug, Clone)]
pub struct Image {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// Linear RGB per pixel, row-major from the top-left.
    pub rgb: Vec<[f32; 3]>,
    /// Cloud opacity `1 − T` per pixel, in [0, 1] (0: no cloud along the ray).
    pub cloud_alpha: Vec<f32>,
    /// Depth of the nearest opaque surface per pixel along the viewing direction, m
    /// (`f64::INFINITY` for sky).
    pub depth: Vec<f64>,
    /// Which opaque thing each pixel shows.
    pub hit: Vec<Hit>,
}

/// The opaque thing a pixel shows (before the cloud is composited over it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hit {
    /// Sky.
    Sky,
    /// The ground plane.
    Ground,
    /// An environment box (index into [`Environment::boxes`]).
    Box(usize),
    /// A particle (index into the frame's particles).
    Particle(usize),
}

impl Image {
    /// Pixel index of `(column, row)`.
    pub fn index(&self, x: usize, y: usize) -> usize {
        y * self.width + x
    }

    /// The image as 8-bit sRGB (gamma-encoded, clamped).
    pub fn to_rgb8(&self) -> image::RgbImage {
        let mut out = image::RgbImage::new(self.width as u32, self.height as u32);
        for (i, px) in out.pixels_mut().enumerate() {
            let c = self.rgb[i];
            *px = image::Rgb([encode(c[0]), encode(c[1]), encode(c[2])]);
        }
        out
    }

    /// Writes the image as a PNG.
    pub fn save_png(&self, path: &std::path::Path) -> Result<(), RenderError> {
        self.to_rgb8().save(path).map_err(|e| RenderError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    }

    /// Averages `s × s` blocks (supersampling resolve). `hit` takes the block's centre sample
    /// and `depth` the block's minimum.
    fn downsample(self, s: usize) -> Image {
        if s == 1 {
            return self;
        }
        let (w, h) = (self.width / s, self.height / s);
        let mut rgb = vec![[0.0f32; 3]; w * h];
        let mut alpha = vec![0.0f32; w * h];
        let mut depth = vec![f64::INFINITY; w * h];
        let mut hit = vec![Hit::Sky; w * h];
        let inv = 1.0 / (s * s) as f32;
        for y in 0..h {
            for x in 0..w {
                let o = y * w + x;
                for dy in 0..s {
                    for dx in 0..s {
                        let i = (y * s + dy) * self.width + x * s + dx;
                        for c in 0..3 {
                            rgb[o][c] += self.rgb[i][c] * inv;
                        }
                        alpha[o] += self.cloud_alpha[i] * inv;
                        depth[o] = depth[o].min(self.depth[i]);
                    }
                }
                hit[o] = self.hit[(y * s + s / 2) * self.width + x * s + s / 2];
            }
        }
        Image {
            width: w,
            height: h,
            rgb,
            cloud_alpha: alpha,
            depth,
            hit,
        }
    }
}

/// Linear → sRGB-ish gamma 2.2, 8 bits.
fn encode(v: f32) -> u8 {
    (v.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0 + 0.5) as u8
}

/// Renders one frame.
///
/// Errors: an invalid camera, particle set, cloud grid or settings (see each `validate`).
pub fn render(
    camera: &Camera,
    env: &Environment,
    frame: &Frame,
    settings: &RenderSettings,
) -> Result<Image, RenderError> {
    validate_settings(settings)?;
    frame.particles.validate()?;
    if let Some(c) = &frame.cloud {
        c.validate()?;
    }
    let s = settings.supersample as usize;
    let mut big = camera.clone();
    big.width *= settings.supersample;
    big.height *= settings.supersample;
    let cam = big.frame()?;
    let env = Environment {
        up: normalize(env.up),
        sun: normalize(env.sun),
        ..env.clone()
    };
    let mut img = background(&cam, &env, settings);
    splat_particles(&cam, &env, frame, &mut img);
    if let Some(grid) = &frame.cloud {
        march_cloud(&cam, &env, grid, settings, &mut img);
    }
    Ok(img.downsample(s))
}

fn validate_settings(s: &RenderSettings) -> Result<(), RenderError> {
    let bad = |field: &'static str, value: String, allowed: &str| {
        Err(RenderError::Invalid {
            field,
            value,
            allowed: allowed.into(),
        })
    };
    if !(s.step_fraction > 0.0 && s.step_fraction <= 2.0) {
        return bad(
            "render.step_fraction",
            s.step_fraction.to_string(),
            "(0, 2]",
        );
    }
    if let Some(k) = s.extinction
        && !(k.is_finite() && k >= 0.0)
    {
        return bad("render.extinction", k.to_string(), "finite and >= 0 m^2/kg");
    }
    if !(0.0..=1.0).contains(&s.cloud_ambient) {
        return bad(
            "render.cloud_ambient",
            s.cloud_ambient.to_string(),
            "[0, 1]",
        );
    }
    if !(1..=4).contains(&s.supersample) {
        return bad("render.supersample", s.supersample.to_string(), "1..=4");
    }
    if !(s.haze_distance.is_finite() && s.haze_distance > 0.0) {
        return bad("render.haze_distance", s.haze_distance.to_string(), "> 0 m");
    }
    Ok(())
}

/// Slab test: entry and exit distances of a ray with an axis-aligned box, if it is hit ahead.
fn ray_box(o: V3, d: V3, min: V3, max: V3) -> Option<(f64, f64, usize)> {
    let mut t0 = 0.0f64;
    let mut t1 = f64::INFINITY;
    let mut axis = usize::MAX;
    for a in 0..3 {
        if d[a].abs() < 1e-300 {
            if o[a] < min[a] || o[a] > max[a] {
                return None;
            }
            continue;
        }
        let inv = 1.0 / d[a];
        let (mut ta, mut tb) = ((min[a] - o[a]) * inv, (max[a] - o[a]) * inv);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        if ta > t0 {
            t0 = ta;
            axis = a;
        }
        t1 = t1.min(tb);
        if t0 > t1 {
            return None;
        }
    }
    Some((t0, t1, axis))
}

fn sky(env: &Environment, d: V3) -> [f32; 3] {
    let e = dot(d, env.up).clamp(-1.0, 1.0) as f32;
    if e >= 0.0 {
        mix(env.sky_horizon, env.sky_zenith, e.sqrt())
    } else {
        env.sky_horizon
    }
}

fn haze(env: &Environment, settings: &RenderSettings, c: [f32; 3], t: f64) -> [f32; 3] {
    let f = 1.0 - (-t / settings.haze_distance).exp();
    mix(c, env.sky_horizon, f as f32)
}

fn background(cam: &CameraFrame, env: &Environment, settings: &RenderSettings) -> Image {
    let (w, h) = (cam.width, cam.height);
    let mut rgb = vec![[0.0f32; 3]; w * h];
    let mut depth = vec![f64::INFINITY; w * h];
    let mut hit = vec![Hit::Sky; w * h];
    rgb.par_chunks_mut(w)
        .zip(depth.par_chunks_mut(w))
        .zip(hit.par_chunks_mut(w))
        .enumerate()
        .for_each(|(y, ((row, drow), hrow))| {
            for x in 0..w {
                let d = cam.ray(x as f64 + 0.5, y as f64 + 0.5);
                let mut best_t = f64::INFINITY;
                let mut best = Hit::Sky;
                let mut normal = env.up;
                if let Some(gh) = env.ground_height {
                    let denom = dot(d, env.up);
                    if denom.abs() > 1e-12 {
                        let t = (gh - dot(cam.eye, env.up)) / denom;
                        if t > 0.0 && t < best_t {
                            best_t = t;
                            best = Hit::Ground;
                        }
                    }
                }
                for (bi, b) in env.boxes.iter().enumerate() {
                    if let Some((t0, _, axis)) = ray_box(cam.eye, d, b.min, b.max)
                        && axis != usize::MAX
                        && t0 > 0.0
                        && t0 < best_t
                    {
                        best_t = t0;
                        best = Hit::Box(bi);
                        let mut n = [0.0; 3];
                        n[axis] = -d[axis].signum();
                        normal = n;
                    }
                }
                let p = add(cam.eye, scale(d, best_t.min(1e12)));
                let c = match best {
                    Hit::Sky => sky(env, d),
                    Hit::Ground => shade_surface(env, Material::Ground, env.up, d, p),
                    Hit::Box(bi) => shade_surface(env, env.boxes[bi].material, normal, d, p),
                    Hit::Particle(_) => unreachable!(),
                };
                row[x] = if best == Hit::Sky {
                    c
                } else {
                    haze(env, settings, c, best_t)
                };
                drow[x] = if best_t.is_finite() {
                    cam.depth_of(d, best_t)
                } else {
                    f64::INFINITY
                };
                hrow[x] = best;
            }
        });
    Image {
        width: w,
        height: h,
        rgb,
        cloud_alpha: vec![0.0; w * h],
        depth,
        hit,
    }
}

/// Smooth value noise in [0, 1] (trilinear blend of hashed lattice values), m⁻¹ frequency 1.
fn value_noise(p: V3) -> f32 {
    let hash = |i: i64, j: i64, k: i64| -> f32 {
        let mut h =
            (i.wrapping_mul(73856093) ^ j.wrapping_mul(19349663) ^ k.wrapping_mul(83492791)) as u64;
        h ^= h >> 13;
        h = h.wrapping_mul(0x5bd1e995);
        h ^= h >> 15;
        (h & 0xffff) as f32 / 65535.0
    };
    let f = [p[0].floor(), p[1].floor(), p[2].floor()];
    let t = [
        (p[0] - f[0]) as f32,
        (p[1] - f[1]) as f32,
        (p[2] - f[2]) as f32,
    ];
    let s = |x: f32| x * x * (3.0 - 2.0 * x);
    let (i, j, k) = (f[0] as i64, f[1] as i64, f[2] as i64);
    let mut acc = 0.0;
    for (dk, wk) in [(0, 1.0 - s(t[2])), (1, s(t[2]))] {
        for (dj, wj) in [(0, 1.0 - s(t[1])), (1, s(t[1]))] {
            for (di, wi) in [(0, 1.0 - s(t[0])), (1, s(t[0]))] {
                acc += wi * wj * wk * hash(i + di, j + dj, k + dk);
            }
        }
    }
    acc
}

fn shade_surface(env: &Environment, m: Material, n: V3, d: V3, p: V3) -> [f32; 3] {
    let mut base = m.colour();
    if m != Material::Water && p.iter().all(|c| c.is_finite()) {
        // Two octaves of value noise (scales of 8 m and 2 m) so rock and grass are not flat.
        let v = 0.65 * value_noise(scale(p, 0.125)) + 0.35 * value_noise(scale(p, 0.5));
        let f = 0.7 + 0.6 * v;
        base = [base[0] * f, base[1] * f, base[2] * f];
    }
    let lambert = dot(n, env.sun).max(0.0) as f32;
    let lit = 0.35 + 0.65 * lambert;
    let c = [base[0] * lit, base[1] * lit, base[2] * lit];
    if m == Material::Water {
        // Schlick's Fresnel term: grazing views reflect the sky.
        let cos = (-dot(d, n)).clamp(0.0, 1.0) as f32;
        let f = 0.02 + 0.3 * (1.0 - cos).powi(5);
        let reflected = sub(d, scale(n, 2.0 * dot(d, n)));
        mix(c, sky(env, reflected), f)
    } else {
        c
    }
}

fn splat_particles(cam: &CameraFrame, env: &Environment, frame: &Frame, img: &mut Image) {
    let p = &frame.particles;
    let (w, h) = (cam.width as isize, cam.height as isize);
    for i in 0..p.len() {
        let Some(pr) = cam.project(p.positions[i]) else {
            continue;
        };
        let r = p.radii[i];
        // Keep sub-pixel particles visible as one pixel.
        let rp = (r * cam.pixels_per_metre(pr.depth)).max(0.5);
        let (x0, x1) = ((pr.x - rp).floor() as isize, (pr.x + rp).ceil() as isize);
        let (y0, y1) = ((pr.y - rp).floor() as isize, (pr.y + rp).ceil() as isize);
        if x1 < 0 || y1 < 0 || x0 >= w || y0 >= h {
            continue;
        }
        let base = p.classes[i].colour();
        for y in y0.max(0)..y1.min(h) {
            for x in x0.max(0)..x1.min(w) {
                let u = (x as f64 + 0.5 - pr.x) / rp;
                let v = (y as f64 + 0.5 - pr.y) / rp;
                let q = u * u + v * v;
                if q > 1.0 {
                    continue;
                }
                let nz = (1.0 - q).sqrt();
                let depth = pr.depth - r * nz;
                let idx = y as usize * cam.width + x as usize;
                if depth >= img.depth[idx] {
                    continue;
                }
                // Sphere-impostor normal in world space (screen y grows downward).
                let n = add(
                    add(scale(cam.right, u), scale(cam.up, -v)),
                    scale(cam.forward, -nz),
                );
                let lambert = dot(n, env.sun).max(0.0) as f32;
                let lit = 0.45 + 0.55 * lambert;
                img.rgb[idx] = [base[0] * lit, base[1] * lit, base[2] * lit];
                img.depth[idx] = depth;
                img.hit[idx] = super::raster::Hit::Particle(i);
            }
        }
    }
}

/// The extinction coefficient actually used for `grid` (m²/kg), see
/// [`RenderSettings::extinction`].
pub fn effective_extinction(grid: &DensityGrid, settings: &RenderSettings) -> f64 {
    match settings.extinction {
        Some(k) => k,
        None => {
            let m = grid.max();
            if m > 0.0 {
                2.0 / (m * 10.0 * grid.cell_size)
            } else {
                0.0
            }
        }
    }
}

/// Transmittance towards the sun from every cell centre (single-scattering light).
fn sun_transmittance(grid: &DensityGrid, k: f64, sun: V3) -> Vec<f32> {
    let [nx, ny, nz] = grid.dims;
    let h = grid.cell_size;
    let upper = grid.upper();
    let mut out = vec![1.0f32; nx * ny * nz];
    out.par_chunks_mut(nx * ny)
        .enumerate()
        .for_each(|(kz, slab)| {
            for j in 0..ny {
                for i in 0..nx {
                    let c = [
                        grid.origin[0] + (i as f64 + 0.5) * h,
                        grid.origin[1] + (j as f64 + 0.5) * h,
                        grid.origin[2] + (kz as f64 + 0.5) * h,
                    ];
                    let Some((_, t1, _)) = ray_box(c, sun, grid.origin, upper) else {
                        continue;
                    };
                    let n = (t1 / h).ceil().max(1.0) as usize;
                    let ds = t1 / n as f64;
                    let mut tau = 0.0;
                    for s in 0..n {
                        tau += grid.sample(add(c, scale(sun, (s as f64 + 0.5) * ds))) * ds;
                    }
                    slab[i + nx * j] = (-(k * tau)).exp() as f32;
                }
            }
        });
    out
}

fn march_cloud(
    cam: &CameraFrame,
    env: &Environment,
    grid: &DensityGrid,
    settings: &RenderSettings,
    img: &mut Image,
) {
    let k = effective_extinction(grid, settings);
    if k == 0.0 || grid.max() == 0.0 {
        return;
    }
    let light = DensityGrid {
        values: sun_transmittance(grid, k, env.sun),
        ..grid.clone()
    };
    let w = cam.width;
    let upper = grid.upper();
    let ds_max = settings.step_fraction * grid.cell_size;
    let colour = settings.cloud_colour;
    let ambient = settings.cloud_ambient;
    img.rgb
        .par_chunks_mut(w)
        .zip(img.cloud_alpha.par_chunks_mut(w))
        .zip(img.depth.par_chunks(w))
        .enumerate()
        .for_each(|(y, ((row, arow), drow))| {
            for x in 0..w {
                let d = cam.ray(x as f64 + 0.5, y as f64 + 0.5);
                let Some((t0, t1, _)) = ray_box(cam.eye, d, grid.origin, upper) else {
                    continue;
                };
                let t_stop = if drow[x].is_finite() {
                    t1.min(cam.distance_at_depth(d, drow[x]))
                } else {
                    t1
                };
                if t_stop <= t0 {
                    continue;
                }
                let n = ((t_stop - t0) / ds_max).ceil().max(1.0) as usize;
                let ds = (t_stop - t0) / n as f64;
                let mut trans = 1.0f64;
                let mut acc = [0.0f32; 3];
                for s in 0..n {
                    let p = add(cam.eye, scale(d, t0 + (s as f64 + 0.5) * ds));
                    let rho = grid.sample(p);
                    if rho <= 0.0 {
                        continue;
                    }
                    let step_t = (-(k * rho * ds)).exp();
                    let l = ambient + (1.0 - ambient) * light.sample(p).clamp(0.0, 1.0) as f32;
                    let wgt = (trans * (1.0 - step_t)) as f32 * l;
                    for c in 0..3 {
                        acc[c] += wgt * colour[c];
                    }
                    trans *= step_t;
                    if trans < 1e-4 {
                        trans = 0.0;
                        break;
                    }
                }
                let t = trans as f32;
                for c in 0..3 {
                    row[x][c] = row[x][c] * t + acc[c];
                }
                arow[x] = 1.0 - t;
            }
        });
}

/// Transmittance `exp(−k ∫ρ ds)` along a segment from `a` to `b` (m) through `grid`, by the
/// same midpoint march the renderer uses with `n` steps: for verification of the Beer–Lambert
/// march against an analytic column.
pub fn march_transmittance(grid: &DensityGrid, k: f64, a: V3, b: V3, n: usize) -> f64 {
    let len = norm(sub(b, a));
    let d = normalize(sub(b, a));
    let ds = len / n as f64;
    let mut trans = 1.0;
    for s in 0..n {
        let p = add(a, scale(d, (s as f64 + 0.5) * ds));
        trans *= (-(k * grid.sample(p) * ds)).exp();
    }
    trans
}
