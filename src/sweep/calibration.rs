//! The target-error mode's calibration (docs/speed-accuracy.md, "Target error"): for each
//! target E, what the mode achieved against `exact` (MAE and p99), the pipes it took and its
//! time, beside the cheapest fixed n of the default estimator that reaches the same MAE.

use std::fmt::Write;

use super::{Family, Outcome, Sweep};
use crate::contract::{AoMethod, FreeLength};
use crate::report::plot;
use crate::scene::AoSettings;

/// The families `sweep --calibrate` renders: the default estimator at every n, and the
/// target-error mode at each of [`TARGET_ERRORS`](super::families::TARGET_ERRORS) with the
/// largest n as its cap.
pub fn families(free_length: Option<FreeLength>) -> Vec<Family> {
    let mut default_seen = false;
    super::families(free_length)
        .into_iter()
        .filter(|f| {
            // The model families repeat the default under its own name: keep the first.
            let default =
                is_default_estimator(f, free_length) && !std::mem::replace(&mut default_seen, true);
            f.cap_only || default
        })
        .collect()
}

/// Whether `f` configures the renderer's default volumetric estimator (of `free_length`'s definition,
/// else the default one) with a fixed n.
fn is_default_estimator(f: &Family, free_length: Option<FreeLength>) -> bool {
    if f.method != AoMethod::Volumetric || f.cap_only {
        return false;
    }
    let mut want = AoSettings::default();
    want.free_length = free_length.unwrap_or(want.free_length);
    let mut got = AoSettings::default();
    if f.configure(&mut got).is_err() {
        return false;
    }
    // A model's budget is the same whether named or left to its default.
    for s in [&mut want, &mut got] {
        s.pipe_steps = Some(s.pipe_steps());
    }
    got == want
}

/// One target's row of the calibration table.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub target: f64,
    pub mae: f64,
    pub p99: f64,
    pub pipes_mean: f64,
    pub pipes_max: u32,
    pub ms: f64,
    /// The cheapest fixed n of the default estimator whose MAE is at most `mae`: n, its MAE and
    /// its ms per frame.
    pub fixed: Option<(u32, f64, f64)>,
}

impl Row {
    /// How many times longer the fixed n's frame takes than the target-error frame.
    pub fn speed_up(&self) -> Option<f64> {
        self.fixed.map(|(_, _, ms)| ms / self.ms)
    }
}

/// The calibration rows of `sweep`, in the order of its target errors (empty without any).
pub fn rows(sweep: &Sweep) -> Vec<Row> {
    let fixed: Vec<&Outcome> = sweep
        .outcomes
        .iter()
        .filter(|o| {
            let pipes = o.family.options.iter().find(|(k, _)| k == "pipes");
            let definition =
                pipes.and_then(|(_, v)| FreeLength::ALL.into_iter().find(|d| d.name() == v));
            is_default_estimator(&o.family, definition)
        })
        .collect();
    sweep
        .outcomes
        .iter()
        .filter_map(|o| {
            let target = o
                .family
                .options
                .iter()
                .find(|(k, _)| k == "target_error")?
                .1
                .parse()
                .ok()?;
            let (pipes_mean, pipes_max) = o.pipes_taken?;
            let cheapest = fixed
                .iter()
                .filter(|f| f.radius == o.radius && f.error.mae <= o.error.mae)
                .min_by_key(|f| f.samples)
                .map(|f| (f.samples, f.error.mae, f.ms_per_frame));
            Some(Row {
                target,
                mae: o.error.mae,
                p99: o.error.p99_error,
                pipes_mean,
                pipes_max,
                ms: o.ms_per_frame,
                fixed: cheapest,
            })
        })
        .collect()
}

/// The table of [`rows`] in Markdown, each MAE above E and each p99 above 3E marked ✗.
pub fn markdown(scene: &str, rows: &[Row]) -> String {
    let mut s = format!(
        "## Calibration of the target-error mode: `{scene}`\n\n\
         ![Calibration](calibration.png)\n\n\
         | E | MAE | p99 | mean n | max n | ms | cheapest fixed n with MAE ≤ this | its ms | speed-up |\n\
         | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: |\n"
    );
    for r in rows {
        let mark = |bad: bool| if bad { " ✗" } else { "" };
        let (fixed, its_ms, speed_up) = match (r.fixed, r.speed_up()) {
            (Some((n, mae, ms)), Some(x)) => (
                format!("n = {n} ({mae:.4})"),
                format!("{ms:.1}"),
                format!("{x:.2}"),
            ),
            _ => ("none".into(), "–".into(), "–".into()),
        };
        let _ = writeln!(
            s,
            "| {} | {:.4}{} | {:.3}{} | {:.1} | {} | {:.1} | {fixed} | {its_ms} | {speed_up} |",
            r.target,
            r.mae,
            mark(r.mae > r.target),
            r.p99,
            mark(r.p99 > 3.0 * r.target),
            r.pipes_mean,
            r.pipes_max,
            r.ms,
        );
    }
    s
}

/// Achieved MAE and p99/3 against E, log-log, with the line y = E that both should stay under;
/// the MAE points are labelled with the mean n.
pub fn plot(sweep: &Sweep, rows: &[Row]) -> Result<tiny_skia::Pixmap, String> {
    let series = |name: &str, f: &dyn Fn(&Row) -> (f64, String)| plot::Series {
        name: name.into(),
        group: name.into(),
        points: rows
            .iter()
            .map(|r| {
                let (y, label) = f(r);
                (r.target, y, label)
            })
            .collect(),
    };
    plot::draw(
        &plot::Plot {
            title: format!("{}: target error, achieved and asked", sweep.scene_name),
            x_label: format!("target error E ({}x{})", sweep.width, sweep.height),
            y_label: "error against exact".into(),
            series: vec![
                series("y = E (the target)", &|r| (r.target, String::new())),
                series("MAE (label: mean n)", &|r| {
                    (r.mae, format!("{:.0}", r.pipes_mean))
                }),
                series("p99 / 3", &|r| (r.p99 / 3.0, String::new())),
            ],
            y_floor: 1e-4,
            front: false,
        },
        1000,
        560,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The calibration renders the default estimator once at every n, and each target once.
    #[test]
    fn calibration_families_are_the_default_and_the_targets() {
        for free_length in [None, Some(FreeLength::Volume)] {
            let f = families(free_length);
            let targets = f.iter().filter(|f| f.cap_only).count();
            assert_eq!(targets, super::super::families::TARGET_ERRORS.len());
            assert_eq!(f.len(), targets + 1, "{f:?}");
            let mut s = AoSettings::default();
            f[0].configure(&mut s)
                .expect("the sweep's families configure");
            assert_eq!(
                (s.method, s.pipe_model),
                (AoMethod::Volumetric, AoSettings::default().pipe_model)
            );
            assert_eq!(
                s.free_length,
                free_length.unwrap_or(AoSettings::default().free_length)
            );
        }
    }
}
