//! The scene types: sections, enums, derived quantities, parsing.

use serde::{Deserialize, Serialize};

pub use crate::stream_fields::{Emission, LipModel, StreamSolver};
use crate::stream_fields::{
    default_parcels_per_particle, default_thin_sheet_fraction, default_turbulence_intensity,
    is_default_parcels_per_particle, is_default_thin_sheet_fraction,
    is_default_turbulence_intensity,
};
use thiserror::Error;
use waterfall_droplet::Integrator;
use waterfall_sph::solver::LipLattice;
use waterfall_stable_fluids::Buoyancy;

/// A scene field that failed validation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SceneError {
    /// A value outside its allowed range.
    #[error("scene.{field} = {value}{unit} is out of range: must be {allowed}")]
    OutOfRange {
        /// Dotted path of the field, e.g. `stream.flow_rate`.
        field: String,
        /// The value given, as written.
        value: String,
        /// Its unit with a leading space (empty when dimensionless).
        unit: &'static str,
        /// The allowed range in words, e.g. `> 0`.
        allowed: String,
    },
    /// Two fields that do not fit together.
    #[error("scene.{field}: {message}")]
    Inconsistent {
        /// Dotted path of the field.
        field: String,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// The text is not TOML of a scene (the message has the line and column).
    #[error(transparent)]
    Toml(#[from] toml::de::Error),
}

/// Which particles make splash spray (the two columns of the paper's Fig. 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SprayMethod {
    /// The proposed method (Fig. 4(b)): spray from main-stream particles striking the basin
    /// surface, by Eq. (4).
    BasinImpacts,
    /// The previous method (Mukai et al. 2014, Fig. 4(a)): spray from isolated particles of
    /// the stream (Eqs. 1–3), wherever they are.
    IsolatedParticles,
}

/// Which classes of impacting stream particle make spray in the proposed method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ImpactClasses {
    /// Main-stream particles only (the paper's words, Section 3).
    Main,
    /// Main-stream and free-surface particles.
    MainAndFreeSurface,
    /// Every stream particle that strikes the basin (for streams too coarse to keep a
    /// main-stream core down to the basin).
    All,
}

/// The drag law of the drops (Eq. 12's C_r), from the `droplet` crate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DropDrag {
    /// The paper's constant C_r ([`SprayScene::drag_coefficient`]).
    Constant,
    /// Stokes drag, C_d = 24/Re.
    Stokes,
    /// Schiller–Naumann, C_d = 24/Re (1 + 0.15 Re^0.687), Re < 1000.
    SchillerNaumann,
    /// Morrison's (2013) sphere law with the flattening correction of deformed drops
    /// (`waterfall_droplet::Drag::spray_default`): within 3.6 % of Gunn & Kinzer (1949) up to
    /// 1 mm and 7.9 % over their whole table (0.078–5.8 mm), the most accurate law measured
    /// (`docs/droplet.md`).
    DeformedMorrison,
}

/// The time integrator of the drops (Eqs. 11–13), from the `droplet` crate
/// ([`Integrator`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DropIntegrator {
    /// Explicit Euler (first order; unstable for dt > 2τ).
    ExplicitEuler,
    /// Drag-implicit Euler (first order, L-stable).
    ImplicitEuler,
    /// Exponential midpoint (second order, exact for Stokes drops in uniform air).
    #[default]
    ExponentialMidpoint,
}

impl From<DropIntegrator> for Integrator {
    fn from(i: DropIntegrator) -> Self {
        match i {
            DropIntegrator::ExplicitEuler => Integrator::ExplicitEuler,
            DropIntegrator::ImplicitEuler => Integrator::ImplicitEuler,
            DropIntegrator::ExponentialMidpoint => Integrator::ExponentialMidpoint,
        }
    }
}

/// The scheme advecting the cloud's velocity (issue 16), from the `stable-fluids` crate
/// ([`waterfall_stable_fluids::AdvectionScheme`]); the default is the crate's
/// `VELOCITY_DEFAULT`, chosen by measured error per cost (docs/stable-fluids.md, "Advection
/// defaults").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CloudAdvection {
    /// Semi-Lagrangian backtrace (Stam 1999): first order, the most diffusive.
    SemiLagrangian,
    /// MacCormack with the min/max clamp (Selle et al. 2008): second order (default).
    #[default]
    Maccormack,
    /// BFECC with the clamp (Kim et al. 2005).
    Bfecc,
}

