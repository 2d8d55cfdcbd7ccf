//! Linear solvers for the pressure Poisson equation and implicit diffusion, behind one trait.
//!
//! * [`GaussSeidel`]: Stam's fixed-count relaxation (Stam 1999 / 2003 use 20 sweeps), here in
//!   red-black order so that it runs in parallel; same asymptotic rate as lexicographic order
//!   for the 7-point stencil.
//! * [`MicCg`]: conjugate gradient preconditioned with modified incomplete Cholesky MIC(0)
//!   (Bridson 2015, *Fluid Simulation for Computer Graphics*, §5.4; τ = 0.97, σ = 0.25).
//! * [`MgPcg`]: conjugate gradient preconditioned with one geometric multigrid V-cycle
//!   (cell-centred, piecewise-constant transfer, rediscretised coarse operators, red-black
//!   Gauss–Seidel smoothing, symmetric, as in McAdams, Sifakis & Teran 2010).
//!
//! Each reports its iterations and the final relative residual `‖b − A x‖₂ / ‖b‖₂`.

use rayon::prelude::*;

use crate::stencil::{
    COUPLED_MASK, DIRICHLET_SHIFT, INACTIVE, Op, Stencil, apply, diag_count, dot, relax_colour,
    remove_mean, residual,
};

/// What a solve did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolveStats {
    /// Iterations (CG iterations, or Gauss–Seidel sweeps).
    pub iterations: usize,
    /// `‖b − A x₀‖₂ / ‖b‖₂` before the first iteration (dimensionless).
    pub initial_relative_residual: f64,
    /// `‖b − A x‖₂ / ‖b‖₂` at the end, recomputed from the solution (dimensionless).
    pub relative_residual: f64,
    /// Whether `relative_residual ≤ tolerance` was reached.
    pub converged: bool,
}

/// A solver for `A x = b` with `A` a [`Stencil`].
pub trait LinearSolver: Send + Sync {
    /// Short name for reports (`"GS-20"`, `"MICCG"`, `"MGPCG"`).
    fn name(&self) -> String;
    /// Solve `A x = b` starting from the `x` given (a warm start), until
    /// `‖b − A x‖₂ ≤ tolerance·‖b‖₂` or `max_iterations`. A fixed-count solver ignores the
    /// tolerance. For a singular operator the mean of `b` over active cells is removed first.
    fn solve(
        &mut self,
        a: &Stencil,
        b: &[f64],
        x: &mut [f64],
        tolerance: f64,
        max_iterations: usize,
    ) -> SolveStats;
}

/// Which solver to build (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverKind {
    /// Stam's fixed number of Gauss–Seidel sweeps (the paper's baseline uses 20).
    GaussSeidel {
        /// Sweeps per solve.
        sweeps: usize,
    },
    /// MIC(0)-preconditioned conjugate gradient (serial triangular solves).
    MicCg,
    /// Multigrid-preconditioned conjugate gradient (the fast one).
    MgPcg,
}

impl SolverKind {
    /// A boxed solver of this kind.
    pub fn build(self) -> Box<dyn LinearSolver> {
        match self {
            SolverKind::GaussSeidel { sweeps } => Box::new(GaussSeidel { sweeps }),
            SolverKind::MicCg => Box::new(MicCg::default()),
            SolverKind::MgPcg => Box::new(MgPcg::default()),
        }
    }
}

fn norm(x: &[f64]) -> f64 {
    dot(x, x).sqrt()
}

fn prepare_rhs(a: &Stencil, b: &[f64]) -> Vec<f64> {
    let mut bb = b.to_vec();
    for (v, f) in bb.iter_mut().zip(&a.flags) {
        if f & INACTIVE != 0 {
            *v = 0.0;
        }
    }
    if a.singular {
        remove_mean(&a.flags, &mut bb);
    }
    bb
}

fn relative_residual(a: &Stencil, b: &[f64], x: &[f64], scratch: &mut [f64], bnorm: f64) -> f64 {
    a.residual(b, x, scratch);
    if bnorm > 0.0 {
        norm(scratch) / bnorm
    } else {
        norm(scratch)
    }
}

