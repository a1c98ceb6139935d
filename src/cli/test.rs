//! `swarm test FILE...`: runs each file's experiment and decides its `expect` entries
//! statistically (see `experiment::expect`): pass, fail or inconclusive, Holm-corrected
//! over all expectations of a file. Exits 1 if any fails (with `--strict`, or is
//! inconclusive), 2 on usage errors.

use super::{EXIT_FAILURE, EXIT_OK, EXIT_USAGE, fail, run_failed};
use crate::experiment::expect::{self, Verdict};
use crate::experiment::{self, Overrides};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct TestArgs {
    /// The scenario files, or directories to search for `.swarm` files
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Pin a parameter, e.g. `--set kappa=0.9` (removes it from the sweep)
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Replicates per condition (overrides the file)
    #[arg(long)]
    pub replicates: Option<u64>,
    /// Master seed (overrides the file)
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (0 = one per core); results do not depend on it
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Family-wise error level of each file's tests (Holm)
    #[arg(long, default_value_t = 0.01)]
    pub alpha: f64,
    /// Count an inconclusive expectation as a failure
    #[arg(long)]
    pub strict: bool,
    /// Run the experiment as declared, ignoring the file's `test` entries
    #[arg(long)]
    pub full: bool,
    /// Compare a new run with each file's statistical snapshot (`swarm snapshot`) by
    /// two-sample tests instead of testing its `expect` entries; by default the new run
    /// uses the snapshot's run count and its seed + 1
    #[arg(long)]
    pub snapshot: bool,
    /// With --snapshot: rewrite the snapshots from the new run instead of comparing
    #[arg(long, requires = "snapshot")]
    pub update: bool,
}

pub fn execute(a: TestArgs) -> i32 {
    if !(a.alpha > 0.0 && a.alpha < 1.0) {
        eprintln!(
            "error: --alpha must lie strictly between 0 and 1, not {}",
            a.alpha
        );
        return EXIT_USAGE;
    }
    if a.replicates == Some(0) {
        eprintln!("error: --replicates must be at least 1");
        return EXIT_USAGE;
    }
    if a.snapshot {
        return a
            .files
            .iter()
            .map(|f| super::snapshot::compare_file(&a, f))
            .max()
            .unwrap_or(EXIT_OK);
    }
    let mut worst = EXIT_OK;
    let mut tested = 0;
    let files: Vec<PathBuf> = a.files.iter().flat_map(|f| scenario_files(f)).collect();
    if files.is_empty() {
        eprintln!("error: no `.swarm` files in {}", a.files[0].display());
        return EXIT_USAGE;
    }
    for file in &files {
        match test_file(&a, file) {
            Ok(n) => tested += n,
            Err(code) => worst = worst.max(code),
        }
    }
    if tested == 0 && worst == EXIT_OK {
        eprintln!("error: no `expect` entries to test");
        return EXIT_FAILURE;
    }
    worst
}

/// Test one file; the number of expectations tested, or the exit code it calls for. A
/// file with `test` entries makes those runs (unless `--full`, `--set` or `--replicates`
/// ask for another), deciding all their expectations as one Holm family.
fn test_file(a: &TestArgs, file: &Path) -> Result<usize, i32> {
    let (sources, checked) = crate::check::load_and_check(file);
    let checked = match checked {
        Ok(c) if !c.has_errors() => c,
        Ok(c) => return Err(fail(&sources, &c.diagnostics)),
        Err(e) => return Err(fail(&sources, &e)),
    };
    let entries = checked.model.experiment.expectations.len();
    if entries == 0 {
        println!("{}: no expectations", file.display());
        return Ok(0);
    }
    let params = super::run::parse_sets(&checked.model, &a.set).map_err(|msg| {
        eprintln!("error: {msg}");
        EXIT_USAGE
    })?;
    let asked = Overrides {
        params,
        replicates: a.replicates,
        seed: a.seed,
        backend: None,
    };
    let full = experiment::prepare(&checked.model, &asked).map_err(|e| fail(&sources, &e))?;
    let own_runs = a.set.is_empty() && a.replicates.is_none() && !a.full;
    let plans: Vec<(Option<String>, Overrides)> = match full.settings.test_runs.as_slice() {
        runs if own_runs && !runs.is_empty() => runs
            .iter()
            .map(|r| {
                let o = Overrides {
                    params: r.params.clone(),
                    replicates: Some(r.replicates),
                    seed: a.seed,
                    backend: None,
                };
                (Some(r.text.clone()), o)
            })
            .collect(),
        _ => vec![(None, asked)],
    };
    let mut measured = vec![];
    for (k, (text, over)) in plans.iter().enumerate() {
        let x = match text {
            None => full.clone(),
            Some(_) => experiment::prepare(&checked.model, over).map_err(|e| fail(&sources, &e))?,
        };
        if let Some(text) = text {
            eprintln!(
                "{}: test run {} of {} ({text})",
                file.display(),
                k + 1,
                plans.len()
            );
        }
        let results = experiment::run(&x, a.threads, false).map_err(|f| run_failed(file, &f))?;
        let rows = expect::measure(&x, &results);
        measured.push((text.clone(), x, rows));
    }
    let mut all: Vec<_> = measured.iter().flat_map(|(_, _, r)| r.clone()).collect();
    expect::conclude(&mut all, a.alpha);
    let failed = all
        .iter()
        .any(|d| d.verdict == Verdict::Fail || (a.strict && d.verdict == Verdict::Inconclusive));
    let mut rest = all.as_slice();
    let mut covered = vec![false; entries];
    for (text, x, rows) in &measured {
        let (decided, later) = rest.split_at(rows.len());
        rest = later;
        let runs = match text {
            Some(t) => format!("test run `{t}`"),
            None => format!("{} runs each", x.settings.replicates),
        };
        println!(
            "{}: {} expectations over {} conditions, {runs} (alpha = {}, Holm over the file)",
            file.display(),
            decided.len(),
            x.conditions.len(),
            a.alpha
        );
        print!("{}", expect::render_rows(x, decided));
        for d in decided {
            covered[d.expectation.entry] = true;
        }
    }
    let pinned = plans
        .iter()
        .any(|(text, o)| text.is_none() && !o.params.is_empty());
    let uncovered: Vec<usize> = (0..entries).filter(|&k| !covered[k]).collect();
    print!(
        "{}",
        expect::render_uncovered(&uncovered, pinned, plans.len() > 1 || plans[0].0.is_some())
    );
    if failed || (!pinned && !uncovered.is_empty()) {
        Err(EXIT_FAILURE)
    } else {
        Ok(all.len())
    }
}

/// The files an argument names: a file itself, or every `.swarm` file under a directory
/// (sorted, so the order is the same everywhere).
fn scenario_files(arg: &Path) -> Vec<PathBuf> {
    if !arg.is_dir() {
        return vec![arg.to_path_buf()];
    }
    let mut out = vec![];
    let mut stack = vec![arg.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "swarm") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}
