//! One fixed-seed summary per thesis scenario, as an insta snapshot, to catch any unintended
//! change of behaviour. Replicates are reduced to 20 per condition to keep CI fast.

mod common;

use swarmlang::experiment::summary::{render, summarise_all};

fn golden(file: &str, sets: &[(&str, f64)]) {
    let path = common::root().join("scenarios/ch4").join(file);
    let (x, r) = common::run(&path, sets, Some(20), 0);
    let text = render(file, &x, &summarise_all(&x, &r));
    let name = file.trim_end_matches(".swarm").to_string();
    insta::with_settings!({ snapshot_path => "../snapshots", prepend_module_to_snapshot => false }, {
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
