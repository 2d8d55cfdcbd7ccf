//! Divergence-free SPH (DFSPH): the incompressible pressure solver of Bender & Koschier,
//! selectable beside the weakly compressible one with [`PressureSolver::Dfsph`].
//!
//! # Sources
//!
//! * J. Bender, D. Koschier (2015), "Divergence-free smoothed particle hydrodynamics",
//!   *Proc. ACM SIGGRAPH/Eurographics Symposium on Computer Animation* (SCA), 147–155,
//!   doi:10.1145/2786784.2786796 (Algorithms 1–3, Eqs. 8–9 for α_i).
//! * J. Bender, D. Koschier (2017), "Divergence-free SPH for incompressible and viscous
//!   fluids", *IEEE Trans. Vis. Comput. Graph.* 23(3):1193–1206,
//!   doi:10.1109/TVCG.2016.2578335 (the same two solvers, warm start, CFL step).
//! * The boundary: Akinci et al. (2012), "Versatile rigid-fluid coupling for incompressible
//!   SPH", *ACM TOG* 31(4):62, with the boundary particle's pressure mirrored from the fluid
//!   particle, `p_k = p_i`, `ρ_k = ρ_i` (Koschier, Bender, Solenthaler & Teschner 2019,
//!   "Smoothed particle hydrodynamics techniques for the physics based simulation of fluids
//!   and solids", Eurographics tutorial, Sect. 5.1).
//!
//! # The step
//!
//! DFSPH sums its own density with the spiky kernel `W_s = c (h − r)³` (Müller et al. 2003;
//! c renormalised on the lattice like the crate's poly6) and uses its exact gradient ∇W_s in
//! every sum below, so that the predicted density is the first-order change of the summed one
//! (see [`spiky`] for what the crate's poly6 density did instead). [`Solver::densities`]
//! returns this density with DFSPH; the classes of Eqs. (1)–(3) stay on the poly6 density.
//!
//! With κ_i = p_i/ρ_i (m²/s²; p in Pa, ρ in kg/m³) the pressure acceleration is the crate's
//! symmetric form, `a_i = −Σ_j m (κ_i/ρ_i + κ_j/ρ_j) ∇W_ij − Σ_k ψ_k (2 κ_i/ρ_i) ∇W_ik`
//! (boundary particles k with the Akinci weights ψ_k in kg). The density rate is `Dρ_i/Dt = Σ_j m (u_i − u_j)·∇W_ij + Σ_k ψ_k u_i·∇W_ik` (static walls), 1/s × kg/m³.
//! Changing κ_i alone changes Dρ_i/Dt by `−Δt κ_i/α_i` with the factor of Bender & Koschier
//! (2015, Eq. 9; here with the mirrored wall term, so that it is the exact diagonal)
//!
//! `α_i = ρ_i / ((Σ_j m∇W_ij + Σ_k ψ_k∇W_ik)·(Σ_j m∇W_ij + 2Σ_k ψ_k∇W_ik) + Σ_j |m∇W_ij|²)`,
//! m⁵/kg in 3D (m⁴/kg in 2D).
//!
//! One step from t to t + Δt (2015, Algorithm 1; the divergence solve at the end of the step,
//! after the new neighbourhood, so the committed state is divergence-free):
//!
//! 1. `Δt = C_cfl h / max(v_max, U)` (the CFL condition on the flow speed, U the declared
//!    [`SolverParams::max_speed`] as a floor; no sound speed), also bounded by the viscous
//!    and force limits of [`StepLimits`](super::StepLimits) and `max_dt`;
//! 2. `u* = u + Δt a_np` with the non-pressure acceleration a_np of the WCSPH force loop
//!    (viscosity, walls, gravity, air drag) at zero pressure;
//! 3. the **constant-density solver** (2015, Algorithm 3): repeat `ρ*_i = ρ_i + Δt Dρ_i/Dt(u*)`,
//!    `κ_i += α_i max(ρ*_i − ρ0, 0)/Δt²`, `u*` corrected by the change of κ, until the
//!    average compression `⟨max(ρ*_i − ρ0, 0)⟩/ρ0 ≤ η_ρ` (at least 2, at most 100 iterations;
//!    κ from zero, or from the previous step's with [`DfsphParams::warm_start`]);
//! 4. drift `x += Δt u*`, then the leak guard, sinks, domain exits and emitters of the WCSPH
//!    step (shared code), the neighbour search and the summed densities;
//! 5. the **divergence-free solver** (2015, Algorithm 2): repeat
//!    `κ^v_i += α_i max(Dρ_i/Dt, 0)/Δt`, `u` corrected, until
//!    `⟨max(Dρ_i/Dt, 0)⟩ Δt/ρ0 ≤ η_v` (at least 1, at most 100 iterations); a particle with
//!    fewer than 7 (2D) or 20 (3D) neighbours does not enter (its density rate is set to 0,
//!    as in SPlisHSPlasH: a free-surface particle may separate);
//! 6. the non-pressure acceleration of the new state (used by the next step).
//!
//! Each solver is a Jacobi iteration with the exact diagonal and non-negative increments (no
//! pull at a free surface). The reported pressure is `p_i = M_i ρ_i (κ_i + κ^v_i)`, Pa, with the
//! local gradient moment `M_i = Σ_j (m/ρ0) f_ij r_ij²/D` (fluid and boundary neighbours): the
//! pressure term applied to a linear field p gives `M_i ∇p`, so κ stands for `M_i ρ κ` (0.70
//! in 2D at h = 2Δx on the lattice; with the lattice value instead of the local one the
//! column's pressure read 3 % high).
//!
//! With DFSPH the WCSPH sound speed `c = max_speed / sqrt(density_error)` enters only the
//! artificial viscosity's scale (`ν ≈ α c h/(2(D + 2))`, m²/s), so that both solvers carry the
//! same viscosity; it sets neither the step nor a Mach limit.

