//! A log-log line plot (error against time): one polyline per series, each point labelled,
//! with decade grid lines, axis labels and a legend; or, for a sweep's many series, their
//! Pareto front in bold with its points named, over the other series drawn faint in the colour
//! of their group. Drawn with tiny-skia.

use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash, Transform};

use crate::text;

/// One line of the plot: points `(x, y, label)`, joined in the order given.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    /// The family of series it belongs to, which the Pareto plot colours it by.
    pub group: String,
    pub points: Vec<(f64, f64, String)>,
}

#[derive(Clone, Debug)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Values at or below zero are drawn at this floor (an error of 0 has no logarithm).
    pub y_floor: f64,
    /// Draw the Pareto front (the points no other point beats in both x and y) bold and
    /// named, and every series faint in its group's colour, with a legend of the groups.
    pub front: bool,
}

/// Distinct, colour-blind-aware line colours (Okabe–Ito, then Tableau); later series repeat
/// them dashed.
const PALETTE: [(u8, u8, u8); 12] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (0, 0, 0),
    (240, 228, 66),
    (148, 103, 189),
    (140, 86, 75),
    (127, 127, 127),
    (188, 189, 34),
];

/// The colour and dash of series `i`.
pub fn series_style(i: usize) -> (Color, bool) {
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    (Color::from_rgba8(r, g, b, 255), i >= PALETTE.len())
}

const MARGIN_LEFT: f32 = 84.0;
const MARGIN_RIGHT: f32 = 24.0;
const MARGIN_TOP: f32 = 40.0;
const MARGIN_BOTTOM: f32 = 56.0;

/// A decade label: plain decimals from 0.001 to 1000, else 1e-4 style.
fn decade_label(e: i32) -> String {
    match e {
        -3..=-1 => format!("{:.*}", (-e) as usize, 10f64.powi(e)),
        0..=3 => format!("{}", 10i64.pow(e as u32)),
        _ => format!("1e{e}"),
    }
}

/// The decade range [10^lo, 10^hi] covering `values` (positive ones only).
fn decades(values: impl Iterator<Item = f64>) -> Option<(i32, i32)> {
    let (mut min, mut max) = (f64::INFINITY, 0.0f64);
    for v in values.filter(|v| *v > 0.0 && v.is_finite()) {
        min = min.min(v);
        max = max.max(v);
    }
    if !min.is_finite() {
        return None;
    }
    let lo = min.log10().floor() as i32;
    let hi = (max.log10().ceil() as i32).max(lo + 1);
    Some((lo, hi))
}

/// The plotting area in pixels (left, top, right, bottom) and the decades it spans.
struct Axes {
    area: (f32, f32, f32, f32),
    x: (i32, i32),
    y: (i32, i32),
    y_floor: f64,
}

impl Axes {
    fn px(&self, x: f64) -> f32 {
        let (lo, hi) = self.x;
        self.area.0
            + (x.log10() - lo as f64) as f32 / (hi - lo) as f32 * (self.area.2 - self.area.0)
    }

    fn py(&self, y: f64) -> f32 {
        let (lo, hi) = self.y;
        let y = if y > 0.0 { y } else { self.y_floor };
        self.area.3
            - (y.log10() - lo as f64) as f32 / (hi - lo) as f32 * (self.area.3 - self.area.1)
    }
}

/// The grid's and the frame's one-pixel stroke.
fn hair() -> Stroke {
    Stroke {
        width: 1.0,
        ..Stroke::default()
    }
}

fn line(pixmap: &mut Pixmap, a: (f32, f32), b: (f32, f32), paint: &Paint) {
    let mut pb = PathBuilder::new();
    pb.move_to(a.0, a.1);
    pb.line_to(b.0, b.1);
    if let Some(path) = pb.finish() {
        pixmap.stroke_path(&path, paint, &hair(), Transform::identity(), None);
    }
}

