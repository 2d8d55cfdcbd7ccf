//! Verification and validation tests of `waterfall-sph` (one test binary, a module per area).

mod dam_break;
mod dfsph;
mod emission;
mod hydrostatic;
mod kernels;
mod neighbours;
mod operators;
mod overfall;
mod reliability;
mod solver;
mod solver_vs_operators;
