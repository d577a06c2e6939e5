//! A sweep run in shards: each shard writes its part of the sweep as JSON, and `merge` joins
//! the parts into the sweep an unsharded run gives, in its order, to write its report from.

use std::path::{Path, PathBuf};

use super::Sweep;
use crate::shard::Shard;

#[derive(serde::Serialize, serde::Deserialize)]
struct ShardFile {
    index: usize,
    count: usize,
    sweep: Sweep,
}

/// Writes shard `shard` of a sweep into `dir` as `sweep-shard-I-of-N.json`; returns its path.
pub fn write_shard(sweep: &Sweep, shard: Shard, dir: &Path) -> Result<PathBuf, String> {
    let file = ShardFile {
        index: shard.index,
        count: shard.count,
        sweep: sweep.clone(),
    };
    let json = serde_json::to_vec(&file).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create `{}`: {e}", dir.display()))?;
    let path = dir.join(format!(
        "sweep-shard-{}-of-{}.json",
        shard.index, shard.count
    ));
    crate::output::write_atomic(&path, &json)
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    Ok(path)
}

/// Joins the `sweep-shard-*.json` files in `dirs` into one sweep, its variants in order.
/// Refuses shards of different sweeps, and missing or repeated shards or variants.
pub fn merge(dirs: &[PathBuf]) -> Result<Sweep, String> {
    let mut files: Vec<(PathBuf, ShardFile)> = Vec::new();
    for dir in dirs {
        let entries =
            std::fs::read_dir(dir).map_err(|e| format!("cannot read `{}`: {e}", dir.display()))?;
        let mut paths: Vec<PathBuf> = entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.file_name().is_some_and(|n| {
                    let n = n.to_string_lossy();
                    n.starts_with("sweep-shard-") && n.ends_with(".json")
                })
            })
            .collect();
        paths.sort();
        for path in paths {
            let bytes = crate::files::read_regular(&path)
                .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
            let file: ShardFile = serde_json::from_slice(&bytes)
                .map_err(|e| format!("`{}`: not a sweep shard: {e}", path.display()))?;
            files.push((path, file));
        }
    }
    let Some((_, first)) = files.first() else {
        return Err("no sweep-shard-*.json in the folders given".into());
    };
    let count = first.count;
    let header = |s: &Sweep| {
        (
            s.scene_name.clone(),
            s.width,
            s.height,
            s.frames,
            s.samples.clone(),
            s.variants,
        )
    };
    let want = header(&first.sweep);
    let mut seen = vec![false; count];
    let mut merged = Sweep {
        outcomes: Vec::new(),
        references_computed: 0,
        ..first.sweep.clone()
    };
    let mut renderers: Vec<String> = Vec::new();
    for (path, f) in files {
        if f.count != count || header(&f.sweep) != want {
            return Err(format!("`{}` is a shard of another sweep", path.display()));
        }
        match seen.get_mut(f.index) {
            Some(true) => return Err(format!("shard {}/{count} is there twice", f.index)),
            Some(slot) => *slot = true,
            None => return Err(format!("`{}`: shard index out of range", path.display())),
        }
        if !renderers.contains(&f.sweep.renderer) {
            renderers.push(f.sweep.renderer.clone());
        }
        merged.references_computed += f.sweep.references_computed;
        merged.outcomes.extend(f.sweep.outcomes);
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        return Err(format!("shard {missing}/{count} is missing"));
    }
    merged.outcomes.sort_by_key(|o| o.variant);
    let complete = merged.outcomes.len() == merged.variants
        && merged
            .outcomes
            .iter()
            .enumerate()
            .all(|(i, o)| o.variant == i);
    if !complete {
        return Err("the shards do not hold each variant once".into());
    }
    merged.renderer = renderers.join(" + ");
    Ok(merged)
}