/// Draws `plot` into a `width`×`height` image (at least 480×320).
pub fn draw(plot: &Plot, width: u32, height: u32) -> Result<Pixmap, String> {
    let mut pixmap = Pixmap::new(width.max(480), height.max(320))
        .ok_or_else(|| format!("cannot allocate a {width}x{height} plot"))?;
    pixmap.fill(Color::WHITE);
    let (w, h) = (pixmap.width() as f32, pixmap.height() as f32);
    let y_of = |y: f64| if y > 0.0 { y } else { plot.y_floor };
    let points = || plot.series.iter().flat_map(|s| s.points.iter());
    let (Some(x), Some(y)) = (
        decades(points().map(|p| p.0)),
        decades(points().map(|p| y_of(p.1))),
    ) else {
        return Err("nothing to plot: no point has a positive, finite time and error".into());
    };
    // The legend sits right of the plotting area, as wide as its longest name.
    let legend_width = legend_entries(plot)
        .iter()
        .map(|s| text::width(s, 1))
        .max()
        .unwrap_or(0) as f32
        + 56.0;
    let axes = Axes {
        area: (
            MARGIN_LEFT,
            MARGIN_TOP,
            (w - MARGIN_RIGHT - legend_width).max(MARGIN_LEFT + 160.0),
            h - MARGIN_BOTTOM,
        ),
        x,
        y,
        y_floor: plot.y_floor,
    };
    draw_grid(&mut pixmap, &axes);
    draw_labels(&mut pixmap, &axes, plot);
    if plot.front {
        let groups = groups(plot);
        for s in &plot.series {
            let g = groups.iter().position(|g| *g == s.group).unwrap_or(0);
            draw_faint(&mut pixmap, &axes, g, s);
        }
        for (g, name) in groups.iter().enumerate() {
            let (color, dashed) = series_style(g);
            legend(&mut pixmap, &axes, g, name, color, dashed, 2.0);
        }
        draw_front(&mut pixmap, &axes, plot, groups.len());
    } else {
        for (i, s) in plot.series.iter().enumerate() {
            draw_series(&mut pixmap, &axes, i, s);
        }
    }
    Ok(pixmap)
}

/// The groups of the series, in their first series' order.
fn groups(plot: &Plot) -> Vec<String> {
    let mut groups: Vec<String> = Vec::new();
    for s in &plot.series {
        if !groups.contains(&s.group) {
            groups.push(s.group.clone());
        }
    }
    groups
}

/// The legend's lines: each series, or with a front each group and the front.
fn legend_entries(plot: &Plot) -> Vec<String> {
    if plot.front {
        let mut g = groups(plot);
        g.push(FRONT_NAME.into());
        g
    } else {
        plot.series.iter().map(|s| s.name.clone()).collect()
    }
}

const FRONT_NAME: &str = "Pareto front (named)";

/// The points of every series that no other point beats in both coordinates, by increasing x,
/// each with its series' name and its label.
pub fn pareto_front(series: &[Series]) -> Vec<(f64, f64, String)> {
    let mut all: Vec<(f64, f64, String)> = series
        .iter()
        .flat_map(|s| {
            s.points
                .iter()
                .filter(|p| p.0 > 0.0 && p.0.is_finite() && p.1.is_finite())
                .map(move |p| (p.0, p.1, format!("{} {}", s.name, p.2)))
        })
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<(f64, f64, String)> = Vec::new();
    for p in all {
        if front.last().is_none_or(|q| p.1 < q.1) {
            front.push(p);
        }
    }
    front
}

