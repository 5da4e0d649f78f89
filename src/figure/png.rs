//! SVG to PNG with resvg, using DejaVu Sans compiled into the binary: no system font is read,
//! so the same SVG gives the same PNG bytes on every machine.

use crate::error::{Error, Result};
use resvg::{tiny_skia, usvg};
use std::sync::{Arc, OnceLock};

fn fonts() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(dejavu::sans::regular().to_vec());
        db.load_font_data(dejavu::sans::bold().to_vec());
        db.set_sans_serif_family("DejaVu Sans");
        Arc::new(db)
    })
    .clone()
}

/// PNG pixels per SVG pixel: fine detail (heading arrows on 0.1 m cells) stays legible.
pub const PNG_SCALE: f32 = 1.5;

/// Renders an SVG document to PNG bytes at [`PNG_SCALE`] times its own pixel size.
pub fn render_png(svg: &str) -> Result<Vec<u8>> {
    let options = usvg::Options { fontdb: fonts(), ..usvg::Options::default() };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| Error::Figure(format!("bad SVG: {e}")))?;
    let size =
        tree.size().to_int_size().scale_by(PNG_SCALE).ok_or_else(|| Error::Figure("empty image".into()))?;
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).ok_or_else(|| {
        Error::Figure(format!("cannot allocate a {}x{} image", size.width(), size.height()))
    })?;
    resvg::render(&tree, tiny_skia::Transform::from_scale(PNG_SCALE, PNG_SCALE), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| Error::Figure(format!("PNG encoding failed: {e}")))
}