impl From<CloudAdvection> for waterfall_stable_fluids::AdvectionScheme {
    fn from(a: CloudAdvection) -> Self {
        match a {
            CloudAdvection::SemiLagrangian => Self::SemiLagrangian,
            CloudAdvection::Maccormack => Self::MacCormack,
            CloudAdvection::Bfecc => Self::Bfecc,
        }
    }
}

/// How the drops and the cloud's air exchange momentum (issue 12, item 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CloudCoupling {
    /// Drops feel the air (Eqs. 11–13), the air never feels the drops (the paper; default).
    #[default]
    OneWay,
    /// The spray drops' drag impulses go back to the air grid exactly (`two_way.rs`,
    /// `air_coupling.rs`); the curtain's parcels (the falling stream below the hand-over) feel
    /// the air but do not push it.
    TwoWayDrops,
    /// The spray drops and the curtain's parcels both push the air (the falling stream drags
    /// the air down: the plunge-pool wind; the default scene's choice). Also read as
    /// `"two-way-drops-and-stream"`.
    #[serde(alias = "two-way-drops-and-stream")]
    TwoWay,
}

/// The buoyancy model of the cloud (the `f` of Eq. 14), from the `stable-fluids` crate
/// ([`Buoyancy`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CloudBuoyancy {
    /// No buoyancy.
    None,
    /// Eq. (17) as printed, from the Eq. (16) densities of the cells below and above each
    /// z-face (the paper's model, the default of the scene).
    #[default]
    Eq17,
    /// Parcel buoyancy relative to the ambient air.
    Parcel,
    /// Boussinesq buoyancy `a_z = α_T (T − T_amb) − α_v ρ_v`.
    Boussinesq {
        /// α_T (m s⁻² K⁻¹).
        alpha_t: f64,
        /// α_v (m⁴ kg⁻¹ s⁻²).
        alpha_v: f64,
    },
}

impl From<CloudBuoyancy> for Buoyancy {
    fn from(b: CloudBuoyancy) -> Self {
        match b {
            CloudBuoyancy::None => Buoyancy::None,
            CloudBuoyancy::Eq17 => Buoyancy::Eq17,
            CloudBuoyancy::Parcel => Buoyancy::Parcel,
            CloudBuoyancy::Boussinesq { alpha_t, alpha_v } => {
                Buoyancy::Boussinesq { alpha_t, alpha_v }
            }
        }
    }
}

fn water_surface_tension() -> f64 {
    0.0728
}

