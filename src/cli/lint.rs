//! `swarm lint FILE...`: errors and warnings for each file; `--rules` lists the registry.

use super::{EXIT_FAILURE, EXIT_OK, report};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct LintArgs {
    /// Scenario files to lint
    #[arg(required_unless_present = "rules")]
    pub files: Vec<PathBuf>,
    /// List the rules and their codes
    #[arg(long)]
    pub rules: bool,
    /// Treat warnings as errors (exit 1 when any is found)
    #[arg(long)]
    pub deny_warnings: bool,
}

pub fn execute(a: LintArgs) -> i32 {
    if a.rules {
        for c in crate::codes::CODES {
            match c.name {
                None => println!("{}  error    {}", c.code, c.summary),
                Some(name) => {
                    let sev = match c.severity {
                        crate::codes::Severity::Error => "error  ",
                        crate::codes::Severity::Warning => "warning",
                    };
                    println!("{}  {sev}  {} ({name})", c.code, c.summary);
                }
            }
        }
        return EXIT_OK;
    }
    let mut failed = false;
    for file in &a.files {
        // One file's failure, whatever it is, must not keep the others from being linted.
        let linted = std::panic::catch_unwind(|| lint_file(file, a.deny_warnings));
        failed |= linted.unwrap_or_else(|_| {
            println!(
                "{}: internal error while linting (please report it)",
                file.display()
            );
            true
        });
    }
    if failed { EXIT_FAILURE } else { EXIT_OK }
}

/// Lint one file and print its diagnostics and summary line; returns whether it failed.
fn lint_file(file: &Path, deny_warnings: bool) -> bool {
    let (sources, checked) = crate::check::load_and_check(file);
    let diagnostics = match checked {
        Ok(c) => crate::lint::lint(&c),
        Err(e) => e,
    };
    let errors = report(&sources, &diagnostics);
    // Merged and hidden diagnostics count too.
    let count = |error: bool| -> usize {
        diagnostics
            .iter()
            .filter(|d| d.is_error() == error)
            .map(|d| d.count())
            .sum()
    };
    let (e, warnings) = (count(true), count(false));
    if diagnostics.is_empty() {
        println!("{}: clean", file.display());
    } else {
        println!("{}: {e} error(s), {warnings} warning(s)", file.display());
    }
    errors || (deny_warnings && warnings > 0)
}
