//! One frame, in three passes composited per pixel:
//! 1. the opaque background ([`super::background`]): ground, boxes or sky, and its depth;
//! 2. the water layer ([`super::streaks`]): every parcel a motion-blurred streak, opacity α_w,
//!    colour c_w and mean depth z_w per pixel, depth-tested against the background;
//! 3. the mist ([`super::volume`]): the cloud marched from the eye to z_w (radiance I_f,
//!    transmittance T_f) and from z_w to the background (I_b, T_b):
//!
//! `C = I_f + T_f (α_w c_w + (1 − α_w)(I_b + T_b C_bg))`,
//!
//! exact when the water at a pixel lies at one depth, an approximation (cloud between two
//! overlapping streaks is counted behind both) otherwise.

use rayon::prelude::*;

use super::background::background;
use super::buffer::Image;
use super::camera::{Camera, CameraFrame};
use super::error::RenderError;
use super::scene::{Environment, Frame};
use super::settings::RenderSettings;
use super::streaks;
use super::vec3::normalize;
use super::volume::{self, CloudLight, RowBuffers};

pub use super::volume::march_transmittance;

/// The opaque background of a camera and environment, rendered once and reused for every
/// frame of a run (it does not change between frames).
#[derive(Debug, Clone)]
pub struct Backdrop {
    cam: CameraFrame,
    env: Environment,
    img: Image,
    /// The depth and hit of the output (downsampled) image, the same every frame.
    small_depth: Vec<f64>,
    small_hit: Vec<super::buffer::Hit>,
    supersample: u32,
    haze_distance: f64,
}

impl Backdrop {
    /// Ray-casts the background of `camera` in `env` at the settings' supersampling.
    pub fn new(
        camera: &Camera,
        env: &Environment,
        settings: &RenderSettings,
    ) -> Result<Backdrop, RenderError> {
        settings.validate()?;
        let mut big = camera.clone();
        big.width *= settings.supersample;
        big.height *= settings.supersample;
        let cam = big.frame()?;
        let env = Environment {
            up: normalize(env.up),
            sun: normalize(env.sun),
            ..env.clone()
        };
        let img = background(&cam, &env, settings);
        let small = img.clone().downsample(settings.supersample as usize);
        Ok(Backdrop {
            cam,
            env,
            img,
            small_depth: small.depth,
            small_hit: small.hit,
            supersample: settings.supersample,
            haze_distance: settings.haze_distance,
        })
    }
}

/// Renders one frame.
///
/// Errors: an invalid camera, particle set, cloud grid or settings (see each `validate`).
pub fn render(
    camera: &Camera,
    env: &Environment,
    frame: &Frame,
    settings: &RenderSettings,
) -> Result<Image, RenderError> {
    render_on(&Backdrop::new(camera, env, settings)?, frame, settings)
}

/// Renders one frame over a background computed once ([`Backdrop::new`]); the settings'
/// supersampling and haze must be the backdrop's.
pub fn render_on(
    backdrop: &Backdrop,
    frame: &Frame,
    settings: &RenderSettings,
) -> Result<Image, RenderError> {
    settings.validate()?;
    if settings.supersample != backdrop.supersample
        || settings.haze_distance != backdrop.haze_distance
    {
        return Err(RenderError::Invalid {
            field: "render.supersample",
            value: settings.supersample.to_string(),
            allowed: format!("the backdrop's {}", backdrop.supersample),
        });
    }
    frame.particles.validate()?;
    if let Some(c) = &frame.cloud {
        c.validate()?;
    }
    let s = settings.supersample as usize;
    let cam = backdrop.cam;
    let env = &backdrop.env;
    // Only the colour changes from frame to frame: the depth and hit are the backdrop's.
    let full = &backdrop.img;
    let mut img = Image {
        rgb: full.rgb.clone(),
        cloud_alpha: vec![0.0; full.rgb.len()],
        water_alpha: Vec::new(),
        depth: Vec::new(),
        hit: Vec::new(),
        ..*full
    };
    let mut stats = full.stats;
    let mut water = streaks::draw(
        &cam,
        env,
        &frame.particles,
        &full.depth,
        settings,
        &mut stats,
    );
    // Resolve the layer's weighted sums.
    water
        .colour
        .par_iter_mut()
        .zip(water.depth.par_iter_mut())
        .zip(water.weight.par_iter())
        .for_each(|((c, d), &wt)| {
            if wt > 0.0 {
                *c = c.map(|v| v / wt);
                *d /= wt as f64;
            }
        });
    let light = frame
        .cloud
        .as_ref()
        .map(|g| CloudLight::new(g, settings.extinction, env.sun, settings));
    match light.filter(|l| !l.is_empty()) {
        Some(light) => {
            stats.light_samples = light.light_samples;
            let bg = &backdrop.img.rgb;
            let w = cam.width;
            let edge = light.block_edge(&cam, s);
            let band = w * edge;
            let rows = img
                .rgb
                .par_chunks_mut(band)
                .zip(img.cloud_alpha.par_chunks_mut(band))
                .zip(bg.par_chunks(band))
                .zip(full.depth.par_chunks(band))
                .zip(water.alpha.par_chunks(band))
                .zip(water.colour.par_chunks(band))
                .zip(water.weight.par_chunks(band))
                .zip(water.depth.par_chunks(band))
                .enumerate()
                .map(|(y, (((((((rgb, ca), bg), depth), wa), wc), ww), wd))| {
                    (
                        y,
                        RowBuffers {
                            rgb,
                            cloud_alpha: ca,
                            bg,
                            depth,
                            water_alpha: wa,
                            water_colour: wc,
                            water_weight: ww,
                            water_depth: wd,
                        },
                    )
                });
            stats.march_samples = volume::rows(&cam, &light, settings, edge, rows);
        }
        None => {
            img.rgb
                .par_iter_mut()
                .zip(water.alpha.par_iter())
                .zip(water.colour.par_iter())
                .for_each(|((px, &a), wc)| {
                    for c in 0..3 {
                        px[c] = a * wc[c] + (1.0 - a) * px[c];
                    }
                });
        }
    }
    img.water_alpha = water.alpha;
    img.stats = stats;
    let mut out = img.downsample(s);
    out.depth = backdrop.small_depth.clone();
    out.hit = backdrop.small_hit.clone();
    Ok(out)
}
