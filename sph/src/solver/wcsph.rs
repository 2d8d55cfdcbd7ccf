//! The weakly compressible SPH solver of Eq. (5): summation density, Tait pressure, symmetric
//! pressure and viscosity forces, gravity and air drag (Eqs. 9–10), kick–drift–kick leapfrog
//! with an adaptive step.

use std::time::Instant;

use nalgebra::SVector;
use rayon::prelude::*;

use super::boundary::{fill_block, lattice_gradient_moment, lattice_kernel_sum};
use super::classify::{Classifier, ParticleClass};
use super::emitter::EmitterState;
use super::eos::TaitEos;
use super::error::{SolverError, StabilityLimit};
use super::float::{Kernels, SolverFloat, lit, to_f64};
use super::params::{DragScope, SolverParams, Viscosity};
use super::scene::Scene;
use super::sink::{RemovalCause, RemovalEvent, Sink};
use crate::neighbours::grid::{CHUNK, Grid, NeighbourChunk, neighbour_lists, neighbour_lists_sum};

/// How the step size is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepSize<T> {
    /// The largest step the CFL, viscous and force limits allow (and `max_dt`).
    Adaptive,
    /// A step forced by the user, s. It is taken even above the limits; if the state then
    /// fails a blow-up check the step returns [`SolverError::Unstable`] naming the limit.
    Fixed(T),
}

/// The time-step limits at the start of a step, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepLimits<T> {
    /// CFL: `C_cfl h / (c + v_max)`, s.
    pub cfl: T,
    /// Viscous: `C_visc h² / ν` (ν the model's kinematic or effective viscosity), s.
    pub viscous: T,
    /// Force: `C_force sqrt(h / |a|_max)`, s.
    pub force: T,
    /// The user's cap `max_dt`, s.
    pub max_dt: T,
}

impl<T: SolverFloat> StepLimits<T> {
    /// The largest stable step, s: the minimum of the limits.
    pub fn allowed(&self) -> T {
        self.cfl.min(self.viscous).min(self.force).min(self.max_dt)
    }

    /// The stability limit that `dt` (s) exceeds most, relative to its value, if any.
    pub fn exceeded_by(&self, dt: T) -> Option<StabilityLimit> {
        let mut worst = None;
        let mut ratio = T::one();
        for (lim, val) in [
            (StabilityLimit::Cfl, self.cfl),
            (StabilityLimit::Viscous, self.viscous),
            (StabilityLimit::Force, self.force),
        ] {
            if dt / val > ratio {
                ratio = dt / val;
                worst = Some(lim);
            }
        }
        worst
    }
}

/// What one step did.
#[derive(Debug, Clone, PartialEq)]
pub struct StepReport<T, const D: usize> {
    /// The step taken, s.
    pub dt: T,
    /// Time at the end of the step, s.
    pub time: T,
    /// Every particle removed during the step (sinks and domain exits), in particle order.
    pub removed: Vec<RemovalEvent<T, D>>,
    /// Number of particles emitted during the step.
    pub emitted: usize,
    /// The limits at the start of the step.
    pub limits: StepLimits<T>,
    /// For a fixed step above a limit that did not (yet) blow up: the limit exceeded.
    pub limit_exceeded: Option<StabilityLimit>,
    /// Wall-clock time of each phase of the step.
    pub timings: StepTimings,
}

/// Wall-clock time of each phase of one step, s (measured with [`std::time::Instant`]; for
/// profiling, not for results).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepTimings {
    /// Half kick and drift, sinks, domain exits and emitters (A2), s.
    pub drift_sinks_emit: f64,
    /// Cell-list build and re-ordering of the particle arrays by cell, s.
    pub sort: f64,
    /// Fluid and boundary neighbour lists, with the density sums fused in, s.
    pub neighbours_density: f64,
    /// Density, Tait pressure and class of every particle, s.
    pub pressure: f64,
    /// Pressure, viscosity, gravity and drag accelerations, s.
    pub forces: f64,
    /// Final half kick and the blow-up statistics, s.
    pub kick: f64,
}

impl StepTimings {
    /// Sum of the phases, s.
    pub fn total(&self) -> f64 {
        self.drift_sinks_emit
            + self.sort
            + self.neighbours_density
            + self.pressure
            + self.forces
            + self.kick
    }
}

