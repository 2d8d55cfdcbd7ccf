//! The Stable Fluids solver of Eqs. (14)–(15) (Stam 1999) on a MAC grid, with the moist-air
//! buoyancy of Eqs. (16)–(17), transported vapour / temperature / age, and the coupling calls
//! that the spray and cloud stages need.

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::advection::{AdvectionScheme, IndexBox, MassTransport, donor_cell_step};
use crate::boundary::{Boundaries, Boundary, Wind};
use crate::error::{FluidError, finite, non_negative, positive};
use crate::grid::{Axis, Field, GridSpec, MacVelocity};
use crate::moist_air::{moist_air_density, vapour_pressure};
use crate::solvers::{LinearSolver, SolveStats, SolverKind};
use crate::stencil::{INACTIVE, Stencil, remove_mean};

/// The buoyancy added to `f` in Eq. (14), acting along z (up).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Buoyancy {
    /// No buoyancy.
    None,
    /// Eq. (17) as printed: `((ρ_l − ρ_u)/ρ_l) g` on each z-face from the moist-air densities
    /// (Eq. 16) of the cells below (l) and above (u) it.
    Eq17,
    /// Parcel buoyancy relative to the ambient air, `a = (ρ − ρ_amb)/ρ · g` with ρ the face
    /// average of Eq. (16) and ρ_amb that of the ambient temperature and vapour pressure
    /// (the default: Eq. 17 gives a cloud no net lift, see the docs' errata).
    #[default]
    Parcel,
    /// Boussinesq buoyancy (the paper's future work), `a_z = α_T (T − T_amb) − α_v ρ_v`.
    Boussinesq {
        /// Thermal coefficient α_T (m s⁻² K⁻¹); `g / T_amb` for an ideal gas.
        alpha_t: f64,
        /// Vapour (cloud-load) coefficient α_v (m⁴ kg⁻¹ s⁻²); positive pulls loaded air down,
        /// negative (about `−0.608 g / ρ_air`) treats ρ_v as lighter-than-air vapour.
        alpha_v: f64,
    },
}

/// A persistent source applied at every step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Source {
    /// Vapour injected at `position` (m) at `rate` (kg/s), trilinearly spread.
    Vapour {
        /// Where (m).
        position: Vector3<f64>,
        /// Mass rate (kg/s, ≥ 0).
        rate: f64,
    },
    /// The cell containing `position` (m) is held at `temperature` (K).
    Temperature {
        /// Where (m).
        position: Vector3<f64>,
        /// Temperature held (K, > 0).
        temperature: f64,
    },
}

/// Everything the solver needs, validated once by [`StableFluids::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct FluidConfig {
    /// The grid: choose origin and dims to cover only the region the cloud can reach.
    pub grid: GridSpec,
    /// Conditions on the six faces.
    pub boundaries: Boundaries,
    /// Kinematic viscosity ν (m²/s, ≥ 0; 0 skips the diffusion solve). Air: 1.5e-5.
    pub viscosity: f64,
    /// Diffusivity κ of vapour and temperature (m²/s, ≥ 0; 0 skips the solve).
    pub scalar_diffusivity: f64,
    /// Advection scheme of velocity and scalars.
    pub advection: AdvectionScheme,
    /// Mass accounting of the scalars.
    pub mass_transport: MassTransport,
    /// Pressure (and diffusion) solver.
    pub pressure_solver: SolverKind,
    /// Relative residual `‖b − A p‖/‖b‖` at which the pressure solve stops (0 < tol < 1).
    pub tolerance: f64,
    /// Iteration cap of the pressure solve (≥ 1).
    pub max_iterations: usize,
    /// Buoyancy model.
    pub buoyancy: Buoyancy,
    /// Gravitational acceleration magnitude g (m/s², ≥ 0); gravity points along −z.
    pub gravity: f64,
    /// Ambient air temperature T_amb (K, > 0); also the initial temperature and inflow value.
    pub ambient_temperature: f64,
    /// Ambient air pressure p in Eq. (16) (Pa, > 0), held uniform (hydrostatic variation
    /// ignored, see the docs).
    pub ambient_pressure: f64,
    /// Ambient vapour pressure e_amb (Pa, ≥ 0), added to `ρ_v R_v T` of the cloud vapour.
    pub ambient_vapour_pressure: f64,
    /// Wind used by [`Boundary::Wind`] faces and [`StableFluids::fill_wind`].
    pub wind: Wind,
    /// Vapour is removed where its mass-weighted age reaches this lifetime (s, > 0), the
    /// paper's B4; `None` keeps it for ever.
    pub vapour_lifetime: Option<f64>,
    /// Persistent sources.
    pub sources: Vec<Source>,
    /// Refuse grids whose estimated memory exceeds this (bytes).
    pub memory_limit_bytes: u64,
    /// Trace characteristics with the second-order midpoint rule (Stam 1999) instead of one
    /// Euler step (as Stam 2003's code). Default false (speed); one extra velocity sample per point.
    pub rk2_backtrace: bool,
    /// Advect scalars only in the bounding box of non-ambient cells plus a CFL margin (exact:
    /// cells outside cannot change). Default true.
    pub skip_empty_scalar_cells: bool,
}

impl FluidConfig {
    /// Defaults for air at 20 °C and 1013.25 hPa on `grid`: closed box, ν = 1.5e-5 m²/s,
    /// semi-Lagrangian advection, MGPCG to 1e-6, parcel buoyancy, g = 9.81 m/s², 8 GiB cap.
    pub fn new(grid: GridSpec) -> Self {
        Self {
            grid,
            boundaries: Boundaries::closed_box(),
            viscosity: 1.5e-5,
            scalar_diffusivity: 0.0,
            advection: AdvectionScheme::SemiLagrangian,
            mass_transport: MassTransport::Report,
            pressure_solver: SolverKind::MgPcg,
            tolerance: 1e-6,
            max_iterations: 200,
            buoyancy: Buoyancy::Parcel,
            gravity: 9.81,
            ambient_temperature: 293.15,
            ambient_pressure: 101325.0,
            ambient_vapour_pressure: 0.0,
            wind: Wind::Calm,
            vapour_lifetime: None,
            sources: Vec::new(),
            memory_limit_bytes: 8 << 30,
            skip_empty_scalar_cells: true,
            rk2_backtrace: false,
        }
    }

