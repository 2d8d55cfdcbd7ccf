//! The Stable Fluids solver of Eqs. (14)–(15) (Stam 1999) on a MAC grid: the [`StableFluids`]
//! facade that owns the state and runs the phases of a step in Stam's order,
//!
//! 1. forces: the moist-air buoyancy of Eqs. (16)–(17) ([`crate::buoyancy`]),
//! 2. self-advection ([`crate::advection`]),
//! 3. viscous diffusion ([`crate::diffusion`]),
//! 4. pressure projection (`projection.rs`),
//! 5. the scalars: sources, advection, diffusion, ageing and removal ([`crate::scalars`]),
//!
//! with the face constraints of [`crate::boundary`] enforced between them, and the coupling
//! calls (sampling, splatting) of `exchange.rs`.

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::advection::{AdvectionBuffers, IndexBox, advect_field_buffered, forward_euler_central};
use crate::boundary::FaceConstraints;
use crate::buoyancy::{BuoyancyForce, BuoyancyInputs};
use crate::config::{validate_solver, validate_tolerance};
use crate::diffusion::Diffusion;
use crate::error::{FluidError, positive};
use crate::exchange::ExchangeTarget;
use crate::grid::{GridSpec, MacVelocity};
use crate::moist_air::AmbientAir;
use crate::projection::Projection;
use crate::scalars::{ScalarKind, Scalars};
use crate::solvers::{SolveStats, SolverKind};

pub use crate::buoyancy::Buoyancy;
pub use crate::config::{FluidConfig, Source, estimate_bytes};
pub use crate::scalars::{ScalarView, VapourBudget};

/// What one [`StableFluids::step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// The pressure solve.
    pub pressure: SolveStats,
    /// The velocity diffusion solves (the worst of the three components), if ν > 0.
    pub viscosity: Option<SolveStats>,
    /// CFL number `max|u| Δt / h` of the velocity that advected this step.
    pub cfl: f64,
    /// Donor-cell sub-steps used by [`MassTransport::FluxForm`](crate::MassTransport::FluxForm)
    /// (1 otherwise).
    pub scalar_substeps: usize,
    /// Cells in the region where scalars were advected (the rest was skipped).
    pub scalar_cells_advected: usize,
    /// Vapour mass budget.
    pub vapour: VapourBudget,
    /// Wall-clock time of the phases of the step (s).
    pub timings: StepTimings,
}

/// Wall-clock time of the phases of one step (s), for profiling.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepTimings {
    /// Buoyancy forces.
    pub forces: f64,
    /// Velocity self-advection.
    pub advect_velocity: f64,
    /// Viscous diffusion.
    pub diffuse_velocity: f64,
    /// Pressure projection (solve and gradient subtraction).
    pub project: f64,
    /// Scalar sources, advection, diffusion, ageing and removal.
    pub scalars: f64,
}

/// The spray-cloud solver: state (velocity, pressure, vapour, temperature, age) on a MAC grid.
pub struct StableFluids {
    cfg: FluidConfig,
    periodic: [bool; 3],
    vel: MacVelocity,
    solid: Vec<bool>,
    constraints: FaceConstraints,
    projection: Projection,
    diffusion: Diffusion,
    buoyancy: BuoyancyForce,
    scalars: Scalars,
    time: f64,
    /// Scratch: the velocity before self-advection, and the advection buffers.
    vel_old: MacVelocity,
    scratch: AdvectionBuffers,
}

impl std::fmt::Debug for StableFluids {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StableFluids")
            .field("dims", &self.cfg.grid.dims)
            .field("cell_size", &self.cfg.grid.cell_size)
            .field("solver", &self.projection.solver_name())
            .field("time", &self.time)
            .finish()
    }
}