/// A series drawn thin and pale in its group's colour, its points as small dots.
fn draw_faint(pixmap: &mut Pixmap, axes: &Axes, group: usize, s: &Series) {
    let (color, dashed) = series_style(group);
    let mut paint = Paint::default();
    paint.set_color_rgba8(
        (color.red() * 255.0) as u8,
        (color.green() * 255.0) as u8,
        (color.blue() * 255.0) as u8,
        110,
    );
    paint.anti_alias = true;
    let stroke = Stroke {
        width: 1.0,
        dash: if dashed {
            StrokeDash::new(vec![4.0, 3.0], 0.0)
        } else {
            None
        },
        ..Stroke::default()
    };
    let visible: Vec<(f32, f32)> = s
        .points
        .iter()
        .filter(|p| p.0 > 0.0 && p.0.is_finite() && p.1.is_finite())
        .map(|p| (axes.px(p.0), axes.py(p.1)))
        .collect();
    let mut pb = PathBuilder::new();
    for (j, &(x, y)) in visible.iter().enumerate() {
        if j == 0 {
            pb.move_to(x, y);
        } else {
            pb.line_to(x, y);
        }
    }
    if visible.len() > 1
        && let Some(path) = pb.finish()
    {
        pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }
    for &(x, y) in &visible {
        if let Some(dot) = PathBuilder::from_circle(x, y, 2.0) {
            pixmap.fill_path(&dot, &paint, FillRule::Winding, Transform::identity(), None);
        }
    }
}

/// The Pareto front: a bold black line through its points, each named beside it where a place
/// is free (`place_names`), and its legend entry after the groups'.
fn draw_front(pixmap: &mut Pixmap, axes: &Axes, plot: &Plot, legend_row: usize) {
    let front = pareto_front(&plot.series);
    let mut paint = Paint::default();
    paint.set_color(Color::BLACK);
    paint.anti_alias = true;
    let stroke = Stroke {
        width: 3.0,
        ..Stroke::default()
    };
    let mut pb = PathBuilder::new();
    for (j, p) in front.iter().enumerate() {
        let (x, y) = (axes.px(p.0), axes.py(p.1));
        if j == 0 {
            pb.move_to(x, y);
        } else {
            pb.line_to(x, y);
        }
    }
    if front.len() > 1
        && let Some(path) = pb.finish()
    {
        pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }
    let anchors: Vec<(f32, f32, f32)> = front
        .iter()
        .map(|p| (axes.px(p.0), axes.py(p.1), text::width(&p.2, 1) as f32))
        .collect();
    for &(x, y, _) in &anchors {
        if let Some(dot) = PathBuilder::from_circle(x, y, 4.5) {
            pixmap.fill_path(&dot, &paint, FillRule::Winding, Transform::identity(), None);
        }
    }
    let bounds = (2.0, axes.area.1, axes.area.2, axes.area.3 - 2.0);
    for (p, place) in front.iter().zip(place_names(&anchors, bounds)) {
        if let Some((lx, ly)) = place {
            text::draw(pixmap, &p.2, lx, ly, 1, Color::BLACK);
        }
    }
    legend(
        pixmap,
        axes,
        legend_row,
        FRONT_NAME,
        Color::BLACK,
        false,
        3.0,
    );
}

/// The height of a name's box: the 8-pixel font and a gap.
const NAME_HEIGHT: f32 = 11.0;

/// Where each name goes: beside its point `(x, y, width)`, right of it or left, level or moved
/// up or down a line at a time, at the first place that overlaps no name placed before it and
/// stays within `bounds` (left, top, right, bottom); `None` where no place within twelve lines
/// is free, so that names never print over each other.
fn place_names(
    anchors: &[(f32, f32, f32)],
    bounds: (f32, f32, f32, f32),
) -> Vec<Option<(f32, f32)>> {
    let mut placed: Vec<(f32, f32, f32, f32)> = Vec::new();
    let overlaps = |a: &(f32, f32, f32, f32), b: &(f32, f32, f32, f32)| {
        a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
    };
    anchors
        .iter()
        .map(|&(x, y, width)| {
            let shifts = (0..=12).flat_map(|k| [k as f32, -(k as f32)]);
            let candidates = shifts.flat_map(|k| {
                let ly = y - 4.0 + k * NAME_HEIGHT;
                [(x + 8.0, ly), (x - 8.0 - width, ly)]
            });
            for (lx, ly) in candidates {
                let rect = (lx, ly - 1.0, lx + width, ly + NAME_HEIGHT - 1.0);
                let inside = rect.0 >= bounds.0
                    && rect.1 >= bounds.1
                    && rect.2 <= bounds.2
                    && rect.3 <= bounds.3;
                if inside && !placed.iter().any(|r| overlaps(r, &rect)) {
                    placed.push(rect);
                    return Some((lx, ly));
                }
            }
            None
        })
        .collect()
}

