//! The exponential midpoint's drag-implicit half step for [`crate::Drag::spray_default`]
//! solved once per step size and tabulated.
//!
//! The predictor solves, per drop, s (1 + h k(s; D)) = r for the slip speed s, with h = dt/2,
//! r = |b| the slip before drag and k = α C(β s, We/Re²) the deformed Morrison law
//! (α = 3μ/(4ρ_p D²), β = ρ_a D/μ, We/Re² = μ²/(σ ρ_a D)). For a fixed h and a fixed air its
//! solution depends on (D, r) alone, and so does C* = C(β s) at the solution, from which the
//! step needs nothing else: the slip ratio s/r = 1/(1 + h α C*) and — in uniform air, where the
//! midpoint's slip is s itself — the midpoint's drag rate k = α C*. [`SlipTable`] tabulates C*
//! as a bicubic Hermite interpolant (values and first and mixed derivatives at the nodes; de
//! Boor 1978, ch. IV, tensor product) on cells that split every binary octave of D and of r into
//! 2^`BD` and 2^`BR` equal parts; the cell and the position in it come from the bits of D and r,
//! as in [`crate::table`]. A drop-step is then one lookup (16 coefficients) instead of a
//! Newton iteration on the tabulated law (three to four evaluations) plus the midpoint's
//! evaluation.
//!
//! The nodes are solved on the exact Morrison formula (not the table) with the deformation
//! factor 1 + 2.632 y, y = We/24, *not* capped at y = 1, so that C* is smooth across the table;
//! a drop is looked up only where the cap cannot apply (y at r, an upper bound of y at s, below
//! 1). In air with a local density in the band of the [`DensityTable`] (0.8 < ρ_a ≤ 1.5
//! kg/m³), the lookup is in that table instead. Outside the table's range of D and r, above the
//! cap, or in air of a local density outside the band, the step takes the Newton path (the
//! result of [`crate::Drag::spray_default`] before the table). Error against the exact Newton
//! solve: see [`SlipTable::MAX_RELATIVE_ERROR`] and the tests.
//!
//! Tables are built once per (h, air, liquid) — about 12,000 nodes, some 9 ms — and
//! kept in a small process-wide cache ([`for_step`]), so that a run with a constant step builds
//! one.

use std::sync::{Arc, LazyLock, Mutex, OnceLock};

use crate::drag::{Drag, DragLaw, Morrison};
use crate::integrator::Integrator;
use crate::model::Model;
use crate::real::{Real, to_f64};
use crate::sample::Consts;
use crate::solve::newton_implicit;

/// The deformation coefficient of [`crate::DeformedDrop`].
const DEFORM: f64 = 2.632;

/// Smallest diameter of the production table: 2^LOG2_D_MIN m (7.6 µm).
pub(crate) const LOG2_D_MIN: i32 = -17;
/// Octaves of D covered: up to 2^(LOG2_D_MIN + D_OCTAVES) m (7.8 mm).
pub(crate) const D_OCTAVES: usize = 10;
/// Smallest slip speed r of the production table: 2^LOG2_R_MIN m/s (0.24 mm/s).
pub(crate) const LOG2_R_MIN: i32 = -12;
/// Octaves of r covered: up to 2^(LOG2_R_MIN + R_OCTAVES) m/s (64 m/s).
pub(crate) const R_OCTAVES: usize = 18;

/// Cell bits of the production table in D and in r.
pub(crate) const BD: u32 = 3;
pub(crate) const BR: u32 = 3;

/// Cells of a table with the given bits.
pub(crate) const fn cells(bd: u32, br: u32) -> usize {
    (D_OCTAVES << bd) * (R_OCTAVES << br)
}

/// The production table.
pub(crate) type SlipTable = Table<BD, BR, { cells(BD, BR) }>;

/// C* (D, r) tabulated for one h and one air (see the [module](self) docs).
pub(crate) struct Table<const BD: u32, const BR: u32, const CELLS: usize> {
    /// Per cell, the bicubic Σ a_ij u^i v^j in the positions u (in D) and v (in r) in the cell,
    /// index 4 i + j.
    cells: Box<[[f64; 16]; CELLS]>,
}

