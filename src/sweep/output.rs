//! What a sweep writes: `results.csv`, the Markdown report, the Pareto plots, the contact
//! sheet and, with target-error variants, the calibration.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{Outcome, Sweep, calibration};
use crate::report::{self, grid, plot};

/// The columns of `results.csv`, in order.
pub const CSV_COLUMNS: [&str; 22] = [
    "method",
    "samples",
    "radius",
    "options",
    "mae",
    "rmse",
    "max_error",
    "p99_error",
    "psnr",
    "flip",
    "structure",
    "ms_per_frame",
    "sdf_evals_per_pixel",
    "reference",
    "pixels",
    "raytraced_mae",
    "raytraced_rmse",
    "raytraced_p99",
    "raytraced_flip",
    "raytraced_structure",
    "pipes_mean",
    "pipes_max",
];

impl Sweep {
    /// One row per variant. `samples` is the method's own count where n does not apply.
    pub fn csv(&self) -> String {
        let mut s = CSV_COLUMNS.join(",");
        s.push('\n');
        for o in &self.outcomes {
            let samples = if o.family.uses_samples { o.samples } else { 5 };
            let _ = writeln!(
                s,
                "{},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.3},{:.6},{:.6},{:.4},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{},{}",
                o.family.method.name(),
                samples,
                o.radius,
                o.family.options_text().replace(", ", ";"),
                o.error.mae,
                o.error.rmse,
                o.error.max_error,
                o.error.p99_error,
                o.error.psnr,
                o.error.flip,
                o.error.structure,
                o.ms_per_frame,
                o.sdf_evals_per_pixel
                    .map_or(String::new(), |e| format!("{e:.2}")),
                o.reference,
                o.error.pixels,
                o.physical_error.mae,
                o.physical_error.rmse,
                o.physical_error.p99_error,
                o.physical_error.flip,
                o.physical_error.structure,
                o.pipes_taken
                    .map_or(String::new(), |p| format!("{:.2}", p.0)),
                o.pipes_taken.map_or(String::new(), |p| p.1.to_string())
            );
        }
        s
    }

