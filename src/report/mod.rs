//! Pictures for people: the sweep's Pareto plot and contact sheet, drawn with tiny-skia and an
//! embedded bitmap font, encoded as PNG.

pub(crate) mod grid;
pub(crate) mod plot;

use tiny_skia::Pixmap;

/// The PNG bytes of an opaque pixmap (its premultiplied pixels equal straight ones).
pub fn png_bytes(pixmap: &Pixmap) -> Result<Vec<u8>, String> {
    use image::ImageEncoder as _;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let (w, h) = (pixmap.width(), pixmap.height());
    // The reports draw on an opaque background: RGB is the same picture, a quarter smaller, and
    // the best compression halves the contact sheets committed under docs/.
    let rgb: Vec<u8> = pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    let opaque = pixmap.data().chunks_exact(4).all(|p| p[3] == 255);
    let mut bytes = Vec::new();
    let encoder =
        PngEncoder::new_with_quality(&mut bytes, CompressionType::Best, FilterType::Adaptive);
    let result = if opaque {
        encoder.write_image(&rgb, w, h, image::ExtendedColorType::Rgb8)
    } else {
        encoder.write_image(pixmap.data(), w, h, image::ExtendedColorType::Rgba8)
    };
    result.map_err(|e| format!("cannot encode the image: {e}"))?;
    Ok(bytes)
}
