//! Merging shards (`swarm merge`): read the shard directories, check that they belong to
//! one sweep (same tool version, scenario hash, back-end, seed, replicates, `--set`
//! overrides), that none failed and that together they cover every job exactly once,
//! then put their runs back in (condition, replicate) order. The result is the single
//! run's `Results`, so the output files written from it are the single run's, byte for
//! byte.
//! May import: everything below `experiment`, and `experiment`'s shards and outputs.

use super::output::Provenance;
use super::shard::{self, Shard, ShardManifest, SweepIdentity};
use super::{Experiment, Results};
use crate::ir::RunResult;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Shards that passed every check, in shard order, with their runs.
pub struct ShardSet {
    pub shards: Vec<ReadShard>,
}

pub struct ReadShard {
    pub dir: PathBuf,
    pub manifest: ShardManifest,
    pub runs: Vec<RunResult>,
}

/// Everything wrong with a set of shard directories, and the shards to run again.
#[derive(Debug, Default)]
pub struct MergeProblems {
    pub problems: Vec<String>,
    /// Shards missing, failed or damaged: running these (again) completes the sweep.
    pub rerun: Vec<Shard>,
}

/// Read and check the shards in `dirs`. Every problem is reported at once.
pub fn read(dirs: &[PathBuf]) -> Result<ShardSet, MergeProblems> {
    let mut p = MergeProblems::default();
    let mut found: Vec<(PathBuf, ShardManifest)> = vec![];
    for dir in dirs {
        match ShardManifest::read(dir) {
            Ok(m) => found.push((dir.clone(), m)),
            Err(e) => p.problems.push(e),
        }
    }
    let Some((first_dir, first)) = found.first().cloned() else {
        p.problems.push("no shard to merge".into());
        return Err(p);
    };
    let mut refused = vec![];
    found.retain(|(dir, m)| {
        let ok = belongs(dir, m, &first_dir, &first, &mut p);
        if !ok {
            refused.push(m.shard.index);
        }
        ok
    });
    let by_index = unique_indices(found, &mut p);
    let count = first.shard.count;
    if count > shard::MAX_SHARDS || by_index.keys().any(|i| *i == 0 || *i > count) {
        p.problems.push(format!(
            "shard {} (`{}`) has a shard number outside 1 to {} shards",
            first.shard,
            first_dir.display(),
            shard::MAX_SHARDS
        ));
        return Err(p);
    }
    let total = first.sweep.total_jobs();
    let mut shards = vec![];
    let mut missing = vec![];
    for index in 1..=count {
        let me = Shard { index, count };
        let Some((dir, m)) = by_index.get(&index) else {
            // A refused shard was named already; run it again for this sweep.
            if !refused.contains(&index) {
                missing.push(index);
            }
            p.rerun.push(me);
            continue;
        };
        match complete(dir, m, total) {
            Ok(runs) => shards.push(ReadShard {
                dir: dir.clone(),
                manifest: m.clone(),
                runs,
            }),
            Err(e) => {
                p.problems
                    .push(format!("shard {me} (`{}`) {e}", dir.display()));
                p.rerun.push(me);
            }
        }
    }
    if !missing.is_empty() {
        let (n, which) = (missing.len(), ranges(&missing));
        p.problems.push(match n {
            1 => format!("shard {which}/{count} is missing"),
            _ => format!("{n} of the {count} shards are missing: {which}"),
        });
    }
    if p.problems.is_empty() {
        Ok(ShardSet { shards })
    } else {
        Err(p)
    }
}

/// Increasing numbers as SLURM's `--array` writes them: `1-3,7,9-10`.
pub fn ranges(numbers: &[u64]) -> String {
    let mut parts: Vec<String> = vec![];
    let mut i = 0;
    while i < numbers.len() {
        let start = numbers[i];
        while i + 1 < numbers.len() && numbers[i + 1] == numbers[i] + 1 {
            i += 1;
        }
        parts.push(match numbers[i] {
            end if end == start => start.to_string(),
            end => format!("{start}-{end}"),
        });
        i += 1;
    }
    parts.join(",")
}

