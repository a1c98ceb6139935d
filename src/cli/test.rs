//! `swarm test FILE...`: runs each file's experiment and decides its `expect` entries
//! statistically (see `experiment::expect`): pass, fail or inconclusive, Holm-corrected
//! over all expectations of a file. Exits 1 if any fails (with `--strict`, or is
//! inconclusive), 2 on usage errors.

use super::{EXIT_FAILURE, EXIT_OK, EXIT_USAGE, fail, run_failed};
use crate::experiment::expect::{self, Verdict};
use crate::experiment::{self, Overrides};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct TestArgs {
    /// The scenario files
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
    for file in &a.files {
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

/// Test one file; the number of expectations tested, or the exit code it calls for.
fn test_file(a: &TestArgs, file: &std::path::Path) -> Result<usize, i32> {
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
    let overrides = Overrides {
        params,
        replicates: a.replicates,
        seed: a.seed,
        backend: None,
    };
    let x = experiment::prepare(&checked.model, &overrides).map_err(|e| fail(&sources, &e))?;
    let results = experiment::run(&x, a.threads, false).map_err(|f| run_failed(file, &f))?;
    let decisions = expect::decide(&x, &results, a.alpha);
    println!(
        "{}: {} expectations over {} conditions, {} runs each (alpha = {}, Holm)",
        file.display(),
        entries,
        x.conditions.len(),
        x.settings.replicates,
        a.alpha
    );
    print!("{}", expect::render(&x, &decisions, entries));
    let failed = decisions
        .iter()
        .any(|d| d.verdict == Verdict::Fail || (a.strict && d.verdict == Verdict::Inconclusive))
        || (x.pinned.is_empty() && !expect::unmatched(&x, entries).is_empty());
    if failed {
        Err(EXIT_FAILURE)
    } else {
        Ok(decisions.len())
    }
}
