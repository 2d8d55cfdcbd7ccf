//! `waterfall render RUN`: every frame of a finished run to PNG (in parallel), side-by-side
//! comparisons with a second run on one density scale, the film, and a per-frame table.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use super::camera::{Camera, read_camera_file};
use super::compose::{self, Legend, save};
use super::coverage::Column;
use super::error::RenderError;
use super::film;
use super::raster::{Backdrop, render_on};
use super::reader::Run;
use super::settings::{CLOUD_GREEN, CLOUD_WHITE, MIST_EXTINCTION, RenderSettings};

/// Width of the GIF film, pixels.
const GIF_WIDTH: u32 = 480;

/// Which camera a render uses when no `--camera` file is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum View {
    /// The scene's `[camera]` table, else the side view.
    Scene,
    /// From the side and front, the whole fall (the default camera).
    Side,
    /// From the basin shore looking up at the fall, like the paper's Fig. 5 photograph.
    Basin,
}

/// Arguments of `waterfall render`.
#[derive(Debug, Clone, clap::Args)]
pub struct RenderArgs {
    /// Output folder of a finished run (for example `out/<scene>`).
    pub run_dir: PathBuf,
    /// Folder the PNG frames are written into (default `<run_dir>/png`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// A TOML file with a `[camera]` table (a scene file or a camera file) that replaces the
    /// scene's camera and `--view`.
    #[arg(long)]
    pub camera: Option<PathBuf>,
    /// The camera when no `--camera` file is given.
    #[arg(long, value_enum, default_value_t = View::Scene)]
    pub view: View,
    /// Override the image width, pixels.
    #[arg(long)]
    pub width: Option<u32>,
    /// Override the image height, pixels.
    #[arg(long)]
    pub height: Option<u32>,
    /// Override the camera's exposure time, s (0: no motion blur).
    #[arg(long)]
    pub shutter: Option<f64>,
    /// Draw the cloud in the paper's display green (Fig. 4) instead of white.
    #[arg(long)]
    pub green: bool,
    /// Render only every N-th frame.
    #[arg(long, default_value_t = 1)]
    pub every: usize,
    /// Render only the frame nearest this simulated time, s.
    #[arg(long)]
    pub at: Option<f64>,
    /// Supersampling factor per axis (1–4).
    #[arg(long, default_value_t = 2)]
    pub supersample: u32,
    /// Also write the film of the run: `film.gif`, and `film.mp4`/`film.webm` when ffmpeg is
    /// installed.
    #[arg(long)]
    pub movie: bool,
    /// Frames per second of the film (default: real time, 1 / frame interval).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Drawn half-width of a stream parcel in units of half its spacing.
    #[arg(long, default_value_t = 2.0)]
    pub particle_scale: f64,
    /// Mass extinction coefficient of the cloud, m²/kg (default 150: mist of 20 µm drops);
    /// one value for every frame and panel.
    #[arg(long, default_value_t = MIST_EXTINCTION)]
    pub extinction: f64,
    /// A second run folder: write side-by-side pictures `compare_NNNNNN.png` of the two runs
    /// on one scale (the previous and the proposed method, like the paper's Fig. 4).
    #[arg(long)]
    pub compare: Option<PathBuf>,
    /// Write PNGs with the best (slowest) compression.
    #[arg(long)]
    pub small: bool,
    /// Ray-march step of the cloud as a fraction of its cell size, in (0, 2].
    #[arg(long, default_value_t = RenderSettings::default().step_fraction)]
    pub step_fraction: f64,
}

impl RenderArgs {
    /// The arguments `waterfall render RUN` has with no options.
    pub fn new(run_dir: PathBuf) -> RenderArgs {
        RenderArgs {
            run_dir,
            out: None,
            camera: None,
            view: View::Scene,
            width: None,
            height: None,
            shutter: None,
            green: false,
            every: 1,
            at: None,
            supersample: 2,
            movie: false,
            fps: None,
            particle_scale: 2.0,
            extinction: MIST_EXTINCTION,
            compare: None,
            small: false,
            step_fraction: RenderSettings::default().step_fraction,
        }
    }
}

/// What one rendered frame showed.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameReport {
    /// Frame number.
    pub number: usize,
    /// Simulated time, s.
    pub time: f64,
    /// The curtain measure: share of the rows from the lip to the basin line whose pixel in
    /// the lip's column holds water of opacity ≥ 0.5 (`None` when the lip is out of view).
    pub coverage: Option<f64>,
    /// Cloud mass, kg.
    pub cloud_mass: f64,
    /// Parcels drawn.
    pub streaks: u64,
    /// Ray-march samples.
    pub march_samples: u64,
    /// Wall time of the frame (render and PNG), s.
    pub seconds: f64,
}

/// What a `waterfall render` wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderSummary {
    /// The output folder.
    pub out: PathBuf,
    /// One report per rendered frame, in order.
    pub frames: Vec<FrameReport>,
    /// The films written.
    pub films: Vec<PathBuf>,
    /// Wall time of the whole render, s.
    pub seconds: f64,
}