/// The lip emitter and the SPH water stream (stage A, steps A1–A6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StreamScene {
    /// Height of the lip above the basin water surface (m).
    pub fall_height: f64,
    /// Width of the lip, along x (m).
    pub lip_width: f64,
    /// Thickness of the water sheet at the lip, along z (m).
    pub lip_thickness: f64,
    /// Volume flow rate over the lip (m³/s).
    pub flow_rate: f64,
    /// SPH particle spacing Δx (m). With `lip = "hydraulic"` the largest spacing: the solver
    /// uses Δx = y_b/k with the smallest whole k that fits ([`Scene::spacing`]), so that the
    /// brink sheet is k particles thick.
    pub particle_spacing: f64,
    /// Kernel support radius over the spacing, h/Δx (dimensionless).
    pub smoothing_ratio: f64,
    /// Speed that sets the numerical speed of sound c = max_speed/√η (m/s): the speed of the
    /// flow *relative to itself* that compressibility must resolve, not the fall speed.
    pub sound_speed_scale: f64,
    /// α_free of Eq. (1) (dimensionless, 0 < α_iso < α_free < 1, Eq. 3).
    pub alpha_free: f64,
    /// α_iso of Eq. (2) (dimensionless).
    pub alpha_iso: f64,
    /// Air-resistance coefficient C_r of Eq. (10) (dimensionless); 0 switches drag off.
    pub air_drag_coefficient: f64,
    /// Largest SPH time step (s).
    pub max_dt: f64,
    /// Simulated duration of stage A (s).
    pub duration: f64,
    /// Horizontal margin of the SPH domain around the stream's reach (m): particles leaving
    /// the domain are removed and booked as `stream_left_domain`.
    pub domain_margin: f64,
    /// How the lip sheet is set: `lattice` (the thickness `lip_thickness`, the speed from
    /// continuity over the emitter's lattice) or `hydraulic` (the brink of a free overfall:
    /// thickness y_b = 0.715 (q²/g)^(1/3), speed v_b = q/y_b, see [`crate::hydraulics`];
    /// `lip_thickness` is then not used). Default `lattice` (older scene files).
    #[serde(default, skip_serializing_if = "LipModel::is_lattice")]
    pub lip: LipModel,
    /// When the lip releases its particles: `layers` (a whole lattice layer at once, no lip
    /// turbulence) or `staggered` (each column at its own phase, with the lip turbulence
    /// `turbulence_intensity` given to the SPH particles across the flow). Default `layers`
    /// (older scene files); the default scene uses `staggered`.
    #[serde(default, skip_serializing_if = "Emission::is_layers")]
    pub emission: Emission,
    /// Hand SPH particles over to drop parcels where the sheet breaks up or thins below the
    /// SPH resolution ([`crate::breakup`]). Default `false` (older scene files).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub handover: bool,
    /// The thin-sheet criterion of the hand-over: a particle is handed over where the sheet's
    /// thickness q/|v| falls below this fraction of the spacing (dimensionless, (0, 1]).
    #[serde(
        default = "default_thin_sheet_fraction",
        skip_serializing_if = "is_default_thin_sheet_fraction"
    )]
    pub thin_sheet_fraction: f64,
    /// Issuance turbulence intensity Tu = u'/V at the lip (dimensionless, [0, 0.3]): the
    /// velocity dispersion the hand-over gives the parcels normal to the motion, u' = Tu |v|.
    /// Default 0.05: inside 1.2 % (weir nappes, Castillo 2006) to 2–8 % (prototype nozzle jets,
    /// Manso et al. 2008) and 4.4–12.7 % (pipe jets, Trettel 2019).
    #[serde(
        default = "default_turbulence_intensity",
        skip_serializing_if = "is_default_turbulence_intensity"
    )]
    pub turbulence_intensity: f64,
    /// Drop parcels made from each handed-over SPH particle ([1, 64]).
    #[serde(
        default = "default_parcels_per_particle",
        skip_serializing_if = "is_default_parcels_per_particle"
    )]
    pub parcels_per_particle: u32,
    /// The SPH pressure solver: `wcsph` (default) or `dfsph` (divergence-free SPH, Bender &
    /// Koschier 2015/2017: the step follows the flow speed only, so no Mach limit).
    #[serde(default, skip_serializing_if = "StreamSolver::is_wcsph")]
    pub solver: StreamSolver,
}

/// The basin: its water surface and the plunge zone.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BasinScene {
    /// Height z of the basin water surface (m).
    pub surface_height: f64,
    /// Depth of the plunge pool below the surface (m); the pool is where mass booked to the
    /// basin goes.
    pub depth: f64,
}

/// The ambient air (Eq. 16) and gravity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirScene {
    /// Air temperature T (°C).
    pub temperature: f64,
    /// Air pressure p (hPa).
    pub pressure: f64,
    /// Ambient vapour pressure e (hPa), the background moisture of Eq. (16).
    pub vapour_pressure: f64,
    /// Gravity g (m/s², positive, acting along −z).
    pub gravity: f64,
}

