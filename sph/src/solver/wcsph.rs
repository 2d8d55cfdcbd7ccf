//! The weakly compressible SPH solver of Eq. (5): the facade that owns the particle arrays and
//! runs one kick–drift–kick leapfrog step with an adaptive size through the phases
//! ([`Neighbourhood`] sort and search, [`ForceContext`] densities and forces, [`kick`],
//! [`StepLimits`]); none of them imports this file.

use std::time::Instant;

use nalgebra::SVector;
use rayon::prelude::*;

use super::boundary::{Wall, lattice_gradient_moment, lattice_kernel_sum};
use super::classify::{Classifier, ParticleClass};
use super::dfsph::{DfsphState, PressureSolver};
use super::emitter::{EmitterState, hold_inflow_buffers};
use super::eos::TaitEos;
use super::error::{SolverError, StabilityLimit};
use super::float::{SolverFloat, lit, to_f64};
use super::forces::{ForceContext, kick};
use super::fused_kernels::Kernels;
use super::limits::{Stats, StepLimits, StepSize};
use super::neighbourhood::Neighbourhood;
use super::params::SolverParams;
use super::particles::{Boundary, Fluid};
use super::report::{StepReport, StepTimings};
use super::scene::Scene;
use super::sink::{RemovalCause, RemovalEvent, Sink};

/// The candidates of a step after the drift, the leak guard, the sinks and the emitters
/// ([`Solver::confine_remove_emit`]).
pub(super) struct Drifted<T, const D: usize> {
    /// Positions, m.
    pub xs: Vec<SVector<T, D>>,
    /// Velocities, m/s.
    pub vs: Vec<SVector<T, D>>,
    /// Identifiers.
    pub ids: Vec<u64>,
    /// The removal events of the step.
    pub removed: Vec<RemovalEvent<T, D>>,
    /// Leak-guard corrections of the step.
    pub corrections: u64,
    /// The emitters' accumulators before the step (restored if the step fails).
    pub saved_emitters: Vec<(T, usize)>,
    /// Particles emitted in the step.
    pub emitted: usize,
    /// The next free identifier after the step.
    pub next_id: u64,
}

/// The SPH solver, weakly compressible (WCSPH, the default) or divergence-free (DFSPH,
/// [`PressureSolver::Dfsph`](super::PressureSolver::Dfsph)); see the [module docs](super).
///
/// Particles are re-ordered by grid cell at every step for memory locality: indices change
/// between steps, [`Solver::ids`] follows a particle.
#[derive(Debug, Clone)]
pub struct Solver<T: SolverFloat, const D: usize> {
    pub(super) params: SolverParams<T, D>,
    pub(super) forces: ForceContext<T, D>,
    pub(super) domain_min: SVector<T, D>,
    pub(super) domain_max: SVector<T, D>,
    pub(super) boundary: Boundary<T, D>,
    pub(super) walls: Vec<Wall<T, D>>,
    pub(super) wall_layers: i64,
    pub(super) wall_corrections: u64,
    pub(super) fluid: Fluid<T, D>,
    pub(super) next: Fluid<T, D>,
    pub(super) neighbourhood: Neighbourhood<T, D>,
    pub(super) prr: Vec<T>,
    pub(super) emitters: Vec<EmitterState<T, D>>,
    pub(super) sinks: Vec<Sink<T, D>>,
    pub(super) gradient_moment: T,
    pub(super) density_moment: T,
    pub(super) time: T,
    pub(super) steps: u64,
    pub(super) next_id: u64,
    pub(super) max_speed_now: T,
    pub(super) max_accel_now: T,
    pub(super) interacting_now: usize,
    pub(super) emitted_particles: u64,
    pub(super) removed_particles: u64,
    pub(super) left_domain: u64,
    pub(super) timings: StepTimings,
    /// The DFSPH state when [`SolverParams::pressure_solver`] is DFSPH, `None` for WCSPH.
    pub(super) dfsph: Option<Box<DfsphState<T, D>>>,
}

