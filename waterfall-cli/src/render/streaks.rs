//! The water layer: every stream particle and spray parcel drawn as a velocity-aligned,
//! motion-blurred streak, composited order-independently.
//!
//! A parcel at an instant is a capsule of half-width r (m) and own length ℓ (m) along its
//! velocity v (ℓ = 0: a disc), of uniform opacity α₀. While the shutter is open for a time T
//! (s) it sweeps the distance D = |v| T along v. A camera averages what it sees over the
//! exposure, so the streak's opacity at a point is α₀ times the fraction of the exposure the
//! parcel covers that point (the time-averaged coverage of motion blur; Potmesil & Chakravarty
//! 1983, "Modeling motion blur in computer-generated images", SIGGRAPH 83). In the streak's
//! screen frame (s along the motion from the start of the sweep, d across, c = √(r² − d²)) the
//! parcel's start runs over [0, D], and the point is covered while that start lies in
//! [s − ℓ − c, s + c]:
//!
//! `α(s, d) = α₀ |[s − ℓ − c, s + c] ∩ [0, D]| / D`   (D → 0: α₀ for s in [−c, ℓ + c]).
//!
//! Its integral over the image, `α₀ (2 r ℓ + π r²)`, is the stationary parcel's whatever D:
//! blur spreads opacity, it does not make or lose any. Overlapping streaks combine as
//! independent absorbers, `T = Π (1 − α_i)`; their colour is the opacity-weighted mean of
//! theirs and their depth the opacity-weighted mean depth (weighted blended order-independent
//! transparency, McGuire & Bavoil 2013, JCGT 2(2)), so the result does not depend on the order
//! of the particles or the threads.
//!
//! Streaks narrower than `min_streak_radius` pixels are widened to it with α₀ lowered in the
//! ratio of the areas (the integral stays).

use rayon::prelude::*;

use super::camera::CameraFrame;
use super::scene::{Environment, Particles};
use super::settings::RenderSettings;
use super::vec3::{dot, norm, scale, sub};

/// One streak in screen space (pixels of the supersampled image).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Streak {
    /// Start of the sweep (pixels).
    a: [f64; 2],
    /// Unit direction of the motion on screen.
    u: [f64; 2],
    /// Parcel's own length on screen, pixels.
    ell: f64,
    /// Sweep length on screen, pixels.
    sweep: f64,
    /// Half-width, pixels.
    r: f64,
    /// Opacity of the parcel's instantaneous shape.
    alpha: f32,
    /// Lit colour, linear RGB.
    colour: [f32; 3],
    /// Depth of the parcel's centre along the viewing direction, m.
    depth: f64,
    /// Bounding box: x0, x1, y0, y1 (pixels, inclusive-exclusive).
    bbox: [isize; 4],
}

/// The accumulated water layer of a band of rows.
#[derive(Debug, Clone, Default)]
pub(crate) struct WaterLayer {
    /// Opacity `1 − Π(1 − α_i)` per pixel.
    pub alpha: Vec<f32>,
    /// Opacity-weighted colour per pixel (divide by `weight`).
    pub colour: Vec<[f32; 3]>,
    /// Sum of the fragment opacities per pixel.
    pub weight: Vec<f32>,
    /// Opacity-weighted depth per pixel, m (divide by `weight`).
    pub depth: Vec<f64>,
}

/// Time fraction of the exposure that a parcel of own length `ell` sweeping `sweep` covers the
/// point at `s` along the motion, with chord half-length `c` across (pixels).
#[inline]
pub fn coverage(s: f64, c: f64, ell: f64, sweep: f64) -> f64 {
    if sweep <= 1e-9 {
        return if s >= -c && s <= ell + c { 1.0 } else { 0.0 };
    }
    let lo = (s - ell - c).max(0.0);
    let hi = (s + c).min(sweep);
    ((hi - lo) / sweep).clamp(0.0, 1.0)
}

