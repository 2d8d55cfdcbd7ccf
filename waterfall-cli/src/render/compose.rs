//! Composition of finished frames: captions (with the bundled font), side-by-side panels like
//! the paper's Fig. 4(a)/(b), and an animated GIF preview.

use std::path::Path;

use image::RgbImage;
use plotters::prelude::*;

use super::error::RenderError;

/// Writes an 8-bit image as PNG (`best`: the smallest file, slower; else the default level).
pub fn save(img: &image::RgbImage, path: &Path, best: bool) -> Result<(), RenderError> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let err = |e: String| RenderError::Io {
        path: path.to_path_buf(),
        message: e,
    };
    let file = std::fs::File::create(path).map_err(|e| err(e.to_string()))?;
    let level = if best {
        CompressionType::Best
    } else {
        CompressionType::Fast
    };
    PngEncoder::new_with_quality(std::io::BufWriter::new(file), level, FilterType::Adaptive)
        .write_image(
            img.as_raw(),
            img.width(),
            img.height(),
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| err(e.to_string()))
}

/// Height of the caption strip under each panel, pixels.
pub const CAPTION_HEIGHT: u32 = 34;

/// Draws `text` at `(x, y)` (pixels, top-left of the text) in `size` px onto `img`.
pub fn draw_text(img: &mut RgbImage, text: &str, x: i32, y: i32, size: f64, colour: [u8; 3]) {
    crate::charts::font::register();
    let (w, h) = img.dimensions();
    let buf: &mut [u8] = img.as_mut();
    let root = BitMapBackend::with_buffer(buf, (w, h)).into_drawing_area();
    let colour = RGBColor(colour[0], colour[1], colour[2]);
    let style = TextStyle::from((crate::charts::font::FAMILY, size).into_font()).color(&colour);
    // Text outside the image is clipped by the backend; a drawing error only loses a caption.
    let _ = root.draw_text(text, &style, (x, y));
    let _ = root.present();
}

/// Places the panels left to right, each with a caption strip below it.
///
/// Errors when the panels differ in height or there are none.
pub fn side_by_side(panels: &[(&RgbImage, &str)]) -> Result<RgbImage, RenderError> {
    let Some(first) = panels.first() else {
        return Err(RenderError::Invalid {
            field: "panels",
            value: "0 panels".into(),
            allowed: "at least one".into(),
        });
    };
    let h = first.0.height();
    if let Some((p, _)) = panels.iter().find(|(p, _)| p.height() != h) {
        return Err(RenderError::Invalid {
            field: "panels",
            value: format!("heights {} and {}", h, p.height()),
            allowed: "equal heights".into(),
        });
    }
    let gap = 6u32;
    let w: u32 =
        panels.iter().map(|(p, _)| p.width()).sum::<u32>() + gap * (panels.len() as u32 - 1);
    let mut out = RgbImage::from_pixel(w, h + CAPTION_HEIGHT, image::Rgb([255, 255, 255]));
    let mut x0 = 0u32;
    for (p, caption) in panels {
        image::imageops::replace(&mut out, *p, x0 as i64, 0);
        draw_text(
            &mut out,
            caption,
            x0 as i32 + 8,
            h as i32 + 8,
            16.0,
            [20, 20, 20],
        );
        x0 += p.width() + gap;
    }
    Ok(out)
}

/// Writes an animated GIF of `frames` (each downscaled to at most `max_width` pixels wide),
/// `delay_ms` per frame, looping forever.
///
/// The frames are quantised and compressed in parallel, each into a GIF of its own
/// ([`gif_part`]), and spliced ([`splice_gif`]); when the headers differ (frames of different
/// sizes) the file is written sequentially.
pub fn write_gif(
    path: &Path,
    frames: &[RgbImage],
    max_width: u32,
    delay_ms: u32,
) -> Result<(), RenderError> {
    use rayon::prelude::*;
    let io = |e: String| RenderError::Io {
        path: path.to_path_buf(),
        message: e,
    };
    let parts: Vec<Vec<u8>> = frames
        .par_iter()
        .enumerate()
        .map(|(k, f)| gif_part(f, max_width, delay_ms, k == 0))
        .collect::<Result<_, String>>()
        .map_err(io)?;
    let bytes = match splice_gif(&parts) {
        Some(b) => b,
        None => {
            let mut buf = Vec::new();
            encode_gif(&mut buf, frames, max_width, delay_ms, true).map_err(io)?;
            buf
        }
    };
    std::fs::write(path, bytes).map_err(|e| io(e.to_string()))
}

/// One frame of a film as a GIF of its own (downscaled to at most `max_width` pixels wide,
/// `delay_ms` long; `first`: with the loop-forever extension), for [`splice_gif`].
pub fn gif_part(
    frame: &RgbImage,
    max_width: u32,
    delay_ms: u32,
    first: bool,
) -> Result<Vec<u8>, String> {
    let mut buf = Vec::new();
    encode_gif(
        &mut buf,
        std::slice::from_ref(frame),
        max_width,
        delay_ms,
        first,
    )?;
    Ok(buf)
}