/// Fluid arrays (structure of arrays), in cell order.
#[derive(Debug, Clone, Default)]
struct Fluid<T: SolverFloat, const D: usize> {
    x: Vec<SVector<T, D>>,
    v: Vec<SVector<T, D>>,
    a: Vec<SVector<T, D>>,
    rho: Vec<T>,
    p: Vec<T>,
    class: Vec<ParticleClass>,
    id: Vec<u64>,
}

impl<T: SolverFloat, const D: usize> Fluid<T, D> {
    fn resize(&mut self, n: usize) {
        self.x.resize(n, SVector::zeros());
        self.v.resize(n, SVector::zeros());
        self.a.resize(n, SVector::zeros());
        self.rho.resize(n, T::zero());
        self.p.resize(n, T::zero());
        self.class.resize(n, ParticleClass::MainStream);
        self.id.resize(n, 0);
    }
}

/// The weakly compressible SPH solver (see the [module docs](super)).
///
/// Particles are re-ordered by grid cell at every step for memory locality: indices change
/// between steps, [`Solver::ids`] follows a particle.
#[derive(Debug, Clone)]
pub struct Solver<T: SolverFloat, const D: usize> {
    params: SolverParams<T, D>,
    kernels: Kernels<T>,
    eos: TaitEos<T>,
    classifier: Classifier<T>,
    mass: T,
    drag_diameter: T,
    domain_min: SVector<T, D>,
    domain_max: SVector<T, D>,
    boundary: Vec<SVector<T, D>>,
    psi: Vec<T>,
    bgrid: Grid<T, D>,
    fluid: Fluid<T, D>,
    next: Fluid<T, D>,
    fgrid: Grid<T, D>,
    fnb: Vec<NeighbourChunk>,
    bnb: Vec<NeighbourChunk>,
    fsum: Vec<T>,
    bsum: Vec<T>,
    prr: Vec<T>,
    emitters: Vec<EmitterState<T, D>>,
    sinks: Vec<Sink<T, D>>,
    gradient_moment: T,
    density_moment: T,
    time: T,
    steps: u64,
    next_id: u64,
    max_speed_now: T,
    max_accel_now: T,
    interacting_now: usize,
    emitted_particles: u64,
    removed_particles: u64,
    left_domain: u64,
    timings: StepTimings,
}

/// Blow-up statistics of a candidate state.
#[derive(Debug, Clone, Copy)]
struct Stats<T> {
    non_finite: Option<usize>,
    max_rho: T,
    max_speed: T,
    max_speed_interacting: T,
    max_accel: T,
    interacting: usize,
}

