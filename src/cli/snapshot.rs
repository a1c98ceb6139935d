//! `swarm snapshot FILE...`: runs each file's experiment and writes its statistical
//! snapshot (`experiment::snapshot`) beside it, as `NAME.stats`; `swarm test --snapshot`
//! compares a new run with it.

use super::test::TestArgs;
use super::{EXIT_FAILURE, EXIT_OK, EXIT_USAGE, fail, run_failed};
use crate::experiment::snapshot::{self, Snapshot};
use crate::experiment::{self, Overrides};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct SnapshotArgs {
    /// The scenario files
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Replicates per condition (overrides the file; a snapshot wants hundreds)
    #[arg(long)]
    pub replicates: Option<u64>,
    /// Master seed (overrides the file)
    #[arg(long)]
    pub seed: Option<u64>,
    /// Pin a parameter, e.g. `--set kappa=0.9` (recorded: the comparison pins it too)
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Worker threads (0 = one per core); results do not depend on it
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

/// Where a scenario's snapshot lives: `NAME.stats` beside `NAME.swarm`.
pub fn path_of(scenario: &Path) -> PathBuf {
    scenario.with_extension("stats")
}

pub fn execute(a: SnapshotArgs) -> i32 {
    if a.replicates == Some(0) {
        eprintln!("error: --replicates must be at least 1");
        return EXIT_USAGE;
    }
    let mut worst = EXIT_OK;
    for file in &a.files {
        let params = match crate::check::load_and_check(file).1 {
            Ok(c) => match super::run::parse_sets(&c.model, &a.set) {
                Ok(p) => p,
                Err(msg) => {
                    eprintln!("error: {msg}");
                    return EXIT_USAGE;
                }
            },
            Err(_) => Default::default(), // reported by `take`
        };
        let over = Overrides {
            params,
            replicates: a.replicates,
            seed: a.seed,
            ..Default::default()
        };
        let code = match take(file, &over, a.threads) {
            Ok(s) => write(&path_of(file), &s),
            Err(code) => code,
        };
        worst = worst.max(code);
    }
    worst
}

/// Run a file and take its snapshot; the exit code on failure (already reported).
fn take(file: &Path, over: &Overrides, threads: usize) -> Result<Snapshot, i32> {
    let (sources, checked) = crate::check::load_and_check(file);
    let checked = match checked {
        Ok(c) if !c.has_errors() => c,
        Ok(c) => return Err(fail(&sources, &c.diagnostics)),
        Err(e) => return Err(fail(&sources, &e)),
    };
    let x = experiment::prepare(&checked.model, over).map_err(|e| fail(&sources, &e))?;
    let r = experiment::run(&x, threads, false).map_err(|f| run_failed(file, &f))?;
    Ok(snapshot::take(&file.display().to_string(), &x, &r))
}

/// Write through a temporary file renamed into place, so a failure leaves the old one.
fn write(path: &Path, s: &Snapshot) -> i32 {
    let tmp = path.with_extension("stats.partial");
    let result = std::fs::write(&tmp, s.to_text()).and_then(|_| std::fs::rename(&tmp, path));
    match result {
        Ok(()) => {
            println!("wrote {}", path.display());
            EXIT_OK
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            eprintln!("error: cannot write {}: {e}", path.display());
            EXIT_FAILURE
        }
    }
}

/// `swarm test --snapshot`: rerun a file and compare with (or, with `--update`, rewrite)
/// its snapshot.
pub fn compare_file(a: &TestArgs, file: &Path) -> i32 {
    let path = path_of(file);
    let old = match std::fs::read_to_string(&path) {
        Ok(text) => match Snapshot::parse(&text) {
            Ok(s) => Some(s),
            Err(e) => {
                eprintln!("error: {}: {e}", path.display());
                return EXIT_FAILURE;
            }
        },
        Err(_) if a.update => None,
        Err(e) => {
            eprintln!(
                "error: cannot read {} ({e}); write it with `swarm snapshot {}`",
                path.display(),
                file.display()
            );
            return EXIT_FAILURE;
        }
    };
    let params = match crate::check::load_and_check(file).1 {
        Ok(c) if a.set.is_empty() => match old.as_ref().map(|s| pins(&c.model, s)) {
            Some(Err(msg)) => {
                eprintln!("error: {}: {msg}", path.display());
                return EXIT_FAILURE;
            }
            Some(Ok(p)) => p,
            None => Default::default(),
        },
        Ok(c) => match super::run::parse_sets(&c.model, &a.set) {
            Ok(p) => p,
            Err(msg) => {
                eprintln!("error: {msg}");
                return EXIT_USAGE;
            }
        },
        // Reported by `take` below.
        Err(_) => Default::default(),
    };
    let over = Overrides {
        params,
        replicates: a.replicates.or(old
            .as_ref()
            .and_then(|s| s.conditions.first())
            .map(|c| c.runs as u64)),
        seed: a.seed.or(old.as_ref().map(|s| s.seed.wrapping_add(1))),
        backend: None,
    };
    let new = match take(file, &over, a.threads) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let Some(old) = old.filter(|_| !a.update) else {
        return write(&path, &new);
    };
    let (rows, missing) = snapshot::compare(&old, &new, a.alpha);
    println!(
        "{}: a new run against {} (seed {} vs {}, alpha = {}, Holm)",
        file.display(),
        path.display(),
        new.seed,
        old.seed,
        a.alpha
    );
    print!("{}", snapshot::render(&rows, &missing));
    if rows.iter().any(|c| c.differs) || !missing.is_empty() {
        EXIT_FAILURE
    } else {
        EXIT_OK
    }
}

/// The snapshot's pinned parameters as overrides of `model`.
fn pins(
    model: &crate::check::Model,
    s: &Snapshot,
) -> Result<std::collections::BTreeMap<usize, f64>, String> {
    s.pinned
        .iter()
        .map(|(name, v)| match model.param_index(name) {
            Some(i) => Ok((i, *v)),
            None => Err(format!(
                "the snapshot pins `{name}`, which the scenario no longer has"
            )),
        })
        .collect()
}
