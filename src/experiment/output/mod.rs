//! Files written by `swarm run --out DIR`: one module per file, each a row of [`FILES`]
//! (its name, when it is written, what writes it). Files are written into a temporary
//! sibling directory that is renamed into place only when everything succeeded, so a
//! failure never leaves partial output.
//! May import: everything below `experiment`, and `experiment`'s own results.

mod conditions;
mod fields;
mod invocation;
mod lock;
mod manifest;
mod positions;
mod replicates;
mod series;
mod trajectories;
mod world;

use super::summary::{ConditionSummary, num};
use super::{Experiment, Results};
use std::path::{Path, PathBuf};

pub use lock::{DirLock, sibling};

/// What every output file is written from.
pub struct Inputs<'a> {
    pub x: &'a Experiment,
    pub results: &'a Results,
    pub summaries: &'a [ConditionSummary],
    pub provenance: &'a Provenance,
}

/// One file of `--out DIR`.
pub struct OutputFile {
    pub name: &'static str,
    /// Whether this run writes it (a sampled series only when the experiment samples).
    pub wanted: fn(&Inputs) -> bool,
    pub write: fn(&Inputs) -> String,
}

/// Every output file, in the order they are written (the manifest last).
pub const FILES: &[OutputFile] = &[
    OutputFile {
        name: "replicates.csv",
        wanted: always,
        write: replicates::write,
    },
    OutputFile {
        name: "conditions.csv",
        wanted: always,
        write: conditions::write,
    },
    OutputFile {
        name: "trajectories.csv",
        wanted: sampled,
        write: trajectories::write,
    },
    OutputFile {
        name: "series.csv",
        wanted: sampled,
        write: series::write,
    },
    OutputFile {
        name: "positions.csv",
        wanted: tracked,
        write: positions::write,
    },
    OutputFile {
        name: "fields.csv",
        wanted: fields_tracked,
        write: fields::write,
    },
    OutputFile {
        name: "world.json",
        wanted: tracked,
        write: world::write,
    },
    OutputFile {
        name: "invocation.json",
        wanted: always,
        write: invocation::write,
    },
    OutputFile {
        name: "manifest.json",
        wanted: always,
        write: manifest::write,
    },
];

/// What other commands add to an output directory from its files (`swarm plot`'s
/// figures, a replay page); `--force` replaces them with the rest.
pub const DERIVED: &[&str] = &["plots", "replay.html"];

fn always(_: &Inputs) -> bool {
    true
}

/// The experiment samples observables on a time grid.
fn sampled(o: &Inputs) -> bool {
    o.x.conditions.iter().any(|c| c.plan.sample_every.is_some())
}

/// Some run tracked its robots' poses.
fn tracked(o: &Inputs) -> bool {
    o.results
        .runs
        .iter()
        .flatten()
        .any(|run| !run.tracks.is_empty())
}

/// Some run tracked a field.
fn fields_tracked(o: &Inputs) -> bool {
    o.results
        .runs
        .iter()
        .flatten()
        .any(|run| !run.fields.is_empty())
}

pub struct Provenance {
    pub scenario: String,
    /// SHA-256 of every source file (root and imports), in load order.
    pub scenario_hash: String,
    /// Every source file as loaded (root first, then imports): where it resolved to
    /// (a path, or `<swarmlang>/stdlib/...` for the built-in library) and its own SHA-256.
    pub sources: Vec<(String, String)>,
    pub command: Vec<String>,
    pub threads: usize,
}

impl Provenance {
    /// The provenance of a run of `scenario` (as the user wrote it) loaded as `sources`,
    /// started by `command` on `threads` threads.
    pub fn new(
        scenario: &str,
        sources: &crate::source::SourceMap,
        command: Vec<String>,
        threads: usize,
    ) -> Provenance {
        Provenance {
            scenario: scenario.to_string(),
            scenario_hash: hash_sources(sources),
            sources: result_sources(sources)
                .map(|f| (f.path.display().to_string(), sha256(f.text.as_bytes())))
                .collect(),
            command,
            threads,
        }
    }
}

/// The SHA-256 of some bytes, in hex (what `sha256sum` prints for them).
pub fn sha256(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    hex(&Sha256::digest(bytes))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Sources the command line adds that decide only whether a run may finish, never what a
/// finished run holds (`--max-events`, the ssa event cap): they are left out of the hash
/// and the manifest, so runs made under another value are the same runs and `--resume`
/// and `swarm merge` take them together.
pub const NOT_RESULTS: &[&str] = &["--max-events"];

/// The sources that decide the results: all but [`NOT_RESULTS`].
fn result_sources(
    sources: &crate::source::SourceMap,
) -> impl Iterator<Item = &crate::source::SourceFile> {
    sources
        .files()
        .iter()
        .filter(|f| !NOT_RESULTS.contains(&f.name.as_str()))
}

/// One hash over every source file's name and text that decides the results, in load
/// order.
pub fn hash_sources(sources: &crate::source::SourceMap) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    for f in result_sources(sources) {
        h.update(f.name.as_bytes());
        h.update([0]);
        h.update(f.text.as_bytes());
        h.update([0]);
    }
    hex(&h.finalize())
}

