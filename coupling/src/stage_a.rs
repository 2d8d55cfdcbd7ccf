//! Stage A (steps A1–A6): the water stream alone, by the `waterfall-sph` solver, with a lip
//! emitter, the basin surface as a sink plane and the records stage B needs.

use std::collections::HashSet;

use nalgebra::Vector3;
use waterfall_sph::solver::{
    AirDrag, LipEmission, LipEmitter, Scene as SphScene, Sink, Solver, SolverParams, StepSize,
};

use crate::error::CouplingError;
#[cfg(doc)]
use crate::event::HANDOVER_SINK;
use crate::event::{Cause, Class, Event, ParticleEvent, StepTotals};
use crate::record::RecordHeader;
use crate::scene::{Emission, Scene};

/// The stream simulation of stage A.
#[derive(Debug, Clone)]
pub struct StageA {
    scene: Scene,
    solver: Solver<f64, 3>,
    isolated_seen: HashSet<u64>,
    basin: f64,
    left_domain: f64,
    handed_over: f64,
    events: Vec<Event>,
    handovers: Vec<ParticleEvent>,
    header: RecordHeader,
}

impl StageA {
    /// Builds the SPH scene of stage A (A1): the domain around the stream's reach, the lip
    /// emitter at the top, the half-space sink at the basin surface and, with
    /// `stream.handover`, a second half-space sink at the hand-over height
    /// ([`Scene::hand_over_height`]): particles crossing it leave the SPH stream as hand-overs
    /// ([`StageA::handovers`]) to become drop parcels ([`crate::breakup`]).
    ///
    /// # Errors
    /// [`CouplingError::Scene`] for an invalid scene, [`CouplingError::Sph`] if the SPH crate
    /// refuses its parameters.
    pub fn new(scene: &Scene) -> Result<Self, CouplingError> {
        scene.validate()?;
        let s = &scene.stream;
        let mut params = SolverParams::<f64, 3>::water(scene.spacing(), s.sound_speed_scale);
        params.rest_density = Scene::WATER_DENSITY;
        params.smoothing_ratio = s.smoothing_ratio;
        params.alpha_free = s.alpha_free;
        params.alpha_iso = s.alpha_iso;
        params.max_dt = s.max_dt;
        params.gravity = Vector3::new(0.0, 0.0, -scene.air.gravity);
        if s.solver == crate::stream_fields::StreamSolver::Dfsph {
            params.pressure_solver = waterfall_sph::solver::PressureSolver::dfsph();
        }
        if s.air_drag_coefficient > 0.0 {
            params.air_drag = Some(AirDrag {
                air_density: scene.air_density(),
                drag_coefficient: s.air_drag_coefficient,
                diameter: None,
                air_velocity: Vector3::zeros(),
            });
        }
        let zb = scene.basin.surface_height;
        let m = s.domain_margin + 2.0 * scene.spacing();
        let reach = scene.reach();
        let handover_z = scene.hand_over_height();
        // With a hand-over the SPH domain ends below the hand-over plane, not at the basin.
        let (bottom, reach) = match (handover_z, scene.hand_over()) {
            (Some(z), Some(h)) => (
                z.max(zb),
                scene.lip_velocity() * (2.0 * h.fall / scene.air.gravity).sqrt(),
            ),
            _ => (zb, reach),
        };
        let domain_min = Vector3::new(-0.5 * s.lip_width - m, -m, bottom - m.max(1.0));
        let domain_max = Vector3::new(
            0.5 * s.lip_width + m,
            reach + m,
            zb + s.fall_height + scene.sheet_thickness() + m,
        );
        let lip = scene.lip_center();
        let sph = SphScene::new(params, domain_min, domain_max)
            .emitter_with(
                LipEmitter {
                    center: Vector3::new(lip[0], lip[1], lip[2]),
                    velocity: Vector3::new(0.0, scene.lip_velocity(), 0.0),
                    width_direction: Vector3::x(),
                    width: s.lip_width,
                    thickness: scene.sheet_thickness(),
                    flow_rate: s.flow_rate,
                    start_time: 0.0,
                    stop_time: None,
                },
                match s.emission {
                    Emission::Layers => LipEmission::default(),
                    Emission::Staggered => {
                        LipEmission::staggered(s.turbulence_intensity, scene.seed)
                    }
                },
            )
            .sink(Sink::HalfSpace {
                point: Vector3::new(0.0, 0.0, zb),
                normal: Vector3::z(),
            });
        let sph = match handover_z {
            Some(z) if z > zb => sph.sink(Sink::HalfSpace {
                point: Vector3::new(0.0, 0.0, z),
                normal: Vector3::z(),
            }),
            _ => sph,
        };
        let solver = sph.build()?;
        let header = RecordHeader {
            scene_hash: scene.stream_hash(),
            particle_mass: solver.particle_mass(),
            mass_flow: scene.mass_flow_rate(),
        };
        Ok(Self {
            scene: scene.clone(),
            solver,
            isolated_seen: HashSet::new(),
            basin: 0.0,
            left_domain: 0.0,
            handed_over: 0.0,
            events: Vec::new(),
            handovers: Vec::new(),
            header,
        })
    }

