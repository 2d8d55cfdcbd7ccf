//! Stage B (steps B1–B7): splash spray from the recorded stream (Eq. 4), the drops in the
//! cloud's air (Eqs. 11–13, `waterfall-droplet`), drops turning into cloud mist
//! (`cloud.mist`, [`crate::mist`]) or vapour after their lifetime, and the cloud by Stable
//! Fluids with the scene's buoyancy model (`cloud.buoyancy`: Eq. 17 as printed, parcel,
//! Boussinesq; `waterfall-stable-fluids`), with the water-mass ledger.
//!
//! [`StageB`] is a facade over its phases: the stream events grouped into whole stage-A steps
//! ([`crate::source::StepGroups`]), the drops ([`crate::spray::SprayPhase`]), the cloud grid
//! ([`crate::cloud::Cloud`]); it owns what ties them together: the splash rules applied to
//! each event and the ledger.

use std::collections::HashMap;

use nalgebra::Vector3;
use waterfall_droplet::AirField;
use waterfall_stable_fluids::StableFluids;

pub use crate::cloud::{CloudAir, CloudOrigin, fluid_config};
pub use crate::source::{LiveSource, RecordSource, StreamSource};
pub use crate::spray::DropsView;

use crate::air_coupling::AirCoupling;
use crate::cloud::Cloud;
use crate::curtain::WATER_MASS_DIAMETER;
use crate::error::CouplingError;
use crate::event::{Cause, Class, Event, StepTotals};
use crate::impacts::ImpactTally;
use crate::ledger::Ledger;
use crate::rng::SplitMix64;
use crate::scene::{CloudCoupling, ImpactClasses, Scene, SprayMethod};
use crate::source::StepGroups;
use crate::splash::{spray_mass, wall_rule};
use crate::spray::{Fate, Origin, Removed, SprayPhase, Turbulence};
use crate::subgrid::Subgrid;
use crate::warning::{Warning, Watch, scene_warnings};

/// Largest relative residual of the water-mass ledger a stage-B step may leave
/// (dimensionless): above it, or with a non-finite line, the run stops.
pub const LEDGER_TOLERANCE: f64 = 1e-9;

/// Kind of the random stream of a step's sub-grid fluctuations ([`SplitMix64::for_event`]).
const SUBGRID_KIND: u64 = 0x5347_5344; // "SGSD"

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
    spray: SprayPhase,
    curtain: SprayPhase,
    impacts: ImpactTally,
    cloud: Cloud,
    groups: StepGroups,
    ledger: Ledger,
    taken: HashMap<u64, f64>,
    outstanding: f64,
    stream_totals: Option<StepTotals>,
    max_residual: f64,
    warnings: Vec<Warning>,
    watch: Watch,
    two_way: Option<AirCoupling>,
    suspended: Vec<crate::splash::Parcel>,
    mist_at_birth: f64,
    subgrid: Option<Subgrid>,
}

impl std::fmt::Debug for StageB {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StageB")
            .field("time", &self.time)
            .field("drops", &self.spray.len())
            .finish()
    }
}