/// Legend entry `row`: a short line in the series' style and its name.
fn legend(
    pixmap: &mut Pixmap,
    axes: &Axes,
    row: usize,
    name: &str,
    color: Color,
    dashed: bool,
    width: f32,
) {
    let mut paint = Paint::default();
    paint.set_color(color);
    paint.anti_alias = true;
    let stroke = Stroke {
        width,
        dash: if dashed {
            StrokeDash::new(vec![6.0, 4.0], 0.0)
        } else {
            None
        },
        ..Stroke::default()
    };
    let ly = axes.area.1 + 4.0 + row as f32 * 14.0;
    let lx = axes.area.2 + 16.0;
    let mut pb = PathBuilder::new();
    pb.move_to(lx, ly + 4.0);
    pb.line_to(lx + 24.0, ly + 4.0);
    if let Some(path) = pb.finish() {
        pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }
    text::draw(pixmap, name, lx + 30.0, ly, 1, Color::BLACK);
}

/// The decade grid lines and their 2 and 5 multiples, with the decades' labels.
fn draw_grid(pixmap: &mut Pixmap, axes: &Axes) {
    let area = axes.area;
    let mut grid = Paint::default();
    grid.set_color_rgba8(220, 220, 220, 255);
    let mut minor = Paint::default();
    minor.set_color_rgba8(240, 240, 240, 255);
    let (x_lo, x_hi) = axes.x;
    for e in x_lo..=x_hi {
        for (m, paint) in [(1.0, &grid), (2.0, &minor), (5.0, &minor)] {
            let x = m * 10f64.powi(e);
            if e < x_hi || m == 1.0 {
                line(pixmap, (axes.px(x), area.1), (axes.px(x), area.3), paint);
            }
        }
        let label = decade_label(e);
        let lx = axes.px(10f64.powi(e)) - text::width(&label, 1) as f32 / 2.0;
        text::draw(pixmap, &label, lx, area.3 + 6.0, 1, Color::BLACK);
    }
    let (y_lo, y_hi) = axes.y;
    for e in y_lo..=y_hi {
        for (m, paint) in [(1.0, &grid), (2.0, &minor), (5.0, &minor)] {
            let y = m * 10f64.powi(e);
            if e < y_hi || m == 1.0 {
                line(pixmap, (area.0, axes.py(y)), (area.2, axes.py(y)), paint);
            }
        }
        let label = decade_label(e);
        let lx = area.0 - 6.0 - text::width(&label, 1) as f32;
        text::draw(
            pixmap,
            &label,
            lx,
            axes.py(10f64.powi(e)) - 4.0,
            1,
            Color::BLACK,
        );
    }
}

/// The frame of the plotting area, the title and the axis labels.
fn draw_labels(pixmap: &mut Pixmap, axes: &Axes, plot: &Plot) {
    let area = axes.area;
    let black = Color::BLACK;
    let mut axis = Paint::default();
    axis.set_color(black);
    if let Some(frame) = Rect::from_ltrb(area.0, area.1, area.2, area.3) {
        let path = PathBuilder::from_rect(frame);
        pixmap.stroke_path(&path, &axis, &hair(), Transform::identity(), None);
    }
    // The title at double size where it fits the image, else single; never cut at the left.
    let w = pixmap.width() as f32;
    let scale = if text::width(&plot.title, 2) as f32 + 16.0 <= w {
        2
    } else {
        1
    };
    let title_w = text::width(&plot.title, scale) as f32;
    let title_x =
        ((area.0 + area.2) / 2.0 - title_w / 2.0).clamp(8.0, (w - title_w - 8.0).max(8.0));
    text::draw(pixmap, &plot.title, title_x, 6.0, scale, black);
    let xl_x = (area.0 + area.2) / 2.0 - text::width(&plot.x_label, 1) as f32 / 2.0;
    text::draw(pixmap, &plot.x_label, xl_x, area.3 + 26.0, 1, black);
    text::draw(pixmap, &plot.y_label, 8.0, area.1 - 12.0, 1, black);
}