use std::time::Instant;

use nalgebra::SVector;
use rayon::prelude::*;

use super::emitter::hold_inflow_buffers;
use super::error::{SolverError, invalid};
use super::float::{SolverFloat, lit, to_f64};
use super::forces::{ForceContext, kick};
use super::limits::{Stats, StepSize};
use super::neighbourhood::Neighbourhood;
use super::params::SolverParams;
use super::particles::Boundary;
use super::report::StepReport;
use super::wcsph::Solver;
use crate::neighbours::grid::CHUNK;

/// The pressure solver of [`SolverParams::pressure_solver`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PressureSolver<T> {
    /// Weakly compressible SPH: the Tait equation of state with the sound speed
    /// `c = max_speed / sqrt(density_error)` (the default).
    Wcsph,
    /// Divergence-free SPH (Bender & Koschier 2015, SCA, doi:10.1145/2786784.2786796; 2017,
    /// IEEE TVCG 23(3):1193, doi:10.1109/TVCG.2016.2578335): a constant-density and a
    /// divergence-free Jacobi solve per step with the factor α_i, the density and gradient of
    /// a lattice-renormalised spiky kernel, the step `C_cfl h / max(v_max, max_speed)` (no
    /// sound speed, no Mach limit); same boundaries, emitters, sinks, viscosity and air drag as
    /// WCSPH. The WCSPH sound speed sets only the artificial viscosity's scale. Details and
    /// measurements: `docs/sph-solver.md`, "DFSPH (session 6)".
    Dfsph(DfsphParams<T>),
}

impl<T: SolverFloat> PressureSolver<T> {
    /// DFSPH with the default [`DfsphParams`].
    pub fn dfsph() -> Self {
        PressureSolver::Dfsph(DfsphParams::default())
    }
}

/// The tolerances and iteration bounds of the two DFSPH solvers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DfsphParams<T> {
    /// η_ρ: the constant-density solver stops when the average predicted compression
    /// `⟨max(ρ*_i − ρ0, 0)⟩/ρ0` is at most this (dimensionless), default 5e-4 (0.05 %; the
    /// measured density error after the drift stays under 0.1 %, see `docs/sph-solver.md`).
    pub max_density_error: T,
    /// η_v: the divergence-free solver stops when `⟨max(Dρ_i/Dt, 0)⟩ Δt/ρ0` is at most this
    /// (dimensionless: the compression the remaining divergence would cause over one step),
    /// default 1e-3 (0.1 %, SPlisHSPlasH's default).
    pub max_divergence_error: T,
    /// Fewest iterations of the constant-density solver, default 2 (Bender & Koschier 2017).
    pub min_density_iterations: u32,
    /// Most iterations of the constant-density solver, default 100.
    pub max_density_iterations: u32,
    /// Fewest iterations of the divergence-free solver, default 1.
    pub min_divergence_iterations: u32,
    /// Most iterations of the divergence-free solver, default 100.
    pub max_divergence_iterations: u32,
    /// Run the divergence-free solver (default true; false leaves the constant-density solver
    /// alone, as in IISPH-like schemes, with more density iterations).
    pub divergence_solver: bool,
    /// Start each solve from the previous step's κ (Bender & Koschier 2017, as SPlisHSPlasH:
    /// on the particles predicted compressed, the divergence κ halved). Default false:
    /// measured on the 2D column at rest (`tests/sph/dfsph.rs`), the warm start left the
    /// column 8–20× more agitated (mean speed 0.04–0.1 m/s against 0.005 m/s).
    pub warm_start: bool,
}