/// The files of a shard directory (`experiment::shard`), which `--force` may replace too.
pub const SHARD_FILES: &[&str] = &["shard.json", "runs.bin"];

/// Check before running that `dir` can receive the results: it must not be (or contain)
/// the current directory, must not be a file, and must be empty, or with `force` hold an
/// earlier `swarm run --out` and nothing else (so `--force` never deletes a user's files);
/// its parent must accept a new directory (found now, not after hours of runs).
pub fn check_destination(dir: &Path, force: bool) -> Result<PathBuf, String> {
    let abs =
        std::path::absolute(dir).map_err(|e| format!("cannot resolve `{}`: {e}", dir.display()))?;
    let abs = normalise(&abs);
    let cwd = std::env::current_dir()
        .map(|c| normalise(&c))
        .unwrap_or_default();
    if abs.parent().is_none() || cwd.starts_with(&abs) {
        return Err(format!(
            "refusing to write results to `{}`: it is or contains the current directory",
            dir.display()
        ));
    }
    if abs.is_file() {
        return Err(format!("`{}` is a file, not a directory", dir.display()));
    }
    let non_empty = abs.is_dir()
        && std::fs::read_dir(&abs)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true);
    if non_empty && !force {
        return Err(format!(
            "output directory `{}` exists and is not empty; pass --force to replace it",
            dir.display()
        ));
    }
    if non_empty && let Some(foreign) = not_written_by_swarm(&abs) {
        return Err(format!(
            "refusing to replace `{}`: `{foreign}` is not a file `swarm run --out` writes; --force only replaces an earlier output directory",
            dir.display()
        ));
    }
    probe_parent(&abs)?;
    Ok(abs)
}

/// Check `dir` as [`check_destination`] does and lock it for this process (see
/// [`DirLock`]): a second run to the same directory is refused now, naming the first, and
/// what interrupted runs left beside it is removed. Hold the lock until the results are
/// written.
pub fn claim_destination(dir: &Path, force: bool) -> Result<(PathBuf, DirLock), String> {
    let abs = check_destination(dir, force)?;
    let lock = DirLock::take(&abs)?;
    // Checked again under the lock: a run that held it may have just written `dir`.
    check_destination(dir, force).map(|abs| (abs, lock))
}

/// Lock `dir` without checking it (a shard's checks depend on `--resume` and come later).
pub fn lock_destination(dir: &Path) -> Result<DirLock, String> {
    let abs =
        std::path::absolute(dir).map_err(|e| format!("cannot resolve `{}`: {e}", dir.display()))?;
    DirLock::take(&normalise(&abs))
}

/// The first entry of `dir` that is not one of swarm's output files, if any (a directory
/// without a swarmlang manifest counts as foreign too).
fn not_written_by_swarm(dir: &Path) -> Option<String> {
    let entries = std::fs::read_dir(dir).ok()?;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        let ours = (FILES.iter().any(|f| f.name == name) || SHARD_FILES.contains(&name.as_str()))
            && entry.path().is_file()
            || DERIVED.contains(&name.as_str());
        if !ours {
            return Some(name);
        }
    }
    let manifest = ["manifest.json", "shard.json"]
        .iter()
        .find(|m| dir.join(m).is_file())
        .unwrap_or(&"manifest.json");
    let text = std::fs::read_to_string(dir.join(manifest)).unwrap_or_default();
    (!text.contains("\"tool\": \"swarmlang\"")).then(|| manifest.to_string())
}

/// Create and remove a directory beside `abs`, as the results' temporary directory will be.
fn probe_parent(abs: &Path) -> Result<(), String> {
    let probe = temp_sibling(abs).with_extension("probe");
    std::fs::create_dir_all(&probe)
        .and_then(|_| std::fs::remove_dir(&probe))
        .map_err(|e| format!("cannot write results beside `{}`: {e}", abs.display()))
}