impl StageB {
    /// Builds stage B for a scene (B1): the drop model, the cloud grid at rest.
    ///
    /// # Errors
    /// [`CouplingError`] for an invalid scene or a parameter a physics crate refuses.
    pub fn new(scene: &Scene) -> Result<Self, CouplingError> {
        scene.validate()?;
        let spray = SprayPhase::new(scene)?;
        let curtain = SprayPhase::curtain(scene)?;
        let cloud = Cloud::new(scene)?;
        let cloud_grid = cloud.fluid().grid().clone();
        let two_way = match scene.cloud.coupling {
            CloudCoupling::OneWay => None,
            CloudCoupling::TwoWay | CloudCoupling::TwoWayDrops => {
                Some(AirCoupling::new(cloud.fluid(), scene.air_density())?)
            }
        };
        Ok(Self {
            scene: scene.clone(),
            time: 0.0,
            steps: 0,
            spray,
            curtain,
            impacts: ImpactTally::default(),
            cloud,
            groups: StepGroups::default(),
            ledger: Ledger::default(),
            taken: HashMap::new(),
            outstanding: 0.0,
            stream_totals: None,
            max_residual: 0.0,
            warnings: scene_warnings(scene),
            watch: Watch::new(scene),
            two_way,
            suspended: Vec::new(),
            mist_at_birth: 0.0,
            subgrid: scene
                .cloud
                .subgrid_dispersion
                .then(|| Subgrid::new(&cloud_grid)),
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
        self.cloud.origin()
    }

    /// The cloud solver (vapour field, velocity).
    pub fn fluid(&self) -> &StableFluids {
        self.cloud.fluid()
    }

    /// The mist on the cloud grid's cells (`None` with `cloud.mist = false`).
    pub fn mist(&self) -> Option<&crate::mist::MistField> {
        self.cloud.mist()
    }

    /// Drops: positions (m), velocities (m/s), diameters (m), parcel masses (kg), ages (s);
    /// integrated drops first, then tracers.
    pub fn drops(&self) -> DropsView {
        self.spray.view(self.time)
    }

    /// The drop parcels of the broken-up curtain (hand-overs of stage A, issue 11): positions
    /// (m), velocities (m/s), diameters (m), parcel masses (kg), ages since the hand-over (s).
    pub fn curtain(&self) -> DropsView {
        self.curtain.view(self.time)
    }

    /// Number of curtain parcels in the air.
    pub fn curtain_count(&self) -> usize {
        self.curtain.len()
    }

    /// What struck the basin so far, by class and mass (kg).
    pub fn impacts(&self) -> ImpactTally {
        self.impacts
    }

    /// Splash water (kg) put into the mist at birth so far: the parcels of drops of at most
    /// `cloud.mist_cutoff_diameter` with `cloud.mist_at_birth` ([`SprayPhase::emit`]).
    pub fn mist_at_birth_kg(&self) -> f64 {
        self.mist_at_birth
    }

    /// Parcels made into tracers so far (the `tracer_tau_fraction` shortcut).
    pub fn tracers_made(&self) -> u64 {
        self.spray.tracers_made()
    }

    /// The warnings so far: the scene's own ([`crate::warning::scene_warnings`]) and those
    /// found while running (non-conservative loss, supersaturation), each once, in the order
    /// found. For the caller to log and to write into `summary.toml`.
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// Number of drops (parcels) alive.
    pub fn drop_count(&self) -> usize {
        self.spray.len()
    }

    fn impact_makes_spray(&self, class: Class) -> bool {
        match self.scene.spray.impact_classes {
            ImpactClasses::Main => class == Class::MainStream,
            ImpactClasses::MainAndFreeSurface => class != Class::Isolated,
            ImpactClasses::All => true,
        }
    }

    /// B2 for one stream event: the spray it makes and the ledger transfers. Returns 1 for a
    /// spray event, 0 otherwise.
    fn particle_event(&mut self, e: &Event) -> Result<usize, CouplingError> {
        let sp = &self.scene.spray;
        let (method, c_a, floor, e_w, iso) = (
            sp.method,
            sp.attenuation,
            sp.air_speed_floor,
            sp.restitution,
            sp.isolated_fraction,
        );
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
                    Cause::BreakUp => {
                        let mut q = *p;
                        q.mass = m;
                        self.hand_over(&q)
                    }
                    Cause::Basin => {
                        self.impacts.add(p.class, m);
                        let mut q_s = 0.0;
                        if method == SprayMethod::BasinImpacts && self.impact_makes_spray(p.class) {
                            let v_a = self.cloud.air().velocity(&p.position).norm();
                            self.impacts.air_speed(v_a, floor);
                            q_s = spray_mass(c_a, m, p.velocity.norm(), v_a, floor);
                            let v_r = wall_rule(&p.velocity, e_w);
                            let x = Vector3::new(p.position.x, p.position.y, zb);
                            self.emit(p.id, Origin::BasinImpact, &x, &v_r, q_s)?;
                        }
                        self.ledger.basin += m - q_s;
                        Ok(usize::from(q_s > 0.0))
                    }
                }
            }
            Event::Isolation(p) => {
                if method != SprayMethod::IsolatedParticles {
                    return Ok(0);
                }
                let have = p.mass - self.taken.get(&p.id).copied().unwrap_or(0.0);
                let q = iso * have;
                if q <= 0.0 {
                    return Ok(0);
                }
                *self.taken.entry(p.id).or_insert(0.0) += q;
                self.outstanding += q;
                // Section 4.2: "the initial velocity of splashing spray particle is the same
                // value as that of isolated particle".
                self.emit(p.id, Origin::Isolation, &p.position, &p.velocity, q)?;
                Ok(1)
            }
        }
    }

    fn emit(
        &mut self,
        id: u64,
        origin: Origin,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
        mass: f64,
    ) -> Result<(), CouplingError> {
        let seed = self.scene.seed;
        let mut fine = std::mem::take(&mut self.suspended);
        fine.clear();
        self.spray
            .emit(seed, id, origin, x, v, mass, self.time, &mut fine)?;
        // Fine splash drops are mist from birth (`cloud.mist_at_birth`, SprayPhase::emit).
        for p in &fine {
            if self.cloud.fluid().contains(&p.position) {
                self.cloud
                    .expire(&p.position, &p.velocity, p.mass, p.diameter)?;
                self.mist_at_birth += p.mass;
            } else {
                self.ledger.spray_left_grid += p.mass;
            }
        }
        self.suspended = fine;
        Ok(())
    }

    /// B2 for a particle handed over by stage A: its curtain parcels. With the previous method
    /// (spray from isolated particles, Fig. 4(a)) the hand-over is where water leaves the
    /// coherent stream, so the parcels of drops below [`WATER_MASS_DIAMETER`] (the isolated
    /// part of the broken-up sheet) give `spray.isolated_fraction` of their mass to spray
    /// there, with their own velocity (Section 4.2), as an isolated SPH particle would.
    /// Returns the number of spray events.
    fn hand_over(&mut self, p: &crate::event::ParticleEvent) -> Result<usize, CouplingError> {
        let st = &self.scene.stream;
        let thickness = self.scene.hand_over().map_or(0.0, |h| h.thickness);
        let parcels = self.curtain.handover_parcels(
            self.scene.seed,
            p,
            st.parcels_per_particle,
            thickness,
            self.scene.air_density(),
            self.scene.spray.diameter_min,
            |v| self.scene.handover_dispersion(v),
            self.time,
        );
        let previous = self.scene.spray.method == SprayMethod::IsolatedParticles;
        let iso = self.scene.spray.isolated_fraction;
        let mut events = 0;
        for (id, mut c) in parcels {
            if previous && c.diameter < WATER_MASS_DIAMETER && iso > 0.0 {
                let q = if iso >= 1.0 { c.mass } else { iso * c.mass };
                self.emit(id, Origin::Isolation, &c.position, &c.velocity, q)?;
                c.mass -= q;
                c.weight *= 1.0 - iso.min(1.0);
                events += 1;
            }
            self.curtain.spawn_parcel(id, &c, self.time)?;
        }
        Ok(events)
    }

    /// B2 for a curtain parcel striking the basin surface: a water mass (drops of at least
    /// [`WATER_MASS_DIAMETER`]) is main stream, a smaller one free-surface spray; with the
    /// scene's `impact_classes` its impact makes Eq. (4)'s spray like an SPH particle's, the
    /// rest of its mass enters the basin. Returns 1 for a spray event.
    fn curtain_impact(&mut self, r: &Removed) -> Result<usize, CouplingError> {
        let class = if r.diameter >= WATER_MASS_DIAMETER {
            Class::MainStream
        } else {
            Class::FreeSurface
        };
        self.impacts.add(class, r.mass);
        let sp = &self.scene.spray;
        let (c_a, floor, e_w) = (sp.attenuation, sp.air_speed_floor, sp.restitution);
        let mut q_s = 0.0;
        if sp.method == SprayMethod::BasinImpacts && self.impact_makes_spray(class) {
            let zb = self.scene.basin.surface_height;
            let x = Vector3::new(r.position.x, r.position.y, zb);
            let v_a = self.cloud.air().velocity(&x).norm();
            self.impacts.air_speed(v_a, floor);
            q_s = spray_mass(c_a, r.mass, r.velocity.norm(), v_a, floor);
            let v_r = wall_rule(&r.velocity, e_w);
            self.emit(r.source, Origin::CurtainImpact, &x, &v_r, q_s)?;
        }
        self.ledger.basin += r.mass - q_s;
        Ok(usize::from(q_s > 0.0))
    }

    /// Pulls the stream's events up to `t_end` (whole stage-A steps only) and makes their
    /// spray (B1–B2). Returns the number of spray events.
    fn take_events<S: StreamSource + ?Sized>(
        &mut self,
        source: &mut S,
        t_end: f64,
    ) -> Result<usize, CouplingError> {
        let mut n = 0;
        while let Some(group) = self.groups.next_group(source, t_end)? {
            for e in &group {
                n += self.particle_event(e)?;
            }
        }
        Ok(n)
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
        // B3: drops and curtain parcels move in the air of the cloud (the velocity of the last
        // step, B6); with two-way coupling they push it back (air_coupling.rs), the spray
        // first, then the curtain (operator splitting; each exchange conserves momentum).
        // With `cloud.subgrid_dispersion` they also see the eddies the grid does not resolve,
        // estimated from the air of the last step (subgrid.rs).
        if let Some(sub) = &mut self.subgrid {
            sub.update(self.cloud.fluid().velocity());
        }
        let mut rng = SplitMix64::for_event(self.scene.seed, self.steps, SUBGRID_KIND);
        let sub = self.subgrid.as_ref();
        match &mut self.two_way {
            None => {
                let turb = sub.map(|e| Turbulence {
                    eddies: e,
                    rng: &mut rng,
                });
                self.spray.step(&self.cloud.air(), dt, turb)?;
                let turb = sub.map(|e| Turbulence {
                    eddies: e,
                    rng: &mut rng,
                });
                self.curtain.step(&self.cloud.air(), dt, turb)?;
            }
            Some(c) => {
                let turb = sub.map(|e| Turbulence {
                    eddies: e,
                    rng: &mut rng,
                });
                self.spray
                    .step_two_way(c, self.cloud.fluid_mut(), dt, turb)?;
                let turb = sub.map(|e| Turbulence {
                    eddies: e,
                    rng: &mut rng,
                });
                if self.scene.cloud.coupling == CloudCoupling::TwoWay {
                    self.curtain
                        .step_two_way(c, self.cloud.fluid_mut(), dt, turb)?;
                } else {
                    self.curtain.step(&self.cloud.air(), dt, turb)?;
                }
            }
        }
        self.time = t1;
        // B4: drops past their lifetime become mist (`cloud.mist`, the default) or vapour;
        // drops back in the basin or out of the grid are removed.
        let fluid = self.cloud.fluid();
        let removed = self.spray.remove_finished(self.time, |x| fluid.contains(x));
        for r in removed {
            match r.fate {
                Fate::Vapour => self
                    .cloud
                    .expire(&r.position, &r.velocity, r.mass, r.diameter)?,
                Fate::Basin => self.ledger.spray_to_basin += r.mass,
                Fate::LeftGrid => self.ledger.spray_left_grid += r.mass,
            }
        }
        // The curtain parcels that struck the basin make their spray (Eq. 4), now in the air
        // for the next step; those that left the grid are booked out.
        let fluid = self.cloud.fluid();
        let struck = self
            .curtain
            .remove_finished(self.time, |x| fluid.contains(x));
        let mut curtain_events = 0;
        for r in &struck {
            match r.fate {
                Fate::Basin => curtain_events += self.curtain_impact(r)?,
                Fate::LeftGrid | Fate::Vapour => self.ledger.curtain_left_grid += r.mass,
            }
        }
        // B5: the cloud moves and rises (Eq. 17); vapour older than its lifetime is removed;
        // the mist loads the air, moves with it and evaporates (cloud.rs).
        let (report, mist_step) = self.cloud.step(dt)?;
        self.ledger.evaporated += mist_step.evaporated;
        let b = report.vapour;
        self.ledger.cloud_outflow += b.boundary_outflow_kg;
        self.ledger.cloud_expired += b.removed_lifetime_kg;
        self.ledger.cloud_numerical -= b.correction_kg + b.advection_defect_kg;
        self.steps += 1;
        self.update_ledger()?;
        let found = self
            .watch
            .check(&self.ledger, self.cloud.fluid().vapour_field().values);
        self.warnings.extend(found);
        Ok(StepSummary {
            time: self.time,
            spray_events: spray_events + curtain_events,
            drops: self.drop_count(),
            pressure_residual: report.pressure.relative_residual,
            ledger: self.ledger,
        })
    }

    fn update_ledger(&mut self) -> Result<(), CouplingError> {
        let l = &mut self.ledger;
        l.time = self.time;
        if let Some(s) = self.stream_totals {
            l.entered = s.emitted;
            l.stream = s.stream - self.outstanding;
            l.handed_over = s.handed_over;
        }
        l.curtain = self.curtain.mass();
        l.spray = self.spray.mass();
        l.cloud = self.cloud.vapour_mass();
        let mb = self.cloud.mist_budget();
        l.mist = self.cloud.mist_mass();
        l.mist_outflow = mb.outflow;
        l.mist_deposited = mb.deposited;
        let r = l.relative_residual();
        // A NaN residual is kept (f64::max would drop it) and refused below.
        if r > self.max_residual || r.is_nan() {
            self.max_residual = r;
        }
        if let Some((line, value)) = l.first_non_finite() {
            return Err(CouplingError::LedgerNotFinite {
                time: l.time,
                line,
                value,
            });
        }
        if !l.balances(LEDGER_TOLERANCE) {
            return Err(CouplingError::Ledger {
                time: l.time,
                residual: l.residual(),
                entered: l.entered,
            });
        }
        Ok(())
    }
}
