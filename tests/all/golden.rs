//! One fixed-seed summary per thesis scenario, as an insta snapshot, to catch any unintended
//! change of behaviour. Replicates are reduced to keep CI fast: 20 per condition on the
//! ssa back-end; on the kilobot back-end 1 or 2, and Fig 4.8 only for the step strategy
//! with n = 3; on the points back-end (ch. 5) 2 runs of one pinned condition per figure.

use crate::common;

use swarmlang::experiment::summary::{render, summarise_all};

fn golden(file: &str, sets: &[(&str, f64)]) {
    golden_in("ch4", file, sets, 20);
}

fn golden_in(chapter: &str, file: &str, sets: &[(&str, f64)], replicates: u64) {
    let path = common::root().join("scenarios").join(chapter).join(file);
    let (x, r) = common::run(&path, sets, Some(replicates), 0);
    let text = render(file, &x, &summarise_all(&x, &r));
    let name = file.trim_end_matches(".swarm").to_string();
    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!(format!("summary_{name}"), text);
    });
}

#[test]
fn fig4_5a_summary() {
    golden("fig4_5a.swarm", &[]);
}

#[test]
fn fig4_5b_summary() {
    golden("fig4_5b.swarm", &[]);
}

#[test]
fn fig4_7_summary() {
    golden("fig4_7.swarm", &[]);
}

#[test]
fn fig3_7b_summary() {
    golden_in("ch3", "fig3_7b.swarm", &[], 1);
}

#[test]
fn fig3_8_summary() {
    golden_in("ch3", "fig3_8.swarm", &[], 2);
}

#[test]
fn fig4_8_summary() {
    golden_in("ch4", "fig4_8.swarm", &[("strategy", 3.0), ("n", 3.0)], 1);
}

#[test]
fn fig4_2_summary() {
    golden_in("ch4", "fig4_2.swarm", &[("sigma2", 0.0), ("kappa", 0.8)], 2);
}

#[test]
fn fig5_9_10_summary() {
    let sets = [("rule_used", 0.0), ("change", 1.0), ("dv", 0.3)];
    golden_in("ch5", "fig5_9_10.swarm", &sets, 2);
}

#[test]
fn fig5_11_summary() {
    let sets = [("k_used", 0.2), ("change", 0.0), ("dv", 0.3)];
    golden_in("ch5", "fig5_11.swarm", &sets, 2);
}

#[test]
fn fig5_12_summary() {
    let sets = [("alpha_used", 0.01), ("change", 1.0), ("dv", 0.3)];
    golden_in("ch5", "fig5_12.swarm", &sets, 2);
}

#[test]
fn fig5_13_summary() {
    golden_in(
        "ch5",
        "fig5_13.swarm",
        &[("rule_used", 0.0), ("Cr", 0.05)],
        2,
    );
}

#[test]
fn fig5_14_summary() {
    golden_in(
        "ch5",
        "fig5_14.swarm",
        &[("rule_used", 0.0), ("D", 50.0)],
        2,
    );
}

#[test]
fn fig5_15_summary() {
    golden_in("ch5", "fig5_15.swarm", &[("rule_used", 0.0)], 1);
}
