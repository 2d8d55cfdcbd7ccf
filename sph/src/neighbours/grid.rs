//! The uniform-grid engine behind [`super::CellList`] and the solver: counting sort and chunked
//! CSR neighbour lists (cell size h plus a rounding margin; a particle's neighbours lie in the
//! 3^D cells around its own, rows of cells farther than h plus that margin skipped).
//!
//! When the particles' bounding box holds few enough cells (at most max(4 N, 2^22)) the cell index
//! is the row-major index in that box, so the particles sorted by cell are also sorted in space
//! (the periodic re-ordering for memory locality happens at every step, as a side effect of the
//! sort) and the three cells of a row are one contiguous range. Otherwise (a thin waterfall
//! spread over a tall box) cells are hashed into a table of 2 N buckets (Teschner et al. 2003);
//! the distance test discards the other cells' particles of a shared bucket.

use nalgebra::SVector;
use rayon::prelude::*;

use crate::Real as SolverFloat;

#[inline(always)]
fn lit<T: SolverFloat>(x: f64) -> T {
    T::of(x)
}

#[inline(always)]
fn to_f64<T: SolverFloat>(x: T) -> f64 {
    x.to_f64()
}

/// Particles per chunk of the parallel loops and of the chunked CSR.
pub(crate) const CHUNK: usize = 1024;

#[derive(Debug, Clone)]
pub(crate) struct Grid<T: SolverFloat, const D: usize> {
    origin: SVector<T, D>,
    inv_cell: T,
    dims: [i64; D],
    hashed: bool,
    mask: usize,
    /// Squared pruning radius (h + δ)², m², with δ a bound on the rounding error of the cell
    /// coordinates (in m): rows and cells are skipped only when farther than h + δ, so that
    /// rounding can never hide a neighbour; the final test is the exact `r² < h²`.
    prune2: T,
    /// Bucket b holds sorted particles `starts[b]..starts[b + 1]`.
    starts: Vec<u32>,
    /// Optional (row-major mode): whether any particle lies in the (2R+1)^D block of cells
    /// around each cell; lets a query far from every particle return at once.
    near: Vec<bool>,
    /// The sorted points' coordinates, one array per axis, m: a structure of arrays, so that
    /// the blocked distance test of a run of candidates vectorises (empty when built without
    /// them, see [`Grid::build_with`]).
    coords: [Vec<T>; D],
}

/// The component-wise bounding box `(min, max)` of `points` (m), in parallel; for no points
/// the empty box (+max, −max).
pub(crate) fn bounds<T: SolverFloat, const D: usize>(
    points: &[SVector<T, D>],
) -> (SVector<T, D>, SVector<T, D>) {
    let empty = || {
        (
            SVector::<T, D>::repeat(lit(f64::MAX)),
            SVector::<T, D>::repeat(lit(-f64::MAX)),
        )
    };
    points
        .par_iter()
        .fold(empty, |(lo, hi), p| (lo.inf(p), hi.sup(p)))
        .reduce(empty, |(a, b), (c, d)| (a.inf(&c), b.sup(&d)))
}

/// `floor(x)` as an integer without a libm call (x86-64 without SSE4.1 has no rounding
/// instruction), saturating far outside the i64 range.
#[inline(always)]
pub(crate) fn fast_floor(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}

#[inline(always)]
fn hash<const D: usize>(c: &[i64; D], mask: usize) -> usize {
    const P: [u64; 4] = [73_856_093, 19_349_663, 83_492_791, 2_654_435_761];
    let mut h: u64 = 0;
    for k in 0..D {
        h ^= (c[k] as u64).wrapping_mul(P[k % 4]);
    }
    (h as usize) & mask
}

impl<T: SolverFloat, const D: usize> Default for Grid<T, D> {
    fn default() -> Self {
        Grid {
            origin: SVector::zeros(),
            inv_cell: T::one(),
            dims: [1; D],
            hashed: false,
            mask: 0,
            prune2: T::one(),
            starts: Vec::new(),
            near: Vec::new(),
            coords: std::array::from_fn(|_| Vec::new()),
        }
    }
}

