//! The bench scene shared by `benches/solver.rs` and `examples/step_timing.rs`: a 3D block of
//! 64³ = 262,144 water particles (Δx = 1 cm) resting in a box open at the top.

use waterfall_sph::Real;
use waterfall_sph::nalgebra::Vector3;
use waterfall_sph::solver::{Scene, Solver, SolverParams};

/// Particles along each side of the block.
pub const SIDE: usize = 64;

/// The block of [`SIDE`]³ particles at rest in its box, in precision `T`.
#[allow(dead_code)] // used by the bench, not by the example
pub fn block<T: Real>() -> Solver<T, 3> {
    block_of::<T>(SIDE)
}

/// A block of `n`³ particles at rest in its box, in precision `T`.
pub fn block_of<T: Real>(n: usize) -> Solver<T, 3> {
    let dx = T::of(0.01);
    let side = T::of(0.01 * n as f64);
    let params = SolverParams::<T, 3>::water(dx, (T::of(2.0 * 9.81) * side).sqrt());
    let lo = Vector3::repeat(T::zero());
    let hi = Vector3::new(side, side, side * T::of(1.25));
    Scene::new(
        params,
        Vector3::repeat(T::of(-0.1)),
        hi + Vector3::repeat(T::of(0.1)),
    )
    .fluid_block(lo, Vector3::repeat(side), Vector3::zeros())
    .box_walls(lo, hi, true)
    .build()
    .expect("bench scene")
}