/// C·Re of the deformed Morrison law with the deformation factor not capped, and its slope
/// Re dC/dRe; `w` = We/Re².
fn uncapped(re: f64, w: f64) -> (f64, f64) {
    let (g, h) = DragLaw::<f64>::cd_re(&Morrison, re, 0.0);
    let y = re * re * w / 24.0;
    let f = 1.0 + DEFORM * y;
    (g * f, h * f + g * DEFORM * 2.0 * y)
}

/// The per-step constants the table depends on, in `f64`: h, 3μ/(4ρ_p), ρ_a/μ, μ²/(σ ρ_a)
/// (of the background air), and μ²/σ (for the [`DensityTable`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Key {
    pub(crate) h: f64,
    pub(crate) ca: f64,
    pub(crate) cb: f64,
    pub(crate) cw: f64,
    pub(crate) cwr: f64,
}

impl Key {
    pub(crate) fn new<T: Real>(c: &Consts<T>) -> Self {
        Self {
            h: to_f64(c.dt) * 0.5,
            ca: to_f64(c.ca),
            cb: to_f64(c.cb),
            cw: to_f64(c.cw_bg),
            cwr: to_f64(c.cw),
        }
    }

    /// The key of a node of the [`DensityTable`]: the background's β scale (so that the
    /// table's r is r_eff = r ρ_a/ρ_bg, Re_r = cb D r_eff) and the deformation scale of air of
    /// density 1/`q`, μ² q/σ.
    fn at_density(&self, q: f64) -> Self {
        Self {
            cw: self.cwr * q,
            ..*self
        }
    }

    /// The exact solve at (D, r): (C*, ∂C*/∂ln D, ∂C*/∂ln r).
    fn solve(&self, d: f64, r: f64) -> (f64, f64, f64) {
        let ha = self.h * self.ca / (d * d);
        let beta = self.cb * d;
        let w = self.cw / d;
        let s = newton_implicit(|re| uncapped(re, w), r, ha, beta);
        let re = beta * s;
        let (c, c1) = uncapped(re, w);
        let y = re * re * w / 24.0;
        // d ln C = γ d ln Re + ω d ln W; a = Z/(1 + Z), Z = h α C.
        let gamma = c1 / c;
        let omega = DEFORM * y / (1.0 + DEFORM * y);
        let z = ha * c;
        let a = z / (1.0 + z);
        // ln s + ln(1 + Z) = ln r, ln h α = −2 ln D + …, ln β = ln D + …, ln W = −ln D + ….
        let p_r = 1.0 / (1.0 + a * gamma);
        let p_d = a * (2.0 - gamma + omega) / (1.0 + a * gamma);
        (c, c * (gamma * (1.0 + p_d) - omega), c * gamma * p_r)
    }
}

/// Node `k` of a binary-octave grid with 2^`bits` cells per octave from 2^`log2_min`.
fn node(log2_min: i32, bits: u32, k: usize) -> f64 {
    let per = 1usize << bits;
    2f64.powi(log2_min + (k / per) as i32) * (1.0 + (k % per) as f64 / per as f64)
}

/// Coefficients a = M p of the cubic Hermite p(u) = Σ a_i u^i with data p = (p(0), p(1),
/// p'(0), p'(1)).
fn hermite(p: [f64; 4]) -> [f64; 4] {
    [
        p[0],
        p[2],
        3.0 * (p[1] - p[0]) - 2.0 * p[2] - p[3],
        2.0 * (p[0] - p[1]) + p[2] + p[3],
    ]
}

impl<const BD: u32, const BR: u32, const CELLS: usize> Table<BD, BR, CELLS> {
    /// Bits of an `f64` below the cell index.
    const SHIFT_D: u32 = 52 - BD;
    const SHIFT_R: u32 = 52 - BR;
    /// (bits >> SHIFT) of the smallest node.
    const BASE_D: i64 = ((LOG2_D_MIN + 1023) as i64) << BD;
    const BASE_R: i64 = ((LOG2_R_MIN + 1023) as i64) << BR;
    /// Cells along D and along r.
    const ND: usize = D_OCTAVES << BD;
    const NR: usize = R_OCTAVES << BR;

