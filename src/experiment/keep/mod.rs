//! The runs of `swarm run FILE --out DIR`, kept on disk as they finish, in the hidden
//! sibling `.DIR.runs/`: `sweep.json` (the sweep they belong to, `shard::SweepIdentity`,
//! and why the last attempt stopped) and `runs.log` (one record per finished run, see
//! `log`). The folder outlives a failed or interrupted run, so `--resume` runs only the
//! jobs it lacks; it is removed once DIR is written. Each job draws only from its own
//! stream and its run is kept bit for bit, so the output of a resumed run is the output
//! of an uninterrupted one, byte for byte.
//! May import: everything below `experiment`, and `experiment`'s runner, shards and outputs.

mod log;

use super::output::{self, Provenance};
use super::shard::{self, SweepIdentity};
use super::{Experiment, Results};
use crate::ir::RunResult;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// `sweep.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct KeptManifest {
    tool: String,
    sweep: SweepIdentity,
    /// The scenario as the command named it, and the command.
    scenario: String,
    command: Vec<String>,
    /// Why the last attempt stopped, if it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    stopped: Option<String>,
}

const MANIFEST: &str = "sweep.json";

/// What `swarm run` asked for the kept runs of an earlier attempt.
#[derive(Clone, Copy, Debug)]
pub struct KeepOptions {
    /// Continue the runs kept for this sweep.
    pub resume: bool,
    /// Discard kept runs not resumed (of another sweep, or without `resume`).
    pub force: bool,
}

/// The kept runs of one output directory, open for more.
#[derive(Debug)]
pub struct KeptRuns {
    folder: PathBuf,
    manifest: KeptManifest,
    log: Mutex<std::fs::File>,
    /// Whether flat job j had a kept run when the folder was opened (job j is replicate
    /// j % R of condition j / R).
    kept: Vec<bool>,
    /// Runs kept since.
    added: AtomicU64,
}

/// The folder that keeps the finished runs of `out` (absolute, normalised).
pub fn folder_of(out: &Path) -> PathBuf {
    output::sibling(out, "runs")
}

impl KeptRuns {
    /// The kept runs of `out` for the sweep `x`: those an earlier attempt kept, when
    /// resuming it, or none (a new folder). Refuses, saying why and what to pass, kept
    /// runs of another sweep or, without `resume`, of this one, unless `force` (then they
    /// are discarded).
    pub fn open(
        out: &Path,
        x: &Experiment,
        prov: &Provenance,
        opts: KeepOptions,
    ) -> Result<KeptRuns, String> {
        let folder = folder_of(out);
        let me = KeptManifest {
            tool: "swarmlang".into(),
            sweep: SweepIdentity::of(x, &prov.scenario_hash),
            scenario: prov.scenario.clone(),
            command: prov.command.clone(),
            stopped: None,
        };
        let mut found = Scan {
            kept: vec![false; shard::total_jobs(x) as usize],
            intact: 0,
        };
        if folder.exists() {
            match earlier(&folder, &me, x, opts)? {
                Some(scan) => found = scan,
                None => discard(&folder)?,
            }
        }
        std::fs::create_dir_all(&folder)
            .map_err(|e| format!("cannot create `{}`: {e}", folder.display()))?;
        write_manifest(&folder, &me)?;
        let log = log::open_for_append(&folder.join(log::FILE), found.intact)?;
        Ok(KeptRuns {
            folder,
            manifest: me,
            log: Mutex::new(log),
            kept: found.kept,
            added: AtomicU64::new(0),
        })
    }

    /// Where the runs are kept.
    pub fn folder(&self) -> &Path {
        &self.folder
    }

    /// How many of the sweep's jobs had a kept run when the folder was opened.
    pub fn resumed(&self) -> u64 {
        self.kept.iter().filter(|k| **k).count() as u64
    }

    /// How many of the sweep's jobs have a kept run now.
    pub fn count(&self) -> u64 {
        self.resumed() + self.added.load(Ordering::SeqCst)
    }

    /// The jobs that had no kept run when the folder was opened, in flat order.
    pub fn missing(&self, x: &Experiment) -> Vec<(usize, u64)> {
        (0..self.kept.len() as u64)
            .filter(|j| !self.kept[*j as usize])
            .map(|j| shard::job(x, j))
            .collect()
    }

    /// Whether flat job `j` had a kept run when the folder was opened.
    pub fn has(&self, j: u64) -> bool {
        self.kept.get(j as usize).copied().unwrap_or(false)
    }

    /// The runs of the flat jobs `jobs`, in that order, read back from the log once each
    /// is kept (a shard's runs).
    pub fn runs_of(&self, x: &Experiment, jobs: &[u64]) -> Result<Vec<RunResult>, String> {
        let mut slots: Vec<Option<RunResult>> = vec![None; self.kept.len()];
        read_kept(&self.folder, x, |j, run| {
            slots[j].get_or_insert(run);
        })?;
        jobs.iter()
            .map(|&j| {
                slots
                    .get_mut(j as usize)
                    .and_then(Option::take)
                    .ok_or_else(|| {
                        let (c, k) = shard::job(x, j);
                        format!(
                            "`{}` lacks replicate {k} of condition {} that it had kept",
                            self.folder.display(),
                            c + 1
                        )
                    })
            })
            .collect()
    }

