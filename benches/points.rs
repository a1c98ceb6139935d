//! Agent-steps per second of the points back-end (one agent advancing one step is one
//! agent-step), on one thread. The full pipeline is timed: site and agent placement,
//! neighbour grid, messages, sensing, decisions, motion, the trailing average and the stop
//! condition every step; parsing, checking and lowering are outside the timed region.
//!
//! - The weighted voter model with Compare (Fig 5.9's appearance scenario, dv = 0.1) at the
//!   thesis's density scale (S agents on the 1 x 1 torus, S_r = 0.2), for a fixed number
//!   of steps, at several swarm sizes and communication radii.
//! - `forget`: the Fig 5.10 run as `scenarios/ch5/fig5_9_10.swarm` has it with the Forget
//!   rule (S = 50, C_r = 0.1, appearance, dv = 0.1, DeMaMAS's settings): up to 60,000
//!   steps, ending when the swarm has adapted.
//!
//! Run with `cargo bench --bench points`. Environment: `POINTS_BENCH_STEPS` steps per run
//! of the Compare rows (default 20000), `POINTS_BENCH_ROUNDS` rounds per row (default 3;
//! the table shows the median and the fastest), `POINTS_BENCH_AGENTS` only the rows of that
//! swarm size, `POINTS_BENCH_RADIUS` only those of that communication radius (e.g. 0.1),
//! `POINTS_BENCH_RULE` only the rows of that rule (`compare` or `forget`).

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

/// Fig 5.10's run with the Forget rule, as `scenarios/ch5/fig5_9_10.swarm` declares it
/// (`--set rule_used=1 --set change=0 --set dv=0.1`).
fn forget_plan() -> Plan {
    let text = "import stdlib/adaptation/weighted_voter with {\n\
          S = 50, n = 3, q1 = 0.8, q2 = 0.7, q3 = 0.1, sigma = 0.01, k = 0.1, alpha = 0.01, rule = 1 }\n\
        experiment {\n\
          backend points\n  arena 1 m by 1 m\n\
          points { torus = 1, step_length = 5 mm, straight_steps = 20, comm_radius = 10 cm,\n\
            latent_hears_higher_index = 1 }\n\
          site option[i in 1..3] at random radius 20 cm quality v[i]\n\
          at 10000 steps: option[1] appears\n\
          replicates 1\n  seed 2020\n\
          stop when t > 10000 steps and average(C[1], 5000 steps) >= 0.8 * S or t >= 60000 steps\n}\n";
    common::plan_from_text("points_bench_forget.swarm", text.to_string())
}

fn main() {
    let steps = env_or("POINTS_BENCH_STEPS", 20000.0);
    let rounds = env_or("POINTS_BENCH_ROUNDS", 3.0) as usize;
    println!(
        "rule     agents  comm_radius   agent-steps/s (median)   (fastest)   agent-steps per run"
    );
    let only = std::env::var("POINTS_BENCH_AGENTS").ok();
    let only_radius = std::env::var("POINTS_BENCH_RADIUS").ok();
    let only_rule = std::env::var("POINTS_BENCH_RULE").ok();
    let rows = [
        ("compare", 50, 0.1),
        ("compare", 200, 0.1),
        ("compare", 200, 0.5),
        ("compare", 1000, 0.1),
        ("forget", 50, 0.1),
    ];
    for (rule, agents, radius) in rows {
        if only.as_deref().is_some_and(|o| o != agents.to_string())
            || only_radius
                .as_deref()
                .is_some_and(|o| o != radius.to_string())
            || only_rule.as_deref().is_some_and(|o| o != rule)
        {
            continue;
        }
        let p = match rule {
            "forget" => forget_plan(),
            _ => plan(agents, radius, steps),
        };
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
            "{rule:<8} {agents:>6} {radius:>12} {:>24.0} {:>11.0} {done:>21}",
            rates[rates.len() / 2],
            rates[rates.len() - 1]
        );
    }
}
