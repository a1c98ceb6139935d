//! The `swarm` binary as users run it: exit codes, messages, output files.

use crate::common::{self, swarm};

#[test]
fn check_exits_zero_on_a_clean_file_and_one_on_errors() {
    assert_eq!(swarm(&["check", "scenarios/ch4/fig4_7.swarm"]).0, 0);
    let (code, _, err) = swarm(&["check", "tests/fixtures/invalid/units.swarm"]);
    assert_eq!(code, 1);
    assert!(err.contains("SW005"), "{err}");
}

#[test]
fn usage_errors_exit_two() {
    assert_eq!(swarm(&["frobnicate"]).0, 2);
    assert_eq!(swarm(&["run"]).0, 2);
    let (code, _, err) = swarm(&["run", "scenarios/ch4/fig4_7.swarm", "--set", "kapa=1"]);
    assert_eq!(code, 2);
    assert!(err.contains("did you mean `kappa`"), "{err}");
    let (code, _, err) = swarm(&["run", "scenarios/ch4/fig4_7.swarm", "--set", "tau0=5"]);
    assert_eq!(code, 2);
    assert!(err.contains("tau0"), "{err}");
}

#[test]
fn a_missing_file_is_named() {
    let (code, _, err) = swarm(&["check", "no/such/file.swarm"]);
    assert_eq!(code, 1);
    assert!(err.contains("no/such/file.swarm"), "{err}");
}

#[test]
fn run_writes_csv_and_a_manifest_and_refuses_to_overwrite() {
    let dir = std::env::temp_dir().join(format!("swarm-cli-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let args = [
        "run",
        "scenarios/ch4/fig4_7.swarm",
        "--set",
        "strategy=3",
        "--set",
        "n=3",
        "--replicates",
        "5",
        "--out",
        d,
    ];
    let (code, out, err) = swarm(&args);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("correct"), "{out}");
    for f in [
        "replicates.csv",
        "conditions.csv",
        "manifest.json",
        "invocation.json",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let invocation: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("invocation.json")).unwrap())
            .unwrap();
    assert!(invocation["command"].is_array() && invocation["threads"].is_number());
    let replicates = std::fs::read_to_string(dir.join("replicates.csv")).unwrap();
    assert_eq!(
        replicates.lines().count(),
        6,
        "a header and one row per replicate"
    );
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["seed"], 2019);
    assert_eq!(manifest["scenario_sha256"].as_str().unwrap().len(), 64);
    // Each source with where it resolved and its own SHA-256 (the built-in library's too).
    let sources = manifest["sources"].as_array().unwrap();
    assert!(sources.len() >= 2, "{sources:?}");
    assert!(
        sources[1]["path"]
            .as_str()
            .unwrap()
            .starts_with("<swarmlang>/stdlib/")
    );
    let text = std::fs::read_to_string(common::root().join("scenarios/ch4/fig4_7.swarm")).unwrap();
    use sha2::Digest;
    let own: String = sha2::Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(sources[0]["sha256"], own.as_str());
    assert_eq!(manifest["conditions"][0]["parameters"]["strategy"], 3.0);
    let (code, _, err) = swarm(&args);
    assert_eq!(code, 2, "refused before running");
    assert!(err.contains("--force"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failed_run_leaves_no_output_directory() {
    let dir = std::env::temp_dir().join(format!("swarm-cli-fail-{}", std::process::id()));
    let scenario = std::env::temp_dir().join(format!("swarm-neg-{}.swarm", std::process::id()));
    std::fs::write(&scenario, "species X = 5\nreaction r: X -> 0 propensity 1 - t / (1 s)\nexperiment {\n stop when t >= 5 s\n}\n").unwrap();
    let (code, _, err) = swarm(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("reaction `r`"), "{err}");
    assert!(!dir.exists());
    std::fs::remove_file(scenario).unwrap();
}

#[test]
fn lint_lists_its_rules_with_codes() {
    let (code, out, _) = swarm(&["lint", "--rules"]);
    assert_eq!(code, 0);
    for c in ["SW001", "SW101", "SW103", "SW104", "SW105", "SW106"] {
        assert!(out.contains(c), "{c} missing from\n{out}");
    }
}

#[test]
fn running_a_module_says_there_is_no_experiment() {
    let (code, _, err) = swarm(&["run", "stdlib/decision/cdci.swarm"]);
    assert_eq!(code, 1);
    assert!(err.contains("declares no experiment"), "{err}");
}

#[test]
fn out_refuses_the_current_directory() {
    let (code, _, err) = swarm(&[
        "run",
        "scenarios/ch4/fig4_7.swarm",
        "--replicates",
        "1",
        "--out",
        ".",
        "--force",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("current directory"), "{err}");
    assert!(
        common::root().join("Cargo.toml").is_file(),
        "nothing was removed"
    );
}

/// `--force` replaces an earlier output directory, never one holding anything else: the
/// user's file survives, and the refusal comes before any run.
#[test]
fn force_replaces_only_an_earlier_output_directory() {
    let dir = std::env::temp_dir().join(format!("swarm-cli-force-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("thesis.tex"), "precious").unwrap();
    let d = dir.to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "run",
            "scenarios/ch4/fig4_7.swarm",
            "--replicates",
            "2",
            "--set",
            "strategy=3",
            "--set",
            "n=3",
            "--out",
            d,
        ];
        args.extend_from_slice(extra);
        swarm(&args)
    };
    let (code, _, err) = run(&["--force"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("thesis.tex"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("thesis.tex")).unwrap(),
        "precious"
    );
    std::fs::remove_file(dir.join("thesis.tex")).unwrap();
    assert_eq!(run(&[]).0, 0);
    let (code, _, err) = run(&["--force"]);
    assert_eq!(code, 0, "an earlier output is replaced: {err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Output into a pipe nobody reads (`swarm ... | head` after head has quit) ends the
/// process by SIGPIPE, as Unix tools do, not by a panic message.
#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_the_output_without_a_panic() {
    use std::os::unix::process::ExitStatusExt;
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_swarm"))
        .args(["lint", "--rules"])
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.signal(), Some(libc::SIGPIPE), "{:?}", out.status);
}

/// `swarm run --track`: a time on an agent back-end, checked as `track every` is (its
/// limits point at the option's value); nothing to track on the SSA; not with --shard.
#[test]
fn track_from_the_command_line_is_checked_like_track_every() {
    let fig = "scenarios/ch5/fig5_15.swarm";
    let (code, _, err) = swarm(&["run", fig, "--replicates", "1", "--track", "2 m"]);
    assert_eq!(code, 2);
    assert!(err.contains("--track: `2 m` is not a time"), "{err}");
    let (code, _, err) = swarm(&["run", fig, "--replicates", "1", "--track", "1 ms"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("SW008") && err.contains("--track:1:1") && err.contains("too many poses"),
        "{err}"
    );
    let ssa = "scenarios/ch4/fig4_7.swarm";
    let (code, _, err) = swarm(&["run", ssa, "--track", "1 s"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("back-end `ssa` has no robots to track"),
        "{err}"
    );
    let (code, _, err) = swarm(&["run", fig, "--track", "1 s", "--shard", "1/2", "--out", "x"]);
    assert_eq!(code, 2);
    assert!(err.contains("--shard"), "{err}");
}