/// Splash spray (stage B, steps B2–B4, Eq. 4) and the drops (Eqs. 11–13).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SprayScene {
    /// Where spray comes from: `basin-impacts` (proposed) or `isolated-particles` (previous).
    pub method: SprayMethod,
    /// Which impacting classes make spray in the proposed method.
    pub impact_classes: ImpactClasses,
    /// Attenuation coefficient C_a of Eq. (4) (dimensionless).
    pub attenuation: f64,
    /// Floor v_floor of |V_a| in Eq. (4) (m/s): Q_s = C_a Q_m |V_m| / max(|V_a|, v_floor).
    pub air_speed_floor: f64,
    /// Restitution e of the wall rule: the vertical velocity of the impact is reversed and
    /// multiplied by e (dimensionless, 0..1); the horizontal component is kept.
    pub restitution: f64,
    /// Half-angle of the cone around the reflected velocity the drops leave in (degrees).
    pub cone_half_angle: f64,
    /// Fraction of an isolated particle's mass that becomes spray in the previous method.
    pub isolated_fraction: f64,
    /// Median drop diameter of the log-normal distribution (m).
    pub diameter_median: f64,
    /// Geometric standard deviation of the drop diameters (dimensionless, ≥ 1; 1 = one size).
    pub diameter_spread: f64,
    /// Smallest drop diameter kept after sampling (m).
    pub diameter_min: f64,
    /// Largest drop diameter kept after sampling (m).
    pub diameter_max: f64,
    /// Simulated drops (parcels) made per spray event; each carries Q_s / n of mass.
    pub parcels_per_event: u32,
    /// Lifetime of a drop before it becomes cloud vapour (s), step B2/B4.
    pub lifetime: f64,
    /// Drag law of the drops.
    pub drag: DropDrag,
    /// Time integrator of the drops (default `exponential-midpoint`).
    #[serde(default)]
    pub integrator: DropIntegrator,
    /// Surface tension of the drops' water σ (N/m; default 0.0728, water at 20 °C).
    #[serde(default = "water_surface_tension")]
    pub surface_tension: f64,
    /// C_r for [`DropDrag::Constant`] (dimensionless).
    pub drag_coefficient: f64,
    /// Shortcut: drops whose Stokes relaxation time τ is below this fraction of the step move
    /// as tracers of the air (velocity u_a + settling velocity); 0 switches it off.
    pub tracer_tau_fraction: f64,
    /// Shortcut: drops that leave the cloud grid are removed (booked `spray_left_grid`)
    /// instead of being integrated in still air outside it.
    pub cull_outside_grid: bool,
}

/// The spray-cloud grid (stable fluids, steps B4–B6, Eqs. 14–17).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CloudScene {
    /// Cells along x, y, z (exactly three values).
    #[serde(deserialize_with = "exactly_three")]
    pub cells: [usize; 3],
    /// Cell size (m).
    pub cell_size: f64,
    /// World position of the grid's lower corner (m; exactly three values).
    #[serde(deserialize_with = "exactly_three")]
    pub origin: [f64; 3],
    /// Lifetime of cloud vapour (s): vapour older than this is removed (step B4).
    pub lifetime: f64,
    /// Kinematic viscosity of the air in the cloud (m²/s); 0 skips diffusion.
    pub viscosity: f64,
    /// Use the conservative flux-form vapour transport (mass exact to round-off); otherwise
    /// semi-Lagrangian with the numerical mass change booked on its own ledger line.
    pub conservative: bool,
    /// Buoyancy model of the cloud: `parcel` in the default scene (docs/cloud.md says why),
    /// `eq17` (Eq. 17 as printed, the Rust default), `none` or `boussinesq`. With mist, the
    /// mist's loading enters each model's density (`Cloud::step`).
    #[serde(default)]
    pub buoyancy: CloudBuoyancy,
    /// Drop–air momentum coupling (default `one-way`, the paper's).
    #[serde(default)]
    pub coupling: CloudCoupling,
    /// Scheme advecting the air's velocity (default `maccormack`; `semi-lagrangian` is Stam's,
    /// `bfecc`). The vapour's transport is `conservative`'s; this is the velocity only.
    #[serde(default)]
    pub velocity_advection: CloudAdvection,
    /// Expired spray drops become mist (liquid drops carried by the air, settling at their
    /// Stokes speed, evaporating toward saturation at Maxwell's rate with latent cooling,
    /// loading the air: [`crate::mist`], docs/cloud.md) rather than vapour at once (the
    /// paper's B4, `false`). The default scene turns it on: a drop at the end of its tracked
    /// life is still liquid, and turning it into vapour at once needs the latent heat of its
    /// whole mass and, in air near saturation, makes supersaturated vapour (issue 12, item 2).
    #[serde(default = "default_mist")]
    pub mist: bool,
    /// Mist cut-off diameter d_c (m, in (0, 2e-4]): an expired drop's water enters the mist as
    /// drops of diameter `min(D, d_c)`, the largest whose Stokes settling is still within
    /// ~10 % of measured terminal speeds (d_c = 100 µm in the default scene: 0.30 m/s Stokes
    /// against 0.27 m/s, Gunn & Kinzer 1949). Unused with `mist = false`.
    #[serde(default = "default_mist_cutoff")]
    pub mist_cutoff_diameter: f64,
    /// Splash drops of at most `mist_cutoff_diameter` are mist from birth instead of tracked
    /// drops (the fine drops stay suspended in the turbulent air over the basin, which the
    /// tracked drops, with no sub-grid dispersion, cannot: `SprayPhase::emit`, docs/cloud.md).
    /// `false`: every drop is tracked until its lifetime ends (B4). Unused with `mist = false`.
    #[serde(default = "default_mist")]
    pub mist_at_birth: bool,
    /// Spray and curtain parcels see the air's unresolved eddies (issue 11 item 3, issue 12):
    /// a Langevin fluctuation of the air velocity with the sub-grid energy of the resolved
    /// strain rate (Smagorinsky–Yoshizawa), which spreads the curtain's fragments and keeps fine
    /// spray aloft ([`crate::subgrid`], docs/stream.md). `false`: the parcels feel the grid's
    /// interpolated air only (session 6).
    #[serde(default = "default_mist")]
    pub subgrid_dispersion: bool,
}