/// The animated GIF of the one-frame GIFs `parts` ([`gif_part`], the first with the loop):
/// the first whole but for its trailer (it holds the screen and the loop), then every
/// other's frame block (its header and trailer dropped). Every frame has its own palette, so
/// this is the file a sequential encoder writes, byte for byte. `None` when the parts'
/// headers differ (frames of different sizes) or one is not a GIF.
pub fn splice_gif(parts: &[Vec<u8>]) -> Option<Vec<u8>> {
    let header = |p: &[u8]| -> Option<usize> {
        // "GIF89a", the logical screen (7 bytes), then the global table when its flag is set.
        let flags = *p.get(10)?;
        let table = if flags & 0x80 != 0 {
            3 << ((flags & 7) + 1)
        } else {
            0
        };
        (p.starts_with(b"GIF89a") && p.len() > 13 + table && p.last() == Some(&0x3B))
            .then_some(13 + table)
    };
    let first = parts.first()?;
    let n = header(first)?;
    let mut out = Vec::with_capacity(parts.iter().map(Vec::len).sum());
    out.extend_from_slice(&first[..first.len() - 1]);
    for p in &parts[1..] {
        if header(p)? != n || p[..n] != first[..n] {
            return None;
        }
        out.extend_from_slice(&p[n..p.len() - 1]);
    }
    out.push(0x3B);
    Some(out)
}

/// Encodes `frames` as one GIF into `out` (looping forever when `repeat`).
fn encode_gif(
    out: &mut Vec<u8>,
    frames: &[RgbImage],
    max_width: u32,
    delay_ms: u32,
    repeat: bool,
) -> Result<(), String> {
    let mut enc = image::codecs::gif::GifEncoder::new_with_speed(out, 10);
    if repeat {
        enc.set_repeat(image::codecs::gif::Repeat::Infinite)
            .map_err(|e| e.to_string())?;
    }
    for f in frames {
        let f = if f.width() > max_width {
            let nh = (f.height() as u64 * max_width as u64 / f.width() as u64).max(1) as u32;
            image::imageops::resize(f, max_width, nh, image::imageops::FilterType::Triangle)
        } else {
            f.clone()
        };
        let rgba = image::DynamicImage::ImageRgb8(f).to_rgba8();
        let frame =
            image::Frame::from_parts(rgba, 0, 0, image::Delay::from_numer_denom_ms(delay_ms, 1));
        enc.encode_frame(frame).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The density scale of the cloud, drawn the same on every panel and frame of a run: what a
/// 10 m deep layer of density ρ looks like over dark rock, `1 − exp(−k ρ · 10 m)` of the cloud
/// colour, for ρ from 0 to the density of optical depth 3.
#[derive(Debug, Clone, PartialEq)]
pub struct Legend {
    /// Mass extinction coefficient, m²/kg.
    pub extinction: f64,
    /// Cloud colour, linear RGB.
    pub colour: [f32; 3],
    /// Lines of text drawn above the bar (masses, time).
    pub lines: Vec<String>,
}

/// Depth of the layer the legend's bar shows, m.
pub const LEGEND_DEPTH: f64 = 10.0;

impl Legend {
    /// Density at the bar's right end (optical depth 3 over [`LEGEND_DEPTH`]), kg/m³.
    pub fn max_density(&self) -> f64 {
        if self.extinction > 0.0 {
            3.0 / (self.extinction * LEGEND_DEPTH)
        } else {
            0.0
        }
    }

    /// Draws the legend into the upper-left corner of `img` (over the sky of the usual views).
    pub fn draw(&self, img: &mut RgbImage) {
        let (w, h) = img.dimensions();
        let bar_w = 150u32.min(w.saturating_sub(20));
        let bar_h = 8u32;
        let line_h = 14u32;
        let n_lines = self.lines.len() as u32 + 2;
        let box_h = n_lines * line_h + bar_h + 14;
        // About 6.2 px per character of the 12 px font.
        let chars = self
            .lines
            .iter()
            .map(|l| l.chars().count())
            .max()
            .unwrap_or(0);
        let box_w = ((chars as f64 * 6.2) as u32 + 8).max(bar_w + 50);
        if h < box_h + 8 || bar_w < 20 {
            return;
        }
        let x0 = 8u32;
        let y0 = 6u32;
        // A dark translucent panel behind the text.
        for y in y0 - 2..(y0 + box_h).min(h) {
            for x in x0 - 4..(x0 + box_w).min(w) {
                let p = img.get_pixel_mut(x, y);
                p.0 = p.0.map(|c| (c as u32 * 2 / 5) as u8);
            }
        }
        let white = [235, 235, 235];
        let mut y = y0 as i32 + 2;
        for line in &self.lines {
            draw_text(img, line, x0 as i32, y, 12.0, white);
            y += line_h as i32;
        }
        draw_text(
            img,
            &format!(
                "cloud over {LEGEND_DEPTH:.0} m, k = {:.0} m2/kg",
                self.extinction
            ),
            x0 as i32,
            y,
            12.0,
            white,
        );
        y += line_h as i32 + 2;
        let rock = [0.05f32, 0.045, 0.04];
        let rho_max = self.max_density();
        for bx in 0..bar_w {
            let rho = rho_max * (bx as f64 + 0.5) / bar_w as f64;
            let a = (1.0 - (-self.extinction * rho * LEGEND_DEPTH).exp()) as f32;
            let c = [0, 1, 2].map(|i| {
                let v = rock[i] + (self.colour[i] * 0.8 - rock[i]) * a;
                (v.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0 + 0.5) as u8
            });
            for by in 0..bar_h {
                img.put_pixel(x0 + bx, y as u32 + by, image::Rgb(c));
            }
        }
        y += bar_h as i32 + 2;
        draw_text(img, "0", x0 as i32, y, 11.0, white);
        draw_text(
            img,
            &format!("{rho_max:.1e} kg/m3"),
            (x0 + bar_w) as i32 - 40,
            y,
            11.0,
            white,
        );
    }
}
