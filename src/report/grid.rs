//! A contact sheet: rows of variants, columns of sample counts, each cell the AO image above
//! its error heat map against the reference, all on one error scale.

use tiny_skia::{Color, IntSize, Pixmap, PixmapPaint, Transform};

use crate::text;

/// One cell: an AO image and its per-pixel absolute error (`None` where not compared).
#[derive(Clone, Debug)]
pub struct Cell {
    pub width: u32,
    pub height: u32,
    pub ao: Vec<f32>,
    pub error: Vec<Option<f32>>,
    /// A line under the images, e.g. "MAE 0.012".
    pub caption: String,
    /// The value drawn brightest in this cell's heat map; the sheet's error scale if `None`.
    pub scale: Option<f32>,
}

#[derive(Clone, Debug)]
pub struct Row {
    pub title: String,
    /// One entry per column; `None` leaves the cell empty.
    pub cells: Vec<Option<Cell>>,
}

const HEADER: u32 = 40;
const GAP: u32 = 6;
const CAPTION: u32 = 12;
const FOOTER: u32 = 36;

/// An opaque pixmap from 8-bit RGB pixels.
fn rgb_pixmap(width: u32, height: u32, rgb: &[u8]) -> Option<Pixmap> {
    let rgba: Vec<u8> = rgb
        .chunks_exact(3)
        .flat_map(|c| [c[0], c[1], c[2], 255])
        .collect();
    Pixmap::from_vec(rgba, IntSize::from_wh(width, height)?)
}

/// The magma colour of each error scaled by `scale` (black where `None`).
fn heat(errors: &[Option<f32>], width: u32, height: u32, scale: f32) -> Vec<u8> {
    let scaled: Vec<f32> = errors
        .iter()
        .map(|e| e.map_or(0.0, |e| (e / scale).clamp(0.0, 1.0)))
        .collect();
    let map = nv_flip::FlipImageFloat::with_data(width, height, &scaled);
    map.apply_color_lut(&nv_flip::magma_lut()).to_vec()
}

/// Draws the sheet. Every cell must have the same size; `error_scale` is the error drawn as
/// the brightest colour.
pub fn draw(columns: &[String], rows: &[Row], error_scale: f32) -> Result<Pixmap, String> {
    let first = rows
        .iter()
        .flat_map(|r| r.cells.iter().flatten())
        .next()
        .ok_or("nothing to draw: no cell has an image")?;
    let (cw, ch) = (first.width, first.height);
    let title_w = rows
        .iter()
        .map(|r| text::width(&r.title, 1))
        .max()
        .unwrap_or(0)
        + 2 * GAP;
    let cell_w = cw.max(text::width("MAE 0.0000", 1)) + GAP;
    let cell_h = 2 * ch + CAPTION + GAP;
    let width = title_w + cell_w * columns.len().max(1) as u32 + GAP;
    let height = HEADER + cell_h * rows.len() as u32 + FOOTER;
    let mut pixmap =
        Pixmap::new(width, height).ok_or_else(|| format!("cannot allocate {width}x{height}"))?;
    pixmap.fill(Color::from_rgba8(250, 250, 250, 255));
    let black = Color::BLACK;
    for (j, c) in columns.iter().enumerate() {
        let x = title_w + j as u32 * cell_w;
        text::draw(&mut pixmap, c, x as f32, (HEADER - 16) as f32, 1, black);
    }
    for (i, row) in rows.iter().enumerate() {
        let y = HEADER + i as u32 * cell_h;
        text::draw(&mut pixmap, &row.title, 6.0, (y + ch - 4) as f32, 1, black);
        for (j, cell) in row.cells.iter().enumerate() {
            let Some(cell) = cell else { continue };
            if (cell.width, cell.height) != (cw, ch) {
                return Err(format!(
                    "cell {}x{} differs from {cw}x{ch}",
                    cell.width, cell.height
                ));
            }
            let x = title_w + j as u32 * cell_w;
            let grey: Vec<u8> = cell
                .ao
                .iter()
                .flat_map(|&a| [(a.clamp(0.0, 1.0) * 255.0 + 0.5) as u8; 3])
                .collect();
            let images = [
                rgb_pixmap(cw, ch, &grey),
                rgb_pixmap(
                    cw,
                    ch,
                    &heat(&cell.error, cw, ch, cell.scale.unwrap_or(error_scale)),
                ),
            ];
            for (k, img) in images.iter().enumerate() {
                let img = img
                    .as_ref()
                    .ok_or("a cell's pixels do not match its size")?;
                pixmap.draw_pixmap(
                    x as i32,
                    (y + k as u32 * ch) as i32,
                    img.as_ref(),
                    &PixmapPaint::default(),
                    Transform::identity(),
                    None,
                );
            }
            text::draw(
                &mut pixmap,
                &cell.caption,
                x as f32,
                (y + 2 * ch + 2) as f32,
                1,
                black,
            );
        }
    }
    // The heat map's scale: a magma ramp from 0 to error_scale.
    let ramp_w = 256;
    let ramp: Vec<Option<f32>> = (0..ramp_w)
        .map(|i| Some(i as f32 / (ramp_w - 1) as f32 * error_scale))
        .collect();
    let bar: Vec<u8> = heat(&ramp, ramp_w, 1, error_scale).repeat(10);
    let bar = rgb_pixmap(ramp_w, 10, &bar).ok_or("colour bar")?;
    let fy = height - FOOTER + 8;
    text::draw(&mut pixmap, "|error|  0", 6.0, fy as f32 + 1.0, 1, black);
    pixmap.draw_pixmap(
        96,
        fy as i32,
        bar.as_ref(),
        &PixmapPaint::default(),
        Transform::identity(),
        None,
    );
    let top = format!("{error_scale} and above");
    text::draw(
        &mut pixmap,
        &top,
        (96 + ramp_w + 6) as f32,
        fy as f32 + 1.0,
        1,
        black,
    );
    Ok(pixmap)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sheet_has_the_size_of_its_cells() {
        let cell = Cell {
            width: 20,
            height: 10,
            ao: vec![0.5; 200],
            error: vec![Some(0.1); 200],
            caption: "x".into(),
            scale: None,
        };
        let rows = vec![
            Row {
                title: "a".into(),
                cells: vec![Some(cell.clone()), None],
            },
            Row {
                title: "b".into(),
                cells: vec![None, Some(cell)],
            },
        ];
        let p = draw(&["n=1".into(), "n=2".into()], &rows, 0.2).unwrap();
        let cell_w = 20u32.max(text::width("MAE 0.0000", 1)) + GAP;
        let title_w = text::width("a", 1) + 2 * GAP;
        assert_eq!(p.width(), title_w + 2 * cell_w + GAP);
        assert_eq!(p.height(), HEADER + 2 * (20 + CAPTION + GAP) + FOOTER);
        assert!(draw(&[], &[], 0.2).is_err());
    }
}