    /// The Markdown report: settings, the table, and the pictures.
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "# Sweep of `{}`\n\n{}x{} pixels, {} variants on {}; time is the median of {} frame(s).\n\
             Errors are in AO units over the pixels the variant and its reference hit on the same surface.\n\
             Each variant is scored against its own reference (`exact` of its definition, or `raytraced` with its membership)\n\
             and against the physical target, ray-traced obscurance with the cubic membership (the `raytraced` columns).\n\
             `sdf_evals_per_pixel` counts the AO pass's distance evaluations per shaded pixel (on the CPU mirror).\n             FLIP is NVIDIA's perceptual difference of the AO-only pictures; structure is the 99th percentile of the error\n             after a Gaussian blur of σ = 2 pixels, which keeps an imprint of the sample set and averages noise out.\n\n",
            self.scene_name,
            self.width,
            self.height,
            self.outcomes.len(),
            self.renderer,
            self.frames
        );
        s.push_str("![Pareto plot against each variant's own reference](pareto.png)\n\n![FLIP against each variant's own reference](pareto_flip.png)\n\n![Structure against each variant's own reference](pareto_structure.png)\n\n![Pareto plot against ray-traced AO](pareto_raytraced.png)\n\n![Contact sheet](grid.png)\n\n");
        s.push_str("| method | options | n | R | MAE | FLIP | structure | RMSE | max | p99 | PSNR dB | ms/frame | SDF evals/px | reference | MAE vs raytraced | FLIP vs raytraced | structure vs raytraced |\n");
        s.push_str(
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|\n",
        );
        for o in &self.outcomes {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.3} | {:.3} | {:.1} | {:.2} | {} | {} | {:.4} | {:.4} | {:.4} |",
                o.family.method.name(),
                if o.family.options.is_empty() {
                    "–".to_string()
                } else {
                    o.family.options_text()
                },
                if o.family.uses_samples {
                    o.samples.to_string()
                } else {
                    "5 taps".into()
                },
                o.radius,
                o.error.mae,
                o.error.flip,
                o.error.structure,
                o.error.rmse,
                o.error.max_error,
                o.error.p99_error,
                o.error.psnr,
                o.ms_per_frame,
                o.sdf_evals_per_pixel
                    .map_or("–".into(), |e| format!("{e:.1}")),
                o.reference,
                o.physical_error.mae,
                o.physical_error.flip,
                o.physical_error.structure
            );
        }
        s
    }

    /// Series label: the family, with R when the sweep has several radii.
    fn series_label(&self, o: &Outcome) -> String {
        let radii: Vec<f64> = {
            let mut r: Vec<f64> = self.outcomes.iter().map(|o| o.radius).collect();
            r.sort_by(f64::total_cmp);
            r.dedup();
            r
        };
        // An option every family of the method shares (the sweep's `--pipes`) says nothing.
        let shared = |key: &str, value: &str| {
            self.outcomes
                .iter()
                .filter(|p| p.family.method == o.family.method)
                .all(|p| p.family.options.iter().any(|(k, v)| k == key && v == value))
        };
        let options: Vec<String> = o
            .family
            .options
            .iter()
            .filter(|(k, v)| !shared(k, v))
            .map(|(k, v)| plot_option(k, v))
            .collect();
        let mut label = o.family.method.name().to_string();
        if !options.is_empty() {
            label = format!("{label} ({})", options.join(", "));
        }
        if radii.len() > 1 {
            format!("{label} R={}", o.radius)
        } else {
            label
        }
    }

    /// An error figure against time per frame, one faint line per family (and radius), the
    /// Pareto front bold and named: against each variant's own reference, or (`physical`)
    /// against ray-traced AO.
    pub fn pareto(&self, figure: Figure, physical: bool) -> Result<tiny_skia::Pixmap, String> {
        let mut series: Vec<plot::Series> = Vec::new();
        for o in &self.outcomes {
            let error = if physical {
                &o.physical_error
            } else {
                &o.error
            };
            let name = self.series_label(o);
            let label = if o.family.uses_samples {
                format!("n={}", o.samples)
            } else {
                "5 taps".to_string()
            };
            let point = (o.ms_per_frame, figure.of(error), label);
            match series.iter_mut().find(|s| s.name == name) {
                Some(s) => s.points.push(point),
                None => series.push(plot::Series {
                    name,
                    group: o.family.group().to_string(),
                    points: vec![point],
                }),
            }
        }
        let against = if physical {
            "ray-traced AO (cubic)"
        } else {
            "each reference"
        };
        plot::draw(
            &plot::Plot {
                title: format!(
                    "{}: {} against {against}, and time",
                    self.scene_name,
                    figure.name()
                ),
                x_label: format!(
                    "ms per frame ({}x{}, {})",
                    self.width, self.height, self.renderer
                ),
                y_label: format!("{} vs {against}", figure.name()),
                series,
                y_floor: 1e-5,
                front: true,
            },
            1400,
            800,
        )
    }

    /// The contact sheet: a row per family (and radius), a column per n.
    pub fn grid(&self) -> Result<tiny_skia::Pixmap, String> {
        let columns: Vec<String> = self.samples.iter().map(|n| format!("n = {n}")).collect();
        let mut rows: Vec<grid::Row> = Vec::new();
        for o in &self.outcomes {
            let title = self.series_label(o);
            // A family without n sits in the column of the count nearest its taps.
            let column = if o.family.uses_samples {
                self.samples.iter().position(|&n| n == o.samples)
            } else {
                (0..self.samples.len()).min_by_key(|&i| self.samples[i].abs_diff(5))
            };
            let cell = grid::Cell {
                width: self.width,
                height: self.height,
                ao: o.ao.clone(),
                error: o.abs_error.clone(),
                caption: format!("MAE {:.4}", o.error.mae),
                scale: None,
            };
            let index = match rows.iter().position(|r| r.title == title) {
                Some(i) => i,
                None => {
                    rows.push(grid::Row {
                        title,
                        cells: vec![None; columns.len()],
                    });
                    rows.len() - 1
                }
            };
            if let Some(c) = column {
                rows[index].cells[c] = Some(cell);
            }
            // The target-error mode's n-map, white at the cap, in the row's first empty cell.
            if let (Some(map), Some((mean, max))) = (&o.pipe_map, o.pipes_taken) {
                if let Some(free) = rows[index].cells.iter().position(Option::is_none) {
                    rows[index].cells[free] = Some(grid::Cell {
                        width: self.width,
                        height: self.height,
                        ao: map.iter().map(|s| s.unwrap_or(0.0)).collect(),
                        error: map.clone(),
                        caption: format!("n {mean:.0}, max {max}"),
                        scale: Some(1.0),
                    });
                }
            }
        }
        grid::draw(&columns, &rows, ERROR_SCALE)
    }

    /// Writes results.csv, report.md, the Pareto plots (MAE, FLIP and structure against each
    /// reference, MAE against ray-traced AO) and grid.png into `dir`, each atomically, and with
    /// target-error variants calibration.md and calibration.png.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, String> {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create `{}`: {e}", dir.display()))?;
        let files: Vec<(&str, Vec<u8>)> = vec![
            ("results.csv", self.csv().into_bytes()),
            ("report.md", self.markdown().into_bytes()),
            (
                "pareto.png",
                report::png_bytes(&self.pareto(Figure::Mae, false)?)?,
            ),
            (
                "pareto_flip.png",
                report::png_bytes(&self.pareto(Figure::Flip, false)?)?,
            ),
            (
                "pareto_structure.png",
                report::png_bytes(&self.pareto(Figure::Structure, false)?)?,
            ),
            (
                "pareto_raytraced.png",
                report::png_bytes(&self.pareto(Figure::Mae, true)?)?,
            ),
            ("grid.png", report::png_bytes(&self.grid()?)?),
        ];
        let mut files = files;
        let rows = calibration::rows(self);
        if !rows.is_empty() {
            files.push((
                "calibration.md",
                calibration::markdown(&self.scene_name, &rows).into_bytes(),
            ));
            files.push((
                "calibration.png",
                report::png_bytes(&calibration::plot(self, &rows)?)?,
            ));
        }
        let mut written = Vec::new();
        for (name, bytes) in files {
            let path = dir.join(name);
            crate::output::write_atomic(&path, &bytes)
                .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
            written.push(path);
        }
        Ok(written)
    }
}

/// Which error figure a Pareto plot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Figure {
    Mae,
    Flip,
    Structure,
}

impl Figure {
    pub fn name(self) -> &'static str {
        match self {
            Figure::Mae => "MAE",
            Figure::Flip => "FLIP",
            Figure::Structure => "structure",
        }
    }

    fn of(self, e: &super::AoError) -> f64 {
        match self {
            Figure::Mae => e.mae,
            Figure::Flip => e.flip,
            Figure::Structure => e.structure,
        }
    }
}

/// The error drawn brightest in the contact sheet's heat maps.
pub const ERROR_SCALE: f32 = 0.25;

/// An option as the plots name it: the pattern and the filter by their values alone, which
/// are distinct ("one set", "per_pixel", "tile4"; "no filter", "edge_aware", "box4"), the
/// sample set as "… set"; every other as key=value.
fn plot_option(key: &str, value: &str) -> String {
    match (key, value) {
        ("decorrelation", "none") => "one set".into(),
        ("denoise", "none") => "no filter".into(),
        ("decorrelation" | "denoise", v) => v.into(),
        ("sample_set", v) => format!("{v} set"),
        (k, v) => format!("{k}={v}"),
    }
}
