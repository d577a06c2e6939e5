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

#[cfg(test)]
mod tests {
    use super::*;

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
