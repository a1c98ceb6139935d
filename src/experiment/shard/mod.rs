//! Shards of a sweep: shard I of N runs a fixed, balanced slice of the sweep's
//! (condition, replicate) jobs and writes them to a directory of its own (`shard.json`,
//! the shard manifest, and `runs.bin`, its runs); `--resume` finds a directory that
//! already holds the shard. Replicate k of condition c draws only from its own stream, so
//! the shards together hold exactly the runs of the single run, which `experiment::merge`
//! turns back into its output files.
//! May import: everything below `experiment`, and `experiment`'s runner and outputs.

mod manifest;
mod runs;

pub use manifest::{Pinned, ShardManifest, Status, SweepIdentity};
pub use runs::{decode_job, decode_runs, encode_job, encode_runs};

use super::output::{self, Provenance};
use super::{Experiment, RunFailure, Stopped};
use crate::ir::RunResult;
use std::path::{Path, PathBuf};

/// Shard `index` of `count`, counted from 1 as users write it (`--shard 3/8`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

/// The most shards one sweep may be cut into (far more than any cluster's job array).
pub const MAX_SHARDS: u64 = 1_000_000;

/// The flat job indices `first, first + step, ...` (`count` of them). Job `j` is replicate
/// `j % replicates` of condition `j / replicates`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Slice {
    pub first: u64,
    pub step: u64,
    pub count: u64,
}

impl Slice {
    pub fn indices(self) -> impl Iterator<Item = u64> {
        (0..self.count).map(move |i| self.first + i * self.step)
    }
}

