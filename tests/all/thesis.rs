//! The thesis's chapter-4 results (the thesis: "at kappa = 0.9 and
//! n >= 6, r = 1 ends in deadlock in most runs, r = 100 decides but picks a wrong option in
//! more than half of the runs, r_step is correct in at least 95 % of runs"), shown at fixed
//! seeds with the scenario files users run. Each claim is a one-sided test: the 95 % Wilson
//! interval of the share must lie entirely on the claimed side of the threshold.
//! Reduced replicates where the full 1000 are slow (r = 1 runs: 200), stated per test.

use crate::common;

use swarmlang::experiment::summary::{ConditionSummary, summarise_all};

fn fig4_7(strategy: f64, n: f64, replicates: u64) -> ConditionSummary {
    let path = common::root().join("scenarios/ch4/fig4_7.swarm");
    let (x, r) = common::run(
        &path,
        &[("strategy", strategy), ("n", n)],
        Some(replicates),
        0,
    );
    summarise_all(&x, &r).remove(0)
}

fn share(s: &ConditionSummary, outcome: &str) -> (f64, f64) {
    let row = s
        .rows
        .iter()
        .find(|r| r.outcome == outcome)
        .expect("outcome exists");
    row.ci
}

#[test]
fn low_interaction_rate_deadlocks_in_most_runs() {
    // 200 replicates per condition (each r = 1 run simulates the full T_max of ~25,000 events).
    for n in [6.0, 9.0] {
        let s = fig4_7(0.0, n, 200);
        let (lo, _) = share(&s, "deadlock");
        assert!(lo > 0.5, "n = {n}: deadlock share interval starts at {lo}");
    }
}

#[test]
fn high_interaction_rate_decides_but_mostly_wrongly() {
    for n in [6.0, 9.0, 12.0] {
        let s = fig4_7(1.0, n, 1000);
        let (lo, _) = share(&s, "wrong");
        let (_, deadlock_hi) = share(&s, "deadlock");
        assert!(lo > 0.5, "n = {n}: wrong share interval starts at {lo}");
        assert!(deadlock_hi < 0.05, "n = {n}: r = 100 should decide");
    }
}

#[test]
fn the_step_schedule_is_correct_in_at_least_95_percent() {
    for n in [3.0, 6.0, 9.0, 12.0] {
        let s = fig4_7(3.0, n, 1000);
        let (lo, _) = share(&s, "correct");
        assert!(lo >= 0.95, "n = {n}: correct share interval starts at {lo}");
    }
}

#[test]
fn the_ramp_improves_on_constant_high_rate() {
    // 200 replicates each; the ramp runs are the most expensive (thinning windows).
    let ramp = fig4_7(2.0, 6.0, 200);
    let constant = fig4_7(1.0, 6.0, 200);
    let (ramp_lo, _) = share(&ramp, "correct");
    let (_, constant_hi) = share(&constant, "correct");
    assert!(
        ramp_lo > constant_hi,
        "ramp {ramp_lo} vs constant {constant_hi}"
    );
}

#[test]
fn decisions_with_the_step_come_just_after_tau0() {
    // The step starts recruitment for the best option at tau0 = 5: decisions follow within
    // a fraction of a time unit, never before.
    let s = fig4_7(3.0, 6.0, 200);
    let row = s.rows.iter().find(|r| r.outcome == "correct").unwrap();
    let m = row.time.unwrap();
    assert!(
        m.mean > 5.0 && m.mean < 5.5,
        "mean decision time {}",
        m.mean
    );
}

/// The smallest swept r whose deadlock share is below 5 % (95 % interval upper end).
fn deadlock_breaking_r(file: &str, pin: (&str, f64), replicates: u64) -> f64 {
    let path = common::root().join("scenarios/ch4").join(file);
    let (x, r) = common::run(&path, &[pin], Some(replicates), 0);
    let summaries = summarise_all(&x, &r);
    summaries
        .iter()
        .filter(|s| share(s, "deadlock").1 < 0.05)
        .map(|s| s.swept.iter().find(|(n, _)| n == "r").unwrap().1)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn fig4_5a_the_rate_needed_to_break_deadlock_grows_with_kappa() {
    // n = 6, 100 replicates per condition.
    let r: Vec<f64> = [0.6, 0.8, 1.0]
        .iter()
        .map(|k| deadlock_breaking_r("fig4_5a.swarm", ("kappa", *k), 100))
        .collect();
    assert!(
        r[0] < r[1] && r[1] < r[2],
        "threshold r for kappa 0.6, 0.8, 1.0: {r:?}"
    );
}

#[test]
fn fig4_5b_the_rate_needed_to_break_deadlock_grows_with_n() {
    // kappa = 0.9, 100 replicates per condition.
    let r: Vec<f64> = [2.0, 6.0, 12.0]
        .iter()
        .map(|n| deadlock_breaking_r("fig4_5b.swarm", ("n", *n), 100))
        .collect();
    assert!(
        r[0] < r[1] && r[1] < r[2],
        "threshold r for n = 2, 6, 12: {r:?}"
    );
}

#[test]
fn fig4_5a_high_rates_lose_accuracy_as_options_become_similar() {
    // r = 100, n = 6, 300 replicates: accuracy at kappa = 0.5 clearly above kappa = 0.9.
    let path = common::root().join("scenarios/ch4/fig4_5a.swarm");
    let run = |kappa: f64| {
        let (x, r) = common::run(&path, &[("kappa", kappa), ("r", 100.0)], Some(300), 0);
        share(&summarise_all(&x, &r)[0], "correct")
    };
    let (easy, hard) = (run(0.5), run(0.9));
    assert!(
        easy.0 > hard.1,
        "correct share at kappa 0.5 {easy:?} vs 0.9 {hard:?}"
    );
}