impl<T: SolverFloat, const D: usize> Scene<T, D> {
    /// Validates the scene and builds the solver (initial densities and forces included).
    pub fn build(self) -> Result<Solver<T, D>, SolverError> {
        self.validate()?;
        Solver::from_scene(self)
    }
}

impl<T: SolverFloat, const D: usize> Solver<T, D> {
    fn from_scene(scene: Scene<T, D>) -> Result<Self, SolverError> {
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
        let boundary = Boundary::sample(
            &scene.walls,
            &kernels,
            dx,
            layers,
            params.rest_density,
            mass,
        )?;

        let mut emitters = Vec::new();
        for (i, e) in scene.emitters.into_iter().enumerate() {
            emitters.push(EmitterState::new(
                e,
                scene.emissions.get(i).copied().unwrap_or_default(),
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
        let g = params.gravity.norm();
        let incompressible = matches!(params.pressure_solver, PressureSolver::Dfsph(_));
        for b in &scene.fluid_blocks {
            if incompressible && b.hydrostatic {
                // DFSPH holds ρ0: the hydrostatic block is the plain lattice.
                let mut plain = b.clone();
                plain.hydrostatic = false;
                plain.fill(dx, g, params.rest_density, &eos, &mut xs, &mut vs);
            } else {
                b.fill(dx, g, params.rest_density, &eos, &mut xs, &mut vs);
            }
        }
        for p in &scene.particles {
            xs.push(p.position);
            vs.push(p.velocity);
        }
        let n = xs.len();
        let forces = ForceContext::new(&params, kernels, mass, eos, classifier, drag_diameter);
        let mut solver = Solver {
            params,
            forces,
            domain_min: scene.domain_min,
            domain_max: scene.domain_max,
            boundary,
            walls: scene.walls.clone(),
            wall_layers: layers,
            wall_corrections: 0,
            fluid: Fluid::default(),
            next: Fluid::default(),
            neighbourhood: Neighbourhood::default(),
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
            dfsph: None,
        };
        if xs.is_empty() && solver.emitters.is_empty() {
            return Err(SolverError::InvalidScene(
                "the scene has no fluid blocks, particles or emitters".into(),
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
        if let PressureSolver::Dfsph(dp) = solver.params.pressure_solver {
            let stats = solver.start_dfsph(dp);
            solver.max_accel_now = stats.max_accel;
        }
        std::mem::swap(&mut solver.fluid, &mut solver.next);
        Ok(solver)
    }

    /// Sorts the candidate particles by cell into `self.next` (x, v, id) and builds the
    /// neighbour lists.
    pub(super) fn sort_into_next(
        &mut self,
        xs: &[SVector<T, D>],
        vs: &[SVector<T, D>],
        ids: &[u64],
    ) {
        self.neighbourhood.sort_into(
            &self.forces.kernels,
            &self.boundary,
            xs,
            vs,
            ids,
            &mut self.next,
            &mut self.timings,
        );
    }

    /// Density, pressure, class and acceleration of `self.next` (positions and velocities set);
    /// velocities are then kicked by `half_dt`. Returns the blow-up statistics.
    fn evaluate(&mut self, half_dt: T) -> Stats<T> {
        let t0 = Instant::now();
        self.forces
            .densities(&self.neighbourhood, &mut self.next, &mut self.prr);
        let t1 = Instant::now();
        self.timings.pressure = (t1 - t0).as_secs_f64();
        self.forces.accelerations(
            &self.neighbourhood,
            &self.boundary,
            &mut self.next,
            &self.prr,
        );
        // Inflow buffers of the running emitters: prescribed velocity, no acceleration.
        let next = &mut self.next;
        hold_inflow_buffers(&self.emitters, &next.x, &mut next.v, &mut next.a);
        let t2 = Instant::now();
        self.timings.forces = (t2 - t1).as_secs_f64();
        let stats = kick(&self.neighbourhood, &mut self.next, half_dt);
        self.timings.kick = t2.elapsed().as_secs_f64();
        stats
    }

    /// The time-step limits for the current state. With DFSPH the CFL limit is on the flow
    /// speed alone, `C_cfl h / v_max` (no sound speed).
    pub fn limits(&self) -> StepLimits<T> {
        let mut limits = StepLimits::of_state(
            &self.params,
            self.forces.kernels.h,
            self.forces.eos.sound_speed,
            self.max_speed_now,
            self.max_accel_now,
            self.interacting_now,
        );
        if self.dfsph.is_some() {
            limits.cfl =
                super::dfsph::flow_cfl(&self.params, self.forces.kernels.h, self.max_speed_now);
        }
        limits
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

    /// The step size of `size` against the current limits: (dt, limits, allowed dt, the limit
    /// a fixed step exceeds).
    pub(super) fn choose_dt(
        &self,
        size: StepSize<T>,
    ) -> Result<(T, StepLimits<T>, T, Option<StabilityLimit>), SolverError> {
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
        Ok((dt, limits, allowed, limits.exceeded_by(dt)))
    }

    fn step_inner(&mut self, size: StepSize<T>) -> Result<StepReport<T, D>, SolverError> {
        if self.dfsph.is_some() {
            return self.step_dfsph(size);
        }
        let start = Instant::now();
        let (dt, limits, allowed, exceeded) = self.choose_dt(size)?;
        let half = dt * lit(0.5);
        let t0 = self.time;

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
        let drifted = self.confine_remove_emit(xs, vs, t0, dt, &mut []);

        // Neighbours, densities, forces, final kick.
        self.timings.drift_sinks_emit = start.elapsed().as_secs_f64();
        self.sort_into_next(&drifted.xs, &drifted.vs, &drifted.ids);
        let stats = self.evaluate(half);
        let c = self.forces.eos.sound_speed;
        self.finish_step(drifted, stats, c, (dt, limits, allowed, exceeded))
    }

    /// The part of a step after the drift that does not depend on the pressure solver: the
    /// leak guard, the sinks and domain exits (A2) and the emitters (A2), on the drifted
    /// candidates `xs`, `vs` (m, m/s; in the order of `self.fluid`) of the step from `t0` over
    /// `dt` (s). Each array of `carry` (in the order of `self.fluid`) is compacted with the
    /// removals and extended with zeros for the emitted particles.
    pub(super) fn confine_remove_emit(
        &mut self,
        mut xs: Vec<SVector<T, D>>,
        mut vs: Vec<SVector<T, D>>,
        t0: T,
        dt: T,
        carry: &mut [&mut Vec<T>],
    ) -> Drifted<T, D> {
        let t1 = t0 + dt;
        let n = xs.len();
        let mut ids = self.fluid.id.clone();

        // The leak guard: a particle that crossed a wall face is put back in front of it.
        let corrections = if self.walls.is_empty() {
            0
        } else {
            let (walls, layers, dx) = (&self.walls, self.wall_layers, self.params.particle_spacing);
            xs.par_iter_mut()
                .zip(vs.par_iter_mut())
                .map(|(x, v)| {
                    u64::from(
                        walls
                            .iter()
                            .fold(false, |hit, w| w.confine(x, v, dx, layers) | hit),
                    )
                })
                .sum()
        };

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
                    mass: self.forces.mass,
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
                    for c in carry.iter_mut() {
                        c[w] = c[i];
                    }
                    w += 1;
                }
            }
            xs.truncate(w);
            vs.truncate(w);
            ids.truncate(w);
            for c in carry.iter_mut() {
                c.truncate(w);
            }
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
        for c in carry.iter_mut() {
            c.resize(xs.len(), T::zero());
        }
        Drifted {
            xs,
            vs,
            ids,
            removed,
            corrections,
            saved_emitters,
            emitted,
            next_id,
        }
    }

    /// The end of a step, common to both pressure solvers: the blow-up detector on the
    /// candidate state `self.next` (`stats`; `c` the speed an interacting particle may not
    /// exceed, m/s), then the commit. `chosen` is what [`Solver::choose_dt`] returned.
    pub(super) fn finish_step(
        &mut self,
        drifted: Drifted<T, D>,
        stats: Stats<T>,
        c: T,
        chosen: (T, StepLimits<T>, T, Option<StabilityLimit>),
    ) -> Result<StepReport<T, D>, SolverError> {
        let (dt, limits, allowed, exceeded) = chosen;
        let t0 = self.time;
        let t1 = t0 + dt;
        if let Some((detector, check)) = stats.detect(&self.params, c) {
            for (e, (acc, count)) in self.emitters.iter_mut().zip(drifted.saved_emitters) {
                e.accumulated = acc;
                e.emitted_particles = count;
            }
            return Err(SolverError::Unstable {
                limit: exceeded.unwrap_or(StabilityLimit::None),
                time: to_f64(t0),
                dt: to_f64(dt),
                allowed_dt: to_f64(allowed),
                h: to_f64(self.forces.kernels.h),
                sound_speed: to_f64(self.forces.eos.sound_speed),
                max_speed: to_f64(self.max_speed_now),
                max_accel: to_f64(self.max_accel_now),
                detector,
                check,
            });
        }

        // Commit.
        let removed = drifted.removed;
        std::mem::swap(&mut self.fluid, &mut self.next);
        self.next_id = drifted.next_id;
        self.time = t1;
        self.steps += 1;
        self.max_speed_now = stats.max_speed;
        self.max_accel_now = stats.max_accel;
        self.interacting_now = stats.interacting;
        self.emitted_particles += drifted.emitted as u64;
        self.wall_corrections += drifted.corrections;
        self.removed_particles += removed.len() as u64;
        self.left_domain += removed
            .iter()
            .filter(|e| e.cause == RemovalCause::LeftDomain)
            .count() as u64;
        Ok(StepReport {
            dt,
            time: t1,
            removed,
            emitted: drifted.emitted,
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

    /// Summed densities with the boundary term, kg/m³ (kg/m² in 2D): poly6 with WCSPH, the
    /// renormalised spiky kernel with DFSPH ([`PressureSolver::Dfsph`]).
    pub fn densities(&self) -> &[T] {
        &self.fluid.rho
    }

    /// Pressures, Pa (N/m in 2D): the Tait pressures with WCSPH; with DFSPH the pressure of
    /// the last step's two solves, `p_i = M_i ρ_i (κ_i + κ^v_i)` (see [`PressureSolver::Dfsph`]).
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
        &self.boundary.x
    }

    /// Boundary volumes ψ_k = ρ0 / Σ_l W_kl, kg (kg/m in 2D).
    pub fn boundary_psi(&self) -> &[T] {
        &self.boundary.psi
    }

    /// Mass of every fluid particle `m = ρ0 Δx^D`, kg (kg/m in 2D).
    pub fn particle_mass(&self) -> T {
        self.forces.mass
    }

    /// Total fluid mass, kg (kg/m in 2D).
    pub fn total_fluid_mass(&self) -> T {
        self.forces.mass * lit(self.fluid.x.len() as f64)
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
        self.forces.kernels.h
    }

    /// The equation of state (sound speed, stiffness).
    pub fn eos(&self) -> &TaitEos<T> {
        &self.forces.eos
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
        self.forces.drag_diameter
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

    /// Times so far that the leak guard ([`Wall`]'s confinement after the drift) had to put a
    /// particle that crossed a wall face back in front of it (0 when the boundary pressure
    /// alone kept the fluid in).
    pub fn wall_corrections(&self) -> u64 {
        self.wall_corrections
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
        for ch in &self.neighbourhood.fluid {
            for q in 0..ch.offsets.len() - 1 {
                out.push(ch.of(q).len());
            }
        }
        out
    }
}
