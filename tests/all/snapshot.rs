//! Statistical snapshots: a change of seed passes (false alarms at most at the level over
//! many seeds), a small change of the model is caught (power), and the commands exit as
//! documented.

use crate::common;
use swarmlang::experiment::snapshot::{self, Snapshot};
use swarmlang::experiment::{self, Overrides};

fn snapshot_of(text: &str, seed: u64, replicates: u64) -> Snapshot {
    let path = common::root().join("scenarios/snapshot_test.swarm");
    let loaded = swarmlang::loader::load_source(&path, text.to_string()).unwrap();
    let checked = swarmlang::check::check(&loaded);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    let over = Overrides {
        seed: Some(seed),
        replicates: Some(replicates),
        ..Default::default()
    };
    let x = experiment::prepare(&checked.model, &over).unwrap();
    let r = experiment::run(&x, 1, false).unwrap();
    snapshot::take("snapshot_test.swarm", &x, &r)
}

/// Immigration-death with a decision: an outcome share, a time and two observables.
const MODEL: &str = "param b = 2\nspecies X = 0\nreaction arrive: 0 -> X rate b\n\
    reaction leave: X -> 0 rate 0.5\nexperiment {\n  stop when X >= 6 or t >= 4 s\n\
    outcome high when X >= 6\n  outcome low otherwise\n  observe x = X\n}\n";

/// The same model, another seed: Holm at alpha = 0.01 over the file's comparisons flags a
/// file at most 1 % of the time. 200 seeds: 2 expected, more than 8 has probability
/// about 2e-4 if the level holds.
#[test]
fn a_new_seed_differs_at_most_at_the_stated_level() {
    let mut alarms = 0;
    for seed in 0..200 {
        let old = snapshot_of(MODEL, seed, 200);
        let new = snapshot_of(MODEL, seed + 10_000, 200);
        let (rows, missing) = snapshot::compare(&old, &new, 0.01);
        assert!(
            missing.is_empty() && rows.len() == 4,
            "{missing:?} {}",
            rows.len()
        );
        alarms += rows.iter().any(|c| c.differs) as usize;
    }
    assert!(alarms <= 8, "{alarms} false alarms in 200");
}

/// CDCI at n = 6, kappa = 0.9, r = 100 against r = 90 (a 10 % change of the interaction
/// rate), 300 runs each: the decision time moves by about 4 standard errors, so every one of
/// 5 seed pairs catches it.
#[test]
fn a_ten_percent_change_of_the_interaction_rate_is_caught() {
    let cdci = |r: u32| {
        format!(
            "import stdlib/decision/cdci with {{ n = 6, kappa = 0.9, r = {r} }}\nexperiment {{\n\
             stop when max(C) >= 0.8 * S or t >= 10 s\n\
             outcome correct when max(C) >= 0.8 * S and argmax(C) == 1\n\
             outcome wrong when max(C) >= 0.8 * S\n  outcome deadlock otherwise\n}}\n"
        )
    };
    for seed in 0..5 {
        let old = snapshot_of(&cdci(100), seed, 300);
        let same = snapshot_of(&cdci(100), seed + 100, 300);
        let changed = snapshot_of(&cdci(90), seed + 100, 300);
        let (rows, _) = snapshot::compare(&old, &changed, 0.01);
        let caught: Vec<&str> = rows
            .iter()
            .filter(|c| c.differs)
            .map(|c| c.quantity.as_str())
            .collect();
        assert!(
            caught.contains(&"mean decision_time"),
            "seed {seed}: {caught:?}"
        );
        let (rows, _) = snapshot::compare(&old, &same, 0.01);
        assert!(
            rows.iter().all(|c| !c.differs),
            "seed {seed}: a new seed alone differs"
        );
    }
}

/// `swarm ARGS`: its exit code and its stdout followed by its stderr.
fn swarm(args: &[&str]) -> (i32, String) {
    let (code, out, err) = crate::common::swarm(args);
    (code, out + &err)
}

#[test]
fn snapshot_then_test_then_a_changed_model_fails() {
    let dir = std::env::temp_dir().join(format!("swarm-snap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("model.swarm");
    std::fs::write(
        &file,
        MODEL.replace("experiment {", "experiment {\n  replicates 300"),
    )
    .unwrap();
    let f = file.to_str().unwrap();
    let (code, out) = swarm(&["test", "--snapshot", f]);
    assert_eq!(code, 1, "no snapshot yet: {out}");
    assert!(out.contains("swarm snapshot"), "{out}");
    assert_eq!(swarm(&["snapshot", f]).0, 0);
    assert!(dir.join("model.stats").exists());
    let (code, out) = swarm(&["test", "--snapshot", f]);
    assert_eq!(code, 0, "{out}");
    // Immigration at 3 instead of 2: more runs reach X >= 6, sooner.
    std::fs::write(
        &file,
        MODEL
            .replace("param b = 2", "param b = 3")
            .replace("experiment {", "experiment {\n  replicates 300"),
    )
    .unwrap();
    let (code, out) = swarm(&["test", "--snapshot", f]);
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("DIFFERS") && out.contains("outcome high"),
        "{out}"
    );
    assert_eq!(swarm(&["test", "--snapshot", "--update", f]).0, 0);
    assert_eq!(swarm(&["test", "--snapshot", f]).0, 0);
    let _ = std::fs::remove_dir_all(&dir);
}
