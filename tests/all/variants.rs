//! Imports chosen by a parameter (`import M with {...} when p == v`): a sweep over `p`
//! runs each value on the behaviour chosen for it, in the order of the whole grid, drawing
//! exactly what `--set p=v` draws; the same module may be chosen twice with different
//! settings; every problem of the choice is a diagnostic that points at it.

use crate::common;
use swarmlang::experiment::{self, Overrides};

/// The CDCI network with a constant interaction ratio r = 1 (`ratio = 0`) or r = 100
/// (`ratio = 1`): the same module chosen twice, as two variants.
const TWO_RATIOS: &str = "\
import stdlib/decision/cdci with { S = 40, n = 2, r = 1 } when ratio == 0
import stdlib/decision/cdci with { S = 40, n = 2, r = 100 } when ratio == 1

param ratio = 0
param quorum = 0.8

experiment {
  sweep kappa in [0.5, 0.9]
  sweep ratio in [0, 1]
  replicates 6
  seed 11
  stop when max(C) >= quorum * S or t >= 20 s
  outcome decided when max(C) >= quorum * S
  outcome undecided otherwise
}
";

/// A fresh folder of this test process.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("swarm-variants-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn prepare(text: &str, set: &[(&str, f64)]) -> experiment::Experiment {
    let model = common::model_text("two_ratios.swarm", text);
    let params = set
        .iter()
        .map(|(n, v)| (model.param_index(n).expect("a parameter"), *v))
        .collect();
    let over = Overrides {
        params,
        ..Overrides::default()
    };
    experiment::prepare(&model, &over).unwrap_or_else(|e| panic!("{e:?}"))
}

fn swept(x: &experiment::Experiment) -> Vec<Vec<(String, f64)>> {
    x.conditions.iter().map(|c| c.swept.clone()).collect()
}

#[test]
fn a_sweep_over_the_choosing_parameter_keeps_the_grid_order() {
    let x = prepare(TWO_RATIOS, &[]);
    let pairs: Vec<(f64, f64)> = swept(&x)
        .iter()
        .map(|s| {
            assert_eq!(s[0].0, "kappa");
            assert_eq!(s[1].0, "ratio");
            (s[0].1, s[1].1)
        })
        .collect();
    assert_eq!(pairs, [(0.5, 0.0), (0.5, 1.0), (0.9, 0.0), (0.9, 1.0)]);
    assert_eq!(
        x.conditions.iter().map(|c| c.index).collect::<Vec<_>>(),
        [0, 1, 2, 3]
    );
    // Each condition runs its own variant: r is 1 where ratio = 0 and 100 where it is 1.
    for c in &x.conditions {
        let r = c.param_names.iter().position(|n| n == "r").unwrap();
        let ratio = c.swept[1].1;
        assert_eq!(c.params[r], if ratio == 0.0 { 1.0 } else { 100.0 });
    }
}

#[test]
fn each_variant_draws_what_pinning_its_value_draws_on_any_thread_count() {
    let x = prepare(TWO_RATIOS, &[]);
    let all = experiment::run(&x, 2, false).expect("runs");
    let one = experiment::run(&x, 1, false).expect("runs");
    assert_eq!(all.runs, one.runs, "one thread and two give the same runs");
    for ratio in [0.0, 1.0] {
        let pinned = prepare(TWO_RATIOS, &[("ratio", ratio)]);
        let runs = experiment::run(&pinned, 1, false).expect("runs");
        let from_sweep: Vec<_> = x
            .conditions
            .iter()
            .zip(&all.runs)
            .filter(|(c, _)| c.swept[1].1 == ratio)
            .map(|(_, r)| r.clone())
            .collect();
        assert_eq!(from_sweep, runs.runs, "ratio = {ratio}");
    }
    // The variants differ where they should: r = 100 decides in every run, faster.
    let decided = |ratio: f64| {
        x.conditions
            .iter()
            .zip(&all.runs)
            .filter(|(c, _)| c.swept[1].1 == ratio)
            .flat_map(|(_, r)| r.iter().map(|run| run.stop_time))
            .sum::<f64>()
    };
    assert!(
        decided(1.0) < decided(0.0),
        "r = 100 stops sooner than r = 1"
    );
}

