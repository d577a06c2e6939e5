//! A suite run in shards: each shard writes its outcomes as JSON beside its failure pictures,
//! and `merge` joins the shards' files into the report the unsharded run gives, in its order.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Backend, Outcome, Report, Suite, SuiteError};
use crate::shard::Shard;

/// What one shard ran and found.
#[derive(Serialize, Deserialize)]
struct ShardFile {
    index: usize,
    count: usize,
    /// The suite's directory, as given.
    suite: String,
    backends: Vec<Backend>,
    outcomes: Vec<Outcome>,
    /// The goldens blessed: case index, name and status.
    blessed: Vec<(usize, String, String)>,
    skipped: Vec<(Backend, String)>,
}

/// The parts' file names: `regress-shard-I-of-N.json`.
const PREFIX: &str = "regress-shard-";

/// Writes `report`, of `suite` (shard `shard` of a suite) run on `backends`, into `dir`;
/// returns the file's path.
pub fn write_shard(
    report: &Report,
    suite: &Suite,
    shard: Shard,
    backends: &[Backend],
    dir: &Path,
) -> Result<PathBuf, String> {
    let index_of = |name: &str| {
        suite
            .cases
            .iter()
            .find(|c| c.name == name)
            .map_or(0, |c| c.index)
    };
    let file = ShardFile {
        index: shard.index,
        count: shard.count,
        suite: suite.dir.display().to_string(),
        backends: backends.to_vec(),
        outcomes: report.outcomes.clone(),
        blessed: report
            .blessed
            .iter()
            .map(|(n, s)| (index_of(n), n.clone(), s.to_string()))
            .collect(),
        skipped: report.skipped.clone(),
    };
    let json = serde_json::to_string_pretty(&file).map_err(|e| e.to_string())?;
    crate::shard::write_part(dir, PREFIX, shard, json.as_bytes())
}

/// Joins the shard files found in `dirs` (each holding one or more `regress-shard-*.json`)
/// into one report, ordered as an unsharded run orders it: blessing failures, then each
/// backend's comparisons, case by case. Refuses shards of different runs, and missing or
/// repeated ones. Returns the report and the suite's directory.
pub fn merge(dirs: &[PathBuf]) -> Result<(Report, String), SuiteError> {
    let shards = crate::shard::read_parts(
        dirs,
        PREFIX,
        |bytes| {
            serde_json::from_slice::<ShardFile>(bytes)
                .map_err(|e| format!("not a shard's report: {e}"))
        },
        |s| (s.index, s.count),
    )
    .map_err(SuiteError)?;
    let (first_path, first) = &shards[0];
    let (suite, backends) = (first.suite.clone(), first.backends.clone());
    for (path, s) in &shards {
        if (&s.suite, &s.backends) != (&suite, &backends) {
            return Err(SuiteError(format!(
                "{} and {} are shards of different runs (suite or backends)",
                first_path.display(),
                path.display()
            )));
        }
    }
    let rank = |o: &Outcome| {
        let b = backends
            .iter()
            .position(|&b| b == o.backend)
            .unwrap_or(backends.len());
        (!o.blessing, b, o.index)
    };
    let mut report = Report::default();
    let mut blessed = Vec::new();
    for (_, s) in shards {
        report.outcomes.extend(s.outcomes);
        blessed.extend(s.blessed);
        for skip in s.skipped {
            if !report.skipped.iter().any(|(b, _)| *b == skip.0) {
                report.skipped.push(skip);
            }
        }
    }
    report.outcomes.sort_by_key(rank);
    blessed.sort();
    report.blessed = blessed
        .into_iter()
        .map(|(_, name, status)| (name, blessing_status(&status)))
        .collect();
    Ok((report, suite))
}

/// The blessing statuses `run` reports.
fn blessing_status(s: &str) -> &'static str {
    match s {
        "new" => "new",
        "changed" => "changed",
        _ => "unreadable, rewritten",
    }
}
