//! Text for plots and overlays: the public-domain 8×8 bitmap font of the `font8x8` crate,
//! embedded in the binary, drawn glyph by glyph as filled squares on a tiny-skia pixmap.

use tiny_skia::{Color, Paint, Pixmap, Rect, Transform};

/// Side of one glyph cell at scale 1, in pixels.
pub const GLYPH: u32 = 8;

/// The width in pixels of `text` at `scale` (one cell per character; non-ASCII shows as `?`).
pub fn width(text: &str, scale: u32) -> u32 {
    text.chars().count() as u32 * GLYPH * scale
}

/// Draws `text` with its top-left corner at (x, y), each font pixel a `scale`-sided square.
pub fn draw(pixmap: &mut Pixmap, text: &str, x: f32, y: f32, scale: u32, color: Color) {
    let mut paint = Paint::default();
    paint.set_color(color);
    paint.anti_alias = false;
    let s = scale as f32;
    for (i, ch) in text.chars().enumerate() {
        let code = if ch.is_ascii() {
            ch as usize
        } else {
            '?' as usize
        };
        let glyph = font8x8::legacy::BASIC_LEGACY[code];
        let x0 = x + (i as u32 * GLYPH * scale) as f32;
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                // Bit 0 is the leftmost pixel of the row.
                if bits & (1 << col) != 0
                    && let Some(r) = Rect::from_xywh(x0 + col as f32 * s, y + row as f32 * s, s, s)
                {
                    pixmap.fill_rect(r, &paint, Transform::identity(), None);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// "I" lights pixels only inside its own cell, and more text lights more pixels.
    #[test]
    fn glyphs_land_in_their_cells() {
        let mut p = Pixmap::new(40, 10).unwrap();
        draw(&mut p, "I", 0.0, 0.0, 1, Color::WHITE);
        let lit = |p: &Pixmap| p.pixels().iter().filter(|c| c.alpha() > 0).count();
        let one = lit(&p);
        assert!(one > 4);
        assert!(
            p.pixels()
                .iter()
                .enumerate()
                .all(|(i, c)| c.alpha() == 0 || i % 40 < 8)
        );
        draw(&mut p, "II", 8.0, 0.0, 1, Color::WHITE);
        assert_eq!(lit(&p), 3 * one);
        assert_eq!(width("abc", 2), 48);
    }
}