fn project_streak(
    cam: &CameraFrame,
    env: &Environment,
    p: &Particles,
    i: usize,
    settings: &RenderSettings,
) -> Option<Streak> {
    let pos = p.positions[i];
    let c = cam.project(pos)?;
    let v = p.velocities[i];
    let speed = norm(v);
    let ell_w = p.lengths[i];
    let sweep_w = speed * cam.shutter;
    let total = ell_w + sweep_w;
    let ppm = cam.pixels_per_metre(c.depth);
    let (a, u, len) = if speed > 1e-12 && total > 0.0 {
        let dir = scale(v, 1.0 / speed);
        let ha = cam.project(sub(pos, scale(dir, 0.5 * total)));
        let hb = cam.project(sub(pos, scale(dir, -0.5 * total)));
        match (ha, hb) {
            (Some(ha), Some(hb)) => {
                let d = [hb.x - ha.x, hb.y - ha.y];
                let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
                if l > 1e-9 {
                    ([ha.x, ha.y], [d[0] / l, d[1] / l], l)
                } else {
                    ([c.x, c.y], [1.0, 0.0], 0.0)
                }
            }
            // A streak through the near plane: draw the parcel as seen at mid-exposure.
            _ => ([c.x, c.y], [1.0, 0.0], 0.0),
        }
    } else {
        ([c.x, c.y], [1.0, 0.0], 0.0)
    };
    let (ell, sweep) = if total > 0.0 {
        (len * ell_w / total, len * sweep_w / total)
    } else {
        (0.0, 0.0)
    };
    let r_true = p.radii[i] * ppm;
    let r = r_true.max(settings.min_streak_radius);
    let area = |r: f64| 2.0 * r * ell + std::f64::consts::PI * r * r;
    let alpha = (p.opacities[i] as f64 * area(r_true) / area(r)) as f32;
    if alpha <= 0.0 {
        return None;
    }
    let b = [a[0] + u[0] * len, a[1] + u[1] * len];
    let bbox = [
        (a[0].min(b[0]) - r).floor() as isize,
        (a[0].max(b[0]) + r).ceil() as isize,
        (a[1].min(b[1]) - r).floor() as isize,
        (a[1].max(b[1]) + r).ceil() as isize,
    ];
    let base = p.classes[i].colour();
    // Translucent white water: sky light plus a share of direct sun on the side facing it.
    let lit = 0.72 + 0.28 * dot(env.sun, scale(cam.forward, -1.0)).max(0.0) as f32;
    Some(Streak {
        a,
        u,
        ell,
        sweep,
        r,
        alpha,
        colour: [base[0] * lit, base[1] * lit, base[2] * lit],
        depth: c.depth,
        bbox,
    })
}

/// The streaks of every parcel whose box meets the `cam.width × cam.height` image, in parcel
/// order.
pub(crate) fn project_all(
    cam: &CameraFrame,
    env: &Environment,
    particles: &Particles,
    settings: &RenderSettings,
) -> Vec<Streak> {
    let (w, h) = (cam.width, cam.height);
    (0..particles.len())
        .into_par_iter()
        .filter_map(|i| project_streak(cam, env, particles, i, settings))
        .filter(|s| {
            s.bbox[1] > 0 && s.bbox[3] > 0 && s.bbox[0] < w as isize && s.bbox[2] < h as isize
        })
        .collect()
}

/// For each band of `band` rows of an image `h` rows high, the streaks (indices into
/// `streaks`, ascending) whose box meets it.
pub(crate) fn bin(streaks: &[Streak], h: usize, band: usize) -> Vec<Vec<u32>> {
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); h.div_ceil(band)];
    for (k, s) in streaks.iter().enumerate() {
        let b0 = (s.bbox[2].max(0) as usize) / band;
        let b1 = ((s.bbox[3] - 1).clamp(0, h as isize - 1) as usize) / band;
        for bin in &mut bins[b0..=b1] {
            bin.push(k as u32);
        }
    }
    bins
}

impl WaterLayer {
    /// Clears the layer to `n` pixels without water (keeping the allocations).
    pub(crate) fn reset(&mut self, n: usize) {
        for v in [&mut self.alpha, &mut self.weight] {
            v.clear();
            v.resize(n, 0.0);
        }
        self.colour.clear();
        self.colour.resize(n, [0.0; 3]);
        self.depth.clear();
        self.depth.resize(n, 0.0);
    }
}

