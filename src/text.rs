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
    if x.fract() == 0.0 && y.fract() == 0.0 && color.is_opaque() {
        draw_opaque(pixmap, text, x as i64, y as i64, scale, color);
    } else {
        draw_squares(pixmap, text, x, y, scale, color);
    }
}

/// The font's bits of `ch`, row by row (bit 0 the leftmost pixel); non-ASCII shows as `?`.
fn glyph(ch: char) -> [u8; 8] {
    let code = if ch.is_ascii() {
        ch as usize
    } else {
        '?' as usize
    };
    font8x8::legacy::BASIC_LEGACY[code]
}

/// [`draw`] of an opaque colour at whole-pixel coordinates: each square covers whole pixels,
/// which take the colour as `fill_rect` without anti-aliasing gives it (`draw_squares`; a test
/// holds the two to the same bytes), written straight into the pixmap. Through `fill_rect` the
/// viewer's HUD, some 6,000 squares, took about 3 ms to draw.
fn draw_opaque(pixmap: &mut Pixmap, text: &str, x: i64, y: i64, scale: u32, color: Color) {
    let c = color.premultiply().to_color_u8();
    let (w, h) = (i64::from(pixmap.width()), i64::from(pixmap.height()));
    let s = i64::from(scale);
    let pixels = pixmap.pixels_mut();
    for (i, ch) in text.chars().enumerate() {
        let x0 = x + i as i64 * i64::from(GLYPH) * s;
        for (row, bits) in glyph(ch).iter().enumerate() {
            for col in (0..8).filter(|col| bits & (1 << col) != 0) {
                for py in
                    (y + row as i64 * s..y + (row as i64 + 1) * s).filter(|py| (0..h).contains(py))
                {
                    for px in (x0 + col * s..x0 + (col + 1) * s).filter(|px| (0..w).contains(px)) {
                        pixels[(py * w + px) as usize] = c;
                    }
                }
            }
        }
    }
}

/// [`draw`] square by square through tiny-skia's `fill_rect`, without anti-aliasing.
fn draw_squares(pixmap: &mut Pixmap, text: &str, x: f32, y: f32, scale: u32, color: Color) {
    let mut paint = Paint::default();
    paint.set_color(color);
    paint.anti_alias = false;
    let s = scale as f32;
    for (i, ch) in text.chars().enumerate() {
        let x0 = x + (i as u32 * GLYPH * scale) as f32;
        for (row, bits) in glyph(ch).iter().enumerate() {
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

    /// The direct writes of an opaque colour give the bytes tiny-skia's squares give, over a
    /// translucent background, at scales 1 and 2, and clipped at the right and bottom edges.
    /// (Above or left of the pixmap they differ: tiny-skia draws a square at row -1 into row 0.)
    #[test]
    fn opaque_text_is_written_as_tiny_skia_fills_it() {
        let colours = [
            Color::WHITE,
            Color::from_rgba8(255, 110, 100, 255),
            Color::from_rgba(0.3, 0.61, 0.9, 1.0).unwrap(),
        ];
        for colour in colours {
            for (x, y, scale) in [(0, 0, 1), (33, 7, 1), (30, 4, 2), (3, 2, 2)] {
                let mut direct = Pixmap::new(40, 12).unwrap();
                direct.fill(Color::from_rgba8(20, 40, 60, 128));
                let mut squares = direct.clone();
                draw_opaque(&mut direct, "Ag?é", x, y, scale, colour);
                draw_squares(&mut squares, "Ag?é", x as f32, y as f32, scale, colour);
                assert_eq!(
                    direct.data(),
                    squares.data(),
                    "{colour:?} at ({x}, {y}) x{scale}"
                );
            }
        }
    }
}
