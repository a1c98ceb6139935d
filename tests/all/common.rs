//! Helpers shared by the integration tests: load, check, prepare and run a scenario.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use swarmlang::experiment::{self, Experiment, Overrides, Results};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Load and check a scenario; panics with rendered diagnostics if it has errors.
pub fn model(path: &Path) -> swarmlang::check::Model {
    let (sources, checked) = swarmlang::check::load_and_check(path);
    let checked = checked
        .unwrap_or_else(|e| panic!("{}", swarmlang::diagnostic::render(&sources, &e, false)));
    assert!(
        !checked.has_errors(),
        "{}",
        swarmlang::diagnostic::render(&sources, &checked.diagnostics, false)
    );
    checked.model
}

/// `--set`-style overrides by name.
pub fn overrides(
    model: &swarmlang::check::Model,
    sets: &[(&str, f64)],
    replicates: Option<u64>,
) -> Overrides {
    let params = sets
        .iter()
        .map(|(n, v)| {
            (
                model
                    .param_index(n)
                    .unwrap_or_else(|| panic!("no parameter {n}")),
                *v,
            )
        })
        .collect();
    Overrides {
        params,
        replicates,
        seed: None,
        backend: None,
    }
}

pub fn run(
    path: &Path,
    sets: &[(&str, f64)],
    replicates: Option<u64>,
    threads: usize,
) -> (Experiment, Results) {
    let m = model(path);
    let x = experiment::prepare(&m, &overrides(&m, sets, replicates))
        .unwrap_or_else(|e| panic!("{e:?}"));
    let r = experiment::run(&x, threads, false).unwrap_or_else(|e| panic!("{e:?}"));
    (x, r)
}

/// Load, check and prepare a scenario given as text, as if it were `scenarios/NAME`.
/// The checked model of a scenario given as text (no errors allowed).
pub fn model_text(name: &str, text: &str) -> swarmlang::check::Model {
    let path = root().join("scenarios").join(name);
    let loaded = swarmlang::loader::load_source(&path, text.to_string())
        .unwrap_or_else(|(_, e)| panic!("{e:?}"));
    let checked = swarmlang::check::check(&loaded);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    checked.model
}

pub fn prepare_text(name: &str, text: &str) -> Experiment {
    let path = root().join("scenarios").join(name);
    let loaded = swarmlang::loader::load_source(&path, text.to_string())
        .unwrap_or_else(|(_, e)| panic!("{e:?}"));
    let checked = swarmlang::check::check(&loaded);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    experiment::prepare(&checked.model, &Overrides::default()).unwrap_or_else(|e| panic!("{e:?}"))
}

/// Run the `swarm` binary in the repository's root: (exit code, -1 if a signal ended it;
/// stdout; stderr).
pub fn swarm(args: &[&str]) -> (i32, String, String) {
    swarm_in(&root(), args)
}

/// [`swarm`] in `dir`.
pub fn swarm_in(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_swarm"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    outcome(out)
}

/// [`swarm`] with `stdin` written to its standard input.
pub fn swarm_stdin(args: &[&str], stdin: &str) -> (i32, String, String) {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_swarm"));
    piped(command.args(args).current_dir(root()), stdin)
}

/// Run `command` with `stdin` written to its standard input: (exit code, -1 if a signal
/// ended it; stdout; stderr).
pub fn piped(command: &mut std::process::Command, stdin: &str) -> (i32, String, String) {
    use std::io::Write;
    use std::process::Stdio;
    let mut child = command
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    outcome(child.wait_with_output().unwrap())
}

fn outcome(out: std::process::Output) -> (i32, String, String) {
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// Every file of `a` is in `b` with the same bytes, and `b` has no others, except
/// `invocation.json`: the command that made each (and the threads it ran on).
pub fn assert_same_outputs(a: &Path, b: &Path) {
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(a), names(b), "{} vs {}", a.display(), b.display());
    for name in names(a) {
        let (x, y) = (
            std::fs::read(a.join(&name)).unwrap(),
            std::fs::read(b.join(&name)).unwrap(),
        );
        if name == "invocation.json" {
            let keys = |bytes: &[u8]| {
                let v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
                v.as_object().unwrap().keys().cloned().collect::<Vec<_>>()
            };
            assert_eq!(
                keys(&x),
                ["command", "threads"],
                "{name} of {}",
                a.display()
            );
            assert_eq!(keys(&x), keys(&y));
        } else {
            assert!(
                x == y,
                "{name} of {} differs from {}'s",
                b.display(),
                a.display()
            );
        }
    }
}