/// Cells per query radius. Cells of size h/2 (REACH = 2) cut the candidates tested per query
/// to (5/2)^D h^D from 3^D h^D, but a query then walks 25 short rows instead of 9 long ones:
/// measured on the 64³ bench block, the step was no faster (search 47–59 ms against 46–48 ms)
/// and the sort slower (more cells).
const REACH: i64 = 1;
const SPAN: usize = (2 * REACH + 1) as usize;

impl<T: SolverFloat, const D: usize> Grid<T, D> {
    #[inline(always)]
    fn cell_of(&self, x: &SVector<T, D>) -> [i64; D] {
        let mut c = [0i64; D];
        for k in 0..D {
            c[k] = fast_floor(to_f64((x[k] - self.origin[k]) * self.inv_cell));
        }
        c
    }

    #[inline(always)]
    fn linear(&self, c: &[i64; D]) -> usize {
        let mut idx = 0i64;
        for k in (0..D).rev() {
            idx = idx * self.dims[k] + c[k];
        }
        idx as usize
    }

    #[inline(always)]
    fn bucket(&self, c: &[i64; D]) -> usize {
        if self.hashed {
            hash(c, self.mask)
        } else {
            self.linear(c)
        }
    }

    /// Builds the list for `points` and returns the permutation `perm` (sorted position k holds
    /// original particle `perm[k]`). The caller must reorder its arrays by `perm`.
    pub fn build(points: &[SVector<T, D>], radius: T) -> (Self, Vec<u32>) {
        Self::build_with(points, radius, true)
    }

    /// As [`Grid::build`]; without `coords` the sorted coordinates are not kept (enough for
    /// [`neighbour_lists_sum`], which reads the caller's sorted points).
    pub fn build_with(points: &[SVector<T, D>], radius: T, coords: bool) -> (Self, Vec<u32>) {
        let n = points.len();
        let (lo, hi) = bounds(points);
        // The rounding error of a computed cell coordinate (x − origin)/cell is a few ε of its
        // size, in cell units: δ bounds it (in m) over the box and a margin of queries around it.
        let extent = if n == 0 {
            0.0
        } else {
            (0..D).fold(0.0f64, |a, k| a.max(to_f64(hi[k] - lo[k])))
        };
        let eps = to_f64(T::default_epsilon());
        let delta = 8.0 * eps * (extent / to_f64(radius) + 4.0) * to_f64(radius);
        let cell = lit::<T>((to_f64(radius) + 2.0 * delta) / REACH as f64);
        let prune = lit::<T>(to_f64(radius) + delta);
        let mut list = Grid {
            origin: if n == 0 { SVector::zeros() } else { lo },
            inv_cell: T::one() / cell,
            dims: [1; D],
            hashed: false,
            mask: 0,
            prune2: prune * prune,
            starts: Vec::new(),
            near: Vec::new(),
            coords: std::array::from_fn(|_| Vec::new()),
        };
        let mut total: f64 = 1.0;
        if n > 0 {
            for k in 0..D {
                let d = (to_f64((hi[k] - lo[k]) * list.inv_cell).floor() as i64 + 1).max(1);
                list.dims[k] = d;
                total *= d as f64;
            }
        }
        let buckets = if total <= (4 * n).max(1 << 22) as f64 {
            total as usize
        } else {
            list.hashed = true;
            let size = (2 * n).next_power_of_two().max(64);
            list.mask = size - 1;
            size
        };
        let keys: Vec<u32> = points
            .par_iter()
            .map(|p| list.bucket(&list.cell_of(p)) as u32)
            .collect();
        let mut starts = vec![0u32; buckets + 1];
        for &k in &keys {
            starts[k as usize + 1] += 1;
        }
        for b in 0..buckets {
            starts[b + 1] += starts[b];
        }
        let mut fill = starts.clone();
        let mut perm = vec![0u32; n];
        for (i, &k) in keys.iter().enumerate() {
            let slot = &mut fill[k as usize];
            perm[*slot as usize] = i as u32;
            *slot += 1;
        }
        list.starts = starts;
        if coords {
            list.coords =
                std::array::from_fn(|k| perm.par_iter().map(|&i| points[i as usize][k]).collect());
        }
        (list, perm)
    }

