//! What `swarm run FILE --out DIR` says about the runs it keeps (`experiment::keep`): when
//! it resumes them, and when it stops (a failed replicate, an interruption) with them kept:
//! where they are and the exact command that runs only the missing ones.

use super::{EXIT_FAILURE, EXIT_USAGE};
use crate::experiment::{RunFailure, Stopped, interrupt, keep, shard};
use std::path::Path;

/// Say how much of the sweep a resumed attempt found kept.
pub fn note_resumed(kept: &keep::KeptRuns, total: u64) {
    let n = kept.resumed();
    if n == 0 {
        eprintln!(
            "note: --resume: none of the sweep's {total} runs is kept for it; running all {total}"
        );
    } else {
        eprintln!(
            "note: resuming: {n} of the sweep's {total} runs are kept in `{}`; running the other {}",
            kept.folder().display(),
            total - n
        );
    }
}

/// Report why the sweep stopped, where its finished runs are and how to continue; the exit
/// code.
pub fn report_stop(kept: &mut keep::KeptRuns, total: u64, out: &Path, stop: &Stopped) -> i32 {
    let (why, code) = match stop {
        Stopped::Failed(f) => (shard::failure_text(f), EXIT_FAILURE),
        Stopped::Interrupted(signal) => (
            format!("interrupted (signal {signal}) before every run finished"),
            interrupt::exit_code(*signal),
        ),
        Stopped::Keep(msg) => (msg.clone(), EXIT_FAILURE),
    };
    eprintln!("error: {why}");
    if let Err(e) = kept.record_stop(&why) {
        eprintln!("warning: {e}");
    }
    let n = kept.count();
    eprintln!(
        "note: {n} of the sweep's {total} runs finished and are kept in `{}`; nothing was written to `{}`",
        kept.folder().display(),
        out.display()
    );
    let missing = total - n;
    match stop {
        Stopped::Failed(f) => eprintln!("{}", failure_help(f, &format!("{missing} missing"))),
        _ => eprintln!(
            "help: to run only the {missing} missing and write `{}`:\n    {}",
            out.display(),
            resume_command(None)
        ),
    }
    code
}

/// After a shard stopped: where its finished runs are kept and how to continue; the exit
/// code (the error itself is said by the caller).
pub fn report_shard_stop(kept: &keep::KeptRuns, stop: &Stopped) -> i32 {
    let code = match stop {
        Stopped::Interrupted(signal) => interrupt::exit_code(*signal),
        _ => EXIT_FAILURE,
    };
    match kept.count() {
        0 => eprintln!("note: no run of this shard finished, so none is kept"),
        n => eprintln!(
            "note: {n} finished run(s) of this shard are kept in `{}`",
            kept.folder().display()
        ),
    }
    match stop {
        Stopped::Failed(f) => eprintln!("{}", failure_help(f, "missing runs of this shard")),
        _ => eprintln!(
            "help: to run only the shard's missing runs:\n    {}",
            resume_command(None)
        ),
    }
    code
}

/// What to do about a failed replicate. Every failure is deterministic (the replicate
/// draws the same numbers on every attempt), so say so: only the event cap can be raised
/// without changing any run.
fn failure_help(f: &RunFailure, missing: &str) -> String {
    let who = format!(
        "replicate {} of condition {} draws the same numbers on every attempt",
        f.replicate,
        f.condition + 1
    );
    if let Some(cap) = f.error.event_cap {
        let more = cap.saturating_mul(10).min(1_000_000_000_000_000_000);
        return format!(
            "help: {who}, so resuming as it is reaches the cap of {cap} events again; a larger cap changes no run (the kept ones stay valid). To run only the {missing} with ten times the cap:\n    {}",
            resume_command(Some(more))
        );
    }
    format!(
        "help: {who}, so resuming as it is fails the same way; a change to the scenario that fixes it changes the results too, and then the kept runs are refused (`--force` discards them). To retry only the {missing} as they are:\n    {}",
        resume_command(None)
    )
}

/// This process's command with `--resume` (and `--max-events N`, replacing one given).
fn resume_command(max_events: Option<u64>) -> String {
    let args: Vec<String> = std::env::args().collect();
    keep::resume_command(&args, max_events)
}

/// The kept runs of `out`, opened for this sweep, or the exit code after saying why not.
pub fn open(
    out: &Path,
    x: &crate::experiment::Experiment,
    prov: &crate::experiment::output::Provenance,
    opts: keep::KeepOptions,
) -> Result<keep::KeptRuns, i32> {
    keep::KeptRuns::open(out, x, prov, opts).map_err(|msg| {
        eprintln!("error: {msg}");
        EXIT_USAGE
    })
}