/// `cloud.mist` when a scene is read without the default scene (see [`CloudScene::mist`]).
fn default_mist() -> bool {
    true
}

/// `cloud.mist_cutoff_diameter` (m) when a scene is read without the default scene.
fn default_mist_cutoff() -> f64 {
    1.0e-4
}

/// Timing of stage B and of the outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunScene {
    /// Step of stage B (drops and cloud) (s).
    pub dt: f64,
    /// Simulated duration of stage B (s); it may exceed stage A's to let the cloud rise.
    pub duration: f64,
    /// Simulated time between output frames (s).
    pub frame_interval: f64,
    /// Simulated time between checkpoints (s).
    pub checkpoint_interval: f64,
    /// Write binary PLY beside the VTK frames.
    pub ply: bool,
    /// Write the cloud grid (.vti) with every frame.
    pub cloud_frames: bool,
}

/// Where the cloud "first appears" for the Fig. 4 figure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fig4Scene {
    /// Vapour born below `surface_height + basin_zone_height` (m) counts as *from the basin*;
    /// above it, as *beside the stream*.
    pub basin_zone_height: f64,
}

/// Resource limits checked before a run ([`Scene::estimate`]); not part of the stream hash.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsScene {
    /// Most stream particles in flight the estimate may reach.
    pub max_stream_particles: u64,
    /// Most memory the stream and the cloud grid may need (bytes); also the cloud grid's own
    /// guard (`FluidConfig::memory_limit_bytes`).
    pub memory_limit_bytes: u64,
    /// Most bytes the output frames may take.
    pub output_limit_bytes: u64,
}

impl Default for LimitsScene {
    fn default() -> Self {
        Self {
            max_stream_particles: 5_000_000,
            memory_limit_bytes: 8 << 30,
            output_limit_bytes: 20 << 30,
        }
    }
}

/// Deserialises a `[T; 3]` from a sequence of exactly three values (a fourth is an error, not
/// dropped).
fn exactly_three<'de, D, T>(d: D) -> Result<[T; 3], D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    let v: Vec<T> = Vec::deserialize(d)?;
    let n = v.len();
    <[T; 3]>::try_from(v).map_err(|_| {
        serde::de::Error::custom(format!("expected exactly 3 values (x, y, z), found {n}"))
    })
}