    /// Builds the table for `key`.
    pub(crate) fn new(key: &Key) -> Self {
        assert_eq!(CELLS, cells(BD, BR), "CELLS = cells(BD, BR)");
        let (nd, nr) = (Self::ND + 1, Self::NR + 1);
        // Per node: C*, ∂/∂ln D, ∂/∂ln r, ∂²/∂ln D ∂ln r (the last by central differences of
        // the analytic ∂/∂ln D, step 10⁻⁴ in ln r: error ~10⁻⁸ of a term that weighs ≤ Δ²/16).
        let eps: f64 = 1.0e-4;
        let mut data = vec![[0.0; 4]; nd * nr];
        for i in 0..nd {
            let d = node(LOG2_D_MIN, BD, i);
            for j in 0..nr {
                let r = node(LOG2_R_MIN, BR, j);
                let (c, cd, cr) = key.solve(d, r);
                let (_, cd_hi, _) = key.solve(d, r * eps.exp());
                let (_, cd_lo, _) = key.solve(d, r * (-eps).exp());
                data[i * nr + j] = [c, cd, cr, (cd_hi - cd_lo) / (2.0 * eps)];
            }
        }
        // ln-derivative → derivative in the cell's position: d/du = (Δ/x) d/d ln x at a node
        // x, Δ the cell's width (Δ/x = 1/(2^bits + j) at the left node of cell j of an
        // octave, 1/(2^bits + j + 1) at the right one).
        let scale = |bits: u32, k: usize| {
            let per = 1usize << bits;
            let j = (k % per) as f64;
            (1.0 / (per as f64 + j), 1.0 / (per as f64 + j + 1.0))
        };
        let mut cells = vec![[0.0; 16]; CELLS];
        for i in 0..Self::ND {
            let (sd0, sd1) = scale(BD, i);
            for j in 0..Self::NR {
                let (sr0, sr1) = scale(BR, j);
                let at = |a: usize, b: usize| data[(i + a) * nr + j + b];
                let (sd, sr) = ([sd0, sd1], [sr0, sr1]);
                // g[a][b] = the data of corner (a, b) in the cell's coordinates.
                let mut g = [[[0.0; 4]; 2]; 2];
                for a in 0..2 {
                    for b in 0..2 {
                        let [c, cd, cr, cdr] = at(a, b);
                        g[a][b] = [c, cd * sd[a], cr * sr[b], cdr * sd[a] * sr[b]];
                    }
                }
                // Hermite in v for each u-datum (value, ∂u), then in u.
                let along_v = |q: usize, dq: usize, a: usize| {
                    hermite([g[a][0][q], g[a][1][q], g[a][0][dq], g[a][1][dq]])
                };
                let (v0, v1) = (along_v(0, 2, 0), along_v(0, 2, 1));
                let (du0, du1) = (along_v(1, 3, 0), along_v(1, 3, 1));
                let cell = &mut cells[i * Self::NR + j];
                for jj in 0..4 {
                    let a = hermite([v0[jj], v1[jj], du0[jj], du1[jj]]);
                    for ii in 0..4 {
                        cell[4 * ii + jj] = a[ii];
                    }
                }
            }
        }
        let cells: Box<[[f64; 16]; CELLS]> = cells
            .into_boxed_slice()
            .try_into()
            .unwrap_or_else(|_| unreachable!("CELLS cells"));
        Self { cells }
    }

    /// The cell index along one axis from the bits of a positive `f64` (its exponent and top
    /// mantissa bits, less those of the first node), whether it is inside, and the position
    /// u ∈ [0, 1) in the cell. 32-bit index arithmetic (an unsigned compare covers both ends),
    /// so that a loop over lanes vectorises with AVX2.
    #[inline(always)]
    fn axis(bits: u64, shift: u32, base: i64, n: usize, cell_bits: u32) -> (u32, bool, f64) {
        let raw = ((bits >> shift) as u32).wrapping_sub(base as u32);
        let inside = raw < n as u32;
        let k = raw.min(n as u32 - 1);
        let mant = bits & ((1u64 << 52) - 1);
        let one_u =
            f64::from_bits(0x3ff0_0000_0000_0000 | ((mant << cell_bits) & ((1u64 << 52) - 1)));
        (k, inside, one_u - 1.0)
    }

    /// The cells, for a loop to hold the reference.
    #[inline(always)]
    pub(crate) fn cells(&self) -> &[[f64; 16]; CELLS] {
        &self.cells
    }

