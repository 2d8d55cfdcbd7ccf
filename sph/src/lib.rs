//! Smoothed particle hydrodynamics (SPH) for the water stream of Mukai, Hizono
//! & Chang (2018), "Particle based Waterfall Simulation with Spray Cloud
//! Emerging from Basin": verified kernels, the operators of Eqs. (6)–(8), and
//! fixed-radius neighbour search. (Guide in progress.)

pub use nalgebra;

pub mod error;
pub mod kernels;
pub mod neighbours;
pub mod operators;
pub mod real;
pub mod solver;

pub use error::{Result, SphError};
pub use kernels::{CubicSpline, Kernel, Poly6, Spiky, Viscosity, WendlandC2};
pub use neighbours::{
    BruteForce, CellList, CellOrder, KdTree, NeighbourList, NeighbourSearch, is_neighbour,
    locality_permutation, permute,
};
pub use operators::Particles;
pub use real::Real;