/// Stam's fixed-count Gauss–Seidel (red-black order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GaussSeidel {
    /// Sweeps per solve (20 in Stam's code and the paper's baseline).
    pub sweeps: usize,
}

impl LinearSolver for GaussSeidel {
    fn name(&self) -> String {
        format!("GS-{}", self.sweeps)
    }

    fn solve(
        &mut self,
        a: &Stencil,
        b: &[f64],
        x: &mut [f64],
        tolerance: f64,
        _max_iterations: usize,
    ) -> SolveStats {
        let b = prepare_rhs(a, b);
        let bnorm = norm(&b);
        let mut tmp = vec![0.0; x.len()];
        let r0 = relative_residual(a, &b, x, &mut tmp, bnorm);
        let op = a.op();
        let mut xv = x.to_vec();
        for _ in 0..self.sweeps {
            relax_colour(op, &b, &xv, &mut tmp, 0);
            std::mem::swap(&mut xv, &mut tmp);
            relax_colour(op, &b, &xv, &mut tmp, 1);
            std::mem::swap(&mut xv, &mut tmp);
        }
        if a.singular {
            remove_mean(&a.flags, &mut xv);
        }
        x.copy_from_slice(&xv);
        let r = relative_residual(a, &b, x, &mut tmp, bnorm);
        SolveStats {
            iterations: self.sweeps,
            initial_relative_residual: r0,
            relative_residual: r,
            converged: r <= tolerance,
        }
    }
}

/// Vectors reused by [`pcg`] from one solve to the next (no page faults from fresh large
/// allocations every step).
#[derive(Debug, Clone, Default)]
struct Workspace {
    b: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    q: Vec<f64>,
    p: Vec<f64>,
}

impl Workspace {
    fn ensure(&mut self, n: usize) {
        for v in [
            &mut self.b,
            &mut self.r,
            &mut self.z,
            &mut self.q,
            &mut self.p,
        ] {
            if v.len() != n {
                *v = vec![0.0; n];
            }
        }
    }
}

/// A preconditioner `z = M⁻¹ r` for [`pcg`].
trait Preconditioner {
    fn prepare(&mut self, a: &Stencil);
    fn apply(&mut self, a: &Stencil, r: &[f64], z: &mut [f64]);
}

/// Preconditioned conjugate gradient (Saad 2003, Alg. 9.1) with a warm start.
fn pcg<P: Preconditioner>(
    pre: &mut P,
    ws: &mut Workspace,
    a: &Stencil,
    b_in: &[f64],
    x: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
) -> SolveStats {
    let n = x.len();
    ws.ensure(n);
    let Workspace { b, r, z, q, p } = ws;
    b.par_chunks_mut(8192)
        .zip(b_in.par_chunks(8192))
        .zip(a.flags.par_chunks(8192))
        .for_each(|((d, s), f)| {
            for l in 0..d.len() {
                d[l] = if f[l] & INACTIVE != 0 { 0.0 } else { s[l] };
            }
        });
    if a.singular {
        remove_mean(&a.flags, b);
    }
    let bnorm = norm(b);
    if bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return SolveStats {
            iterations: 0,
            initial_relative_residual: 0.0,
            relative_residual: 0.0,
            converged: true,
        };
    }
    for (v, f) in x.iter_mut().zip(&a.flags) {
        if f & INACTIVE != 0 || !v.is_finite() {
            *v = 0.0;
        }
    }
    pre.prepare(a);
    a.residual(b, x, r);
    if a.singular {
        remove_mean(&a.flags, r);
    }
    let r0 = norm(r) / bnorm;
    let mut it = 0;
    if r0 > tolerance {
        pre.apply(a, r, z);
        if a.singular {
            remove_mean(&a.flags, z);
        }
        p.copy_from_slice(z);
        let mut rz = dot(r, z);
        while it < max_iterations {
            it += 1;
            a.apply(p, q);
            let pq = dot(p, q);
            if pq <= 0.0 || !pq.is_finite() {
                break;
            }
            let alpha = rz / pq;
            let rr: f64 = x
                .par_chunks_mut(8192)
                .zip(r.par_chunks_mut(8192))
                .zip(p.par_chunks(8192).zip(q.par_chunks(8192)))
                .map(|((xs, rs), (ps, qs))| {
                    let mut s = 0.0;
                    for l in 0..xs.len() {
                        xs[l] += alpha * ps[l];
                        rs[l] -= alpha * qs[l];
                        s += rs[l] * rs[l];
                    }
                    s
                })
                .sum();
            if rr.sqrt() / bnorm <= tolerance {
                break;
            }
            pre.apply(a, r, z);
            if a.singular {
                remove_mean(&a.flags, z);
            }
            let rz_new = dot(r, z);
            let beta = rz_new / rz;
            rz = rz_new;
            p.par_chunks_mut(8192)
                .zip(z.par_chunks(8192))
                .for_each(|(ps, zs)| {
                    for l in 0..ps.len() {
                        ps[l] = zs[l] + beta * ps[l];
                    }
                });
        }
    }
    if a.singular {
        remove_mean(&a.flags, x);
    }
    let res_true = relative_residual(a, b, x, r, bnorm);
    SolveStats {
        iterations: it,
        initial_relative_residual: r0,
        relative_residual: res_true,
        converged: res_true <= tolerance * 1.0001,
    }
}