    /// C* at diameter `d` (m) and slip `r` (m/s) > 0, and whether (d, r) is inside the table.
    /// Branch-free.
    #[cfg_attr(not(test), allow(dead_code))]
    #[inline(always)]
    pub(crate) fn eval(&self, d: f64, r: f64) -> (f64, bool) {
        let (k, u, v, inside) = Self::locate(d, r);
        (Self::interpolate(&self.cells, k, u, v), inside)
    }

    /// The cell of (d, r), the positions (u, v) in it and whether (d, r) is inside the table.
    #[inline(always)]
    pub(crate) fn locate(d: f64, r: f64) -> (u32, f64, f64, bool) {
        let (kd, in_d, u) = Self::axis(d.to_bits(), Self::SHIFT_D, Self::BASE_D, Self::ND, BD);
        let (kr, in_r, v) = Self::axis(r.to_bits(), Self::SHIFT_R, Self::BASE_R, Self::NR, BR);
        (
            (kd * Self::NR as u32 + kr).min(CELLS as u32 - 1),
            u,
            v,
            in_d & in_r,
        )
    }

    /// The bicubic of cell `k` of `cells` at (u, v).
    #[inline(always)]
    pub(crate) fn interpolate(cells: &[[f64; 16]; CELLS], k: u32, u: f64, v: f64) -> f64 {
        bicubic(&cells[(k as usize).min(CELLS - 1)], u, v)
    }
}

/// The bicubic Σ a_ij u^i v^j, index 4 i + j.
#[inline(always)]
fn bicubic(a: &[f64; 16], u: f64, v: f64) -> f64 {
    let row = |i: usize| a[4 * i] + v * (a[4 * i + 1] + v * (a[4 * i + 2] + v * a[4 * i + 3]));
    row(0) + u * (row(1) + u * (row(2) + u * row(3)))
}

/// Lowest local air density (kg/m³) the [`DensityTable`] serves (excluded).
pub(crate) const RHO_LO: f64 = 0.8;
/// Its highest (included).
pub(crate) const RHO_HI: f64 = 1.5;
/// The band in q = 1/ρ_a (m³/kg): [1/[`RHO_HI`], 1/[`RHO_LO`]).
const Q_LO: f64 = 1.0 / RHO_HI;
const Q_HI: f64 = 1.0 / RHO_LO;
/// Cells of the band, equal in q.
pub(crate) const RHO_CELLS: usize = 7;
/// Their width in q (m³/kg).
const Q_STEP: f64 = (Q_HI - Q_LO) / RHO_CELLS as f64;
/// Nodes in q: the band's and one beyond each end, for the cubic's four-node stencil.
pub(crate) const RHO_NODES: usize = RHO_CELLS + 3;

/// Node `m` in q = 1/ρ_a (m³/kg): node 1 is [`Q_LO`].
fn q_node(m: usize) -> f64 {
    Q_LO + (m as f64 - 1.0) * Q_STEP
}

/// The cells of a [`DensityTable`]: per cell of (D, r), the bicubics of the [`RHO_NODES`]
/// nodes in ρ_a.
pub(crate) type DensityCells = [[[f64; 16]; RHO_NODES]; cells(BD, BR)];

/// C* (D, r_eff, ρ_a) for air of a local density [`RHO_LO`] < ρ_a ≤ [`RHO_HI`]: the law
/// depends on ρ_a through Re_r = (ρ_a/μ) D r and the deformation's We/Re² = μ²/(σ ρ_a D), so
/// with r_eff = r ρ_a/ρ_bg (the background's Re_r) ρ_a enters only the deformation, through
/// We/Re² ∝ q = 1/ρ_a — linearly in the factor 1 + 2.632 Re² We/(24 Re²) at a given Re. The
/// third axis is therefore q: per node q_m, a [`SlipTable`] in (D, r_eff) for air of density
/// 1/q_m ([`RHO_CELLS`] equal cells of q over the band); between them the cubic Lagrange
/// interpolant of the four nearest nodes (two on each side). Stored cell-major, so that a
/// lookup reads four adjacent 128-byte cells.
pub(crate) struct DensityTable {
    cells: Box<DensityCells>,
}

