//! The multigrid hierarchy behind [`MgPcg`](crate::MgPcg): cell-centred levels with
//! piecewise-constant transfers and rediscretised coarse operators (McAdams, Sifakis & Teran
//! 2010), generic over the storage precision so that the preconditioner can run in `f32`
//! inside the `f64` conjugate gradient (half the memory traffic, twice the SIMD width; CG in
//! `f64` keeps the accuracy of the solution).
//!
//! Red-black Gauss–Seidel runs in place: a colour pass reads only cells of the other colour,
//! so z-slabs of one parity can be relaxed in parallel while the other parity is read. The
//! relaxed values of a slab are computed into a scratch slab before they are written, and
//! the two z-wrap slabs of a periodic axis are read from copies taken before the pass: the
//! result is exactly that of the out-of-place sweep ([`relax_colour`](crate::stencil)) also
//! on odd periodic axes, so the V-cycle stays symmetric.

use rayon::prelude::*;

use crate::stencil::{COUPLED_MASK, DIRICHLET_SHIFT, INACTIVE, min_slabs, neighbours};

/// Storage precision of a level (`f32` or `f64`).
pub(crate) trait Real:
    Copy
    + Send
    + Sync
    + Default
    + PartialEq
    + std::fmt::Debug
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::AddAssign
    + 'static
{
    fn from_f64(v: f64) -> Self;
    fn to_f64(self) -> f64;
}

impl Real for f32 {
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
}

impl Real for f64 {
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
}

/// Levels with fewer cells than this run on the calling thread (no rayon dispatch).
const PARALLEL_CELLS: usize = 32768;

/// One level of the hierarchy.
#[derive(Debug, Clone)]
pub(crate) struct Level<T> {
    pub dims: [usize; 3],
    pub flags: Vec<u16>,
    /// Coupling scale relative to the finest level: `4^-l` (h doubles per level).
    pub scale: f64,
    /// Coarsened axes (for the restriction weight and the child pattern).
    pub coarsened: [bool; 3],
    periodic_z: bool,
    /// Row `(j, k)` is interior and its cells `1..nx-1` couple to all six neighbours.
    full_rows: Vec<bool>,
    pub x: Vec<T>,
    pub b: Vec<T>,
}

impl<T: Real> Level<T> {
    pub fn new(dims: [usize; 3], flags: Vec<u16>, scale: f64, periodic: [bool; 3]) -> Self {
        let n = dims[0] * dims[1] * dims[2];
        let [nx, ny, nz] = dims;
        let mut full_rows = vec![false; ny * nz];
        if nx >= 3 {
            for k in 1..nz.saturating_sub(1) {
                for j in 1..ny.saturating_sub(1) {
                    let r = nx * (j + ny * k);
                    full_rows[j + ny * k] =
                        flags[r + 1..r + nx - 1].iter().all(|&f| f == COUPLED_MASK);
                }
            }
        }
        Self {
            dims,
            flags,
            scale,
            coarsened: [false; 3],
            periodic_z: periodic[2],
            full_rows,
            x: vec![T::default(); n],
            b: vec![T::default(); n],
        }
    }

    fn cells(&self) -> usize {
        self.x.len()
    }

    /// One in-place red-black colour pass.
    pub fn relax(&mut self, shift: f64, coef: f64, colour: usize, omega: f64) {
        let [nx, ny, nz] = self.dims;
        let slab = nx * ny;
        let c = coef * self.scale;
        let inv: [T; 13] = std::array::from_fn(|n| {
            let d = shift + c * n as f64;
            T::from_f64(if d != 0.0 { 1.0 / d } else { 0.0 })
        });
        let ctx = RelaxCtx {
            dims: self.dims,
            flags: &self.flags,
            full_rows: &self.full_rows,
            b: &self.b,
            inv,
            coef: T::from_f64(c),
            colour,
            omega: (omega != 1.0).then(|| T::from_f64(omega)),
        };
        let wrap = self.periodic_z && nz > 1;
        let (top, bottom) = if wrap {
            (self.x[(nz - 1) * slab..].to_vec(), self.x[..slab].to_vec())
        } else {
            (Vec::new(), Vec::new())
        };
        let (top, bottom) = (top.as_slice(), bottom.as_slice());
        let x = &mut self.x;
        if x.len() < PARALLEL_CELLS {
            let mut tmp = vec![T::default(); slab];
            for k in 0..nz {
                let (left, rest) = x.split_at_mut(k * slab);
                let (cur, right) = rest.split_at_mut(slab);
                let below = if k > 0 {
                    Some(&left[(k - 1) * slab..])
                } else {
                    wrap.then_some(top)
                };
                let above = if k + 1 < nz {
                    Some(&right[..slab])
                } else {
                    wrap.then_some(bottom)
                };
                ctx.slab(k, cur, below, above, &mut tmp);
            }
            return;
        }
        let mut evens = Vec::with_capacity(nz / 2 + 1);
        let mut odds = Vec::with_capacity(nz / 2 + 1);
        for (k, s) in x.chunks_mut(slab).enumerate() {
            if k % 2 == 0 {
                evens.push((k, s));
            } else {
                odds.push((k, s));
            }
        }
        let min = min_slabs(slab);
        for parity in 0..2 {
            let (mine, other) = if parity == 0 {
                (&mut evens, &odds)
            } else {
                (&mut odds, &evens)
            };
            let shared: Vec<&[T]> = other.iter().map(|(_, s)| &**s).collect();
            mine.par_iter_mut().with_min_len(min).for_each_init(
                || vec![T::default(); slab],
                |tmp, (k, cur)| {
                    let k = *k;
                    let below = if k > 0 {
                        Some(shared[(k - 1) / 2])
                    } else {
                        wrap.then_some(top)
                    };
                    let above = if k + 1 < nz {
                        Some(shared[k.div_ceil(2)])
                    } else {
                        wrap.then_some(bottom)
                    };
                    ctx.slab(k, cur, below, above, tmp);
                },
            );
        }
    }
}