impl<T: SolverFloat> Default for DfsphParams<T> {
    fn default() -> Self {
        DfsphParams {
            max_density_error: lit(5.0e-4),
            max_divergence_error: lit(1.0e-3),
            min_density_iterations: 2,
            max_density_iterations: 100,
            min_divergence_iterations: 1,
            max_divergence_iterations: 100,
            divergence_solver: true,
            warm_start: false,
        }
    }
}

impl<T: SolverFloat> DfsphParams<T> {
    /// Checks the fields; the error names the field.
    pub fn validate(&self) -> Result<(), SolverError> {
        for (name, x) in [
            ("pressure_solver.max_density_error", self.max_density_error),
            (
                "pressure_solver.max_divergence_error",
                self.max_divergence_error,
            ),
        ] {
            if !(x > T::zero() && x < lit(0.5)) {
                return Err(invalid(
                    name,
                    to_f64(x),
                    "must be in (0, 0.5) (1e-3 = 0.1 %)",
                ));
            }
        }
        for (name, lo, hi) in [
            (
                "pressure_solver.max_density_iterations",
                self.min_density_iterations,
                self.max_density_iterations,
            ),
            (
                "pressure_solver.max_divergence_iterations",
                self.min_divergence_iterations,
                self.max_divergence_iterations,
            ),
        ] {
            if hi == 0 || lo > hi {
                return Err(invalid(
                    name,
                    hi,
                    &format!("must be >= 1 and >= the minimum ({lo})"),
                ));
            }
        }
        Ok(())
    }
}

/// What the DFSPH solvers did in the last step, and totals over the run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DfsphStats {
    /// Iterations of the constant-density solver in the last step.
    pub density_iterations: u32,
    /// Its final average predicted compression `⟨max(ρ*_i − ρ0, 0)⟩/ρ0` (dimensionless).
    pub density_error: f64,
    /// Whether it reached its tolerance (false: it stopped at its iteration bound).
    pub density_converged: bool,
    /// Iterations of the divergence-free solver in the last step (0 if it is off).
    pub divergence_iterations: u32,
    /// Its final `⟨max(Dρ_i/Dt, 0)⟩ Δt/ρ0` (dimensionless).
    pub divergence_error: f64,
    /// Whether it reached its tolerance.
    pub divergence_converged: bool,
    /// Constant-density iterations summed over the run.
    pub total_density_iterations: u64,
    /// Divergence-free iterations summed over the run.
    pub total_divergence_iterations: u64,
    /// Steps in which the constant-density solver stopped at its bound.
    pub unconverged_density_steps: u64,
}

/// The CFL limit of DFSPH, `C_cfl h / max(v_max, U)` (s; `h` the support radius in m,
/// `max_speed` v_max the state's fastest particle and U = [`SolverParams::max_speed`] the
/// declared top flow speed, m/s). The declared speed is a floor: measured, a column started at
/// rest with the step of its own (zero) speed needed more than 100 iterations in its first
/// steps and never settled; with the floor it takes about 27 per step.
pub(super) fn flow_cfl<T: SolverFloat, const D: usize>(
    params: &SolverParams<T, D>,
    h: T,
    max_speed: T,
) -> T {
    let max_speed = max_speed.max(params.max_speed);
    if max_speed > T::zero() {
        params.cfl_number * h / max_speed
    } else {
        lit(f64::MAX)
    }
}

/// The per-state arrays of DFSPH, in the particle order of one neighbourhood.
#[derive(Debug, Clone, Default)]
pub(super) struct Geometry<T: SolverFloat, const D: usize> {
    /// ∇W_ij of each fluid pair, per chunk, aligned with the neighbour lists, 1/m^(D+1).
    grad: Vec<Vec<SVector<T, D>>>,
    /// ψ_k ∇W_ik of each boundary pair, per chunk, kg/m^(D+1).
    bgrad: Vec<Vec<SVector<T, D>>>,
    /// α_i, m^(D+2)/kg.
    alpha: Vec<T>,
    /// Neighbours (fluid without itself, plus boundary) of each particle.
    count: Vec<u32>,
    /// The local gradient moment `M_i = Σ_j (m/ρ0) f_ij r_ij² / D` (fluid and boundary,
    /// dimensionless): the pressure the solver's κ stands for is `M_i ρ_i κ_i`.
    moment: Vec<T>,
    /// κ_i of the constant-density solver, m²/s².
    kappa: Vec<T>,
    /// κ^v_i of the divergence-free solver, m²/s².
    kappa_v: Vec<T>,
}

