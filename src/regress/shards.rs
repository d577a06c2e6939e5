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

/// The file shard `shard` writes in `dir`.
fn shard_path(dir: &Path, shard: Shard) -> PathBuf {
    dir.join(format!(
        "regress-shard-{}-of-{}.json",
        shard.index, shard.count
    ))
}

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
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let path = shard_path(dir, shard);
    crate::output::write_atomic(&path, json.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

/// Joins the shard files found in `dirs` (each holding one or more `regress-shard-*.json`)
/// into one report, ordered as an unsharded run orders it: blessing failures, then each
/// backend's comparisons, case by case. Refuses shards of different runs, and missing or
/// repeated ones. Returns the report and the suite's directory.
pub fn merge(dirs: &[PathBuf]) -> Result<(Report, String), SuiteError> {
    let mut shards: Vec<(PathBuf, ShardFile)> = Vec::new();
    for dir in dirs {
        let entries = std::fs::read_dir(dir)
            .map_err(|e| SuiteError(format!("cannot read {}: {e}", dir.display())))?;
        let mut paths: Vec<PathBuf> = entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.file_name().is_some_and(|n| {
                    let n = n.to_string_lossy();
                    n.starts_with("regress-shard-") && n.ends_with(".json")
                })
            })
            .collect();
        paths.sort();
        for path in paths {
            let bytes = crate::files::read_regular(&path)
                .map_err(|e| SuiteError(format!("cannot read {}: {e}", path.display())))?;
            let file: ShardFile = serde_json::from_slice(&bytes).map_err(|e| {
                SuiteError(format!("{}: not a shard's report: {e}", path.display()))
            })?;
            shards.push((path, file));
        }
    }
    let Some((first_path, first)) = shards.first() else {
        return Err(SuiteError(
            "no regress-shard-*.json in the folders given".into(),
        ));
    };
    let (count, suite, backends) = (first.count, first.suite.clone(), first.backends.clone());
    let mut seen: Vec<Option<PathBuf>> = vec![None; count];
    for (path, s) in &shards {
        if (s.count, &s.suite, &s.backends) != (count, &suite, &backends) {
            return Err(SuiteError(format!(
                "{} and {} are shards of different runs (suite, backends or shard count)",
                first_path.display(),
                path.display()
            )));
        }
        match seen.get_mut(s.index) {
            Some(Some(other)) => {
                return Err(SuiteError(format!(
                    "shard {}/{count} is there twice: {} and {}",
                    s.index,
                    path.display(),
                    other.display()
                )));
            }
            Some(slot) => *slot = Some(path.clone()),
            None => {
                return Err(SuiteError(format!(
                    "{}: shard index out of range",
                    path.display()
                )));
            }
        }
    }
    if let Some(missing) = seen.iter().position(Option::is_none) {
        return Err(SuiteError(format!("shard {missing}/{count} is missing")));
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
