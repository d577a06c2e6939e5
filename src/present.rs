//! The viewer's composite, described once and drawn twice: by `wgsl/present.wgsl` into the
//! window (`gpu::Presenter`), and by [`present`] here, its CPU twin, which the tests hold the
//! GPU's screenshots to. A composite is one frame, or two side by side (compare mode), each
//! half shown shaded, as AO, or as the heat map of its AO's error against a reference, with
//! the HUD over it.

use crate::frame::Frame;
use crate::output::srgb_encode;

/// What one half of the window shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Show {
    /// The shaded colour, sRGB-encoded.
    Color,
    /// The AO term as grey, unencoded (as `render --ao-only` writes it).
    Ao,
    /// |AO − reference AO| on FLIP's magma ramp, 0 to `Composite::heat_scale`.
    Heat,
}

impl Show {
    pub const ALL: [Show; 3] = [Show::Color, Show::Ao, Show::Heat];

    /// `const SHOW_COLOR: u32 = 0u;` and the rest, emitted before `wgsl/present.wgsl`.
    pub fn wgsl_consts() -> String {
        Self::ALL
            .iter()
            .map(|s| {
                let name = format!("{s:?}").to_ascii_uppercase();
                format!("const SHOW_{name}: u32 = {}u;\n", s.id())
            })
            .collect()
    }

    /// Its id in `PresentParams.modes` of `wgsl/present.wgsl`.
    pub fn id(self) -> u32 {
        match self {
            Show::Color => 0,
            Show::Ao => 1,
            Show::Heat => 2,
        }
    }
}

/// The error drawn as the brightest colour of the heat map, in the native viewer and the
/// browser's page.
pub const HEAT_SCALE: f32 = 0.1;

/// How the window is laid out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Composite {
    /// The first column of the right half, when the window is split; a 1-pixel white line is
    /// drawn there.
    pub split: Option<u32>,
    pub left: Show,
    pub right: Show,
    /// The error drawn as the brightest colour of the heat map.
    pub heat_scale: f32,
}

/// FLIP's magma ramp, the one table the GPU uploads and the CPU twin reads.
use crate::magma::magma;

/// The magma colour of error `e` on the scale `scale`, as 0–1 values.
fn heat(lut: &[[u8; 3]], e: f32, scale: f32) -> [f32; 3] {
    let t = (e / scale).clamp(0.0, 1.0);
    let c = lut[((t * 255.0 + 0.5) as usize).min(lut.len() - 1)];
    c.map(|v| v as f32 / 255.0)
}

/// The composite as 8-bit RGB rows, the CPU twin of `fs_present`. `right` defaults to `left`;
/// `reference` is the reference AO per pixel (heat maps are black without one); `hud` is a
/// premultiplied RGBA image of the window's size, drawn over everything.
pub fn present(
    left: &Frame,
    right: Option<&Frame>,
    reference: Option<&[f32]>,
    layout: &Composite,
    hud: Option<&[u8]>,
) -> Vec<u8> {
    let (w, h) = (left.width as usize, left.height as usize);
    let right = right.unwrap_or(left);
    let lut = magma();
    let mut out = Vec::with_capacity(w * h * 3);
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let on_right = layout.split.is_some_and(|s| x as u32 >= s);
            let (frame, show) = if on_right {
                (right, layout.right)
            } else {
                (left, layout.left)
            };
            let mut rgb = match show {
                Show::Color => frame.color[i].map(srgb_encode),
                Show::Ao => [frame.ao[i].clamp(0.0, 1.0); 3],
                Show::Heat => match reference {
                    Some(r) => heat(&lut, (frame.ao[i] - r[i]).abs(), layout.heat_scale),
                    None => [0.0; 3],
                },
            };
            if layout.split == Some(x as u32) {
                rgb = [1.0; 3];
            }
            if let Some(hud) = hud {
                let p = &hud[4 * i..4 * i + 4];
                let a = p[3] as f32 / 255.0;
                for c in 0..3 {
                    rgb[c] = p[c] as f32 / 255.0 + (1.0 - a) * rgb[c];
                }
            }
            out.extend(rgb.map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8));
        }
    }
    out
}

/// The text the HUD shows: lines at the top left over a dark band, a label at the top of the
/// right half in compare mode, and the reload error (in red) at the bottom.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HudText {
    pub lines: Vec<String>,
    /// The right half's label and the column it starts at.
    pub right_label: Option<(u32, String)>,
    pub error: Vec<String>,
}