/// A whole scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Name of the scene; the output folder is `out/<name>/`.
    pub name: String,
    /// Seed of the random numbers (drop sizes and directions).
    pub seed: u64,
    /// The stream (stage A).
    pub stream: StreamScene,
    /// The basin.
    pub basin: BasinScene,
    /// The air.
    pub air: AirScene,
    /// The spray.
    pub spray: SprayScene,
    /// The cloud grid.
    pub cloud: CloudScene,
    /// Timing and outputs.
    pub run: RunScene,
    /// The Fig. 4 measure.
    pub fig4: Fig4Scene,
    /// Resource limits checked before the run.
    #[serde(default)]
    pub limits: LimitsScene,
    /// The renderer's camera (`waterfall render`: position, look_at, fov, width, height,
    /// shutter …; see docs/rendering.md). Passed through to the resolved `scene.toml`
    /// unchecked by the simulation, which does not use it; not part of the stream hash.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<toml::Table>,
}

impl Scene {
    /// The text of the embedded default scene (`coupling/data/default_scene.toml`): Kegon
    /// Falls (97 m drop, 7 m lip, about 1 m³/s) at a resolution that runs in a few minutes.
    pub const DEFAULT_TOML: &'static str = include_str!("../../data/default_scene.toml");

    /// The default scene, parsed from [`Scene::DEFAULT_TOML`].
    pub fn default_scene() -> Scene {
        Self::from_toml_str(Self::DEFAULT_TOML).expect("the embedded default scene is valid")
    }

    /// Parses a scene from TOML text and validates it. Every field the text leaves out comes
    /// from the embedded default scene ([`Scene::DEFAULT_TOML`]), section by section: a scene
    /// of three lines (`name`, `stream.flow_rate`, `run.duration`) is a whole scene. Unknown
    /// fields and sections are still refused.
    ///
    /// # Errors
    /// [`SceneError::Toml`] (with line and column where the text alone shows them) or the
    /// first field that fails validation.
    pub fn from_toml_str(text: &str) -> Result<Scene, SceneError> {
        let user: toml::Table = toml::from_str(text)?;
        let scene = match toml::Value::Table(Self::with_defaults(user)).try_into::<Scene>() {
            Ok(s) => s,
            Err(merged) => {
                // The text alone reports the same mistake with its line and column, unless
                // its first complaint is a field the defaults fill.
                return Err(match toml::from_str::<Scene>(text) {
                    Err(e) if !e.to_string().contains("missing field") => e.into(),
                    _ => merged.into(),
                });
            }
        };
        scene.validate()?;
        Ok(scene)
    }

    /// `user` over the default scene: a section in both is merged key by key (the user's
    /// value wins), anything else is taken as the user wrote it.
    fn with_defaults(user: toml::Table) -> toml::Table {
        let mut merged: toml::Table =
            toml::from_str(Self::DEFAULT_TOML).expect("the embedded default scene is TOML");
        for (key, value) in user {
            match (merged.get_mut(&key), value) {
                (Some(toml::Value::Table(section)), toml::Value::Table(fields)) => {
                    section.extend(fields);
                }
                (_, value) => {
                    merged.insert(key, value);
                }
            }
        }
        merged
    }

