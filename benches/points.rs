//! Agent-steps per second of the points back-end (one agent advancing one step is one
//! agent-step): the weighted voter model with Compare (Fig 5.9's appearance scenario,
//! dv = 0.1) at the thesis's density scale (S agents on the 1 x 1 torus, S_r = 0.2,
//! C_r = 0.1), for a fixed number of steps, on one thread. The full pipeline is timed:
//! site and agent placement, neighbour grid, messages, sensing, decisions, motion, the
//! trailing average and the stop condition every step.
//!
//! Run with `cargo bench --bench points`. Environment: `POINTS_BENCH_STEPS` steps per run
//! (default 20000), `POINTS_BENCH_ROUNDS` rounds per row (default 3; the table shows the
//! median and the fastest), `POINTS_BENCH_AGENTS` only the rows of that swarm size, `POINTS_BENCH_RADIUS` only those of
//! that communication radius (e.g. 0.1). Parsing, checking and lowering are outside the timed region.

mod common;

use common::env_or;
use std::time::Instant;

use swarmlang::ir::Plan;
use swarmlang::rng::Stream;

fn plan(agents: u32, comm_radius: f64, steps: f64) -> Plan {
    let text = format!(
        "import stdlib/adaptation/weighted_voter with {{ S = {agents}, n = 3, q1 = 0.8, q2 = 0.7, q3 = 0.1, rule = 0 }}\n\
         experiment {{\n\
           backend points\n  arena 1 m by 1 m\n  points {{ comm_radius = {comm_radius} m }}\n\
           site option[i in 1..3] at random radius 20 cm quality v[i]\n\
           at 10000 steps: option[1] appears\n\
           replicates 1\n  seed 1\n\
           stop when t > 10000 steps and average(C[1], 5000 steps) >= 0.99 * S or t >= {steps} steps\n}}\n"
    );
    common::plan_from_text("points_bench.swarm", text)
}

fn main() {
    let steps = env_or("POINTS_BENCH_STEPS", 20000.0);
    let rounds = env_or("POINTS_BENCH_ROUNDS", 3.0) as usize;
    println!("agents  comm_radius   agent-steps/s (median)   (fastest)   agent-steps per run");
    let only = std::env::var("POINTS_BENCH_AGENTS").ok();
    let only_radius = std::env::var("POINTS_BENCH_RADIUS").ok();
    for &(agents, radius) in &[(50, 0.1), (200, 0.1), (200, 0.5), (1000, 0.1)] {
        if only.as_deref().is_some_and(|o| o != agents.to_string())
            || only_radius
                .as_deref()
                .is_some_and(|o| o != radius.to_string())
        {
            continue;
        }
        let p = plan(agents, radius, steps);
        let mut rates = Vec::new();
        let mut done = 0;
        for round in 0..rounds {
            let mut rng = Stream::new(1, 0, round as u64);
            let start = Instant::now();
            let run = swarmlang::backend::points::sim::run_replicate(&p, &mut rng).expect("runs");
            let secs = start.elapsed().as_secs_f64();
            done = run.events;
            rates.push(run.events as f64 / secs);
        }
        rates.sort_by(f64::total_cmp);
        println!(
            "{agents:>6} {radius:>12} {:>24.0} {:>11.0} {done:>21}",
            rates[rates.len() / 2],
            rates[rates.len() - 1]
        );
    }
}
