//! The mist: the cloud density grid ray-marched with absorption and single scattering of
//! sunlight plus an ambient sky term, the emission–absorption model with single scattering of
//! Max (1995), "Optical models for direct volume rendering", IEEE TVCG 1(2), Secs. 2–4.
//!
//! Along a view ray from the eye, with σ(s) = k ρ(s) the extinction per metre (k, m²/kg, the
//! mass extinction coefficient; ρ, kg/m³, the cloud density) and albedo 1 (water drops absorb
//! almost nothing in the visible), the radiance reaching the eye is
//!
//! `I = ∫₀ᴰ T(0, s) σ(s) c [a + (1 − a) P(θ) T_sun(s)] ds + T(0, D) I_behind`,
//! `T(s₀, s₁) = exp(−∫ σ ds)` (Beer–Lambert),
//!
//! with c the cloud colour (sunlight times albedo), a the ambient share, P the phase function
//! normalised to 1 for isotropic scattering (Henyey–Greenstein with asymmetry g, θ the angle
//! between the sunlight's and the view ray's propagation) and T_sun(s) the transmittance from
//! the sample to the sun through the cloud. The march takes n equal steps of length Δs over
//! the ray's part inside the cloud; on each, density and light are sampled at the midpoint and
//! the step's integral is done exactly for those constant values:
//! `I += T c L (1 − e^{−σΔs})`, `T ← T e^{−σΔs}`. For a smooth field the error is O(Δs²) (the
//! midpoint rule); the test asserts the observed order. T_sun is marched the same way towards
//! the sun from every cell centre once per frame and interpolated trilinearly.
//!
//! Only the box around the cells holding cloud (grown by one cell, beyond which the trilinear
//! sample is zero) is marched, and inside it the samples that fall in [`BLOCK`]³-cell blocks
//! with no cloud within a cell of them are stepped over unread ([`Field`]; empty-space
//! skipping): they are exactly zero, so the march is the full march bit for bit and clear air
//! costs almost nothing. The light march towards the sun skips the same way.

use rayon::prelude::*;

use super::background::ray_box;
use super::camera::CameraFrame;
use super::scene::DensityGrid;
use super::settings::RenderSettings;
use super::vec3::{V3, add, dot, norm, normalize, scale, sub};

/// The lighting of a cloud for one frame: the grid, its extinction, the light grid.
#[derive(Debug, Clone)]
pub struct CloudLight<'a> {
    grid: &'a DensityGrid,
    /// The density with the transmittance towards the sun at each cell centre, padded, with
    /// its occupancy blocks.
    field: Field,
    k: f64,
    sun: V3,
    /// Box holding every non-zero sample, m.
    lo: V3,
    hi: V3,
    /// Light-march samples taken.
    pub light_samples: u64,
}

/// Henyey–Greenstein phase function normalised to 1 for isotropic scattering:
/// `4π p(θ) = (1 − g²) / (1 + g² − 2 g cos θ)^{3/2}` (Henyey & Greenstein 1941, ApJ 93).
pub fn phase_hg(g: f64, cos_theta: f64) -> f64 {
    (1.0 - g * g) / (1.0 + g * g - 2.0 * g * cos_theta).powf(1.5)
}

/// Transmittance `exp(−k ∫ρ ds)` from `p` to where the ray towards `sun` leaves the grid, by
/// the midpoint march with steps of at most `ds_max` (m). Returns it and the samples taken.
pub fn sun_transmittance(grid: &DensityGrid, k: f64, sun: V3, p: V3, ds_max: f64) -> (f64, u64) {
    field_sun_transmittance(&Field::new(grid), k, sun, p, ds_max)
}

/// [`sun_transmittance`] through a [`Field`] (its density; empty blocks skipped). Returns the
/// transmittance and the samples read.
fn field_sun_transmittance(field: &Field, k: f64, sun: V3, p: V3, ds_max: f64) -> (f64, u64) {
    let Some((_, t1, _)) = ray_box(p, sun, field.origin, field.upper()) else {
        return (1.0, 0);
    };
    let n = (t1 / ds_max).ceil().max(1.0) as usize;
    let ds = t1 / n as f64;
    let mut tau = 0.0;
    let read = walk(field, p, sun, 0.0, ds, n, |u, _| {
        tau += field.sample_u(u).0 * ds;
        true
    });
    ((-(k * tau)).exp(), read)
}