impl StableFluids {
    /// Validate `cfg` and build a solver at rest, at ambient temperature, without vapour.
    pub fn new(cfg: FluidConfig) -> Result<Self, FluidError> {
        cfg.validate()?;
        let dims = cfg.grid.dims;
        let periodic = cfg.boundaries.periodic_axes();
        let n = cfg.grid.cell_count();
        let mut s = Self {
            periodic,
            vel: MacVelocity::new(dims, periodic),
            solid: vec![false; n],
            constraints: FaceConstraints::default(),
            projection: Projection::new(dims, &cfg.boundaries, cfg.pressure_solver),
            diffusion: Diffusion::default(),
            buoyancy: BuoyancyForce::default(),
            scalars: Scalars::new(dims, periodic, cfg.ambient_temperature),
            time: 0.0,
            vel_old: MacVelocity::new(dims, periodic),
            scratch: AdvectionBuffers::default(),
            cfg,
        };
        s.rebuild_boundaries();
        Ok(s)
    }

    /// The configuration.
    pub fn config(&self) -> &FluidConfig {
        &self.cfg
    }

    /// The grid.
    pub fn grid(&self) -> &GridSpec {
        &self.cfg.grid
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The MAC velocity (m/s).
    pub fn velocity(&self) -> &MacVelocity {
        &self.vel
    }

    /// The solid-cell mask (x fastest).
    pub fn solid(&self) -> &[bool] {
        &self.solid
    }

    /// The ambient air of Eq. (16): T_amb, p and e_amb of the configuration.
    pub fn ambient_air(&self) -> AmbientAir {
        AmbientAir {
            temperature: self.cfg.ambient_temperature,
            pressure: self.cfg.ambient_pressure,
            vapour_pressure: self.cfg.ambient_vapour_pressure,
        }
    }

    /// Name of the pressure solver.
    pub fn solver_name(&self) -> String {
        self.projection.solver_name()
    }

    /// Replace the pressure solver (e.g. to compare solvers on one state).
    pub fn set_solver(&mut self, kind: SolverKind) -> Result<(), FluidError> {
        validate_solver(kind)?;
        self.cfg.pressure_solver = kind;
        self.projection.set_solver(kind);
        Ok(())
    }

    /// Set the pressure solve's relative tolerance (0 < tol < 1) and iteration cap (≥ 1).
    pub fn set_tolerance(
        &mut self,
        tolerance: f64,
        max_iterations: usize,
    ) -> Result<(), FluidError> {
        validate_tolerance(tolerance, max_iterations)?;
        self.cfg.tolerance = tolerance;
        self.cfg.max_iterations = max_iterations;
        Ok(())
    }

    // ------------------------------------------------------------------ obstacles, boundaries

    /// Mark solid obstacle cells (`true` = solid, one entry per cell, x fastest). Faces of
    /// solid cells get zero velocity and Neumann pressure; vapour inside solids is removed and
    /// its mass (kg) returned.
    pub fn set_solid_mask(&mut self, mask: &[bool]) -> Result<f64, FluidError> {
        let n = self.cfg.grid.cell_count();
        if mask.len() != n {
            return Err(FluidError::WrongLength {
                field: "solid mask",
                got: mask.len(),
                expected: n,
            });
        }
        self.solid = mask.to_vec();
        self.rebuild_boundaries();
        let removed = self
            .scalars
            .clear_solid(&self.solid, self.cfg.grid.cell_volume());
        self.projection.clear_solid(&self.solid);
        Ok(removed)
    }

    /// Mark as solid every cell whose centre has `sdf(centre) < 0` (a signed distance, m,
    /// negative inside the obstacle, e.g. terrain). Returns the vapour mass removed (kg).
    pub fn set_solid_sdf<F>(&mut self, sdf: F) -> Result<f64, FluidError>
    where
        F: Fn(&Vector3<f64>) -> f64 + Sync,
    {
        let mask: Vec<bool> = self.cell_values(&|x| sdf(x) < 0.0);
        self.set_solid_mask(&mask)
    }

    /// Recompute the fixed faces (walls, inflow, wind, solid faces), the pressure operator and
    /// (lazily) the diffusion operators.
    fn rebuild_boundaries(&mut self) {
        let c = &self.cfg;
        self.constraints =
            FaceConstraints::build(&c.grid, &c.boundaries, &c.wind, &self.solid, &self.vel);
        FaceConstraints::mark_walls(&c.boundaries, &mut self.vel);
        self.projection.set_solid(&self.solid);
        self.diffusion.invalidate();
        self.constraints.enforce(&mut self.vel);
    }

    // ------------------------------------------------------------------ initial conditions

    /// Set the velocity to `f(x)` (m/s) sampled at every face centre, then apply the boundary
    /// conditions (not projected: call [`project`](Self::project) for a divergence-free start).
    pub fn set_velocity_fn<F>(&mut self, f: F)
    where
        F: Fn(&Vector3<f64>) -> Vector3<f64> + Sync,
    {
        let g = &self.cfg.grid;
        for a in 0..3 {
            let comp = self.vel.component_mut(a);
            let n = comp.n;
            let off = comp.offset;
            comp.data.par_iter_mut().enumerate().for_each(|(idx, v)| {
                let (i, j, k) = (idx % n[0], (idx / n[0]) % n[1], idx / (n[0] * n[1]));
                let x = g.origin
                    + g.cell_size
                        * Vector3::new(i as f64 + off[0], j as f64 + off[1], k as f64 + off[2]);
                *v = f(&x)[a];
            });
        }
        self.constraints.enforce(&mut self.vel);
    }

    /// Edit the face velocities (m/s) in place: `f` gets the data of the three components
    /// (`u`, `v`, `w`, the layout of [`velocity`](Self::velocity), x fastest), then the
    /// boundary conditions are applied again exactly as [`set_velocity_fn`](Self::set_velocity_fn)
    /// applies them: fixed faces ([`fixed_faces`](Self::fixed_faces)) get their boundary values
    /// back and periodic copy faces are synced from face 0. Writing `v` to a face here gives
    /// the same state, bit for bit, as a `set_velocity_fn` whose function returns `v` there
    /// and the old value elsewhere, at the cost of the faces written plus the fixed faces
    /// instead of a call per face (issue 12: the drop exchange's sparse write-back). Not
    /// projected.
    pub fn edit_velocity<R, F>(&mut self, f: F) -> R
    where
        F: FnOnce([&mut [f64]; 3]) -> R,
    {
        let MacVelocity { u, v, w } = &mut self.vel;
        let out = f([&mut u.data, &mut v.data, &mut w.data]);
        self.constraints.enforce(&mut self.vel);
        out
    }

    /// Fill the velocity with the configured wind profile and project it.
    pub fn fill_wind(&mut self) -> SolveStats {
        let w = self.cfg.wind;
        self.set_velocity_fn(|x| w.velocity(x.z));
        self.project()
    }

    /// Set the vapour density to `f(x)` (kg/m³, ≥ 0, finite) at cell centres; solid cells get 0.
    pub fn set_vapour_fn<F>(&mut self, f: F) -> Result<(), FluidError>
    where
        F: Fn(&Vector3<f64>) -> f64 + Sync,
    {
        let vals = self.cell_values(&f);
        self.scalars.set_vapour(vals, &self.solid)
    }

    /// Set the temperature to `f(x)` (K, > 0, finite) at cell centres.
    pub fn set_temperature_fn<F>(&mut self, f: F) -> Result<(), FluidError>
    where
        F: Fn(&Vector3<f64>) -> f64 + Sync,
    {
        let vals = self.cell_values(&f);
        self.scalars.set_temperature(vals)
    }

    /// Replace the temperature by `values` (K, > 0 and finite; one per cell, x fastest): the
    /// same state as [`set_temperature_fn`](Self::set_temperature_fn) returning `values[idx]`
    /// at the centre of cell `idx`, without a call per cell.
    ///
    /// # Errors
    /// [`FluidError::WrongLength`] or an invalid value (nothing changes).
    pub fn set_temperature(&mut self, values: Vec<f64>) -> Result<(), FluidError> {
        let n = self.cfg.grid.cell_count();
        if values.len() != n {
            return Err(FluidError::WrongLength {
                field: "temperature",
                got: values.len(),
                expected: n,
            });
        }
        self.scalars.set_temperature(values)
    }

    fn cell_values<T, F>(&self, f: &F) -> Vec<T>
    where
        T: Send,
        F: Fn(&Vector3<f64>) -> T + Sync,
    {
        let g = &self.cfg.grid;
        let [nx, ny, _] = g.dims;
        (0..g.cell_count())
            .into_par_iter()
            .map(|idx| f(&g.cell_centre(idx % nx, (idx / nx) % ny, idx / (nx * ny))))
            .collect()
    }

    // ------------------------------------------------------------------ the step

    /// Advance by `dt` (s, > 0): buoyancy, self-advection, viscous diffusion, projection
    /// (Stam 1999's order), then sources, advection, diffusion, ageing and lifetime removal of
    /// the scalars with the projected velocity.
    pub fn step(&mut self, dt: f64) -> Result<StepReport, FluidError> {
        positive("dt", dt, "> 0 s and finite")?;
        // Run the whole step on a rayon worker: its parallel loops then start without
        // injecting a job from outside the pool and blocking the caller for each of them
        // (hundreds per step in the multigrid V-cycles).
        let mut out = None;
        rayon::scope(|s| s.spawn(|_| out = Some(self.step_on_pool(dt))));
        out.expect("the spawned step ran")
    }

    fn step_on_pool(&mut self, dt: f64) -> Result<StepReport, FluidError> {
        let h = self.cfg.grid.cell_size;
        let mut tm = StepTimings::default();
        let mut clock = std::time::Instant::now();
        let mut lap = |t: &mut f64| {
            let now = std::time::Instant::now();
            *t = (now - clock).as_secs_f64();
            clock = now;
        };
        let air = self.ambient_air();
        let inputs = BuoyancyInputs {
            dims: self.cfg.grid.dims,
            vapour: &self.scalars.field(ScalarKind::Vapour).data,
            temperature: &self.scalars.field(ScalarKind::Temperature).data,
            solid: &self.solid,
        };
        let (model, g) = (self.cfg.buoyancy, self.cfg.gravity);
        self.buoyancy
            .apply(model, g, &air, &inputs, &mut self.vel.w, dt);
        self.constraints.enforce(&mut self.vel);
        lap(&mut tm.forces);
        let m = self.vel.max_abs();
        let cfl = m[0].max(m[1]).max(m[2]) * dt / h;
        for a in 0..3 {
            self.vel_old
                .component_mut(a)
                .data
                .copy_from_slice(&self.vel.component(a).data);
        }
        let old = &self.vel_old;
        let (scheme, rk2) = (self.cfg.advection, self.cfg.rk2_backtrace);
        for a in 0..3 {
            let comp = self.vel.component_mut(a);
            let full = IndexBox::full(comp.n);
            advect_field_buffered(comp, old, dt, h, scheme, full, rk2, &mut self.scratch);
        }
        self.constraints.enforce(&mut self.vel);
        lap(&mut tm.advect_velocity);
        let viscosity = (self.cfg.viscosity > 0.0).then(|| {
            let coef = self.cfg.viscosity * dt / (h * h);
            let s = self.diffusion.velocity(
                &mut self.vel,
                &self.constraints,
                &self.cfg.boundaries,
                self.cfg.grid.dims,
                coef,
                self.cfg.diffusion_solver,
            );
            self.constraints.enforce(&mut self.vel);
            s
        });
        lap(&mut tm.diffuse_velocity);
        let pressure = self.project();
        lap(&mut tm.project);
        let sc = self.scalars.transport(
            &self.cfg,
            &self.vel,
            &self.solid,
            self.periodic,
            &mut self.diffusion,
            &mut self.scratch,
            dt,
        );
        lap(&mut tm.scalars);
        self.time += dt;
        Ok(StepReport {
            pressure,
            viscosity,
            cfl,
            scalar_substeps: sc.substeps,
            scalar_cells_advected: sc.cells_advected,
            vapour: sc.budget,
            timings: tm,
        })
    }

    /// Moist-air density (kg/m³) of every cell by Eq. (16) with `e = e_amb + ρ_v R_v T`.
    pub fn air_density_field(&self) -> Vec<f64> {
        let air = self.ambient_air();
        let t = &self.scalars.field(ScalarKind::Temperature).data;
        let v = &self.scalars.field(ScalarKind::Vapour).data;
        (0..self.cfg.grid.cell_count())
            .into_par_iter()
            .map(|idx| air.cloud_density(t[idx], v[idx]))
            .collect()
    }

    /// Make the velocity discretely divergence-free (Eq. 15): solve `L ψ = −h ∇·u` with the
    /// configured solver and subtract the face gradient of ψ (ψ = p Δt / (ρ h), m/s).
    pub fn project(&mut self) -> SolveStats {
        let (tol, maxit) = (self.cfg.tolerance, self.cfg.max_iterations);
        let stats = self
            .projection
            .project(&mut self.vel, &self.solid, tol, maxit);
        self.constraints.enforce(&mut self.vel);
        stats
    }

    /// Discrete divergence `∇·u` of every cell (1/s); 0 in solid cells.
    pub fn divergence(&self) -> Vec<f64> {
        let g = &self.cfg.grid;
        crate::projection::divergence(&self.vel, &self.solid, g.dims, g.cell_size)
    }

    /// Largest |∇·u| over fluid cells (1/s).
    pub fn max_abs_divergence(&self) -> f64 {
        self.divergence().iter().fold(0.0f64, |m, x| m.max(x.abs()))
    }

    /// Kinetic energy per unit density `½ Σ_faces u_f² h³` (m⁵ s⁻², i.e. J per kg m⁻³),
    /// counting each periodic duplicate face once.
    pub fn kinetic_energy(&self) -> f64 {
        let vol = self.cfg.grid.cell_volume();
        let d = self.cfg.grid.dims;
        let mut e = 0.0;
        for a in 0..3 {
            let f = self.vel.component(a);
            for k in 0..f.n[2] {
                for j in 0..f.n[1] {
                    for i in 0..f.n[0] {
                        let c = [i, j, k];
                        if self.periodic[a] && c[a] == d[a] {
                            continue;
                        }
                        e += f.at(i, j, k).powi(2);
                    }
                }
            }
        }
        0.5 * e * vol
    }

    /// Pressure (Pa) of every cell for a reference air density `rho` (kg/m³) and the `dt` (s)
    /// of the last projection: `p = ψ ρ h / Δt`.
    pub fn pressure(&self, rho: f64, dt: f64) -> Vec<f64> {
        let s = rho * self.cfg.grid.cell_size / dt;
        self.projection.potential().iter().map(|p| p * s).collect()
    }

    /// Remove the mean of the stored pressure potential over fluid cells (it is defined up to a
    /// constant in a closed box).
    pub fn remove_mean_pressure(&mut self) {
        self.projection.remove_mean();
    }

    // ------------------------------------------------------------------ coupling

    /// Whether `x` (m) lies inside the grid.
    pub fn contains(&self, x: &Vector3<f64>) -> bool {
        self.cfg.grid.cell_of(x).is_some()
    }

    /// Trilinearly interpolated air velocity (m/s) at `x` (m): the drops' air velocity of step
    /// B6. Outside the grid the nearest boundary values are used (use
    /// [`contains`](Self::contains) to choose another ambient value).
    #[inline]
    pub fn sample_velocity(&self, x: &Vector3<f64>) -> Vector3<f64> {
        crate::exchange::sample_velocity(&self.cfg.grid, &self.vel, x)
    }

    /// Moist-air density (kg/m³) at `x` (m) by Eq. (16) from the interpolated temperature and
    /// vapour density.
    pub fn sample_air_density(&self, x: &Vector3<f64>) -> f64 {
        let air = self.ambient_air();
        crate::exchange::sample_air_density(&self.cfg.grid, &self.scalars, &air, x)
    }

    /// Interpolated vapour density (kg/m³) at `x` (m).
    pub fn sample_vapour(&self, x: &Vector3<f64>) -> f64 {
        let s = self.cfg.grid.to_cells(x);
        self.scalars.field(ScalarKind::Vapour).sample_cells(s)
    }

    /// Add `mass` (kg, ≥ 0, finite) of vapour at `x` (m), spread trilinearly over the
    /// surrounding fluid cells; the total vapour mass grows by exactly `mass` (round-off).
    /// Refused (nothing added) outside the grid or inside a solid, so a ledger can keep it.
    pub fn add_vapour(&mut self, x: &Vector3<f64>, mass: f64) -> Result<(), FluidError> {
        self.scalars
            .add_vapour(&self.cfg.grid, &self.solid, x, mass)
    }

    /// Add `mass` (kg) of vapour to cell `(i, j, k)`.
    pub fn add_vapour_cell(&mut self, cell: [usize; 3], mass: f64) -> Result<(), FluidError> {
        self.scalars
            .add_vapour_cell(&self.cfg.grid, &self.solid, cell, mass)
    }

    /// Add momentum `p` (kg m/s, finite) at `x` (m): each face near `x` gains
    /// `Δu = p_a w / (ρ_air V)` with `V = h³` and ρ_air the local moist-air density, so that
    /// `Σ ρ_air V Δu = p`. Fixed faces (walls, solids) are skipped and the weights renormalised.
    /// The next projection removes the divergent part.
    pub fn add_momentum(&mut self, x: &Vector3<f64>, p: &Vector3<f64>) -> Result<(), FluidError> {
        let air = self.ambient_air();
        let target = ExchangeTarget {
            grid: &self.cfg.grid,
            vel: &mut self.vel,
            constraints: &self.constraints,
            solid: &self.solid,
            scalars: &self.scalars,
            air: &air,
        };
        crate::exchange::add_momentum(target, x, p)
    }

    /// Add the impulses `(x, J)` (positions m, impulses N·s = kg m/s, e.g. a drag force times Δt)
    /// of a set of drops: each is splatted like [`add_momentum`](Self::add_momentum), with the
    /// trilinear weights of [`sample_velocity`](Self::sample_velocity) (renormalised over the
    /// free faces), so the grid's momentum `ρ Σ_faces u h³` grows by `Σ J` to round-off (the
    /// two-way coupling of issue 12). Every point is checked first: on an error nothing is added.
    pub fn add_impulses(
        &mut self,
        impulses: &[(Vector3<f64>, Vector3<f64>)],
    ) -> Result<(), FluidError> {
        for (x, j) in impulses {
            for a in 0..3 {
                crate::error::finite("impulse", j[a])?;
            }
            self.cfg.grid.fluid_cell_of(x, &self.solid)?;
        }
        for (x, j) in impulses {
            self.add_momentum(x, j)?;
        }
        Ok(())
    }

    /// The faces of velocity component `a` (0 = u, 1 = v, 2 = w) that the boundary conditions
    /// hold fixed (`true`): domain walls, inflow and wind faces, faces touching a solid cell.
    /// Same layout as [`velocity`](Self::velocity)`().component(a).data` (x fastest). On a
    /// periodic axis the last face along the component's own axis is a stored copy of face 0:
    /// it is free here, but face writes must go to face 0.
    pub fn fixed_faces(&self, a: usize) -> Vec<bool> {
        crate::exchange::fixed_faces(&self.vel, &self.constraints, a.min(2))
    }

    /// Face-level two-way coupling (issue 12): add the velocity increments `du[a][f]` (m/s) to
    /// every face `f` of component `a`, in the layout of [`velocity`](Self::velocity) (dense,
    /// one entry per stored face). Free faces change by exactly `du`, so the grid's momentum
    /// `ρ Σ_f u_f h³` grows by `ρ h³ Σ_free du` (to the round-off of the sum, tested); fixed
    /// faces ([`fixed_faces`](Self::fixed_faces)) keep their boundary value and the part they
    /// refuse, `Σ_fixed du h³` per component (m⁴/s; times ρ the momentum given to walls and
    /// solids, kg m/s), is returned. The entry of a periodic copy face must be 0. A momentum
    /// source `f` (N/m³) over `Δt` is `du = f Δt / ρ`. The next projection removes the divergent
    /// part, as for any force. Checked first (lengths, finite values): on an error nothing
    /// changes.
    pub fn add_face_velocity(&mut self, du: [&[f64]; 3]) -> Result<Vector3<f64>, FluidError> {
        let vol = self.cfg.grid.cell_volume();
        crate::exchange::add_face_velocity(&mut self.vel, &self.constraints, du, vol)
    }

    /// Sparse face impulses: add `J` (kg m/s) to each listed face `(index, J)` of component `a`
    /// (0 = u, 1 = v, 2 = w; index in the component's layout), i.e. `Δu_f = J / (ρ h³)` with
    /// `rho` (kg/m³, > 0) the air density of the face's control volume `h³`. Impulses on fixed
    /// faces are not applied and their sum (kg m/s) is returned, so applied + returned = `Σ J`
    /// exactly. Checked first (component, index range, no periodic copy face, finite `J`,
    /// `rho`): on an error nothing changes.
    pub fn add_face_impulses(
        &mut self,
        a: usize,
        impulses: &[(usize, f64)],
        rho: f64,
    ) -> Result<f64, FluidError> {
        let vol = self.cfg.grid.cell_volume();
        crate::exchange::add_face_impulses(&mut self.vel, &self.constraints, a, impulses, rho, vol)
    }

    /// `Σ_faces u_f h³` per component (m⁴/s), each periodic duplicate face counted once: times
    /// the air density, the momentum of the grid (kg m/s).
    pub fn velocity_volume_integral(&self) -> Vector3<f64> {
        let vol = self.cfg.grid.cell_volume();
        let d = self.cfg.grid.dims;
        let mut out = Vector3::zeros();
        for a in 0..3 {
            let f = self.vel.component(a);
            let mut s = 0.0;
            for k in 0..f.n[2] {
                for j in 0..f.n[1] {
                    for i in 0..f.n[0] {
                        if self.periodic[a] && [i, j, k][a] == d[a] {
                            continue;
                        }
                        s += f.at(i, j, k);
                    }
                }
            }
            out[a] = s * vol;
        }
        out
    }

    /// Advance only the vapour by one explicit forward-Euler, central-difference advection step
    /// (see [`advection::forward_euler_central`](crate::advection::forward_euler_central)):
    /// unstable at any CFL, kept to show in the tests what the semi-Lagrangian step avoids.
    pub fn advect_vapour_forward_euler(&mut self, dt: f64) -> Result<(), FluidError> {
        positive("dt", dt, "> 0 s and finite")?;
        let h = self.cfg.grid.cell_size;
        forward_euler_central(self.scalars.field_mut(ScalarKind::Vapour), &self.vel, dt, h);
        Ok(())
    }

    /// Total vapour mass `Σ ρ_v h³` over the grid (kg).
    pub fn total_vapour_mass(&self) -> f64 {
        self.scalars.total_vapour_mass(self.cfg.grid.cell_volume())
    }

    /// The vapour density field (kg/m³).
    pub fn vapour_field(&self) -> ScalarView<'_> {
        self.view(ScalarKind::Vapour)
    }

    /// The temperature field (K).
    pub fn temperature_field(&self) -> ScalarView<'_> {
        self.view(ScalarKind::Temperature)
    }

    /// Mass-weighted mean age of the vapour in every cell (s); 0 where there is none.
    pub fn vapour_age(&self) -> Vec<f64> {
        self.scalars.vapour_age()
    }

    /// A view of the scalar `kind`.
    pub fn scalar_field(&self, kind: ScalarKind) -> ScalarView<'_> {
        self.view(kind)
    }

    fn view(&self, kind: ScalarKind) -> ScalarView<'_> {
        ScalarView {
            dims: self.cfg.grid.dims,
            origin: self.cfg.grid.origin,
            cell_size: self.cfg.grid.cell_size,
            values: &self.scalars.field(kind).data,
        }
    }
}
