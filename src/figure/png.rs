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
    // On white: a figure's own background is white, and where its size times the scale is not
    // whole, the last row or column of pixels is only partly covered by it. Allocated white, not
    // zeroed and then filled.
    let white = vec![255; size.width() as usize * size.height() as usize * 4];
    let mut pixmap = tiny_skia::Pixmap::from_vec(white, size).ok_or_else(|| {
        Error::Figure(format!("cannot allocate a {}x{} image", size.width(), size.height()))
    })?;
    resvg::render(&tree, tiny_skia::Transform::from_scale(PNG_SCALE, PNG_SCALE), &mut pixmap.as_mut());
    let (width, height) = (pixmap.width(), pixmap.height());
    encode(&to_rgb(pixmap.take()), width, height)
}

/// Opaque RGBA pixels as RGB, in place, four pixels at a time (16 bytes read, their 12 colour
/// bytes written): the buffer is the pixmap's own, so no second image is allocated and zeroed.
fn to_rgb(mut data: Vec<u8>) -> Vec<u8> {
    let pixels = data.len() / 4;
    // `to` trails `from` (12 against 16 bytes), so four pixels are read before any is overwritten.
    for k in 0..pixels / 4 {
        let (from, to) = (16 * k, 12 * k);
        let four: [u8; 16] = data[from..from + 16].try_into().expect("16 bytes");
        let rgb: [u8; 12] = std::array::from_fn(|j| four[j / 3 * 4 + j % 3]);
        data[to..to + 12].copy_from_slice(&rgb);
    }
    for p in pixels / 4 * 4..pixels {
        data.copy_within(4 * p..4 * p + 3, 3 * p);
    }
    data.truncate(3 * pixels);
    data
}

/// The pixels as a PNG. They are opaque (drawn on white), so it is written as RGB (premultiplied
/// and straight colours are then the same). Each row is filtered against the row above (`Up`)
/// and deflated at level 2 by zlib-rs (flate2's `zlib-rs` backend, chosen in Cargo.toml): the
/// report's eleven figures in 1.48 MB, where miniz_oxide's level 1 wrote 2.00 MB in the same
/// time; fdeflate's fast mode wrote 3.3-9.8 MB, whichever filter (docs/performance.md).
fn encode(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let mut out = Vec::new();
    PngEncoder::new_with_quality(&mut out, CompressionType::Level(2), FilterType::Up)
        .write_image(rgb, width, height, image::ExtendedColorType::Rgb8)
        .map_err(|e| Error::Figure(format!("PNG encoding failed: {e}")))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_png_holds_the_rendered_pixels() {
        let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="30"><rect width="100%" height="100%" fill="#ffffff"/><circle cx="20" cy="15" r="9" fill="#1f5fbf" stroke="#e6007e" stroke-width="2"/><text x="2" y="28" font-size="9">Q1</text></svg>"##;
        let png = render_png(svg).unwrap();
        let decoded = image::load_from_memory(&png).unwrap();
        assert_eq!(decoded.color(), image::ColorType::Rgb8, "an opaque figure is written as RGB");
        let tree =
            usvg::Tree::from_str(svg, &usvg::Options { fontdb: fonts(), ..Default::default() }).unwrap();
        let mut pixmap = tiny_skia::Pixmap::new(60, 45).unwrap();
        resvg::render(&tree, tiny_skia::Transform::from_scale(PNG_SCALE, PNG_SCALE), &mut pixmap.as_mut());
        let want: Vec<u8> = pixmap.data().chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
        assert_eq!(decoded.to_rgb8().into_raw(), want);
        // Not every pixel is white: the circle and the text are there.
        assert!(want.chunks_exact(3).filter(|p| p != &[255, 255, 255]).count() > 200);
    }

    #[test]
    fn rgba_becomes_rgb_in_place_for_any_pixel_count() {
        for pixels in 0..11 {
            let rgba: Vec<u8> = (0..pixels * 4).map(|b| (b * 7 + 3) as u8).collect();
            let want: Vec<u8> = rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
            assert_eq!(to_rgb(rgba), want, "{pixels} pixels");
        }
    }

    #[test]
    fn a_figure_is_drawn_on_white_to_its_last_pixel() {
        // 11 x 9 at 1.5 is 16.5 x 13.5: the last row and column are half covered by the SVG.
        let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" width="11" height="9"><rect width="5" height="9" fill="#000"/></svg>"##;
        let decoded = image::load_from_memory(&render_png(svg).unwrap()).unwrap();
        assert_eq!(decoded.color(), image::ColorType::Rgb8);
        let img = decoded.to_rgb8();
        assert_eq!((img.width(), img.height()), (17, 14));
        assert_eq!(img.get_pixel(3, 12).0, [0, 0, 0]);
        // The last row is half black rect, half the white beneath.
        assert!(
            img.get_pixel(3, 13).0.iter().all(|&v| (120..=136).contains(&v)),
            "{:?}",
            img.get_pixel(3, 13)
        );
        assert_eq!(img.get_pixel(14, 7).0, [255, 255, 255], "no SVG drawn: white");
        assert_eq!(img.get_pixel(16, 13).0, [255, 255, 255], "half covered by nothing: white");
    }
}