impl<'a> CloudLight<'a> {
    /// Precomputes the light grid (transmittance to the sun `sun`, a unit vector, from every
    /// cell centre, marched with the settings' step) and the box holding cloud.
    pub fn new(grid: &'a DensityGrid, k: f64, sun: V3, settings: &RenderSettings) -> Self {
        let [nx, ny, nz] = grid.dims;
        let h = grid.cell_size;
        let ds = settings.step_fraction * h;
        let mut field = Field::new(grid);
        let mut values = vec![1.0f32; nx * ny * nz];
        let light_samples: u64 = values
            .par_chunks_mut(nx * ny)
            .enumerate()
            .map(|(kz, slab)| {
                let mut n = 0;
                for j in 0..ny {
                    for i in 0..nx {
                        let c = [
                            grid.origin[0] + (i as f64 + 0.5) * h,
                            grid.origin[1] + (j as f64 + 0.5) * h,
                            grid.origin[2] + (kz as f64 + 0.5) * h,
                        ];
                        // Cells with no cloud and none beside them are never sampled with
                        // weight; skip their march.
                        if grid.sample(c) == 0.0 && !near_cloud(grid, i, j, kz) {
                            continue;
                        }
                        let (t, m) = field_sun_transmittance(&field, k, sun, c, ds);
                        slab[i + nx * j] = t as f32;
                        n += m;
                    }
                }
                n
            })
            .sum();
        field.set_sun(&values);
        // The box of the non-zero cells, grown by one cell.
        let (mut lo, mut hi) = ([usize::MAX; 3], [0usize; 3]);
        for kz in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    if grid.values[i + nx * (j + ny * kz)] > 0.0 {
                        for (a, v) in [i, j, kz].into_iter().enumerate() {
                            lo[a] = lo[a].min(v);
                            hi[a] = hi[a].max(v);
                        }
                    }
                }
            }
        }
        let (blo, bhi) = if lo[0] == usize::MAX {
            (grid.origin, grid.origin)
        } else {
            let f = |a: usize, c: f64| grid.origin[a] + c * h;
            (
                [0, 1, 2].map(|a| f(a, lo[a] as f64 - 0.5).max(grid.origin[a])),
                [0, 1, 2].map(|a| f(a, hi[a] as f64 + 1.5).min(grid.upper()[a])),
            )
        };
        CloudLight {
            grid,
            field,
            k,
            sun,
            lo: blo,
            hi: bhi,
            light_samples,
        }
    }

    /// Whether the grid holds any cloud.
    pub fn is_empty(&self) -> bool {
        self.lo == self.hi || self.k == 0.0
    }

    /// Marches the view ray `eye + t d` (d unit) over `t ∈ [t_a, t_b]` (m) clipped to the
    /// cloud's box: returns the in-scattered radiance (linear RGB), the transmittance and the
    /// samples taken.
    pub fn march(
        &self,
        eye: V3,
        d: V3,
        t_a: f64,
        t_b: f64,
        settings: &RenderSettings,
    ) -> ([f32; 3], f64, u64) {
        let Some((t0, t1, _)) = ray_box(eye, d, self.lo, self.hi) else {
            return ([0.0; 3], 1.0, 0);
        };
        let (t0, t1) = (t0.max(t_a), t1.min(t_b));
        if t1 <= t0 {
            return ([0.0; 3], 1.0, 0);
        }
        let ds_max = settings.step_fraction * self.grid.cell_size;
        let n = ((t1 - t0) / ds_max).ceil().max(1.0) as usize;
        let phase = phase_hg(settings.phase_g, dot(self.sun, d)) as f32;
        let a = settings.cloud_ambient;
        march_steps(
            &self.field,
            self.k,
            eye,
            d,
            t0,
            t1,
            n,
            settings.cloud_colour,
            |_, sun_t| a + (1.0 - a) * phase * sun_t.clamp(0.0, 1.0) as f32,
        )
    }
}

