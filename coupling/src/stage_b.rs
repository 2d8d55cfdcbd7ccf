//! Stage B (steps B1–B7): splash spray from the recorded stream (Eq. 4), the drops in the
//! cloud's air (Eqs. 11–13, `waterfall-droplet`), drops turning into cloud vapour after their
//! lifetime, and the cloud by Stable Fluids with the buoyancy of Eq. (17)
//! (`waterfall-stable-fluids`), with the water-mass ledger.

use std::collections::{HashMap, VecDeque};

use nalgebra::Vector3;
use waterfall_droplet::{
    Air, AirField, Drag, Integrator, Liquid, Model, NewDrop, Spray as DropSet,
};
use waterfall_stable_fluids::{
    Boundaries, Boundary, Buoyancy, FluidConfig, GridSpec, MassTransport, StableFluids,
};

use crate::error::CouplingError;
use crate::ledger::Ledger;
use crate::record::{Cause, Class, Event, ParticleEvent, StepTotals};
use crate::rng::SplitMix64;
use crate::scene::{DropDrag, ImpactClasses, Scene, SprayMethod};
use crate::splash::{Parcel, ParcelRecipe, spray_mass, wall_rule};
use crate::stage_a::StageA;

/// Where the events of the stream come from: a finished record, or stage A running alongside.
pub trait StreamSource {
    /// The next record, or `None` when the stream is over.
    ///
    /// # Errors
    /// Whatever the source fails with.
    fn next_event(&mut self) -> Result<Option<Event>, CouplingError>;
}

/// Events of a record read into memory.
#[derive(Debug, Clone)]
pub struct RecordSource {
    events: Vec<Event>,
    pos: usize,
}

impl RecordSource {
    /// A source over `events`.
    pub fn new(events: Vec<Event>) -> Self {
        Self { events, pos: 0 }
    }
}

impl StreamSource for RecordSource {
    fn next_event(&mut self) -> Result<Option<Event>, CouplingError> {
        let e = self.events.get(self.pos).copied();
        self.pos += 1;
        Ok(e)
    }
}

/// Stage A run step by step as stage B asks for its events (both stages in one pass).
#[derive(Debug)]
pub struct LiveSource {
    stage: StageA,
    buffer: VecDeque<Event>,
}

impl LiveSource {
    /// Stage A of `scene`, run on demand.
    ///
    /// # Errors
    /// As [`StageA::new`].
    pub fn new(scene: &Scene) -> Result<Self, CouplingError> {
        Ok(Self {
            stage: StageA::new(scene)?,
            buffer: VecDeque::new(),
        })
    }
}

impl StreamSource for LiveSource {
    fn next_event(&mut self) -> Result<Option<Event>, CouplingError> {
        while self.buffer.is_empty() {
            if self.stage.done() {
                return Ok(None);
            }
            let ev = self.stage.step()?;
            self.buffer.extend(ev.iter().copied());
        }
        Ok(self.buffer.pop_front())
    }
}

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

/// Per-drop data kept beside the droplet crate's arrays (same order).
#[derive(Debug, Clone, Copy, PartialEq)]
struct DropMeta {
    mass: f64,
    birth: f64,
}

/// A drop moving as a tracer of the air (the `tracer_tau_fraction` shortcut).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tracer {
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    diameter: f64,
    settling: f64,
    meta: DropMeta,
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

/// What one stage-B step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSummary {
    /// Time at the end of the step (s).
    pub time: f64,
    /// Spray events processed.
    pub spray_events: usize,
    /// Drops alive.
    pub drops: usize,
    /// Relative pressure residual of the projection.
    pub pressure_residual: f64,
    /// The ledger.
    pub ledger: Ledger,
}

/// Stage B: spray and cloud.
pub struct StageB {
    scene: Scene,
    time: f64,
    steps: u64,
    drops: DropSet<f64>,
    meta: Vec<DropMeta>,
    tracers: Vec<Tracer>,
    model: Model<f64>,
    fluid: StableFluids,
    recipe: ParcelRecipe,
    ledger: Ledger,
    taken: HashMap<u64, f64>,
    outstanding: f64,
    stream_totals: Option<StepTotals>,
    pending: Vec<Event>,
    source_done: bool,
    origin: CloudOrigin,
    parcels: Vec<Parcel>,
    max_residual: f64,
    tracers_made: u64,
}