    /// The edge of a cell, m.
    pub fn cell_size(&self) -> T {
        T::one() / self.inv_cell
    }

    /// Cells along each axis of the points' bounding box.
    pub fn dims(&self) -> [usize; D] {
        std::array::from_fn(|k| self.dims[k] as usize)
    }

    /// Whether the cells are hashed (a sparse cloud in a large box).
    pub fn is_hashed(&self) -> bool {
        self.hashed
    }

    /// Builds the "near" mask (row-major mode only; a no-op when hashed). Worth it for a static
    /// set queried often by points mostly far from it (the boundary particles).
    pub fn build_near_mask(&mut self) {
        if self.hashed || self.starts.len() < 2 {
            return;
        }
        let cells = self.starts.len() - 1;
        let mut near = vec![false; cells];
        let span = SPAN.pow(D as u32);
        for cell in 0..cells {
            if self.starts[cell + 1] == self.starts[cell] {
                continue;
            }
            let mut c = [0i64; D];
            let mut rem = cell as i64;
            for k in 0..D {
                c[k] = rem % self.dims[k];
                rem /= self.dims[k];
            }
            'cells: for r in 0..span {
                let mut cc = c;
                let mut code = r;
                for k in 0..D {
                    cc[k] += (code % SPAN) as i64 - REACH;
                    code /= SPAN;
                    if cc[k] < 0 || cc[k] >= self.dims[k] {
                        continue 'cells;
                    }
                }
                near[self.linear(&cc)] = true;
            }
        }
        self.near = near;
    }

    /// False only if no particle can lie within the query radius of `x` (mask built).
    #[inline(always)]
    pub fn maybe_near(&self, x: &SVector<T, D>) -> bool {
        if self.near.is_empty() {
            return true;
        }
        let c = self.cell_of(x);
        if (0..D).any(|k| c[k] < 0 || c[k] >= self.dims[k]) {
            // Outside the box: the clipped rows still reach particles within R cells.
            return true;
        }
        self.near[self.linear(&c)]
    }

    /// Calls `f(start, end)` for ranges of sorted particles that cover the cells within the
    /// query radius of `x` (each particle at most once).
    #[inline]
    ///
    /// With `clip`, each row is also clipped to the cells within reach along axis 0 (fewer
    /// candidates); without, rows keep all their cells (runs of more regular length, which
    /// suits the blocked scan: its loop exits mispredict less).
    pub fn for_each_range(&self, x: &SVector<T, D>, clip: bool, mut f: impl FnMut(usize, usize)) {
        if self.starts.len() < 2 {
            return;
        }
        let c = self.cell_of(x);
        let cell = T::one() / self.inv_cell;
        let r2 = self.prune2;
        // Squared distance from x to the slab of cell index `ci` on axis k.
        let gap2 = |k: usize, ci: i64| -> T {
            let lo = self.origin[k] + lit::<T>(ci as f64) * cell;
            let hi = lo + cell;
            let d = if x[k] < lo {
                lo - x[k]
            } else if x[k] > hi {
                x[k] - hi
            } else {
                T::zero()
            };
            d * d
        };
        if !self.hashed {
            // Squared gaps from x to the cells at offsets −R..R on each axis, once per query.
            let mut gaps = [[T::zero(); SPAN]; D];
            for k in 0..D {
                for o in 0..SPAN {
                    gaps[k][o] = gap2(k, c[k] + o as i64 - REACH);
                }
            }
            // Rows along axis 0 are contiguous: (2R+1)^(D-1) ranges, rows out of reach skipped.
            let rows = SPAN.pow(D as u32 - 1);
            'rows: for r in 0..rows {
                let mut cc = c;
                let mut code = r;
                let mut g2 = T::zero();
                for k in 1..D {
                    let o = code % SPAN;
                    code /= SPAN;
                    cc[k] += o as i64 - REACH;
                    if cc[k] < 0 || cc[k] >= self.dims[k] {
                        continue 'rows;
                    }
                    g2 += gaps[k][o];
                }
                // Clip the row to the cells within the remaining radius along axis 0, without
                // branches (which rows and cells are in reach depends on where x lies in its
                // cell: the branches mispredicted often). The gaps fall monotonically towards
                // the centre cell, whose gap is 0, so counting the cells out of reach on each
                // side gives the clipped row; a row with none in reach (rest ≤ 0) is empty.
                let rest = r2 - g2;
                let mut lo = 0;
                let mut hi = SPAN - 1;
                if clip {
                    for o in 0..REACH as usize {
                        lo += (gaps[0][o] >= rest) as usize;
                        hi -= (gaps[0][SPAN - 1 - o] >= rest) as usize;
                    }
                }
                let empty = rest <= T::zero(); // NaN cannot occur: gaps and radii are finite
                let lo0 = (c[0] + lo as i64 - REACH).max(0);
                let hi0 = (c[0] + hi as i64 - REACH).min(self.dims[0] - 1);
                if lo0 > hi0 {
                    continue;
                }
                cc[0] = lo0;
                let a = self.linear(&cc);
                let b = a + (hi0 - lo0) as usize;
                let s = self.starts[a] as usize;
                let e = self.starts[b + 1] as usize;
                f(s, if empty { s } else { e });
            }
        } else {
            let cells = SPAN.pow(D as u32);
            let mut buckets = [usize::MAX; SPAN * SPAN * SPAN];
            for r in 0..cells {
                let mut cc = c;
                let mut code = r;
                for k in 0..D {
                    cc[k] += (code % SPAN) as i64 - REACH;
                    code /= SPAN;
                }
                buckets[r] = hash(&cc, self.mask);
            }
            let buckets = &mut buckets[..cells];
            buckets.sort_unstable();
            let mut last = usize::MAX;
            for &b in buckets.iter() {
                if b == last {
                    continue;
                }
                last = b;
                let s = self.starts[b] as usize;
                let e = self.starts[b + 1] as usize;
                if e > s {
                    f(s, e);
                }
            }
        }
    }
}