    /// Check every parameter; the error names the field, the value and the allowed range.
    pub fn validate(&self) -> Result<(), FluidError> {
        self.grid.validate()?;
        self.boundaries.validate()?;
        non_negative("viscosity", self.viscosity, ">= 0 m^2/s and finite")?;
        non_negative(
            "scalar_diffusivity",
            self.scalar_diffusivity,
            ">= 0 m^2/s and finite",
        )?;
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(FluidError::InvalidParameter {
                field: "tolerance",
                value: self.tolerance,
                allowed: "0 < tolerance < 1",
            });
        }
        if self.max_iterations == 0 {
            return Err(FluidError::InvalidDimension {
                field: "max_iterations",
                value: 0,
                allowed: ">= 1",
            });
        }
        if let SolverKind::GaussSeidel { sweeps: 0 } = self.pressure_solver {
            return Err(FluidError::InvalidDimension {
                field: "GaussSeidel sweeps",
                value: 0,
                allowed: ">= 1",
            });
        }
        non_negative("gravity", self.gravity, ">= 0 m/s^2 and finite")?;
        positive(
            "ambient_temperature",
            self.ambient_temperature,
            "> 0 K and finite",
        )?;
        positive(
            "ambient_pressure",
            self.ambient_pressure,
            "> 0 Pa and finite",
        )?;
        non_negative(
            "ambient_vapour_pressure",
            self.ambient_vapour_pressure,
            ">= 0 Pa and finite",
        )?;
        if self.ambient_vapour_pressure >= self.ambient_pressure {
            return Err(FluidError::InvalidParameter {
                field: "ambient_vapour_pressure",
                value: self.ambient_vapour_pressure,
                allowed: "< ambient_pressure",
            });
        }
        if let Buoyancy::Boussinesq { alpha_t, alpha_v } = self.buoyancy {
            finite("Boussinesq alpha_t", alpha_t)?;
            finite("Boussinesq alpha_v", alpha_v)?;
        }
        self.wind.validate()?;
        if let Some(l) = self.vapour_lifetime {
            positive("vapour_lifetime", l, "> 0 s and finite")?;
        }
        for s in &self.sources {
            match s {
                Source::Vapour { position, rate } => {
                    for a in 0..3 {
                        finite("Source::Vapour position", position[a])?;
                    }
                    non_negative("Source::Vapour rate", *rate, ">= 0 kg/s and finite")?;
                }
                Source::Temperature {
                    position,
                    temperature,
                } => {
                    for a in 0..3 {
                        finite("Source::Temperature position", position[a])?;
                    }
                    positive(
                        "Source::Temperature temperature",
                        *temperature,
                        "> 0 K and finite",
                    )?;
                }
            }
            let p = match s {
                Source::Vapour { position, .. } | Source::Temperature { position, .. } => position,
            };
            if self.grid.cell_of(p).is_none() {
                return Err(FluidError::PointOutside {
                    x: p.x,
                    y: p.y,
                    z: p.z,
                    reason: "a source outside the grid",
                });
            }
        }
        let bytes = estimate_bytes(self.grid.dims);
        if bytes > self.memory_limit_bytes {
            return Err(FluidError::TooLarge {
                dims: self.grid.dims,
                bytes,
                limit: self.memory_limit_bytes,
            });
        }
        Ok(())
    }
}

/// Estimated memory of the solver state for a grid of `dims` cells (bytes): about 330 bytes
/// per cell (velocity and its advection scratch, pressure and CG vectors, multigrid levels,
/// three scalars and their scratch).
pub fn estimate_bytes(dims: [usize; 3]) -> u64 {
    let cells = dims.iter().map(|&d| d as u64 + 1).product::<u64>();
    cells.saturating_mul(330)
}

/// A read-only view of a cell-centred scalar (for `.vti` output and rendering).
#[derive(Debug, Clone, Copy)]
pub struct ScalarView<'a> {
    /// Cells along x, y, z.
    pub dims: [usize; 3],
    /// Lower corner of the grid (m); cell centres sit at `origin + h (i + ½, j + ½, k + ½)`.
    pub origin: Vector3<f64>,
    /// Cell size h (m).
    pub cell_size: f64,
    /// Values, x fastest (unit of the field: kg/m³ for vapour, K for temperature).
    pub values: &'a [f64],
}

/// The vapour mass budget of one step (all kg). Balance:
/// `end = start + injected − boundary_outflow + correction + advection_defect − removed_lifetime`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VapourBudget {
    /// Mass at the start of the scalar phase (includes point additions since the last step).
    pub start_kg: f64,
    /// Mass injected by the persistent [`Source::Vapour`] sources this step.
    pub injected_kg: f64,
    /// Mass just before advection.
    pub before_advection_kg: f64,
    /// Mass just after advection (and correction).
    pub after_advection_kg: f64,
    /// Net mass carried out through non-periodic domain faces: exact for
    /// [`MassTransport::FluxForm`], an upwind estimate `Σ u_n ρ_v h² Δt` otherwise.
    pub boundary_outflow_kg: f64,
    /// Mass added by [`MassTransport::GlobalCorrection`] (0 otherwise).
    pub correction_kg: f64,
    /// What advection created or destroyed beyond the outflow: `after − (before − outflow)`
    /// before any correction is added back; round-off for `FluxForm` and `GlobalCorrection`.
    pub advection_defect_kg: f64,
    /// Mass removed because its age reached `vapour_lifetime` (paper B4).
    pub removed_lifetime_kg: f64,
    /// Mass at the end of the step.
    pub end_kg: f64,
}

/// What one [`StableFluids::step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// The pressure solve.
    pub pressure: SolveStats,
    /// The velocity diffusion solves (the worst of the three components), if ν > 0.
    pub viscosity: Option<SolveStats>,
    /// CFL number `max|u| Δt / h` of the velocity that advected this step.
    pub cfl: f64,
    /// Donor-cell sub-steps used by [`MassTransport::FluxForm`] (1 otherwise).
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

/// A cached implicit-diffusion operator with its solvers (multigrid CG, diagonal CG, in-place
/// Gauss–Seidel for `ν Δt / h² < 0.01`).
type DiffusionSolvers = (
    Stencil,
    crate::solvers::MgPcg,
    crate::solvers::JacobiCg,
    crate::solvers::InPlaceGaussSeidel,
);

/// The spray-cloud solver: state (velocity, pressure, vapour, temperature, age) on a MAC grid.
pub struct StableFluids {
    cfg: FluidConfig,
    periodic: [bool; 3],
    vel: MacVelocity,
    solid: Vec<bool>,
    fixed: [Vec<(usize, f64)>; 3],
    pressure: Vec<f64>,
    stencil: Stencil,
    solver: Box<dyn LinearSolver>,
    /// Cached implicit-diffusion operators and solvers: u, v, w faces and cells.
    diffusion: [Option<DiffusionSolvers>; 4],
    /// Scratch of the velocity diffusion solves: right-hand side and solution.
    diff_b: Vec<f64>,
    diff_x: Vec<f64>,
    /// Scratch: the moist-air density of every cell for the buoyancy (kg/m³).
    rho: Vec<f64>,
    vapour: Field,
    age_mass: Field,
    temperature: Field,
    time: f64,
    /// Scratch: the velocity before self-advection, an advection buffer, the projection rhs.
    vel_old: MacVelocity,
    scratch: Vec<f64>,
    rhs: Vec<f64>,
}