/// Series `i`: its polyline, its labelled points and its legend entry.
fn draw_series(pixmap: &mut Pixmap, axes: &Axes, i: usize, s: &Series) {
    let (color, dashed) = series_style(i);
    let mut paint = Paint::default();
    paint.set_color(color);
    paint.anti_alias = true;
    let stroke = Stroke {
        width: 2.0,
        dash: if dashed {
            StrokeDash::new(vec![6.0, 4.0], 0.0)
        } else {
            None
        },
        ..Stroke::default()
    };
    let visible: Vec<&(f64, f64, String)> = s
        .points
        .iter()
        .filter(|p| p.0 > 0.0 && p.0.is_finite() && p.1.is_finite())
        .collect();
    let mut pb = PathBuilder::new();
    for (j, p) in visible.iter().enumerate() {
        if j == 0 {
            pb.move_to(axes.px(p.0), axes.py(p.1));
        } else {
            pb.line_to(axes.px(p.0), axes.py(p.1));
        }
    }
    if visible.len() > 1
        && let Some(path) = pb.finish()
    {
        pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }
    for p in &visible {
        let (x, y) = (axes.px(p.0), axes.py(p.1));
        if let Some(dot) = PathBuilder::from_circle(x, y, 3.5) {
            pixmap.fill_path(&dot, &paint, FillRule::Winding, Transform::identity(), None);
        }
        text::draw(pixmap, &p.2, x + 5.0, y - 11.0, 1, color);
    }
    legend(pixmap, axes, i, &s.name, color, dashed, 2.0);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The front keeps the points no other beats in both time and error, by increasing time:
    /// of (1, 5), (2, 3), (3, 4), (4, 1) and (2, 6), it is (1, 5), (2, 3), (4, 1).
    #[test]
    fn the_front_is_the_points_nothing_beats() {
        let series = |name: &str, points: &[(f64, f64)]| Series {
            name: name.into(),
            group: "g".into(),
            points: points.iter().map(|&(x, y)| (x, y, String::new())).collect(),
        };
        let front = pareto_front(&[
            series("a", &[(1.0, 5.0), (3.0, 4.0)]),
            series("b", &[(2.0, 3.0), (4.0, 1.0), (2.0, 6.0)]),
        ]);
        let xy: Vec<(f64, f64)> = front.iter().map(|p| (p.0, p.1)).collect();
        assert_eq!(xy, vec![(1.0, 5.0), (2.0, 3.0), (4.0, 1.0)]);
        assert!(front[1].2.starts_with("b"));
    }

    /// Twelve names crowded on one spot all find places, and no two boxes overlap.
    #[test]
    fn front_names_never_overlap() {
        let anchors: Vec<(f32, f32, f32)> = (0..12)
            .map(|i| (400.0 + i as f32, 300.0 + 2.0 * i as f32, 200.0))
            .collect();
        let places = place_names(&anchors, (0.0, 0.0, 1000.0, 800.0));
        let boxes: Vec<(f32, f32, f32, f32)> = places
            .iter()
            .zip(&anchors)
            .map(|(p, a)| {
                let (x, y) = p.expect("there is room for twelve names");
                (x, y, x + a.2, y + NAME_HEIGHT)
            })
            .collect();
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                assert!(
                    a.2 <= b.0 || b.2 <= a.0 || a.3 <= b.1 || b.3 <= a.1,
                    "{a:?} {b:?}"
                );
            }
        }
    }
}
