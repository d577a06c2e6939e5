//! What a regression run prints: a table of every case, and JUnit XML for CI systems.

use std::fmt::Write as _;

use super::Report;

/// One line per case and backend, with its metrics.
pub fn table(report: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<32} {:<7} {:<6} {:>8} {:>9} {:>8} {:>8} {:>9} {:>7}",
        "case", "backend", "result", "max_abs", "rmse", "over%", "flip", "structure", "seconds"
    );
    for o in &report.outcomes {
        let result = if o.passed() { "pass" } else { "FAIL" };
        match &o.metrics {
            Some(m) => {
                let _ = writeln!(
                    out,
                    "{:<32} {:<7} {:<6} {:>8.4} {:>9.5} {:>8.3} {:>8.5} {:>9.5} {:>7.2}",
                    o.case,
                    o.backend.name(),
                    result,
                    m.max_abs,
                    m.rmse,
                    100.0 * m.over_fraction,
                    m.flip_mean,
                    m.structure,
                    o.seconds
                );
            }
            None => {
                let _ = writeln!(
                    out,
                    "{:<32} {:<7} {:<6} {:>61.2}",
                    o.case,
                    o.backend.name(),
                    result,
                    o.seconds
                );
            }
        }
        if let Some(why) = &o.failure {
            let _ = writeln!(out, "    {why}");
            for p in &o.pictures {
                let _ = writeln!(out, "    wrote {}", p.display());
            }
        }
    }
    let failed = report.outcomes.iter().filter(|o| !o.passed()).count();
    let _ = writeln!(
        out,
        "{} passed, {failed} failed",
        report.outcomes.len() - failed
    );
    out
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A JUnit XML report: one testcase per case and backend.
pub fn junit_xml(report: &Report, suite_name: &str) -> String {
    let failures = report.outcomes.iter().filter(|o| !o.passed()).count();
    let time: f64 = report.outcomes.iter().map(|o| o.seconds).sum();
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<testsuites name=\"sdf-vao regress\" tests=\"{}\" failures=\"{failures}\" time=\"{time:.3}\">",
        report.outcomes.len()
    );
    let _ = writeln!(
        out,
        "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{failures}\" time=\"{time:.3}\">",
        escape(suite_name),
        report.outcomes.len()
    );
    for o in &report.outcomes {
        let _ = write!(
            out,
            "    <testcase classname=\"regress.{}\" name=\"{}\" time=\"{:.3}\"",
            o.backend.name(),
            escape(&o.case),
            o.seconds
        );
        match &o.failure {
            None => out.push_str("/>\n"),
            Some(why) => {
                let _ = writeln!(
                    out,
                    ">\n      <failure message=\"{}\">{}</failure>\n    </testcase>",
                    escape(why),
                    escape(
                        &o.pictures
                            .iter()
                            .map(|p| p.display().to_string())
                            .collect::<Vec<_>>()
                            .join("\n")
                    )
                );
            }
        }
    }
    out.push_str("  </testsuite>\n</testsuites>\n");
    out
}