impl std::fmt::Debug for StableFluids {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StableFluids")
            .field("dims", &self.cfg.grid.dims)
            .field("cell_size", &self.cfg.grid.cell_size)
            .field("solver", &self.solver.name())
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
        let cell = |v: f64| Field::new(dims, [0.5; 3], periodic, dims, v);
        let solver = cfg.pressure_solver.build();
        let mut s = Self {
            periodic,
            vel: MacVelocity::new(dims, periodic),
            solid: vec![false; n],
            fixed: [Vec::new(), Vec::new(), Vec::new()],
            pressure: vec![0.0; n],
            stencil: Stencil::from_mask(dims, periodic, &vec![true; n], [false; 6], 0.0, 1.0),
            solver,
            diffusion: [None, None, None, None],
            vapour: cell(0.0),
            age_mass: cell(0.0),
            temperature: cell(cfg.ambient_temperature),
            time: 0.0,
            vel_old: MacVelocity::new(dims, periodic),
            scratch: Vec::new(),
            diff_b: Vec::new(),
            diff_x: Vec::new(),
            rho: Vec::new(),
            rhs: vec![0.0; n],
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

    /// Name of the pressure solver.
    pub fn solver_name(&self) -> String {
        self.solver.name()
    }

    /// Replace the pressure solver (e.g. to compare solvers on one state).
    pub fn set_solver(&mut self, kind: SolverKind) -> Result<(), FluidError> {
        if let SolverKind::GaussSeidel { sweeps: 0 } = kind {
            return Err(FluidError::InvalidDimension {
                field: "GaussSeidel sweeps",
                value: 0,
                allowed: ">= 1",
            });
        }
        self.cfg.pressure_solver = kind;
        self.solver = kind.build();
        Ok(())
    }

    /// Set the pressure solve's relative tolerance (0 < tol < 1) and iteration cap (≥ 1).
    pub fn set_tolerance(
        &mut self,
        tolerance: f64,
        max_iterations: usize,
    ) -> Result<(), FluidError> {
        if !(tolerance > 0.0 && tolerance < 1.0) {
            return Err(FluidError::InvalidParameter {
                field: "tolerance",
                value: tolerance,
                allowed: "0 < tolerance < 1",
            });
        }
        if max_iterations == 0 {
            return Err(FluidError::InvalidDimension {
                field: "max_iterations",
                value: 0,
                allowed: ">= 1",
            });
        }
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
        let vol = self.cfg.grid.cell_volume();
        let mut removed = 0.0;
        for (idx, &s) in self.solid.iter().enumerate() {
            if s {
                removed += self.vapour.data[idx] * vol;
                self.vapour.data[idx] = 0.0;
                self.age_mass.data[idx] = 0.0;
                self.pressure[idx] = 0.0;
            }
        }
        Ok(removed)
    }

    /// Mark as solid every cell whose centre has `sdf(centre) < 0` (a signed distance, m,
    /// negative inside the obstacle, e.g. terrain). Returns the vapour mass removed (kg).
    pub fn set_solid_sdf<F>(&mut self, sdf: F) -> Result<f64, FluidError>
    where
        F: Fn(&Vector3<f64>) -> f64 + Sync,
    {
        let g = self.cfg.grid.clone();
        let [nx, ny, _] = g.dims;
        let mask: Vec<bool> = (0..g.cell_count())
            .into_par_iter()
            .map(|idx| {
                let (i, j, k) = (idx % nx, (idx / nx) % ny, idx / (nx * ny));
                sdf(&g.cell_centre(i, j, k)) < 0.0
            })
            .collect();
        self.set_solid_mask(&mask)
    }

    fn is_solid_cell(&self, i: isize, j: isize, k: isize) -> Option<bool> {
        let d = self.cfg.grid.dims;
        let c = [i, j, k];
        let mut w = [0usize; 3];
        for a in 0..3 {
            if c[a] >= 0 && (c[a] as usize) < d[a] {
                w[a] = c[a] as usize;
            } else if self.periodic[a] {
                w[a] = c[a].rem_euclid(d[a] as isize) as usize;
            } else {
                return None;
            }
        }
        Some(self.solid[self.cfg.grid.index(w[0], w[1], w[2])])
    }

    /// Recompute fixed faces (walls, inflow, wind, solid faces) and the pressure operator.
    fn rebuild_boundaries(&mut self) {
        let g = self.cfg.grid.clone();
        let d = g.dims;
        let h = g.cell_size;
        for a in 0..3 {
            let f = self.vel.component(a);
            let n = f.n;
            let off = f.offset;
            let mut fixed = Vec::new();
            for k in 0..n[2] {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let c = [i, j, k];
                        // cells on both sides of the face along axis a
                        let mut lo = [i as isize, j as isize, k as isize];
                        lo[a] -= 1;
                        let hi = [i as isize, j as isize, k as isize];
                        let s_lo = self.is_solid_cell(lo[0], lo[1], lo[2]);
                        let s_hi = self.is_solid_cell(hi[0], hi[1], hi[2]);
                        let idx = f.index(i, j, k);
                        let pos = g.origin
                            + h * Vector3::new(
                                i as f64 + off[0],
                                j as f64 + off[1],
                                k as f64 + off[2],
                            );
                        if s_lo == Some(true) || s_hi == Some(true) {
                            fixed.push((idx, 0.0));
                            continue;
                        }
                        if !self.periodic[a] && (c[a] == 0 || c[a] == d[a]) {
                            let face = self.cfg.boundaries.faces[2 * a + usize::from(c[a] == d[a])];
                            match face {
                                Boundary::Wall => fixed.push((idx, 0.0)),
                                Boundary::Inflow(v) => fixed.push((idx, v[a])),
                                Boundary::Wind => {
                                    fixed.push((idx, self.cfg.wind.velocity(pos.z)[a]))
                                }
                                Boundary::Open | Boundary::Periodic => {}
                            }
                        }
                    }
                }
            }
            self.fixed[a] = fixed;
        }
        let active: Vec<bool> = self.solid.iter().map(|s| !s).collect();
        let dir = [0, 1, 2, 3, 4, 5].map(|f| self.cfg.boundaries.faces[f] == Boundary::Open);
        self.stencil = Stencil::from_mask(d, self.periodic, &active, dir, 0.0, 1.0);
        self.diffusion = [None, None, None, None];
        self.enforce_velocity_bc();
    }

    /// Set fixed faces to their prescribed values and copy periodic duplicates.
    fn enforce_velocity_bc(&mut self) {
        for a in 0..3 {
            let fixed = &self.fixed[a];
            let f = self.vel.component_mut(a);
            for &(idx, v) in fixed {
                f.data[idx] = v;
            }
        }
        self.sync_periodic();
    }

    fn sync_periodic(&mut self) {
        let d = self.cfg.grid.dims;
        for a in 0..3 {
            if !self.periodic[a] {
                continue;
            }
            let f = self.vel.component_mut(a);
            let n = f.n;
            for k in 0..n[2] {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let c = [i, j, k];
                        if c[a] == d[a] {
                            let mut z = c;
                            z[a] = 0;
                            let v = f.at(z[0], z[1], z[2]);
                            let idx = f.index(i, j, k);
                            f.data[idx] = v;
                        }
                    }
                }
            }
        }
    }

    // ------------------------------------------------------------------ initial conditions

    /// Set the velocity to `f(x)` (m/s) sampled at every face centre, then apply the boundary
    /// conditions (not projected: call [`project`](Self::project) for a divergence-free start).
    pub fn set_velocity_fn<F>(&mut self, f: F)
    where
        F: Fn(&Vector3<f64>) -> Vector3<f64> + Sync,
    {
        let g = self.cfg.grid.clone();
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
        self.enforce_velocity_bc();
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
        for &v in &vals {
            non_negative("vapour density", v, ">= 0 kg/m^3 and finite")?;
        }
        self.vapour.data = vals;
        for (idx, s) in self.solid.iter().enumerate() {
            if *s {
                self.vapour.data[idx] = 0.0;
            }
        }
        self.age_mass.data.iter_mut().for_each(|v| *v = 0.0);
        Ok(())
    }

    /// Set the temperature to `f(x)` (K, > 0, finite) at cell centres.
    pub fn set_temperature_fn<F>(&mut self, f: F) -> Result<(), FluidError>
    where
        F: Fn(&Vector3<f64>) -> f64 + Sync,
    {
        let vals = self.cell_values(&f);
        for &v in &vals {
            positive("temperature", v, "> 0 K and finite")?;
        }
        self.temperature.data = vals;
        Ok(())
    }

    fn cell_values<F>(&self, f: &F) -> Vec<f64>
    where
        F: Fn(&Vector3<f64>) -> f64 + Sync,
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
        self.apply_buoyancy(dt);
        self.enforce_velocity_bc();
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
        let scheme = self.cfg.advection;
        let rk2 = self.cfg.rk2_backtrace;
        for a in 0..3 {
            let comp = self.vel.component_mut(a);
            let full = IndexBox::full(comp.n);
            crate::advection::advect_field_with(
                comp,
                old,
                dt,
                h,
                scheme,
                full,
                rk2,
                &mut self.scratch,
            );
        }
        self.enforce_velocity_bc();
        lap(&mut tm.advect_velocity);
        let viscosity = if self.cfg.viscosity > 0.0 {
            Some(self.diffuse_velocity(dt))
        } else {
            None
        };
        lap(&mut tm.diffuse_velocity);
        let pressure = self.project();
        lap(&mut tm.project);
        let mut report = StepReport {
            pressure,
            viscosity,
            cfl,
            scalar_substeps: 1,
            ..Default::default()
        };
        self.transport_scalars(dt, &mut report);
        lap(&mut tm.scalars);
        report.timings = tm;
        self.time += dt;
        Ok(report)
    }

    fn cell_air_density(&self, idx: usize) -> f64 {
        let t = self.temperature.data[idx];
        let e = self.cfg.ambient_vapour_pressure + vapour_pressure(self.vapour.data[idx], t);
        moist_air_density(t, self.cfg.ambient_pressure, e)
    }

    /// Moist-air density (kg/m³) of every cell by Eq. (16) with `e = e_amb + ρ_v R_v T`.
    pub fn air_density_field(&self) -> Vec<f64> {
        (0..self.cfg.grid.cell_count())
            .into_par_iter()
            .map(|idx| self.cell_air_density(idx))
            .collect()
    }

    fn apply_buoyancy(&mut self, dt: f64) {
        if matches!(self.cfg.buoyancy, Buoyancy::None) || self.cfg.grid.dims[2] < 2 {
            return;
        }
        let gz = -self.cfg.gravity;
        let d = self.cfg.grid.dims;
        let mut rho = std::mem::take(&mut self.rho);
        rho.resize(self.cfg.grid.cell_count(), 0.0);
        rho.par_iter_mut()
            .enumerate()
            .for_each(|(idx, r)| *r = self.cell_air_density(idx));
        let amb = moist_air_density(
            self.cfg.ambient_temperature,
            self.cfg.ambient_pressure,
            self.cfg.ambient_vapour_pressure,
        );
        let t_amb = self.cfg.ambient_temperature;
        let (vap, temp) = (&self.vapour.data, &self.temperature.data);
        let solid = &self.solid;
        let model = self.cfg.buoyancy;
        let slab = d[0] * d[1];
        self.vel
            .w
            .data
            .par_chunks_mut(slab)
            .enumerate()
            .for_each(|(k, ws)| {
                if k == 0 || k == d[2] {
                    return;
                }
                for l in 0..slab {
                    let lo = l + (k - 1) * slab;
                    let up = l + k * slab;
                    if solid[lo] || solid[up] {
                        continue;
                    }
                    let a = match model {
                        Buoyancy::None => 0.0,
                        Buoyancy::Eq17 => crate::moist_air::buoyancy_eq17(rho[lo], rho[up], gz),
                        Buoyancy::Parcel => {
                            crate::moist_air::buoyancy_parcel(0.5 * (rho[lo] + rho[up]), amb, gz)
                        }
                        Buoyancy::Boussinesq { alpha_t, alpha_v } => {
                            alpha_t * (0.5 * (temp[lo] + temp[up]) - t_amb)
                                - alpha_v * 0.5 * (vap[lo] + vap[up])
                        }
                    };
                    ws[l] += a * dt;
                }
            });
        self.rho = rho;
    }

    /// Make the velocity discretely divergence-free (Eq. 15): solve `L ψ = −h ∇·u` with the
    /// configured solver and subtract the face gradient of ψ (ψ = p Δt / (ρ h), m/s).
    pub fn project(&mut self) -> SolveStats {
        let d = self.cfg.grid.dims;
        let mut rhs = std::mem::take(&mut self.rhs);
        rhs.resize(self.cfg.grid.cell_count(), 0.0);
        {
            let v = &self.vel;
            let solid = &self.solid;
            let b = &mut rhs;
            crate::stencil::par_cells(d, b, |idx, i, j, k| {
                if solid[idx] {
                    return 0.0;
                }
                -((v.u.at(i + 1, j, k) - v.u.at(i, j, k))
                    + (v.v.at(i, j + 1, k) - v.v.at(i, j, k))
                    + (v.w.at(i, j, k + 1) - v.w.at(i, j, k)))
            });
        }
        let (tol, maxit) = (self.cfg.tolerance, self.cfg.max_iterations);
        let stats = self
            .solver
            .solve(&self.stencil, &rhs, &mut self.pressure, tol, maxit);
        self.rhs = rhs;
        self.subtract_gradient();
        stats
    }

    fn subtract_gradient(&mut self) {
        let d = self.cfg.grid.dims;
        let p = &self.pressure;
        let flags = &self.stencil.flags;
        let periodic = self.periodic;
        let open = [0, 1, 2, 3, 4, 5].map(|f| self.cfg.boundaries.faces[f] == Boundary::Open);
        for a in 0..3 {
            let comp = self.vel.component_mut(a);
            let n = comp.n;
            let slab = n[0] * n[1];
            comp.data
                .par_chunks_mut(slab)
                .enumerate()
                .for_each(|(k, us)| {
                    for j in 0..n[1] {
                        for i in 0..n[0] {
                            let c = [i, j, k];
                            let m = d[a];
                            // cell indices on the low and high side of the face
                            let (lo, hi): (Option<usize>, Option<usize>) = {
                                let mut cl = c;
                                let mut ch = c;
                                let lo = if c[a] == 0 {
                                    if periodic[a] {
                                        cl[a] = m - 1;
                                        Some(cl)
                                    } else {
                                        None
                                    }
                                } else {
                                    cl[a] = c[a] - 1;
                                    Some(cl)
                                };
                                let hi = if c[a] == m {
                                    if periodic[a] {
                                        ch[a] = 0;
                                        Some(ch)
                                    } else {
                                        None
                                    }
                                } else {
                                    Some(ch)
                                };
                                let ix = |q: [usize; 3]| q[0] + d[0] * (q[1] + d[1] * q[2]);
                                (lo.map(ix), hi.map(ix))
                            };
                            let act = |o: Option<usize>| o.map(|q| flags[q] & INACTIVE == 0);
                            let grad = match (lo, hi) {
                                (Some(l), Some(h)) => {
                                    if act(Some(l)) == Some(true) && act(Some(h)) == Some(true) {
                                        if m == 1 { 0.0 } else { p[h] - p[l] }
                                    } else {
                                        continue;
                                    }
                                }
                                (None, Some(h)) => {
                                    if open[2 * a] && act(Some(h)) == Some(true) {
                                        p[h]
                                    } else {
                                        continue;
                                    }
                                }
                                (Some(l), None) => {
                                    if open[2 * a + 1] && act(Some(l)) == Some(true) {
                                        -p[l]
                                    } else {
                                        continue;
                                    }
                                }
                                (None, None) => continue,
                            };
                            us[i + n[0] * j] -= grad;
                        }
                    }
                });
        }
        self.enforce_velocity_bc();
    }

    /// Discrete divergence `∇·u` of every cell (1/s); 0 in solid cells.
    pub fn divergence(&self) -> Vec<f64> {
        let d = self.cfg.grid.dims;
        let h = self.cfg.grid.cell_size;
        let v = &self.vel;
        let solid = &self.solid;
        let mut out = vec![0.0; self.cfg.grid.cell_count()];
        crate::stencil::par_cells(d, &mut out, |idx, i, j, k| {
            if solid[idx] {
                return 0.0;
            }
            ((v.u.at(i + 1, j, k) - v.u.at(i, j, k))
                + (v.v.at(i, j + 1, k) - v.v.at(i, j, k))
                + (v.w.at(i, j, k + 1) - v.w.at(i, j, k)))
                / h
        });
        out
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
        self.pressure.iter().map(|p| p * s).collect()
    }

    /// The diffusion operator of face component `a` (0–2) or of the cells (3), built once per
    /// mask. Face grids drop the duplicate last face of a periodic axis; fixed faces (walls,
    /// solids, inflow) are inactive, i.e. zero-gradient for their neighbours.
    fn diffusion_operator(&mut self, a: usize) -> &mut DiffusionSolvers {
        if self.diffusion[a].is_none() {
            let d = self.cfg.grid.dims;
            let st = if a == 3 {
                let active: Vec<bool> = self.solid.iter().map(|s| !s).collect();
                Stencil::from_mask(d, self.periodic, &active, [false; 6], 1.0, 0.0)
            } else {
                let comp = self.vel.component(a);
                let mut cd = comp.n;
                if self.periodic[a] {
                    cd[a] = d[a];
                }
                let mut fixed = vec![false; comp.data.len()];
                for &(idx, _) in &self.fixed[a] {
                    fixed[idx] = true;
                }
                let mut active = vec![true; cd[0] * cd[1] * cd[2]];
                for k in 0..cd[2] {
                    for j in 0..cd[1] {
                        for i in 0..cd[0] {
                            active[i + cd[0] * (j + cd[1] * k)] = !fixed[comp.index(i, j, k)];
                        }
                    }
                }
                Stencil::from_mask(cd, self.periodic, &active, [false; 6], 1.0, 0.0)
            };
            self.diffusion[a] = Some((
                st,
                crate::solvers::MgPcg::default(),
                crate::solvers::JacobiCg::default(),
                crate::solvers::InPlaceGaussSeidel::default(),
            ));
        }
        self.diffusion[a].as_mut().expect("built above")
    }

    fn diffuse_velocity(&mut self, dt: f64) -> SolveStats {
        let h = self.cfg.grid.cell_size;
        let coef = self.cfg.viscosity * dt / (h * h);
        let mut worst = SolveStats {
            converged: true,
            ..Default::default()
        };
        for a in 0..3 {
            let cd = self.diffusion_operator(a).0.dims;
            let comp = self.vel.component(a);
            let cn = cd[0] * cd[1] * cd[2];
            let mut gather = std::mem::take(&mut self.diff_b);
            let mut x = std::mem::take(&mut self.diff_x);
            gather.resize(cn, 0.0);
            x.resize(cn, 0.0);
            {
                let (cdata, cn_) = (&comp.data, comp.n);
                gather
                    .par_chunks_mut(cd[0] * cd[1])
                    .zip(x.par_chunks_mut(cd[0] * cd[1]))
                    .enumerate()
                    .for_each(|(k, (g, xs))| {
                        for j in 0..cd[1] {
                            let src = cn_[0] * (j + cn_[1] * k);
                            let dst = cd[0] * j;
                            g[dst..dst + cd[0]].copy_from_slice(&cdata[src..src + cd[0]]);
                            xs[dst..dst + cd[0]].copy_from_slice(&cdata[src..src + cd[0]]);
                        }
                    });
            }
            let (st, solver, jacobi, gs_in_place) = self.diffusion_operator(a);
            st.coef = coef;
            let gs = if coef < 0.01 {
                // I + cL with c ≪ 1: each Gauss–Seidel sweep cuts the error by about (6c)²,
                // two sweeps usually reach the tolerance
                let g = gs_in_place.solve(st, &mut gather, &mut x, 2, 1e-10);
                (g.relative_residual <= 1e-10).then_some(g)
            } else {
                None
            };
            let s = if let Some(g) = gs {
                g
            } else if coef < 0.05 {
                // nearly the identity: diagonal CG converges in a few cheap iterations
                jacobi.solve(st, &gather, &mut x, 1e-10, 500)
            } else {
                solver.solve(st, &gather, &mut x, 1e-10, 500)
            };
            if s.relative_residual > worst.relative_residual || s.iterations > worst.iterations {
                worst = s;
            }
            let flags = std::mem::take(&mut st.flags);
            let comp = self.vel.component_mut(a);
            let cn_ = comp.n;
            let slab = cn_[0] * cn_[1];
            comp.data
                .par_chunks_mut(slab)
                .enumerate()
                .for_each(|(k, out)| {
                    if k >= cd[2] {
                        return; // periodic duplicate layer along z, copied by the boundary pass
                    }
                    for j in 0..cd[1] {
                        let dst = cd[0] * (j + cd[1] * k);
                        let o = &mut out[cn_[0] * j..cn_[0] * j + cd[0]];
                        let (xs, fs) = (&x[dst..dst + cd[0]], &flags[dst..dst + cd[0]]);
                        for i in 0..cd[0] {
                            if fs[i] & INACTIVE == 0 {
                                o[i] = xs[i];
                            }
                        }
                    }
                });
            self.diffusion[a].as_mut().expect("built").0.flags = flags;
            self.diff_b = gather;
            self.diff_x = x;
        }
        self.enforce_velocity_bc();
        worst
    }

    /// Implicit diffusion of a cell scalar with exact conservation of its sum (Neumann
    /// boundaries; the solver's remaining residual is spread back over the active cells).
    fn diffuse_scalar(&mut self, which: usize, dt: f64) {
        let h = self.cfg.grid.cell_size;
        let coef = self.cfg.scalar_diffusivity * dt / (h * h);
        let b = match which {
            0 => self.vapour.data.clone(),
            1 => self.age_mass.data.clone(),
            _ => self.temperature.data.clone(),
        };
        let mut x = b.clone();
        let (st, solver, jacobi, _) = self.diffusion_operator(3);
        st.coef = coef;
        if coef < 0.05 {
            jacobi.solve(st, &b, &mut x, 1e-12, 500);
        } else {
            solver.solve(st, &b, &mut x, 1e-12, 500);
        }
        let mut r = vec![0.0; x.len()];
        st.residual(&b, &x, &mut r);
        let n_act = st
            .flags
            .iter()
            .filter(|f| **f & INACTIVE == 0)
            .count()
            .max(1);
        let corr = r.iter().sum::<f64>() / n_act as f64;
        for (v, f) in x.iter_mut().zip(&st.flags) {
            if f & INACTIVE == 0 {
                *v += corr;
            }
        }
        match which {
            0 => self.vapour.data = x,
            1 => self.age_mass.data = x,
            _ => self.temperature.data = x,
        }
    }

    /// Index box of cells holding vapour or non-ambient temperature, grown by `margin` cells.
    fn scalar_region(&self, margin: usize) -> IndexBox {
        let d = self.cfg.grid.dims;
        if !self.cfg.skip_empty_scalar_cells {
            return IndexBox::full(d);
        }
        let t_amb = self.cfg.ambient_temperature;
        let slab = d[0] * d[1];
        let (v, t, am) = (
            &self.vapour.data,
            &self.temperature.data,
            &self.age_mass.data,
        );
        let init = || ([usize::MAX; 3], [0usize; 3]);
        let (lo, hi) = (0..d[2])
            .into_par_iter()
            .map(|k| {
                let (mut lo, mut hi) = init();
                for j in 0..d[1] {
                    for i in 0..d[0] {
                        let idx = i + d[0] * j + slab * k;
                        if v[idx] != 0.0 || am[idx] != 0.0 || t[idx] != t_amb {
                            let c = [i, j, k];
                            for a in 0..3 {
                                lo[a] = lo[a].min(c[a]);
                                hi[a] = hi[a].max(c[a] + 1);
                            }
                        }
                    }
                }
                (lo, hi)
            })
            .reduce(init, |a, b| {
                (
                    [0, 1, 2].map(|q| a.0[q].min(b.0[q])),
                    [0, 1, 2].map(|q| a.1[q].max(b.1[q])),
                )
            });
        if lo[0] == usize::MAX {
            return IndexBox {
                lo: [0; 3],
                hi: [0; 3],
            };
        }
        let mut b = IndexBox {
            lo: [0; 3],
            hi: [0; 3],
        };
        for a in 0..3 {
            let l = lo[a].saturating_sub(margin);
            let u = (hi[a] + margin).min(d[a]);
            if self.periodic[a] && (lo[a] < margin || hi[a] + margin > d[a]) {
                b.lo[a] = 0;
                b.hi[a] = d[a];
            } else {
                b.lo[a] = l;
                b.hi[a] = u;
            }
        }
        b
    }

    fn transport_scalars(&mut self, dt: f64, report: &mut StepReport) {
        let vol = self.cfg.grid.cell_volume();
        let h = self.cfg.grid.cell_size;
        let mut bud = VapourBudget {
            start_kg: self.total_vapour_mass(),
            ..Default::default()
        };
        // persistent sources
        let sources = self.cfg.sources.clone();
        for s in &sources {
            match *s {
                Source::Vapour { position, rate } => {
                    if rate > 0.0 && self.add_vapour(&position, rate * dt).is_ok() {
                        bud.injected_kg += rate * dt;
                    }
                }
                Source::Temperature {
                    position,
                    temperature,
                } => {
                    if let Some([i, j, k]) = self.cfg.grid.cell_of(&position) {
                        let idx = self.cfg.grid.index(i, j, k);
                        self.temperature.data[idx] = temperature;
                    }
                }
            }
        }
        bud.before_advection_kg = self.total_vapour_mass();
        let m = self.vel.max_abs();
        let cfl = m[0].max(m[1]).max(m[2]) * dt / h;
        let cfl_sum = (m[0] + m[1] + m[2]) * dt / h;
        let t_amb = self.cfg.ambient_temperature;
        match self.cfg.mass_transport {
            MassTransport::FluxForm => {
                let nsub = ((cfl_sum / 0.9).ceil() as usize).max(1);
                report.scalar_substeps = nsub;
                let region = self.scalar_region(nsub + 2);
                report.scalar_cells_advected = region.count();
                let sdt = dt / nsub as f64;
                let mut out = 0.0;
                self.temperature
                    .data
                    .par_iter_mut()
                    .for_each(|t| *t -= t_amb);
                for _ in 0..nsub {
                    out +=
                        donor_cell_step(&mut self.vapour, &self.vel, sdt, h, self.periodic, region);
                    donor_cell_step(&mut self.age_mass, &self.vel, sdt, h, self.periodic, region);
                    donor_cell_step(
                        &mut self.temperature,
                        &self.vel,
                        sdt,
                        h,
                        self.periodic,
                        region,
                    );
                }
                self.temperature
                    .data
                    .par_iter_mut()
                    .for_each(|t| *t += t_amb);
                bud.boundary_outflow_kg = out;
                let after = self.total_vapour_mass();
                bud.advection_defect_kg = after - (bud.before_advection_kg - out);
            }
            MassTransport::Report | MassTransport::GlobalCorrection => {
                let region = self.scalar_region(cfl.ceil() as usize + 3);
                report.scalar_cells_advected = region.count();
                let out = self.estimate_outflow(dt);
                let scheme = self.cfg.advection;
                crate::advection::advect_field_with(
                    &mut self.vapour,
                    &self.vel,
                    dt,
                    h,
                    scheme,
                    region,
                    self.cfg.rk2_backtrace,
                    &mut self.scratch,
                );
                crate::advection::advect_field_with(
                    &mut self.age_mass,
                    &self.vel,
                    dt,
                    h,
                    scheme,
                    region,
                    self.cfg.rk2_backtrace,
                    &mut self.scratch,
                );
                crate::advection::advect_field_with(
                    &mut self.temperature,
                    &self.vel,
                    dt,
                    h,
                    scheme,
                    region,
                    self.cfg.rk2_backtrace,
                    &mut self.scratch,
                );
                for (idx, s) in self.solid.iter().enumerate() {
                    if *s {
                        self.vapour.data[idx] = 0.0;
                        self.age_mass.data[idx] = 0.0;
                    }
                }
                bud.boundary_outflow_kg = out;
                let after = self.total_vapour_mass();
                bud.advection_defect_kg = after - (bud.before_advection_kg - out);
                if self.cfg.mass_transport == MassTransport::GlobalCorrection && after > 0.0 {
                    let target = (bud.before_advection_kg - out).max(0.0);
                    let f = target / after;
                    self.vapour.data.par_iter_mut().for_each(|v| *v *= f);
                    self.age_mass.data.par_iter_mut().for_each(|v| *v *= f);
                    let now = self.total_vapour_mass();
                    bud.correction_kg = now - after;
                }
            }
        }
        bud.after_advection_kg = self.total_vapour_mass();
        if self.cfg.scalar_diffusivity > 0.0 {
            self.diffuse_scalar(0, dt);
            self.diffuse_scalar(1, dt);
            self.diffuse_scalar(2, dt);
            // diffusion conserves the sum exactly up to round-off; fold that into the defect
            let now = self.total_vapour_mass();
            bud.advection_defect_kg += now - bud.after_advection_kg;
            bud.after_advection_kg = now;
        }
        // ageing (mass-weighted age: age_mass = ρ_v · age) and lifetime removal (B4)
        let lifetime = self.cfg.vapour_lifetime;
        let removed: f64 = self
            .vapour
            .data
            .par_iter_mut()
            .zip(self.age_mass.data.par_iter_mut())
            .map(|(v, am)| {
                if *v <= 0.0 {
                    *am = 0.0;
                    return 0.0;
                }
                *am += *v * dt;
                if let Some(l) = lifetime
                    && *am >= l * *v
                {
                    let m = *v;
                    *v = 0.0;
                    *am = 0.0;
                    return m;
                }
                0.0
            })
            .sum();
        bud.removed_lifetime_kg = removed * vol;
        bud.end_kg = self.total_vapour_mass();
        report.vapour = bud;
    }

    /// Upwind estimate of the vapour mass leaving through non-periodic domain faces in `dt` (kg).
    fn estimate_outflow(&self, dt: f64) -> f64 {
        let d = self.cfg.grid.dims;
        let h = self.cfg.grid.cell_size;
        let mut out = 0.0;
        for a in 0..3 {
            if self.periodic[a] {
                continue;
            }
            let f = self.vel.component(a);
            for side in 0..2 {
                let c_face = if side == 0 { 0 } else { d[a] };
                let c_cell = if side == 0 { 0 } else { d[a] - 1 };
                let (b1, b2) = match a {
                    0 => (1, 2),
                    1 => (0, 2),
                    _ => (0, 1),
                };
                for q in 0..d[b2] {
                    for p in 0..d[b1] {
                        let mut fc = [0usize; 3];
                        fc[a] = c_face;
                        fc[b1] = p;
                        fc[b2] = q;
                        let mut cc = fc;
                        cc[a] = c_cell;
                        let un = f.at(fc[0], fc[1], fc[2]) * if side == 0 { -1.0 } else { 1.0 };
                        if un > 0.0 {
                            out += un * self.vapour.at(cc[0], cc[1], cc[2]);
                        }
                    }
                }
            }
        }
        out * h * h * dt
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
        let g = &self.cfg.grid;
        let s = [
            (x.x - g.origin.x) / g.cell_size,
            (x.y - g.origin.y) / g.cell_size,
            (x.z - g.origin.z) / g.cell_size,
        ];
        let v = self.vel.sample_cells(s);
        Vector3::new(v[0], v[1], v[2])
    }

    /// Moist-air density (kg/m³) at `x` (m) by Eq. (16) from the interpolated temperature and
    /// vapour density.
    pub fn sample_air_density(&self, x: &Vector3<f64>) -> f64 {
        let g = &self.cfg.grid;
        let s = [
            (x.x - g.origin.x) / g.cell_size,
            (x.y - g.origin.y) / g.cell_size,
            (x.z - g.origin.z) / g.cell_size,
        ];
        let t = self.temperature.sample_cells(s);
        let rv = self.vapour.sample_cells(s).max(0.0);
        moist_air_density(
            t,
            self.cfg.ambient_pressure,
            self.cfg.ambient_vapour_pressure + vapour_pressure(rv, t),
        )
    }

    /// Interpolated vapour density (kg/m³) at `x` (m).
    pub fn sample_vapour(&self, x: &Vector3<f64>) -> f64 {
        let g = &self.cfg.grid;
        let s = [
            (x.x - g.origin.x) / g.cell_size,
            (x.y - g.origin.y) / g.cell_size,
            (x.z - g.origin.z) / g.cell_size,
        ];
        self.vapour.sample_cells(s)
    }

    /// Trilinear weights of the cell-centred samples around `x`, with solid cells dropped
    /// and the rest renormalised (they sum to 1 exactly up to round-off).
    fn splat_weights(
        &self,
        field: &Field,
        x: &Vector3<f64>,
        skip: &dyn Fn(usize) -> bool,
    ) -> Vec<(usize, f64)> {
        let g = &self.cfg.grid;
        let s = [
            (x.x - g.origin.x) / g.cell_size,
            (x.y - g.origin.y) / g.cell_size,
            (x.z - g.origin.z) / g.cell_size,
        ];
        let ax: [Axis; 3] = field.axes;
        let l = [0, 1, 2].map(|a| ax[a].locate(s[a] - field.offset[a]));
        let mut w: Vec<(usize, f64)> = Vec::with_capacity(8);
        for c in 0..8 {
            let pick = |a: usize| {
                if c >> a & 1 == 0 {
                    (l[a].0, 1.0 - l[a].2)
                } else {
                    (l[a].1, l[a].2)
                }
            };
            let (i, wi) = pick(0);
            let (j, wj) = pick(1);
            let (k, wk) = pick(2);
            let wt = wi * wj * wk;
            let idx = field.index(i, j, k);
            if wt > 0.0 && !skip(idx) {
                w.push((idx, wt));
            }
        }
        let sum: f64 = w.iter().map(|p| p.1).sum();
        if sum > 0.0 {
            w.iter_mut().for_each(|p| p.1 /= sum);
        }
        w
    }

    fn check_point(&self, x: &Vector3<f64>) -> Result<usize, FluidError> {
        for a in 0..3 {
            finite("point coordinate", x[a])?;
        }
        let Some([i, j, k]) = self.cfg.grid.cell_of(x) else {
            return Err(FluidError::PointOutside {
                x: x.x,
                y: x.y,
                z: x.z,
                reason: "outside the grid",
            });
        };
        let idx = self.cfg.grid.index(i, j, k);
        if self.solid[idx] {
            return Err(FluidError::PointOutside {
                x: x.x,
                y: x.y,
                z: x.z,
                reason: "inside a solid cell",
            });
        }
        Ok(idx)
    }

    /// Add `mass` (kg, ≥ 0, finite) of vapour at `x` (m), spread trilinearly over the
    /// surrounding fluid cells; the total vapour mass grows by exactly `mass` (round-off).
    /// Refused (nothing added) outside the grid or inside a solid, so a ledger can keep it.
    pub fn add_vapour(&mut self, x: &Vector3<f64>, mass: f64) -> Result<(), FluidError> {
        non_negative("vapour mass", mass, ">= 0 kg and finite")?;
        let cell = self.check_point(x)?;
        let vol = self.cfg.grid.cell_volume();
        let solid = &self.solid;
        let mut w = self.splat_weights(&self.vapour, x, &|i| solid[i]);
        if w.is_empty() {
            w.push((cell, 1.0));
        }
        for (idx, wt) in w {
            self.vapour.data[idx] += mass * wt / vol;
        }
        Ok(())
    }

    /// Add `mass` (kg) of vapour to cell `(i, j, k)`.
    pub fn add_vapour_cell(&mut self, cell: [usize; 3], mass: f64) -> Result<(), FluidError> {
        non_negative("vapour mass", mass, ">= 0 kg and finite")?;
        let d = self.cfg.grid.dims;
        if (0..3).any(|a| cell[a] >= d[a]) {
            return Err(FluidError::InvalidDimension {
                field: "cell index",
                value: cell[0].max(cell[1]).max(cell[2]),
                allowed: "< dims",
            });
        }
        let idx = self.cfg.grid.index(cell[0], cell[1], cell[2]);
        if self.solid[idx] {
            let c = self.cfg.grid.cell_centre(cell[0], cell[1], cell[2]);
            return Err(FluidError::PointOutside {
                x: c.x,
                y: c.y,
                z: c.z,
                reason: "inside a solid cell",
            });
        }
        self.vapour.data[idx] += mass / self.cfg.grid.cell_volume();
        Ok(())
    }

    /// Add momentum `p` (kg m/s, finite) at `x` (m): each face near `x` gains
    /// `Δu = p_a w / (ρ_air V)` with `V = h³` and ρ_air the local moist-air density, so that
    /// `Σ ρ_air V Δu = p`. Fixed faces (walls, solids) are skipped and the weights renormalised.
    /// The next projection removes the divergent part.
    pub fn add_momentum(&mut self, x: &Vector3<f64>, p: &Vector3<f64>) -> Result<(), FluidError> {
        for a in 0..3 {
            finite("momentum", p[a])?;
        }
        self.check_point(x)?;
        let rho = self.sample_air_density(x);
        let vol = self.cfg.grid.cell_volume();
        for a in 0..3 {
            if p[a] == 0.0 {
                continue;
            }
            let mut fixed = vec![];
            for &(idx, _) in &self.fixed[a] {
                fixed.push(idx);
            }
            fixed.sort_unstable();
            let w = {
                let comp = self.vel.component(a);
                self.splat_weights(comp, x, &|i| fixed.binary_search(&i).is_ok())
            };
            let comp = self.vel.component_mut(a);
            for (idx, wt) in w {
                comp.data[idx] += p[a] * wt / (rho * vol);
            }
        }
        // periodic splat indices wrap into 0..period: refresh the duplicate faces
        self.sync_periodic();
        Ok(())
    }

    /// Advance only the vapour by one explicit forward-Euler, central-difference advection step
    /// (see [`advection::forward_euler_central`](crate::advection::forward_euler_central)):
    /// unstable at any CFL, kept to show in the tests what the semi-Lagrangian step avoids.
    pub fn advect_vapour_forward_euler(&mut self, dt: f64) -> Result<(), FluidError> {
        positive("dt", dt, "> 0 s and finite")?;
        crate::advection::forward_euler_central(
            &mut self.vapour,
            &self.vel,
            dt,
            self.cfg.grid.cell_size,
        );
        Ok(())
    }

    /// Total vapour mass `Σ ρ_v h³` over the grid (kg).
    pub fn total_vapour_mass(&self) -> f64 {
        self.vapour.data.par_iter().sum::<f64>() * self.cfg.grid.cell_volume()
    }

    /// The vapour density field (kg/m³).
    pub fn vapour_field(&self) -> ScalarView<'_> {
        self.view(&self.vapour.data)
    }

    /// The temperature field (K).
    pub fn temperature_field(&self) -> ScalarView<'_> {
        self.view(&self.temperature.data)
    }

    /// Mass-weighted mean age of the vapour in every cell (s); 0 where there is none.
    pub fn vapour_age(&self) -> Vec<f64> {
        self.vapour
            .data
            .iter()
            .zip(&self.age_mass.data)
            .map(|(v, a)| if *v > 0.0 { a / v } else { 0.0 })
            .collect()
    }

    fn view<'a>(&'a self, values: &'a [f64]) -> ScalarView<'a> {
        ScalarView {
            dims: self.cfg.grid.dims,
            origin: self.cfg.grid.origin,
            cell_size: self.cfg.grid.cell_size,
            values,
        }
    }

    /// Remove the mean of the stored pressure potential over fluid cells (it is defined up to a
    /// constant in a closed box).
    pub fn remove_mean_pressure(&mut self) {
        remove_mean(&self.stencil.flags, &mut self.pressure);
    }
}