/// The DFSPH state of a [`Solver`].
#[derive(Debug, Clone)]
pub(super) struct DfsphState<T: SolverFloat, const D: usize> {
    params: DfsphParams<T>,
    /// The force context of the non-pressure accelerations: the solver's, without gravity
    /// (so that the Adami boundary term `ρ_i g·(x_k − x_i)` vanishes at zero pressure).
    np_forces: ForceContext<T, D>,
    /// The committed state's arrays.
    cur: Geometry<T, D>,
    /// The candidate state's arrays (swapped in on commit).
    next: Geometry<T, D>,
    /// Scratch: Δκ_i/ρ_i of an iteration, m²/s² per kg/m³.
    dk: Vec<T>,
    /// The constant c of the spiky density kernel, 1/m^(D+3).
    ws: T,
    /// The whole κ (warm start and increments) of the last constant-density solve, m²/s².
    total: Vec<T>,
    /// The whole κ^v of the last divergence-free solve, m²/s².
    total_v: Vec<T>,
    stats: DfsphStats,
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Density,
    Divergence,
}

/// The DFSPH density kernel, the spiky kernel `W_s(r) = c (h − r)³` (Müller et al. 2003) with
/// `c` renormalised on the initial lattice (`Σ_j W_s(x_j) Δx^D = 1`, as the crate's poly6 is),
/// and its gradient factor f, `∇W_s(x) = −f x`, `f = 3c (h − r)²/r`: returns (W_s in 1/m^D,
/// f in 1/m^(D+2)). The density is summed with the same kernel as the gradient, so that the
/// predicted density `ρ_i + Δt Dρ_i/Dt` is the first-order change of the summed one; the spiky
/// gradient does not vanish at r → 0 (no pairing). (With the crate's poly6 density and the
/// spiky gradient the prediction and the summed density after the drift differed by several
/// times the tolerance; with poly6 for both, the pressure term has the pairing instability
/// below r = h/√5 and a column at rest disordered and compacted by 5 %.)
#[inline(always)]
fn spiky<T: SolverFloat>(h: T, c: T, r: T) -> (T, T) {
    if r < h {
        let q = h - r;
        let f = if r > T::zero() {
            lit::<T>(3.0) * c * q * q / r
        } else {
            T::zero()
        };
        (c * q * q * q, f)
    } else {
        (T::zero(), T::zero())
    }
}

/// The constant c of [`spiky`] for support `h` and lattice spacing `dx` (m) in dimension D.
fn spiky_constant<T: SolverFloat, const D: usize>(h: T, dx: T) -> T {
    let n = (to_f64(h) / to_f64(dx)).ceil() as i64;
    let (h, dx) = (to_f64(h), to_f64(dx));
    let mut sum = 0.0;
    let range = -n..=n;
    for a in range.clone() {
        for b in range.clone() {
            let zs: Vec<i64> = if D == 3 {
                range.clone().collect()
            } else {
                vec![0]
            };
            for c in zs {
                let r = dx * ((a * a + b * b + c * c) as f64).sqrt();
                if r < h {
                    sum += (h - r).powi(3);
                }
            }
        }
    }
    lit(1.0 / (sum * dx.powi(D as i32)))
}