/// What a colour pass needs besides the slabs.
struct RelaxCtx<'a, T> {
    dims: [usize; 3],
    flags: &'a [u16],
    full_rows: &'a [bool],
    b: &'a [T],
    /// `1 / (s + c n)` for `n` faces on the diagonal (0 for an empty row).
    inv: [T; 13],
    coef: T,
    colour: usize,
    /// Over-relaxation factor (`None`: plain Gauss–Seidel, bit-identical to `relax_colour`).
    omega: Option<T>,
}

impl<T: Real> RelaxCtx<'_, T> {
    /// Relax the cells of `self.colour` in z-slab `k` (`cur`), reading the slabs below and
    /// above (`None` = no neighbour on that side).
    fn slab(
        &self,
        k: usize,
        cur: &mut [T],
        below: Option<&[T]>,
        above: Option<&[T]>,
        tmp: &mut [T],
    ) {
        let [nx, ny, _] = self.dims;
        let slab = nx * ny;
        let base = k * slab;
        let fl = &self.flags[base..base + slab];
        let b = &self.b[base..base + slab];
        let c = self.coef;
        for j in 0..ny {
            let row = j * nx;
            let start = (self.colour + j + k) & 1;
            if self.full_rows[j + ny * k] {
                let (d, u) = (
                    &below.expect("interior slab")[row..row + nx],
                    &above.expect("interior slab")[row..row + nx],
                );
                let (s, me, n) = (
                    &cur[row - nx..row],
                    &cur[row..row + nx],
                    &cur[row + nx..row + 2 * nx],
                );
                let br = &b[row..row + nx];
                let t = &mut tmp[row..row + nx];
                let inv6 = self.inv[6];
                for i in 1..nx - 1 {
                    t[i] = (br[i] + c * (me[i - 1] + me[i + 1] + s[i] + n[i] + d[i] + u[i])) * inv6;
                }
                for i in [0, nx - 1] {
                    if (i & 1) == start {
                        t[i] = self.cell(fl, b, cur, below, above, i, j);
                    }
                }
            } else {
                let mut i = start;
                while i < nx {
                    tmp[row + i] = self.cell(fl, b, cur, below, above, i, j);
                    i += 2;
                }
            }
        }
        for j in 0..ny {
            let row = j * nx;
            let mut i = (self.colour + j + k) & 1;
            match self.omega {
                None => {
                    while i < nx {
                        cur[row + i] = tmp[row + i];
                        i += 2;
                    }
                }
                Some(w) => {
                    while i < nx {
                        let v = cur[row + i];
                        cur[row + i] = v + w * (tmp[row + i] - v);
                        i += 2;
                    }
                }
            }
        }
    }

    /// The relaxed value of one cell of the slab (any flags).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn cell(
        &self,
        fl: &[u16],
        b: &[T],
        cur: &[T],
        below: Option<&[T]>,
        above: Option<&[T]>,
        i: usize,
        j: usize,
    ) -> T {
        let [nx, ny, _] = self.dims;
        let l = i + nx * j;
        let f = fl[l];
        if f & INACTIVE != 0 {
            return T::default();
        }
        let dc = (f & 0x0fff).count_ones() as usize;
        let inv = self.inv[dc];
        if inv == T::default() {
            return cur[l];
        }
        let mut s = T::default();
        if f & 1 != 0 {
            s += cur[if i > 0 { l - 1 } else { l + nx - 1 }];
        }
        if f & 2 != 0 {
            s += cur[if i + 1 < nx { l + 1 } else { l + 1 - nx }];
        }
        if f & 4 != 0 {
            s += cur[if j > 0 { l - nx } else { l + (ny - 1) * nx }];
        }
        if f & 8 != 0 {
            s += cur[if j + 1 < ny {
                l + nx
            } else {
                l - (ny - 1) * nx
            }];
        }
        if f & 16 != 0 {
            s += below.expect("coupled below")[l];
        }
        if f & 32 != 0 {
            s += above.expect("coupled above")[l];
        }
        (b[l] + self.coef * s) * inv
    }
}