/// Candidates tested per block: distances are computed for a block at once (vectorised), then
/// the hits are compacted without branches.
const BLOCK: usize = 32;

/// Appends to `out` the indices `j` (or their names `rename[j]`) of the points of the run
/// `s..e` of sorted points with `|q − x_j|² < h2` and `j ≠ skip`, in order —
/// the same arithmetic as [`super::is_neighbour`] (sum over axes in order, strict `<`).
#[inline(always)]
fn scan_run<T: SolverFloat, const D: usize>(
    coords: &[Vec<T>; D],
    s: usize,
    e: usize,
    q: &SVector<T, D>,
    h2: T,
    skip: usize,
    rename: Option<&[u32]>,
    out: &mut Vec<u32>,
) {
    let mut off = s;
    while off < e {
        let m = (e - off).min(BLOCK);
        let mut d2 = [T::zero(); BLOCK];
        for k in 0..D {
            let qk = q[k];
            for (acc, &x) in d2[..m].iter_mut().zip(&coords[k][off..off + m]) {
                let d = qk - x;
                *acc += d * d;
            }
        }
        // Branch-free compaction of the hits (a branch per candidate mispredicts often).
        let mut hits = [0u32; BLOCK];
        let mut cnt = 0;
        // The self test only where it can hit (a query that is one of the points).
        let me = skip.wrapping_sub(off);
        match rename {
            Some(names) if me >= m => {
                for (&r2, &name) in d2[..m].iter().zip(&names[off..off + m]) {
                    hits[cnt & (BLOCK - 1)] = name;
                    cnt += (r2 < h2) as usize;
                }
            }
            _ if me >= m => {
                for (t, &r2) in d2[..m].iter().enumerate() {
                    hits[cnt & (BLOCK - 1)] = (off + t) as u32;
                    cnt += (r2 < h2) as usize;
                }
            }
            _ => {
                for (t, &r2) in d2[..m].iter().enumerate() {
                    hits[cnt & (BLOCK - 1)] = rename.map_or((off + t) as u32, |r| r[off + t]);
                    cnt += ((r2 < h2) & (t != me)) as usize;
                }
            }
        }
        out.extend_from_slice(&hits[..cnt]);
        off += m;
    }
}