fn near_cloud(grid: &DensityGrid, i: usize, j: usize, k: usize) -> bool {
    let [nx, ny, nz] = grid.dims;
    for dk in -1isize..=1 {
        for dj in -1isize..=1 {
            for di in -1isize..=1 {
                let (a, b, c) = (i as isize + di, j as isize + dj, k as isize + dk);
                if a < 0
                    || b < 0
                    || c < 0
                    || a >= nx as isize
                    || b >= ny as isize
                    || c >= nz as isize
                {
                    continue;
                }
                if grid.values[a as usize + nx * (b as usize + ny * c as usize)] > 0.0 {
                    return true;
                }
            }
        }
    }
    false
}

/// The march of [`CloudLight::march`] over `t ∈ [t0, t1]` in `n` equal steps with the light
/// `light(p, T_sun)` (the bracket `a + (1 − a) P T_sun` of the module docs, `T_sun` the field's
/// interpolated sun transmittance at `p`): radiance, transmittance and the samples read.
#[allow(clippy::too_many_arguments)]
fn march_steps(
    field: &Field,
    k: f64,
    eye: V3,
    d: V3,
    t0: f64,
    t1: f64,
    n: usize,
    colour: [f32; 3],
    light: impl Fn(V3, f64) -> f32,
) -> ([f32; 3], f64, u64) {
    let ds = (t1 - t0) / n as f64;
    let mut trans = 1.0f64;
    let mut acc = [0.0f64; 3];
    let read = walk(field, eye, d, t0, ds, n, |u, t| {
        let (rho, sun_t) = field.sample_u(u);
        if rho <= 0.0 {
            return true;
        }
        let p = add(eye, scale(d, t));
        let step_t = (-(k * rho * ds)).exp();
        let wgt = trans * (1.0 - step_t) * light(p, sun_t) as f64;
        for c in 0..3 {
            acc[c] += wgt * colour[c] as f64;
        }
        trans *= step_t;
        if trans < 1e-6 {
            trans = 0.0;
            return false;
        }
        true
    });
    (acc.map(|v| v as f32), trans, read)
}

/// Cells per edge of an occupancy block.
pub const BLOCK: usize = 4;

/// The grid as the march reads it: density and sun transmittance interleaved per cell, padded
/// by one zero cell on every side (so a trilinear sample needs no per-corner bounds test), and
/// a coarse occupancy grid of [`BLOCK`]³-cell blocks, a block marked when any cell within one
/// cell of it holds cloud. A sample anywhere in an unmarked block interpolates eight zero
/// cells and is exactly zero, so the march steps over the block's samples without reading
/// them (empty-space skipping): the result is bit-for-bit the full march's.
#[derive(Debug, Clone)]
pub struct Field {
    origin: V3,
    h: f64,
    inv_h: f64,
    dims: [usize; 3],
    /// `[ρ, T_sun]` per padded cell, x fastest; the padded grid is `dims + 2`.
    cells: Vec<[f32; 2]>,
    blocks: [usize; 3],
    occupied: Vec<bool>,
}