/// Build the flags of the next coarser level, or `None` when `n` is small enough to be the
/// coarsest. Returns dims, flags and the coarsened axes.
#[allow(clippy::type_complexity)]
pub(crate) fn coarsen_flags(
    n: [usize; 3],
    fine: &[u16],
    periodic: [bool; 3],
) -> Option<([usize; 3], Vec<u16>, [bool; 3])> {
    let cells = n[0] * n[1] * n[2];
    if cells <= 512 || n.iter().all(|&m| m <= 4) {
        return None;
    }
    for a in 0..3 {
        if periodic[a] && n[a] > 1 && n[a] % 2 == 1 {
            return None;
        }
    }
    let coarsened = [0, 1, 2].map(|a| n[a] > 1);
    let c = [0, 1, 2].map(|a| if coarsened[a] { n[a].div_ceil(2) } else { 1 });
    let [cx, cy, cz] = c;
    let mut active = vec![false; cx * cy * cz];
    let mut dir_bits = vec![0u16; cx * cy * cz];
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let f = fine[i + n[0] * (j + n[1] * k)];
                if f & INACTIVE != 0 {
                    continue;
                }
                let ci = if coarsened[0] { i / 2 } else { i };
                let cj = if coarsened[1] { j / 2 } else { j };
                let ck = if coarsened[2] { k / 2 } else { k };
                let id = ci + cx * (cj + cy * ck);
                active[id] = true;
                dir_bits[id] |= (f >> DIRICHLET_SHIFT) & 0x3f;
            }
        }
    }
    let mut flags = vec![0u16; cx * cy * cz];
    for k in 0..cz {
        for j in 0..cy {
            for i in 0..cx {
                let id = i + cx * (j + cy * k);
                if !active[id] {
                    flags[id] = INACTIVE;
                    continue;
                }
                let cc = [i, j, k];
                let mut f = dir_bits[id] << DIRICHLET_SHIFT;
                for a in 0..3 {
                    for side in 0..2 {
                        let d = 2 * a + side;
                        let m = c[a];
                        let at_edge = if side == 0 {
                            cc[a] == 0
                        } else {
                            cc[a] + 1 == m
                        };
                        if (at_edge && !periodic[a]) || m == 1 {
                            continue;
                        }
                        let mut nb = cc;
                        nb[a] = if side == 0 {
                            (cc[a] + m - 1) % m
                        } else {
                            (cc[a] + 1) % m
                        };
                        if active[nb[0] + cx * (nb[1] + cy * nb[2])] {
                            f |= 1 << d;
                        }
                    }
                }
                flags[id] = f & (COUPLED_MASK | (0x3f << DIRICHLET_SHIFT));
            }
        }
    }
    Some((c, flags, coarsened))
}

