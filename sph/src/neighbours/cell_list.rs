//! The uniform-grid cell list.

use super::{NeighbourList, NeighbourSearch, check_points, is_neighbour, run_queries};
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

/// A uniform grid over the bounding box of the points, cell edge `c ≥ h` (m).
#[derive(Debug, Clone)]
struct Grid<T: Real, const D: usize> {
    origin: SVector<T, D>,
    inv_cell: T,
    dims: [usize; D],
}

impl<T: Real, const D: usize> Grid<T, D> {
    /// The grid for `points` with cells of edge at least `h` (m), enlarged
    /// when the box would need more than `max(4N, 4096)` cells.
    fn new(points: &[SVector<T, D>], h: T) -> Self {
        let (lo, hi) = bounds(points);
        let extent = (hi - lo).max();
        // Slack so that rounding in floor((x − o)/c) never puts two points
        // closer than h more than one cell apart (see docs/sph.md).
        let eps = T::default_epsilon();
        let a_max = extent / h + T::of(2.0);
        let mut cell = h * (T::one() + T::of(16.0) * eps * a_max);
        let limit = (4 * points.len()).max(4096) as f64;
        let mut dims = [1usize; D];
        loop {
            let inv = T::one() / cell;
            let mut total = 1.0f64;
            for k in 0..D {
                let n = ((hi[k] - lo[k]) * inv).floor().to_f64() + 1.0;
                let n = n.clamp(1.0, 1e15);
                dims[k] = n as usize;
                total *= n;
            }
            if total <= limit {
                break;
            }
            cell *= T::of((total / limit).powf(1.0 / D as f64) * 1.01);
        }
        Self {
            origin: lo,
            inv_cell: T::one() / cell,
            dims,
        }
    }

    /// The unclamped integer cell coordinates of `x`.
    #[inline(always)]
    fn coords(&self, x: &SVector<T, D>) -> [i64; D] {
        std::array::from_fn(|k| {
            let a = ((x[k] - self.origin[k]) * self.inv_cell).floor().to_f64();
            a.clamp(-2.0, 9.0e15) as i64
        })
    }

    /// The cell coordinates of an indexed point, clamped into the grid.
    #[inline(always)]
    fn clamped(&self, x: &SVector<T, D>) -> [usize; D] {
        let c = self.coords(x);
        std::array::from_fn(|k| c[k].clamp(0, self.dims[k] as i64 - 1) as usize)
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
    sorted_pos: Vec<SVector<T, D>>,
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
            sorted_pos: Vec::new(),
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
        let grid = Grid::new(points, h);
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
        self.sorted_pos.clear();
        self.sorted_pos.resize(points.len(), SVector::zeros());
        self.sorted_idx.clear();
        self.sorted_idx.resize(points.len(), 0);
        let mut next: Vec<u32> = self.cell_start[..n_cells].to_vec();
        for (i, (&c, p)) in self.cell_of.iter().zip(points).enumerate() {
            let slot = &mut next[c as usize];
            self.sorted_pos[*slot as usize] = *p;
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
        let pos = &self.sorted_pos;
        let idx = &self.sorted_idx;
        run_queries(queries.len(), out, |i, buf| {
            let q = &queries[i];
            let c = grid.coords(q);
            let mut lo = [0usize; D];
            let mut hi = [0usize; D];
            for k in 0..D {
                let l = (c[k] - 1).max(0);
                let u = (c[k] + 1).min(grid.dims[k] as i64 - 1);
                if l > u {
                    return;
                }
                lo[k] = l as usize;
                hi[k] = u as usize;
            }
            // Rows along x: cells (lo0..=hi0, y, z) are contiguous.
            let (y0, y1) = if D >= 2 { (lo[1], hi[1]) } else { (0, 0) };
            let (z0, z1) = if D >= 3 { (lo[2], hi[2]) } else { (0, 0) };
            let nx = grid.dims[0];
            let ny = if D >= 2 { grid.dims[1] } else { 1 };
            for z in z0..=z1 {
                for y in y0..=y1 {
                    let base = (z * ny + y) * nx;
                    let s = starts[base + lo[0]] as usize;
                    let e = starts[base + hi[0] + 1] as usize;
                    for (p, &j) in pos[s..e].iter().zip(&idx[s..e]) {
                        if is_neighbour(q, p, h2) {
                            buf.push(j);
                        }
                    }
                }
            }
        });
        Ok(())
    }

    fn name(&self) -> &'static str {
        "cell list"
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
    let grid = Grid::new(points, cell_size);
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
