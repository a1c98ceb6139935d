//! `swarm run FILE --out DIR` keeps each run as it finishes (`.DIR.runs/`): a sweep that
//! failed part-way (the event cap) or was interrupted (SIGTERM, then a cut record on disk)
//! says where its finished runs are and the command that continues it, and `--resume`
//! runs only the missing replicates and writes the output of an uninterrupted run, byte
//! for byte, on any thread count. Kept runs of another sweep, of an edited scenario, or
//! met without `--resume` are refused (exit 2) unless `--force` discards them (never a file
//! swarm did not write); a resume under a lower cap reruns the kept runs that took more
//! events than it allows; a failure no cap causes is said to recur.

use crate::common::{assert_same_outputs, swarm_in};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swarm-resume-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Two conditions: a = 10 takes about 400 events a run, a = 100 about 4,000; sampled, so
/// trajectories.csv and series.csv are compared too.
const SWEEP: &str = "param a = 1\nspecies X = 0\nreaction birth: 0 -> X rate a\nreaction death: X -> 0 rate 1\nexperiment {\n  sweep a in [10, 100]\n  replicates 3\n  sample every 1 s\n  stop when t >= 20 s\n}\n";

fn run(dir: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec!["run", "f.swarm"];
    args.extend(extra);
    swarm_in(dir, &args)
}

/// The summary without its last line (`wrote DIR`).
fn summary(stdout: &str) -> &str {
    stdout
        .trim_end()
        .rsplit_once('\n')
        .map_or(stdout, |(s, _)| s)
}

