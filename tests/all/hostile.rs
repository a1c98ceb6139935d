//! Regression inputs of issue 13 (trustworthy under hostile input): for each class of
//! problem found, an input and the exact diagnostic or behaviour expected.

use crate::common;
use std::path::{Path, PathBuf};

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swarm-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

/// `swarm ARGS` in `dir`: exit code, stdout, stderr.
pub(crate) fn swarm_in(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_swarm"))
        .args(args)
        .current_dir(dir)
        .env_remove("SWARMLANG_PROJECT")
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).to_string(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

const TAIL: &str = "species X = 0\nexperiment {\n  stop when t >= 1 s\n}\n";

/// The first line of each diagnostic message `swarm check` printed (after the code line).
fn messages(stderr: &str) -> Vec<String> {
    stderr
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("× "))
        .map(str::to_string)
        .collect()
}

#[test]
fn an_import_outside_the_project_is_refused() {
    let dir = scratch("outside");
    write(&dir.join("lib/secret.swarm"), "param zz = 1\n");
    write(
        &dir.join("proj/main.swarm"),
        &format!("import ../lib/secret\n{TAIL}"),
    );
    let (code, _, err) = swarm_in(&dir.join("proj"), &["check", "main.swarm"]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(
        messages(&err),
        [format!(
            "module `../lib/secret` is outside the project `{}`",
            dir.join("proj").canonicalize().unwrap().display()
        )],
        "{err}"
    );
    assert!(err.contains("SWARMLANG_PROJECT"), "{err}");
    // Named explicitly, the wider root allows it.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_swarm"))
        .args(["check", "proj/main.swarm"])
        .current_dir(&dir)
        .env("SWARMLANG_PROJECT", &dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A symlink to a file that is not a scenario is refused before it is read: nothing of
/// its text is shown.
#[cfg(unix)]
#[test]
fn a_symlink_to_a_system_file_is_never_echoed() {
    let dir = scratch("symlink");
    let secret = dir.join("outside/passwd");
    write(&secret, "root:x:0:0:root:/root:/bin/bash\n");
    std::fs::create_dir_all(dir.join("proj")).unwrap();
    std::os::unix::fs::symlink(&secret, dir.join("proj/pw.swarm")).unwrap();
    write(&dir.join("proj/main.swarm"), &format!("import pw\n{TAIL}"));
    let (code, out, err) = swarm_in(&dir.join("proj"), &["check", "main.swarm"]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(
        messages(&err),
        ["module `pw` is not a scenario file"],
        "{err}"
    );
    assert!(!err.contains("root:x") && !out.contains("root:x"), "{err}");
    // A symlinked .swarm file outside the project is refused the same way.
    let elsewhere = dir.join("outside/other.swarm");
    write(&elsewhere, "root:x:0:0\n");
    std::os::unix::fs::symlink(&elsewhere, dir.join("proj/other.swarm")).unwrap();
    write(
        &dir.join("proj/main.swarm"),
        &format!("import other\n{TAIL}"),
    );
    let (_, _, err) = swarm_in(&dir.join("proj"), &["check", "main.swarm"]);
    assert!(
        messages(&err)[0].starts_with("module `other` is outside the project"),
        "{err}"
    );
    assert!(!err.contains("root:x"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_two_file_import_cycle_names_both_files() {
    let dir = scratch("cycle");
    write(&dir.join("a.swarm"), &format!("import b\n{TAIL}"));
    write(&dir.join("b.swarm"), "import a\n");
    let (code, _, err) = swarm_in(&dir, &["check", "a.swarm"]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(
        messages(&err),
        ["import cycle: `a.swarm` imports `b`, which imports `a`"],
        "{err}"
    );
    write(&dir.join("c.swarm"), &format!("import c\n{TAIL}"));
    let (_, _, err) = swarm_in(&dir, &["check", "c.swarm"]);
    assert_eq!(messages(&err), ["module `c` imports itself"], "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

const SWEEP: &str = "param k = 1\nparam n = 3\nspecies C[i in 1..n] = 0\n\
    reaction r[i in 1..n]: 0 -> C[i] rate k / 1 s\n\
    experiment {\n  replicates 5\n  seed 9\n  sweep k in [0.5, 2]\n  stop when t >= 3 s\n}\n";

/// Adding a parameter nothing reads changes no draw; `--set` of a swept value draws what
/// that condition drew in the sweep.
#[test]
fn an_unused_parameter_changes_no_run() {
    let (x, r) = runs(SWEEP);
    let (x2, r2) = runs(&format!("param unused = 42\n{SWEEP}"));
    assert_eq!(r.runs, r2.runs);
    assert_eq!(x.conditions[1].key, x2.conditions[1].key);
    let m = common::model_text("pinned.swarm", SWEEP);
    let o = common::overrides(&m, &[("k", 2.0)], None);
    let pinned = swarmlang::experiment::prepare(&m, &o).unwrap();
    let rp = swarmlang::experiment::run(&pinned, 1, false).unwrap();
    assert_eq!(
        rp.runs[0], r.runs[1],
        "--set k=2 draws what the sweep's k = 2 drew"
    );
    // A parameter that is read does key the streams.
    let (_, r3) = runs(
        &SWEEP
            .replace("param n = 3", "param n = 3\nparam s = 1")
            .replace("rate k / 1 s", "rate k * s / 1 s"),
    );
    assert_ne!(
        r.runs, r3.runs,
        "a parameter the rates read keys the streams"
    );
}

fn runs(
    text: &str,
) -> (
    swarmlang::experiment::Experiment,
    swarmlang::experiment::Results,
) {
    let x = common::prepare_text("keys.swarm", text);
    let r = swarmlang::experiment::run(&x, 1, false).unwrap();
    (x, r)
}

const FAMILY: &str = "param kappa = 0.5\nparam n = 3\nspecies C[i in 1..n] = 0\n\
    reaction r[i in 1..n]: 0 -> C[i] rate kappa / 1 s\n\
    experiment {\n  replicates 2\n  stop when t >= 1 s\n}\n";

/// Command-line values a new user gets wrong: each is refused (or warned about) with a
/// message that says what is wrong, exit 2 for a usage error.
#[test]
fn command_line_mistakes_get_clear_messages() {
    let dir = scratch("cli");
    write(&dir.join("p.swarm"), FAMILY);
    let cases: &[(&[&str], i32, &str)] = &[
        (
            &["--set", "kappa=1", "--set", "kappa=2"],
            2,
            "error: --set: `kappa` is given twice; pin each parameter once",
        ),
        (
            &["--set", "kappa=true"],
            2,
            "error: --set kappa: `true` is a truth value, but `kappa` is a plain number",
        ),
        (
            &["--seed", "-1"],
            2,
            "error: invalid value '-1' for '--seed <SEED>': the seed is a whole number from 0 to 18446744073709551615, not `-1`",
        ),
        (
            &["--set", "n=0"],
            0,
            "warning: the species family `C` has no elements in 1 of 1 condition(s) (at n = 0): its index range is empty",
        ),
    ];
    for (args, code, first) in cases {
        let mut all = vec!["run", "p.swarm"];
        all.extend_from_slice(args);
        let (got, _, err) = swarm_in(&dir, &all);
        assert_eq!(got, *code, "{args:?}: {err}");
        assert_eq!(err.lines().next(), Some(*first), "{args:?}");
    }
    let (code, _, err) = swarm_in(&dir, &["check", "p.swarm"]);
    assert_eq!(code, 0, "{err}");
    // A huge value is shown in scientific notation, not as 309 digits.
    let (_, _, err) = swarm_in(&dir, &["run", "p.swarm", "--set", "n=1e308"]);
    let too_big = "expected a whole number of at most 10^15, found 1e308";
    assert_eq!(messages(&err), [too_big, too_big], "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A byte-order mark is not a syntax error, and `-` reads the scenario from standard input.
#[test]
fn a_byte_order_mark_and_standard_input_are_read() {
    let dir = scratch("bom");
    write(&dir.join("bom.swarm"), &format!("\u{feff}{FAMILY}"));
    let (code, out, err) = swarm_in(&dir, &["check", "bom.swarm"]);
    assert_eq!((code, out.as_str()), (0, "bom.swarm: ok\n"), "{err}");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_swarm"))
        .args(["run", "-"])
        .current_dir(&dir)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write as _;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(FAMILY.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("2 replicate(s)"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A unit after an expression (`v / s`) says how to write it, not "did you mean `S`?".
#[test]
fn a_unit_after_an_expression_says_how_to_write_it() {
    let text = "param v = 1\nspecies S = 9\nreaction d: S -> 0 rate v / s\nexperiment {\n  stop when t >= 1 s\n}\n";
    let path = common::root().join("scenarios/unit.swarm");
    let loaded = swarmlang::loader::load_source(&path, text.to_string()).unwrap();
    let checked = swarmlang::check::check(&loaded);
    let d: Vec<_> = checked
        .diagnostics
        .iter()
        .filter(|d| d.code == "SW001")
        .collect();
    assert_eq!(d.len(), 1, "{:?}", checked.diagnostics);
    assert_eq!(d[0].message, "`s` is not defined");
    assert_eq!(
        d[0].help.as_deref(),
        Some("`s` is a unit, and units follow a number: write `1 s` (`v[i] / 1 s`, `v[i] * 1 s`)")
    );
}

/// A textbook SIR model lints clean: its source S (starts above 0, only consumed) and its
/// recorded sink R are not "never produced" / "never consumed"; `frac`, read by an initial
/// count, is used.
#[test]
fn a_textbook_epidemic_lints_clean() {
    let text = "param beta = 0.3\nparam gamma = 0.1\nparam N = 100\nparam frac = 0.05\n\
        species I = round(N * frac)\nspecies S = N - round(N * frac)\nspecies R = 0\n\
        reaction infect: S + I -> 2 I rate beta\nreaction recover: I -> R rate gamma\n\
        experiment {\n  replicates 10\n  stop when I == 0 or t >= 100 s\n}\n";
    let path = common::root().join("scenarios/sir.swarm");
    let loaded = swarmlang::loader::load_source(&path, text.to_string()).unwrap();
    let d = swarmlang::lint::lint(&swarmlang::check::check(&loaded));
    assert!(d.is_empty(), "{d:?}");
}

/// A point-agent scenario run on the kilobot back-end has no `motion` entry: the run says
/// its robots stand still instead of reporting msd 0 without a word.
#[test]
fn robots_without_motion_are_warned_about() {
    let (code, _, err) = swarm_in(
        &common::root(),
        &[
            "run",
            "scenarios/ch5/fig5_11.swarm",
            "--backend",
            "kilobot",
            "--replicates",
            "2",
            "--set",
            "k_used=0.1",
            "--set",
            "change=0",
            "--set",
            "dv=0",
            "--set",
            "T_end=1s",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        err.lines().next().unwrap().starts_with(
            "warning: the kilobot experiment has no `motion` entry and its behaviour no motor action"
        ),
        "{err}"
    );
}

/// A timed change may read the parameter it changes (`k = k * 2` doubles it; it recursed
/// until the stack overflowed, found by the grammar-aware fuzzer); a circle of changes is
/// a diagnostic.
#[test]
fn a_timed_change_reading_its_own_parameter_doubles_it() {
    let text = "param k = 1\nspecies X = 0\nreaction r: 0 -> X rate k\nat 1 s: k = k * 2\n\
        at 2 s: k = k * 2\nexperiment {\n  replicates 400\n  seed 5\n  stop when t >= 3 s\n}\n";
    let (x, r) = runs(text);
    assert_eq!(x.conditions.len(), 1);
    // X(3 s) is Poisson with mean 1 + 2 + 4 = 7: 400 runs put the mean within 0.53 (4 sd).
    let mean = r.runs[0]
        .iter()
        .map(|run| run.final_state[0] as f64)
        .sum::<f64>()
        / 400.0;
    assert!((mean - 7.0).abs() < 0.53, "mean {mean}");
    let circle = "param a = 1\nparam b = 1\nspecies X = 0\nreaction r: 0 -> X rate a + b\n\
        at 1 s: a = b, b = a\nexperiment {\n  stop when t >= 3 s\n}\n";
    let path = common::root().join("scenarios/circle.swarm");
    let loaded = swarmlang::loader::load_source(&path, circle.to_string()).unwrap();
    let errors = swarmlang::experiment::check_errors(&swarmlang::check::check(&loaded));
    assert!(
        !errors.is_empty() && errors.iter().all(|d| d.code == "SW014"),
        "{errors:?}"
    );
}
