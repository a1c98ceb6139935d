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
    assert!(row.ends_with(",,,"), "no sd, ci_low or ci_high: {row}");
    std::fs::remove_dir_all(&dest).unwrap();
}
