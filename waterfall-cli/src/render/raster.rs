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
use super::streaks::WaterLayer;
use super::vec3::normalize;
use super::volume::{self, CloudLight, Record, RowBuffers};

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
    /// The colour of the output image where there is neither water nor cloud.
    small_rgb: Vec<[f32; 3]>,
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
            small_rgb: small.rgb,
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
    // The supersampled background; its colour, depth and hit are the same every frame.
    let full = &backdrop.img;
    let (w, h) = (cam.width, cam.height);
    let mut stats = full.stats;
    let streaks = streaks::project_all(&cam, env, &frame.particles, settings);
    stats.streaks = streaks.len() as u64;
    let light = frame
        .cloud
        .as_ref()
        .map(|g| CloudLight::new(g, settings.extinction, env.sun, settings))
        .filter(|l| !l.is_empty());
    if let Some(l) = &light {
        stats.light_samples = l.light_samples;
    }
    // The march's blocks are `edge` samples on a side (a multiple of `s`); a band holds whole
    // blocks and whole output rows.
    let edge = light.as_ref().map_or(s, |l| l.block_edge(&cam, s));
    let band = edge * BAND.div_ceil(edge);
    let bins = streaks::bin(&streaks, h, band);
    let (ow, oh) = (w / s, h / s);
    let out_band = ow * (band / s);
    let mut rgb = vec![[0.0f32; 3]; ow * oh];
    let mut cloud_alpha = vec![0.0f32; ow * oh];
    let mut water_alpha = vec![0.0f32; ow * oh];
    let inv = 1.0 / (s * s) as f32;
    let (fragments, march) = rgb
        .par_chunks_mut(out_band)
        .zip(cloud_alpha.par_chunks_mut(out_band))
        .zip(water_alpha.par_chunks_mut(out_band))
        .enumerate()
        .map(|(k, ((o_rgb, o_cloud), o_water))| {
            let y0 = k * band;
            let px = o_rgb.len() * s * s;
            if bins[k].is_empty() && light.is_none() {
                // Nothing but the background: its resolve, computed once.
                let o0 = ow * (y0 / s);
                o_rgb.copy_from_slice(&backdrop.small_rgb[o0..o0 + o_rgb.len()]);
                return (0, 0);
            }
            let span = y0 * w..y0 * w + px;
            let (bg, depth) = (&full.rgb[span.clone()], &full.depth[span]);
            let mut sc = SCRATCH.with(|c| c.take());
            let Scratch {
                water,
                trans,
                rgb,
                cloud_alpha,
                record,
            } = &mut sc;
            water.reset(px);
            let frags = streaks::splat(&streaks, &bins[k], w, y0, &full.depth, water, trans);
            rgb.clear();
            cloud_alpha.clear();
            let mut n = 0;
            match &light {
                Some(light) => {
                    rgb.resize(px, [0.0; 3]);
                    cloud_alpha.resize(px, 0.0);
                    let m = w * edge;
                    for (j, lo) in (0..px).step_by(m).enumerate() {
                        let sl = lo..(lo + m).min(px);
                        let r = RowBuffers {
                            rgb: &mut rgb[sl.clone()],
                            cloud_alpha: &mut cloud_alpha[sl.clone()],
                            bg: &bg[sl.clone()],
                            depth: &depth[sl.clone()],
                            water_alpha: &water.alpha[sl.clone()],
                            water_colour: &water.colour[sl.clone()],
                            water_weight: &water.weight[sl.clone()],
                            water_depth: &water.depth[sl],
                        };
                        n += volume::band(&cam, light, settings, edge, y0 / edge + j, r, record);
                    }
                }
                None => {
                    cloud_alpha.resize(px, 0.0);
                    rgb.extend(
                        bg.iter()
                            .zip(&water.alpha)
                            .zip(&water.colour)
                            .map(|((b, &a), wc)| [0, 1, 2].map(|c| a * wc[c] + (1.0 - a) * b[c])),
                    );
                }
            }
            // The supersampling resolve: the mean of each `s × s` block.
            for (y, ((o_rgb, o_cloud), o_water)) in o_rgb
                .chunks_mut(ow)
                .zip(o_cloud.chunks_mut(ow))
                .zip(o_water.chunks_mut(ow))
                .enumerate()
            {
                for x in 0..ow {
                    for dy in 0..s {
                        for dx in 0..s {
                            let i = (y * s + dy) * w + x * s + dx;
                            for c in 0..3 {
                                o_rgb[x][c] += rgb[i][c] * inv;
                            }
                            o_cloud[x] += cloud_alpha[i] * inv;
                            o_water[x] += water.alpha[i] * inv;
                        }
                    }
                }
            }
            SCRATCH.with(|c| c.replace(sc));
            (frags, n)
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    stats.fragments = fragments;
    if light.is_some() {
        stats.march_samples = march;
    }
    Ok(Image {
        width: ow,
        height: oh,
        rgb,
        cloud_alpha,
        water_alpha,
        depth: backdrop.small_depth.clone(),
        hit: backdrop.small_hit.clone(),
        stats,
    })
}

/// Rows of the supersampled image per band of the parallel frame (rounded up to whole march
/// blocks).
const BAND: usize = 16;

/// One worker thread's buffers for a band, kept from band to band and frame to frame (no
/// allocation, no page faults per frame).
#[derive(Default)]
struct Scratch {
    water: WaterLayer,
    trans: Vec<f64>,
    rgb: Vec<[f32; 3]>,
    cloud_alpha: Vec<f32>,
    record: Record,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::default();
}
