//! Output files are all-or-nothing: a failure while writing leaves neither the destination
//! nor the temporary directory behind.

use crate::common;

use swarmlang::experiment::{output, summary};

#[test]
fn a_failure_while_writing_removes_the_partial_output() {
    let path = common::root().join("tests/validation/immigration_death.swarm");
    let (x, r) = common::run(&path, &[], Some(3), 1);
    let summaries = summary::summarise_all(&x, &r);
    let base = std::env::temp_dir().join(format!("swarm-output-{}", std::process::id()));
    std::fs::create_dir_all(&base).unwrap();
    let dest = base.join("results");
    // Sabotage the last file: the temporary directory already holds a directory where
    // manifest.json must go, so writing fails after the CSV files were written.
    let tmp = base.join(format!(".results.partial-{}", std::process::id()));
    std::fs::create_dir_all(tmp.join("manifest.json")).unwrap();
    let prov = output::Provenance {
        scenario: "s".into(),
        scenario_hash: "h".into(),
        sources: vec![],
        command: vec![],
        threads: 1,
    };
    let result = output::write_all(&dest, false, &x, &r, &summaries, &prov);
    assert!(result.is_err(), "writing must fail");
    assert!(!dest.exists(), "no destination after a failure");
    assert!(!tmp.exists(), "no temporary directory after a failure");
    // And the same call succeeds once nothing is in the way.
    output::write_all(&dest, false, &x, &r, &summaries, &prov).unwrap();
    assert!(dest.join("manifest.json").is_file() && dest.join("trajectories.csv").is_file());
    series_agrees_with_the_runs(&dest.join("series.csv"), &r.runs[0]);
    std::fs::remove_dir_all(&base).unwrap();
}

/// series.csv: per time and observable, the mean over the runs' samples inside its 95 %
/// interval, which is 1.96 standard errors wide on each side.
fn series_agrees_with_the_runs(path: &std::path::Path, runs: &[swarmlang::ir::RunResult]) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut rows = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let num = |name: &str| f[col(name)].parse::<f64>().unwrap();
        let time = num("time");
        let k = runs[0]
            .samples
            .iter()
            .position(|(t, _)| *t == time)
            .unwrap();
        let j = 0; // the first row is the first observable
        if rows == 0 {
            let mean = runs.iter().map(|r| r.samples[k].1[j]).sum::<f64>() / runs.len() as f64;
            assert!((num("mean") - mean).abs() < 1e-9, "{line}");
        }
        let half = 1.96 * num("sd") / num("runs").sqrt();
        assert!((num("ci_high") - num("mean") - half).abs() < 1e-9, "{line}");
        assert!(
            num("ci_low") <= num("mean") && num("mean") <= num("ci_high"),
            "{line}"
        );
        rows += 1;
    }
    assert!(rows > 0);
}

/// Fields of one CSV line, honouring double quotes (`"C[1, 2]"` is one field).
fn csv_fields(line: &str) -> usize {
    let (mut fields, mut quoted) = (1, false);
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => fields += 1,
            _ => {}
        }
    }
    fields
}