#[test]
fn set_names_a_parameter_of_one_variant_only_with_its_value_pinned() {
    let dir = scratch("set");
    std::fs::write(
        dir.join("slow.swarm"),
        "import stdlib/decision/cdci with { S = 40, n = 2 }\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("fast.swarm"),
        "param boost = 100\nimport stdlib/decision/cdci with { S = 40, n = 2, r = boost }\n",
    )
    .unwrap();
    let file = dir.join("strategies.swarm");
    let text = TWO_RATIOS
        .replace(
            "import stdlib/decision/cdci with { S = 40, n = 2, r = 1 } when ratio == 0",
            "import slow when ratio == 0",
        )
        .replace(
            "import stdlib/decision/cdci with { S = 40, n = 2, r = 100 } when ratio == 1",
            "import fast when ratio == 1",
        );
    std::fs::write(&file, text).unwrap();
    let f = file.to_str().unwrap();
    let (code, _, err) = common::swarm(&["run", f, "--set", "boost=5"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("`boost` is a parameter only where `ratio` = 1")
            && err.contains("--set ratio=1"),
        "{err}"
    );
    let (code, out, err) = common::swarm(&[
        "run",
        f,
        "--set",
        "ratio=1",
        "--set",
        "boost=5",
        "--replicates",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("pinned:") && out.contains("boost = 5"),
        "{out}"
    );
    let (code, _, err) = common::swarm(&["run", f, "--set", "ratio=2"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("no import is chosen where `ratio` = 2"),
        "{err}"
    );
}

#[test]
fn only_the_scenario_file_chooses_imports() {
    let dir = scratch("nested");
    std::fs::write(
        dir.join("module.swarm"),
        "import stdlib/decision/cdci when ratio == 1\n",
    )
    .unwrap();
    let file = dir.join("main.swarm");
    std::fs::write(&file, "import module\nparam ratio = 1\n").unwrap();
    let (code, _, err) = common::swarm(&["check", file.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("SW024") && err.contains("only the scenario file can"),
        "{err}"
    );
}

#[test]
fn the_shipped_fig4_2_sweeps_both_strategies() {
    let model = common::model(&common::root().join("scenarios/ch4/fig4_2.swarm"));
    let x = experiment::prepare(&model, &Overrides::default()).unwrap();
    assert_eq!(x.conditions.len(), 72);
    // DC's conditions lack the step's parameters; the step's have tau0 = 50 min.
    let tau0 = |c: &experiment::Condition| {
        c.param_names
            .iter()
            .position(|n| n == "tau0")
            .map(|i| c.params[i])
    };
    assert_eq!(tau0(&x.conditions[0]), None);
    assert_eq!(tau0(&x.conditions[36]), Some(3000.0));
}

#[test]
fn graph_draws_the_variant_asked_for() {
    let file = "scenarios/ch4/fig4_2.swarm";
    let (code, dc, err) = common::swarm(&["graph", file, "--format", "mermaid"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("`strategy` = 0 (the default)"), "{err}");
    let (code, step, err) =
        common::swarm(&["graph", file, "--format", "mermaid", "--variant", "1"]);
    assert_eq!(code, 0, "{err}");
    // DC's switch between options is not in the CDCI behaviour, whose cross-inhibition is
    // not in DC.
    assert!(
        dc.contains("switch[") && !step.contains("switch["),
        "{dc}\n{step}"
    );
    assert!(
        step.contains("inhibit") && !dc.contains("inhibit"),
        "{step}"
    );
    let (code, _, err) = common::swarm(&["graph", file, "--variant", "2"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("no import is chosen where `strategy` = 2"),
        "{err}"
    );
}

#[test]
fn check_says_every_variant_was_checked() {
    let (code, out, err) = common::swarm(&["check", "scenarios/ch4/fig4_2.swarm"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        out,
        "scenarios/ch4/fig4_2.swarm: ok (2 variants checked: strategy = 0, 1)\n"
    );
}