impl<T: SolverFloat, const D: usize> Geometry<T, D> {
    /// Gradients, neighbour counts and α of the particles at `x` with densities `rho` and
    /// fluid mass `m` (kg).
    fn update(
        &mut self,
        nb: &Neighbourhood<T, D>,
        boundary: &Boundary<T, D>,
        x: &[SVector<T, D>],
        rho: &mut [T],
        forces: &ForceContext<T, D>,
        ws: T,
    ) {
        let k = forces.kernels;
        let m = forces.mass;
        let n = x.len();
        let nch = nb.fluid.len();
        self.grad.resize_with(nch, Vec::new);
        self.grad.truncate(nch);
        self.bgrad.resize_with(nch, Vec::new);
        self.bgrad.truncate(nch);
        self.alpha.resize(n, T::zero());
        self.count.resize(n, 0);
        self.moment.resize(n, T::zero());
        let inv_d_rho0 = T::one() / (lit::<T>(D as f64) * forces.rest_density);
        let (bx, psi) = (&boundary.x, &boundary.psi);
        self.grad
            .par_iter_mut()
            .zip(self.bgrad.par_iter_mut())
            .zip(self.alpha.par_chunks_mut(CHUNK))
            .zip(self.count.par_chunks_mut(CHUNK))
            .zip(rho.par_chunks_mut(CHUNK))
            .zip(self.moment.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(ch, (((((g, bg), al), cnt), rc), mc))| {
                let (fl, bl) = (&nb.fluid[ch], &nb.boundary[ch]);
                g.clear();
                bg.clear();
                let base = ch * CHUNK;
                for q in 0..al.len() {
                    let i = base + q;
                    let xi = x[i];
                    let (mut sf, mut sb, mut s2) = (
                        SVector::<T, D>::zeros(),
                        SVector::<T, D>::zeros(),
                        T::zero(),
                    );
                    let mut c = bl.of(q).len() as u32;
                    let mut density = T::zero();
                    let mut mom = T::zero();
                    let mut has_self = false;
                    for &j in fl.of(q) {
                        let xij = xi - x[j as usize];
                        let r = xij.norm();
                        c += u32::from(r > T::zero());
                        has_self |= j as usize == i;
                        let (w, f) = spiky(k.h, ws, r);
                        density += m * w;
                        mom += m * f * r * r;
                        let gij = xij * (-f);
                        sf += gij;
                        s2 += gij.norm_squared();
                        g.push(gij);
                    }
                    if !has_self {
                        density += m * spiky(k.h, ws, T::zero()).0;
                    }
                    for &b in bl.of(q) {
                        let xib = xi - bx[b as usize];
                        let (w, f) = spiky(k.h, ws, xib.norm());
                        density += psi[b as usize] * w;
                        mom += psi[b as usize] * f * xib.norm_squared();
                        let gib = xib * (-psi[b as usize] * f);
                        sb += gib;
                        bg.push(gib);
                    }
                    rc[q] = density;
                    mc[q] = mom * inv_d_rho0;
                    let rhoi = density;
                    let gi = sf * m + sb;
                    let den = gi.dot(&(gi + sb)) + m * m * s2;
                    al[q] = if den > T::zero() {
                        rhoi / den
                    } else {
                        T::zero()
                    };
                    cnt[q] = c;
                }
            });
    }

