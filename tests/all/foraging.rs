//! Chapter 6 end to end: the general constructs the foraging library is written with
//! (`world { ... }` in a module, `place uniform in`, `led rgb(...)` over the robot's
//! context, `expect mean(a - b)`) and the library's finding that alpha tunes the swarm
//! from the nearer source to the better one (scenarios/ch6/fig6_7.swarm at reduced size).

use crate::common;
use swarmlang::backend::kilobot::world::ECCENTRICITY;
use swarmlang::experiment::expect::{Verdict, decide};
use swarmlang::experiment::{self, Experiment, Overrides, Results};

fn file(name: &str) -> std::path::PathBuf {
    common::root().join("tests/foraging").join(name)
}

/// A scenario's own single entries win over the world it imports, its lists follow the
/// world's, and a settings block of the same back-end keeps the world's other keys.
#[test]
fn a_library_world_merges_into_the_importing_experiment() {
    let m = common::model(&file("merged_world.swarm"));
    let w = &m.experiment.world;
    let sites: Vec<&str> = w.sites.iter().map(|s| s.name.node.as_str()).collect();
    assert_eq!(sites, ["depot", "source", "extra"]);
    assert_eq!(w.fields.len(), 1, "the world's pheromone field");
    assert!(w.items.is_some(), "the world's items");
    let arena = w.arena.as_ref().expect("an arena");
    assert_eq!(
        arena.0.span.file, 0,
        "the scenario's own arena (3 m), not the world's (2 m)"
    );
    let kilobot = w
        .settings
        .iter()
        .find(|b| b.name.node == "kilobot")
        .unwrap();
    let keys: Vec<&str> = kilobot
        .entries
        .iter()
        .map(|a| a.name.node.as_str())
        .collect();
    assert_eq!(
        keys,
        ["ark_period", "wall_cells", "wall_inflation", "collisions"]
    );
}

fn values(x: &Experiment, r: &Results, condition: usize, name: &str, at: f64) -> Vec<f64> {
    let plan = &x.conditions[condition].plan;
    let k = plan
        .observables
        .iter()
        .position(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    r.runs[condition]
        .iter()
        .map(|run| {
            let (_, v) = run
                .samples
                .iter()
                .find(|(t, _)| (*t - at).abs() < 1e-9)
                .unwrap_or_else(|| panic!("no sample at {at}"));
            v[k]
        })
        .collect()
}

/// Every robot's disc starts inside the placement box; `led rgb(led_red, led_green,
/// led_blue)` keeps the green of the state before, `led rgb(level, 0, 3 - level)` shows
/// the memory (level 2: rgb(2, 0, 1)).
#[test]
fn robots_start_in_the_box_and_leds_read_the_robots_context() {
    let (_, r) = common::run(&file("led_and_box.swarm"), &[], None, 1);
    for run in &r.runs[0] {
        let (t0, start) = &run.tracks[0];
        assert_eq!(*t0, 0.0);
        for p in start {
            let (cx, cy) = (
                p.x + ECCENTRICITY * p.theta.cos(),
                p.y + ECCENTRICITY * p.theta.sin(),
            );
            assert!(
                (0.2..=0.4).contains(&cx) && (0.6..=0.9).contains(&cy),
                "a disc centred at ({cx}, {cy})"
            );
        }
        let at = |t: f64| &run.tracks.iter().find(|(s, _)| *s == t).unwrap().1;
        assert!(at(1.5).iter().all(|p| p.state == 1 && p.led == [0, 3, 0]));
        assert!(at(3.0).iter().all(|p| p.state == 2 && p.led == [2, 0, 1]));
    }
}

/// One molecule fires at rate 1, sampled every 0.5 s without stopping: Y at 1 s - Y at
/// 0.5 s is 1 exactly when it fired in (0.5 s, 1 s], P = e^-0.5 - e^-1 = 0.2387 (sd
/// 0.426, standard error 0.030 over 200 runs). Within +- 0.1 is 3.3 standard errors from
/// either side; `< 0.1` is 4.6 above its bound.
#[test]
fn a_mean_of_differences_is_decided_over_each_runs_difference() {
    let verdict = |claim: &str| {
        let text = format!(
            "species X = 1\nspecies Y = 0\nreaction fire: X -> Y rate 1\nexperiment {{\n\
             replicates 200\n  sample every 0.5 s\n  stop when t >= 1 s\n  {claim}\n}}\n"
        );
        let path = common::root().join("tests/foraging/difference.swarm");
        let loaded = swarmlang::loader::load_source(&path, text).unwrap();
        let checked = swarmlang::check::check(&loaded);
        assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
        let over = Overrides {
            seed: Some(7),
            ..Default::default()
        };
        let x = experiment::prepare(&checked.model, &over).unwrap();
        let r = experiment::run(&x, 1, false).unwrap();
        let d = decide(&x, &r, 0.05);
        assert_eq!(d.len(), 1);
        assert_eq!(d[0].runs, 200);
        (d[0].verdict, d[0].estimate)
    };
    let p = (-0.5f64).exp() - (-1.0f64).exp();
    let (v, estimate) = verdict(&format!(
        "expect mean(Y at 1 s - Y at 0.5 s) within {p} +- 0.1"
    ));
    assert_eq!(v, Verdict::Pass, "estimate {estimate}");
    let (v, _) = verdict("expect mean(Y at 1 s - Y at 0.5 s) < 0.1");
    assert_eq!(v, Verdict::Fail);
}

/// Thesis Fig 6.7 at d2 = 0.6 m, 8 runs of an hour per alpha, items collected over the
/// last 30 minutes: with alpha = 0 the swarm collects more from the nearer, poorer source
/// 2, with alpha = 10 more from the better source 1. Each is a one-sided paired t test at
/// level 0.01: the mean difference minus t(0.99, 7) = 2.998 standard errors is above 0.
#[test]
fn alpha_tunes_the_swarm_from_the_nearer_to_the_better_source() {
    let path = common::root().join("scenarios/ch6/fig6_7.swarm");
    for (alpha, better) in [(0.0, 2), (10.0, 1)] {
        let (x, r) = common::run(&path, &[("a", alpha), ("near", 0.6)], Some(8), 0);
        let window = |j: usize| -> Vec<f64> {
            let name = format!("collected[{j}]");
            let end = values(&x, &r, 0, &name, 3600.0);
            let mid = values(&x, &r, 0, &name, 1800.0);
            end.iter().zip(&mid).map(|(e, m)| e - m).collect()
        };
        let (lead, other) = (window(better), window(3 - better));
        let d: Vec<f64> = lead.iter().zip(&other).map(|(a, b)| a - b).collect();
        let n = d.len() as f64;
        let mean = d.iter().sum::<f64>() / n;
        let sd = (d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        assert!(
            mean - 2.998 * sd / n.sqrt() > 0.0,
            "alpha = {alpha}: source {better} should lead over minutes 30-60: {lead:?} vs {other:?}"
        );
    }
}
