//! The spray cloud (steps B4–B6): the `waterfall-stable-fluids` grid configured from the scene
//! ([`fluid_config`]), the mist (or, with `cloud.mist = false`, the vapour) the expired drops
//! hand to it with the Fig. 4 bookkeeping of where it first appeared ([`Cloud`]), and the
//! grid's air as the drops see it ([`CloudAir`]).
//!
//! With mist (issue 12, item 2; [`crate::mist`]) each cloud step is, in this order: the mist's
//! weight handed to the air as momentum (loading), the grid's step (buoyancy of the vapour,
//! advection, projection, vapour transport), the mist carried by the projected air with its
//! Stokes settling, and Maxwell's evaporation of the mist into the vapour scalar.

use nalgebra::Vector3;
use waterfall_droplet::AirField;
use waterfall_stable_fluids::{
    Boundaries, Boundary, Buoyancy, FluidConfig, FluidError, GridSpec, MassTransport, StableFluids,
    StepReport,
};

use waterfall_stable_fluids::moist_air::{KELVIN, buoyancy_eq17, buoyancy_parcel};

use crate::error::CouplingError;
use crate::mist::{ExchangeAir, MistBudget, MistField};
use crate::scene::Scene;

/// The air of the cloud grid as the drops see it (step B6): the grid's trilinear velocity
/// and Eq. (16) density inside the grid, still background air outside.
pub struct CloudAir<'a> {
    /// The cloud solver.
    pub fluid: &'a StableFluids,
}

impl CloudAir<'_> {
    /// Smallest air density handed to the drops (kg/m³).
    pub const MIN_DENSITY: f64 = 0.1;
}

impl AirField<f64> for CloudAir<'_> {
    #[inline]
    fn velocity(&self, x: &Vector3<f64>) -> Vector3<f64> {
        if self.fluid.contains(x) {
            self.fluid.sample_velocity(x)
        } else {
            Vector3::zeros()
        }
    }
    /// Eq. (16) at `x`, kept at or above [`CloudAir::MIN_DENSITY`]: Eq. (16) falls to zero
    /// and below when the vapour pressure exceeds p/0.378, far past saturation (see
    /// docs/coupling.md), which only an unphysically dense cloud reaches.
    #[inline]
    fn density(&self, x: &Vector3<f64>) -> Option<f64> {
        if self.fluid.contains(x) {
            Some(self.fluid.sample_air_density(x).max(Self::MIN_DENSITY))
        } else {
            None
        }
    }
}

/// The cloud solver's configuration for a scene: the grid of `cloud.cells`, `cloud.cell_size`
/// (m) and `cloud.origin` (m); open sky with the cliff face (y = 0) as a wall when the grid
/// starts at it; `cloud.viscosity` (m²/s), `cloud.conservative`, `cloud.buoyancy`; the
/// ambient air of the scene converted to SI (°C → K, hPa → Pa); `cloud.lifetime` (s).
///
/// # Errors
/// [`CouplingError::Fluid`] if the grid crate refuses the grid.
pub fn fluid_config(scene: &Scene) -> Result<FluidConfig, CouplingError> {
    let c = &scene.cloud;
    let grid = GridSpec::new(
        c.cells,
        c.cell_size,
        Vector3::new(c.origin[0], c.origin[1], c.origin[2]),
    )?;
    let mut cfg = FluidConfig::new(grid);
    // Open sky over a basin, with the cliff face as a wall where the grid starts at it.
    let mut b = Boundaries::open_sky();
    if c.origin[1] >= 0.0 {
        b.faces[2] = Boundary::Wall;
    }
    cfg.boundaries = b;
    cfg.viscosity = c.viscosity;
    cfg.mass_transport = if c.conservative {
        MassTransport::FluxForm
    } else {
        MassTransport::Report
    };
    cfg.buoyancy = c.buoyancy.into();
    cfg.advection = c.velocity_advection.into();
    cfg.gravity = scene.air.gravity;
    cfg.ambient_temperature = scene.air.temperature + KELVIN;
    cfg.ambient_pressure = scene.air.pressure * 100.0;
    cfg.ambient_vapour_pressure = scene.air.vapour_pressure * 100.0;
    cfg.vapour_lifetime = Some(c.lifetime);
    cfg.memory_limit_bytes = scene.limits.memory_limit_bytes;
    Ok(cfg)
}