/// Neighbour lists of a chunk of `CHUNK` consecutive query particles, in CSR form.
#[derive(Debug, Clone, Default)]
pub(crate) struct NeighbourChunk {
    /// Neighbours of local query q are `index[offsets[q]..offsets[q + 1]]`.
    pub offsets: Vec<u32>,
    pub index: Vec<u32>,
}

impl NeighbourChunk {
    #[inline(always)]
    pub fn of(&self, q: usize) -> &[u32] {
        &self.index[self.offsets[q] as usize..self.offsets[q + 1] as usize]
    }
}

/// Runs `row(me, x, index)` for every query `x` (global index `me`) in parallel chunks of
/// `CHUNK`; `row` appends the query's neighbours to `index` and returns its sum, written to
/// `sums[me]` when `sums` is not empty.
fn drive<T: SolverFloat, const D: usize>(
    queries: &[SVector<T, D>],
    chunks: &mut Vec<NeighbourChunk>,
    sums: &mut [T],
    row: impl Fn(usize, &SVector<T, D>, &mut Vec<u32>) -> T + Sync,
) {
    let nchunks = queries.len().div_ceil(CHUNK);
    chunks.resize_with(nchunks, NeighbourChunk::default);
    chunks.truncate(nchunks);
    let fill =
        |ci: usize, chunk: &mut NeighbourChunk, qs: &[SVector<T, D>], out: Option<&mut [T]>| {
            chunk.offsets.clear();
            chunk.index.clear();
            chunk.offsets.push(0);
            let mut out = out;
            for (q, x) in qs.iter().enumerate() {
                let sum = row(ci * CHUNK + q, x, &mut chunk.index);
                if let Some(o) = out.as_deref_mut() {
                    o[q] = sum;
                }
                chunk.offsets.push(chunk.index.len() as u32);
            }
        };
    if sums.is_empty() {
        chunks
            .par_iter_mut()
            .zip(queries.par_chunks(CHUNK))
            .enumerate()
            .for_each(|(ci, (chunk, qs))| fill(ci, chunk, qs, None));
    } else {
        chunks
            .par_iter_mut()
            .zip(queries.par_chunks(CHUNK))
            .zip(sums.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(ci, ((chunk, qs), out))| fill(ci, chunk, qs, Some(out)));
    }
}

/// Fills `chunks` with, for every query point, the indices of the sorted points closer than
/// `sqrt(h2)`; `skip_self` drops index == query index (queries == points). With `rename`, a
/// sorted index `j` is written as `rename[j]` (the caller's original order).
///
/// The scan computes the distances of a block of candidates at once and compacts the hits
/// without branches ([`scan_run`]); measured on the public 64³ bench it beat a branch per
/// candidate, while in the solver, whose search also sums the density, the branch was faster
/// (fewer instructions: [`neighbour_lists_sum`]).
pub(crate) fn neighbour_lists<T: SolverFloat, const D: usize>(
    list: &Grid<T, D>,
    queries: &[SVector<T, D>],
    h2: T,
    skip_self: bool,
    rename: Option<&[u32]>,
    chunks: &mut Vec<NeighbourChunk>,
) {
    drive(queries, chunks, &mut [], |me, x, index| {
        if list.maybe_near(x) {
            let skip = if skip_self { me } else { usize::MAX };
            list.for_each_range(x, false, |s, e| {
                scan_run(&list.coords, s, e, x, h2, skip, rename, index)
            });
        }
        T::zero()
    });
}