impl Field {
    /// The field of `grid` with the sun transmittance 1 everywhere.
    pub fn new(grid: &DensityGrid) -> Field {
        let [nx, ny, nz] = grid.dims;
        let (px, py) = (nx + 2, ny + 2);
        let mut cells = vec![[0.0f32; 2]; px * py * (nz + 2)];
        for k in 0..nz {
            for j in 0..ny {
                let src = nx * (j + ny * k);
                let dst = 1 + px * (j + 1 + py * (k + 1));
                for i in 0..nx {
                    cells[dst + i] = [grid.values[src + i], 1.0];
                }
            }
        }
        let blocks = grid.dims.map(|n| n.div_ceil(BLOCK));
        let mut occupied = vec![false; blocks[0] * blocks[1] * blocks[2]];
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    if grid.values[i + nx * (j + ny * k)] > 0.0 {
                        // Every block whose samples can reach this cell: cells one either side.
                        let range = |c: usize, nb: usize| {
                            (c.saturating_sub(1) / BLOCK)..=((c + 1) / BLOCK).min(nb - 1)
                        };
                        for bk in range(k, blocks[2]) {
                            for bj in range(j, blocks[1]) {
                                for bi in range(i, blocks[0]) {
                                    occupied[bi + blocks[0] * (bj + blocks[1] * bk)] = true;
                                }
                            }
                        }
                    }
                }
            }
        }
        Field {
            origin: grid.origin,
            h: grid.cell_size,
            inv_h: 1.0 / grid.cell_size,
            dims: grid.dims,
            cells,
            blocks,
            occupied,
        }
    }

    /// Trilinear density and sun transmittance at `p` (m), zero outside the grid: the
    /// interpolation of [`DensityGrid::sample`].
    #[inline]
    pub fn sample(&self, p: V3) -> (f64, f64) {
        self.sample_u(self.to_u(p))
    }

    /// The grid coordinate `u = (p − origin)/h − ½` of `p` (m): cell `i`'s centre at `u = i`.
    #[inline]
    fn to_u(&self, p: V3) -> V3 {
        [0, 1, 2].map(|a| (p[a] - self.origin[a]) * self.inv_h - 0.5)
    }

    /// [`Field::sample`] at grid coordinate `u` (see [`Field::to_u`]).
    #[inline]
    fn sample_u(&self, uu: V3) -> (f64, f64) {
        let mut idx = [0usize; 3];
        let mut frac = [0.0f64; 3];
        for a in 0..3 {
            let u = uu[a];
            // Cells ⌊u⌋ and ⌊u⌋ + 1 along this axis; both outside the grid unless
            // −1 ≤ u < n. (The truncation is the floor here, without a libm call.)
            if !(u >= -1.0 && u < self.dims[a] as f64) {
                return (0.0, 0.0);
            }
            let i = (u + 1.0) as usize;
            idx[a] = i;
            frac[a] = u - (i as f64 - 1.0);
        }
        let (px, py) = (self.dims[0] + 2, self.dims[1] + 2);
        let base = idx[0] + px * (idx[1] + py * idx[2]);
        let c = &self.cells;
        let [fx, fy, fz] = frac;
        let (gx, gy, gz) = (1.0 - fx, 1.0 - fy, 1.0 - fz);
        let mut out = [0.0f64; 2];
        for (q, o) in out.iter_mut().enumerate() {
            let g = |off: usize| c[base + off][q] as f64;
            let c00 = g(0) * gx + g(1) * fx;
            let c10 = g(px) * gx + g(px + 1) * fx;
            let c01 = g(px * py) * gx + g(px * py + 1) * fx;
            let c11 = g(px * py + px) * gx + g(px * py + px + 1) * fx;
            let c0 = c00 * gy + c10 * fy;
            let c1 = c01 * gy + c11 * fy;
            *o = c0 * gz + c1 * fz;
        }
        (out[0], out[1])
    }

    /// The block holding grid coordinate `u`: whether it may hold cloud, and the distance
    /// (in the ray parameter, m) to where the ray of direction `du` (grid units per metre)
    /// leaves it. `None` when `u` is outside the grid.
    #[inline]
    fn block(&self, u: V3, du: V3) -> Option<(bool, f64)> {
        let edge = BLOCK as f64;
        let mut b = [0usize; 3];
        let mut exit = f64::INFINITY;
        for a in 0..3 {
            let v = (u[a] + 0.5) / edge;
            if !(v >= 0.0 && v < self.blocks[a] as f64) {
                return None;
            }
            b[a] = v as usize;
            let lo = b[a] as f64 * edge - 0.5;
            let t = if du[a] > 0.0 {
                (lo + edge - u[a]) / du[a]
            } else if du[a] < 0.0 {
                (lo - u[a]) / du[a]
            } else {
                f64::INFINITY
            };
            exit = exit.min(t);
        }
        let occupied = self.occupied[b[0] + self.blocks[0] * (b[1] + self.blocks[1] * b[2])];
        Some((occupied, exit.max(0.0)))
    }

    /// Sets the sun transmittance of every cell from `values` (the grid's layout).
    fn set_sun(&mut self, values: &[f32]) {
        let [nx, ny, nz] = self.dims;
        let (px, py) = (nx + 2, ny + 2);
        for k in 0..nz {
            for j in 0..ny {
                let src = nx * (j + ny * k);
                let dst = 1 + px * (j + 1 + py * (k + 1));
                for i in 0..nx {
                    self.cells[dst + i][1] = values[src + i];
                }
            }
        }
    }

    /// Upper corner of the grid, m.
    fn upper(&self) -> V3 {
        [0, 1, 2].map(|a| self.origin[a] + self.dims[a] as f64 * self.h)
    }
}