/// A refused mist addition as the grid crate's error (the point or the value it names).
fn mist_error(e: crate::mist::MistError) -> FluidError {
    match e {
        crate::mist::MistError::Outside { x, y, z } => FluidError::PointOutside {
            x,
            y,
            z,
            reason: "outside the cloud grid (mist)",
        },
        crate::mist::MistError::Invalid { field, value } => FluidError::InvalidParameter {
            field,
            value,
            allowed: ">= 0 and finite",
        },
    }
}

/// The z-face velocity increments (m/s, stable-fluids' z-face layout, x fastest) that the mist
/// loading adds over `dt` (s) in the buoyancy model `model`: the mist density `mist`
/// (kg/m³ per cell) joins the Eq. (16) air density `rho` (kg/m³ per cell) of each cell, and the
/// increment is the model's acceleration with the mist minus without it (the grid adds the
/// latter itself), on the interior z-faces between two fluid cells (where the grid's buoyancy
/// acts), gravity `g` (m/s²) along −z:
///
/// * `Eq17`: `((ρ_l + m_l) − (ρ_u + m_u))/(ρ_l + m_l) · (−g)` (Eq. 17 as printed, lower cell
///   l, upper u) minus `(ρ_l − ρ_u)/ρ_l · (−g)`;
/// * `Parcel`: `(ρ + m − ρ_amb)/(ρ + m) · (−g)` minus `(ρ − ρ_amb)/ρ · (−g)`, with the face
///   averages ρ and m and the ambient density `rho_ambient` (the mixture's Archimedes
///   buoyancy; the water-loading term of cloud models, Houze 1993, *Cloud Dynamics*, Ch. 2);
/// * `Boussinesq`: `−g m / ρ` (the same loading, linearised);
/// * `None`: nothing.
#[allow(clippy::too_many_arguments)]
pub fn mist_loading(
    model: Buoyancy,
    mist: &[f64],
    rho: &[f64],
    solid: &[bool],
    dims: [usize; 3],
    g: f64,
    rho_ambient: f64,
    dt: f64,
) -> Vec<f64> {
    let slab = dims[0] * dims[1];
    let mut dw = vec![0.0; slab * (dims[2] + 1)];
    if matches!(model, Buoyancy::None) {
        return dw;
    }
    let gz = -g;
    for k in 1..dims[2] {
        for l in 0..slab {
            let (lo, up) = (l + (k - 1) * slab, l + k * slab);
            if solid.get(lo).copied().unwrap_or(false) || solid.get(up).copied().unwrap_or(false) {
                continue;
            }
            let (ml, mu) = (mist[lo], mist[up]);
            if ml == 0.0 && mu == 0.0 {
                continue;
            }
            let (rl, ru) = (rho[lo], rho[up]);
            let (rf, mf) = (0.5 * (rl + ru), 0.5 * (ml + mu));
            let a = match model {
                Buoyancy::None => 0.0,
                Buoyancy::Eq17 => buoyancy_eq17(rl + ml, ru + mu, gz) - buoyancy_eq17(rl, ru, gz),
                Buoyancy::Parcel => {
                    buoyancy_parcel(rf + mf, rho_ambient, gz) - buoyancy_parcel(rf, rho_ambient, gz)
                }
                Buoyancy::Boussinesq { .. } => gz * mf / rf,
            };
            dw[l + k * slab] = a * dt;
        }
    }
    dw
}

/// Add `dw` (m/s, z-face layout) to the grid's z-faces in place; the boundary conditions are
/// then applied again (`StableFluids::edit_velocity`: the same state as the earlier
/// whole-grid `set_velocity_fn` write-back, without a closure call per face).
fn add_to_faces(fluid: &mut StableFluids, dw: &[f64]) {
    fluid.edit_velocity(|[_, _, w]| {
        for (w, d) in w.iter_mut().zip(dw) {
            *w += d;
        }
    });
}

/// Where cloud mass first appeared (the paper's Fig. 4 as a number), kg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CloudOrigin {
    /// Vapour born within `fig4.basin_zone_height` of the basin surface (kg).
    pub from_basin: f64,
    /// Vapour born higher, beside the stream (kg).
    pub beside_stream: f64,
}

impl CloudOrigin {
    /// Fraction of the cloud mass born beside the stream (0 when there is no cloud).
    pub fn beside_fraction(&self) -> f64 {
        let t = self.from_basin + self.beside_stream;
        if t > 0.0 { self.beside_stream / t } else { 0.0 }
    }
}

/// The cloud phase of stage B: the grid solver, the mist on its cells (when `cloud.mist`),
/// and where its mass first appeared.
pub struct Cloud {
    fluid: StableFluids,
    mist: Option<MistField>,
    mist_cutoff: f64,
    origin: CloudOrigin,
    basin_height: f64,
    basin_zone_height: f64,
}

