//! The transported cell scalars (cloud vapour density, its mass-weighted age, temperature),
//! their sources, advection, diffusion, ageing and lifetime removal (the paper's B4), and the
//! exact vapour-mass budget of a step ([`VapourBudget`]).

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::advection::{
    AdvectionBuffers, IndexBox, MassTransport, advect_field_buffered, donor_cell_step,
};
use crate::config::{FluidConfig, Source};
use crate::diffusion::Diffusion;
use crate::error::{FluidError, non_negative};
use crate::grid::{Field, GridSpec, MacVelocity};

/// Which transported cell scalar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalarKind {
    /// Cloud vapour density ρ_v (kg/m³).
    Vapour,
    /// Mass-weighted age `ρ_v · age` (kg s/m³); the age is its ratio to ρ_v.
    AgeMass,
    /// Temperature T (K).
    Temperature,
}

impl ScalarKind {
    /// Every kind, in the order they are transported.
    pub const ALL: [ScalarKind; 3] = [
        ScalarKind::Vapour,
        ScalarKind::AgeMass,
        ScalarKind::Temperature,
    ];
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

/// What the scalar phase of one step did besides the budget.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct ScalarStep {
    pub budget: VapourBudget,
    /// Donor-cell sub-steps (1 unless flux form).
    pub substeps: usize,
    /// Cells in the advected region.
    pub cells_advected: usize,
}

/// The scalar fields on the cells of the grid.
#[derive(Debug, Clone)]
pub(crate) struct Scalars {
    vapour: Field,
    age_mass: Field,
    temperature: Field,
}

impl Scalars {
    /// No vapour, temperature `t_ambient` (K) everywhere.
    pub(crate) fn new(dims: [usize; 3], periodic: [bool; 3], t_ambient: f64) -> Self {
        let cell = |v: f64| Field::new(dims, [0.5; 3], periodic, dims, v);
        Self {
            vapour: cell(0.0),
            age_mass: cell(0.0),
            temperature: cell(t_ambient),
        }
    }

    /// The field of `kind`.
    pub(crate) fn field(&self, kind: ScalarKind) -> &Field {
        match kind {
            ScalarKind::Vapour => &self.vapour,
            ScalarKind::AgeMass => &self.age_mass,
            ScalarKind::Temperature => &self.temperature,
        }
    }

    /// The field of `kind`, mutable.
    pub(crate) fn field_mut(&mut self, kind: ScalarKind) -> &mut Field {
        match kind {
            ScalarKind::Vapour => &mut self.vapour,
            ScalarKind::AgeMass => &mut self.age_mass,
            ScalarKind::Temperature => &mut self.temperature,
        }
    }

    /// Total vapour mass `Σ ρ_v V` for cell volume `vol` (m³), kg.
    pub(crate) fn total_vapour_mass(&self, vol: f64) -> f64 {
        crate::stencil::sum(&self.vapour.data) * vol
    }

    /// Mass-weighted mean age of the vapour in every cell (s); 0 where there is none.
    pub(crate) fn vapour_age(&self) -> Vec<f64> {
        self.vapour
            .data
            .iter()
            .zip(&self.age_mass.data)
            .map(|(v, a)| if *v > 0.0 { a / v } else { 0.0 })
            .collect()
    }

    /// Remove vapour (and its age) from the cells marked in `solid`; returns the mass (kg).
    pub(crate) fn clear_solid(&mut self, solid: &[bool], vol: f64) -> f64 {
        let mut removed = 0.0;
        for (idx, &s) in solid.iter().enumerate() {
            if s {
                removed += self.vapour.data[idx] * vol;
                self.vapour.data[idx] = 0.0;
                self.age_mass.data[idx] = 0.0;
            }
        }
        removed
    }

    /// Replace the vapour density (kg/m³, each ≥ 0 and finite); solid cells get 0, the age
    /// restarts.
    pub(crate) fn set_vapour(&mut self, vals: Vec<f64>, solid: &[bool]) -> Result<(), FluidError> {
        for &v in &vals {
            non_negative("vapour density", v, ">= 0 kg/m^3 and finite")?;
        }
        self.vapour.data = vals;
        for (idx, s) in solid.iter().enumerate() {
            if *s {
                self.vapour.data[idx] = 0.0;
            }
        }
        self.age_mass.data.iter_mut().for_each(|v| *v = 0.0);
        Ok(())
    }

    /// Replace the temperature (K, each > 0 and finite).
    pub(crate) fn set_temperature(&mut self, vals: Vec<f64>) -> Result<(), FluidError> {
        for &v in &vals {
            crate::error::positive("temperature", v, "> 0 K and finite")?;
        }
        self.temperature.data = vals;
        Ok(())
    }