impl DensityTable {
    /// Builds the table for `key` (the background's key).
    fn new(key: &Key) -> Self {
        let nodes: Vec<SlipTable> = (0..RHO_NODES)
            .map(|m| SlipTable::new(&key.at_density(q_node(m))))
            .collect();
        let mut cells = vec![[[0.0; 16]; RHO_NODES]; cells(BD, BR)];
        for (k, cell) in cells.iter_mut().enumerate() {
            for (m, t) in nodes.iter().enumerate() {
                cell[m] = t.cells[k];
            }
        }
        let cells: Box<DensityCells> = cells
            .into_boxed_slice()
            .try_into()
            .unwrap_or_else(|_| unreachable!("cells(BD, BR) cells"));
        Self { cells }
    }

    /// The cells, for a loop to hold the reference.
    #[inline(always)]
    pub(crate) fn cells(&self) -> &DensityCells {
        &self.cells
    }

    /// The cell in q of a local density `rho`, the position x ∈ [0, 1) in it, and whether
    /// `rho` is in the band (false for NaN). Branch-free.
    #[inline(always)]
    pub(crate) fn locate_rho(rho: f64) -> (u32, f64, bool) {
        let q = 1.0 / rho;
        let t = (q - Q_LO) * (1.0 / Q_STEP);
        let inside = (Q_LO..Q_HI).contains(&q);
        let k = (t as i32).clamp(0, RHO_CELLS as i32 - 1);
        (k as u32, t - k as f64, inside)
    }

    /// C* at cell `k` of (D, r_eff), positions (u, v), cell `kr` in q and position `x` in it:
    /// the cubic through nodes kr .. kr + 3 (x = 0 at node kr + 1).
    #[inline(always)]
    pub(crate) fn interpolate(
        cells: &DensityCells,
        k: u32,
        u: f64,
        v: f64,
        kr: u32,
        x: f64,
    ) -> f64 {
        let a = &cells[(k as usize).min(cells.len() - 1)];
        let m = (kr as usize).min(RHO_CELLS - 1);
        let p = |j: usize| bicubic(&a[m + j], u, v);
        let (xm, x1, x2) = (x + 1.0, x - 1.0, x - 2.0);
        let w0 = -(x * x1 * x2) * (1.0 / 6.0);
        let w1 = xm * x1 * x2 * 0.5;
        let w2 = -(xm * x * x2) * 0.5;
        let w3 = xm * x * x1 * (1.0 / 6.0);
        w0 * p(0) + w1 * p(1) + w2 * p(2) + w3 * p(3)
    }

    /// C* at diameter `d` (m), r_eff = r ρ_a/ρ_bg (m/s) and local density `rho` (kg/m³), and
    /// whether the point is inside the table.
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) fn eval(&self, d: f64, r_eff: f64, rho: f64) -> (f64, bool) {
        let (k, u, v, inside) = SlipTable::locate(d, r_eff);
        let (kr, x, in_rho) = Self::locate_rho(rho);
        (
            Self::interpolate(&self.cells, k, u, v, kr, x),
            inside & in_rho,
        )
    }
}

/// The tables of one step: the background air's [`SlipTable`] and, built on first use by air
/// with a local density, the [`DensityTable`].
pub(crate) struct SlipTables {
    key: Key,
    /// The background air's table.
    pub(crate) bg: SlipTable,
    density: OnceLock<DensityTable>,
}

impl SlipTables {
    fn new(key: &Key) -> Self {
        Self {
            key: *key,
            bg: SlipTable::new(key),
            density: OnceLock::new(),
        }
    }

    /// The table for local densities (built on the first call, some 90 ms).
    pub(crate) fn density(&self) -> &DensityTable {
        self.density.get_or_init(|| DensityTable::new(&self.key))
    }
}

impl SlipTable {
    /// The largest relative error of C* (hence of the slip ratio's h α C*, of the midpoint's
    /// drag rate α C* in uniform air, and of 1 − s/r) against the exact Newton solve of the
    /// deformed Morrison law, wherever the table is used. Asserted in
    /// `slip::tests::table_within_its_stated_bound`; its effect on 200 steps, in the integration
    /// test `table::spray_default_tracks_the_exact_deformed_morrison_law`.
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) const MAX_RELATIVE_ERROR: f64 = 1.0e-5;
}

/// Whether the drop of `d`, `r` may be looked up: We/Re² scale `w` = μ²/(σ ρ_a D) and
/// Re_r = β r give y(r) = Re_r² w / 24 < 1, so that the cap of the deformation cannot apply.
#[inline(always)]
pub(crate) fn below_cap(re_r: f64, w: f64) -> bool {
    re_r * re_r * w < 24.0
}

