//! # waterfall-coupling
//!
//! The thin wiring of the two stages of Mukai, Hizono & Chang (2018), "Particle based
//! Waterfall Simulation with Spray Cloud Emerging from Basin" (SIMULTECH 2018), Section 5:
//!
//! * **Stage A** (steps A1–A6, [`StageA`]): the water stream alone, by the SPH solver of
//!   `waterfall-sph` — a lip emitter, the fall with air resistance (Eqs. 9–10), the basin
//!   surface as a sink plane; every particle striking the basin (time, position, velocity,
//!   mass, class by Eqs. 1–3, id) and every particle's first classification as isolated are
//!   written to a versioned, checksummed [`record`].
//! * **Stage B** (steps B1–B7, [`StageB`]): splash spray by Eq. (4),
//!   `Q_s = C_a Q_m |V_m| / |V_a|` per impacting main-stream particle ([`splash`]), with the
//!   wall rule; drops of log-normal diameters moved by `waterfall-droplet` (Eqs. 11–13) in the
//!   cloud's air; drops older than their lifetime become vapour in the `waterfall-stable-fluids`
//!   grid (B4), which moves and rises by Eqs. (14)–(17) (B5) and gives the drops their air
//!   velocity (B6). The previous method (spray from isolated particles, Fig. 4(a)) is selectable
//!   beside the proposed one (spray from basin impacts, Fig. 4(b)).
//! * A water-mass [`ledger`] that balances to round-off at every stage-B step.
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | Q_m | mass of an impacting stream particle | kg |
//! | Q_s | spray mass made by it, Eq. (4) | kg |
//! | V_m | its velocity before the impact | m/s |
//! | V_a | cloud air velocity at the impact point | m/s |
//! | C_a | attenuation coefficient of Eq. (4) | – |
//! | v_floor | floor of \|V_a\| | m/s |
//! | e | restitution of the wall rule | – |
//! | D | drop diameter (log-normal) | m |
//! | ρ_v | cloud vapour density | kg/m³ |
//!
//! Axes: x along the lip, y away from the cliff, z up (see [`scene`]).
//!
//! ## Example
//! Eq. (4) with the floor in still air, and the mass cap:
//! ```
//! use waterfall_coupling::splash::spray_mass;
//! // 1 kg striking at 40 m/s in still air, C_a = 0.01, floor 1 m/s: 0.4 kg of spray.
//! assert!((spray_mass(0.01, 1.0, 40.0, 0.0, 1.0) - 0.4).abs() < 1e-15);
//! // Never more spray than water: capped at the 1 kg that struck.
//! assert_eq!(spray_mass(1.0, 1.0, 40.0, 0.0, 1.0), 1.0);
//! ```
//!
//! No feature flags.

pub use nalgebra;
pub use waterfall_droplet;
pub use waterfall_sph;
pub use waterfall_stable_fluids;

pub mod air_coupling;
pub mod breakup;
pub mod cloud;
pub mod curtain;
pub mod error;
pub mod event;
pub mod hydraulics;
pub mod impacts;
pub mod ledger;
pub mod mist;
pub mod num;
pub mod plume;
pub mod record;
pub mod rng;
pub mod scene;
pub mod sheet;
pub mod source;
pub mod splash;
pub mod spray;
pub mod stage_a;
pub mod stage_b;
pub mod stream_fields;
pub mod subgrid;
pub mod two_way;
pub mod warning;

pub use cloud::CloudOrigin;
pub use error::CouplingError;
pub use event::{Cause, Class, Event, ParticleEvent, StepTotals};
pub use ledger::Ledger;
pub use record::{Record, RecordError, RecordHeader, RecordWriter};
pub use scene::{Scene, SceneError, SprayMethod};
pub use source::{LiveSource, RecordSource, StreamSource, read_record};
pub use stage_a::StageA;
pub use stage_b::{StageB, StepSummary};
pub use warning::Warning;
