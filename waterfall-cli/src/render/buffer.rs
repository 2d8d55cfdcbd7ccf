//! The rendered image: linear RGB with per-pixel water and cloud opacity, the depth of the
//! opaque background, what the background is, and the work counts of the frame.

use super::error::RenderError;

/// A rendered image in linear RGB with its per-pixel opacities and depth.
#[derive(Debug, Clone)]
pub struct Image {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// Linear RGB per pixel, row-major from the top-left.
    pub rgb: Vec<[f32; 3]>,
    /// Cloud opacity `1 − T` per pixel, in [0, 1] (0: no cloud along the ray).
    pub cloud_alpha: Vec<f32>,
    /// Opacity of the water (streaks of stream particles and spray parcels) per pixel, in
    /// [0, 1] (0: no water).
    pub water_alpha: Vec<f32>,
    /// Depth of the nearest opaque surface per pixel along the viewing direction, m
    /// (`f64::INFINITY` for sky).
    pub depth: Vec<f64>,
    /// Which opaque thing each pixel shows behind the water and the cloud.
    pub hit: Vec<Hit>,
    /// Work done for the frame.
    pub stats: RenderStats,
}

/// Work counts of one frame (for the per-particle and per-sample costs of the bench).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RenderStats {
    /// Parcels drawn (in front of the near plane).
    pub streaks: u64,
    /// Pixel fragments the streaks wrote.
    pub fragments: u64,
    /// Ray-march samples along the view rays.
    pub march_samples: u64,
    /// Samples of the light march (transmittance towards the sun, per cell).
    pub light_samples: u64,
}

/// The opaque thing a pixel shows (before the water and the cloud are composited over it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hit {
    /// Sky.
    Sky,
    /// The ground plane.
    Ground,
    /// An environment box (index into [`super::Environment::boxes`]).
    Box(usize),
}

impl Image {
    /// Pixel index of `(column, row)`.
    pub fn index(&self, x: usize, y: usize) -> usize {
        y * self.width + x
    }

    /// The image as 8-bit sRGB (gamma-encoded, clamped).
    pub fn to_rgb8(&self) -> image::RgbImage {
        use rayon::prelude::*;
        let mut raw = vec![0u8; 3 * self.width * self.height];
        raw.par_chunks_mut(3 * self.width.max(1))
            .zip(self.rgb.par_chunks(self.width.max(1)))
            .for_each(|(out, row)| {
                for (px, c) in out.chunks_exact_mut(3).zip(row) {
                    px.copy_from_slice(&c.map(encode));
                }
            });
        image::RgbImage::from_raw(self.width as u32, self.height as u32, raw)
            .expect("buffer of width × height × 3")
    }

    /// Writes the image as a PNG.
    pub fn save_png(&self, path: &std::path::Path) -> Result<(), RenderError> {
        self.to_rgb8().save(path).map_err(|e| RenderError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    }

    /// Averages `s × s` blocks (supersampling resolve). `hit` takes the block's centre sample
    /// and `depth` the block's minimum (both left empty when they are empty here).
    pub(crate) fn downsample(self, s: usize) -> Image {
        if s == 1 {
            return self;
        }
        use rayon::prelude::*;
        let (w, h) = (self.width / s, self.height / s);
        let mut rgb = vec![[0.0f32; 3]; w * h];
        let mut alpha = vec![0.0f32; w * h];
        let mut water = vec![0.0f32; w * h];
        let inv = 1.0 / (s * s) as f32;
        let src = &self;
        rgb.par_chunks_mut(w)
            .zip(alpha.par_chunks_mut(w))
            .zip(water.par_chunks_mut(w))
            .enumerate()
            .for_each(|(y, ((rgb, alpha), water))| {
                for x in 0..w {
                    for dy in 0..s {
                        for dx in 0..s {
                            let i = (y * s + dy) * src.width + x * s + dx;
                            for c in 0..3 {
                                rgb[x][c] += src.rgb[i][c] * inv;
                            }
                            alpha[x] += src.cloud_alpha[i] * inv;
                            water[x] += src.water_alpha[i] * inv;
                        }
                    }
                }
            });
        let (mut depth, mut hit) = (Vec::new(), Vec::new());
        if !self.depth.is_empty() {
            depth = vec![f64::INFINITY; w * h];
            hit = vec![Hit::Sky; w * h];
            for y in 0..h {
                for x in 0..w {
                    let o = y * w + x;
                    for dy in 0..s {
                        for dx in 0..s {
                            let i = (y * s + dy) * self.width + x * s + dx;
                            depth[o] = depth[o].min(self.depth[i]);
                        }
                    }
                    hit[o] = self.hit[(y * s + s / 2) * self.width + x * s + s / 2];
                }
            }
        }
        Image {
            width: w,
            height: h,
            rgb,
            cloud_alpha: alpha,
            water_alpha: water,
            depth,
            hit,
            stats: self.stats,
        }
    }
}

/// Linear → sRGB-ish gamma 2.2, 8 bits: `⌊255 v^{1/2.2} + ½⌋`, found as the number of the
/// level thresholds `((k − ½)/255)^{2.2}` at or below `v` (no `powf` per channel): a table
/// over `v` in steps of 1/4096 gives the count at the step below `v`, and the few thresholds
/// between it and `v` are stepped over (the same count as a search of all 255).
fn encode(v: f32) -> u8 {
    struct Levels {
        thresholds: [f32; 255],
        below: [u8; 4097],
    }
    static LEVELS: std::sync::OnceLock<Levels> = std::sync::OnceLock::new();
    let l = LEVELS.get_or_init(|| {
        let thresholds: [f32; 255] =
            std::array::from_fn(|k| ((k as f64 + 0.5) / 255.0).powf(2.2) as f32);
        let below = std::array::from_fn(|j| {
            let v = j as f32 / 4096.0;
            thresholds.partition_point(|&x| x <= v) as u8
        });
        Levels { thresholds, below }
    });
    let v = v.clamp(0.0, 1.0);
    // NaN: index 0, and no threshold is at or below it (0, as the search of all gives).
    let mut k = l.below[((v * 4096.0) as usize).min(4096)] as usize;
    while k < 255 && l.thresholds[k] <= v {
        k += 1;
    }
    k as u8
}

#[cfg(test)]
mod tests {
    use super::encode;

    #[test]
    fn encode_is_the_search_of_all_thresholds() {
        let t: Vec<f32> = (0..255)
            .map(|k| ((k as f64 + 0.5) / 255.0).powf(2.2) as f32)
            .collect();
        let search = |v: f32| t.partition_point(|&x| x <= v.clamp(0.0, 1.0)) as u8;
        let mut vs: Vec<f32> = (0..=200_000).map(|i| i as f32 / 200_000.0).collect();
        for &x in &t {
            vs.extend([
                x,
                f32::from_bits(x.to_bits() - 1),
                f32::from_bits(x.to_bits() + 1),
            ]);
        }
        vs.extend([-1.0, 2.0, f32::NAN, f32::INFINITY, 1e-30]);
        for v in vs {
            assert_eq!(encode(v), search(v), "v = {v:e}");
        }
    }
}