/// The samples `t0 + (s + ½) Δs`, `s = 0..n`, of a march along `eye + t d`, calling
/// `visit(u, t)` (`u` the sample's grid coordinate, [`Field::to_u`]) for each one that may hold
/// cloud and stepping over the others: those in unoccupied blocks of `field`. `visit` returns
/// false to stop. Returns the samples visited.
#[inline]
fn walk(
    field: &Field,
    eye: V3,
    d: V3,
    t0: f64,
    ds: f64,
    n: usize,
    mut visit: impl FnMut(V3, f64) -> bool,
) -> u64 {
    let mut s = 0usize;
    let mut visited = 0u64;
    // Samples before `t_known` lie in a block already found to hold cloud.
    let mut t_known = f64::NEG_INFINITY;
    let u0 = field.to_u(eye);
    let du = scale(d, field.inv_h);
    while s < n {
        let t = t0 + (s as f64 + 0.5) * ds;
        let u = add(u0, scale(du, t));
        if t >= t_known {
            match field.block(u, du) {
                Some((false, run)) => {
                    // Every sample before the block's exit is zero: go to the first after it.
                    let next = ((t + run - t0) / ds - 0.5).ceil();
                    s = if next > s as f64 {
                        (next as usize).min(n)
                    } else {
                        s + 1
                    };
                    continue;
                }
                Some((true, run)) => t_known = t + run,
                None => {}
            }
        }
        visited += 1;
        if !visit(u, t) {
            break;
        }
        s += 1;
    }
    visited
}

/// Single-scattering radiance (one colour channel, c = 1) and transmittance along the
/// segment from `a` to `b` (m) in `n` steps, with the light march towards `sun` done on the
/// fly with the same step length: the model of the module docs with nothing precomputed, for
/// the convergence test.
pub fn scatter_march(
    grid: &DensityGrid,
    k: f64,
    sun: V3,
    ambient: f32,
    g: f64,
    a: V3,
    b: V3,
    n: usize,
) -> (f64, f64) {
    let len = norm(sub(b, a));
    let d = normalize(sub(b, a));
    let ds = len / n as f64;
    let sun = normalize(sun);
    let phase = phase_hg(g, dot(sun, d)) as f32;
    let field = Field::new(grid);
    let (rad, t, _) = march_steps(&field, k, a, d, 0.0, len, n, [1.0; 3], |p, _| {
        let (ts, _) = field_sun_transmittance(&field, k, sun, p, ds);
        ambient + (1.0 - ambient) * phase * ts as f32
    });
    (rad[0] as f64, t)
}

/// Transmittance `exp(−k ∫ρ ds)` along a segment from `a` to `b` (m) through `grid`, by the
/// same midpoint march with `n` steps: for verification against an analytic column.
pub fn march_transmittance(grid: &DensityGrid, k: f64, a: V3, b: V3, n: usize) -> f64 {
    let len = norm(sub(b, a));
    let d = normalize(sub(b, a));
    march_steps(&Field::new(grid), k, a, d, 0.0, len, n, [0.0; 3], |_, _| {
        0.0
    })
    .1
}

/// One step of a recorded march ([`CloudLight::record`]) that held cloud.
#[derive(Debug, Clone, Copy)]
pub struct Step {
    /// Start and end of the step along the ray, m.
    pub t: [f64; 2],
    /// Extinction σ = kρ of the step, 1/m.
    pub sigma: f64,
    /// The step's scattered light per unit opacity (colour times the light bracket).
    pub light: [f64; 3],
    /// Radiance and transmittance accumulated before the step.
    pub before: ([f64; 3], f64),
}

/// A march along one ray recorded step by step, so that the radiance and transmittance from
/// the eye to any distance along it can be read off ([`Record::at`]).
#[derive(Debug, Clone, Default)]
pub struct Record {
    /// The steps that held cloud, in order.
    pub steps: Vec<Step>,
    /// Radiance and transmittance after the last step.
    pub end: ([f64; 3], f64),
}