#[test]
fn a_sweep_failed_at_the_event_cap_resumes_to_the_uninterrupted_output() {
    let dir = scratch("cap");
    std::fs::write(dir.join("f.swarm"), SWEEP).unwrap();
    let (code, full, err) = run(&dir, &["--threads", "2", "--out", "full"]);
    assert_eq!(code, 0, "{err}");
    // On one thread the jobs run in order: condition 1's three replicates finish, then
    // condition 2's first reaches the cap.
    let failing = ["--threads", "1", "--out", "part", "--max-events", "2000"];
    let (code, _, err) = run(&dir, &failing);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("run failed in condition 2 replicate 0"),
        "{err}"
    );
    assert!(
        err.contains("3 of the sweep's 6 runs finished and are kept in `")
            && err.contains(".part.runs`"),
        "{err}"
    );
    assert!(
        err.contains("draws the same numbers on every attempt")
            && err.contains(
                "\n    swarm run f.swarm --threads 1 --out part --resume --max-events 20000\n"
            ),
        "{err}"
    );
    assert!(!dir.join("part").exists());
    // Resuming as it is fails the same way and keeps what it had.
    let (code, _, err) = run(&dir, &[&failing[..], &["--resume"]].concat());
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("resuming: 3 of the sweep's 6 runs are kept")
            && err.contains("run failed in condition 2 replicate 0"),
        "{err}"
    );
    // The suggested cap: the three missing run, on another thread count.
    let resume = [
        "--threads",
        "2",
        "--out",
        "part",
        "--resume",
        "--max-events",
        "20000",
    ];
    let (code, resumed, err) = run(&dir, &resume);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("running the other 3"), "{err}");
    assert_eq!(summary(&resumed), summary(&full));
    assert_same_outputs(&dir.join("full"), &dir.join("part"));
    assert!(
        !dir.join(".part.runs").exists(),
        "the kept runs are removed"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_interrupted_sweep_resumes_to_the_uninterrupted_output() {
    let dir = scratch("signal");
    // 2,000 runs of about 60,000 events: seconds of work, far longer than the wait for
    // the first kept run.
    let text = "species X = 0\nreaction birth: 0 -> X rate 3000\nreaction death: X -> 0 rate 1\nexperiment {\n  replicates 2000\n  stop when t >= 10 s\n}\n";
    std::fs::write(dir.join("f.swarm"), text).unwrap();
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_swarm"))
        .args(["run", "f.swarm", "--threads", "1", "--out", "part"])
        .current_dir(&dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let log = dir.join(".part.runs/runs.log");
    let started = std::time::Instant::now();
    while std::fs::metadata(&log).map_or(0, |m| m.len()) == 0 {
        assert!(started.elapsed().as_secs() < 60, "no run was kept");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // SAFETY: signalling the child this test started and still owns.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(128 + libc::SIGTERM), "{err}");
    assert!(
        err.contains("interrupted (signal 15)")
            && err.contains("runs finished and are kept in `")
            && err.contains("\n    swarm run f.swarm --threads 1 --out part --resume\n"),
        "{err}"
    );
    // A record cut short, as a second signal or a kill while writing leaves one.
    let mut bytes = std::fs::read(&log).unwrap();
    bytes.extend_from_slice(&[200, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3]);
    std::fs::write(&log, bytes).unwrap();
    let (code, resumed, err) = run(&dir, &["--threads", "2", "--out", "part", "--resume"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("note: resuming: "), "{err}");
    let (code, full, err) = run(&dir, &["--threads", "2", "--out", "full"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(summary(&resumed), summary(&full));
    assert_same_outputs(&dir.join("full"), &dir.join("part"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A failed attempt with the three runs of condition 1 kept (about 400 events each).
fn failed_attempt(name: &str) -> PathBuf {
    let dir = scratch(name);
    std::fs::write(dir.join("f.swarm"), SWEEP).unwrap();
    let (code, _, err) = run(
        &dir,
        &["--threads", "1", "--out", "o", "--max-events", "2000"],
    );
    assert_eq!(code, 1, "{err}");
    dir
}

#[test]
fn kept_runs_are_resumed_only_by_their_own_sweep() {
    let dir = failed_attempt("refused");
    let (code, _, err) = run(&dir, &["--out", "o"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("keeps 3 finished run(s) of `f.swarm` from an unfinished run of this sweep; continue it with --resume"),
        "{err}"
    );
    let (code, _, err) = run(&dir, &["--out", "o", "--resume", "--seed", "9"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("from another sweep than this one (the kept runs': seed 1, not 9)")
            && err.contains("(`swarm run f.swarm --threads 1 --out o --max-events 2000 --resume`; if it stopped at its cap of 2000 events, a larger --max-events changes no run)")
            && err.contains("pass --force to discard them"),
        "{err}"
    );
    // An edited scenario (the same model, reformatted) is another sweep too.
    std::fs::write(dir.join("f.swarm"), format!("{SWEEP}\n")).unwrap();
    let (code, _, err) = run(&dir, &["--out", "o", "--resume"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("scenario (SHA-256 of its sources)"), "{err}");
    // --force discards them and runs everything, but never a file swarm did not write.
    let notes = dir.join(".o.runs/notes.txt");
    std::fs::write(&notes, "mine").unwrap();
    let (code, _, err) = run(&dir, &["--out", "o", "--resume", "--force"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("refusing to remove") && err.contains("`notes.txt`"),
        "{err}"
    );
    std::fs::remove_file(&notes).unwrap();
    let (code, _, err) = run(&dir, &["--out", "o", "--resume", "--force"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("running all 6"), "{err}");
    assert!(dir.join("o/replicates.csv").is_file() && !dir.join(".o.runs").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run kept under a larger cap that took more events than the resume allows is run
/// again (and fails, as it would in an uninterrupted run under that cap).
#[test]
fn a_resume_under_a_lower_cap_reruns_the_runs_it_would_not_allow() {
    let dir = failed_attempt("lower");
    let (code, _, err) = run(
        &dir,
        &[
            "--threads",
            "1",
            "--out",
            "o",
            "--resume",
            "--max-events",
            "100",
        ],
    );
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("none of the sweep's 6 runs is kept for it")
            && err.contains("run failed in condition 1 replicate 0")
            && err.contains("reached 100 events"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_event_cap_option_is_checked() {
    let dir = scratch("option");
    std::fs::write(dir.join("f.swarm"), SWEEP).unwrap();
    let (code, _, err) = run(&dir, &["--max-events", "ten"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("`ten` is not a number of events"), "{err}");
    let (code, _, err) = run(&dir, &["--max-events", "0"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("`max_events` is 0") && err.contains("--max-events"),
        "{err}"
    );
    let (code, _, err) = run(&dir, &["--max-events", "1e9", "--backend", "points"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("only the ssa back-end caps"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A failure the cap does not cause (a negative propensity at a = 1) recurs on every
/// attempt: the message says so, and that fixing it changes the results.
#[test]
fn a_failure_a_larger_cap_cannot_fix_is_said_to_recur() {
    let dir = scratch("negative");
    let text = "param a = 0\nspecies X = 0\nreaction r: 0 -> 3 X propensity 2 - a * X\nexperiment {\n  sweep a in [0, 1]\n  replicates 2\n  stop when t >= 5 s\n}\n";
    std::fs::write(dir.join("f.swarm"), text).unwrap();
    let (code, _, err) = run(&dir, &["--threads", "1", "--out", "o"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("run failed in condition 2 replicate 0: the propensity of reaction `r` is -1")
            && err.contains("2 of the sweep's 4 runs finished and are kept")
            && err.contains("so resuming as it is fails the same way")
            && err.contains("changes the results too")
            && !err.contains("--max-events"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A shard keeps its finished runs too: shard 1 of 2 reaches the event cap at its third
/// job (condition 2) after two kept runs; resumed with the suggested cap it runs only that
/// one, and the two shards merge to the single run's output, byte for byte.
#[test]
fn a_failed_shard_keeps_its_runs_and_resumes_to_the_merged_output() {
    let dir = scratch("shard");
    std::fs::write(dir.join("f.swarm"), SWEEP).unwrap();
    let (code, _, err) = run(&dir, &["--out", "full"]);
    assert_eq!(code, 0, "{err}");
    let failing = [
        "--threads",
        "1",
        "--shard",
        "1/2",
        "--out",
        "s1",
        "--max-events",
        "2000",
    ];
    let (code, _, err) = run(&dir, &failing);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("shard 1/2: run failed in condition 2 replicate 1"),
        "{err}"
    );
    assert!(
        err.contains("2 finished run(s) of this shard are kept in `") && err.contains(".s1.runs`"),
        "{err}"
    );
    assert!(
        err.contains("--shard 1/2 --out s1 --resume --max-events 20000\n"),
        "{err}"
    );
    let resume = [
        "--shard",
        "1/2",
        "--out",
        "s1",
        "--resume",
        "--max-events",
        "20000",
    ];
    let (code, out, err) = run(&dir, &resume);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("resuming: 2 of this shard's 3 runs are kept")
            && err.contains("running the other 1"),
        "{err}"
    );
    assert!(
        out.contains("shard 1/2 ran 3 of the sweep's 6 runs"),
        "{out}"
    );
    assert!(!dir.join(".s1.runs").exists(), "the kept runs are removed");
    let (code, _, err) = run(&dir, &["--shard", "2/2", "--out", "s2"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = swarm_in(&dir, &["merge", "merged", "s1", "s2"]);
    assert_eq!(code, 0, "{err}");
    assert_same_outputs(&dir.join("full"), &dir.join("merged"));
    std::fs::remove_dir_all(&dir).unwrap();
}