impl<T: SolverFloat, const D: usize> Solver<T, D> {
    pub(crate) fn from_scene(scene: Scene<T, D>) -> Result<Self, SolverError> {
        let params = scene.params;
        let dx = params.particle_spacing;
        let h = params.support_radius();
        let mut kernels = Kernels::new::<D>(h)?;
        let gradient_moment = lattice_gradient_moment::<T, D>(&kernels, dx);
        kernels.spiky_grad /= gradient_moment;
        let eos = TaitEos::from_max_speed(
            params.rest_density,
            params.max_speed,
            params.density_error,
            params.gamma,
        )?;
        let classifier = Classifier::new(params.rest_density, params.alpha_free, params.alpha_iso)?;
        // Lattice renormalisation of W_d: on the initial lattice Σ_j W_d Δx^D = 1 exactly, so a
        // particle of mass m = ρ0 Δx^D sums to ρ0 and an emitted lattice at spacing Δx carries
        // exactly the mass flow ρ0 Q (raw poly6 at h = 2Δx sums to 1.015 in 2D).
        let dxd = dx.powi(D as i32);
        let density_moment = lattice_kernel_sum::<T, D>(&kernels, dx) * dxd;
        kernels.poly6 /= density_moment;
        let mass = params.rest_density * dxd;
        let sphere = lit::<T>(6.0 / std::f64::consts::PI) * dx * dx * dx;
        let drag_diameter = params
            .air_drag
            .as_ref()
            .and_then(|a| a.diameter)
            .unwrap_or_else(|| sphere.powf(lit(1.0 / 3.0)));

        // Boundary particles and their volumes ψ_k = ρ0 / Σ_l W_kl (Akinci et al. 2012).
        let layers = to_f64(params.smoothing_ratio).ceil() as i64;
        let mut boundary = Vec::new();
        for w in &scene.walls {
            w.sample(dx, layers, &mut boundary)?;
        }
        let (mut bgrid, perm) = Grid::build(&boundary, h);
        bgrid.build_near_mask();
        let boundary: Vec<_> = perm.iter().map(|&i| boundary[i as usize]).collect();
        let mut bself = Vec::new();
        neighbour_lists(&bgrid, &boundary, kernels.h2, false, None, &mut bself);
        let psi: Vec<T> = boundary
            .par_chunks(CHUNK)
            .zip(bself.par_iter())
            .flat_map_iter(|(xs, nb)| {
                let xs = xs.to_vec();
                let boundary = &boundary;
                (0..xs.len()).map(move |q| {
                    let s = nb
                        .of(q)
                        .iter()
                        .map(|&l| kernels.w_density((xs[q] - boundary[l as usize]).norm_squared()))
                        .fold(T::zero(), |a, b| a + b);
                    // Akinci's ψ, capped at the fluid particle mass: on the multi-layer
                    // lattice walls the layer next to the fluid sees only a half space of
                    // boundary neighbours, and the uncapped ψ (up to 1.6 m) over-weights it.
                    (params.rest_density / s).min(mass)
                })
            })
            .collect();

        let mut emitters = Vec::new();
        for e in scene.emitters {
            emitters.push(EmitterState::new(
                e,
                dx,
                mass / params.rest_density,
                params.density_error,
                h,
            )?);
        }
        let mut sinks = Vec::new();
        for s in &scene.sinks {
            sinks.push(s.validate()?);
        }

        let mut xs = Vec::new();
        let mut vs = Vec::new();
        for b in &scene.fluid_blocks {
            let before = xs.len();
            fill_block(&b.min, &b.max, dx, &mut xs);
            vs.resize(xs.len(), b.velocity);
            if b.hydrostatic {
                // z_new = z_min + ∫_0^(z − z_min) ρ0/ρ(top − z') dz', ρ from the Tait curve.
                let g = params.gravity.norm();
                let (zmin, zmax) = (b.min[D - 1], b.max[D - 1]);
                for x in &mut xs[before..] {
                    let z = x[D - 1];
                    let steps = 64;
                    let dz = (z - zmin) / lit(steps as f64);
                    let mut acc = T::zero();
                    for s in 0..steps {
                        let zc = zmin + dz * lit(s as f64 + 0.5);
                        let p = params.rest_density * g * (zmax - zc);
                        acc += dz * params.rest_density / eos.density(p);
                    }
                    x[D - 1] = zmin + acc;
                }
            }
        }
        let n = xs.len();
        let mut solver = Solver {
            params,
            kernels,
            eos,
            classifier,
            mass,
            drag_diameter,
            domain_min: scene.domain_min,
            domain_max: scene.domain_max,
            boundary,
            psi,
            bgrid,
            fluid: Fluid::default(),
            next: Fluid::default(),
            fgrid: Grid::default(),
            fnb: Vec::new(),
            bnb: Vec::new(),
            fsum: Vec::new(),
            bsum: Vec::new(),
            prr: Vec::new(),
            emitters,
            sinks,
            gradient_moment,
            density_moment,
            time: T::zero(),
            steps: 0,
            next_id: n as u64,
            max_speed_now: T::zero(),
            max_accel_now: T::zero(),
            interacting_now: 0,
            emitted_particles: 0,
            removed_particles: 0,
            left_domain: 0,
            timings: StepTimings::default(),
        };
        if xs.is_empty() && solver.emitters.is_empty() {
            return Err(SolverError::InvalidScene(
                "the scene has no fluid blocks and no emitters".into(),
            ));
        }
        let ids: Vec<u64> = (0..n as u64).collect();
        solver.sort_into_next(&xs, &vs, &ids);
        let stats = solver.evaluate(T::zero());
        if let Some(i) = stats.non_finite {
            return Err(SolverError::InvalidScene(format!(
                "non-finite initial state at particle {i}"
            )));
        }
        solver.max_speed_now = stats.max_speed;
        solver.max_accel_now = stats.max_accel;
        solver.interacting_now = stats.interacting;
        std::mem::swap(&mut solver.fluid, &mut solver.next);
        Ok(solver)
    }

