//! The bundled font (DejaVu Sans, Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`),
//! registered with plotters so that no system font is needed.

use std::sync::Once;

/// DejaVu Sans, embedded in the binary.
pub const DEJAVU_SANS: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The font family name charts and image labels use.
pub const FAMILY: &str = "sans-serif";

static REGISTER: Once = Once::new();

/// Registers the bundled font with plotters under [`FAMILY`] (all styles). Idempotent.
pub fn register() {
    REGISTER.call_once(|| {
        use plotters::style::FontStyle;
        for style in [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ] {
            // The embedded bytes are a valid TrueType font (checked by the tests).
            let _ = plotters::style::register_font(FAMILY, style, DEJAVU_SANS);
        }
    });
}

#[cfg(test)]
mod tests {
    #[test]
    fn bundled_font_parses() {
        assert!(
            plotters::style::register_font(
                "dejavu-check",
                plotters::style::FontStyle::Normal,
                super::DEJAVU_SANS
            )
            .is_ok()
        );
    }
}
