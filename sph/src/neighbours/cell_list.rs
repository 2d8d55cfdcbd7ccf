//! The uniform-grid cell list.

use super::{NeighbourList, NeighbourSearch, check_points, run_queries};
use crate::Real;
use crate::error::{Result, check_positive};
use nalgebra::SVector;
use rayon::prelude::*;

/// The order of cells used by [`locality_permutation`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CellOrder {
    /// Row-major (x fastest, then y, then z): the cell list's own storage order.
    RowMajor,
    /// Z-order (Morton) of the cell coordinates: neighbouring cells in every
    /// direction stay close in memory. The default.
    #[default]
    Morton,
}

/// Cells per support radius: cells of edge h, so a query scans at most
/// 3^(D−1) rows of 3 cells (4 with the rounding margin). Smaller cells (edge
/// h/2, 5^D pruned to the sphere) were measured slower: the per-row overhead
/// outweighs the fewer candidates. The query loop relies on this being ≤ 1.
const CELLS_PER_H: f64 = 1.0;

/// A uniform grid over the bounding box of the points.
#[derive(Debug, Clone)]
struct Grid<T: Real, const D: usize> {
    origin: SVector<T, D>,
    inv_cell: T,
    dims: [usize; D],
    /// The search radius h in cell units (h / cell edge).
    radius_cells: f64,
    /// A bound on the rounding error of a computed cell coordinate
    /// `(x − origin) / cell` (cell units), for conservative pruning.
    err_cells: f64,
}

impl<T: Real, const D: usize> Grid<T, D> {
    /// The grid for `points` with cells of edge `h / CELLS_PER_H` (m), enlarged
    /// when the box would need more than `max(4N, 4096)` cells.
    fn new(points: &[SVector<T, D>], h: T, cells_per_h: f64) -> Self {
        let (lo, hi) = bounds(points);
        let mut cell = h / T::of(cells_per_h);
        let limit = (4 * points.len()).max(4096) as f64;
        let mut dims = [1usize; D];
        let mut a_max = 0.0f64;
        loop {
            let inv = T::one() / cell;
            let mut total = 1.0f64;
            for k in 0..D {
                let a = ((hi[k] - lo[k]) * inv).to_f64();
                a_max = a_max.max(a);
                let n = (a.floor() + 1.0).clamp(1.0, 1e15);
                dims[k] = n as usize;
                total *= n;
            }
            if total <= limit {
                break;
            }
            cell *= T::of((total / limit).powf(1.0 / D as f64) * 1.01);
        }
        let inv_cell = T::one() / cell;
        let radius_cells = (h * inv_cell).to_f64();
        let eps = T::default_epsilon().to_f64();
        let err_cells = 8.0 * eps * (a_max + 2.0 * radius_cells + 2.0);
        Self {
            origin: lo,
            inv_cell,
            dims,
            radius_cells,
            err_cells,
        }
    }

    /// The computed (unfloored) cell coordinates of `x` (cell units).
    #[inline(always)]
    fn fractional(&self, x: &SVector<T, D>) -> [f64; D] {
        std::array::from_fn(|k| ((x[k] - self.origin[k]) * self.inv_cell).to_f64())
    }

    /// The cell coordinates of an indexed point, clamped into the grid.
    #[inline(always)]
    fn clamped(&self, x: &SVector<T, D>) -> [usize; D] {
        let a = self.fractional(x);
        std::array::from_fn(|k| fast_floor(a[k]).clamp(0, self.dims[k] as i64 - 1) as usize)
    }

    #[inline(always)]
    fn linear(&self, c: &[usize; D]) -> usize {
        let mut l = 0;
        for k in (0..D).rev() {
            l = l * self.dims[k] + c[k];
        }
        l
    }

    fn num_cells(&self) -> usize {
        self.dims.iter().product()
    }

    /// The range of cells along axis `k` that can hold a point within
    /// `half_width` (cell units) of the coordinate `a`, or `None`.
    #[inline(always)]
    fn range(&self, k: usize, a: f64, half_width: f64) -> Option<(usize, usize)> {
        let lo = fast_floor(a - half_width - 2.0 * self.err_cells).max(0);
        let hi = fast_floor(a + half_width + 2.0 * self.err_cells).min(self.dims[k] as i64 - 1);
        (lo <= hi).then_some((lo as usize, hi as usize))
    }

    /// The smallest distance (cell units) from `a` to cell `c` of an axis,
    /// less the rounding bound (so that pruning is conservative).
    #[inline(always)]
    fn gap(&self, a: f64, c: usize) -> f64 {
        let c = c as f64;
        ((c - a).max(a - (c + 1.0)) - 2.0 * self.err_cells).max(0.0)
    }
}

/// `floor(x)` as an integer without a libm call (x86-64 without SSE4.1 has no
/// rounding instruction), saturating far outside the i64 range.
#[inline(always)]
fn fast_floor(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}

