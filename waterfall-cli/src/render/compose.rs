//! Composition of finished frames: captions (with the bundled font), side-by-side panels like
//! the paper's Fig. 4(a)/(b), and an animated GIF preview.

use std::path::Path;

use image::RgbImage;
use plotters::prelude::*;

use super::RenderError;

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
pub fn write_gif(
    path: &Path,
    frames: &[RgbImage],
    max_width: u32,
    delay_ms: u32,
) -> Result<(), RenderError> {
    let io = |e: String| RenderError::Io {
        path: path.to_path_buf(),
        message: e,
    };
    let file = std::fs::File::create(path).map_err(|e| io(e.to_string()))?;
    let mut enc = image::codecs::gif::GifEncoder::new_with_speed(std::io::BufWriter::new(file), 10);
    enc.set_repeat(image::codecs::gif::Repeat::Infinite)
        .map_err(|e| io(e.to_string()))?;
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
        enc.encode_frame(frame).map_err(|e| io(e.to_string()))?;
    }
    Ok(())
}
