//! The weakly compressible SPH solver for the water stream (Eqs. 1–3, 5, 9–10 of Mukai,
//! Hizono & Chang 2018), with lip emitters and sinks (the paper's step A2) and solid walls.
//!
//! # Model
//!
//! The momentum equation (5), `du/dt = −∇p/ρ + ν∇²u + f`, is discretised as
//!
//! * density by summation with poly6 (W_d), `ρ_i = Σ_j m_j W_d(x_ij) + Σ_k ψ_k W_d(x_ik)`, the
//!   second sum over boundary particles (Akinci et al. 2012);
//! * Tait pressure `p = B((ρ/ρ0)^γ − 1)`, γ = 7, `B = ρ0 c²/γ`, `c = v_max / sqrt(η)` with
//!   the density-error bound η (default 1 %), clamped at p ≥ 0 ([`TaitEos`]);
//! * the symmetric pressure acceleration with the spiky gradient (W_p),
//!   `a_i = −Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇W_p(x_ij) − Σ_k ψ_k ((p_i + p_k)/ρ_i²) ∇W_p(x_ik)`
//!   with the boundary pressure `p_k = max(0, p_i + ρ_i g·(x_k − x_i))` (Adami et al. 2012);
//! * viscosity: Monaghan's artificial viscosity (default) or Müller's ∇²W_v form
//!   ([`Viscosity`]);
//! * the external acceleration of Eq. (9), gravity plus the air drag of Eq. (10) with the
//!   decelerating sign ([`AirDrag`]);
//! * kick–drift–kick leapfrog (velocity Verlet; symplectic), with the step of
//!   [`StepLimits`]: CFL `C_cfl h/(c + v_max)`, viscous `C_visc h²/ν`, force
//!   `C_force sqrt(h/|a|_max)`.
//!
//! Particles are classified after every density evaluation by Eqs. (1)–(3) ([`Classifier`]).
//! A particle with no fluid or boundary neighbour (isolated, in free flight) skips the SPH
//! sums: only gravity and air drag act on it.
//!
//! | symbol | meaning | unit (3D; 2D per unit depth) |
//! |---|---|---|
//! | Δx | particle spacing | m |
//! | h | kernel support radius (`smoothing_ratio` × Δx) | m |
//! | ρ0, ρ | rest and summed density | kg/m³ |
//! | m | particle mass `ρ0 / Σ W_d` over the lattice | kg |
//! | p, B | pressure, Tait stiffness | Pa |
//! | c | numerical speed of sound | m/s |
//! | ψ_k | boundary volume weight × ρ0 | kg |
//! | g | gravity | m/s² |
//! | ρ_a, C_r, D_p | air density, drag coefficient, particle diameter | kg/m³, –, m |
//! | α_free, α_iso | class thresholds of Eqs. (1)–(2) | – |
//!
//! # Example
//!
//! ```
//! use waterfall_sph::nalgebra::Vector2;
//! use waterfall_sph::solver::{Scene, SolverParams, StepSize};
//!
//! // A 2D pool 0.2 m wide and 0.1 m deep at rest in a box.
//! let dx = 0.01;
//! let params = SolverParams::<f64, 2>::water(dx, (2.0 * 9.81 * 0.1f64).sqrt());
//! let mut solver = Scene::new(params, Vector2::new(-0.1, -0.1), Vector2::new(0.3, 0.3))
//!     .fluid_block(Vector2::new(0.0, 0.0), Vector2::new(0.2, 0.1), Vector2::zeros())
//!     .box_walls(Vector2::new(0.0, 0.0), Vector2::new(0.2, 0.2), true)
//!     .build()
//!     .unwrap();
//! let mass = solver.total_fluid_mass();
//! for _ in 0..20 {
//!     let report = solver.step(StepSize::Adaptive).unwrap();
//!     assert!(report.removed.is_empty());
//! }
//! assert_eq!(solver.total_fluid_mass(), mass);
//! assert_eq!(solver.count_outside(&Vector2::new(0.0, 0.0), &Vector2::new(0.2, 0.2)), 0);
//! ```

// `!(x > 0)` is deliberate throughout the validation: it rejects NaN as well.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod air;
mod boundary;
mod classify;
mod dfsph;
mod emitter;
mod eos;
mod error;
mod estimate;
mod float;
mod forces;
mod fused_kernels;
mod limits;
mod neighbourhood;
mod overfall;
mod params;
mod particles;
mod report;
mod scene;
mod sink;
mod wcsph;

pub use air::AirDrag;
pub use boundary::Wall;
pub use classify::{Classifier, ParticleClass};
pub use dfsph::{DfsphParams, DfsphStats, PressureSolver};
pub use emitter::{EmissionPattern, LipEmission, LipEmitter, LipLattice, MAX_LAYER_POINTS};
pub use eos::TaitEos;
pub use error::{BlowUpCheck, SolverError, StabilityLimit};
pub use estimate::{ResourceEstimate, bytes_per_fluid_particle};
pub use limits::{StepLimits, StepSize};
pub use overfall::{
    FREE_OVERFALL_CSV, FreeOverfall, ROUSE_END_DEPTH_RATIO, sound_speed_for_mach, top_speed_of_fall,
};
pub use params::{DragScope, SMOOTHING_RATIO_RANGE, SolverParams, Viscosity, WallModel};
pub use report::{StepReport, StepTimings};
pub use scene::{FluidBlock, FluidParticle, Scene};
pub use sink::{RemovalCause, RemovalEvent, Sink};
pub use wcsph::Solver;
