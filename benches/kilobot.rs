//! Robot-steps per second of the kilobot back-end's full pipeline (physics, infrared, ARK,
//! controllers, observation): one robot advancing one 0.1 s control step is one
//! robot-step. The swarm runs the CDCI behaviour of Fig 4.8 (r = 100, n = 3) at the
//! thesis's density (200 robots in 2 m x 2 m; 1000 robots in 4.47 m x 4.47 m), from
//! uniform placement, for a fixed simulated time, on one thread.
//!
//! Run with `cargo bench --bench kilobot`. Environment: `KILOBOT_BENCH_MINUTES` simulated
//! minutes per run (default 5), `KILOBOT_BENCH_ROUNDS` rounds per row (default 3; the table
//! shows the median and the fastest), `KILOBOT_BENCH_ROBOTS` only the rows of that swarm size
//! and `KILOBOT_BENCH_DEFAULTS=1` only the default-physics rows (for callgrind);
//! `KILOBOT_BENCH_PHYSICS=1` adds rows of the physics alone (`World::step` and the poses,
//! no controller, messages or ARK), the ceiling the full pipeline cannot pass. Parsing, checking and lowering are outside the timed
//! region; placement and building the rapier world are inside it, as in real use.

mod common;

use common::env_or;
use std::time::Instant;

use swarmlang::backend::kilobot::motion::Pose;
use swarmlang::backend::kilobot::world::{Physics, World};
use swarmlang::ir::Plan;
use swarmlang::rng::Stream;

fn plan(robots: u32, substeps: u32, iterations: u32, minutes: f64) -> Plan {
    let side = 2.0 * (robots as f64 / 200.0).sqrt();
    let text = format!(
        "import stdlib/decision/cdci_behaviour with {{ S = {robots}, n = 3, r = 100, tau0 = 50 min }}\n\
         let pi = 3.141592653589793\n\
         experiment {{\n\
           backend kilobot\n  arena {side} m by {side} m\n  place uniform margin 10 cm\n\
           motion random_walk(300 ticks, 1 ticks to 150 ticks)\n\
           site option[i in 1..n] at ({c} m + 50 cm * cos(2 * pi * (i - 1) / n), {c} m + 50 cm * sin(2 * pi * (i - 1) / n)) radius 25 cm quality v[i]\n\
           kilobot {{ substeps = {substeps}, solver_iterations = {iterations} }}\n\
           replicates 1\n  seed 1\n  stop when t >= {minutes} min\n}}\n",
        c = side / 2.0
    );
    common::plan_from_text("kilobot_bench.swarm", text)
}

fn main() {
    let minutes = env_or("KILOBOT_BENCH_MINUTES", 5.0);
    let rounds = env_or("KILOBOT_BENCH_ROUNDS", 3.0) as usize;
    println!(
        "robots  substeps  iterations   robot-steps/s (median)   (fastest)   robot-steps per run"
    );
    let rows = [
        (200, 2, 4),
        (200, 2, 2),
        (200, 2, 1),
        (200, 1, 4),
        (1000, 2, 4),
        (1000, 2, 2),
        (1000, 2, 1),
        (1000, 1, 4),
    ];
    let only_robots = env_or("KILOBOT_BENCH_ROBOTS", 0.0) as u32;
    let defaults_only = env_or("KILOBOT_BENCH_DEFAULTS", 0.0) == 1.0;
    let selected = rows.iter().filter(|&&(robots, substeps, iterations)| {
        (only_robots == 0 || robots == only_robots)
            && (!defaults_only || (substeps, iterations) == (2, 4))
    });
    if env_or("KILOBOT_BENCH_PHYSICS", 0.0) == 1.0 {
        physics_alone(minutes, rounds, only_robots);
    }
    for &(robots, substeps, iterations) in selected {
        let p = plan(robots, substeps, iterations, minutes);
        let mut rates = Vec::new();
        let mut steps = 0;
        for round in 0..rounds {
            let mut rng = Stream::new(1, 0, round as u64);
            let start = Instant::now();
            let run = swarmlang::backend::kilobot::sim::run_replicate(&p, &mut rng).expect("runs");
            let secs = start.elapsed().as_secs_f64();
            steps = run.events;
            rates.push(run.events as f64 / secs);
        }
        rates.sort_by(f64::total_cmp);
        println!(
            "{robots:>6} {substeps:>9} {iterations:>11} {:>23.0} {:>11.0} {steps:>21}",
            rates[rates.len() / 2],
            rates[rates.len() - 1]
        );
    }
}

/// The default physics on its own: `robots` robots on a jittered lattice at the full rows'
/// density, each driving straight at 1 cm/s for 1-300 control steps and turning on one
/// wheel for 1-150, as the random walk does; one round is `minutes` of simulated time,
/// world construction excluded. Not inlined, so that callgrind can count it alone
/// (`--toggle-collect='*physics_alone*'`).
#[inline(never)]
fn physics_alone(minutes: f64, rounds: usize, only_robots: u32) {
    println!("physics alone (World::step + poses, default settings):");
    for robots in [200u32, 1000] {
        if only_robots != 0 && robots != only_robots {
            continue;
        }
        let side = 2.0 * (robots as f64 / 200.0).sqrt();
        let steps = (minutes * 600.0) as u64;
        let mut rates = Vec::new();
        for round in 0..rounds {
            let mut rng = Stream::new(1, 1, round as u64);
            let per_row = (robots as f64).sqrt().ceil() as u32;
            let pitch = (side - 0.2) / per_row as f64;
            let poses: Vec<Pose> = (0..robots)
                .map(|i| Pose {
                    x: 0.1
                        + pitch * ((i % per_row) as f64 + 0.5)
                        + 0.2 * pitch * (rng.uniform() - 0.5),
                    y: 0.1
                        + pitch * ((i / per_row) as f64 + 0.5)
                        + 0.2 * pitch * (rng.uniform() - 0.5),
                    theta: std::f64::consts::TAU * rng.uniform(),
                })
                .collect();
            let mut world = World::new(side, side, &poses, &Physics::default());
            let mut left = vec![0u32; robots as usize];
            let mut turning = vec![false; robots as usize];
            let mut wheels = vec![(0.01, 0.01); robots as usize];
            let mut out = Vec::new();
            let start = Instant::now();
            for _ in 0..steps {
                for i in 0..robots as usize {
                    if left[i] == 0 {
                        turning[i] = !turning[i];
                        let most = if turning[i] { 150.0 } else { 300.0 };
                        left[i] = 1 + (rng.uniform() * most) as u32;
                        wheels[i] = if turning[i] {
                            (0.0, 0.01)
                        } else {
                            (0.01, 0.01)
                        };
                    }
                    left[i] -= 1;
                }
                world.step(&wheels);
                world.poses(&mut out);
            }
            let secs = start.elapsed().as_secs_f64();
            std::hint::black_box(&out);
            rates.push((steps * robots as u64) as f64 / secs);
        }
        rates.sort_by(f64::total_cmp);
        println!(
            "{robots:>6} {:>9} {:>11} {:>23.0} {:>11.0} {:>21}",
            Physics::default().substeps,
            Physics::default().solver_iterations,
            rates[rates.len() / 2],
            rates[rates.len() - 1],
            steps * robots as u64
        );
    }
}