/// Renders a finished run (see [`RenderArgs`]); the error type is any that a
/// [`RenderError`] converts into (`RenderError` itself, the CLI's error, or `String`).
pub fn run<E: From<RenderError>>(args: &RenderArgs) -> Result<(), E> {
    let s = run_typed(args)?;
    eprintln!(
        "rendered {} frames into {} in {:.1} s{}",
        s.frames.len(),
        s.out.display(),
        s.seconds,
        s.films
            .iter()
            .map(|f| format!(", {}", f.display()))
            .collect::<String>()
    );
    Ok(())
}

fn invalid(field: &'static str, value: String, allowed: &str) -> RenderError {
    RenderError::Invalid {
        field,
        value,
        allowed: allowed.into(),
    }
}

/// The camera of a render: `--camera FILE`, else `--view`, with the size and shutter
/// overrides.
pub fn choose_camera(args: &RenderArgs, run: &Run) -> Result<Camera, RenderError> {
    let mut camera = match (&args.camera, args.view) {
        (Some(p), _) => read_camera_file(p)?,
        (None, View::Scene) => run.camera.clone(),
        (None, View::Side) => run.geometry.default_camera(),
        (None, View::Basin) => run.geometry.basin_camera(),
    };
    if let Some(w) = args.width {
        camera.width = w;
    }
    if let Some(h) = args.height {
        camera.height = h;
    }
    if let Some(s) = args.shutter {
        camera.shutter = s;
    }
    camera.frame()?;
    Ok(camera)
}

/// A frame's report and, with `--movie`, its one-frame GIF ([`compose::gif_part`]).
type FrameAndGif = (FrameReport, Option<Vec<u8>>);

