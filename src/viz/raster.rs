//! PNG from the SVG drawings, rasterised by resvg (pure Rust: usvg parses, tiny-skia draws;
//! text through the system fonts, found by fontdb; without any font the labels are left out).

use super::VizError;
use resvg::{tiny_skia, usvg};

/// Renders the SVG document `svg` at its own size (1 px per SVG unit) on white, as PNG bytes.
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, VizError> {
    let mut options = usvg::Options::default();
    options.fontdb_mut().load_system_fonts();
    let tree = usvg::Tree::from_str(svg, &options)
        .map_err(|e| VizError(format!("cannot read the SVG drawing: {e}")))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| VizError(format!("cannot make a {size:?} picture")))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| VizError(format!("cannot encode the PNG: {e}")))
}
