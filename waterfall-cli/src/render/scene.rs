//! What the renderer draws, as plain in-memory data: particles with a class code, a vapour
//! density grid, and a static environment (ground, basin, rock boxes, sky).

use super::RenderError;
use super::vec3::V3;

/// The class of a drawn particle: the paper's three water-stream classes (Eqs. 1–3, Fig. 2) and
/// the splash spray drops of Section 4.2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ParticleClass {
    /// Main-stream particle (density at or above α_free ρ_main).
    Main,
    /// Free-surface particle (α_iso ρ_main ≤ density < α_free ρ_main).
    FreeSurface,
    /// Isolated particle (density below α_iso ρ_main).
    Isolated,
    /// Splash spray drop (Eqs. 11–13).
    Spray,
}

impl ParticleClass {
    /// All classes, in code order.
    pub const ALL: [ParticleClass; 4] = [
        ParticleClass::Main,
        ParticleClass::FreeSurface,
        ParticleClass::Isolated,
        ParticleClass::Spray,
    ];

    /// The class of a numeric code: 0 main, 1 free surface, 2 isolated, 3 spray.
    pub fn from_code(code: u8) -> Option<ParticleClass> {
        Self::ALL.get(code as usize).copied()
    }

    /// The numeric code of this class (see [`ParticleClass::from_code`]).
    pub fn code(self) -> u8 {
        self as u8
    }

    /// Default display colour, linear RGB in [0, 1].
    pub fn colour(self) -> [f32; 3] {
        match self {
            ParticleClass::Main => [0.16, 0.34, 0.70],
            ParticleClass::FreeSurface => [0.50, 0.72, 0.95],
            ParticleClass::Isolated => [0.86, 0.93, 1.0],
            ParticleClass::Spray => [1.0, 1.0, 1.0],
        }
    }

    /// Human-readable name.
    pub fn name(self) -> &'static str {
        match self {
            ParticleClass::Main => "main stream",
            ParticleClass::FreeSurface => "free surface",
            ParticleClass::Isolated => "isolated",
            ParticleClass::Spray => "spray",
        }
    }
}

/// Particles to splat: positions (m), classes, and drawn radii (m).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// Positions, m.
    pub positions: Vec<V3>,
    /// Class of each particle.
    pub classes: Vec<ParticleClass>,
    /// Drawn radius of each particle, m (a stream particle is drawn at about half its spacing;
    /// spray drops are drawn larger than their true millimetre size so that they are visible).
    pub radii: Vec<f64>,
}

impl Particles {
    /// Appends one particle.
    pub fn push(&mut self, position: V3, class: ParticleClass, radius: f64) {
        self.positions.push(position);
        self.classes.push(class);
        self.radii.push(radius);
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Checks that the three arrays agree in length and hold finite values, radii > 0.
    pub fn validate(&self) -> Result<(), RenderError> {
        if self.classes.len() != self.positions.len() || self.radii.len() != self.positions.len() {
            return Err(RenderError::Invalid {
                field: "particles",
                value: format!(
                    "{} positions, {} classes, {} radii",
                    self.positions.len(),
                    self.classes.len(),
                    self.radii.len()
                ),
                allowed: "equal lengths".into(),
            });
        }
        if let Some(i) = self
            .positions
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return Err(RenderError::Invalid {
                field: "particles.positions",
                value: format!("{:?} at index {i}", self.positions[i]),
                allowed: "finite coordinates".into(),
            });
        }
        if let Some(i) = self.radii.iter().position(|r| !(r.is_finite() && *r > 0.0)) {
            return Err(RenderError::Invalid {
                field: "particles.radii",
                value: format!("{} at index {i}", self.radii[i]),
                allowed: "finite and > 0 m".into(),
            });
        }
        Ok(())
    }
}

/// A cell-centred scalar grid of vapour (spray-cloud) density, kg/m³, as the cloud solver of
/// Section 4.3 carries it. Cell `(i, j, k)` has its centre at `origin + (i + ½, j + ½, k + ½) h`
/// and its value at `values[i + nx (j + ny k)]`.
#[derive(Debug, Clone, PartialEq)]
pub struct DensityGrid {
    /// Lower corner of the grid, m.
    pub origin: V3,
    /// Cell edge length h, m.
    pub cell_size: f64,
    /// Number of cells along x, y, z.
    pub dims: [usize; 3],
    /// Vapour density per cell, kg/m³, x fastest.
    pub values: Vec<f32>,
}