/// What one cloud step did to the mist (kg), beside the grid's own report.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MistStep {
    /// Mist evaporated into the vapour scalar this step (kg, ≥ 0).
    pub evaporated: f64,
    /// Sub-steps of the mist transport.
    pub substeps: usize,
}

impl std::fmt::Debug for Cloud {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Cloud")
            .field("origin", &self.origin)
            .finish_non_exhaustive()
    }
}

impl Cloud {
    /// The cloud grid of `scene` at rest (B1).
    ///
    /// # Errors
    /// [`CouplingError::Fluid`] if the grid crate refuses the configuration.
    pub fn new(scene: &Scene) -> Result<Self, CouplingError> {
        let c = &scene.cloud;
        let mist = c.mist.then(|| {
            MistField::new(
                c.cells,
                c.cell_size,
                Vector3::new(c.origin[0], c.origin[1], c.origin[2]),
                waterfall_droplet::Air::<f64>::STANDARD_VISCOSITY,
                scene.air.gravity,
            )
        });
        Ok(Self {
            fluid: StableFluids::new(fluid_config(scene)?)?,
            mist,
            mist_cutoff: c.mist_cutoff_diameter,
            origin: CloudOrigin::default(),
            basin_height: scene.basin.surface_height,
            basin_zone_height: scene.fig4.basin_zone_height,
        })
    }

    /// The grid solver.
    pub fn fluid(&self) -> &StableFluids {
        &self.fluid
    }

    /// The grid solver, to return the drops' impulses (two-way coupling, B3).
    pub fn fluid_mut(&mut self) -> &mut StableFluids {
        &mut self.fluid
    }