/// Splats the streaks `bin` (indices into `streaks`) into the water layer of the rows
/// `y_lo .. y_lo + layer.alpha.len() / w` of an image `w` samples wide, depth-tested against
/// the opaque background `bg_depth` (of the whole image, m along the viewing direction), and
/// resolves its weighted sums (colour and depth divided by the weight). `trans` is scratch.
/// Returns the fragments written.
pub(crate) fn splat(
    streaks: &[Streak],
    bin: &[u32],
    w: usize,
    y_lo: usize,
    bg_depth: &[f64],
    layer: &mut WaterLayer,
    trans: &mut Vec<f64>,
) -> u64 {
    let WaterLayer {
        alpha,
        colour,
        weight,
        depth,
    } = layer;
    let rows = alpha.len() / w;
    trans.clear();
    trans.resize(alpha.len(), 1.0);
    let mut frags = 0u64;
    for &k in bin {
        let s = &streaks[k as usize];
        let y0 = s.bbox[2].max(y_lo as isize) as usize;
        let y1 = (s.bbox[3].min((y_lo + rows) as isize)).max(0) as usize;
        let x0 = s.bbox[0].max(0) as usize;
        let x1 = (s.bbox[1].min(w as isize)).max(0) as usize;
        let r2 = s.r * s.r;
        let len = s.ell + s.sweep;
        for y in y0..y1 {
            // The columns of the row where the streak can be: |across| < r and along in
            // [−r, ℓ + D + r], both linear in x; one pixel of margin each side, the exact tests
            // below decide.
            let qy = y as f64 + 0.5 - s.a[1];
            let (mut xa, mut xb) = (x0 as f64, x1 as f64);
            let mut clip = |lo: f64, hi: f64, slope: f64| {
                let (p, q) = (lo / slope, hi / slope);
                xa = xa.max(p.min(q) + s.a[0] - 1.5);
                xb = xb.min(p.max(q) + s.a[0] + 0.5);
            };
            if s.u[1].abs() > 1e-3 {
                // across = (x + ½ − a_x) u_y − q_y u_x
                clip(qy * s.u[0] - s.r, qy * s.u[0] + s.r, s.u[1]);
            }
            if s.u[0].abs() > 1e-3 {
                // along = (x + ½ − a_x) u_x + q_y u_y
                clip(-s.r - qy * s.u[1], len + s.r - qy * s.u[1], s.u[0]);
            }
            let xs = xa.floor().max(x0 as f64) as usize;
            let xe = xb.ceil().min(x1 as f64) as usize;
            for x in xs..xe {
                let q = [x as f64 + 0.5 - s.a[0], qy];
                let along = q[0] * s.u[0] + q[1] * s.u[1];
                let across = q[0] * s.u[1] - q[1] * s.u[0];
                let d2 = across * across;
                if d2 >= r2 {
                    continue;
                }
                let f = coverage(along, (r2 - d2).sqrt(), s.ell, s.sweep);
                if f <= 0.0 {
                    continue;
                }
                let idx = (y - y_lo) * w + x;
                if s.depth >= bg_depth[y * w + x] {
                    continue;
                }
                let a = s.alpha as f64 * f;
                trans[idx] *= 1.0 - a;
                let af = a as f32;
                for c in 0..3 {
                    colour[idx][c] += af * s.colour[c];
                }
                weight[idx] += af;
                depth[idx] += a * s.depth;
                frags += 1;
            }
        }
    }
    if frags > 0 {
        for (o, t) in alpha.iter_mut().zip(trans.iter()) {
            *o = (1.0 - t) as f32;
        }
        for ((c, d), &wt) in colour.iter_mut().zip(depth.iter_mut()).zip(weight.iter()) {
            if wt > 0.0 {
                *c = c.map(|v| v / wt);
                *d /= wt as f64;
            }
        }
    }
    frags
}
