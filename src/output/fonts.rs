//! The font every figure is drawn with, embedded in the binary (DejaVu Sans), so plots render
//! on a headless machine with no system fonts.

use std::sync::OnceLock;

use plotters::style::FontStyle;

/// Registers the embedded font for the "sans-serif" family (all styles). Idempotent; call it
/// before drawing any text.
pub fn ensure_fonts() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        let faces: [(FontStyle, &'static [u8]); 4] = [
            (FontStyle::Normal, dejavu::sans::regular()),
            (FontStyle::Bold, dejavu::sans::bold()),
            (FontStyle::Italic, dejavu::sans::oblique()),
            (FontStyle::Oblique, dejavu::sans::oblique()),
        ];
        for (style, bytes) in faces {
            // The bytes are a valid TrueType font shipped by the dejavu crate.
            let _ = plotters::style::register_font("sans-serif", style, bytes);
        }
    });
}
