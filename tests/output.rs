//! Output files are all-or-nothing: a failure while writing leaves neither the destination
//! nor the temporary directory behind.

mod common;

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
    std::fs::remove_dir_all(&base).unwrap();
}