    /// The grid's air as the drops see it.
    pub fn air(&self) -> CloudAir<'_> {
        CloudAir { fluid: &self.fluid }
    }

    /// Where the cloud mass first appeared so far.
    pub fn origin(&self) -> CloudOrigin {
        self.origin
    }

    /// The mist field (`None` with `cloud.mist = false`).
    pub fn mist(&self) -> Option<&MistField> {
        self.mist.as_ref()
    }

    /// The mist's cumulative budget (zero without mist).
    pub fn mist_budget(&self) -> MistBudget {
        self.mist
            .as_ref()
            .map(MistField::budget)
            .unwrap_or_default()
    }

    /// Mist mass in the grid Σ ρ_m h³ (kg; 0 without mist).
    pub fn mist_mass(&self) -> f64 {
        self.mist.as_ref().map_or(0.0, MistField::total_mass)
    }

    fn book_origin(&mut self, x: &Vector3<f64>, mass: f64) {
        if x.z - self.basin_height < self.basin_zone_height {
            self.origin.from_basin += mass;
        } else {
            self.origin.beside_stream += mass;
        }
    }

    /// B4 with mist: an expired drop of `mass` (kg) and diameter `diameter` (m) at `x` (m)
    /// moving at `v` (m/s) becomes mist, `mass / (ρ_w π d³/6)` real drops of
    /// `d = min(diameter, cloud.mist_cutoff_diameter)` (the drop model keeps a drop's size,
    /// Eqs. 11–13 carry no mass transfer, so a larger drop at its life's end is counted as
    /// mist drops of the cut-off size), and hands its momentum `m v` (kg m/s) to the air; Fig. 4's origin is booked as for vapour ([`Cloud::evaporate`]). Without mist
    /// (`cloud.mist = false`) it becomes vapour, as the paper's B4.
    ///
    /// # Errors
    /// [`CouplingError`] if `x` is outside the grid or a value is not finite (nothing added).
    pub fn expire(
        &mut self,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
        mass: f64,
        diameter: f64,
    ) -> Result<(), CouplingError> {
        let Some(m) = self.mist.as_mut() else {
            return Ok(self.evaporate(x, v, mass)?);
        };
        if let Some([i, j, k]) = self.fluid.grid().cell_of(x) {
            let idx = self.fluid.grid().index(i, j, k);
            if self.fluid.solid().get(idx).copied().unwrap_or(false) {
                return Err(FluidError::PointOutside {
                    x: x.x,
                    y: x.y,
                    z: x.z,
                    reason: "inside a solid cell (mist)",
                }
                .into());
            }
        }
        let d = diameter.min(self.mist_cutoff);
        let drop = crate::mist::WATER_DENSITY * std::f64::consts::PI * d.powi(3) / 6.0;
        m.add(x, mass, mass / drop).map_err(mist_error)?;
        self.fluid.add_momentum(x, &(v * mass))?;
        self.book_origin(x, mass);
        Ok(())
    }

    /// B4: an expired drop of `mass` (kg) at `x` (m) moving at `v` (m/s) becomes vapour and
    /// hands its momentum `m v` (kg m/s) to the air; its mass is booked as from the basin when
    /// born below `fig4.basin_zone_height` (m) above the basin surface, else beside the stream.
    ///
    /// # Errors
    /// [`FluidError`] if `x` is outside the grid or a value is not finite.
    pub fn evaporate(
        &mut self,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
        mass: f64,
    ) -> Result<(), FluidError> {
        self.fluid.add_vapour(x, mass)?;
        self.fluid.add_momentum(x, &(v * mass))?;
        self.book_origin(x, mass);
        Ok(())
    }

    /// B5: one grid step of `dt` (s): the cloud moves and rises; vapour older than its
    /// lifetime is removed. With mist, in this order:
    ///
    /// 1. **loading**: the mist's mass joins the air's density in the scene's buoyancy model
    ///    ([`mist_loading`]), added to the z-faces before the grid's step (which adds the
    ///    vapour and temperature part of the same model);
    /// 2. the grid's step (buoyancy, advection, projection, vapour transport);
    /// 3. **transport**: the mist is carried by the projected air with its Stokes settling,
    ///    out through open faces, deposited on the basin (bottom face) and solids
    ///    ([`MistField::advect`]);
    /// 4. **evaporation** into the vapour scalar at Maxwell's rate with the psychrometric
    ///    factor ([`MistField::exchange`]); the vapour gained is added cell by cell with
    ///    `add_vapour_cell` (exactly the mist lost) and the air cools by
    ///    `L Δρ_v / (ρ_a c_p)` ([`crate::mist::latent_cooling`]).
    ///
    /// Condensation onto the mist is not applied: stable-fluids has no public way to take
    /// vapour out of a cell without resetting every cell's vapour age (`set_vapour_fn`), so
    /// the exchange runs one way (see docs/cloud.md).
    ///
    /// # Errors
    /// [`FluidError`] from the grid solver.
    pub fn step(&mut self, dt: f64) -> Result<(StepReport, MistStep), FluidError> {
        let Some(mist) = self.mist.as_mut() else {
            return Ok((self.fluid.step(dt)?, MistStep::default()));
        };
        let grid = self.fluid.grid().clone();
        let vol = grid.cell_volume();
        let [nx, ny, _] = grid.dims;
        let air = self.fluid.ambient_air();
        let cfg = self.fluid.config();
        if mist.mass.iter().any(|m| *m > 0.0) {
            let dw = mist_loading(
                cfg.buoyancy,
                &mist.mass,
                &self.fluid.air_density_field(),
                self.fluid.solid(),
                grid.dims,
                cfg.gravity,
                air.density(),
                dt,
            );
            add_to_faces(&mut self.fluid, &dw);
        }
        let report = self.fluid.step(dt)?;
        let vel = self.fluid.velocity();
        let faces = [
            vel.component(0).data.as_slice(),
            vel.component(1).data.as_slice(),
            vel.component(2).data.as_slice(),
        ];
        let substeps = mist.advect(faces, self.fluid.solid(), dt);
        let heat_capacity = air.density() * crate::mist::AIR_HEAT_CAPACITY;
        let dv = mist.exchange(
            self.fluid.vapour_field().values,
            self.fluid.temperature_field().values,
            &ExchangeAir {
                ambient_vapour_pressure: air.vapour_pressure,
                pressure: air.pressure,
                heat_capacity: Some(heat_capacity),
                condense: false,
            },
            dt,
        );
        let mut evaporated = 0.0;
        for (idx, d) in dv.iter().enumerate() {
            if *d > 0.0 {
                let cell = [idx % nx, (idx / nx) % ny, idx / (nx * ny)];
                self.fluid.add_vapour_cell(cell, d * vol)?;
                evaporated += d * vol;
            }
        }
        if evaporated > 0.0 {
            let t: Vec<f64> = self
                .fluid
                .temperature_field()
                .values
                .iter()
                .zip(&dv)
                .map(|(t, d)| t - crate::mist::latent_cooling(*d, heat_capacity))
                .collect();
            self.fluid.set_temperature(t)?;
        }
        Ok((
            report,
            MistStep {
                evaporated,
                substeps,
            },
        ))
    }

    /// Vapour mass in the grid (kg), over the ambient moisture.
    pub fn vapour_mass(&self) -> f64 {
        self.fluid.total_vapour_mass()
    }
}