    /// Add `mass` (kg, ≥ 0) of vapour at `x` (m), spread with the trilinear weights of the
    /// fluid cells around it; refused outside the grid or inside a solid.
    pub(crate) fn add_vapour(
        &mut self,
        grid: &GridSpec,
        solid: &[bool],
        x: &Vector3<f64>,
        mass: f64,
    ) -> Result<(), FluidError> {
        non_negative("vapour mass", mass, ">= 0 kg and finite")?;
        let cell = grid.fluid_cell_of(x, solid)?;
        let vol = grid.cell_volume();
        let mut w = self.vapour.splat_weights(grid.to_cells(x), &|i| solid[i]);
        if w.is_empty() {
            w.push((cell, 1.0));
        }
        for (idx, wt) in w {
            self.vapour.data[idx] += mass * wt / vol;
        }
        Ok(())
    }

    /// Add `mass` (kg) of vapour to cell `(i, j, k)`.
    pub(crate) fn add_vapour_cell(
        &mut self,
        grid: &GridSpec,
        solid: &[bool],
        cell: [usize; 3],
        mass: f64,
    ) -> Result<(), FluidError> {
        non_negative("vapour mass", mass, ">= 0 kg and finite")?;
        let d = grid.dims;
        if (0..3).any(|a| cell[a] >= d[a]) {
            return Err(FluidError::InvalidDimension {
                field: "cell index",
                value: cell[0].max(cell[1]).max(cell[2]),
                allowed: "< dims",
            });
        }
        let idx = grid.index(cell[0], cell[1], cell[2]);
        if solid[idx] {
            let c = grid.cell_centre(cell[0], cell[1], cell[2]);
            return Err(FluidError::PointOutside {
                x: c.x,
                y: c.y,
                z: c.z,
                reason: "inside a solid cell",
            });
        }
        self.vapour.data[idx] += mass / grid.cell_volume();
        Ok(())
    }