impl Record {
    /// Radiance (linear RGB) and transmittance from the eye to distance `t` (m) along the
    /// ray: the recorded steps before `t`, and the step holding `t` integrated exactly up to
    /// `t` with its (constant) density and light.
    pub fn at(&self, t: f64) -> ([f64; 3], f64) {
        match (self.steps.first(), self.steps.last()) {
            (None, _) => return ([0.0; 3], 1.0),
            (Some(first), _) if t <= first.t[0] => return ([0.0; 3], 1.0),
            (_, Some(last)) if t >= last.t[1] => return self.end,
            _ => {}
        }
        let j = self.steps.partition_point(|s| s.t[0] < t);
        if j == 0 {
            return ([0.0; 3], 1.0);
        }
        let s = &self.steps[j - 1];
        let x = t.min(s.t[1]) - s.t[0];
        let (i0, t0) = s.before;
        if t0 == 0.0 {
            return (i0, 0.0);
        }
        let st = (-(s.sigma * x)).exp();
        let w = t0 * (1.0 - st);
        (
            [0, 1, 2].map(|c| i0[c] + w * s.light[c]),
            if t >= s.t[1] && j == self.steps.len() {
                self.end.1
            } else {
                t0 * st
            },
        )
    }
}

impl CloudLight<'_> {
    /// The edge of the blocks of samples that share one view-ray march (`band`), in samples
    /// of the image `cam` renders (supersampled by `s`): `s` times the whole output pixels
    /// that fit 2.5 times into the smallest cell on screen (the cell at the box's farthest
    /// corner), 1 to 4 pixels; `s` (one march per output pixel) when the box reaches behind
    /// the camera.
    pub fn block_edge(&self, cam: &CameraFrame, s: usize) -> usize {
        let mut far = 0.0f64;
        for c in 0..8 {
            let p = [0, 1, 2].map(|a| {
                if c >> a & 1 == 0 {
                    self.lo[a]
                } else {
                    self.hi[a]
                }
            });
            let z = dot(sub(p, cam.eye), cam.forward);
            if z <= super::camera::NEAR {
                return s;
            }
            far = far.max(z);
        }
        let cell_px = self.grid.cell_size * cam.pixels_per_metre(far) / s as f64;
        s * ((cell_px / 2.5).floor() as usize).clamp(1, 4)
    }

    /// Marches the view ray `eye + t d` (d unit) from where it enters the cloud's box to
    /// distance `t_end` (m), recording each step that holds cloud, into `rec` (cleared
    /// first); returns the samples read. The steps are those of [`CloudLight::march`] over the
    /// same interval.
    pub fn record(
        &self,
        eye: V3,
        d: V3,
        t_end: f64,
        settings: &RenderSettings,
        rec: &mut Record,
    ) -> u64 {
        rec.steps.clear();
        rec.end = ([0.0; 3], 1.0);
        let Some((t0, t1, _)) = ray_box(eye, d, self.lo, self.hi) else {
            return 0;
        };
        let t1 = t1.min(t_end);
        if t1 <= t0 {
            return 0;
        }
        let ds_max = settings.step_fraction * self.grid.cell_size;
        let n = ((t1 - t0) / ds_max).ceil().max(1.0) as usize;
        let ds = (t1 - t0) / n as f64;
        let phase = phase_hg(settings.phase_g, dot(self.sun, d)) as f32;
        let a = settings.cloud_ambient;
        let colour = settings.cloud_colour;
        let (k, field) = (self.k, &self.field);
        let mut trans = 1.0f64;
        let mut acc = [0.0f64; 3];
        let steps = &mut rec.steps;
        let read = walk(field, eye, d, t0, ds, n, |u, tm| {
            let (rho, sun_t) = field.sample_u(u);
            if rho <= 0.0 {
                return true;
            }
            let step_t = (-(k * rho * ds)).exp();
            let l = (a + (1.0 - a) * phase * sun_t.clamp(0.0, 1.0) as f32) as f64;
            let light = colour.map(|c| l * c as f64);
            steps.push(Step {
                t: [tm - 0.5 * ds, tm + 0.5 * ds],
                sigma: k * rho,
                light,
                before: (acc, trans),
            });
            let wgt = trans * (1.0 - step_t);
            for c in 0..3 {
                acc[c] += wgt * light[c];
            }
            trans *= step_t;
            if trans < 1e-6 {
                trans = 0.0;
                return false;
            }
            true
        });
        rec.end = (acc, trans);
        read
    }
}

