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

/// The parts' file names: `sweep-shard-I-of-N.json`.
const PREFIX: &str = "sweep-shard-";

/// Writes shard `shard` of a sweep into `dir` as `sweep-shard-I-of-N.json`; returns its path.
pub fn write_shard(sweep: &Sweep, shard: Shard, dir: &Path) -> Result<PathBuf, String> {
    let file = ShardFile {
        index: shard.index,
        count: shard.count,
        sweep: sweep.clone(),
    };
    let json = serde_json::to_vec(&file).map_err(|e| e.to_string())?;
    crate::shard::write_part(dir, PREFIX, shard, &json)
}

/// Joins the `sweep-shard-*.json` files in `dirs` into one sweep, its variants in order.
/// Refuses shards of different sweeps, and missing or repeated shards or variants.
pub fn merge(dirs: &[PathBuf]) -> Result<Sweep, String> {
    let files = crate::shard::read_parts(
        dirs,
        PREFIX,
        |bytes| {
            serde_json::from_slice::<ShardFile>(bytes)
                .map_err(|e| format!("not a sweep shard: {e}"))
        },
        |f| (f.index, f.count),
    )?;
    let first = &files[0].1;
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
    let mut merged = Sweep {
        outcomes: Vec::new(),
        references_computed: 0,
        ..first.sweep.clone()
    };
    let mut renderers: Vec<String> = Vec::new();
    for (path, f) in files {
        if header(&f.sweep) != want {
            return Err(format!("`{}` is a shard of another sweep", path.display()));
        }
        if !renderers.contains(&f.sweep.renderer) {
            renderers.push(f.sweep.renderer.clone());
        }
        merged.references_computed += f.sweep.references_computed;
        merged.outcomes.extend(f.sweep.outcomes);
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