    /// The record header of this stage.
    pub fn header(&self) -> RecordHeader {
        self.header
    }

    /// The SPH solver (positions, velocities, classes, ids of the stream particles).
    pub fn solver(&self) -> &Solver<f64, 3> {
        &self.solver
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.solver.time()
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.solver.steps()
    }

    /// Whether the stage has reached `stream.duration`.
    pub fn done(&self) -> bool {
        self.time() >= self.scene.stream.duration
    }

    /// The stream totals now.
    pub fn totals(&self) -> StepTotals {
        let m = self.solver.particle_mass();
        StepTotals {
            step: self.solver.steps(),
            time: self.solver.time(),
            dt: 0.0,
            emitted: self.solver.emitted_particles() as f64 * m,
            stream: self.solver.total_fluid_mass(),
            basin: self.basin,
            left_domain: self.left_domain,
            handed_over: self.handed_over,
            particles: self.solver.len() as u64,
        }
    }

    /// One SPH step (A2–A5): returns its records, the removals (basin, left domain, hand-over)
    /// and first isolations in particle order, then the step's totals.
    ///
    /// # Errors
    /// [`CouplingError::Sph`] if the solver fails (a blow-up it diagnoses).
    pub fn step(&mut self) -> Result<&[Event], CouplingError> {
        let report = self.solver.step(StepSize::Adaptive)?;
        self.events.clear();
        self.handovers.clear();
        for r in &report.removed {
            let event = ParticleEvent {
                id: r.id,
                time: r.time,
                position: r.position,
                velocity: r.velocity,
                mass: r.mass,
                class: Class::from(r.class),
            };
            self.isolated_seen.remove(&r.id);
            // The sinks: the basin surface, then the hand-over plane ([`HANDOVER_SINK`]).
            let cause = Cause::from(r.cause);
            match cause {
                Cause::Basin => self.basin += r.mass,
                Cause::LeftDomain => self.left_domain += r.mass,
                Cause::BreakUp => {
                    self.handed_over += r.mass;
                    self.handovers.push(event);
                }
            }
            self.events.push(Event::Removal(event, cause));
        }
        let m = self.solver.particle_mass();
        let t = self.solver.time();
        let s = &self.solver;
        for i in 0..s.len() {
            if s.classes()[i] == Class::Isolated && self.isolated_seen.insert(s.ids()[i]) {
                self.events.push(Event::Isolation(ParticleEvent {
                    id: s.ids()[i],
                    time: t,
                    position: s.positions()[i],
                    velocity: s.velocities()[i],
                    mass: m,
                    class: Class::Isolated,
                }));
            }
        }
        let mut totals = self.totals();
        totals.dt = report.dt;
        self.events.push(Event::Step(totals));
        Ok(&self.events)
    }

    /// Mass balance of the stream (kg): emitted − (stream + basin + left domain + handed
    /// over).
    pub fn residual(&self) -> f64 {
        let t = self.totals();
        t.emitted - (t.stream + t.basin + t.left_domain + t.handed_over)
    }

    /// The particles handed over to drop parcels during the last step (crossing time,
    /// position and velocity at the hand-over plane, mass, class), in particle order.
    pub fn handovers(&self) -> &[ParticleEvent] {
        &self.handovers
    }

    /// Mass handed over to drop parcels since the start (kg).
    pub fn handed_over(&self) -> f64 {
        self.handed_over
    }
}