/// Draws the cloud over the composited water and background of one band of pixel rows; see
/// [`super::raster::render`] for the compositing.
///
/// The rows come in bands of `b` (a block edge in samples of the supersampled image, see
/// [`CloudLight::block_edge`]): the view ray through the centre of each `b × b` block is
/// marched once, recorded, and every sample of the block reads its front (eye to water) and
/// back (water to background) parts off that record at its own depths, so the edges of the
/// water and the rock stay sharp. The cloud varies over a cell, a block spans a fraction of
/// a cell on screen, so this costs one march per block instead of `b²` and changes the
/// picture by the cloud's change across a block (measured in `docs/rendering.md`).
///
/// `by` is the band's number (its rows are `by b ..`, fewer than `b` only at the bottom of
/// the image); `rec` is scratch. Returns the samples read.
pub(crate) fn band(
    cam: &CameraFrame,
    light: &CloudLight<'_>,
    settings: &RenderSettings,
    b: usize,
    by: usize,
    r: RowBuffers<'_>,
    rec: &mut Record,
) -> u64 {
    let w = cam.width;
    let mut n = 0u64;
    let rows = r.rgb.len() / w;
    for bx in 0..w.div_ceil(b) {
        let (x0, x1) = (bx * b, ((bx + 1) * b).min(w));
        let cx = 0.5 * (x0 + x1) as f64;
        let cy = (by * b) as f64 + 0.5 * rows as f64;
        let d = cam.ray(cx, cy);
        let fwd = dot(d, cam.forward);
        // The farthest background any sample of the block shows.
        let mut far = 0.0f64;
        for y in 0..rows {
            for x in x0..x1 {
                let z = r.depth[y * w + x];
                far = far.max(if z.is_finite() {
                    z / fwd
                } else {
                    f64::INFINITY
                });
            }
        }
        n += light.record(cam.eye, d, far, settings, rec);
        for y in 0..rows {
            for x in x0..x1 {
                let i = y * w + x;
                let t_bg = if r.depth[i].is_finite() {
                    r.depth[i] / fwd
                } else {
                    f64::INFINITY
                };
                let wa = r.water_alpha[i];
                let t_w = if wa > 0.0 && r.water_weight[i] > 0.0 {
                    (r.water_depth[i] / fwd).min(t_bg)
                } else {
                    t_bg
                };
                let (front, tf) = rec.at(t_w);
                let (back, tb) = if wa > 0.0 && tf > 0.0 {
                    let (all, ta) = rec.at(t_bg);
                    ([0, 1, 2].map(|c| (all[c] - front[c]) / tf), ta / tf)
                } else {
                    ([0.0; 3], 1.0)
                };
                for c in 0..3 {
                    let bg = r.bg[i][c];
                    let water = r.water_colour[i][c];
                    let behind = back[c] as f32 + tb as f32 * bg;
                    r.rgb[i][c] = front[c] as f32 + tf as f32 * (wa * water + (1.0 - wa) * behind);
                }
                // The cloud's share of what the pixel shows: 1 − (what gets through).
                r.cloud_alpha[i] = (1.0 - tf * (wa as f64 + (1.0 - wa as f64) * tb)) as f32;
            }
        }
    }
    n
}

/// The buffers of a band of rows [`band`] reads and writes.
pub(crate) struct RowBuffers<'b> {
    /// Output colour (written).
    pub rgb: &'b mut [[f32; 3]],
    /// Output cloud opacity (written).
    pub cloud_alpha: &'b mut [f32],
    /// Background colour.
    pub bg: &'b [[f32; 3]],
    /// Background depth, m.
    pub depth: &'b [f64],
    /// Water opacity.
    pub water_alpha: &'b [f32],
    /// Water colour (already divided by the weight).
    pub water_colour: &'b [[f32; 3]],
    /// Water weight (0: no water).
    pub water_weight: &'b [f32],
    /// Water depth (already divided by the weight), m.
    pub water_depth: &'b [f64],
}