    /// Keep replicate `k` of condition `c` (called from any worker thread).
    pub fn keep(&self, c: usize, k: u64, run: &RunResult) -> Result<(), String> {
        let payload = shard::encode_job(c, k, run);
        let mut log = self
            .log
            .lock()
            .map_err(|_| "a worker panicked".to_string())?;
        log::append(&mut log, &payload).map_err(|e| {
            format!(
                "cannot keep a finished run in `{}`: {e}",
                self.folder.display()
            )
        })?;
        self.added.fetch_add(1, Ordering::SeqCst);
        Ok(())
    }

    /// Record in `sweep.json` why this attempt stopped (for people who look).
    pub fn record_stop(&mut self, why: &str) -> Result<(), String> {
        self.manifest.stopped = Some(why.to_string());
        write_manifest(&self.folder, &self.manifest)
    }

    /// Every run, read back from the log, once every job is kept.
    pub fn results(&self, x: &Experiment) -> Result<Results, String> {
        let reps = x.settings.replicates as usize;
        let mut slots: Vec<Option<RunResult>> = vec![None; self.kept.len()];
        read_kept(&self.folder, x, |j, run| {
            slots[j].get_or_insert(run);
        })?;
        let mut flat = slots.into_iter();
        let mut runs = Vec::with_capacity(x.conditions.len());
        for c in 0..x.conditions.len() {
            let mine: Option<Vec<RunResult>> = flat.by_ref().take(reps).collect();
            runs.push(mine.ok_or_else(|| {
                format!(
                    "`{}` lacks a run of condition {} that it had kept",
                    self.folder.display(),
                    c + 1
                )
            })?);
        }
        Ok(Results { runs })
    }

    /// Remove the folder: its runs are in the written output now.
    pub fn remove(self) -> Result<(), String> {
        drop(self.log);
        discard(&self.folder)
    }
}

/// What a scan of a kept folder found: which jobs it keeps and where its log's intact
/// part ends.
#[derive(Debug)]
struct Scan {
    kept: Vec<bool>,
    intact: u64,
}

/// The runs kept in `folder` to resume, or None to discard them (or Err: refused).
fn earlier(
    folder: &Path,
    me: &KeptManifest,
    x: &Experiment,
    opts: KeepOptions,
) -> Result<Option<Scan>, String> {
    let found = match read_manifest(folder) {
        Ok(m) => m,
        Err(_) if opts.force => return Ok(None),
        Err(e) => return Err(format!("{e}; pass --force to discard it")),
    };
    let difference = found.sweep.difference(&me.sweep);
    if opts.resume && difference.is_none() {
        return scan(folder, &found, |c, run| within_cap(x, c, run)).map(Some);
    }
    if opts.force {
        return Ok(None);
    }
    let n = scan(folder, &found, |_, _| true).map_or(0, |s| s.kept.iter().filter(|k| **k).count());
    let place = format!(
        "`{}` keeps {n} finished run(s) of `{}`",
        folder.display(),
        found.scenario
    );
    Err(match difference {
        Some(d) if opts.resume => format!(
            "{place} from another sweep than this one (the kept runs': {d}), so they cannot be resumed; resume them with the command that made them (`{}`{}), or pass --force to discard them",
            resume_command(&found.command, None),
            given_cap(&found.command).map_or(String::new(), |cap| format!(
                "; if it stopped at its cap of {cap} events, a larger --max-events changes no run"
            ))
        ),
        Some(d) => format!(
            "{place} from an unfinished run of another sweep (the kept runs': {d}); pass --force to discard them"
        ),
        None => format!(
            "{place} from an unfinished run of this sweep; continue it with --resume (only the missing runs run), or pass --force to discard them"
        ),
    })
}

/// Which jobs of the sweep `m` describes the folder's log keeps (those `accept` takes:
/// (condition, run)), and where the log's intact part ends.
fn scan(
    folder: &Path,
    m: &KeptManifest,
    accept: impl Fn(usize, &RunResult) -> bool,
) -> Result<Scan, String> {
    let total = m.sweep.total_jobs() as usize;
    let mut kept = vec![false; total];
    let intact = log::read(&folder.join(log::FILE), |payload| {
        let (c, k, run) = shard::decode_job(payload)?;
        let j = job_index(m.sweep.replicates, c, k, total)?;
        kept[j] |= accept(c as usize, &run);
        Ok(())
    })?;
    Ok(Scan { kept, intact })
}

