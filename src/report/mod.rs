//! Pictures for people: the sweep's Pareto plot and contact sheet, drawn with tiny-skia and an
//! embedded bitmap font, encoded as PNG.

pub mod grid;
pub mod plot;
pub mod text;

use tiny_skia::Pixmap;

/// The PNG bytes of an opaque pixmap (its premultiplied pixels equal straight ones).
pub fn png_bytes(pixmap: &Pixmap) -> Result<Vec<u8>, String> {
    let rgba = image::RgbaImage::from_raw(pixmap.width(), pixmap.height(), pixmap.data().to_vec())
        .ok_or("pixmap size mismatch")?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    rgba.write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| format!("cannot encode the image: {e}"))?;
    Ok(bytes.into_inner())
}