/// `coarse.b = (1/children) Σ (fine.b − A fine.x)` over each coarse cell's children: the
/// fine residual is formed row by row and never stored.
pub(crate) fn residual_restrict<T: Real>(
    fine: &Level<T>,
    coarse: &mut Level<T>,
    shift: f64,
    coef: f64,
) {
    let cz = coarse.coarsened;
    let nchild = cz.iter().filter(|&&c| c).count();
    let w = T::from_f64(1.0 / (1usize << nchild) as f64);
    let fd = fine.dims;
    let [nx, ny, nz] = fd;
    let fslab = nx * ny;
    let cd = coarse.dims;
    let cslab = cd[0] * cd[1];
    let c = coef * fine.scale;
    let (ct, d6) = (T::from_f64(c), T::from_f64(shift + 6.0 * c));
    let (x, b, flags, full_rows) = (&fine.x, &fine.b, &fine.flags, &fine.full_rows);
    let cflags = &coarse.flags;
    let body = |kc: usize, out: &mut [T], r: &mut Vec<T>| {
        out.iter_mut().for_each(|v| *v = T::default());
        let ks = if cz[2] {
            (2 * kc)..(2 * kc + 2).min(nz)
        } else {
            kc..kc + 1
        };
        for k in ks {
            for j in 0..ny {
                let row = k * fslab + j * nx;
                if full_rows[j + ny * k] {
                    for i in 1..nx - 1 {
                        let id = row + i;
                        let s = x[id - 1]
                            + x[id + 1]
                            + x[id - nx]
                            + x[id + nx]
                            + x[id - fslab]
                            + x[id + fslab];
                        r[i] = b[id] - (d6 * x[id] - ct * s);
                    }
                    for i in [0, nx - 1] {
                        r[i] = general_residual(fd, flags, x, b, shift, c, i, j, k);
                    }
                } else {
                    for i in 0..nx {
                        r[i] = general_residual(fd, flags, x, b, shift, c, i, j, k);
                    }
                }
                let cj = if cz[1] { j / 2 } else { j };
                let o = &mut out[cj * cd[0]..(cj + 1) * cd[0]];
                if cz[0] {
                    for (ci, pair) in r[..nx].chunks(2).enumerate() {
                        o[ci] += pair.iter().fold(T::default(), |a, &v| a + v);
                    }
                } else {
                    for i in 0..nx {
                        o[i] += r[i];
                    }
                }
            }
        }
        let cf = &cflags[kc * cslab..(kc + 1) * cslab];
        for (v, f) in out.iter_mut().zip(cf) {
            *v = if f & INACTIVE != 0 {
                T::default()
            } else {
                *v * w
            };
        }
    };
    if fine.cells() < PARALLEL_CELLS {
        let mut r = vec![T::default(); nx];
        for (kc, out) in coarse.b.chunks_mut(cslab).enumerate() {
            body(kc, out, &mut r);
        }
    } else {
        coarse
            .b
            .par_chunks_mut(cslab)
            .enumerate()
            .for_each_init(|| vec![T::default(); nx], |r, (kc, out)| body(kc, out, r));
    }
}

/// `b − A x` at one cell, any flags.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn general_residual<T: Real>(
    dims: [usize; 3],
    flags: &[u16],
    x: &[T],
    b: &[T],
    shift: f64,
    coef: f64,
    i: usize,
    j: usize,
    k: usize,
) -> T {
    let idx = i + dims[0] * (j + dims[1] * k);
    let f = flags[idx];
    if f & INACTIVE != 0 {
        return T::default();
    }
    let nb = neighbours(dims, i, j, k, idx);
    let mut s = T::default();
    for (d, &q) in nb.iter().enumerate() {
        if f & (1 << d) != 0 {
            s += x[q];
        }
    }
    let diag = shift + coef * (f & 0x0fff).count_ones() as f64;
    b[idx] - (T::from_f64(diag) * x[idx] - T::from_f64(coef) * s)
}

/// `fine.x += P coarse.x` (piecewise-constant prolongation).
pub(crate) fn prolong_add<T: Real>(coarse: &Level<T>, fine: &mut Level<T>) {
    let cz = coarse.coarsened;
    let cd = coarse.dims;
    let xc = &coarse.x;
    let flags = &fine.flags;
    let dims = fine.dims;
    let slab = dims[0] * dims[1];
    let body = |k: usize, xs: &mut [T]| {
        let ck = if cz[2] { k / 2 } else { k };
        for j in 0..dims[1] {
            let cj = if cz[1] { j / 2 } else { j };
            let crow = &xc[cd[0] * (cj + cd[1] * ck)..];
            let row = &mut xs[dims[0] * j..dims[0] * (j + 1)];
            let frow = &flags[k * slab + dims[0] * j..k * slab + dims[0] * (j + 1)];
            for i in 0..dims[0] {
                if frow[i] & INACTIVE != 0 {
                    continue;
                }
                let ci = if cz[0] { i / 2 } else { i };
                row[i] += crow[ci];
            }
        }
    };
    if fine.cells() < PARALLEL_CELLS {
        for (k, xs) in fine.x.chunks_mut(slab).enumerate() {
            body(k, xs);
        }
    } else {
        fine.x
            .par_chunks_mut(slab)
            .with_min_len(min_slabs(slab))
            .enumerate()
            .for_each(|(k, xs)| body(k, xs));
    }
}

/// Remove the mean of `x` over the active cells (sequential, for the coarsest level).
pub(crate) fn remove_mean_small<T: Real>(flags: &[u16], x: &mut [T]) {
    let (mut s, mut n) = (0.0, 0usize);
    for (v, f) in x.iter().zip(flags) {
        if f & INACTIVE == 0 {
            s += v.to_f64();
            n += 1;
        }
    }
    if n == 0 {
        return;
    }
    let m = T::from_f64(s / n as f64);
    for (v, f) in x.iter_mut().zip(flags) {
        if f & INACTIVE == 0 {
            *v = *v - m;
        }
    }
}