/// Every kept run of `folder` that `x` accepts, as (flat job, run), in log order.
fn read_kept(
    folder: &Path,
    x: &Experiment,
    mut each: impl FnMut(usize, RunResult),
) -> Result<(), String> {
    let total = shard::total_jobs(x) as usize;
    log::read(&folder.join(log::FILE), |payload| {
        let (c, k, run) = shard::decode_job(payload)?;
        let j = job_index(x.settings.replicates, c, k, total)?;
        if within_cap(x, c as usize, &run) {
            each(j, run);
        }
        Ok(())
    })
    .map(|_| ())
}

/// Whether `run` of condition `c` finished within the events its plan allows now. A run
/// kept under a larger cap that took more is not reused: under the present cap it fails,
/// as it would in an uninterrupted run.
fn within_cap(x: &Experiment, c: usize, run: &RunResult) -> bool {
    let cap = x.conditions[c]
        .plan
        .backend
        .as_ref()
        .and_then(|b| b.event_cap());
    cap.is_none_or(|cap| run.events <= cap)
}

fn job_index(replicates: u64, c: u64, k: u64, total: usize) -> Result<usize, String> {
    let j = c.checked_mul(replicates).and_then(|j| j.checked_add(k));
    match j {
        Some(j) if k < replicates && (j as usize) < total => Ok(j as usize),
        _ => Err(format!(
            "a kept run names condition {} replicate {k}, which the sweep does not have",
            c.saturating_add(1)
        )),
    }
}

fn read_manifest(folder: &Path) -> Result<KeptManifest, String> {
    let path = folder.join(MANIFEST);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "`{}` is not a folder of kept runs: cannot read {MANIFEST}: {e}",
            folder.display()
        )
    })?;
    let m: KeptManifest = serde_json::from_str(&text)
        .map_err(|e| format!("`{}` is not a kept-runs manifest: {e}", path.display()))?;
    if m.tool != "swarmlang" {
        return Err(format!("`{}` was not written by swarmlang", path.display()));
    }
    Ok(m)
}

fn write_manifest(folder: &Path, m: &KeptManifest) -> Result<(), String> {
    let text = serde_json::to_string_pretty(m).expect("a manifest serialises") + "\n";
    let path = folder.join(MANIFEST);
    let tmp = folder.join(format!("{MANIFEST}.new"));
    std::fs::write(&tmp, text)
        .and_then(|_| std::fs::rename(&tmp, &path))
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}

/// The first entry of `folder` that swarm does not write there, if any.
fn not_ours(folder: &Path) -> Option<String> {
    let ours = [MANIFEST, log::FILE, "sweep.json.new"];
    std::fs::read_dir(folder)
        .ok()?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .find(|name| !ours.contains(&name.as_str()))
}

/// Remove a kept folder, refusing one that holds anything swarm did not put there.
fn discard(folder: &Path) -> Result<(), String> {
    if let Some(foreign) = not_ours(folder) {
        return Err(format!(
            "refusing to remove `{}`: `{foreign}` is not a file swarm keeps runs in",
            folder.display()
        ));
    }
    std::fs::remove_dir_all(folder)
        .map_err(|e| format!("cannot remove `{}`: {e}", folder.display()))
}

/// The `--max-events` value `command` gave, if any (as written).
fn given_cap(command: &[String]) -> Option<&str> {
    let mut args = command.iter();
    while let Some(arg) = args.next() {
        if arg == "--max-events" {
            return args.next().map(String::as_str);
        }
        if let Some(cap) = arg.strip_prefix("--max-events=") {
            return Some(cap);
        }
    }
    None
}

/// `command` (a `swarm run` as started, program first) as the shell command that resumes
/// it: `swarm` and its arguments with `--resume`, and `--max-events N` replacing any given.
pub fn resume_command(command: &[String], max_events: Option<u64>) -> String {
    let mut words = vec!["swarm".to_string()];
    let mut args = command.iter().skip(1);
    while let Some(arg) = args.next() {
        let replaced = max_events.is_some() && arg.starts_with("--max-events");
        if replaced && arg == "--max-events" {
            args.next();
        }
        if !replaced && arg != "--resume" {
            words.push(arg.clone());
        }
    }
    words.push("--resume".into());
    if let Some(n) = max_events {
        words.extend(["--max-events".into(), n.to_string()]);
    }
    shlex::try_join(words.iter().map(|w| w.as_str())).unwrap_or_else(|_| words.join(" "))
}

#[cfg(test)]
mod tests {
    use super::resume_command;

    fn words(line: &str) -> Vec<String> {
        line.split(' ').map(String::from).collect()
    }

    #[test]
    fn the_resume_command_is_the_command_with_resume_and_the_new_cap() {
        let run = words("/x/swarm run f.swarm --out my\tdir --resume --max-events 50");
        assert_eq!(
            resume_command(&run, None),
            "swarm run f.swarm --out 'my\tdir' --max-events 50 --resume"
        );
        assert_eq!(
            resume_command(&run, Some(500)),
            "swarm run f.swarm --out 'my\tdir' --resume --max-events 500"
        );
        let run = words("swarm run f.swarm --max-events=5 --out o");
        assert_eq!(
            resume_command(&run, Some(50)),
            "swarm run f.swarm --out o --resume --max-events 50"
        );
    }
}