    /// Sorts the candidate particles by cell into `self.next` (x, v, id) and builds the
    /// neighbour lists.
    fn sort_into_next(&mut self, xs: &[SVector<T, D>], vs: &[SVector<T, D>], ids: &[u64]) {
        let t0 = Instant::now();
        let (grid, perm) = Grid::build_with(xs, self.kernels.h, false);
        let n = xs.len();
        self.next.resize(n);
        self.next
            .x
            .par_iter_mut()
            .zip(self.next.v.par_iter_mut())
            .zip(self.next.id.par_iter_mut())
            .zip(perm.par_iter())
            .for_each(|(((x, v), id), &j)| {
                *x = xs[j as usize];
                *v = vs[j as usize];
                *id = ids[j as usize];
            });
        self.fgrid = grid;
        let t1 = Instant::now();
        self.timings.sort = (t1 - t0).as_secs_f64();
        // Neighbour lists with the density sums fused in: fluid Σ_j W_d, boundary Σ_k ψ_k W_d.
        let k = self.kernels;
        self.fsum.resize(n, T::zero());
        self.bsum.resize(n, T::zero());
        neighbour_lists_sum(
            &self.fgrid,
            &self.next.x,
            &self.next.x,
            k.h2,
            true,
            &mut self.fnb,
            &mut self.fsum,
            |_, r2| k.w_density(r2),
        );
        let psi = &self.psi;
        neighbour_lists_sum(
            &self.bgrid,
            &self.boundary,
            &self.next.x,
            k.h2,
            false,
            &mut self.bnb,
            &mut self.bsum,
            |b, r2| psi[b] * k.w_density(r2),
        );
        self.timings.neighbours_density = t1.elapsed().as_secs_f64();
    }

    /// Density, pressure, class and acceleration of `self.next` (positions and velocities set);
    /// velocities are then kicked by `half_dt`. Returns the blow-up statistics.
    fn evaluate(&mut self, half_dt: T) -> Stats<T> {
        let k = self.kernels;
        let m = self.mass;
        let rho0 = self.params.rest_density;
        let eos = self.eos;
        let classifier = self.classifier;
        let boundary = &self.boundary;
        let psi = &self.psi;
        let fnb = &self.fnb;
        let bnb = &self.bnb;
        let self_density = m * k.w_density(T::zero());
        let t0 = Instant::now();
        let nx = &self.next.x;

        // Density by summation (poly6, summed during the search), Akinci boundary term; Tait
        // pressure; class; p/ρ² for the force loop.
        let fsum = &self.fsum;
        let bsum = &self.bsum;
        self.prr.resize(nx.len(), T::zero());
        self.next
            .rho
            .par_iter_mut()
            .zip(self.next.p.par_iter_mut())
            .zip(self.next.class.par_iter_mut())
            .zip(self.prr.par_iter_mut())
            .enumerate()
            .for_each(|(i, (((rho, p), class), prr))| {
                let r = self_density + m * fsum[i] + bsum[i];
                *rho = r;
                *p = eos.pressure(r);
                *class = classifier.classify(r);
                *prr = *p / (r * r);
            });

        let t1 = Instant::now();
        self.timings.pressure = (t1 - t0).as_secs_f64();
        // Accelerations: symmetric pressure (spiky), viscosity, gravity, air drag.
        let rho = &self.next.rho;
        let prr = &self.prr;
        let cls = &self.next.class;
        let nv = &self.next.v;
        let g = self.params.gravity;
        let h = k.h;
        let eps = lit::<T>(0.01) * k.h2;
        let c = eos.sound_speed;
        let two = lit::<T>(2.0);
        let half = lit::<T>(0.5);
        let friction = self.params.wall_friction;
        let viscosity = self.params.viscosity;
        let ach = match viscosity {
            Viscosity::Artificial { alpha } => alpha * c * h,
            Viscosity::Laplacian { .. } => T::zero(),
        };
        let drag = self.params.air_drag;
        let drag_scope = self.params.drag_scope;
        let diameter = self.drag_diameter;
        self.next
            .a
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(ch, acc)| {
                let base = ch * CHUNK;
                for q in 0..acc.len() {
                    let i = base + q;
                    let xi = nx[i];
                    let vi = nv[i];
                    let fl = fnb[ch].of(q);
                    let bl = bnb[ch].of(q);
                    let mut a = g;
                    if let Some(d) = &drag
                        && (drag_scope == DragScope::AllParticles
                            || cls[i] != ParticleClass::MainStream)
                    {
                        a += d.acceleration(diameter, rho0, &vi);
                    }
                    if fl.is_empty() && bl.is_empty() {
                        // Isolated in free flight: no SPH sums (gravity and drag only).
                        acc[q] = a;
                        continue;
                    }
                    let rhoi = rho[i];
                    let pi_r = prr[i];
                    let pi = pi_r * rhoi * rhoi;
                    let mut s = SVector::<T, D>::zeros();
                    for &j in fl {
                        let j = j as usize;
                        let xij = xi - nx[j];
                        let r2 = xij.norm_squared();
                        let r = r2.sqrt();
                        let rhoj = rho[j];
                        // −m (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij with ∇W_ij = −f x_ij.
                        let coef = match viscosity {
                            Viscosity::Artificial { .. } => {
                                // Monaghan's Π_ij = −α c h min(u_ij·x_ij, 0) / ((r² + ε) ρ̄_ij),
                                // without a branch (the sign of u_ij·x_ij is a coin toss in a
                                // fluid at rest) and with one division for both 1/r and
                                // 1/((r² + ε) ρ̄_ij).
                                let vx = (vi - nv[j]).dot(&xij).min(T::zero());
                                if r > T::zero() && r < h {
                                    let den = (r2 + eps) * half * (rhoi + rhoj);
                                    let inv = T::one() / (r * den);
                                    let q = h - r;
                                    let f = k.spiky_grad * q * q * den * inv;
                                    m * f * (pi_r + prr[j] - ach * vx * r * inv)
                                } else {
                                    T::zero()
                                }
                            }
                            Viscosity::Laplacian { kinematic } => {
                                s += (nv[j] - vi)
                                    * (kinematic * m * two / (rhoi + rhoj) * k.visc_laplacian(r));
                                m * (pi_r + prr[j]) * k.spiky_factor(r)
                            }
                        };
                        s += xij * coef;
                    }
                    for &b in bl {
                        let b = b as usize;
                        let xib = xi - boundary[b];
                        let r2 = xib.norm_squared();
                        let r = r2.sqrt();
                        let f = k.spiky_factor(r);
                        // Mirrored pressure with the hydrostatic difference to the boundary
                        // particle (Adami, Hu & Adams 2012): p_b = p_i + ρ_i g·(x_b − x_i).
                        let pb = pi + rhoi * g.dot(&(-xib));
                        let pb = if pb > T::zero() { pb } else { T::zero() };
                        let mut coef = psi[b] * (pi_r + pb / (rhoi * rhoi)) * f;
                        if friction {
                            match viscosity {
                                Viscosity::Artificial { .. } => {
                                    let vx = vi.dot(&xib);
                                    if vx < T::zero() {
                                        coef -= psi[b] * f * ach * vx / ((r2 + eps) * rhoi);
                                    }
                                }
                                Viscosity::Laplacian { kinematic } => {
                                    s -= vi
                                        * (kinematic * psi[b] * two / (rhoi + rho0)
                                            * k.visc_laplacian(r));
                                }
                            }
                        }
                        s += xib * coef;
                    }
                    acc[q] = a + s;
                }
            });

