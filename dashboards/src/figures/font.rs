//! The embedded font (DejaVu Sans, Bitstream Vera license: `dashboards/assets/`), registered
//! with plotters' ab_glyph text renderer once per process.

use std::sync::OnceLock;

use plotters::style::FontStyle;

use super::error::FigureError;

/// The font family every figure uses (registered under this name and the generic ones).
pub const FONT_FAMILY: &str = "sans-serif";

static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Registers the embedded font (idempotent, thread-safe).
///
/// # Errors
/// [`FigureError::Font`] if the embedded bytes are not a usable font.
pub(crate) fn ensure() -> Result<(), FigureError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        ["sans-serif", "serif", "monospace", "DejaVu Sans"]
            .iter()
            .all(|name| {
                plotters::style::register_font(name, FontStyle::Normal, DEJAVU_SANS).is_ok()
            })
    });
    if ok { Ok(()) } else { Err(FigureError::Font) }
}

#[cfg(test)]
mod tests {
    #[test]
    fn embedded_font_registers() {
        assert!(super::ensure().is_ok());
        assert!(super::ensure().is_ok());
    }
}
