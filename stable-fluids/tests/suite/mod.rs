mod advection;
pub mod common;
mod coupling;
mod diffusion;
mod errors;
mod moist_air;
mod projection;
mod stability;
mod taylor_green;
