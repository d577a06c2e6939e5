//! Batch work spread over machines: shard `index` of `count` takes a deterministic, balanced
//! slice of the items, so that a CI matrix, a Kubernetes indexed Job or a Slurm job array can
//! each run one and `regress merge` / `sweep merge` join what they wrote.

/// Shard `index` (from 0) of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// The whole of the work.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// `I/N`, with I in 0..N.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}` is not a shard: write I/N, I from 0 to N - 1"))?;
        let number = |v: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| format!("`{v}` in the shard `{s}` is not a whole number"))
        };
        Shard::new(number(i)?, number(n)?)
    }

    pub fn new(index: usize, count: usize) -> Result<Shard, String> {
        if count == 0 || index >= count {
            return Err(format!(
                "shard {index}/{count}: the index must be in 0..{count}, and the count at least 1"
            ));
        }
        Ok(Shard { index, count })
    }

    /// The shard the environment names, tried in this order:
    /// - `SDF_VAO_SHARD=I/N` (set it from a CI matrix);
    /// - a Slurm job array: `SLURM_ARRAY_TASK_ID` less `SLURM_ARRAY_TASK_MIN` (0 if unset) of
    ///   `SLURM_ARRAY_TASK_COUNT`;
    /// - a Kubernetes indexed Job: `JOB_COMPLETION_INDEX` of `SDF_VAO_SHARD_COUNT` (the Job's
    ///   `completions`, which Kubernetes does not pass on by itself).
    pub fn from_env(var: impl Fn(&str) -> Option<String>) -> Result<Shard, String> {
        let number = |name: &str| -> Result<Option<usize>, String> {
            match var(name) {
                None => Ok(None),
                Some(v) => v
                    .trim()
                    .parse()
                    .map(Some)
                    .map_err(|_| format!("{name}=`{v}` is not a whole number")),
            }
        };
        if let Some(s) = var("SDF_VAO_SHARD") {
            return Shard::parse(&s).map_err(|e| format!("SDF_VAO_SHARD: {e}"));
        }
        if let (Some(id), Some(count)) = (
            number("SLURM_ARRAY_TASK_ID")?,
            number("SLURM_ARRAY_TASK_COUNT")?,
        ) {
            let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let index = id.checked_sub(min).ok_or_else(|| {
                format!("SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}")
            })?;
            return Shard::new(index, count);
        }
        if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            let count = number("SDF_VAO_SHARD_COUNT")?.ok_or(
                "JOB_COMPLETION_INDEX is set, but SDF_VAO_SHARD_COUNT (the Job's completions) is not",
            )?;
            return Shard::new(index, count);
        }
        Err("no shard in the environment: set SDF_VAO_SHARD=I/N, run in a Slurm array, or set JOB_COMPLETION_INDEX and SDF_VAO_SHARD_COUNT".into())
    }

    /// The items of this shard, in increasing order, for items of the given costs: the
    /// largest first, each to the shard with the least work so far (lowest index on a tie),
    /// so that every shard computes the same split without talking to the others.
    pub fn pick(&self, costs: &[f64]) -> Vec<usize> {
        let mut order: Vec<usize> = (0..costs.len()).collect();
        order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]).then(a.cmp(&b)));
        let mut load = vec![0.0f64; self.count];
        let mut mine = Vec::new();
        for i in order {
            let (shard, _) = load
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |best, (s, &l)| if l < best.1 { (s, l) } else { best },
                );
            load[shard] += costs[i].max(0.0);
            if shard == self.index {
                mine.push(i);
            }
        }
        mine.sort_unstable();
        mine
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The file of shard `shard`'s part of a run, `{prefix}I-of-N.json` in `dir`.
pub fn part_path(dir: &std::path::Path, prefix: &str, shard: Shard) -> std::path::PathBuf {
    dir.join(format!("{prefix}{}-of-{}.json", shard.index, shard.count))
}

/// Writes shard `shard`'s part `bytes` into `dir` (created if need be), whole or not at all;
/// returns its path.
pub fn write_part(
    dir: &std::path::Path,
    prefix: &str,
    shard: Shard,
    bytes: &[u8],
) -> Result<std::path::PathBuf, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create `{}`: {e}", dir.display()))?;
    let path = part_path(dir, prefix, shard);
    crate::output::write_atomic(&path, bytes)
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    Ok(path)
}