/// Conjugate gradient with a diagonal (Jacobi) preconditioner: cheap iterations, for
/// well-conditioned systems such as implicit diffusion with `ν Δt / h² ≪ 1`.
#[derive(Debug, Clone, Default)]
pub struct JacobiCg {
    ws: Workspace,
}

/// The diagonal preconditioner of [`JacobiCg`].
#[derive(Debug, Clone, Copy, Default)]
struct Jacobi;

impl Preconditioner for Jacobi {
    fn prepare(&mut self, _a: &Stencil) {}

    fn apply(&mut self, a: &Stencil, r: &[f64], z: &mut [f64]) {
        let (s, c) = (a.shift, a.coef);
        z.par_chunks_mut(8192)
            .zip(r.par_chunks(8192))
            .zip(a.flags.par_chunks(8192))
            .for_each(|((zs, rs), fs)| {
                for l in 0..zs.len() {
                    let f = fs[l];
                    let d = s + c * diag_count(f);
                    zs[l] = if f & INACTIVE != 0 || d == 0.0 {
                        0.0
                    } else {
                        rs[l] / d
                    };
                }
            });
    }
}

impl LinearSolver for JacobiCg {
    fn name(&self) -> String {
        "JCG".into()
    }

    fn solve(
        &mut self,
        a: &Stencil,
        b: &[f64],
        x: &mut [f64],
        tolerance: f64,
        max_iterations: usize,
    ) -> SolveStats {
        pcg(
            &mut Jacobi,
            &mut self.ws,
            a,
            b,
            x,
            tolerance,
            max_iterations,
        )
    }
}

/// Conjugate gradient with a MIC(0) preconditioner (Bridson 2015, Fig. 5.7–5.8).
///
/// The triangular solves are sequential (one core); couplings across periodic edges are kept
/// in `A` but dropped from the factor.
#[derive(Debug, Clone, Default)]
pub struct MicCg {
    generation: u64,
    coef: f64,
    shift: f64,
    /// `1 / sqrt(e_i)` of the factor.
    precon: Vec<f64>,
    q: Vec<f64>,
    ws: Workspace,
}

impl MicCg {
    const TAU: f64 = 0.97;
    const SIGMA: f64 = 0.25;
}

/// Coupling coefficient to the +axis neighbour inside the box (0 across a periodic wrap).
#[inline(always)]
fn aplus(a: Op<'_>, idx: usize, c: usize, n: usize, bit: u16) -> f64 {
    if c + 1 < n && a.flags[idx] & bit != 0 {
        -a.coef
    } else {
        0.0
    }
}

