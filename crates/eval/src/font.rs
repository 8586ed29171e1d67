//! The one font loader of the project's figures: the bundled DejaVu Sans,
//! registered with plotters once per process under [`FAMILY`].

use std::sync::OnceLock;

use plotters::style::{register_font, FontStyle};

/// The bundled font file (DejaVu Sans; its licence allows redistribution).
const FONT_TTF: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// The font family every figure's text uses (the bundled font is registered under it).
pub const FAMILY: &str = "sans-serif";

/// Registers the bundled font under [`FAMILY`] for every style plotters
/// knows (normal, bold, italic, oblique), once per process; later calls
/// return the first call's outcome. The error says that the font could not
/// be read.
pub fn ensure_registered() -> Result<(), String> {
    static READY: OnceLock<Result<(), String>> = OnceLock::new();
    READY
        .get_or_init(|| {
            for style in [
                FontStyle::Normal,
                FontStyle::Bold,
                FontStyle::Italic,
                FontStyle::Oblique,
            ] {
                register_font(FAMILY, style, FONT_TTF)
                    .map_err(|_| "the bundled font could not be read".to_string())?;
            }
            Ok(())
        })
        .clone()
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_bundled_font_registers() {
        assert_eq!(super::ensure_registered(), Ok(()));
    }
}
