//! `waterfall render`: pictures of a run, drawn by a small software renderer.
//!
//! What it draws (the paper's Figs. 4 and 5):
//! - the water-stream particles of Eqs. (1)–(3) and the splash drops of Eqs. (11)–(13), splatted
//!   as depth-tested shaded discs of their drawn radius, coloured by class
//!   ([`ParticleClass`]: main stream, free surface, isolated, spray);
//! - the spray cloud of Section 4.3 ray-marched as a translucent volume through the vapour
//!   density grid ρ_v (kg/m³) with Beer–Lambert absorption `T = exp(−k ∫ ρ_v ds)`, green as in
//!   the paper's Fig. 4 or white;
//! - the environment: a ground plane, axis-aligned boxes (the basin's water body, the cliff),
//!   aerial haze, and a sky gradient.
//!
//! Everything is plain in-memory data ([`Frame`], [`Environment`], [`Camera`]) so it is testable
//! without files; [`reader`] loads the frames a run wrote, and [`run`] renders them all.
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | ρ_v | vapour (cloud) density in a grid cell | kg/m³ |
//! | k | mass extinction coefficient | m²/kg |
//! | s | ray-march step | m |
//! | T | transmittance | 1 |
//! | h | cloud cell size | m |
//!
//! ```
//! use waterfall_cli::render::{Camera, Environment, Frame, ParticleClass, RenderSettings, render};
//! // Z up: the camera stands 10 m in front of a particle 1 m above the ground.
//! let camera = Camera { position: [0.0, -10.0, 1.0], look_at: [0.0, 0.0, 1.0], width: 64, height: 48, ..Camera::default() };
//! let mut frame = Frame::default();
//! frame.particles.push([0.0, 0.0, 1.0], ParticleClass::Main, 0.5);
//! let img = render(&camera, &Environment::default(), &frame, &RenderSettings::default()).unwrap();
//! // The particle sits in the image centre and no pixel shows cloud.
//! let centre = img.index(32, 24);
//! assert!(matches!(img.hit[centre], waterfall_cli::render::Hit::Particle(0)));
//! assert!(img.cloud_alpha.iter().all(|&a| a == 0.0));
//! ```

pub mod camera;
pub mod compose;
pub mod raster;
pub mod reader;
pub mod scene;
pub mod vec3;

use std::path::{Path, PathBuf};

pub use camera::{Camera, CameraFrame, Projected};
pub use raster::{CLOUD_GREEN, CLOUD_WHITE, Hit, Image, RenderSettings, render};
pub use scene::{DensityGrid, Environment, Frame, Material, ParticleClass, Particles, SceneBox};

/// Errors of the renderer.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// A value outside its allowed range.
    #[error("invalid {field} = {value}: allowed {allowed}")]
    Invalid {
        /// The offending field.
        field: &'static str,
        /// Its value.
        value: String,
        /// The allowed range.
        allowed: String,
    },
    /// A file could not be read or written.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A run file that does not parse.
    #[error("{}: {message}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
}

/// Arguments of `waterfall render`.
#[derive(Debug, Clone, clap::Args)]
pub struct RenderArgs {
    /// Output folder of a finished run (for example `out/<scene>`).
    pub run_dir: PathBuf,
    /// Folder the PNG frames are written into (default `<run_dir>/png`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// A TOML file with a `[camera]` table that replaces the scene's camera.
    #[arg(long)]
    pub camera: Option<PathBuf>,
    /// Override the image width, pixels.
    #[arg(long)]
    pub width: Option<u32>,
    /// Override the image height, pixels.
    #[arg(long)]
    pub height: Option<u32>,
    /// Draw the spray cloud white instead of the paper's green.
    #[arg(long)]
    pub white: bool,
    /// Render only every N-th frame.
    #[arg(long, default_value_t = 1)]
    pub every: usize,
    /// Supersampling factor per axis (1–4).
    #[arg(long, default_value_t = 2)]
    pub supersample: u32,
    /// Also write an animated GIF preview `preview.gif` into the output folder.
    #[arg(long)]
    pub gif: bool,
    /// Drawn radius of a stream particle in units of half its spacing (spray drops: a quarter
    /// of it).
    #[arg(long, default_value_t = 2.0)]
    pub particle_scale: f64,
    /// Mass extinction coefficient of the cloud, m²/kg (default: normalised per frame).
    #[arg(long)]
    pub extinction: Option<f64>,
    /// With `--compare`: draw both panels with the same cloud extinction (by default each
    /// panel is normalised to its own densest cloud).
    #[arg(long)]
    pub shared_extinction: bool,
    /// A second run folder: write side-by-side pictures `compare_NNNNNN.png` of the two runs
    /// (for example the previous and the proposed method, like the paper's Fig. 4).
    #[arg(long)]
    pub compare: Option<PathBuf>,
}