    /// Sources, advection with `vel`, diffusion, ageing and lifetime removal over `dt` (s).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn transport(
        &mut self,
        cfg: &FluidConfig,
        vel: &MacVelocity,
        solid: &[bool],
        periodic: [bool; 3],
        diffusion: &mut Diffusion,
        scratch: &mut AdvectionBuffers,
        dt: f64,
    ) -> ScalarStep {
        let grid = &cfg.grid;
        let vol = grid.cell_volume();
        let h = grid.cell_size;
        let mut step = ScalarStep {
            substeps: 1,
            ..Default::default()
        };
        let mut bud = VapourBudget {
            start_kg: self.total_vapour_mass(vol),
            ..Default::default()
        };
        // persistent sources
        for s in &cfg.sources {
            match *s {
                Source::Vapour { position, rate } => {
                    if rate > 0.0 && self.add_vapour(grid, solid, &position, rate * dt).is_ok() {
                        bud.injected_kg += rate * dt;
                    }
                }
                Source::Temperature {
                    position,
                    temperature,
                } => {
                    if let Some([i, j, k]) = grid.cell_of(&position) {
                        let idx = grid.index(i, j, k);
                        self.temperature.data[idx] = temperature;
                    }
                }
            }
        }
        bud.before_advection_kg = self.total_vapour_mass(vol);
        let m = vel.max_abs();
        let cfl = m[0].max(m[1]).max(m[2]) * dt / h;
        let cfl_sum = (m[0] + m[1] + m[2]) * dt / h;
        let t_amb = cfg.ambient_temperature;
        match cfg.mass_transport {
            MassTransport::FluxForm => {
                let nsub = ((cfl_sum / 0.9).ceil() as usize).max(1);
                step.substeps = nsub;
                let region = self.region(cfg, periodic, nsub + 2);
                step.cells_advected = region.count();
                let sdt = dt / nsub as f64;
                let mut out = 0.0;
                self.temperature
                    .data
                    .par_iter_mut()
                    .for_each(|t| *t -= t_amb);
                let buf = scratch.donor();
                for _ in 0..nsub {
                    // the three scalars in one sweep (each with its own step's arithmetic)
                    let fields = [&mut self.vapour, &mut self.age_mass, &mut self.temperature];
                    let [lost, _, _] = donor_cell_step(fields, vel, sdt, h, periodic, region, buf);
                    out += lost;
                }
                self.temperature
                    .data
                    .par_iter_mut()
                    .for_each(|t| *t += t_amb);
                bud.boundary_outflow_kg = out;
                let after = self.total_vapour_mass(vol);
                bud.advection_defect_kg = after - (bud.before_advection_kg - out);
            }
            MassTransport::Report | MassTransport::GlobalCorrection => {
                let region = self.region(cfg, periodic, cfl.ceil() as usize + 3);
                step.cells_advected = region.count();
                let out = self.estimate_outflow(grid, vel, periodic, dt);
                let (scheme, rk2) = (cfg.scalar_advection, cfg.rk2_backtrace);
                for kind in ScalarKind::ALL {
                    let f = self.field_mut(kind);
                    advect_field_buffered(f, vel, dt, h, scheme, region, rk2, scratch);
                }
                for (idx, s) in solid.iter().enumerate() {
                    if *s {
                        self.vapour.data[idx] = 0.0;
                        self.age_mass.data[idx] = 0.0;
                    }
                }
                bud.boundary_outflow_kg = out;
                let after = self.total_vapour_mass(vol);
                bud.advection_defect_kg = after - (bud.before_advection_kg - out);
                if cfg.mass_transport == MassTransport::GlobalCorrection && after > 0.0 {
                    let target = (bud.before_advection_kg - out).max(0.0);
                    let f = target / after;
                    self.vapour.data.par_iter_mut().for_each(|v| *v *= f);
                    self.age_mass.data.par_iter_mut().for_each(|v| *v *= f);
                    let now = self.total_vapour_mass(vol);
                    bud.correction_kg = now - after;
                }
            }
        }
        bud.after_advection_kg = self.total_vapour_mass(vol);
        if cfg.scalar_diffusivity > 0.0 {
            let coef = cfg.scalar_diffusivity * dt / (h * h);
            for kind in ScalarKind::ALL {
                let data = &mut self.field_mut(kind).data;
                diffusion.scalar(data, solid, grid.dims, periodic, coef, cfg.diffusion_solver);
            }
            // diffusion conserves the sum exactly up to round-off; fold that into the defect
            let now = self.total_vapour_mass(vol);
            bud.advection_defect_kg += now - bud.after_advection_kg;
            bud.after_advection_kg = now;
        }
        bud.removed_lifetime_kg = self.age_and_remove(cfg.vapour_lifetime, dt) * vol;
        bud.end_kg = self.total_vapour_mass(vol);
        step.budget = bud;
        step
    }

    /// Age the vapour by `dt` (mass-weighted age: `age_mass = ρ_v · age`) and remove it where
    /// the age reaches `lifetime` (B4); returns `Σ ρ_v` removed (kg/m³).
    fn age_and_remove(&mut self, lifetime: Option<f64>, dt: f64) -> f64 {
        let chunk = crate::stencil::REDUCTION_CHUNK;
        crate::stencil::ordered_sum(
            self.vapour
                .data
                .par_chunks_mut(chunk)
                .zip(self.age_mass.data.par_chunks_mut(chunk))
                .map(|(vs, ams)| {
                    let mut removed = 0.0;
                    for (v, am) in vs.iter_mut().zip(ams) {
                        if *v <= 0.0 {
                            *am = 0.0;
                            continue;
                        }
                        *am += *v * dt;
                        if let Some(l) = lifetime
                            && *am >= l * *v
                        {
                            removed += *v;
                            *v = 0.0;
                            *am = 0.0;
                        }
                    }
                    removed
                }),
        )
    }

    /// Index box of cells holding vapour or non-ambient temperature, grown by `margin` cells.
    fn region(&self, cfg: &FluidConfig, periodic: [bool; 3], margin: usize) -> IndexBox {
        let d = cfg.grid.dims;
        if !cfg.skip_empty_scalar_cells {
            return IndexBox::full(d);
        }
        let t_amb = cfg.ambient_temperature;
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
        let mut b = IndexBox {
            lo: [0; 3],
            hi: [0; 3],
        };
        if lo[0] == usize::MAX {
            return b;
        }
        for a in 0..3 {
            let l = lo[a].saturating_sub(margin);
            let u = (hi[a] + margin).min(d[a]);
            if periodic[a] && (lo[a] < margin || hi[a] + margin > d[a]) {
                b.lo[a] = 0;
                b.hi[a] = d[a];
            } else {
                b.lo[a] = l;
                b.hi[a] = u;
            }
        }
        b
    }

    /// Upwind estimate of the vapour mass leaving through non-periodic domain faces in `dt` (kg).
    fn estimate_outflow(
        &self,
        grid: &GridSpec,
        vel: &MacVelocity,
        periodic: [bool; 3],
        dt: f64,
    ) -> f64 {
        let d = grid.dims;
        let h = grid.cell_size;
        let mut out = 0.0;
        for a in 0..3 {
            if periodic[a] {
                continue;
            }
            let f = vel.component(a);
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
}
