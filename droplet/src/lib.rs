//! # waterfall-droplet
//!
//! The equation of motion of small drops in air — the splashing spray of Mukai, Hizono &
//! Chang (2018), *Particle based Waterfall Simulation with Spray Cloud Emerging from Basin*,
//! Eqs. (11)–(13), after Ushijima (2004) — with a choice of drag laws, integrators that stay
//! stable when the step is far longer than a drop's relaxation time, terminal velocities, and a
//! set of drops stored as a structure of arrays and stepped in parallel (rayon).
//!
//! ## Equations
//!
//! ```text
//! (11)  ρ_p (π/6) D³ du_p/dt = F_r + F_b
//! (12)  F_r = ½ π (D/2)² ρ_a C_r |u_a − u_p| (u_a − u_p)
//! (13)  F_b = (ρ_p − ρ_a) (π D³/6) g
//! ```
//!
//! Divided by the mass m = ρ_p π D³/6 this is
//! du_p/dt = k(s) (u_a − u_p) + (1 − ρ_a/ρ_p) g with the drag rate
//! k(s) = 3 ρ_a C_d(Re) s / (4 ρ_p D), slip speed s = |u_a − u_p| and Reynolds number
//! Re = ρ_a s D / μ_a. The paper takes C_d = C_r constant ([`ConstantCr`]); [`drag`] adds, in
//! the order of their accuracy against the terminal velocities Gunn & Kinzer (1949) measured
//! ([`Drag::all`]): the deformed-drop law over Morrison ([`Drag::spray_default`], within 7.9 %
//! from 0.078 to 5.8 mm), the deformed-drop law over Clift–Gauvin, Schiller–Naumann, Morrison,
//! Clift–Gauvin and Stokes (the constant C_r = 0.44 misses by 23 % at 1 mm). The linearised
//! relaxation time is τ = 1/∂(k s)/∂s (Stokes: τ = ρ_p D²/(18 μ_a), about 0.3 ms for a 10 µm
//! drop); explicit Euler needs dt < 2τ, the other [`Integrator`]s do not.
//!
//! The terminal fall speed v_t solves k(v_t) v_t = (1 − ρ_a/ρ_p) |g|; for constant C_r,
//! v_t = √(4 g D (ρ_p − ρ_a) / (3 ρ_a C_r)); for Stokes, v_t = (ρ_p − ρ_a) g D² / (18 μ_a).
//!
//! Eq. (10) of the paper (the stream's air resistance) is printed along +u_p, which accelerates
//! a falling particle; [`equations`] has the printed and the corrected form. Eqs. (12) and (13)
//! have the right signs.
//!
//! ## Symbols (SI units)
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | D | drop diameter | m |
//! | u_p, u_a | drop and air velocity | m/s |
//! | s = \|u_a − u_p\| | slip speed | m/s |
//! | ρ_p, ρ_a | drop (liquid) and air density | kg/m³ |
//! | μ_a | dynamic viscosity of air | Pa·s |
//! | σ | surface tension of the liquid | N/m |
//! | g | gravity | m/s² |
//! | C_r, C_d | drag coefficient (constant, Reynolds-dependent) | – |
//! | Re, We | Reynolds ρ_a s D/μ_a, Weber ρ_a s² D/σ | – |
//! | k | drag rate | 1/s |
//! | τ | relaxation time | s |
//! | m | drop mass ρ_p π D³/6 | kg |
//!
//! ## Example
//!
//! ```
//! use waterfall_droplet::{Drag, Integrator, Model, NewDrop, Spray, StillAir, nalgebra::Vector3};
//!
//! // The paper's constant drag coefficient, water drops in air at 20 °C, 1013.25 hPa.
//! let model = Model::water_in_air(Drag::constant(0.44)?);
//! let d: f64 = 2.0e-3; // 2 mm
//! let v_t = model.terminal_velocity(d)?;
//! let exact = (4.0 * 9.80665 * d * (998.2 - 1.204) / (3.0 * 1.204 * 0.44)).sqrt();
//! assert!((v_t - exact).abs() < 1e-12 * exact);
//!
//! // Release 1000 drops from rest; after 10 s with 10 ms steps they fall at v_t.
//! let mut spray = Spray::new(model, Integrator::ExponentialMidpoint);
//! for i in 0..1000 {
//!     spray.spawn(NewDrop {
//!         position: Vector3::new(i as f64, 0.0, 100.0),
//!         velocity: Vector3::zeros(),
//!         diameter: d,
//!         lifetime: 5.0,
//!     })?;
//! }
//! let mut expired = Vec::new();
//! for _ in 0..1000 {
//!     expired.extend(spray.step(&StillAir, 0.01)?);
//! }
//! // Every drop expired after its 5 s lifetime and was handed back with its mass.
//! assert!(spray.is_empty() && expired.len() == 1000);
//! assert!((expired[0].velocity.z + v_t).abs() < 1e-3 * v_t);
//! assert!((expired[0].mass - 998.2 * std::f64::consts::PI * d.powi(3) / 6.0).abs() < 1e-18);
//! # Ok::<(), waterfall_droplet::DropletError>(())
//! ```
//!
//! ## Generic precision
//!
//! Everything is generic over [`Real`] (`f32` or `f64`). There are no feature flags.
//!
//! See `docs/droplet.md` in the repository for the verification of every equation, the
//! validation against Gunn & Kinzer (1949) and the errata.

pub use nalgebra;

mod air;
mod beard1976;
pub mod dispersion;
pub mod drag;
pub mod equations;
mod error;
pub mod exchange;
pub mod integrator;
mod model;
mod phi;
mod real;
mod sample;
mod slip;
mod solve;
mod spray;
mod stepping;
mod table;

pub use air::{Air, AirField, AirFns, ArrayAir, Liquid, StillAir, UniformWind};
pub use beard1976::beard_1976_terminal_velocity;
pub use dispersion::{Eddies, drag_response};
pub use drag::{
    CliftGauvin, ConstantCr, DeformedDrop, Drag, DragLaw, DragScales, Morrison, MorrisonTable,
    SchillerNaumann, Stokes,
};
pub use error::DropletError;
pub use exchange::Exchange;
pub use integrator::Integrator;
pub use model::{Model, STANDARD_GRAVITY};
pub use real::Real;
pub use spray::{DropView, NewDrop, RemovedDrop, Spray};
