//! The new `[stream]` fields of issue 11 that need more than a plain type: the lip model and
//! the defaults of the hand-over fields (a leaf file: it imports nothing from the crate).

// The new fields are left out of the serialised scene while they hold their defaults, so that
// an older scene keeps its text and its `stream_hash` (its stage-A record stays reusable).
pub(crate) fn is_default_thin_sheet_fraction(v: &f64) -> bool {
    *v == default_thin_sheet_fraction()
}
pub(crate) fn is_default_turbulence_intensity(v: &f64) -> bool {
    *v == default_turbulence_intensity()
}
pub(crate) fn is_default_parcels_per_particle(v: &u32) -> bool {
    *v == default_parcels_per_particle()
}
pub(crate) fn default_thin_sheet_fraction() -> f64 {
    0.3
}
pub(crate) fn default_turbulence_intensity() -> f64 {
    0.05
}
pub(crate) fn default_parcels_per_particle() -> u32 {
    4
}

/// How the sheet at the lip is set ([`crate::scene::StreamScene::lip`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LipModel {
    /// `lip_thickness` and continuity over the emitter's lattice (the speed follows).
    #[default]
    Lattice,
    /// The brink of a free overfall (Rouse 1936): thickness and speed from Q, b and g.
    Hydraulic,
}

impl LipModel {
    pub(crate) fn is_lattice(&self) -> bool {
        *self == LipModel::Lattice
    }
}

/// When the lip's lattice points release their SPH particles
/// ([`crate::scene::StreamScene::emission`]; issue 11 item 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Emission {
    /// A whole layer of the lattice at one instant per layer period, with no lip turbulence
    /// (the stream before issue 11).
    #[default]
    Layers,
    /// Each lattice column at its own phase of the layer period (a golden-ratio sequence, so no
    /// synchronised layers exist), each particle with the lip turbulence
    /// `turbulence_intensity` as a frozen divergence-free field across the flow
    /// (`waterfall_sph::solver::LipEmission`, Kraichnan 1970).
    Staggered,
}

impl Emission {
    pub(crate) fn is_layers(&self) -> bool {
        *self == Emission::Layers
    }
}

/// The SPH pressure solver of stage A ([`crate::scene::StreamScene::solver`]; issue 17).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StreamSolver {
    /// Weakly compressible SPH (Tait equation of state; the step and the Mach limit follow the
    /// sound speed `sound_speed_scale / √0.01`).
    #[default]
    Wcsph,
    /// Divergence-free SPH (Bender & Koschier 2015/2017; `waterfall_sph::solver::PressureSolver`):
    /// the step follows the flow speed only, no Mach limit.
    Dfsph,
}

impl StreamSolver {
    pub(crate) fn is_wcsph(&self) -> bool {
        *self == StreamSolver::Wcsph
    }
}