/// One stretch of the HUD: premultiplied RGBA rows of `width` pixels, at (`x`, `y`) in the
/// window.
#[derive(Clone, Debug, PartialEq)]
pub struct HudBand {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

/// The HUD of a `width × height` window: its bands of text, transparent everywhere else. Only
/// the bands are rasterised and uploaded: the whole window's image took 4–5 ms a change at
/// 1280×720 (docs/performance.md).
#[derive(Clone, Debug, PartialEq)]
pub struct HudImage {
    pub width: u32,
    pub height: u32,
    pub bands: Vec<HudBand>,
}

impl HudImage {
    /// The whole window's premultiplied RGBA image: what `gpu::Presenter::set_hud` leaves in
    /// its texture (the HUD's test reads it).
    pub fn to_rgba(&self) -> Vec<u8> {
        let row = 4 * self.width as usize;
        let mut out = vec![0; row * self.height as usize];
        for band in &self.bands {
            let line = 4 * band.width as usize;
            for (i, src) in band.rgba.chunks_exact(line).enumerate() {
                let at = row * (band.y as usize + i) + 4 * band.x as usize;
                out[at..at + line].copy_from_slice(src);
            }
        }
        out
    }
}

/// The HUD drawn with tiny-skia and the embedded bitmap font of `text`: each block of lines
/// over a dark band, rasterised over the rows it covers (blocks whose rows meet share a band),
/// from the left edge to the band's right.
/// None for a window without pixels.
pub fn draw_hud(width: u32, height: u32, text: &HudText) -> Option<HudImage> {
    /// Lines at (x, y) of the window in a colour; their dark band is 10 px a line and 6 more.
    struct Block<'a> {
        x: f32,
        y: f32,
        lines: &'a [String],
        colour: tiny_skia::Color,
    }
    let tall = |lines: &[String]| 10.0 * lines.len() as f32 + 6.0;
    let red = tiny_skia::Color::from_rgba8(255, 110, 100, 255);
    let label = text.right_label.as_ref().map(|(x, l)| (*x, [l.clone()]));
    let mut blocks = Vec::new();
    if !text.lines.is_empty() {
        blocks.push(Block {
            x: 0.0,
            y: 0.0,
            lines: &text.lines,
            colour: tiny_skia::Color::WHITE,
        });
    }
    if let Some((x, lines)) = &label {
        // Beside the HUD where its lines end left of the split, else below them.
        let hud_right = text
            .lines
            .iter()
            .map(|l| crate::text::width(l, 1) + 8)
            .max();
        let y = if hud_right.is_some_and(|r| r > *x) {
            tall(&text.lines)
        } else {
            0.0
        };
        blocks.push(Block {
            x: *x as f32 + 1.0,
            y,
            lines,
            colour: tiny_skia::Color::WHITE,
        });
    }
    if !text.error.is_empty() {
        blocks.push(Block {
            x: 0.0,
            y: height as f32 - tall(&text.error),
            lines: &text.error,
            colour: red,
        });
    }
    // The rows each block covers, in the window; blocks whose rows meet go into one band.
    let rows = |b: &Block| {
        let top = b.y.max(0.0) as u32;
        (
            top.min(height),
            ((b.y + tall(b.lines)).ceil().max(0.0) as u32).min(height),
        )
    };
    let mut spans: Vec<((u32, u32), Vec<&Block>)> = Vec::new();
    for block in &blocks {
        let (lo, hi) = rows(block);
        match spans.last_mut() {
            Some(((_, end), members)) if lo <= *end => {
                *end = (*end).max(hi);
                members.push(block);
            }
            _ => spans.push(((lo, hi), vec![block])),
        }
    }
    let mut bands = Vec::new();
    for ((lo, hi), members) in spans {
        if hi <= lo {
            continue;
        }
        let wide = |b: &Block| {
            let widest = b.lines.iter().map(|l| crate::text::width(l, 1)).max();
            widest.unwrap_or(0) as f32 + 8.0
        };
        let right = members.iter().map(|b| b.x + wide(b)).fold(0.0, f32::max);
        let band_width = (right.ceil() as u32).clamp(1, width);
        let mut pixmap = tiny_skia::Pixmap::new(band_width, hi - lo)?;
        for b in members {
            let y = b.y - lo as f32;
            if let Some(rect) = tiny_skia::Rect::from_xywh(b.x, y, wide(b), tall(b.lines)) {
                let mut paint = tiny_skia::Paint::default();
                paint.set_color_rgba8(0, 0, 0, 150);
                pixmap.fill_rect(rect, &paint, tiny_skia::Transform::identity(), None);
            }
            for (i, line) in b.lines.iter().enumerate() {
                crate::text::draw(
                    &mut pixmap,
                    line,
                    b.x + 4.0,
                    y + 3.0 + 10.0 * i as f32,
                    1,
                    b.colour,
                );
            }
        }
        bands.push(HudBand {
            x: 0,
            y: lo,
            width: band_width,
            height: hi - lo,
            rgba: pixmap.take(),
        });
    }
    (width > 0 && height > 0).then_some(HudImage {
        width,
        height,
        bands,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(ao: f32, color: [f32; 3]) -> Frame {
        Frame {
            width: 4,
            height: 2,
            color: vec![color; 8],
            ao: vec![ao; 8],
            depth: vec![1.0; 8],
            non_finite: Default::default(),
            sdf_evals: None,
        }
    }

    #[test]
    fn halves_show_their_frames_and_the_split_is_white() {
        let (a, b) = (frame(0.25, [0.0; 3]), frame(0.75, [1.0; 3]));
        let layout = Composite {
            split: Some(2),
            left: Show::Ao,
            right: Show::Color,
            heat_scale: 0.25,
        };
        let rgb = present(&a, Some(&b), None, &layout, None);
        assert_eq!(&rgb[0..3], &[64, 64, 64]);
        assert_eq!(&rgb[6..9], &[255, 255, 255], "the split column");
        assert_eq!(&rgb[9..12], &[255, 255, 255], "white, shaded");
    }

    #[test]
    fn the_heat_map_is_magma_of_the_error() {
        let lut = magma();
        let a = frame(0.5, [0.0; 3]);
        let layout = Composite {
            split: None,
            left: Show::Heat,
            right: Show::Heat,
            heat_scale: 0.25,
        };
        let same = present(&a, None, Some(&[0.5; 8]), &layout, None);
        assert_eq!(&same[0..3], &lut[0]);
        let off = present(&a, None, Some(&[0.0; 8]), &layout, None);
        assert_eq!(&off[0..3], &lut[255], "an error past the scale saturates");
    }

    #[test]
    fn the_hud_is_drawn_over_the_frame() {
        let text = HudText {
            lines: vec!["volumetric".into()],
            right_label: None,
            error: vec!["scene.toml:3:5: bad".into()],
        };
        let image = draw_hud(120, 60, &text).unwrap();
        // Only the two blocks' rows are drawn: a line is 10 rows and its band 6 more, and the
        // error's band ends at the bottom.
        let rows: Vec<(u32, u32)> = image.bands.iter().map(|b| (b.y, b.height)).collect();
        assert_eq!(rows, [(0, 16), (44, 16)]);
        // Each from the left edge to its text's width and 8 pixels of margin, within the window.
        let widths: Vec<u32> = image.bands.iter().map(|b| b.width).collect();
        let text_widths =
            [&text.lines[0], &text.error[0]].map(|l| (crate::text::width(l, 1) + 8).min(120));
        assert_eq!(widths, text_widths);
        let hud = image.to_rgba();
        assert!(hud.chunks_exact(4).any(|p| p == [255, 255, 255, 255]));
        assert!(hud.chunks_exact(4).any(|p| p[0] == 255 && p[1] == 110));
        assert_eq!(&hud[4 * (119 + 30 * 120)..][..4], &[0, 0, 0, 0]);
    }

    /// The right half's label stays clear of the HUD: level with it where the HUD's lines end
    /// left of the split, below them where they reach past it.
    #[test]
    fn the_right_label_never_covers_the_hud() {
        let band_rows = |lines: Vec<String>| {
            let text = HudText {
                lines,
                right_label: Some((100, "reference".into())),
                error: Vec::new(),
            };
            let image = draw_hud(400, 100, &text).unwrap();
            image
                .bands
                .iter()
                .map(|b| (b.y, b.height))
                .collect::<Vec<_>>()
        };
        // A short line: one band of one line's height holds both.
        assert_eq!(band_rows(vec!["n=8".into()]), [(0, 16)]);
        // A line past x = 100: the label's band starts where the HUD's two lines end.
        let long = "x".repeat(40);
        assert!(crate::text::width(&long, 1) > 100);
        assert_eq!(band_rows(vec![long.clone(), long]), [(0, 42)]);
    }
}
