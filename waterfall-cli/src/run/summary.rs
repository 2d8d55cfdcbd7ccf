//! What a run did ([`Summary`], `summary.toml`): what `waterfall info` prints.

use serde::{Deserialize, Serialize};

use super::dir::{RunDir, load_toml, save_toml};
use crate::error::Result;

/// What stage A did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageASummary {
    /// Wall time of this invocation (s).
    pub wall_seconds: f64,
    /// Simulated time (s).
    pub simulated_seconds: f64,
    /// SPH steps.
    pub steps: u64,
    /// Particles in the stream at the end.
    pub particles: u64,
    /// Mass emitted at the lip (kg).
    pub emitted_kg: f64,
    /// Mass that struck the basin (kg).
    pub basin_kg: f64,
    /// Mass handed over to the curtain's drop parcels (kg; issue 11).
    #[serde(default)]
    pub handed_over_kg: f64,
    /// Records written.
    pub records: u64,
    /// Stream mass balance residual (kg).
    pub residual_kg: f64,
    /// Frames written.
    pub frames: u64,
    /// Whether the stage resumed from a checkpoint.
    pub resumed: bool,
}

/// What stage B did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageBSummary {
    /// Wall time of this invocation (s).
    pub wall_seconds: f64,
    /// Simulated time (s).
    pub simulated_seconds: f64,
    /// Steps.
    pub steps: u64,
    /// Drops (parcels) alive at the end.
    pub drops: u64,
    /// Cloud vapour mass at the end (kg).
    pub cloud_kg: f64,
    /// Spray mass at the end (kg).
    pub spray_kg: f64,
    /// Mist (liquid water carried by the air, `cloud.mist`) in the cloud grid at the end (kg).
    #[serde(default)]
    pub mist_kg: f64,
    /// Mist settled onto the basin and solids since the start (kg).
    #[serde(default)]
    pub mist_deposited_kg: f64,
    /// Mist carried out through open grid faces since the start (kg).
    #[serde(default)]
    pub mist_outflow_kg: f64,
    /// Mist evaporated into the cloud's vapour since the start (kg).
    #[serde(default)]
    pub evaporated_kg: f64,
    /// Splash water put into the mist at birth since the start (kg): drops of at most
    /// `cloud.mist_cutoff_diameter` with `cloud.mist_at_birth`.
    #[serde(default)]
    pub mist_at_birth_kg: f64,
    /// Largest relative ledger residual over all steps.
    pub max_relative_residual: f64,
    /// Cloud mass first born within the basin zone (kg).
    pub cloud_from_basin_kg: f64,
    /// Cloud mass first born higher, beside the stream (kg).
    pub cloud_beside_stream_kg: f64,
    /// Fraction beside the stream.
    pub beside_stream_fraction: f64,
    /// Frames written.
    pub frames: u64,
    /// Whether the stage resumed from a checkpoint.
    pub resumed: bool,
    /// Curtain parcels in the air at the end (issue 11).
    #[serde(default)]
    pub curtain_parcels: u64,
    /// Mass that struck the basin as main stream (kg): SPH particles of that class and
    /// curtain water masses (drops ≥ 2 mm).
    #[serde(default)]
    pub impact_main_stream_kg: f64,
    /// Mass that struck the basin as free surface (kg): SPH particles of that class and
    /// curtain parcels of smaller drops.
    #[serde(default)]
    pub impact_free_surface_kg: f64,
    /// Mass of isolated SPH particles that struck the basin (kg).
    #[serde(default)]
    pub impact_isolated_kg: f64,
    /// Impacts at which Eq. (4) was evaluated.
    #[serde(default)]
    pub eq4_impacts: u64,
    /// Share of those at which the air speed was below `spray.air_speed_floor` (issue 12).
    #[serde(default)]
    pub eq4_floor_share: f64,
    /// Largest air speed at an evaluated impact (m/s).
    #[serde(default)]
    pub eq4_max_air_speed: f64,
    /// Cloud top above the basin surface at the end (m; `cloud.csv`, issue 12): of the mist
    /// with `cloud.mist`, else of the vapour.
    #[serde(default)]
    pub cloud_top_m: f64,
    /// Horizontal radius of the cloud at the end (m).
    #[serde(default)]
    pub cloud_spread_m: f64,
    /// Largest cloud top over the frames (m).
    #[serde(default)]
    pub cloud_top_max_m: f64,
    /// Largest air speed anywhere over the frames (m/s).
    #[serde(default)]
    pub peak_air_speed_m_s: f64,
    /// Largest air speed in the plunge zone (10 m above the basin) over the frames (m/s).
    #[serde(default)]
    pub plunge_air_speed_m_s: f64,
    /// Width of the curtain across the fall at the end (m; 1st–99th percentile of x weighted
    /// by mass) in the lowest 10 m above the basin (docs/stream.md §10).
    #[serde(default)]
    pub curtain_width_foot_m: f64,
    /// The same in the highest 10 m band of curtain parcels (below the hand-over).
    #[serde(default)]
    pub curtain_width_head_m: f64,
    /// Depth of the curtain away from the cliff at the end (m; 1st–99th percentile of y) in the
    /// lowest 10 m above the basin.
    #[serde(default)]
    pub curtain_depth_foot_m: f64,
    /// The same in the highest 10 m band of curtain parcels.
    #[serde(default)]
    pub curtain_depth_head_m: f64,
    /// The final ledger row (CSV, see `ledger.csv`'s header).
    pub final_ledger: String,
}

/// The whole summary file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Summary {
    /// Scene name.
    pub scene: String,
    /// Spray method.
    pub method: String,
    /// Stage A.
    pub stage_a: Option<StageASummary>,
    /// Stage B.
    pub stage_b: Option<StageBSummary>,
}

/// Reads the summary of a run (empty if there is none).
///
/// # Errors
/// A malformed summary file.
pub fn read_summary(dir: &RunDir) -> Result<Summary> {
    Ok(load_toml(&dir.summary())?.unwrap_or_default())
}

/// Reads the summary, changes it with `f` and writes it back.
pub(crate) fn write_summary(dir: &RunDir, f: impl FnOnce(&mut Summary)) -> Result<()> {
    let mut s = read_summary(dir)?;
    f(&mut s);
    save_toml(&dir.summary(), &s)
}