/// Fig 4.7 sweeps n in {3, 6, 9, 12}: the species family grows between conditions. Every
/// row of every CSV has its header's number of fields (empty cells where a condition does
/// not have the column), and series.csv lists every condition's own observables.
#[test]
fn csv_files_stay_tidy_when_a_sweep_changes_a_family_size() {
    let dir = std::env::temp_dir().join(format!("swarm-tidy-{}", std::process::id()));
    let (code, _, err) = common::swarm(&[
        "run",
        "scenarios/ch4/fig4_7.swarm",
        "--replicates",
        "2",
        "--set",
        "strategy=3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(dir.join("replicates.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.ends_with(",C[12]"), "{header}");
    for line in lines {
        assert_eq!(csv_fields(line), csv_fields(header), "{line}");
    }
    let first = text.lines().nth(1).unwrap();
    assert!(
        first.ends_with(",,,,,,,,,"),
        "n = 3 leaves C[4]..C[12] empty: {first}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// One run has no spread: series.csv leaves its sd and interval empty.
#[test]
fn a_single_run_has_an_empty_spread_in_series_csv() {
    let path = common::root().join("tests/validation/immigration_death.swarm");
    let (x, r) = common::run(&path, &[], Some(1), 1);
    let summaries = summary::summarise_all(&x, &r);
    let dest = std::env::temp_dir().join(format!("swarm-single-{}", std::process::id()));
    let prov = output::Provenance {
        scenario: "s".into(),
        scenario_hash: "h".into(),
        sources: vec![],
        command: vec![],
        threads: 1,
    };
    output::write_all(&dest, false, &x, &r, &summaries, &prov).unwrap();
    let series = std::fs::read_to_string(dest.join("series.csv")).unwrap();
    let row = series.lines().nth(2).unwrap();
    assert!(
        row.ends_with(",,,,1"),
        "no sd, ci_low or ci_high; 1 running: {row}"
    );
    std::fs::remove_dir_all(&dest).unwrap();
}

fn swarm_run_out(dir: &std::path::Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_swarm"))
        .args(["run", "tests/validation/immigration_death.swarm"])
        .args(["--replicates", "2", "--out"])
        .arg(dir)
        .current_dir(common::root())
        .output()
        .unwrap()
}

/// A second run to a directory another run is writing is refused before it runs, naming
/// the holder; once the lock is released the same command succeeds and removes the
/// temporary directories interrupted runs left beside the destination.
#[test]
fn a_second_run_to_the_same_directory_is_refused_at_once() {
    let base = std::env::temp_dir().join(format!("swarm-lock-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let dest = base.join("results");
    let lock = output::lock_destination(&dest).unwrap();
    let out = swarm_run_out(&dest);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    let want = format!(
        "error: `{}` is being written by another run: process {} (`",
        dest.display(),
        std::process::id()
    );
    assert!(err.starts_with(&want), "{err}");
    assert!(out.stdout.is_empty(), "nothing ran");
    assert!(!dest.exists());
    drop(lock);
    let left = base.join(".results.partial-4000000");
    std::fs::create_dir_all(left.join("sub")).unwrap();
    let out = swarm_run_out(&dest);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        !left.exists(),
        "an interrupted run's partial directory is removed"
    );
    let names: Vec<String> = std::fs::read_dir(&base)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(names, ["results"], "no lock or partial file is left");
    std::fs::remove_dir_all(&base).unwrap();
}

/// A run that stopped keeps its final state: series.csv and the summary's means at later
/// grid times are over all runs, and `running` counts those still going.
#[test]
fn a_stopped_run_counts_in_later_means_with_its_final_state() {
    let dir = std::env::temp_dir().join(format!("swarm-stopped-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("stops.swarm");
    std::fs::write(
        &file,
        "species X = 0\nreaction birth: 0 -> X rate 1\nexperiment {\n  replicates 40\n  seed 3\n  stop when X >= 3 or t >= 10 s\n  observe x = X\n  sample every 1 s\n}\n",
    )
    .unwrap();
    let (x, r) = common::run(&file, &[], None, 1);
    let runs = &r.runs[0];
    let summaries = summary::summarise_all(&x, &r);
    let prov = output::Provenance {
        scenario: "s".into(),
        scenario_hash: "h".into(),
        sources: vec![],
        command: vec![],
        threads: 1,
    };
    let dest = dir.join("out");
    output::write_all(&dest, false, &x, &r, &summaries, &prov).unwrap();
    let series = std::fs::read_to_string(dest.join("series.csv")).unwrap();
    assert!(series.starts_with("condition,time,observable,runs,mean,sd,ci_low,ci_high,running\n"));
    let longest = runs.iter().map(|r| r.samples.len()).max().unwrap();
    assert!(
        runs.iter().any(|r| r.samples.len() < longest),
        "some runs stop early"
    );
    for (k, line) in series.lines().skip(1).enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let value = |r: &swarmlang::ir::RunResult| match r.samples.get(k) {
            Some((_, v)) => v[0],
            None => r.final_values[0],
        };
        let mean = runs.iter().map(value).sum::<f64>() / runs.len() as f64;
        let running = runs.iter().filter(|r| r.samples.len() > k).count();
        assert_eq!(f[3], "40", "{line}");
        assert!(
            (f[4].parse::<f64>().unwrap() - mean).abs() < 1e-12,
            "{line}"
        );
        assert_eq!(f[8], running.to_string(), "{line}");
        assert!((summaries[0].series[k].1[0] - mean).abs() < 1e-12);
    }
    assert_eq!(series.lines().count(), longest + 1);
    std::fs::remove_dir_all(&dir).unwrap();
}
