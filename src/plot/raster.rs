//! PNG: the SVG figure rasterised with resvg, its text in the font shipped inside the binary
//! (no system fonts are looked up, so a PNG looks the same on every machine).

use super::PlotError;
use super::style;
use resvg::{tiny_skia, usvg};
use std::sync::Arc;

/// Pixels per drawing unit of the PNG (0.5: 150 pixels per inch).
pub const PNG_SCALE: f32 = 0.5;

/// The SVG `svg` of `units` drawing units as a PNG at [`PNG_SCALE`] pixels per unit, on white.
pub fn png(svg: &str, units: (u32, u32)) -> Result<Vec<u8>, PlotError> {
    let mut fonts = usvg::fontdb::Database::new();
    fonts.load_font_data(style::font_bytes().to_vec());
    let family = fonts
        .faces()
        .next()
        .and_then(|f| f.families.first().map(|(name, _)| name.clone()))
        .ok_or_else(|| PlotError::new("the embedded font cannot be read"))?;
    fonts.set_sans_serif_family(family.clone());
    let options = usvg::Options {
        font_family: family,
        fontdb: Arc::new(fonts),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options)
        .map_err(|e| PlotError::new(format!("rendering the figure: {e}")))?;
    let (w, h) = (
        (units.0 as f32 * PNG_SCALE).round().max(1.0) as u32,
        (units.1 as f32 * PNG_SCALE).round().max(1.0) as u32,
    );
    let mut pixmap = tiny_skia::Pixmap::new(w, h)
        .ok_or_else(|| PlotError::new("rendering the figure: the page is too large"))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    // The tree's size is the page in CSS pixels (from its width and height in mm).
    let sx = w as f32 / tree.size().width();
    let sy = h as f32 / tree.size().height();
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(sx, sy),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| PlotError::new(format!("encoding the PNG: {e}")))
}