/// Renders every selected frame (in parallel), writes the PNGs, the comparisons, the films
/// and `render.csv`; returns what it did.
pub fn run_typed(args: &RenderArgs) -> Result<RenderSummary, RenderError> {
    let start = Instant::now();
    if !(args.particle_scale.is_finite() && args.particle_scale > 0.0) {
        return Err(invalid(
            "--particle-scale",
            args.particle_scale.to_string(),
            "> 0",
        ));
    }
    if args.every == 0 {
        return Err(invalid("--every", "0".into(), ">= 1"));
    }
    if let Some(f) = args.fps
        && !(f.is_finite() && f > 0.0 && f <= 120.0)
    {
        return Err(invalid("--fps", f.to_string(), "(0, 120] frames/s"));
    }
    let run = Run::open(&args.run_dir)?;
    let camera = choose_camera(args, &run)?;
    let settings = RenderSettings {
        cloud_colour: if args.green { CLOUD_GREEN } else { CLOUD_WHITE },
        extinction: args.extinction,
        supersample: args.supersample,
        step_fraction: args.step_fraction,
        ..RenderSettings::default()
    };
    settings.validate()?;
    let other = match &args.compare {
        Some(p) => Some(Run::open(p)?),
        None => None,
    };
    let out = args.out.clone().unwrap_or_else(|| args.run_dir.join("png"));
    std::fs::create_dir_all(&out).map_err(|e| RenderError::Io {
        path: out.clone(),
        message: e.to_string(),
    })?;
    let mut indices: Vec<usize> = (0..run.frames.len()).step_by(args.every).collect();
    if let Some(t) = args.at {
        let dt = run.geometry.frame_interval.max(1e-12);
        let best = (0..run.frames.len())
            .min_by(|&a, &b| {
                let ta = (run.frames[a].number as f64 * dt - t).abs();
                let tb = (run.frames[b].number as f64 * dt - t).abs();
                ta.total_cmp(&tb)
            })
            .unwrap_or(0);
        indices = vec![best];
    }
    let look = run.geometry.water_look(args.particle_scale);
    let g = run.geometry;
    let lip = [0.0, 0.0, g.surface_height + g.fall_height];
    let landing = g.lip_speed * (2.0 * g.fall_height / 9.81).sqrt();
    let basin = [0.0, landing, g.surface_height];
    let legend = |lines: Vec<String>| Legend {
        extinction: settings.extinction,
        colour: settings.cloud_colour,
        lines,
    };
    let backdrop = Backdrop::new(&camera, &run.environment, &settings)?;
    let backdrop2 = match &other {
        Some(o) if o.environment != run.environment => {
            Some(Backdrop::new(&camera, &o.environment, &settings)?)
        }
        _ => None,
    };
    let real_fps = if g.frame_interval > 0.0 {
        1.0 / (g.frame_interval * args.every as f64)
    } else {
        10.0
    };
    let fps = args.fps.unwrap_or(real_fps);
    let gif = out.join("film.gif");
    let delay = (1000.0 / fps).round().max(20.0) as u32;
    // Each frame's picture for the GIF, shrunk and encoded where it was rendered (in
    // parallel), as a one-frame GIF spliced into the film at the end.
    let first = indices.first().copied();
    let reports: Vec<Result<FrameAndGif, RenderError>> = indices
        .par_iter()
        .map(|&i| {
            let t0 = Instant::now();
            let frame = run.load_frame(i, &look)?;
            let image = render_on(&backdrop, &frame, &settings)?;
            let cam = camera.frame()?;
            let coverage = Column::through(&cam, lip, basin).map(|c| c.coverage(&image, 1, 0.5));
            let mass = frame.cloud.as_ref().map_or(0.0, |c| c.mass());
            let number = run.frames[i].number;
            let mut rgb = image.to_rgb8();
            let plain = other.as_ref().map(|_| rgb.clone());
            legend(vec![format!(
                "{}, t = {:.1} s, cloud {}",
                run.label,
                frame.time,
                kg(mass)
            )])
            .draw(&mut rgb);
            save(
                &rgb,
                &out.join(format!("frame_{number:06}.png")),
                args.small,
            )?;
            if let Some(o) = &other
                && let Some(j) = o.frames.iter().position(|f| f.number == number)
            {
                let f2 = run_frame(o, j, args.particle_scale)?;
                let img2 =
                    render_on(backdrop2.as_ref().unwrap_or(&backdrop), &f2, &settings)?.to_rgb8();
                let m2 = f2.cloud.as_ref().map_or(0.0, |c| c.mass());
                let plain = plain.as_ref().unwrap_or(&rgb);
                let a = format!("{}: cloud {}", o.label, kg(m2));
                let b = format!("{}: cloud {}", run.label, kg(mass));
                let mut both = compose::side_by_side(&[(&img2, &a), (plain, &b)])?;
                let ratio = if mass > 0.0 {
                    format!(", ratio {:.0}", m2 / mass)
                } else {
                    String::new()
                };
                let text = format!("t = {:.1} s, one scale for both panels{ratio}", frame.time);
                legend(vec![text]).draw(&mut both);
                save(
                    &both,
                    &out.join(format!("compare_{number:06}.png")),
                    args.small,
                )?;
            }
            let thumb = if args.movie {
                Some(
                    compose::gif_part(
                        &film::shrink(&rgb, GIF_WIDTH),
                        GIF_WIDTH,
                        delay,
                        Some(i) == first,
                    )
                    .map_err(|e| RenderError::Io {
                        path: gif.clone(),
                        message: e,
                    })?,
                )
            } else {
                None
            };
            Ok((
                FrameReport {
                    number,
                    time: frame.time,
                    coverage,
                    cloud_mass: mass,
                    streaks: image.stats.streaks,
                    march_samples: image.stats.march_samples,
                    seconds: t0.elapsed().as_secs_f64(),
                },
                thumb,
            ))
        })
        .collect();
    let (frames, thumbs): (Vec<FrameReport>, Vec<Option<Vec<u8>>>) = reports
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .unzip();
    write_table(&out.join("render.csv"), &frames)?;
    let mut films = Vec::new();
    if args.movie && !frames.is_empty() {
        let files: Vec<PathBuf> = frames
            .iter()
            .map(|f| out.join(format!("frame_{:06}.png", f.number)))
            .collect();
        let parts: Vec<Vec<u8>> = thumbs.into_iter().flatten().collect();
        let io = |message: String| RenderError::Io {
            path: gif.clone(),
            message,
        };
        let bytes =
            compose::splice_gif(&parts).ok_or_else(|| io("frames of different sizes".into()))?;
        std::fs::write(&gif, bytes).map_err(|e| io(e.to_string()))?;
        films.push(gif);
        if let Some(enc) = film::detect_encoder() {
            films.push(film::write_video(&out.join("film"), &files, fps, &enc)?);
        }
    }
    Ok(RenderSummary {
        out,
        frames,
        films,
        seconds: start.elapsed().as_secs_f64(),
    })
}

fn run_frame(run: &Run, i: usize, particle_scale: f64) -> Result<super::scene::Frame, RenderError> {
    run.load_frame(i, &run.geometry.water_look(particle_scale))
}

/// A mass in kg with a sensible number of digits.
fn kg(m: f64) -> String {
    if m == 0.0 {
        "0 kg".into()
    } else if m >= 10.0 {
        format!("{m:.0} kg")
    } else {
        format!("{m:.3} kg")
    }
}

fn write_table(path: &Path, frames: &[FrameReport]) -> Result<(), RenderError> {
    let mut s = String::from("frame,time_s,coverage,cloud_mass_kg,streaks,march_samples,seconds\n");
    for f in frames {
        s.push_str(&format!(
            "{},{:.3},{},{:.6e},{},{},{:.4}\n",
            f.number,
            f.time,
            f.coverage.map_or(String::new(), |c| format!("{c:.4}")),
            f.cloud_mass,
            f.streaks,
            f.march_samples,
            f.seconds
        ));
    }
    std::fs::write(path, s).map_err(|e| RenderError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}