impl Preconditioner for MicCg {
    fn prepare(&mut self, a: &Stencil) {
        if self.generation == a.generation && self.coef == a.coef && self.shift == a.shift {
            return;
        }
        let op = a.op();
        let [nx, ny, nz] = a.dims;
        let (sy, sz) = (nx, nx * ny);
        let mut pc = vec![0.0; nx * ny * nz];
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let idx = i + sy * j + sz * k;
                    let f = a.flags[idx];
                    if f & INACTIVE != 0 {
                        continue;
                    }
                    let adiag = a.shift + a.coef * diag_count(f);
                    let mut e = adiag;
                    if i > 0 {
                        let m = idx - 1;
                        let ai = aplus(op, m, i - 1, nx, 2);
                        let aj = aplus(op, m, j, ny, 8);
                        let ak = aplus(op, m, k, nz, 32);
                        e -= (ai * pc[m]).powi(2) + Self::TAU * ai * (aj + ak) * pc[m] * pc[m];
                    }
                    if j > 0 {
                        let m = idx - sy;
                        let ai = aplus(op, m, i, nx, 2);
                        let aj = aplus(op, m, j - 1, ny, 8);
                        let ak = aplus(op, m, k, nz, 32);
                        e -= (aj * pc[m]).powi(2) + Self::TAU * aj * (ai + ak) * pc[m] * pc[m];
                    }
                    if k > 0 {
                        let m = idx - sz;
                        let ai = aplus(op, m, i, nx, 2);
                        let aj = aplus(op, m, j, ny, 8);
                        let ak = aplus(op, m, k - 1, nz, 32);
                        e -= (ak * pc[m]).powi(2) + Self::TAU * ak * (ai + aj) * pc[m] * pc[m];
                    }
                    if e < Self::SIGMA * adiag {
                        e = adiag;
                    }
                    pc[idx] = if e > 0.0 { 1.0 / e.sqrt() } else { 0.0 };
                }
            }
        }
        self.precon = pc;
        self.q = vec![0.0; nx * ny * nz];
        self.generation = a.generation;
        self.coef = a.coef;
        self.shift = a.shift;
    }

    fn apply(&mut self, a: &Stencil, r: &[f64], z: &mut [f64]) {
        let op = a.op();
        let [nx, ny, nz] = a.dims;
        let (sy, sz) = (nx, nx * ny);
        let pc = &self.precon;
        let q = &mut self.q;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let idx = i + sy * j + sz * k;
                    if a.flags[idx] & INACTIVE != 0 {
                        q[idx] = 0.0;
                        continue;
                    }
                    let mut t = r[idx];
                    if i > 0 {
                        let m = idx - 1;
                        t -= aplus(op, m, i - 1, nx, 2) * pc[m] * q[m];
                    }
                    if j > 0 {
                        let m = idx - sy;
                        t -= aplus(op, m, j - 1, ny, 8) * pc[m] * q[m];
                    }
                    if k > 0 {
                        let m = idx - sz;
                        t -= aplus(op, m, k - 1, nz, 32) * pc[m] * q[m];
                    }
                    q[idx] = t * pc[idx];
                }
            }
        }
        for k in (0..nz).rev() {
            for j in (0..ny).rev() {
                for i in (0..nx).rev() {
                    let idx = i + sy * j + sz * k;
                    if a.flags[idx] & INACTIVE != 0 {
                        z[idx] = 0.0;
                        continue;
                    }
                    let mut t = q[idx];
                    let p = pc[idx];
                    if i + 1 < nx {
                        t -= aplus(op, idx, i, nx, 2) * p * z[idx + 1];
                    }
                    if j + 1 < ny {
                        t -= aplus(op, idx, j, ny, 8) * p * z[idx + sy];
                    }
                    if k + 1 < nz {
                        t -= aplus(op, idx, k, nz, 32) * p * z[idx + sz];
                    }
                    z[idx] = t * p;
                }
            }
        }
    }
}

impl LinearSolver for MicCg {
    fn name(&self) -> String {
        "MICCG".into()
    }