    /// One prediction pass: for each particle the density rate `Dρ_i/Dt` of `v` (kg/m³/s),
    /// the tentative `Δκ_i/ρ_i` into `dk` (non-negative), and the summed error (kg/m³
    /// for [`Kind::Density`], kg/m³/s for [`Kind::Divergence`]).
    #[allow(clippy::too_many_arguments)]
    fn predict(
        &self,
        kind: Kind,
        nb: &Neighbourhood<T, D>,
        v: &[SVector<T, D>],
        rho: &[T],
        dt: T,
        m: T,
        rho0: T,
        dk: &mut [T],
    ) -> T {
        let min_count: u32 = if D == 2 { 7 } else { 20 };
        let inv_dt = T::one() / dt;
        let inv_dt2 = inv_dt * inv_dt;
        dk.par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(ch, dkc)| {
                let (fl, bl) = (&nb.fluid[ch], &nb.boundary[ch]);
                let (g, bg) = (&self.grad[ch], &self.bgrad[ch]);
                let base = ch * CHUNK;
                let mut err = T::zero();
                for q in 0..dkc.len() {
                    let i = base + q;
                    let vi = v[i];
                    let (o, ob) = (fl.offsets[q] as usize, bl.offsets[q] as usize);
                    let mut div = T::zero();
                    for (t, &j) in fl.of(q).iter().enumerate() {
                        div += (vi - v[j as usize]).dot(&g[o + t]);
                    }
                    div *= m;
                    for t in 0..bl.of(q).len() {
                        div += vi.dot(&bg[ob + t]);
                    }
                    let s = match kind {
                        Kind::Density => {
                            let e = rho[i] + dt * div - rho0;
                            err += e.max(T::zero());
                            e * inv_dt2
                        }
                        Kind::Divergence => {
                            let d = if self.count[i] >= min_count {
                                div
                            } else {
                                T::zero()
                            };
                            err += d.max(T::zero());
                            d * inv_dt
                        }
                    };
                    // Non-negative increments (as SPlisHSPlasH): measured, the signed update
                    // projected on κ ≥ 0 diverged at this unit relaxation.
                    dkc[q] = self.alpha[i] * s.max(T::zero()) / rho[i];
                }
                err
            })
            .reduce(T::zero, |a, b| a + b)
    }

    /// The velocity correction of the pressure change `dk = Δκ/ρ` over `dt` (s), and
    /// `κ += Δκ`.
    #[allow(clippy::too_many_arguments)]
    fn correct(
        &mut self,
        kind: Kind,
        nb: &Neighbourhood<T, D>,
        v: &mut [SVector<T, D>],
        rho: &[T],
        dt: T,
        m: T,
        dk: &[T],
    ) {
        let kappa = if kind == Kind::Density {
            &mut self.kappa
        } else {
            &mut self.kappa_v
        };
        let (grad, bgrad) = (&self.grad, &self.bgrad);
        let two = lit::<T>(2.0);
        v.par_chunks_mut(CHUNK)
            .zip(kappa.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(ch, (vc, kc))| {
                let (fl, bl) = (&nb.fluid[ch], &nb.boundary[ch]);
                let (g, bg) = (&grad[ch], &bgrad[ch]);
                let base = ch * CHUNK;
                for q in 0..vc.len() {
                    let i = base + q;
                    let ki = dk[i];
                    let (o, ob) = (fl.offsets[q] as usize, bl.offsets[q] as usize);
                    let mut s = SVector::<T, D>::zeros();
                    for (t, &j) in fl.of(q).iter().enumerate() {
                        s += g[o + t] * (ki + dk[j as usize]);
                    }
                    s *= m;
                    let mut sb = SVector::<T, D>::zeros();
                    for t in 0..bl.of(q).len() {
                        sb += bg[ob + t];
                    }
                    s += sb * (two * ki);
                    vc[q] -= s * dt;
                    kc[q] += ki * rho[i];
                }
            });
    }

    /// One solve of `kind` on the velocities `v` (m/s) over `dt` (s): warm start (if asked),
    /// then iterations until the tolerance; returns (iterations, final error as defined in
    /// [`DfsphParams`], converged).
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &mut self,
        kind: Kind,
        p: &DfsphParams<T>,
        nb: &Neighbourhood<T, D>,
        v: &mut [SVector<T, D>],
        rho: &[T],
        dt: T,
        m: T,
        rho0: T,
        dk: &mut Vec<T>,
        total: &mut Vec<T>,
    ) -> (u32, f64, bool) {
        let n = v.len();
        if n == 0 {
            return (0, 0.0, true);
        }
        dk.resize(n, T::zero());
        let (tol, scale, min, max, warm_factor) = match kind {
            Kind::Density => (
                p.max_density_error,
                T::one() / (rho0 * lit(n as f64)),
                p.min_density_iterations,
                p.max_density_iterations,
                T::one(),
            ),
            Kind::Divergence => (
                p.max_divergence_error,
                dt / (rho0 * lit(n as f64)),
                p.min_divergence_iterations,
                p.max_divergence_iterations,
                lit(0.5),
            ),
        };
        let mut err = self.predict(kind, nb, v, rho, dt, m, rho0, dk) * scale;
        total.clear();
        total.resize(n, T::zero());
        let kappa = if kind == Kind::Density {
            &mut self.kappa
        } else {
            &mut self.kappa_v
        };
        if p.warm_start {
            // Warm start (Bender & Koschier 2017, Sect. 4.4; as SPlisHSPlasH): the previous
            // step's κ (halved for the divergence solver) on the particles the prediction
            // finds compressed (dk > 0), applied once.
            dk.par_iter_mut()
                .zip(kappa.par_iter_mut())
                .zip(rho.par_iter())
                .zip(total.par_iter_mut())
                .for_each(|(((d, k), r), t)| {
                    *t = if *d > T::zero() {
                        warm_factor * *k
                    } else {
                        T::zero()
                    };
                    *d = *t / *r;
                    *k = T::zero();
                });
            self.correct(kind, nb, v, rho, dt, m, dk);
            let kappa = if kind == Kind::Density {
                &mut self.kappa
            } else {
                &mut self.kappa_v
            };
            kappa.iter_mut().for_each(|k| *k = T::zero());
            err = self.predict(kind, nb, v, rho, dt, m, rho0, dk) * scale;
        } else {
            kappa.iter_mut().for_each(|k| *k = T::zero());
        }
        let mut it = 0;
        while (err > tol || it < min) && it < max {
            self.correct(kind, nb, v, rho, dt, m, dk);
            err = self.predict(kind, nb, v, rho, dt, m, rho0, dk) * scale;
            it += 1;
        }
        // κ keeps this solve's increments (the next warm start); `total` the whole pressure.
        let kappa = if kind == Kind::Density {
            &self.kappa
        } else {
            &self.kappa_v
        };
        total
            .par_iter_mut()
            .zip(kappa.par_iter())
            .for_each(|(t, k)| *t += *k);
        (it, to_f64(err), err <= tol)
    }
}