        // Inflow buffers of the running emitters: prescribed velocity, no acceleration.
        if self.emitters.iter().any(|e| e.active) {
            let emitters = &self.emitters;
            self.next
                .a
                .par_iter_mut()
                .zip(self.next.v.par_iter_mut())
                .zip(nx.par_iter())
                .for_each(|((a, v), x)| {
                    if let Some(e) = emitters.iter().find(|e| e.in_buffer(x)) {
                        *a = SVector::zeros();
                        *v = e.spec.velocity;
                    }
                });
        }

        let t2 = Instant::now();
        self.timings.forces = (t2 - t1).as_secs_f64();
        // Final kick and blow-up statistics.
        let na = &self.next.a;
        let rho = &self.next.rho;
        let zero = Stats {
            non_finite: None,
            max_rho: T::zero(),
            max_speed: T::zero(),
            max_speed_interacting: T::zero(),
            max_accel: T::zero(),
            interacting: 0,
        };
        let merge = |a: Stats<T>, b: Stats<T>| Stats {
            non_finite: a.non_finite.or(b.non_finite),
            max_rho: a.max_rho.max(b.max_rho),
            max_speed: a.max_speed.max(b.max_speed),
            max_speed_interacting: a.max_speed_interacting.max(b.max_speed_interacting),
            max_accel: a.max_accel.max(b.max_accel),
            interacting: a.interacting + b.interacting,
        };
        let stats = self
            .next
            .v
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(ch, vs)| {
                let base = ch * CHUNK;
                let mut st = zero;
                for q in 0..vs.len() {
                    let i = base + q;
                    vs[q] += na[i] * half_dt;
                    let speed = vs[q].norm();
                    let acc = na[i].norm();
                    if !(speed.is_finite() && acc.is_finite() && rho[i].is_finite())
                        || nx[i].iter().any(|x| !x.is_finite())
                    {
                        st.non_finite.get_or_insert(i);
                        continue;
                    }
                    st.max_rho = st.max_rho.max(rho[i]);
                    st.max_speed = st.max_speed.max(speed);
                    st.max_accel = st.max_accel.max(acc);
                    if !(fnb[ch].of(q).is_empty() && bnb[ch].of(q).is_empty()) {
                        st.max_speed_interacting = st.max_speed_interacting.max(speed);
                        st.interacting += 1;
                    }
                }
                st
            })
            .reduce(|| zero, merge);
        self.timings.kick = t2.elapsed().as_secs_f64();
        stats
    }

    /// The time-step limits for the current state.
    pub fn limits(&self) -> StepLimits<T> {
        let h = self.kernels.h;
        let c = self.eos.sound_speed;
        let inf = lit::<T>(f64::MAX);
        let nu = match self.params.viscosity {
            Viscosity::Artificial { alpha } => alpha * c * h / lit::<T>(2.0 * (D as f64 + 2.0)),
            Viscosity::Laplacian { kinematic } => kinematic,
        };
        StepLimits {
            // Sound waves need resolving only where particles interact: with none (all in
            // free flight) the CFL limit is on the particle speed alone.
            cfl: if self.interacting_now > 0 {
                self.params.cfl_number * h / (c + self.max_speed_now)
            } else if self.max_speed_now > T::zero() {
                self.params.cfl_number * h / self.max_speed_now
            } else {
                inf
            },
            viscous: if nu > T::zero() {
                self.params.viscous_number * h * h / nu
            } else {
                inf
            },
            force: if self.max_accel_now > T::zero() {
                self.params.force_number * (h / self.max_accel_now).sqrt()
            } else {
                inf
            },
            max_dt: self.params.max_dt,
        }
    }

    /// Advances the scene by one step: emit (A2), drift, remove in sinks (A2), classify (A3),
    /// SPH forces (A4), integrate (A5). Returns the step's removal events.
    ///
    /// On [`SolverError::Unstable`] the step is discarded and the solver keeps its last good
    /// state (a smaller or adaptive step may follow).
    pub fn step(&mut self, size: StepSize<T>) -> Result<StepReport<T, D>, SolverError> {
        // One hand-over to the rayon pool per step: the parallel loops inside then run on a
        // worker thread and split without further cross-thread wake-ups (these cost more than
        // the work itself for a few thousand particles).
        rayon::scope(|_| self.step_inner(size))
    }

    fn step_inner(&mut self, size: StepSize<T>) -> Result<StepReport<T, D>, SolverError> {
        let start = Instant::now();
        let limits = self.limits();
        let allowed = limits.allowed();
        let dt = match size {
            StepSize::Adaptive => allowed,
            StepSize::Fixed(dt) => {
                if !(dt > T::zero()) || !dt.is_finite() {
                    return Err(super::error::invalid(
                        "dt",
                        to_f64(dt),
                        "a fixed step must be finite and > 0 s",
                    ));
                }
                dt
            }
        };
        let exceeded = limits.exceeded_by(dt);
        let half = dt * lit(0.5);
        let t0 = self.time;
        let t1 = t0 + dt;

        // Kick (half) and drift.
        let n = self.fluid.x.len();
        let mut xs: Vec<SVector<T, D>> = Vec::with_capacity(n + 64);
        let mut vs: Vec<SVector<T, D>> = Vec::with_capacity(n + 64);
        (0..n)
            .into_par_iter()
            .map(|i| {
                let vh = self.fluid.v[i] + self.fluid.a[i] * half;
                (self.fluid.x[i] + vh * dt, vh)
            })
            .unzip_into_vecs(&mut xs, &mut vs);
        let mut ids = self.fluid.id.clone();

        // Sinks and domain exits: tested in parallel, the (rare) events gathered in order.
        let (domain_min, domain_max, sinks) = (&self.domain_min, &self.domain_max, &self.sinks);
        let hits: Vec<(usize, RemovalCause, T, SVector<T, D>)> = xs
            .par_iter()
            .zip(vs.par_iter())
            .enumerate()
            .filter_map(|(i, (x, v))| {
                let outside = (0..D).any(|k| x[k] < domain_min[k] || x[k] > domain_max[k]);
                let hit = sinks
                    .iter()
                    .enumerate()
                    .find_map(|(s, sink)| sink.test(x, v, t0, t1).map(|(t, p)| (s, t, p)));
                match (hit, outside) {
                    (Some((s, t, p)), _) => Some((i, RemovalCause::Sink(s), t, p)),
                    (None, true) => Some((i, RemovalCause::LeftDomain, t1, *x)),
                    _ => None,
                }
            })
            .collect();
        let mut keep = vec![true; if hits.is_empty() { 0 } else { n }];
        let removed: Vec<RemovalEvent<T, D>> = hits
            .into_iter()
            .map(|(i, cause, time, position)| {
                keep[i] = false;
                RemovalEvent {
                    time,
                    position,
                    velocity: vs[i],
                    mass: self.mass,
                    class: self.fluid.class[i],
                    id: ids[i],
                    cause,
                }
            })
            .collect();
        if !removed.is_empty() {
            let mut w = 0;
            for i in 0..n {
                if keep[i] {
                    xs[w] = xs[i];
                    vs[w] = vs[i];
                    ids[w] = ids[i];
                    w += 1;
                }
            }
            xs.truncate(w);
            vs.truncate(w);
            ids.truncate(w);
        }

        // Emitters (A2).
        let saved_emitters: Vec<(T, usize)> = self
            .emitters
            .iter()
            .map(|e| (e.accumulated, e.emitted_particles))
            .collect();
        let mut new = Vec::new();
        for e in &mut self.emitters {
            e.emit(t0, dt, &mut new);
        }
        let emitted = new.len();
        let mut next_id = self.next_id;
        for (x, v) in new {
            xs.push(x);
            vs.push(v);
            ids.push(next_id);
            next_id += 1;
        }

        // Neighbours, densities, forces, final kick.
        self.timings.drift_sinks_emit = start.elapsed().as_secs_f64();
        self.sort_into_next(&xs, &vs, &ids);
        let stats = self.evaluate(half);

        let rho0 = self.params.rest_density;
        let detector = if let Some(i) = stats.non_finite {
            Some(format!(
                "non-finite position, velocity, density or acceleration at particle {i}"
            ))
        } else if stats.max_rho > self.params.max_density_ratio * rho0 {
            Some(format!(
                "density ratio rho_max/rho0 = {:.4} above max_density_ratio = {}",
                to_f64(stats.max_rho / rho0),
                to_f64(self.params.max_density_ratio)
            ))
        } else if stats.max_speed_interacting > self.eos.sound_speed {
            Some(format!(
                "speed {:.4} m/s of an interacting particle above the sound speed c = {:.4} m/s \
                 (Mach > 1: raise max_speed)",
                to_f64(stats.max_speed_interacting),
                to_f64(self.eos.sound_speed)
            ))
        } else {
            None
        };
        if let Some(detector) = detector {
            for (e, (acc, count)) in self.emitters.iter_mut().zip(saved_emitters) {
                e.accumulated = acc;
                e.emitted_particles = count;
            }
            return Err(SolverError::Unstable {
                limit: exceeded.unwrap_or(StabilityLimit::None),
                time: to_f64(t0),
                dt: to_f64(dt),
                allowed_dt: to_f64(allowed),
                h: to_f64(self.kernels.h),
                sound_speed: to_f64(self.eos.sound_speed),
                max_speed: to_f64(self.max_speed_now),
                max_accel: to_f64(self.max_accel_now),
                detector,
            });
        }

        // Commit.
        std::mem::swap(&mut self.fluid, &mut self.next);
        self.next_id = next_id;
        self.time = t1;
        self.steps += 1;
        self.max_speed_now = stats.max_speed;
        self.max_accel_now = stats.max_accel;
        self.interacting_now = stats.interacting;
        self.emitted_particles += emitted as u64;
        self.removed_particles += removed.len() as u64;
        self.left_domain += removed
            .iter()
            .filter(|e| e.cause == RemovalCause::LeftDomain)
            .count() as u64;
        Ok(StepReport {
            dt,
            time: t1,
            removed,
            emitted,
            limits,
            limit_exceeded: exceeded,
            timings: self.timings,
        })
    }

    /// Advances to time `t_end` (s) with adaptive steps (the last one shortened to land on it);
    /// returns all removal events.
    pub fn advance_to(&mut self, t_end: T) -> Result<Vec<RemovalEvent<T, D>>, SolverError> {
        let mut events = Vec::new();
        while self.time < t_end {
            let allowed = self.limits().allowed();
            let remaining = t_end - self.time;
            let size = if remaining <= allowed {
                StepSize::Fixed(remaining)
            } else {
                StepSize::Adaptive
            };
            let mut r = self.step(size)?;
            events.append(&mut r.removed);
        }
        Ok(events)
    }

    /// Number of fluid particles.
    pub fn len(&self) -> usize {
        self.fluid.x.len()
    }

    /// Whether there are no fluid particles.
    pub fn is_empty(&self) -> bool {
        self.fluid.x.is_empty()
    }

    /// Fluid positions, m (cell order: changes every step).
    pub fn positions(&self) -> &[SVector<T, D>] {
        &self.fluid.x
    }

    /// Fluid velocities, m/s.
    pub fn velocities(&self) -> &[SVector<T, D>] {
        &self.fluid.v
    }

    /// Fluid accelerations of the last force evaluation, m/s².
    pub fn accelerations(&self) -> &[SVector<T, D>] {
        &self.fluid.a
    }

    /// Summed densities (poly6 with the boundary term), kg/m³ (kg/m² in 2D).
    pub fn densities(&self) -> &[T] {
        &self.fluid.rho
    }

    /// Tait pressures, Pa (N/m in 2D).
    pub fn pressures(&self) -> &[T] {
        &self.fluid.p
    }

    /// Classes by Eqs. (1)–(3).
    pub fn classes(&self) -> &[ParticleClass] {
        &self.fluid.class
    }

    /// Particle identifiers (unique over the run; initial particles are 0..n).
    pub fn ids(&self) -> &[u64] {
        &self.fluid.id
    }

    /// Boundary-particle positions, m.
    pub fn boundary_positions(&self) -> &[SVector<T, D>] {
        &self.boundary
    }

    /// Boundary volumes ψ_k = ρ0 / Σ_l W_kl, kg (kg/m in 2D).
    pub fn boundary_psi(&self) -> &[T] {
        &self.psi
    }

    /// Mass of every fluid particle `m = ρ0 Δx^D`, kg (kg/m in 2D).
    pub fn particle_mass(&self) -> T {
        self.mass
    }

    /// Total fluid mass, kg (kg/m in 2D).
    pub fn total_fluid_mass(&self) -> T {
        self.mass * lit(self.fluid.x.len() as f64)
    }

    /// Simulated time, s.
    pub fn time(&self) -> T {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Kernel support radius h, m.
    pub fn support_radius(&self) -> T {
        self.kernels.h
    }

    /// The equation of state (sound speed, stiffness).
    pub fn eos(&self) -> &TaitEos<T> {
        &self.eos
    }

    /// The lattice gradient moment the spiky gradient is divided by (dimensionless; 1 for a
    /// consistent gradient).
    pub fn gradient_moment(&self) -> T {
        self.gradient_moment
    }

    /// The lattice sum `Σ_j W_d(x_j) Δx^D` of the raw poly6 kernel that W_d is divided by
    /// (dimensionless; 1 for an exact quadrature).
    pub fn density_moment(&self) -> T {
        self.density_moment
    }

    /// The parameters.
    pub fn params(&self) -> &SolverParams<T, D> {
        &self.params
    }

    /// The air-drag diameter D_p in use, m.
    pub fn drag_diameter(&self) -> T {
        self.drag_diameter
    }

    /// Particles that had at least one fluid or boundary neighbour at the last evaluation (the
    /// others skipped the SPH sums).
    pub fn interacting_particles(&self) -> usize {
        self.interacting_now
    }

    /// Particles emitted so far.
    pub fn emitted_particles(&self) -> u64 {
        self.emitted_particles
    }

    /// Particles removed so far (sinks and domain exits).
    pub fn removed_particles(&self) -> u64 {
        self.removed_particles
    }

    /// Particles removed because they left the domain.
    pub fn left_domain(&self) -> u64 {
        self.left_domain
    }

    /// Leak check: fluid particles now outside the box `[min, max]` (m), e.g. a container's
    /// inner walls.
    pub fn count_outside(&self, min: &SVector<T, D>, max: &SVector<T, D>) -> usize {
        self.fluid
            .x
            .par_iter()
            .filter(|x| (0..D).any(|k| x[k] < min[k] || x[k] > max[k]))
            .count()
    }

    /// Number of fluid neighbours (excluding itself) of each particle, in particle order.
    pub fn neighbour_counts(&self) -> Vec<usize> {
        let mut out = Vec::with_capacity(self.len());
        for ch in &self.fnb {
            for q in 0..ch.offsets.len() - 1 {
                out.push(ch.of(q).len());
            }
        }
        out
    }
}