/// The component-wise bounding box of `points` (zero box for no points).
fn bounds<T: Real, const D: usize>(points: &[SVector<T, D>]) -> (SVector<T, D>, SVector<T, D>) {
    if points.is_empty() {
        return (SVector::zeros(), SVector::zeros());
    }
    points
        .par_iter()
        .fold(
            || (points[0], points[0]),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        )
        .reduce(
            || (points[0], points[0]),
            |(a, b), (c, d)| (a.inf(&c), b.sup(&d)),
        )
}

/// Uniform-grid cell list: the points sorted by cell with a counting sort,
/// queried in parallel.
///
/// The grid covers the bounding box of the indexed points with cubic cells of
/// edge slightly above h (so that rounding can never hide a neighbour two
/// cells away; larger when the box is sparse, see [`CellList::cell_size`]).
/// Within a cell the points keep their input order; cells are stored
/// row-major, so the 3 cells adjacent along x form one contiguous run and a
/// query reads 3^(D−1) runs (9 in 3D, 3 in 2D). Query points may lie outside
/// the grid. Rebuild every step; reorder the particles every few steps with
/// [`locality_permutation`] so that the queries walk memory in order.
#[derive(Debug, Clone)]
pub struct CellList<T: Real, const D: usize> {
    grid: Option<Grid<T, D>>,
    h2: T,
    cell_start: Vec<u32>,
    /// Sorted coordinates, one array per axis (structure of arrays, so the
    /// distance test vectorises).
    sorted_coords: [Vec<T>; D],
    sorted_idx: Vec<u32>,
    cell_of: Vec<u32>,
}

impl<T: Real, const D: usize> Default for CellList<T, D> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const D: usize> CellList<T, D> {
    /// An empty cell list.
    pub fn new() -> Self {
        Self {
            grid: None,
            h2: T::zero(),
            cell_start: Vec::new(),
            sorted_coords: std::array::from_fn(|_| Vec::new()),
            sorted_idx: Vec::new(),
            cell_of: Vec::new(),
        }
    }

    /// The edge of a cell (m) of the last build (≥ h), or zero before any.
    pub fn cell_size(&self) -> T {
        self.grid
            .as_ref()
            .map_or(T::zero(), |g| T::one() / g.inv_cell)
    }

    /// The number of cells along each axis of the last build.
    pub fn dims(&self) -> [usize; D] {
        self.grid.as_ref().map_or([0; D], |g| g.dims)
    }

    /// The point indices of the last build in cell (row-major) order: a
    /// locality-preserving permutation for [`super::permute`], free after a build.
    pub fn cell_order(&self) -> &[u32] {
        &self.sorted_idx
    }
}

impl<T: Real, const D: usize> NeighbourSearch<T, D> for CellList<T, D> {
    fn build(&mut self, points: &[SVector<T, D>], h: T) -> Result<()> {
        check_positive("h", h)?;
        check_points(points, "points")?;
        let grid = Grid::new(points, h, CELLS_PER_H);
        let n_cells = grid.num_cells();
        self.h2 = h * h;
        // Cell of every point, in parallel.
        self.cell_of.clear();
        self.cell_of.resize(points.len(), 0);
        self.cell_of
            .par_iter_mut()
            .zip(points.par_iter())
            .for_each(|(c, p)| *c = grid.linear(&grid.clamped(p)) as u32);
        // Counting sort (stable): histogram, exclusive prefix sum, scatter.
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for k in 0..n_cells {
            self.cell_start[k + 1] += self.cell_start[k];
        }
        for c in &mut self.sorted_coords {
            c.clear();
            c.resize(points.len(), T::zero());
        }
        self.sorted_idx.clear();
        self.sorted_idx.resize(points.len(), 0);
        let mut next: Vec<u32> = self.cell_start[..n_cells].to_vec();
        for (i, (&c, p)) in self.cell_of.iter().zip(points).enumerate() {
            let slot = &mut next[c as usize];
            for k in 0..D {
                self.sorted_coords[k][*slot as usize] = p[k];
            }
            self.sorted_idx[*slot as usize] = i as u32;
            *slot += 1;
        }
        self.grid = Some(grid);
        Ok(())
    }