/// Renders every frame of a finished run to `frame_NNNNNN.png` (and optionally a GIF preview
/// and side-by-side comparisons with a second run).
pub fn run(args: &RenderArgs) -> Result<(), String> {
    run_inner(args).map_err(|e| e.to_string())
}

fn run_inner(args: &RenderArgs) -> Result<(), RenderError> {
    if !(args.particle_scale.is_finite() && args.particle_scale > 0.0) {
        return Err(RenderError::Invalid {
            field: "--particle-scale",
            value: args.particle_scale.to_string(),
            allowed: "> 0".into(),
        });
    }
    if args.every == 0 {
        return Err(RenderError::Invalid {
            field: "--every",
            value: "0".into(),
            allowed: ">= 1".into(),
        });
    }
    let run = reader::Run::open(&args.run_dir)?;
    let mut camera = match &args.camera {
        Some(p) => read_camera_file(p)?,
        None => run.camera.clone(),
    };
    if let Some(w) = args.width {
        camera.width = w;
    }
    if let Some(h) = args.height {
        camera.height = h;
    }
    camera.frame()?;
    let settings = RenderSettings {
        cloud_colour: if args.white { CLOUD_WHITE } else { CLOUD_GREEN },
        extinction: args.extinction,
        supersample: args.supersample,
        ..RenderSettings::default()
    };
    let other = match &args.compare {
        Some(p) => Some(reader::Run::open(p)?),
        None => None,
    };
    let out = args.out.clone().unwrap_or_else(|| args.run_dir.join("png"));
    std::fs::create_dir_all(&out).map_err(|e| RenderError::Io {
        path: out.clone(),
        message: e.to_string(),
    })?;
    let mut previews = Vec::new();
    let indices: Vec<usize> = (0..run.frames.len()).step_by(args.every).collect();
    for (n, &i) in indices.iter().enumerate() {
        let frame = run.load_frame(i, args.particle_scale)?;
        let img = render(&camera, &run.environment, &frame, &settings)?.to_rgb8();
        let number = run.frames[i].number;
        let path = out.join(format!("frame_{number:06}.png"));
        save(&img, &path)?;
        if let Some(o) = &other
            && let Some(j) = o.frames.iter().position(|f| f.number == number)
        {
            let f2 = o.load_frame(j, args.particle_scale)?;
            // With --shared-extinction one extinction for both panels (the normalisation of
            // the denser frame), so cloud densities compare; else each panel is normalised
            // to its own densest cloud, so that both clouds' places show.
            let shared = RenderSettings {
                extinction: settings.extinction.or_else(|| {
                    if !args.shared_extinction {
                        return None;
                    }
                    [&frame.cloud, &f2.cloud]
                        .into_iter()
                        .flatten()
                        .filter(|g| g.max() > 0.0)
                        .max_by(|a, b| a.max().total_cmp(&b.max()))
                        .map(|g| raster::effective_extinction(g, &settings))
                }),
                ..settings.clone()
            };
            let img = render(&camera, &run.environment, &frame, &shared)?.to_rgb8();
            let img2 = render(&camera, &o.environment, &f2, &shared)?.to_rgb8();
            let a = format!("{}, t = {:.1} s", run.label, frame.time);
            let b = format!("{}, t = {:.1} s", o.label, f2.time);
            let both = compose::side_by_side(&[(&img, &a), (&img2, &b)])?;
            save(&both, &out.join(format!("compare_{number:06}.png")))?;
        }
        eprintln!("rendered {}/{} -> {}", n + 1, indices.len(), path.display());
        if args.gif {
            previews.push(img);
        }
    }
    if args.gif && !previews.is_empty() {
        compose::write_gif(&out.join("preview.gif"), &previews, 480, 100)?;
    }
    Ok(())
}

/// Writes an 8-bit image as PNG (best compression).
pub fn save(img: &image::RgbImage, path: &Path) -> Result<(), RenderError> {
    img.save(path).map_err(|e| RenderError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    crate::charts::plot::recompress(path).map_err(|message| RenderError::Io {
        path: path.to_path_buf(),
        message,
    })
}

/// Reads the `[camera]` table of a TOML file (a scene file or a file with only that table).
pub fn read_camera_file(path: &Path) -> Result<Camera, RenderError> {
    let text = std::fs::read_to_string(path).map_err(|e| RenderError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    camera_from_toml(&text).map_err(|message| RenderError::Format {
        path: path.to_path_buf(),
        message,
    })
}

/// Parses the `[camera]` table out of TOML text (other tables are ignored).
pub fn camera_from_toml(text: &str) -> Result<Camera, String> {
    let v: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
    let cam = v
        .get("camera")
        .ok_or_else(|| "no [camera] table".to_string())?;
    cam.clone()
        .try_into::<Camera>()
        .map_err(|e| format!("[camera]: {e}"))
}