    fn solve(
        &mut self,
        a: &Stencil,
        b: &[f64],
        x: &mut [f64],
        tolerance: f64,
        max_iterations: usize,
    ) -> SolveStats {
        let mut ws = std::mem::take(&mut self.ws);
        let s = pcg(self, &mut ws, a, b, x, tolerance, max_iterations);
        self.ws = ws;
        s
    }
}

/// One level of the multigrid hierarchy.
#[derive(Debug, Clone)]
struct Level {
    dims: [usize; 3],
    flags: Vec<u16>,
    /// Coupling scale relative to the finest level: `4^-l` (h doubles per level).
    scale: f64,
    /// Coarsened axes (for the restriction weight and the child pattern).
    coarsened: [bool; 3],
    x: Vec<f64>,
    b: Vec<f64>,
    r: Vec<f64>,
    tmp: Vec<f64>,
}

impl Level {
    fn new(dims: [usize; 3], flags: Vec<u16>, scale: f64) -> Self {
        let n = dims[0] * dims[1] * dims[2];
        Self {
            dims,
            flags,
            scale,
            coarsened: [false; 3],
            x: vec![0.0; n],
            b: vec![0.0; n],
            r: vec![0.0; n],
            tmp: vec![0.0; n],
        }
    }

    fn sweep(&mut self, shift: f64, coef: f64, order: [usize; 2]) {
        for c in order {
            let op = Op {
                dims: self.dims,
                flags: &self.flags,
                shift,
                coef: coef * self.scale,
            };
            relax_colour(op, &self.b, &self.x, &mut self.tmp, c);
            std::mem::swap(&mut self.x, &mut self.tmp);
        }
    }
}

/// Build the next coarser level, or `None` when the level is small enough to be the coarsest.
fn coarsen(fine: &Level, periodic: [bool; 3]) -> Option<Level> {
    let n = fine.dims;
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
                let f = fine.flags[i + n[0] * (j + n[1] * k)];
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
    let mut l = Level::new(c, flags, fine.scale * 0.25);
    l.coarsened = coarsened;
    Some(l)
}

/// Conjugate gradient preconditioned by a geometric multigrid V-cycle.
#[derive(Debug, Clone, Default)]
pub struct MgPcg {
    generation: u64,
    levels: Vec<Level>,
    /// Red-black sweeps before and after the coarse correction on each level (0 = default 1).
    pub smoothing: usize,
    /// Symmetric sweep pairs on the coarsest level (default 40).
    pub coarse_sweeps: usize,
    shift: f64,
    coef: f64,
    singular: bool,
    periodic: [bool; 3],
    ws: Workspace,
}

impl MgPcg {
    /// Number of levels of the current hierarchy (0 before the first solve).
    pub fn levels(&self) -> usize {
        self.levels.len()
    }

    fn vcycle(&mut self, l: usize) {
        let (shift, coef) = (self.shift, self.coef);
        let nu = if self.smoothing == 0 {
            2
        } else {
            self.smoothing
        };
        if l + 1 == self.levels.len() {
            let sweeps = if self.coarse_sweeps == 0 {
                40
            } else {
                self.coarse_sweeps
            };
            let lev = &mut self.levels[l];
            lev.x.iter_mut().for_each(|v| *v = 0.0);
            for _ in 0..sweeps {
                lev.sweep(shift, coef, [0, 1]);
            }
            for _ in 0..sweeps {
                lev.sweep(shift, coef, [1, 0]);
            }
            if self.singular {
                remove_mean(&lev.flags, &mut lev.x);
            }
            return;
        }
        {
            let lev = &mut self.levels[l];
            lev.x.iter_mut().for_each(|v| *v = 0.0);
            for _ in 0..nu {
                lev.sweep(shift, coef, [0, 1]);
            }
            let op = Op {
                dims: lev.dims,
                flags: &lev.flags,
                shift,
                coef: coef * lev.scale,
            };
            residual(op, &lev.b, &lev.x, &mut lev.r);
        }
        {
            let (f, c) = self.levels.split_at_mut(l + 1);
            let (fine, coarse) = (&f[l], &mut c[0]);
            restrict(fine, coarse);
        }
        self.vcycle(l + 1);
        {
            let (f, c) = self.levels.split_at_mut(l + 1);
            prolong_add(&c[0], &mut f[l]);
        }
        let lev = &mut self.levels[l];
        for _ in 0..nu {
            lev.sweep(shift, coef, [1, 0]);
        }
    }
}