impl<T: SolverFloat, const D: usize> Solver<T, D> {
    /// Sets up DFSPH on the initial state in `self.next` (densities summed): α, zero κ, the
    /// non-pressure accelerations. Returns the statistics of the state.
    pub(super) fn start_dfsph(&mut self, params: DfsphParams<T>) -> Stats<T> {
        let dx = self.params.particle_spacing;
        let ws = spiky_constant::<T, D>(self.forces.kernels.h, dx);
        let mut np_forces = self.forces.clone();
        np_forces.gravity = SVector::zeros();
        let mut st = DfsphState {
            params,
            np_forces,
            cur: Geometry::default(),
            next: Geometry::default(),
            dk: Vec::new(),
            ws,
            total: Vec::new(),
            total_v: Vec::new(),
            stats: DfsphStats::default(),
        };
        let n = self.next.x.len();
        st.cur.update(
            &self.neighbourhood,
            &self.boundary,
            &self.next.x,
            &mut self.next.rho,
            &self.forces,
            st.ws,
        );
        st.cur.kappa = vec![T::zero(); n];
        st.cur.kappa_v = vec![T::zero(); n];
        self.next.p.iter_mut().for_each(|p| *p = T::zero());
        self.nonpressure_accelerations(&st);
        self.dfsph = Some(Box::new(st));
        kick(&self.neighbourhood, &mut self.next, T::zero())
    }

    /// The non-pressure accelerations of `self.next` (m/s²): the WCSPH force loop at zero
    /// pressure without gravity, then gravity; inflow buffers held.
    fn nonpressure_accelerations(&mut self, st: &DfsphState<T, D>) {
        self.prr.iter_mut().for_each(|p| *p = T::zero());
        st.np_forces.accelerations(
            &self.neighbourhood,
            &self.boundary,
            &mut self.next,
            &self.prr,
        );
        let g = self.forces.gravity;
        self.next.a.par_iter_mut().for_each(|a| *a += g);
        let next = &mut self.next;
        hold_inflow_buffers(&self.emitters, &next.x, &mut next.v, &mut next.a);
    }

    /// One DFSPH step (see the [module docs](self)).
    pub(super) fn step_dfsph(
        &mut self,
        size: StepSize<T>,
    ) -> Result<StepReport<T, D>, SolverError> {
        let start = Instant::now();
        let chosen = self.choose_dt(size)?;
        let dt = chosen.0;
        let t0 = self.time;
        let mut st = self.dfsph.take().expect("DFSPH state");
        let (m, rho0) = (self.forces.mass, self.forces.rest_density);

        // Predicted velocities u* = u + Δt a_np.
        let mut vs: Vec<SVector<T, D>> = self
            .fluid
            .v
            .par_iter()
            .zip(self.fluid.a.par_iter())
            .map(|(v, a)| v + a * dt)
            .collect();

        // The constant-density solve on u* at x(t), from a copy of κ (the committed state is
        // kept should the step fail).
        let tp = Instant::now();
        let saved = (st.cur.kappa.clone(), st.cur.kappa_v.clone());
        let p = st.params;
        let (dit, derr, dconv) = st.cur.solve(
            Kind::Density,
            &p,
            &self.neighbourhood,
            &mut vs,
            &self.fluid.rho,
            dt,
            m,
            rho0,
            &mut st.dk,
            &mut st.total,
        );
        hold_inflow_buffers(&self.emitters, &self.fluid.x, &mut vs, &mut self.fluid.a);
        let density_time = tp.elapsed().as_secs_f64();
        let mut kappa = std::mem::replace(&mut st.cur.kappa, saved.0);
        let mut kappa_v = std::mem::replace(&mut st.cur.kappa_v, saved.1);
        let mut total = std::mem::take(&mut st.total);

        // Drift, then the shared leak guard, sinks, domain exits and emitters.
        let xs: Vec<SVector<T, D>> = self
            .fluid
            .x
            .par_iter()
            .zip(vs.par_iter())
            .map(|(x, v)| x + v * dt)
            .collect();
        let drifted =
            self.confine_remove_emit(xs, vs, t0, dt, &mut [&mut kappa, &mut kappa_v, &mut total]);
        self.timings.drift_sinks_emit = start.elapsed().as_secs_f64() - density_time;
        self.sort_into_next(&drifted.xs, &drifted.vs, &drifted.ids);
        let perm = &self.neighbourhood.perm;
        st.next.kappa = perm.iter().map(|&j| kappa[j as usize]).collect();
        st.next.kappa_v = perm.iter().map(|&j| kappa_v[j as usize]).collect();
        st.total = perm.iter().map(|&j| total[j as usize]).collect();

        // Densities and classes of the new state, α, the divergence-free solve.
        let t1 = Instant::now();
        self.forces
            .densities(&self.neighbourhood, &mut self.next, &mut self.prr);
        st.next.update(
            &self.neighbourhood,
            &self.boundary,
            &self.next.x,
            &mut self.next.rho,
            &self.forces,
            st.ws,
        );
        let (vit, verr, vconv) = if p.divergence_solver {
            st.next.solve(
                Kind::Divergence,
                &p,
                &self.neighbourhood,
                &mut self.next.v,
                &self.next.rho,
                dt,
                m,
                rho0,
                &mut st.dk,
                &mut st.total_v,
            )
        } else {
            st.next.kappa_v.iter_mut().for_each(|k| *k = T::zero());
            st.total_v.clear();
            st.total_v.resize(st.total.len(), T::zero());
            (0, 0.0, true)
        };
        let next = &mut self.next;
        let moment = &st.next.moment;
        next.p
            .par_iter_mut()
            .zip(next.rho.par_iter().zip(moment.par_iter()))
            .zip(st.total.par_iter().zip(st.total_v.par_iter()))
            .for_each(|((p, (r, mo)), (k, kv))| *p = *mo * *r * (*k + *kv));
        let t2 = Instant::now();
        self.timings.pressure = density_time + (t2 - t1).as_secs_f64();

        // Non-pressure accelerations of the new state, the statistics, the commit.
        self.nonpressure_accelerations(&st);
        let t3 = Instant::now();
        self.timings.forces = (t3 - t2).as_secs_f64();
        let stats = kick(&self.neighbourhood, &mut self.next, T::zero());
        self.timings.kick = t3.elapsed().as_secs_f64();
        let result = self.finish_step(drifted, stats, lit(f64::MAX), chosen);
        if result.is_ok() {
            std::mem::swap(&mut st.cur, &mut st.next);
            let s = &mut st.stats;
            s.density_iterations = dit;
            s.density_error = derr;
            s.density_converged = dconv;
            s.divergence_iterations = vit;
            s.divergence_error = verr;
            s.divergence_converged = vconv;
            s.total_density_iterations += u64::from(dit);
            s.total_divergence_iterations += u64::from(vit);
            s.unconverged_density_steps += u64::from(!dconv);
        }
        self.dfsph = Some(st);
        result
    }

