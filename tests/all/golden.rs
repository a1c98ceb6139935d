//! Thesis scenarios against their recorded results, two ways.
//!
//! - **Statistical snapshots** (`scenarios/chN/NAME.stats`, written by `swarm snapshot`):
//!   each scenario reruns at the snapshot's run count, pinned parameters and seed + 1, and
//!   `experiment::snapshot::compare` tests every outcome count (Fisher) and mean (Welch),
//!   Holm at alpha = 0.01. A change of random streams passes; a change of the model's
//!   distributions fails, naming the condition and quantity. Run counts: 100 per condition
//!   on ssa (50 for Fig 4.5b), 40-100 of one pinned condition on points, 6-50 on kilobot (Fig 6.7:
//!   8 one-hour foraging runs at alpha = 10, d2 = 0.6 m; reduced to keep CI
//!   within minutes). Refresh after an intended change with
//!   `swarm test --snapshot --update scenarios/chN/NAME.swarm` and review the diff.
//! - **One exact fingerprint per back-end** (insta snapshots `summary_*`), for the
//!   determinism contract only: the same seed gives the same bytes. They are re-recorded
//!   whenever the draws change (`INSTA_UPDATE=always`), which says nothing about the model.

use crate::common;

use swarmlang::experiment::snapshot::{self, Snapshot};
use swarmlang::experiment::summary::{render, summarise_all};
use swarmlang::experiment::{self, Overrides};

fn fingerprint(chapter: &str, file: &str, sets: &[(&str, f64)], replicates: u64) {
    let path = common::root().join("scenarios").join(chapter).join(file);
    let (x, r) = common::run(&path, sets, Some(replicates), 0);
    let text = render(file, &x, &summarise_all(&x, &r));
    let name = file.trim_end_matches(".swarm").to_string();
    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!(format!("summary_{name}"), text);
    });
}

/// Rerun a scenario as its statistical snapshot records it (seed + 1) and compare.
fn statistical(chapter: &str, file: &str) {
    let path = common::root().join("scenarios").join(chapter).join(file);
    let stats = path.with_extension("stats");
    let text = std::fs::read_to_string(&stats)
        .unwrap_or_else(|e| panic!("{}: {e}; write it with `swarm snapshot`", stats.display()));
    let old = Snapshot::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", stats.display()));
    let model = common::model(&path);
    let params = old
        .pinned
        .iter()
        .map(|(n, v)| (model.param_index(n).expect("pinned parameter exists"), *v))
        .collect();
    let over = Overrides {
        params,
        replicates: Some(old.conditions[0].runs as u64),
        seed: Some(old.seed + 1),
        backend: None,
    };
    let x = experiment::prepare(&model, &over).unwrap_or_else(|e| panic!("{e:?}"));
    let r = experiment::run(&x, 0, false).expect("runs");
    let new = snapshot::take(&path.display().to_string(), &x, &r);
    let (rows, missing) = snapshot::compare(&old, &new, 0.01);
    assert!(
        missing.is_empty() && rows.iter().all(|c| !c.differs),
        "{file} against {}:\n{}",
        stats.display(),
        snapshot::render(&rows, &missing)
    );
    assert!(
        rows.len() >= old.conditions.len(),
        "every condition is compared"
    );
}

// One exact fingerprint per back-end.

#[test]
fn fig4_7_fingerprint_ssa() {
    fingerprint("ch4", "fig4_7.swarm", &[], 20);
}

#[test]
fn fig4_8_fingerprint_kilobot() {
    fingerprint("ch4", "fig4_8.swarm", &[("strategy", 3.0), ("n", 3.0)], 1);
}

#[test]
fn fig5_11_fingerprint_points() {
    let sets = [("k_used", 0.2), ("change", 0.0), ("dv", 0.3)];
    fingerprint("ch5", "fig5_11.swarm", &sets, 2);
}

// Statistical snapshots.

#[test]
fn fig4_5a_statistics() {
    statistical("ch4", "fig4_5a.swarm");
}

#[test]
fn fig4_5b_statistics() {
    statistical("ch4", "fig4_5b.swarm");
}

#[test]
fn fig3_7b_statistics() {
    statistical("ch3", "fig3_7b.swarm");
}

#[test]
fn fig3_8_statistics() {
    statistical("ch3", "fig3_8.swarm");
}

#[test]
fn fig4_2_statistics() {
    statistical("ch4", "fig4_2.swarm");
}

#[test]
fn fig5_9_10_statistics() {
    statistical("ch5", "fig5_9_10.swarm");
}

#[test]
fn fig5_12_statistics() {
    statistical("ch5", "fig5_12.swarm");
}

#[test]
fn fig5_13_statistics() {
    statistical("ch5", "fig5_13.swarm");
}

#[test]
fn fig5_14_statistics() {
    statistical("ch5", "fig5_14.swarm");
}

#[test]
fn fig5_15_statistics() {
    statistical("ch5", "fig5_15.swarm");
}

#[test]
fn fig6_7_statistics() {
    statistical("ch6", "fig6_7.swarm");
}
