//! The `swarm` command line: clap arguments -> a [`Command`] whose variants each live in
//! their own file and hold no simulation logic. Exit codes: 0 success, 1 diagnostics with
//! errors or a failed run, 2 usage errors.
//! May import: every layer; holds no simulation logic.

mod check;
mod fmt;
mod graph;
mod kept;
mod lint;
mod lsp;
mod merge;
mod plot;
mod replay;
mod run;
mod slurm;
mod snapshot;
mod test;
mod yield_cmd;

use clap::{Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(
    name = "swarm",
    version,
    about = "Check, lint and run swarmlang scenarios"
)]
pub struct Args {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Check a scenario for errors (names, types, units, indices)
    Check(check::CheckArgs),
    /// Format scenario files in the canonical layout (`--check` to only list them, `-` for
    /// standard input)
    Fmt(fmt::FmtArgs),
    /// Run the language server (Language Server Protocol over standard input and output)
    Lsp(lsp::LspArgs),
    /// Check and lint scenarios: errors and warnings, with stable rule codes
    Lint(lint::LintArgs),
    /// Run the experiment a scenario declares and print a summary (or, with --shard,
    /// one shard of its sweep)
    Run(run::RunArgs),
    /// Merge the shards of a sweep into the output of a single `swarm run`
    Merge(merge::MergeArgs),
    /// Write SLURM job-array scripts that run a sweep as shards and merge them
    Slurm(slurm::SlurmArgs),
    /// Run scenarios and test their `expect` entries (or, with --snapshot, compare with
    /// their statistical snapshots) statistically
    Test(test::TestArgs),
    /// Run scenarios and record their distributions as statistical snapshots (NAME.stats)
    Snapshot(snapshot::SnapshotArgs),
    /// Draw the behaviours' state machines and the reaction network (DOT or Mermaid)
    Graph(graph::GraphArgs),
    /// Draw a run's output folder as figures (SVG and PNG) in DIR/plots/
    Plot(plot::PlotArgs),
    /// Write an animated HTML page of one tracked run of an output folder
    Replay(replay::ReplayArgs),
    /// The yield model of chapter 6 (eqs 6.4-6.6): fit it to data, map the yield
    Yield(yield_cmd::YieldArgs),
}

pub const EXIT_OK: i32 = 0;
pub const EXIT_FAILURE: i32 = 1;
pub const EXIT_USAGE: i32 = 2;

/// Run a parsed command; returns the process exit code.
pub fn execute(args: Args) -> i32 {
    match args.command {
        Command::Check(a) => check::execute(a),
        Command::Fmt(a) => fmt::execute(a),
        Command::Lsp(a) => lsp::execute(a),
        Command::Lint(a) => lint::execute(a),
        Command::Run(a) => run::execute(a),
        Command::Merge(a) => merge::execute(a),
        Command::Slurm(a) => slurm::execute(a),
        Command::Test(a) => test::execute(a),
        Command::Snapshot(a) => snapshot::execute(a),
        Command::Graph(a) => graph::execute(a),
        Command::Plot(a) => plot::execute(a),
        Command::Replay(a) => replay::execute(a),
        Command::Yield(a) => yield_cmd::execute(a),
    }
}

fn use_color() -> bool {
    use std::io::IsTerminal;
    std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none()
}

/// Print diagnostics to stderr; returns whether any was an error.
fn report(
    sources: &crate::source::SourceMap,
    diagnostics: &[crate::diagnostic::Diagnostic],
) -> bool {
    eprint!(
        "{}",
        crate::diagnostic::render(sources, diagnostics, use_color())
    );
    crate::diagnostic::has_errors(diagnostics)
}

/// Report diagnostics that stopped a command; the exit code for them.
fn fail(sources: &crate::source::SourceMap, diagnostics: &[crate::diagnostic::Diagnostic]) -> i32 {
    report(sources, diagnostics);
    EXIT_FAILURE
}

/// Report a replicate that failed at run time; the exit code for it.
fn run_failed(file: &std::path::Path, f: &crate::experiment::RunFailure) -> i32 {
    eprintln!(
        "error: {}: run failed in condition {} replicate {}: {}",
        file.display(),
        f.condition + 1,
        f.replicate,
        f.error.message
    );
    EXIT_FAILURE
}