    fn query(&self, queries: &[SVector<T, D>], out: &mut NeighbourList) -> Result<()> {
        check_points(queries, "queries")?;
        let Some(grid) = &self.grid else {
            run_queries(queries.len(), out, |_, _| {});
            return Ok(());
        };
        let h2 = self.h2;
        let starts = &self.cell_start;
        let coords = &self.sorted_coords;
        let idx = &self.sorted_idx;
        // The radius in cell units, inflated by the rounding bound.
        let reach = grid.radius_cells + 2.0 * grid.err_cells;
        let r2 = reach * reach;
        let nx = grid.dims[0];
        let ny = if D >= 2 { grid.dims[1] } else { 1 };
        run_queries(queries.len(), out, |i, buf| {
            let q = &queries[i];
            let a = grid.fractional(q);
            let full = grid.radius_cells;
            let Some((z0, z1)) = (if D >= 3 {
                grid.range(2, a[2], full)
            } else {
                Some((0, 0))
            }) else {
                return;
            };
            let Some((y0, y1)) = (if D >= 2 {
                grid.range(1, a[1], full)
            } else {
                Some((0, 0))
            }) else {
                return;
            };
            // The x range (cells) is the same for every row; rows whose
            // distance from the query exceeds h are skipped.
            let Some((x0, x1)) = grid.range(0, a[0], full) else {
                return;
            };
            // At most 4 rows per axis: the radius is ≤ 1 cell (cells are never
            // smaller than h), plus the rounding margin.
            debug_assert!(y1 - y0 < 8);
            let mut gy2 = [0.0f64; 8];
            if D >= 2 {
                for (y, g) in (y0..=y1).zip(gy2.iter_mut()) {
                    let v = grid.gap(a[1], y);
                    *g = v * v;
                }
            }
            for z in z0..=z1 {
                let gz = if D >= 3 { grid.gap(a[2], z) } else { 0.0 };
                let gz2 = gz * gz;
                for (y, &g2) in (y0..=y1).zip(gy2.iter()) {
                    if g2 + gz2 >= r2 {
                        continue;
                    }
                    let base = (z * ny + y) * nx;
                    let s = starts[base + x0] as usize;
                    let e = starts[base + x1 + 1] as usize;
                    scan_run(coords, &idx[s..e], s, q, h2, buf);
                }
            }
        });
        Ok(())
    }

    fn name(&self) -> &'static str {
        "cell list"
    }
}

/// Candidates tested per block: distances are computed for a block at once
/// (vectorised), then the hits are appended without branches.
const BLOCK: usize = 32;

/// Appends to `buf` the indices `idx[k]` of the points `start + k` of a
/// contiguous run whose squared distance to `q` is below `h2` — the same
/// arithmetic as [`super::is_neighbour`] (sum over axes in order, strict `<`).
#[inline(always)]
fn scan_run<T: Real, const D: usize>(
    coords: &[Vec<T>; D],
    idx: &[u32],
    start: usize,
    q: &SVector<T, D>,
    h2: T,
    buf: &mut Vec<u32>,
) {
    let n = idx.len();
    let mut off = 0;
    while off < n {
        let m = (n - off).min(BLOCK);
        let mut d2 = [T::zero(); BLOCK];
        for k in 0..D {
            let c = &coords[k][start + off..start + off + m];
            let qk = q[k];
            for (acc, &x) in d2[..m].iter_mut().zip(c) {
                let d = qk - x;
                *acc += d * d;
            }
        }
        // Branch-free compaction of the hits into a stack buffer.
        let mut hits = [0u32; BLOCK];
        let mut cnt = 0;
        for (&dd, &j) in d2[..m].iter().zip(&idx[off..off + m]) {
            hits[cnt & (BLOCK - 1)] = j;
            cnt += (dd < h2) as usize;
        }
        buf.extend_from_slice(&hits[..cnt]);
        off += m;
    }
}

/// Spreads the low bits of `v` so that `D` keys interleave (Morton order).
#[inline]
fn spread(v: u64, d: usize) -> u64 {
    match d {
        1 => v,
        2 => {
            let mut x = v & 0xffff_ffff;
            x = (x | (x << 16)) & 0x0000_ffff_0000_ffff;
            x = (x | (x << 8)) & 0x00ff_00ff_00ff_00ff;
            x = (x | (x << 4)) & 0x0f0f_0f0f_0f0f_0f0f;
            x = (x | (x << 2)) & 0x3333_3333_3333_3333;
            (x | (x << 1)) & 0x5555_5555_5555_5555
        }
        _ => {
            let mut x = v & 0x1f_ffff;
            x = (x | (x << 32)) & 0x1f_0000_0000_ffff;
            x = (x | (x << 16)) & 0x1f_0000_ff00_00ff;
            x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
            x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
            (x | (x << 2)) & 0x1249_2492_4924_9249
        }
    }
}

/// A locality-preserving ordering of `points` (m): the indices sorted by the
/// cell (edge ≥ `cell_size`, m) that holds each point, cells in `order`,
/// ties by index.
///
/// Apply it to every per-particle array with [`super::permute`] every few
/// steps (it costs about one cell-list build). Errors on non-finite input or
/// `cell_size ≤ 0`.
pub fn locality_permutation<T: Real, const D: usize>(
    points: &[SVector<T, D>],
    cell_size: T,
    order: CellOrder,
) -> Result<Vec<u32>> {
    check_positive("cell_size", cell_size)?;
    check_points(points, "points")?;
    let grid = Grid::new(points, cell_size, 1.0);
    let mut keyed: Vec<(u64, u32)> = points
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let c = grid.clamped(p);
            let key = match order {
                CellOrder::RowMajor => grid.linear(&c) as u64,
                CellOrder::Morton => {
                    (0..D).fold(0u64, |acc, k| acc | (spread(c[k] as u64, D) << k))
                }
            };
            (key, i as u32)
        })
        .collect();
    keyed.par_sort_unstable();
    Ok(keyed.into_iter().map(|(_, i)| i).collect())
}