impl Shard {
    /// `I/N` with 1 <= I <= N <= [`MAX_SHARDS`].
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("--shard `{text}`: expected I/N, e.g. 3/8 (shard 3 of 8)");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || count > MAX_SHARDS {
            return Err(format!(
                "--shard `{text}`: the number of shards must be between 1 and {MAX_SHARDS}"
            ));
        }
        if index == 0 || index > count {
            return Err(format!(
                "--shard `{text}`: shards are numbered 1 to {count}"
            ));
        }
        Ok(Shard { index, count })
    }

    /// This shard's jobs among `total`: every N-th job from the I-th. Consecutive
    /// replicates of a condition land on different shards, so a slow condition is spread
    /// over all of them, and shard sizes differ by at most one.
    pub fn jobs(self, total: u64) -> Slice {
        let first = self.index - 1;
        let count = if total > first {
            (total - first).div_ceil(self.count)
        } else {
            0
        };
        Slice {
            first,
            step: self.count,
            count,
        }
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Every (condition, replicate) job of the experiment, in flat order.
pub fn total_jobs(x: &Experiment) -> u64 {
    x.conditions.len() as u64 * x.settings.replicates
}

/// A flat job index as (condition, replicate).
pub fn job(x: &Experiment, j: u64) -> (usize, u64) {
    let reps = x.settings.replicates;
    ((j / reps) as usize, j % reps)
}

/// How to run a shard.
pub struct ShardOptions {
    pub threads: usize,
    pub progress: bool,
    /// Skip the shard when `dir` already holds it, verified against its manifest.
    pub resume: bool,
    /// Replace an earlier output directory.
    pub force: bool,
}

/// What running a shard did.
#[derive(Debug, PartialEq, Eq)]
pub enum ShardDone {
    /// Ran this many jobs and wrote them.
    Ran(u64),
    /// `--resume` found the shard complete in its directory.
    AlreadyComplete(u64),
}

/// Why a shard did not complete: a replicate failed (recorded in the directory, so merge
/// names it) or the directory could not be used or written.
#[derive(Debug)]
pub enum ShardError {
    /// The runs stopped (a failed replicate, an interruption, a run not kept).
    Stopped(Stopped),
    Output(String),
}

/// Run shard `shard` of `x` and write it to `dir`. `prov` is the run's provenance and
/// `cwd` the directory it was started in (merge loads the scenario from there). `run`
/// runs the shard's flat jobs (given in order) and returns their runs in that order: the
/// caller decides where finished runs wait (`swarm run` keeps them on disk as they
/// finish, so a failed or interrupted shard loses none of them).
pub fn run_shard(
    x: &Experiment,
    shard: Shard,
    prov: &Provenance,
    dir: &Path,
    opts: &ShardOptions,
    run: impl FnOnce(&[u64]) -> Result<Vec<RunResult>, Stopped>,
) -> Result<ShardDone, ShardError> {
    let cwd = std::env::current_dir().map_err(|e| ShardError::Output(e.to_string()))?;
    let mut m = ShardManifest::new(x, shard, prov, &cwd);
    let dir = match destination(dir, &m, opts).map_err(ShardError::Output)? {
        Destination::Write(dir) => dir,
        Destination::Complete => return Ok(ShardDone::AlreadyComplete(m.jobs.count)),
    };
    let jobs: Vec<u64> = m.jobs.indices().collect();
    match run(&jobs) {
        Ok(runs) => {
            let bytes = encode_runs(&runs);
            m.runs_sha256 = Some(output::sha256(&bytes));
            write_shard(&dir, &m, Some(&bytes)).map_err(ShardError::Output)?;
            Ok(ShardDone::Ran(m.jobs.count))
        }
        Err(stop) => {
            m.status = Status::Failed;
            m.error = Some(stop_text(&stop));
            write_shard(&dir, &m, None).map_err(ShardError::Output)?;
            Err(ShardError::Stopped(stop))
        }
    }
}

/// Why the runs stopped, as the shard manifest and the merge report it.
pub fn stop_text(stop: &Stopped) -> String {
    match stop {
        Stopped::Failed(f) => failure_text(f),
        Stopped::Interrupted(signal) => {
            format!("interrupted (signal {signal}) before every run finished")
        }
        Stopped::Keep(msg) => msg.clone(),
    }
}

/// A failed replicate as the shard log and the merge report it.
pub fn failure_text(f: &RunFailure) -> String {
    format!(
        "run failed in condition {} replicate {}: {}",
        f.condition + 1,
        f.replicate,
        f.error.message
    )
}

enum Destination {
    Write(PathBuf),
    Complete,
}

/// Where the shard goes: with `--resume` a directory holding this very shard, verified,
/// needs no run, and one holding an unfinished or damaged attempt at it is replaced;
/// anything else follows the rules of every `--out` directory.
fn destination(dir: &Path, me: &ShardManifest, opts: &ShardOptions) -> Result<Destination, String> {
    if opts.resume
        && let Ok(found) = ShardManifest::read(dir)
    {
        let same = found.sweep.difference(&me.sweep).is_none() && found.shard == me.shard;
        if same && verify(dir, &found).is_ok() {
            return Ok(Destination::Complete);
        }
        if !same && found.status == Status::Complete && !opts.force {
            return Err(format!(
                "`{}` holds shard {} of another sweep{}; pass --force to replace it",
                dir.display(),
                found.shard,
                found
                    .sweep
                    .difference(&me.sweep)
                    .map(|d| format!(" ({d})"))
                    .unwrap_or_default()
            ));
        }
        return output::check_destination(dir, true).map(Destination::Write);
    }
    output::check_destination(dir, opts.force).map(Destination::Write)
}

fn write_shard(dir: &Path, m: &ShardManifest, runs: Option<&[u8]>) -> Result<(), String> {
    output::write_atomically(dir, |tmp| {
        if let Some(bytes) = runs {
            std::fs::write(tmp.join("runs.bin"), bytes)
                .map_err(|e| format!("cannot write runs.bin: {e}"))?;
        }
        std::fs::write(tmp.join("shard.json"), m.to_json())
            .map_err(|e| format!("cannot write shard.json: {e}"))
    })
}

/// The runs a complete shard directory holds, checked against its manifest: the file's
/// SHA-256 and the number of runs.
pub fn verify(dir: &Path, m: &ShardManifest) -> Result<Vec<crate::ir::RunResult>, String> {
    if m.status == Status::Failed {
        return Err(format!(
            "failed: {}",
            m.error.as_deref().unwrap_or("no reason recorded")
        ));
    }
    let path = dir.join("runs.bin");
    let bytes =
        std::fs::read(&path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let sha = output::sha256(&bytes);
    if m.runs_sha256.as_deref() != Some(sha.as_str()) {
        return Err("runs.bin does not match the SHA-256 its manifest records".into());
    }
    let runs = decode_runs(&bytes)?;
    if runs.len() as u64 != m.jobs.count {
        return Err(format!(
            "runs.bin holds {} runs, the manifest lists {} jobs",
            runs.len(),
            m.jobs.count
        ));
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_are_parsed_with_their_bounds() {
        assert_eq!(Shard::parse("3/8"), Ok(Shard { index: 3, count: 8 }));
        for bad in ["0/8", "9/8", "1/0", "a/2", "3", "1/2000000"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    /// Every job belongs to exactly one shard, whatever the shard count, sizes differ by
    /// at most one, and each condition's replicates are spread evenly.
    #[test]
    fn shards_cover_every_job_once_and_balance_the_conditions() {
        let (conditions, reps) = (5u64, 7u64);
        let total = conditions * reps;
        for n in 1..=total + 3 {
            let mut seen = vec![0u32; total as usize];
            let mut sizes = vec![];
            for i in 1..=n {
                let slice = Shard { index: i, count: n }.jobs(total);
                sizes.push(slice.count);
                let mut per_condition = vec![0u64; conditions as usize];
                for j in slice.indices() {
                    seen[j as usize] += 1;
                    per_condition[(j / reps) as usize] += 1;
                }
                let (lo, hi) = (reps / n, reps.div_ceil(n));
                assert!(per_condition.iter().all(|c| (lo..=hi).contains(c)), "{n}");
            }
            assert!(seen.iter().all(|s| *s == 1), "{n} shards: {seen:?}");
            let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
            assert!(hi - lo <= 1, "{n} shards: {sizes:?}");
        }
    }
}
