//! The determinism contract (lib.rs): same seed -> identical results; any thread count ->
//! identical results; another seed -> different results.

use crate::common;

fn run(threads: usize, seed_shift: Option<u64>) -> Vec<Vec<swarmlang::ir::RunResult>> {
    let path = common::root().join("scenarios/ch4/fig4_7.swarm");
    let m = common::model(&path);
    let mut o = common::overrides(&m, &[("n", 3.0)], Some(20));
    o.seed = seed_shift;
    let x = swarmlang::experiment::prepare(&m, &o).unwrap();
    swarmlang::experiment::run(&x, threads, false).unwrap().runs
}

#[test]
fn one_and_two_threads_give_identical_results() {
    assert_eq!(run(1, None), run(2, None));
}

#[test]
fn the_same_seed_repeats_bit_for_bit() {
    assert_eq!(run(2, None), run(2, None));
}

#[test]
fn another_seed_gives_other_results() {
    let a = run(2, Some(1));
    let b = run(2, Some(2));
    assert_ne!(a, b);
}

#[test]
fn a_time_varying_sampled_run_is_thread_independent() {
    let path = common::root().join("tests/validation/ramp_immigration.swarm");
    let (_, one) = common::run(&path, &[], Some(200), 1);
    let (_, two) = common::run(&path, &[], Some(200), 2);
    assert_eq!(one.runs, two.runs);
}

#[test]
fn pinning_a_condition_reproduces_it_from_the_sweep() {
    let path = common::root().join("scenarios/ch4/fig4_7.swarm");
    let (x, sweep) = common::run(&path, &[], Some(10), 0);
    let k = x
        .conditions
        .iter()
        .position(|c| c.swept == vec![("strategy".to_string(), 1.0), ("n".to_string(), 6.0)])
        .unwrap();
    let (_, pinned) = common::run(&path, &[("strategy", 1.0), ("n", 6.0)], Some(10), 0);
    assert_eq!(sweep.runs[k], pinned.runs[0]);
}
