//! The scene: domain, fluid blocks, walls, emitters and sinks, built into a [`Solver`].

use nalgebra::SVector;

use super::boundary::Wall;
use super::emitter::LipEmitter;
use super::error::{SolverError, invalid};
use super::float::{SolverFloat, to_f64};
use super::params::SolverParams;
use super::sink::Sink;
use super::wcsph::Solver;

/// A box of water on the lattice of spacing Δx, with an initial velocity.
#[derive(Debug, Clone, PartialEq)]
pub struct FluidBlock<T, const D: usize> {
    /// Lower corner, m.
    pub min: SVector<T, D>,
    /// Upper corner, m.
    pub max: SVector<T, D>,
    /// Initial velocity, m/s.
    pub velocity: SVector<T, D>,
    /// Start at hydrostatic equilibrium: the lattice is compressed along the last axis so that
    /// the Tait density matches the hydrostatic pressure `ρ0 |g| (top − z)` (the bottom row
    /// stays in place). Avoids the start-up transient of a column released from ρ = ρ0.
    pub hydrostatic: bool,
}

/// Everything a run needs; [`Scene::build`] validates it and returns the [`Solver`].
///
/// The domain box is the region simulated: a particle that leaves it is removed and reported
/// with [`RemovalCause::LeftDomain`](super::RemovalCause::LeftDomain).
#[derive(Debug, Clone, PartialEq)]
pub struct Scene<T, const D: usize> {
    /// Solver parameters.
    pub params: SolverParams<T, D>,
    /// Lower corner of the simulated domain, m.
    pub domain_min: SVector<T, D>,
    /// Upper corner of the simulated domain, m.
    pub domain_max: SVector<T, D>,
    /// Initial blocks of water.
    pub fluid_blocks: Vec<FluidBlock<T, D>>,
    /// Solid walls (boundary particles).
    pub walls: Vec<Wall<T, D>>,
    /// Lip emitters.
    pub emitters: Vec<LipEmitter<T, D>>,
    /// Sinks.
    pub sinks: Vec<Sink<T, D>>,
}

impl<T: SolverFloat, const D: usize> Scene<T, D> {
    /// An empty scene in the domain `[domain_min, domain_max]` (m).
    pub fn new(
        params: SolverParams<T, D>,
        domain_min: SVector<T, D>,
        domain_max: SVector<T, D>,
    ) -> Self {
        Scene {
            params,
            domain_min,
            domain_max,
            fluid_blocks: Vec::new(),
            walls: Vec::new(),
            emitters: Vec::new(),
            sinks: Vec::new(),
        }
    }

    /// Adds a block of water `[min, max]` (m) moving at `velocity` (m/s).
    pub fn fluid_block(
        mut self,
        min: SVector<T, D>,
        max: SVector<T, D>,
        velocity: SVector<T, D>,
    ) -> Self {
        self.fluid_blocks.push(FluidBlock {
            min,
            max,
            velocity,
            hydrostatic: false,
        });
        self
    }

    /// Adds a block of water `[min, max]` (m) at rest, compressed to hydrostatic equilibrium
    /// under gravity along the last axis (see [`FluidBlock::hydrostatic`]).
    pub fn hydrostatic_block(mut self, min: SVector<T, D>, max: SVector<T, D>) -> Self {
        self.fluid_blocks.push(FluidBlock {
            min,
            max,
            velocity: SVector::zeros(),
            hydrostatic: true,
        });
        self
    }

    /// Adds the walls of the box `[min, max]` (m), optionally open at the top.
    pub fn box_walls(mut self, min: SVector<T, D>, max: SVector<T, D>, open_top: bool) -> Self {
        self.walls.push(Wall::Box { min, max, open_top });
        self
    }

    /// Adds a plane wall through `point` (m) with `normal` into the fluid, sampled over
    /// `[min, max]` (m).
    pub fn plane_wall(
        mut self,
        point: SVector<T, D>,
        normal: SVector<T, D>,
        min: SVector<T, D>,
        max: SVector<T, D>,
    ) -> Self {
        self.walls.push(Wall::Plane {
            point,
            normal,
            min,
            max,
        });
        self
    }

    /// Adds a lip emitter.
    pub fn emitter(mut self, emitter: LipEmitter<T, D>) -> Self {
        self.emitters.push(emitter);
        self
    }

    /// Adds a sink.
    pub fn sink(mut self, sink: Sink<T, D>) -> Self {
        self.sinks.push(sink);
        self
    }

    /// Validates the scene and builds the solver (initial densities and forces included).
    pub fn build(self) -> Result<Solver<T, D>, SolverError> {
        self.params.validate()?;
        for k in 0..D {
            if !(self.domain_max[k] > self.domain_min[k])
                || !self.domain_min[k].is_finite()
                || !self.domain_max[k].is_finite()
            {
                return Err(invalid(
                    "domain_max",
                    to_f64(self.domain_max[k]),
                    &format!(
                        "must be finite and above domain_min = {} on axis {k}",
                        to_f64(self.domain_min[k])
                    ),
                ));
            }
        }
        for (b, block) in self.fluid_blocks.iter().enumerate() {
            for k in 0..D {
                if !(block.max[k] > block.min[k])
                    || block.min[k] < self.domain_min[k]
                    || block.max[k] > self.domain_max[k]
                {
                    return Err(SolverError::InvalidScene(format!(
                        "fluid block {b} must have max > min and lie inside the domain on axis {k}"
                    )));
                }
            }
            if block.velocity.iter().any(|v| !v.is_finite()) {
                return Err(SolverError::InvalidScene(format!(
                    "fluid block {b} has a non-finite velocity"
                )));
            }
        }
        Solver::from_scene(self)
    }
}
