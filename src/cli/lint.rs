//! `swarm lint FILE...`: errors and warnings for each file; `--rules` lists the registry.

use super::{EXIT_FAILURE, EXIT_OK, report};
use std::path::PathBuf;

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
        for (code, what) in crate::lint::CHECKER_CODES {
            println!("{code}  error    {what}");
        }
        for r in crate::lint::REGISTRY {
            let sev = if r.severity == crate::diagnostic::Severity::Error {
                "error  "
            } else {
                "warning"
            };
            println!("{}  {sev}  {} ({})", r.code, r.summary, r.name);
        }
        return EXIT_OK;
    }
    let mut failed = false;
    for file in &a.files {
        let (sources, checked) = crate::load_and_check(file);
        let diagnostics = match checked {
            Ok(c) => crate::lint::lint(&c),
            Err(e) => e,
        };
        let errors = report(&sources, &diagnostics);
        let warnings = diagnostics.iter().filter(|d| !d.is_error()).count();
        failed |= errors || (a.deny_warnings && warnings > 0);
        if diagnostics.is_empty() {
            println!("{}: clean", file.display());
        } else {
            let e = diagnostics.len() - warnings;
            println!("{}: {e} error(s), {warnings} warning(s)", file.display());
        }
    }
    if failed { EXIT_FAILURE } else { EXIT_OK }
}
