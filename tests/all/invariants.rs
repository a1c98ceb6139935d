//! Invariants over many seeds: counts never negative, the CDCI swarm size conserved, time
//! strictly increasing along trajectories, stop times within the horizon.

use crate::common;

#[test]
fn cdci_conserves_the_swarm_and_keeps_counts_non_negative() {
    let path = common::root().join("scenarios/ch4/fig4_7.swarm");
    for strategy in [0.0, 1.0, 2.0, 3.0] {
        let (x, r) = common::run(&path, &[("strategy", strategy), ("n", 6.0)], Some(50), 0);
        for run in &r.runs[0] {
            assert!(run.final_state.iter().all(|c| *c >= 0));
            assert_eq!(
                run.final_state.iter().sum::<i64>(),
                200,
                "U + sum(C) must stay S"
            );
            assert!(run.stop_time > 0.0 && run.stop_time <= x.conditions[0].plan.horizon);
            assert!(run.events > 0);
        }
    }
}

#[test]
fn trajectories_are_on_the_grid_and_never_negative() {
    for file in [
        "birth_death.swarm",
        "timed_reset.swarm",
        "ramp_immigration.swarm",
    ] {
        let path = common::root().join("tests/validation").join(file);
        let (_, r) = common::run(&path, &[], Some(300), 0);
        for run in &r.runs[0] {
            for (k, (t, values)) in run.samples.iter().enumerate() {
                assert_eq!(*t, k as f64, "{file}: grid time");
                assert!(
                    values.iter().all(|v| *v >= 0.0 && v.is_finite()),
                    "{file}: {values:?}"
                );
            }
        }
    }
}

#[test]
fn the_timed_reset_sets_the_count_exactly_at_its_time() {
    let path = common::root().join("tests/validation/timed_reset.swarm");
    let (_, r) = common::run(&path, &[], Some(100), 0);
    for run in &r.runs[0] {
        // Post-event convention: the value at t = 25 is the state after the reset.
        assert_eq!(run.samples[25].1[0], 50.0);
    }
}