/// The parts `{prefix}*.json` in `dirs` (sorted within each folder), each read by `parse`,
/// whose shards (`shard_of`: index and count) are those of one run, each once: refused if
/// there are none, if the counts differ, or if a shard is out of range, repeated or missing.
pub fn read_parts<T>(
    dirs: &[std::path::PathBuf],
    prefix: &str,
    parse: impl Fn(&[u8]) -> Result<T, String>,
    shard_of: impl Fn(&T) -> (usize, usize),
) -> Result<Vec<(std::path::PathBuf, T)>, String> {
    let mut parts = Vec::new();
    for dir in dirs {
        let entries =
            std::fs::read_dir(dir).map_err(|e| format!("cannot read `{}`: {e}", dir.display()))?;
        let mut paths: Vec<std::path::PathBuf> = entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.file_name().is_some_and(|n| {
                    let n = n.to_string_lossy();
                    n.starts_with(prefix) && n.ends_with(".json")
                })
            })
            .collect();
        paths.sort();
        for path in paths {
            let bytes = crate::files::read_regular(&path)
                .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
            let part = parse(&bytes).map_err(|e| format!("`{}`: {e}", path.display()))?;
            parts.push((path, part));
        }
    }
    let Some((first_path, first)) = parts.first() else {
        return Err(format!("no {prefix}*.json in the folders given"));
    };
    let count = shard_of(first).1;
    let mut seen: Vec<Option<&std::path::Path>> = vec![None; count];
    for (path, part) in &parts {
        let (index, n) = shard_of(part);
        if n != count {
            return Err(format!(
                "`{}` and `{}` are shards of runs of {count} and {n} shards",
                first_path.display(),
                path.display()
            ));
        }
        match seen.get_mut(index) {
            Some(Some(other)) => {
                return Err(format!(
                    "shard {index}/{count} is there twice: `{}` and `{}`",
                    path.display(),
                    other.display()
                ));
            }
            Some(slot) => *slot = Some(path),
            None => return Err(format!("`{}`: shard index out of range", path.display())),
        }
    }
    if let Some(missing) = seen.iter().position(Option::is_none) {
        return Err(format!("shard {missing}/{count} is missing"));
    }
    Ok(parts)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Parts are refused when a shard is missing, repeated, out of range or of another count,
    /// and read in order when each of one run's shards is there once.
    #[test]
    fn parts_cover_each_shard_once() {
        let dir = std::env::temp_dir().join(format!("sdf-vao-parts-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let (a, b) = (dir.join("a"), dir.join("b"));
        let write = |d: &std::path::Path, i: usize, n: usize| {
            write_part(
                d,
                "p-",
                Shard { index: i, count: n },
                format!("{i} {n}").as_bytes(),
            )
            .unwrap()
        };
        let read = |dirs: &[std::path::PathBuf]| {
            read_parts(
                dirs,
                "p-",
                |b| {
                    let t = String::from_utf8_lossy(b).into_owned();
                    let (i, n) = t.split_once(' ').ok_or("no space")?;
                    Ok((i.parse::<usize>().unwrap(), n.parse::<usize>().unwrap()))
                },
                |&p| p,
            )
        };
        write(&a, 0, 3);
        write(&b, 2, 3);
        let dirs = [a.clone(), b.clone()];
        assert!(read(&dirs).unwrap_err().contains("shard 1/3 is missing"));
        write(&a, 1, 3);
        let parts = read(&dirs).unwrap();
        let shards: Vec<_> = parts.iter().map(|(_, p)| *p).collect();
        assert_eq!(shards, [(0, 3), (1, 3), (2, 3)]);
        write(&b, 1, 3);
        assert!(read(&dirs).unwrap_err().contains("there twice"));
        std::fs::remove_file(part_path(&b, "p-", Shard { index: 1, count: 3 })).unwrap();
        write(&b, 0, 2);
        assert!(read(&dirs).unwrap_err().contains("runs of 3 and 2 shards"));
        assert!(read(&[dir.join("none")]).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The shards of any count partition the items: each item in exactly one, and the
    /// largest shard's work within the largest item of the mean (the greedy bound).
    #[test]
    fn shards_partition_the_items_and_balance_them() {
        let costs: Vec<f64> = (0..37).map(|i| ((i * 7919) % 23 + 1) as f64).collect();
        for count in 1..=6 {
            let mut seen = vec![0; costs.len()];
            let mut loads = Vec::new();
            for index in 0..count {
                let items = Shard { index, count }.pick(&costs);
                items.iter().for_each(|&i| seen[i] += 1);
                loads.push(items.iter().map(|&i| costs[i]).sum::<f64>());
            }
            assert!(seen.iter().all(|&n| n == 1), "count {count}: {seen:?}");
            let mean = costs.iter().sum::<f64>() / count as f64;
            let most = loads.iter().cloned().fold(0.0, f64::max);
            assert!(most <= mean + 23.0, "count {count}: {loads:?}");
        }
    }

    #[test]
    fn shards_come_from_flags_and_the_environment() {
        assert_eq!(Shard::parse("2/3"), Ok(Shard { index: 2, count: 3 }));
        assert!(Shard::parse("3/3").is_err() && Shard::parse("0/0").is_err());
        assert!(Shard::parse("1").is_err() && Shard::parse("a/2").is_err());
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        assert_eq!(
            Shard::from_env(env(&[("SDF_VAO_SHARD", "1/4")])),
            Ok(Shard { index: 1, count: 4 })
        );
        assert_eq!(
            Shard::from_env(env(&[
                ("SLURM_ARRAY_TASK_ID", "3"),
                ("SLURM_ARRAY_TASK_MIN", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "3")
            ])),
            Ok(Shard { index: 2, count: 3 })
        );
        assert_eq!(
            Shard::from_env(env(&[
                ("JOB_COMPLETION_INDEX", "0"),
                ("SDF_VAO_SHARD_COUNT", "2")
            ])),
            Ok(Shard { index: 0, count: 2 })
        );
        assert!(Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "0")])).is_err());
        assert!(Shard::from_env(env(&[])).is_err());
    }
}