/// `a/./b/../c` -> `a/c`, without touching the file system.
pub fn normalise(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

pub fn write_all(
    dir: &Path,
    force: bool,
    x: &Experiment,
    r: &Results,
    summaries: &[ConditionSummary],
    prov: &Provenance,
) -> Result<(), String> {
    let dir = check_destination(dir, force)?;
    write_atomically(&dir, |tmp| write_into(tmp, x, r, summaries, prov))
}

/// Fill a temporary sibling of `dir` (absolute, checked) with `fill`, then put it in
/// `dir`'s place; on failure remove it, so nothing partial is left behind.
pub fn write_atomically(
    dir: &Path,
    fill: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), String> {
    let tmp = temp_sibling(dir);
    let result = std::fs::create_dir_all(&tmp)
        .map_err(|e| format!("cannot create `{}`: {e}", tmp.display()))
        .and_then(|_| fill(&tmp))
        .and_then(|_| replace(&tmp, dir));
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    result
}

/// A hidden sibling of the (absolute, normalised) destination.
fn temp_sibling(dir: &Path) -> PathBuf {
    lock::sibling(dir, &format!("partial-{}", std::process::id()))
}

fn replace(tmp: &Path, dir: &Path) -> Result<(), String> {
    if dir.exists() {
        std::fs::remove_dir_all(dir)
            .map_err(|e| format!("cannot replace `{}`: {e}", dir.display()))?;
    }
    std::fs::rename(tmp, dir).map_err(|e| format!("cannot create `{}`: {e}", dir.display()))
}

fn write_into(
    tmp: &Path,
    x: &Experiment,
    r: &Results,
    summaries: &[ConditionSummary],
    prov: &Provenance,
) -> Result<(), String> {
    let write = |name: &str, text: String| {
        std::fs::write(tmp.join(name), text).map_err(|e| format!("cannot write {name}: {e}"))
    };
    let inputs = Inputs {
        x,
        results: r,
        summaries,
        provenance: prov,
    };
    for file in FILES.iter().filter(|f| (f.wanted)(&inputs)) {
        write(file.name, (file.write)(&inputs))?;
    }
    Ok(())
}

/// A CSV header field, quoted when it holds a comma (`C[1, 2]`) or a quote.
pub(super) fn field(name: &str) -> String {
    if name.contains([',', '"']) {
        format!("\"{}\"", name.replace('"', "\"\""))
    } else {
        name.to_string()
    }
}

pub(super) fn swept_header(x: &Experiment) -> String {
    x.settings
        .sweeps
        .iter()
        .map(|a| format!(",{}", a.name))
        .collect()
}

pub(super) fn swept_values(c: &super::Condition) -> String {
    c.swept
        .iter()
        .map(|(_, v)| format!(",{}", num(*v)))
        .collect()
}

/// The observables' names over every condition, in order of first appearance: a sweep
/// may change a family's size (`n in [3, 6]` records `C[1]`..`C[6]` only where n = 6), so
/// the header is the union and a condition leaves the columns it lacks empty.
pub(super) fn observable_names(x: &Experiment) -> Vec<&str> {
    let mut names: Vec<&str> = vec![];
    for c in &x.conditions {
        for (n, _) in &c.plan.observables {
            if !names.contains(&n.as_str()) {
                names.push(n);
            }
        }
    }
    names
}

/// A time as written: the grid's decimal value. Grid times are k * every in binary floating
/// point (3 * 0.1 = 0.30000000000000004); 13 significant digits give back the decimal.
pub(super) fn time_cell(t: f64) -> String {
    format!("{t:.12e}")
        .parse::<f64>()
        .map_or_else(|_| t.to_string(), |v| v.to_string())
}

/// A value as written: empty when it is not a finite number (NaN, infinity), so CSV
/// readers see a missing value rather than a string.
pub(super) fn value_cell(v: f64) -> String {
    if v.is_finite() {
        v.to_string()
    } else {
        String::new()
    }
}

/// A row's observable cells under the union header `names`: `,value` where the condition
/// records the column, `,` where it does not.
pub(super) fn cells(c: &super::Condition, names: &[&str], values: &[f64]) -> String {
    names
        .iter()
        .map(
            |name| match c.plan.observables.iter().position(|(n, _)| n == name) {
                Some(j) => format!(",{}", value_cell(values[j])),
                None => ",".to_string(),
            },
        )
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{time_cell, value_cell};

    #[test]
    fn grid_times_are_written_as_their_decimal_values() {
        assert_eq!(time_cell(3.0 * 0.1), "0.3");
        assert_eq!(time_cell(7.0 * 0.1), "0.7");
        assert_eq!(time_cell(12000.5), "12000.5");
        assert_eq!(time_cell(1e-10 * 3.0), "0.0000000003");
    }

    #[test]
    fn values_that_are_not_numbers_are_empty_cells() {
        assert_eq!(value_cell(f64::NAN), "");
        assert_eq!(value_cell(f64::INFINITY), "");
        assert_eq!(value_cell(2.5), "2.5");
    }
}