/// `coarse.b = (1/children) Σ fine.r` over each coarse cell's children.
fn restrict(fine: &Level, coarse: &mut Level) {
    let cz = coarse.coarsened;
    let nchild = cz.iter().filter(|&&c| c).count();
    let w = 1.0 / (1usize << nchild) as f64;
    let fd = fine.dims;
    let cdims = coarse.dims;
    let r = &fine.r;
    let cflags = &coarse.flags;
    crate::stencil::par_cells(cdims, &mut coarse.b, |id, i, j, k| {
        if cflags[id] & INACTIVE != 0 {
            return 0.0;
        }
        let mut s = 0.0;
        let rng = |c: usize, a: usize| {
            if cz[a] {
                (2 * c)..(2 * c + 2).min(fd[a])
            } else {
                c..c + 1
            }
        };
        for fk in rng(k, 2) {
            for fj in rng(j, 1) {
                for fi in rng(i, 0) {
                    s += r[fi + fd[0] * (fj + fd[1] * fk)];
                }
            }
        }
        s * w
    });
}

/// `fine.x += P coarse.x` (piecewise-constant prolongation).
fn prolong_add(coarse: &Level, fine: &mut Level) {
    let cz = coarse.coarsened;
    let cd = coarse.dims;
    let xc = &coarse.x;
    let flags = &fine.flags;
    let dims = fine.dims;
    let slab = dims[0] * dims[1];
    fine.x
        .par_chunks_mut(slab)
        .with_min_len(crate::stencil::min_slabs(slab))
        .enumerate()
        .for_each(|(k, xs)| {
            let ck = if cz[2] { k / 2 } else { k };
            for j in 0..dims[1] {
                let cj = if cz[1] { j / 2 } else { j };
                for i in 0..dims[0] {
                    let idx = i + dims[0] * j;
                    if flags[idx + k * slab] & INACTIVE != 0 {
                        continue;
                    }
                    let ci = if cz[0] { i / 2 } else { i };
                    xs[idx] += xc[ci + cd[0] * (cj + cd[1] * ck)];
                }
            }
        });
}

impl Preconditioner for MgPcg {
    fn prepare(&mut self, a: &Stencil) {
        self.shift = a.shift;
        self.coef = a.coef;
        self.singular = a.singular;
        if self.generation == a.generation && !self.levels.is_empty() {
            return;
        }
        self.periodic = a.periodic;
        let mut levels = vec![Level::new(a.dims, a.flags.clone(), 1.0)];
        while let Some(c) = coarsen(levels.last().expect("non-empty"), a.periodic) {
            levels.push(c);
        }
        self.levels = levels;
        self.generation = a.generation;
    }

    fn apply(&mut self, _a: &Stencil, r: &[f64], z: &mut [f64]) {
        self.levels[0].b.copy_from_slice(r);
        self.vcycle(0);
        z.copy_from_slice(&self.levels[0].x);
    }
}

impl LinearSolver for MgPcg {
    fn name(&self) -> String {
        "MGPCG".into()
    }

    fn solve(
        &mut self,
        a: &Stencil,
        b: &[f64],
        x: &mut [f64],
        tolerance: f64,
        max_iterations: usize,
    ) -> SolveStats {
        let mut ws = std::mem::take(&mut self.ws);
        let s = pcg(self, &mut ws, a, b, x, tolerance, max_iterations);
        self.ws = ws;
        s
    }
}

/// Evaluate `y = A x` for a [`Stencil`] (re-exported for tests and for users building their own
/// solvers).
pub fn apply_operator(a: &Stencil, x: &[f64], y: &mut [f64]) {
    apply(a.op(), x, y);
}