    /// The scene as TOML text (the resolved scene written beside the outputs).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a scene always serialises")
    }

    /// FNV-1a 64 hash of the sections that decide the stream (seed, stream, basin, air): a
    /// stage-A record can be reused by any scene with the same hash.
    pub fn stream_hash(&self) -> u64 {
        #[derive(Serialize)]
        struct StreamPart<'a> {
            stream: &'a StreamScene,
            basin: &'a BasinScene,
            air: &'a AirScene,
        }
        let t = toml::to_string(&StreamPart {
            stream: &self.stream,
            basin: &self.basin,
            air: &self.air,
        })
        .expect("the stream sections serialise");
        crate::record::fnv1a64(t.as_bytes())
    }

    /// The lip's centre (m, world frame).
    pub fn lip_center(&self) -> [f64; 3] {
        [
            0.0,
            0.0,
            self.basin.surface_height + self.stream.fall_height,
        ]
    }

    /// Rest density of water used by the stream and the drops (kg/m³).
    pub const WATER_DENSITY: f64 = 1000.0;

    /// Mass flow rate over the lip, ρ_w Q (kg/s).
    pub fn mass_flow_rate(&self) -> f64 {
        Self::WATER_DENSITY * self.stream.flow_rate
    }

    /// Ambient air density by Eq. (16) (kg/m³), from the stable-fluids crate's
    /// [`moist_air_density_eq16`](waterfall_stable_fluids::moist_air::moist_air_density_eq16)
    /// of `air.temperature` (°C), `air.pressure` and `air.vapour_pressure` (hPa).
    pub fn air_density(&self) -> f64 {
        let a = &self.air;
        waterfall_stable_fluids::moist_air::moist_air_density_eq16(
            a.temperature,
            a.pressure,
            a.vapour_pressure,
        )
    }

    /// Free-fall time from the lip to the basin without drag (s): √(2H/g).
    pub fn free_fall_time(&self) -> f64 {
        (2.0 * self.stream.fall_height / self.air.gravity).sqrt()
    }

    /// Lattice points of the lip emitter across its width and thickness: ⌈W/Δx⌉, ⌈t/Δx⌉
    /// (rounded, at least one), as the SPH crate's emitter places them; t is
    /// [`Scene::sheet_thickness`].
    pub fn lip_lattice(&self) -> (usize, usize) {
        // The rule has one home, the SPH crate's `LipLattice`. A lip it refuses (a length of
        // 1e300, too many points) is refused by `validate` before any run, naming the scene
        // field; here it reads as a single point so that the estimates stay finite.
        LipLattice::<3>::new(
            self.stream.lip_width,
            self.sheet_thickness(),
            self.spacing(),
        )
        .map_or((1, 1), |l| (l.across_width, l.across_thickness))
    }

    /// Rms velocity dispersion (m/s) the hand-over gives the parcels of a particle moving at
    /// `speed` (m/s), normal to its motion ([`crate::breakup::split`]). With the staggered,
    /// turbulent emitter the SPH particles already carry the lip's turbulence u′ = Tu V_i
    /// across the flow, which Ervine, Falvey & Withers (1997) find the jet keeps as a constant
    /// lateral speed, so the break-up adds the same u′ = Tu V_i (V_i the lip speed), not more;
    /// with the layered emitter (no SPH turbulence) it is Tu |v|, the stream before issue 11.
    pub fn handover_dispersion(&self, speed: f64) -> f64 {
        let tu = self.stream.turbulence_intensity;
        match self.stream.emission {
            crate::stream_fields::Emission::Staggered => tu * self.lip_velocity(),
            crate::stream_fields::Emission::Layers => tu * speed,
        }
    }

    /// Speed of the water leaving the lip, horizontal along +y (m/s), from continuity:
    /// u = Q / (N Δx²) with N the emitter's lattice points, so that the released layers sit
    /// exactly one spacing apart (the SPH emitter's requirement,
    /// [`LipLattice::speed_for_flow_rate`]).
    pub fn lip_velocity(&self) -> f64 {
        let (across_width, across_thickness) = self.lip_lattice();
        LipLattice::<3> {
            across_width,
            across_thickness,
        }
        .speed_for_flow_rate(self.stream.flow_rate, self.spacing())
    }

    /// Horizontal reach of a drag-free stream at the basin (m): u_lip × free-fall time.
    pub fn reach(&self) -> f64 {
        self.lip_velocity() * self.free_fall_time()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_scene_is_valid() {
        Scene::default_scene().validate().unwrap();
    }

    #[test]
    fn negative_flow_rate_names_field_value_and_range() {
        let mut s = Scene::default_scene();
        s.stream.flow_rate = -1.0;
        let e = s.validate().unwrap_err().to_string();
        assert_eq!(
            e,
            "scene.stream.flow_rate = -1 m^3/s is out of range: must be in (0, 100000]"
        );
    }

    #[test]
    fn alpha_free_below_alpha_iso_is_refused_citing_eq3() {
        let mut s = Scene::default_scene();
        s.stream.alpha_free = 0.2;
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("stream.alpha_free = 0.2"), "{e}");
        assert!(e.contains("Eq. 3"), "{e}");
    }

    #[test]
    fn kegon_air_density_is_near_standard() {
        let s = Scene::default_scene();
        let rho = s.air_density();
        assert!((rho - 1.222).abs() < 0.01, "{rho}");
    }
}