impl DensityGrid {
    /// A grid filled by `f(centre)` (kg/m³) at every cell centre.
    pub fn from_fn(
        origin: V3,
        cell_size: f64,
        dims: [usize; 3],
        f: impl Fn(V3) -> f64,
    ) -> DensityGrid {
        let mut values = Vec::with_capacity(dims[0] * dims[1] * dims[2]);
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let c = [
                        origin[0] + (i as f64 + 0.5) * cell_size,
                        origin[1] + (j as f64 + 0.5) * cell_size,
                        origin[2] + (k as f64 + 0.5) * cell_size,
                    ];
                    values.push(f(c) as f32);
                }
            }
        }
        DensityGrid {
            origin,
            cell_size,
            dims,
            values,
        }
    }

    /// Checks sizes and values: cell size > 0, every dimension ≥ 1, `values` of length
    /// nx·ny·nz, every value finite and ≥ 0.
    pub fn validate(&self) -> Result<(), RenderError> {
        if !(self.cell_size.is_finite() && self.cell_size > 0.0) {
            return Err(RenderError::Invalid {
                field: "cloud.cell_size",
                value: self.cell_size.to_string(),
                allowed: "finite and > 0 m".into(),
            });
        }
        if self.dims.contains(&0) {
            return Err(RenderError::Invalid {
                field: "cloud.dims",
                value: format!("{:?}", self.dims),
                allowed: "every dimension >= 1".into(),
            });
        }
        let n = self.dims[0] * self.dims[1] * self.dims[2];
        if self.values.len() != n {
            return Err(RenderError::Invalid {
                field: "cloud.values",
                value: format!("{} values", self.values.len()),
                allowed: format!("nx*ny*nz = {n} values"),
            });
        }
        if let Some(i) = self
            .values
            .iter()
            .position(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err(RenderError::Invalid {
                field: "cloud.values",
                value: format!("{} at index {i}", self.values[i]),
                allowed: "finite and >= 0 kg/m^3".into(),
            });
        }
        Ok(())
    }

    /// Upper corner of the grid, m.
    pub fn upper(&self) -> V3 {
        [
            self.origin[0] + self.dims[0] as f64 * self.cell_size,
            self.origin[1] + self.dims[1] as f64 * self.cell_size,
            self.origin[2] + self.dims[2] as f64 * self.cell_size,
        ]
    }

    /// Largest value, kg/m³.
    pub fn max(&self) -> f64 {
        self.values.iter().fold(0.0f32, |a, &b| a.max(b)) as f64
    }

    /// Trilinear interpolation of the density at `p` (m), zero outside the grid (the cloud
    /// fades to clear air across the outermost half cell).
    pub fn sample(&self, p: V3) -> f64 {
        let [nx, ny, nz] = self.dims;
        let mut idx = [0isize; 3];
        let mut frac = [0.0f64; 3];
        for a in 0..3 {
            let u = (p[a] - self.origin[a]) / self.cell_size - 0.5;
            let f = u.floor();
            idx[a] = f as isize;
            frac[a] = u - f;
        }
        let get = |i: isize, j: isize, k: isize| -> f64 {
            if i < 0 || j < 0 || k < 0 || i >= nx as isize || j >= ny as isize || k >= nz as isize {
                0.0
            } else {
                self.values[i as usize + nx * (j as usize + ny * k as usize)] as f64
            }
        };
        let (i, j, k) = (idx[0], idx[1], idx[2]);
        let [fx, fy, fz] = frac;
        let c00 = get(i, j, k) * (1.0 - fx) + get(i + 1, j, k) * fx;
        let c10 = get(i, j + 1, k) * (1.0 - fx) + get(i + 1, j + 1, k) * fx;
        let c01 = get(i, j, k + 1) * (1.0 - fx) + get(i + 1, j, k + 1) * fx;
        let c11 = get(i, j + 1, k + 1) * (1.0 - fx) + get(i + 1, j + 1, k + 1) * fx;
        let c0 = c00 * (1.0 - fy) + c10 * fy;
        let c1 = c01 * (1.0 - fy) + c11 * fy;
        c0 * (1.0 - fz) + c1 * fz
    }
}

/// Surface material of an environment box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Material {
    /// Water (the basin): dark blue with a sky reflection.
    Water,
    /// Rock (cliff, lip): grey-brown.
    Rock,
    /// Grass or soil.
    Ground,
}

impl Material {
    /// Base colour, linear RGB.
    pub fn colour(self) -> [f32; 3] {
        match self {
            Material::Water => [0.06, 0.20, 0.30],
            Material::Rock => [0.11, 0.10, 0.085],
            Material::Ground => [0.09, 0.14, 0.06],
        }
    }
}

/// An axis-aligned box of the environment (a basin's water body, a cliff), m.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct SceneBox {
    /// Lower corner, m.
    pub min: [f64; 3],
    /// Upper corner, m.
    pub max: [f64; 3],
    /// Surface material.
    pub material: Material,
}

/// The static surroundings: ground plane, boxes, sky, and the light.
#[derive(Debug, Clone, PartialEq)]
pub struct Environment {
    /// Unit world up direction (the ground plane is normal to it); default +z.
    pub up: V3,
    /// Height of the infinite ground plane along `up`, m (`None`: no ground).
    pub ground_height: Option<f64>,
    /// Boxes (basin water, cliff), m.
    pub boxes: Vec<SceneBox>,
    /// Sky colour at the horizon, linear RGB.
    pub sky_horizon: [f32; 3],
    /// Sky colour at the zenith, linear RGB.
    pub sky_zenith: [f32; 3],
    /// Unit direction towards the sun (lighting of particles and boxes).
    pub sun: V3,
}

impl Default for Environment {
    fn default() -> Self {
        Environment {
            up: [0.0, 0.0, 1.0],
            ground_height: Some(0.0),
            boxes: Vec::new(),
            sky_horizon: [0.80, 0.86, 0.92],
            sky_zenith: [0.30, 0.50, 0.80],
            sun: super::vec3::normalize([0.4, 0.6, 1.0]),
        }
    }
}

/// One frame: the particles and, optionally, the spray-cloud density grid.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frame {
    /// Particles to splat.
    pub particles: Particles,
    /// Vapour density of the spray cloud (`None`: no cloud).
    pub cloud: Option<DensityGrid>,
    /// Simulated time of the frame, s.
    pub time: f64,
}
