//! The cost of the ch. 6 world parts on the kilobot back-end: a 50-robot run in the
//! thesis's 2 m x 2 m arena (depot and two sources 0.7 m away, random walk) with and without
//! the pheromone field, its deposits, the wall box and items, in robot-steps per second, and
//! the eq 6.1 update alone on the thesis's 300 x 300 grid holding two laid trails, from
//! which the field update's share of the run follows.
//!
//! Run with `cargo bench --bench field`. Environment: `FIELD_BENCH_MINUTES` simulated
//! minutes per run (default 5), `FIELD_BENCH_ROUNDS` rounds (default 3; median shown).

mod common;

use common::env_or;
use std::time::Instant;
use swarmlang::backend::kilobot::field::{Border, Field, FieldSpec};
use swarmlang::rng::Stream;

fn scenario(with_world: bool, minutes: f64) -> String {
    let world = if with_world {
        "  field pheromone { period = 0.5 s }\n\
           deposit pheromone 250 while led_blue == 3 and area < 1\n\
           box at (1 m, 1.5 m) size 4 cm by 60 cm yaw 90 deg\n\
           items from source to depot paths by angle while led_green == 0\n"
    } else {
        ""
    };
    format!(
        "behaviour forager {{\n  states walk = 50, home\n\
           transition pick: walk -> home rate if carrying > 0 then 1000 else 0\n\
           transition drop: home -> walk rate if carrying == 0 then 1000 else 0\n\
           robot {{\n    update every 5 ticks\n    led: home blue\n    led: walk green\n  }}\n}}\n\
         experiment {{\n  backend kilobot\n  arena 2 m by 2 m\n  place uniform margin 10 cm\n\
           motion random_walk(10 s, 1 ticks to 128 ticks)\n\
           site depot at (1 m, 1 m) radius 10 cm quality 0\n\
           site source[j in 1..2] at distance 0.7 m angle (if j == 1 then -45 deg else 135 deg) from depot radius 10 cm quality 5\n\
         {world}  replicates 1\n  stop when t >= {minutes} min\n}}\n"
    )
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Robot-steps per second of the whole run, and the run's wall time, s.
fn run_rate(with_world: bool, minutes: f64, rounds: usize) -> (f64, f64) {
    let p = common::plan_from_text("field_bench.swarm", scenario(with_world, minutes));
    let (mut rates, mut secs) = (vec![], vec![]);
    for round in 0..rounds {
        let mut rng = Stream::new(1, 0, round as u64);
        let start = Instant::now();
        let run = swarmlang::backend::kilobot::sim::run_replicate(&p, &mut rng).expect("runs");
        let s = start.elapsed().as_secs_f64();
        rates.push(run.events as f64 / s);
        secs.push(s);
    }
    (median(rates), median(secs))
}

/// Microseconds per eq 6.1 update of the thesis's field holding two straight 1 m trails.
fn update_micros(rounds: usize) -> f64 {
    let spec = FieldSpec {
        name: "pheromone".into(),
        cells_per_metre: 150.0,
        period: 0.5,
        evaporation: 0.1,
        diffusion: 0.02,
        threshold: 0.5,
        cap: None,
        border: Border::Frozen,
    };
    let mut times = vec![];
    for _ in 0..rounds {
        let mut f = Field::new(spec.clone(), 2.0, 2.0);
        let updates = 2000;
        let start = Instant::now();
        for k in 0..updates {
            // Keep laying both trails (a robot at 1 cm/s drops 250 every 0.2 s).
            let s = (k % 100) as f64 / 100.0;
            for (x, y) in [
                (1.0 + 0.7 * s, 1.0 - 0.7 * s),
                (1.0 - 0.7 * s, 1.0 + 0.7 * s),
            ] {
                f.deposit(x, y, 250.0);
            }
            f.update();
        }
        times.push(start.elapsed().as_secs_f64() * 1e6 / updates as f64);
    }
    median(times)
}

fn main() {
    let minutes = env_or("FIELD_BENCH_MINUTES", 5.0);
    let rounds = env_or("FIELD_BENCH_ROUNDS", 3.0) as usize;
    let (plain, _) = run_rate(false, minutes, rounds);
    let (world, secs) = run_rate(true, minutes, rounds);
    let micros = update_micros(rounds);
    let updates = minutes * 60.0 / 0.5;
    println!("50 robots, {minutes} simulated min, median of {rounds} rounds");
    println!("robot-steps/s without field, items, sensors: {plain:.0}");
    println!("robot-steps/s with them:                     {world:.0}");
    println!("eq 6.1 update with two trails: {micros:.1} us");
    println!(
        "field updates' share of the run with them:   {:.2} %",
        100.0 * updates * micros * 1e-6 / secs
    );
}