    /// What the DFSPH solvers did in the last step and over the run; `None` with WCSPH.
    pub fn dfsph_stats(&self) -> Option<DfsphStats> {
        self.dfsph.as_ref().map(|s| s.stats)
    }

    /// The average density error of the current state, `⟨max(ρ_i − ρ0, 0)⟩/ρ0` over all
    /// fluid particles (dimensionless; the summed densities, either pressure solver; a
    /// free-surface particle's kernel deficit is not counted as an error).
    pub fn average_density_error(&self) -> T {
        let rho0 = self.params.rest_density;
        let n = self.fluid.rho.len();
        if n == 0 {
            return T::zero();
        }
        let s = self
            .fluid
            .rho
            .par_iter()
            .map(|r| (*r - rho0).max(T::zero()))
            .reduce(T::zero, |a, b| a + b);
        s / (rho0 * lit(n as f64))
    }

    /// The velocity divergence of each particle, `−(1/ρ0) Dρ_i/Dt` with
    /// `Dρ_i/Dt = Σ_j m (u_i − u_j)·∇W_ij + Σ_k ψ_k u_i·∇W_ik` (spiky gradient; the DFSPH
    /// source term), 1/s, in particle order; 0 for a particle with no neighbour.
    pub fn velocity_divergence(&self) -> Vec<T> {
        let k = self.forces.kernels;
        let m = self.forces.mass;
        let rho0 = self.params.rest_density;
        let (x, v) = (&self.fluid.x, &self.fluid.v);
        let (bx, psi) = (&self.boundary.x, &self.boundary.psi);
        let nb = &self.neighbourhood;
        let ws = self.dfsph.as_ref().map_or_else(
            || spiky_constant::<T, D>(k.h, self.params.particle_spacing),
            |s| s.ws,
        );
        let mut out = vec![T::zero(); x.len()];
        out.par_chunks_mut(CHUNK).enumerate().for_each(|(ch, oc)| {
            let base = ch * CHUNK;
            for q in 0..oc.len() {
                let i = base + q;
                let mut d = T::zero();
                for &j in nb.fluid[ch].of(q) {
                    let xij = x[i] - x[j as usize];
                    d -= m * spiky(k.h, ws, xij.norm()).1 * (v[i] - v[j as usize]).dot(&xij);
                }
                for &b in nb.boundary[ch].of(q) {
                    let xib = x[i] - bx[b as usize];
                    d -= psi[b as usize] * spiky(k.h, ws, xib.norm()).1 * v[i].dot(&xib);
                }
                oc[q] = -d / rho0;
            }
        });
        out
    }
}