/// As [`neighbour_lists`] (without renaming), and also `sums[q] = Σ_j weight(j, r²_qj)` over
/// the neighbours found (the density sum fused into the search: the candidates are in cache
/// already). With an empty `sums` nothing is summed. `points` are the caller's points in the
/// grid's order (an array of structures: with a branch per candidate, the structure-of-arrays
/// slices cost 14 % more instructions in a solver step).
pub(crate) fn neighbour_lists_sum<T: SolverFloat, const D: usize>(
    list: &Grid<T, D>,
    points: &[SVector<T, D>],
    queries: &[SVector<T, D>],
    h2: T,
    skip_self: bool,
    chunks: &mut Vec<NeighbourChunk>,
    sums: &mut [T],
    weight: impl Fn(usize, T) -> T + Sync,
) {
    drive(queries, chunks, sums, |me, x, index| {
        let mut sum = T::zero();
        if list.maybe_near(x) {
            list.for_each_range(x, true, |s, e| {
                for (t, p) in points[s..e].iter().enumerate() {
                    let j = s + t;
                    // The arithmetic of `is_neighbour` (axes summed in order).
                    let mut r2 = T::zero();
                    for k in 0..D {
                        let d = x[k] - p[k];
                        r2 += d * d;
                    }
                    if r2 < h2 && !(skip_self && j == me) {
                        index.push(j as u32);
                        sum += weight(j, r2);
                    }
                }
            });
        }
        sum
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn brute(points: &[Vector3<f64>], h: f64) -> Vec<Vec<u32>> {
        points
            .iter()
            .enumerate()
            .map(|(i, x)| {
                (0..points.len() as u32)
                    .filter(|&j| j as usize != i && (x - points[j as usize]).norm_squared() < h * h)
                    .collect()
            })
            .collect()
    }

    /// Both modes (row-major box and hashed) return exactly the brute-force neighbour sets,
    /// with duplicate points and points on cell faces.
    #[test]
    fn matches_brute_force_in_both_modes() {
        let h = 0.1;
        let mut seed: u64 = 12345;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for spread in [0.5, 1000.0] {
            let mut pts: Vec<Vector3<f64>> = (0..1500)
                .map(|_| Vector3::new(rnd(), rnd(), rnd()) * 0.5)
                .collect();
            // Points exactly on cell faces (multiples of h/2 from the box origin), duplicates,
            // and (second pass) far outliers that force the hashed mode.
            for k in 0..50 {
                pts.push(Vector3::new(0.05 * k as f64 % 0.5, 0.25, 0.1));
            }
            let d = pts[7];
            pts.push(d);
            pts.push(d);
            pts.push(Vector3::repeat(spread));
            let (mut list, perm) = Grid::build(&pts, h);
            assert_eq!(list.hashed, spread > 1.0);
            list.build_near_mask();
            let sorted: Vec<_> = perm.iter().map(|&i| pts[i as usize]).collect();
            let mut chunks = Vec::new();
            neighbour_lists(&list, &sorted, h * h, true, None, &mut chunks);
            let expected = brute(&sorted, h);
            for (i, e) in expected.iter().enumerate() {
                let mut got = chunks[i / CHUNK].of(i % CHUNK).to_vec();
                got.sort_unstable();
                assert_eq!(&got, e, "particle {i}, spread {spread}");
            }
        }
    }
}