/// The tables built so far (most recent first), at most [`CACHE`].
static TABLES: LazyLock<Mutex<Cache>> = LazyLock::new(|| Mutex::new(Vec::new()));
/// Tables by key, most recent first.
type Cache = Vec<(Key, Arc<SlipTables>)>;
/// Tables kept.
const CACHE: usize = 4;

/// The table of a step of `dt` for `model` with `integ`, if the step uses one: the law is
/// [`Drag::spray_default`] and the integrator the exponential midpoint. Built on first use and
/// cached (process-wide, the last [`CACHE`] keys).
pub(crate) fn for_step<T: Real>(
    model: &Model<T>,
    integ: Integrator,
    c: &Consts<T>,
) -> Option<Arc<SlipTables>> {
    if integ != Integrator::ExponentialMidpoint {
        return None;
    }
    match model.law() {
        Drag::Deformed(d) if matches!(**d.sphere(), Drag::MorrisonTable) => {}
        _ => return None,
    }
    let key = Key::new(c);
    let mut tables = TABLES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(i) = tables.iter().position(|(k, _)| *k == key) {
        let t = tables.remove(i);
        let table = t.1.clone();
        tables.insert(0, t);
        return Some(table);
    }
    let table = Arc::new(SlipTables::new(&key));
    tables.insert(0, (key, table.clone()));
    tables.truncate(CACHE);
    Some(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Standard air and water at h = 0.5 ms (the bench's dt = 1 ms).
    fn key(h: f64) -> Key {
        let model = Model::<f64>::water_in_air(Drag::spray_default());
        Key::new(&Consts::new(&model, 2.0 * h))
    }

    /// The exact solve's C* with the capped law, as the Newton path computes it.
    fn exact(k: &Key, d: f64, r: f64) -> f64 {
        let law = crate::DeformedDrop::new(Morrison);
        let ha = k.h * k.ca / (d * d);
        let (beta, w) = (k.cb * d, k.cw / d);
        let s = newton_implicit(|re| law.cd_re(re, w), r, ha, beta);
        law.cd_re(beta * s, w).0
    }

    /// Largest relative error of C* over a log-spaced sweep of the range (and where the table is
    /// used: below the cap), with the (D, r) where it occurs.
    fn worst<const BD: u32, const BR: u32, const CELLS: usize>(
        k: &Key,
        t: &Table<BD, BR, CELLS>,
        n: usize,
    ) -> (f64, f64, f64) {
        let mut w = (0.0, 0.0, 0.0);
        for i in 0..n {
            let d = 2f64.powf(LOG2_D_MIN as f64 + D_OCTAVES as f64 * (i as f64 + 0.37) / n as f64);
            for j in 0..n {
                let r =
                    2f64.powf(LOG2_R_MIN as f64 + R_OCTAVES as f64 * (j as f64 + 0.61) / n as f64);
                if !below_cap(k.cb * d * r, k.cw / d) {
                    continue;
                }
                let (c, inside) = t.eval(d, r);
                assert!(inside);
                let e = (c / exact(k, d, r) - 1.0).abs();
                if e > w.0 {
                    w = (e, d, r);
                }
            }
        }
        w
    }

    /// The production table (8 cells per octave of D and of r) at half steps h = 0.05 ms to
    /// 50 ms: C* within [`SlipTable::MAX_RELATIVE_ERROR`] of the exact Newton solve of the
    /// deformed Morrison law over the whole range below the cap — a 400 × 400 log-spaced sweep,
    /// and every node, cell midpoint and both sides of every octave boundary of D at 9 r per
    /// octave (and the converse).
    #[test]
    fn table_within_its_stated_bound() {
        for h in [5e-5, 5e-4, 5e-3, 5e-2] {
            let k = key(h);
            let t = SlipTable::new(&k);
            let (mut e, _, _) = worst(&k, &t, 400);
            let grid = |lo: i32, oct: usize, bits: u32| {
                let mut x = Vec::new();
                for kk in 0..(oct << bits) {
                    let a = node(lo, bits, kk);
                    let b = node(lo, bits, kk + 1);
                    x.extend([a, a.next_up(), 0.5 * (a + b), b.next_down()]);
                }
                x
            };
            let (ds, rs) = (
                grid(LOG2_D_MIN, D_OCTAVES, BD),
                grid(LOG2_R_MIN, R_OCTAVES, BR),
            );
            let coarse = |lo: i32, oct: usize| {
                (0..oct * 9)
                    .map(|i| 2f64.powf(lo as f64 + (i as f64 + 0.5) / 9.0))
                    .collect::<Vec<_>>()
            };
            let (dc, rc) = (coarse(LOG2_D_MIN, D_OCTAVES), coarse(LOG2_R_MIN, R_OCTAVES));
            let pairs = ds
                .iter()
                .flat_map(|&d| rc.iter().map(move |&r| (d, r)))
                .chain(dc.iter().flat_map(|&d| rs.iter().map(move |&r| (d, r))));
            for (d, r) in pairs {
                if below_cap(k.cb * d * r, k.cw / d) {
                    let (c, inside) = t.eval(d, r);
                    assert!(inside, "D = {d:e}, r = {r:e}");
                    e = e.max((c / exact(&k, d, r) - 1.0).abs());
                }
            }
            println!("h = {h:e}: worst relative error of C* {e:e}");
            assert!(e <= SlipTable::MAX_RELATIVE_ERROR, "h = {h:e}: {e:e}");
        }
    }

    /// The exact solve's C* in air of local density `rho`, as the Newton path computes it (the
    /// scales of `AirSample`: ρ_a/μ = ρ_a · (1/μ), We/Re² D = (μ²/σ)/ρ_a).
    fn exact_at(c: &Consts<f64>, d: f64, r: f64, rho: f64) -> f64 {
        let law = crate::DeformedDrop::new(Morrison);
        let ha = c.dt * 0.5 * c.ca / (d * d);
        let (beta, w) = (rho * c.inv_mu * d, c.cw / rho / d);
        let s = newton_implicit(|re| law.cd_re(re, w), r, ha, beta);
        law.cd_re(beta * s, w).0
    }

    /// The density table at half steps h = 0.05 ms to 50 ms: C* within
    /// [`SlipTable::MAX_RELATIVE_ERROR`] of the exact Newton solve at local densities across the
    /// band 0.8–1.5 kg/m³ — every node, every quarter of every cell (in q = 1/ρ_a), the band's
    /// ends (and next to them) — over a 90 × 90 log-spaced sweep of (D, r) below the cap, with every
    /// octave boundary of D and of r at 9 points per octave of the other.
    #[test]
    fn density_table_within_its_stated_bound() {
        let model = Model::<f64>::water_in_air(Drag::spray_default());
        let mut rhos = vec![RHO_LO.next_up(), RHO_HI, RHO_HI.next_down()];
        for m in 0..RHO_CELLS * 4 {
            rhos.push(1.0 / (Q_LO + m as f64 * Q_STEP / 4.0));
        }
        let n = 90;
        let mut pairs = Vec::new();
        for i in 0..n {
            let d = 2f64.powf(LOG2_D_MIN as f64 + D_OCTAVES as f64 * (i as f64 + 0.37) / n as f64);
            for j in 0..n {
                let r =
                    2f64.powf(LOG2_R_MIN as f64 + R_OCTAVES as f64 * (j as f64 + 0.61) / n as f64);
                pairs.push((d, r));
            }
        }
        for e in 0..=D_OCTAVES as i32 {
            let d = 2f64.powi(LOG2_D_MIN + e);
            for j in 0..R_OCTAVES * 9 {
                let r = 2f64.powf(LOG2_R_MIN as f64 + (j as f64 + 0.5) / 9.0);
                pairs.extend([(d.next_down(), r), (d, r)]);
            }
        }
        for e in 0..=R_OCTAVES as i32 {
            let r = 2f64.powi(LOG2_R_MIN + e);
            for i in 0..D_OCTAVES * 9 {
                let d = 2f64.powf(LOG2_D_MIN as f64 + (i as f64 + 0.5) / 9.0);
                pairs.extend([(d, r.next_down()), (d, r)]);
            }
        }
        for h in [5e-5, 5e-4, 5e-3, 5e-2] {
            let c = Consts::new(&model, 2.0 * h);
            let k = Key::new(&c);
            let t = DensityTable::new(&k);
            let mut worst = (0.0, 0.0, 0.0, 0.0);
            let mut count = 0usize;
            for &rho in &rhos {
                for &(d, r) in &pairs {
                    let (bs, w) = (rho * c.inv_mu, c.cw / rho);
                    let r_eff = r * (bs / c.cb);
                    if !below_cap(bs * d * r, w / d) {
                        continue;
                    }
                    let (cs, inside) = t.eval(d, r_eff, rho);
                    if !inside {
                        continue;
                    }
                    count += 1;
                    let e = (cs / exact_at(&c, d, r, rho) - 1.0).abs();
                    if e > worst.0 {
                        worst = (e, d, r, rho);
                    }
                }
            }
            println!("h = {h:e}: {count} points, worst relative error of C* {worst:?}");
            assert!(count > rhos.len() * pairs.len() / 3);
            assert!(
                worst.0 <= SlipTable::MAX_RELATIVE_ERROR,
                "h = {h:e}: {worst:?}"
            );
        }
    }

    /// The band of the density table, and NaN outside it.
    #[test]
    fn density_band_is_reported() {
        for rho in [RHO_LO.next_up(), 1.0, 1.2, RHO_HI] {
            assert!(DensityTable::locate_rho(rho).2, "{rho}");
        }
        for rho in [
            RHO_LO,
            RHO_HI.next_up(),
            0.0,
            -1.0,
            2.0,
            f64::NAN,
            f64::INFINITY,
        ] {
            assert!(!DensityTable::locate_rho(rho).2, "{rho}");
        }
    }

    /// Outside its range the table says so (the step then takes the Newton path).
    #[test]
    fn outside_the_range_is_reported() {
        let k = key(5e-4);
        let t = SlipTable::new(&k);
        let (d0, d1) = (
            2f64.powi(LOG2_D_MIN),
            2f64.powi(LOG2_D_MIN + D_OCTAVES as i32),
        );
        let (r0, r1) = (
            2f64.powi(LOG2_R_MIN),
            2f64.powi(LOG2_R_MIN + R_OCTAVES as i32),
        );
        assert!(t.eval(d0, r0).1 && t.eval(d1.next_down(), r1.next_down()).1);
        for (d, r) in [
            (d0.next_down(), 1.0),
            (d1, 1.0),
            (1e-3, r0.next_down()),
            (1e-3, r1),
            (1e-3, 0.0),
            (0.0, 1.0),
            (1e-3, f64::NAN),
            (f64::NAN, 1.0),
            (1e-3, f64::INFINITY),
        ] {
            assert!(!t.eval(d, r).1, "D = {d:e}, r = {r:e}");
        }
    }

    /// Convergence as the table refines (printed; the production table is the 8 × 8 one).
    #[test]
    fn table_converges() {
        let k = key(5e-4);
        let e2 = worst(&k, &Table::<2, 2, { cells(2, 2) }>::new(&k), 300);
        let e3 = worst(&k, &Table::<3, 3, { cells(3, 3) }>::new(&k), 300);
        let e4 = worst(&k, &Table::<4, 4, { cells(4, 4) }>::new(&k), 300);
        let e34 = worst(&k, &Table::<3, 4, { cells(3, 4) }>::new(&k), 300);
        let e43 = worst(&k, &Table::<4, 3, { cells(4, 3) }>::new(&k), 300);
        println!("4 cells/octave: {e2:?}\n8: {e3:?}\n16: {e4:?}\n3,4: {e34:?}\n4,3: {e43:?}");
        let t = Table::<3, 3, { cells(3, 3) }>::new(&k);
        for i in 0..D_OCTAVES {
            let mut line = format!("D 2^{:>3}:", LOG2_D_MIN + i as i32);
            for j in 0..R_OCTAVES {
                let mut e: f64 = 0.0;
                for a in 0..20 {
                    for b in 0..20 {
                        let d = 2f64.powf(LOG2_D_MIN as f64 + i as f64 + (a as f64 + 0.37) / 20.0);
                        let r = 2f64.powf(LOG2_R_MIN as f64 + j as f64 + (b as f64 + 0.61) / 20.0);
                        if below_cap(k.cb * d * r, k.cw / d) {
                            e = e.max((t.eval(d, r).0 / exact(&k, d, r) - 1.0).abs());
                        }
                    }
                }
                line += &format!(" {:>4.1}", if e > 0.0 { e.log10() } else { 0.0 });
            }
            println!("{line}");
        }
    }
}
