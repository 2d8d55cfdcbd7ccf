//! The scene: every parameter of a two-stage waterfall run, validated once.
//!
//! Units: SI (m, s, kg, m/s, m³/s, m/s², m²/s, N/m) for every field except the ambient air of
//! Eq. (16), which is given as the paper prints it: `air.temperature` in °C, `air.pressure`
//! and `air.vapour_pressure` in hPa (converted to K and Pa where the grid needs SI,
//! [`crate::cloud::fluid_config`]); and `spray.cone_half_angle` in degrees. Each field's doc
//! states its unit.
//!
//! A scene is plain data (serde, unknown fields refused); [`Scene::validate`] checks every
//! field and reports the first bad one as a [`SceneError`] naming the field, the value and the
//! allowed range, e.g. `scene.stream.flow_rate = -1 m^3/s is out of range: must be > 0`.
//!
//! Axes (world frame, right-handed, **Z up** as in Blender): `x` runs along the lip (across
//! the fall), `y` points away from the cliff face (the stream leaves the lip along +y), `z` is
//! up. The basin's water surface is the plane `z = basin.surface_height`, the lip's centre is
//! at `(0, 0, basin.surface_height + stream.fall_height)` and the cliff face is the plane
//! `y = 0` below it.
//!
//! Files: `types.rs` (the sections, enums, parsing and derived quantities), `validate.rs`
//! (ranges, consistency, the cost estimate against `[limits]`).

mod types;
mod validate;

pub use types::{
    AirScene, BasinScene, CloudAdvection, CloudBuoyancy, CloudCoupling, CloudScene, DropDrag,
    DropIntegrator, Emission, Fig4Scene, ImpactClasses, LimitsScene, LipModel, RunScene, Scene,
    SceneError, SprayMethod, SprayScene, StreamScene, StreamSolver,
};
pub use validate::{
    BYTES_PER_PARTICLE, Estimate, MAX_DURATION, MAX_LIP_SPEED, MAX_STAGE_B_STEPS,
    OUTPUT_BYTES_PER_CELL, OUTPUT_BYTES_PER_PARTICLE,
};