/// Whether shard `m` in `dir` belongs with the first shard read; records why not.
fn belongs(
    dir: &Path,
    m: &ShardManifest,
    first_dir: &Path,
    first: &ShardManifest,
    p: &mut MergeProblems,
) -> bool {
    let name = |dir: &Path, m: &ShardManifest| format!("shard {} (`{}`)", m.shard, dir.display());
    if let Some(d) = m.sweep.difference(&first.sweep) {
        p.problems.push(format!(
            "{} is from another sweep than {}: {d}",
            name(dir, m),
            name(first_dir, first)
        ));
        return false;
    }
    if m.shard.count != first.shard.count {
        p.problems.push(format!(
            "{} is cut into {} shards, {} into {}: merge shards of one cut",
            name(dir, m),
            m.shard.count,
            name(first_dir, first),
            first.shard.count
        ));
        return false;
    }
    true
}

/// The shards by index; a shard given twice is a problem naming both directories.
fn unique_indices(
    found: Vec<(PathBuf, ShardManifest)>,
    p: &mut MergeProblems,
) -> BTreeMap<u64, (PathBuf, ShardManifest)> {
    let mut by_index: BTreeMap<u64, (PathBuf, ShardManifest)> = BTreeMap::new();
    for (dir, m) in found {
        if let Some((other, _)) = by_index.get(&m.shard.index) {
            let same = std::fs::canonicalize(other).ok() == std::fs::canonicalize(&dir).ok();
            p.problems.push(format!(
                "shard {} is given twice: `{}` and `{}`{}",
                m.shard,
                other.display(),
                dir.display(),
                if same { " (the same directory)" } else { "" }
            ));
            continue;
        }
        by_index.insert(m.shard.index, (dir, m));
    }
    by_index
}

/// A shard's runs, if it completed, covers the jobs its number says and its runs verify.
fn complete(dir: &Path, m: &ShardManifest, total: u64) -> Result<Vec<RunResult>, String> {
    if m.jobs != m.shard.jobs(total) {
        return Err(format!(
            "lists jobs {:?}, not the jobs of shard {} of a {total}-job sweep",
            m.jobs, m.shard
        ));
    }
    shard::verify(dir, m)
}

impl ShardSet {
    /// The sweep every shard belongs to.
    pub fn sweep(&self) -> &SweepIdentity {
        &self.shards[0].manifest.sweep
    }

    /// The first shard's manifest (scenario, directory, sources: the same for all).
    pub fn first(&self) -> &ShardManifest {
        &self.shards[0].manifest
    }

    /// The runs in (condition, replicate) order, once `x` (the scenario prepared again
    /// with the shards' overrides, loaded from sources hashing to `scenario_sha256`) is
    /// checked to be the sweep the shards ran.
    pub fn assemble(self, x: &Experiment, scenario_sha256: &str) -> Result<Results, String> {
        let now = SweepIdentity::of(x, scenario_sha256);
        if let Some(d) = self.sweep().difference(&now) {
            return Err(format!(
                "the scenario as loaded now is not the sweep the shards ran (the shards': {d}); was it edited since?"
            ));
        }
        let reps = x.settings.replicates as usize;
        let mut slots: Vec<Option<RunResult>> = vec![None; x.conditions.len() * reps];
        for s in self.shards {
            for (j, run) in s.manifest.jobs.indices().zip(s.runs) {
                slots[j as usize] = Some(run);
            }
        }
        let mut flat = slots
            .into_iter()
            .map(|r| r.expect("the shards cover every job"));
        let runs = x
            .conditions
            .iter()
            .map(|_| flat.by_ref().take(reps).collect())
            .collect();
        Ok(Results { runs })
    }

    /// The merged output's provenance: the shards' scenario and sources, the merge's own
    /// command, and the most threads a shard ran on.
    pub fn provenance(&self, command: Vec<String>) -> Provenance {
        let m = self.first();
        Provenance {
            scenario: m.scenario.clone(),
            scenario_hash: m.sweep.scenario_sha256.clone(),
            sources: m.sources.clone(),
            command,
            threads: self
                .shards
                .iter()
                .map(|s| s.manifest.threads)
                .max()
                .unwrap_or(1),
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn shard_numbers_are_written_as_ranges() {
        assert_eq!(super::ranges(&[1, 2, 3, 7, 9, 10]), "1-3,7,9-10");
        assert_eq!(super::ranges(&[4]), "4");
        assert_eq!(super::ranges(&[]), "");
    }
}
