//! `swarm fmt FILE... [--check]`, `swarm fmt -`: rewrite scenario files in the canonical
//! layout ([`crate::fmt`]); `--check` only lists the files that would change (exit 1), `-`
//! formats standard input to standard output (for editors).

use super::{EXIT_FAILURE, EXIT_OK, EXIT_USAGE, report};
use crate::fmt::FmtError;
use crate::source::SourceMap;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct FmtArgs {
    /// Scenario files to format (`-` for standard input to standard output)
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Change nothing: list the files that are not formatted and exit 1 if there are any
    #[arg(long)]
    pub check: bool,
}

pub fn execute(a: FmtArgs) -> i32 {
    if a.files.iter().any(|f| f.as_os_str() == "-") {
        if a.files.len() > 1 {
            eprintln!("error: `-` (standard input) cannot be combined with files");
            return EXIT_USAGE;
        }
        return stdin(a.check);
    }
    let mut failed = false;
    for file in &a.files {
        failed |= !one_file(file, a.check);
    }
    if failed { EXIT_FAILURE } else { EXIT_OK }
}

fn stdin(check: bool) -> i32 {
    let mut text = String::new();
    if let Err(e) = std::io::stdin().read_to_string(&mut text) {
        eprintln!("error: cannot read standard input: {e}");
        return EXIT_FAILURE;
    }
    match formatted(Path::new("<stdin>"), &text) {
        Some(out) if check => {
            if out == text {
                EXIT_OK
            } else {
                println!("<stdin>");
                EXIT_FAILURE
            }
        }
        Some(out) => {
            let _ = std::io::stdout().write_all(out.as_bytes());
            EXIT_OK
        }
        None => EXIT_FAILURE,
    }
}

/// Format one file in place (or check it); false when it failed or, with `--check`, would
/// change.
fn one_file(file: &Path, check: bool) -> bool {
    let text = match std::fs::read_to_string(file) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: cannot read `{}`: {e}", file.display());
            return false;
        }
    };
    let Some(out) = formatted(file, &text) else {
        return false;
    };
    if out == text {
        return true;
    }
    if check {
        println!("{}", file.display());
        return false;
    }
    if let Err(e) = std::fs::write(file, out) {
        eprintln!("error: cannot write `{}`: {e}", file.display());
        return false;
    }
    true
}

/// The formatted text, or None after reporting why there is none.
fn formatted(file: &Path, text: &str) -> Option<String> {
    match crate::fmt::format(text) {
        Ok(out) => Some(out),
        Err(FmtError::Syntax(diagnostics)) => {
            let mut sources = SourceMap::default();
            sources.add(
                file.display().to_string(),
                file.to_path_buf(),
                text.to_string(),
            );
            report(&sources, &diagnostics);
            None
        }
        Err(FmtError::Internal(why)) => {
            eprintln!(
                "error: {}: left unchanged, the formatter failed ({why}; please report it)",
                file.display()
            );
            None
        }
    }
}