impl std::fmt::Debug for StageB {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StageB")
            .field("time", &self.time)
            .field("drops", &self.drops.len())
            .finish()
    }
}

/// The cloud solver's configuration for a scene.
pub fn fluid_config(scene: &Scene) -> Result<FluidConfig, CouplingError> {
    let c = &scene.cloud;
    let grid = GridSpec::new(
        c.cells,
        c.cell_size,
        Vector3::new(c.origin[0], c.origin[1], c.origin[2]),
    )
    .map_err(|e| CouplingError::Fluid(e.to_string()))?;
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
    cfg.buoyancy = Buoyancy::Eq17;
    cfg.gravity = scene.air.gravity;
    cfg.ambient_temperature = scene.air.temperature + 273.15;
    cfg.ambient_pressure = scene.air.pressure * 100.0;
    cfg.ambient_vapour_pressure = scene.air.vapour_pressure * 100.0;
    cfg.vapour_lifetime = Some(c.lifetime);
    Ok(cfg)
}

impl StageB {
    /// Builds stage B for a scene (B1): the drop model, the cloud grid at rest.
    ///
    /// # Errors
    /// [`CouplingError`] for an invalid scene or a parameter a physics crate refuses.
    pub fn new(scene: &Scene) -> Result<Self, CouplingError> {
        scene.validate()?;
        let p = &scene.spray;
        let law = match p.drag {
            DropDrag::Constant => Drag::constant(p.drag_coefficient)
                .map_err(|e| CouplingError::Droplet(e.to_string()))?,
            DropDrag::Stokes => Drag::Stokes,
            DropDrag::SchillerNaumann => Drag::SchillerNaumann,
        };
        let air = Air::new(scene.air_density(), Air::<f64>::STANDARD_VISCOSITY)
            .map_err(|e| CouplingError::Droplet(e.to_string()))?;
        let liquid = Liquid::new(Scene::WATER_DENSITY, 0.0728)
            .map_err(|e| CouplingError::Droplet(e.to_string()))?;
        let model = Model::new(law, air, liquid, Vector3::new(0.0, 0.0, -scene.air.gravity))
            .map_err(|e| CouplingError::Droplet(e.to_string()))?;
        let drops = DropSet::new(model.clone(), Integrator::ExponentialMidpoint);
        let fluid = StableFluids::new(fluid_config(scene)?)
            .map_err(|e| CouplingError::Fluid(e.to_string()))?;
        let recipe = ParcelRecipe {
            diameter_median: p.diameter_median,
            diameter_spread: p.diameter_spread,
            diameter_min: p.diameter_min,
            diameter_max: p.diameter_max,
            cone_half_angle: p.cone_half_angle.to_radians(),
            parcels: p.parcels_per_event,
        };
        Ok(Self {
            scene: scene.clone(),
            time: 0.0,
            steps: 0,
            drops,
            meta: Vec::new(),
            tracers: Vec::new(),
            model,
            fluid,
            recipe,
            ledger: Ledger::default(),
            taken: HashMap::new(),
            outstanding: 0.0,
            stream_totals: None,
            pending: Vec::new(),
            source_done: false,
            origin: CloudOrigin::default(),
            parcels: Vec::new(),
            max_residual: 0.0,
            tracers_made: 0,
        })
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Whether `run.duration` is reached.
    pub fn done(&self) -> bool {
        self.time >= self.scene.run.duration - 1e-9
    }

    /// The ledger now.
    pub fn ledger(&self) -> Ledger {
        self.ledger
    }

    /// The largest relative ledger residual seen so far.
    pub fn max_relative_residual(&self) -> f64 {
        self.max_residual
    }

    /// Where the cloud mass first appeared so far (Fig. 4).
    pub fn cloud_origin(&self) -> CloudOrigin {
        self.origin
    }

    /// The cloud solver (vapour field, velocity).
    pub fn fluid(&self) -> &StableFluids {
        &self.fluid
    }

    /// Drops: positions (m), velocities (m/s), diameters (m), parcel masses (kg), ages (s);
    /// integrated drops first, then tracers.
    pub fn drops(&self) -> DropsView {
        let mut v = DropsView::default();
        for i in 0..self.drops.len() {
            v.positions.push(self.drops.positions()[i]);
            v.velocities.push(self.drops.velocities()[i]);
            v.diameters.push(self.drops.diameters()[i]);
            v.masses.push(self.meta[i].mass);
            v.ages.push(self.time - self.meta[i].birth);
        }
        for t in &self.tracers {
            v.positions.push(t.position);
            v.velocities.push(t.velocity);
            v.diameters.push(t.diameter);
            v.masses.push(t.meta.mass);
            v.ages.push(self.time - t.meta.birth);
        }
        v
    }

    /// Parcels made into tracers so far (the `tracer_tau_fraction` shortcut).
    pub fn tracers_made(&self) -> u64 {
        self.tracers_made
    }

    /// Number of drops (parcels) alive.
    pub fn drop_count(&self) -> usize {
        self.drops.len() + self.tracers.len()
    }

    fn air_speed_at(&self, x: &Vector3<f64>) -> f64 {
        CloudAir { fluid: &self.fluid }.velocity(x).norm()
    }

    fn impact_makes_spray(&self, class: Class) -> bool {
        match self.scene.spray.impact_classes {
            ImpactClasses::Main => class == Class::MainStream,
            ImpactClasses::MainAndFreeSurface => class != Class::Isolated,
            ImpactClasses::All => true,
        }
    }

    fn spawn(&mut self, parcels: &[Parcel]) -> Result<(), CouplingError> {
        let tau_limit = self.scene.spray.tracer_tau_fraction * self.scene.run.dt;
        for p in parcels {
            let meta = DropMeta {
                mass: p.mass,
                birth: self.time,
            };
            if tau_limit > 0.0 && self.model.stokes_relaxation_time(p.diameter) < tau_limit {
                let settling = self
                    .model
                    .terminal_velocity(p.diameter)
                    .map_err(|e| CouplingError::Droplet(e.to_string()))?;
                self.tracers_made += 1;
                self.tracers.push(Tracer {
                    position: p.position,
                    velocity: p.velocity,
                    diameter: p.diameter,
                    settling,
                    meta,
                });
                continue;
            }
            self.drops
                .spawn(NewDrop {
                    position: p.position,
                    velocity: p.velocity,
                    diameter: p.diameter,
                    lifetime: f64::INFINITY,
                })
                .map_err(|e| CouplingError::Droplet(e.to_string()))?;
            self.meta.push(meta);
        }
        Ok(())
    }

    fn particle_event(&mut self, e: &Event) -> Result<usize, CouplingError> {
        let sp = self.scene.spray.clone();
        let zb = self.scene.basin.surface_height;
        match e {
            Event::Step(s) => {
                self.stream_totals = Some(*s);
                Ok(0)
            }
            Event::Removal(p, cause) => {
                let taken = self.taken.remove(&p.id).unwrap_or(0.0);
                self.outstanding -= taken;
                let m = p.mass - taken;
                match cause {
                    Cause::LeftDomain => {
                        self.ledger.stream_left_domain += m;
                        Ok(0)
                    }
                    Cause::Basin => {
                        let mut q_s = 0.0;
                        if sp.method == SprayMethod::BasinImpacts
                            && self.impact_makes_spray(p.class)
                        {
                            let v_a = self.air_speed_at(&p.position);
                            q_s = spray_mass(
                                sp.attenuation,
                                m,
                                p.velocity.norm(),
                                v_a,
                                sp.air_speed_floor,
                            );
                            let v_r = wall_rule(&p.velocity, sp.restitution);
                            let x = Vector3::new(p.position.x, p.position.y, zb);
                            self.make_parcels(p, &x, &v_r, q_s, 1)?;
                        }
                        self.ledger.basin += m - q_s;
                        Ok(usize::from(q_s > 0.0))
                    }
                }
            }
            Event::Isolation(p) => {
                if sp.method != SprayMethod::IsolatedParticles {
                    return Ok(0);
                }
                let have = p.mass - self.taken.get(&p.id).copied().unwrap_or(0.0);
                let q = sp.isolated_fraction * have;
                if q <= 0.0 {
                    return Ok(0);
                }
                *self.taken.entry(p.id).or_insert(0.0) += q;
                self.outstanding += q;
                // Section 4.2: "the initial velocity of splashing spray particle is the same
                // value as that of isolated particle".
                self.make_parcels(p, &p.position, &p.velocity, q, 2)?;
                Ok(1)
            }
        }
    }

    fn make_parcels(
        &mut self,
        p: &ParticleEvent,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
        mass: f64,
        kind: u64,
    ) -> Result<(), CouplingError> {
        if mass <= 0.0 {
            return Ok(());
        }
        let mut rng = SplitMix64::for_event(self.scene.seed, p.id, kind);
        let mut recipe = self.recipe;
        if kind == 2 {
            recipe.cone_half_angle = 0.0;
        }
        let mut parcels = std::mem::take(&mut self.parcels);
        parcels.clear();
        recipe.make(x, v, mass, &mut rng, &mut parcels);
        self.spawn(&parcels)?;
        self.parcels = parcels;
        Ok(())
    }

    /// Pulls the stream's events up to `t_end` (whole stage-A steps only) and makes their
    /// spray (B1–B2). Returns the number of spray events.
    fn take_events<S: StreamSource + ?Sized>(
        &mut self,
        source: &mut S,
        t_end: f64,
    ) -> Result<usize, CouplingError> {
        let mut n = 0;
        loop {
            // Complete the pending group (the events of one stage-A step, ending with its
            // step record).
            let complete = matches!(self.pending.last(), Some(Event::Step(_)));
            if !complete {
                if self.source_done {
                    return Ok(n);
                }
                match source.next_event()? {
                    Some(e) => {
                        self.pending.push(e);
                        continue;
                    }
                    None => {
                        self.source_done = true;
                        self.pending.clear();
                        return Ok(n);
                    }
                }
            }
            let Some(Event::Step(s)) = self.pending.last() else {
                unreachable!("checked above")
            };
            if s.time > t_end + 1e-12 {
                return Ok(n);
            }
            let group = std::mem::take(&mut self.pending);
            for e in &group {
                n += self.particle_event(e)?;
            }
        }
    }

    /// One stage-B step of `run.dt` (B2–B6).
    ///
    /// # Errors
    /// [`CouplingError`] from the physics crates or the source, or
    /// [`CouplingError::Ledger`] if the water-mass ledger stops balancing.
    pub fn step<S: StreamSource + ?Sized>(
        &mut self,
        source: &mut S,
    ) -> Result<StepSummary, CouplingError> {
        let dt = self.scene.run.dt;
        let t1 = self.time + dt;
        // B1–B2: spray from the stream events of (t, t + dt].
        let spray_events = self.take_events(source, t1)?;
        // B3: drops move in the air of the cloud (the velocity of the last step, B6).
        {
            let air = CloudAir { fluid: &self.fluid };
            self.drops
                .step(&air, dt)
                .map_err(|e| CouplingError::Droplet(e.to_string()))?;
            for t in &mut self.tracers {
                let u = air.velocity(&t.position);
                t.velocity = u - Vector3::new(0.0, 0.0, t.settling);
                t.position += t.velocity * dt;
            }
        }
        self.time = t1;
        // B4: drops past their lifetime become vapour; drops back in the basin or out of the
        // grid are removed.
        let life = self.scene.spray.lifetime;
        let zb = self.scene.basin.surface_height;
        let cull = self.scene.spray.cull_outside_grid;
        let now = self.time;
        #[derive(Clone, Copy)]
        enum Fate {
            Vapour,
            Basin,
            LeftGrid,
        }
        let mut fates: Vec<(usize, Fate)> = Vec::new();
        let mut applied: Vec<(Fate, Vector3<f64>, Vector3<f64>, f64)> = Vec::new();
        {
            let meta = &self.meta;
            let fluid = &self.fluid;
            let fate_of = |x: &Vector3<f64>, m: &DropMeta| -> Option<Fate> {
                if x.z < zb {
                    Some(Fate::Basin)
                } else if now - m.birth >= life - 1e-9 {
                    Some(if fluid.contains(x) {
                        Fate::Vapour
                    } else {
                        Fate::LeftGrid
                    })
                } else if cull && !fluid.contains(x) {
                    Some(Fate::LeftGrid)
                } else {
                    None
                }
            };
            let removed = self
                .drops
                .remove_where(|d| match fate_of(&d.position, &meta[d.index]) {
                    Some(f) => {
                        fates.push((d.index, f));
                        true
                    }
                    None => false,
                });
            debug_assert_eq!(removed.len(), fates.len());
            let mut gone = vec![false; meta.len()];
            for (k, (i, f)) in fates.iter().enumerate() {
                gone[*i] = true;
                let r = &removed[k];
                applied.push((*f, r.position, r.velocity, meta[*i].mass));
            }
            let mut kept_meta = Vec::with_capacity(meta.len() - fates.len());
            for (i, m) in meta.iter().enumerate() {
                if !gone[i] {
                    kept_meta.push(*m);
                }
            }
            let mut kept = Vec::with_capacity(self.tracers.len());
            for t in &self.tracers {
                match fate_of(&t.position, &t.meta) {
                    Some(f) => applied.push((f, t.position, t.velocity, t.meta.mass)),
                    None => kept.push(*t),
                }
            }
            self.meta = kept_meta;
            self.tracers = kept;
        }
        for (f, x, v, m) in applied {
            self.apply_fate(f as u8, &x, &v, m)?;
        }
        // B5: the cloud moves and rises (Eq. 17); vapour older than its lifetime is removed.
        let report = self
            .fluid
            .step(dt)
            .map_err(|e| CouplingError::Fluid(e.to_string()))?;
        let b = report.vapour;
        self.ledger.cloud_outflow += b.boundary_outflow_kg;
        self.ledger.cloud_expired += b.removed_lifetime_kg;
        self.ledger.cloud_numerical -= b.correction_kg + b.advection_defect_kg;
        self.steps += 1;
        self.update_ledger()?;
        Ok(StepSummary {
            time: self.time,
            spray_events,
            drops: self.drop_count(),
            pressure_residual: report.pressure.relative_residual,
            ledger: self.ledger,
        })
    }

    fn apply_fate(
        &mut self,
        fate: u8,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
        mass: f64,
    ) -> Result<(), CouplingError> {
        match fate {
            0 => {
                self.fluid
                    .add_vapour(x, mass)
                    .map_err(|e| CouplingError::Fluid(e.to_string()))?;
                self.fluid
                    .add_momentum(x, &(v * mass))
                    .map_err(|e| CouplingError::Fluid(e.to_string()))?;
                if x.z - self.scene.basin.surface_height < self.scene.fig4.basin_zone_height {
                    self.origin.from_basin += mass;
                } else {
                    self.origin.beside_stream += mass;
                }
            }
            1 => self.ledger.spray_to_basin += mass,
            _ => self.ledger.spray_left_grid += mass,
        }
        Ok(())
    }

    fn update_ledger(&mut self) -> Result<(), CouplingError> {
        let l = &mut self.ledger;
        l.time = self.time;
        if let Some(s) = self.stream_totals {
            l.entered = s.emitted;
            l.stream = s.stream - self.outstanding;
        }
        l.spray = 0.0
            + self.meta.iter().map(|m| m.mass).sum::<f64>()
            + self.tracers.iter().map(|t| t.meta.mass).sum::<f64>();
        l.cloud = self.fluid.total_vapour_mass();
        let r = l.relative_residual();
        self.max_residual = self.max_residual.max(r);
        if r > 1e-9 {
            return Err(CouplingError::Ledger {
                time: l.time,
                residual: l.residual(),
                entered: l.entered,
            });
        }
        Ok(())
    }
}

/// A copy of the drops' state for output.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DropsView {
    /// Positions (m).
    pub positions: Vec<Vector3<f64>>,
    /// Velocities (m/s).
    pub velocities: Vec<Vector3<f64>>,
    /// Diameters (m).
    pub diameters: Vec<f64>,
    /// Parcel masses (kg).
    pub masses: Vec<f64>,
    /// Ages (s).
    pub ages: Vec<f64>,
}
