//! The kilobot back-end end to end: determinism, physics invariants, the sub-stepping
//! chosen by fidelity, the micro-macro link (robot rules = the ssa reactions), and the
//! qualitative Fig 4.8 ordering at reduced size.

use crate::common;
use std::f64::consts::{PI, TAU};

use swarmlang::backend::kilobot::motion::{Drive, Motors, Pose, WheelBias, actual_speeds};
use swarmlang::backend::kilobot::poses::Poses;
use swarmlang::backend::kilobot::setup::RuleTrigger;
use swarmlang::backend::kilobot::world::{BODY_RADIUS, Physics, World, disc_centre};
use swarmlang::experiment;
use swarmlang::experiment::snapshot::{QuantityStats, fisher, welch};
use swarmlang::ir::TrackedRobot;
use swarmlang::rng::Stream;

/// A small CDCI swarm on robots: 50 robots in 1 m x 1 m (the thesis's density), options
/// of radius 12.5 cm on a 25 cm polygon, tau0 = 10 min, 40 min limit.
fn small_cdci(strategy: u32, replicates: u32, seed: u32) -> String {
    let schedule = if strategy == 3 { 2 } else { 0 };
    small_cdci_with(
        &SmallCdci {
            schedule,
            n: 3,
            tau0_min: 10.0,
            sigma2: 1.0,
        },
        replicates,
        seed,
    )
}

/// The settings of a small CDCI swarm that the reduced tests vary.
struct SmallCdci {
    /// 0 constant r = 100, 2 the step r_step(t).
    schedule: u32,
    n: u32,
    tau0_min: f64,
    /// The noise of the quality estimates, sigma^2.
    sigma2: f64,
}

fn small_cdci_with(c: &SmallCdci, replicates: u32, seed: u32) -> String {
    format!(
        "import stdlib/decision/cdci_behaviour with {{\n\
           S = 50, n = {n}, kappa = 0.9, r = 100, H_max = 100, tau0 = {tau0} min,\n\
           schedule = {schedule}, sigma = {sigma} }}\n{world}\
           replicates {replicates}\n  seed {seed}\n\
           stop when max(C) >= 0.8 * S or t >= 40 min\n{outcomes}\
           sample every 2 min\n}}\n",
        n = c.n,
        tau0 = c.tau0_min,
        schedule = c.schedule,
        sigma = c.sigma2.sqrt(),
        world = SMALL_WORLD,
        outcomes = SMALL_OUTCOMES,
    )
}

/// Direct comparison on the small swarm's world (n options, kappa = 0.9).
fn small_dc(n: u32, sigma2: f64, limit_min: u32, replicates: u32, seed: u32) -> String {
    format!(
        "import stdlib/decision/dc_behaviour with {{ S = 50, n = {n}, kappa = 0.9, sigma = {} }}\n\
         {SMALL_WORLD}replicates {replicates}\n  seed {seed}\n\
         stop when max(C) >= 0.8 * S or t >= {limit_min} min\n{SMALL_OUTCOMES}}}\n",
        sigma2.sqrt()
    )
}

/// The small swarm's world: 1 m x 1 m, the thesis's random walk, the options on a polygon.
const SMALL_WORLD: &str = "let pi = 3.141592653589793\n\
    experiment {\n  backend kilobot\n  arena 1 m by 1 m\n  place uniform margin 5 cm\n\
    motion random_walk(300 ticks, 1 ticks to 150 ticks)\n\
    site option[i in 1..n] at (0.5 m + 25 cm * cos(2 * pi * (i - 1) / n), 0.5 m + 25 cm * sin(2 * pi * (i - 1) / n)) radius 12.5 cm quality v[i]\n";

/// Outcome 0 is a correct decision.
const SMALL_OUTCOMES: &str = "outcome correct when max(C) >= 0.8 * S and argmax(C) == 1\n\
    outcome wrong when max(C) >= 0.8 * S\n  outcome undecided otherwise\n";

/// The runs of a one-condition reduced scenario.
fn reduced_runs(name: &str, text: &str) -> Vec<swarmlang::ir::RunResult> {
    let x = common::prepare_text(name, text);
    let mut r = experiment::run(&x, 0, false).unwrap();
    r.runs.swap_remove(0)
}

fn correct(runs: &[swarmlang::ir::RunResult]) -> usize {
    runs.iter().filter(|r| r.outcome == 0).count()
}

/// The decision times (stop times of the runs that reached the quorum), for Welch's test.
fn decision_times(runs: &[swarmlang::ir::RunResult]) -> QuantityStats {
    let t: Vec<f64> = runs
        .iter()
        .filter(|r| r.outcome < 2)
        .map(|r| r.stop_time)
        .collect();
    let n = t.len();
    let mean = t.iter().sum::<f64>() / n.max(1) as f64;
    let var = t.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n.saturating_sub(1).max(1) as f64;
    QuantityStats {
        name: "decision_time".into(),
        n,
        mean,
        sd: var.sqrt(),
        quantiles: [0.0; 3],
    }
}

#[test]
fn same_seed_same_runs_on_any_number_of_threads() {
    let x = common::prepare_text("kilobot_determinism.swarm", &small_cdci(1, 4, 3));
    let one = experiment::run(&x, 1, false).unwrap();
    let two = experiment::run(&x, 2, false).unwrap();
    let again = experiment::run(&x, 2, false).unwrap();
    for (a, b) in [(&one, &two), (&two, &again)] {
        for (ra, rb) in a.runs[0].iter().zip(&b.runs[0]) {
            assert_eq!(ra.final_state, rb.final_state);
            assert_eq!(ra.stop_time, rb.stop_time);
            assert_eq!(ra.samples, rb.samples);
        }
    }
    // Different replicates are different runs.
    assert_ne!(one.runs[0][0].samples, one.runs[0][1].samples);
}

/// 60 robots packed in a 0.4 m x 0.4 m box, each switching at random among forward and
/// the two turns every second, for 2 min: positions stay finite and inside the walls and
/// no two bodies overlap by 1 mm or more, at every step.
#[test]
fn a_crowded_box_keeps_bodies_apart_and_inside() {
    let side = 0.4;
    let mut rng = Stream::new(9, 0, 0);
    let mut poses = Vec::new();
    while poses.len() < 60 {
        let (x, y) = (
            0.03 + rng.uniform() * (side - 0.06),
            0.03 + rng.uniform() * (side - 0.06),
        );
        let p = Pose {
            x,
            y,
            theta: rng.uniform() * std::f64::consts::TAU,
        };
        let c = disc_centre(p);
        let inside = c.0 > BODY_RADIUS
            && c.0 < side - BODY_RADIUS
            && c.1 > BODY_RADIUS
            && c.1 < side - BODY_RADIUS;
        if inside
            && poses.iter().all(|q: &Pose| {
                let d = disc_centre(*q);
                (d.0 - c.0).hypot(d.1 - c.1) >= 2.0 * BODY_RADIUS
            })
        {
            poses.push(p);
        }
    }
    let mut world = World::new(side, side, &poses, &Physics::default());
    let mut motors = vec![Motors::Forward; poses.len()];
    let bias = WheelBias {
        left: 0.0005,
        right: -0.0003,
    };
    let mut worst_overlap: f64 = 0.0;
    let mut out = Vec::new();
    for step in 0..1200 {
        if step % 10 == 0 {
            for m in motors.iter_mut() {
                *m = [Motors::Forward, Motors::TurnLeft, Motors::TurnRight]
                    [(rng.uniform() * 3.0) as usize % 3];
            }
        }
        let wheels: Vec<(f64, f64)> = motors
            .iter()
            .map(|m| actual_speeds(*m, bias, Drive::default()))
            .collect();
        world.step(&wheels);
        world.poses(&mut out);
        for (i, p) in out.iter().enumerate() {
            assert!(p.x.is_finite() && p.y.is_finite() && p.theta.is_finite());
            let c = disc_centre(*p);
            let slack = 0.001;
            assert!(
                c.0 > BODY_RADIUS - slack
                    && c.0 < side - BODY_RADIUS + slack
                    && c.1 > BODY_RADIUS - slack
                    && c.1 < side - BODY_RADIUS + slack,
                "robot {i} left the arena at step {step}: {c:?}"
            );
            for q in &out[i + 1..] {
                let d = disc_centre(*q);
                let overlap = 2.0 * BODY_RADIUS - (d.0 - c.0).hypot(d.1 - c.1);
                worst_overlap = worst_overlap.max(overlap);
            }
        }
    }
    assert!(
        worst_overlap < 0.001,
        "bodies overlapped by {worst_overlap} m"
    );
    assert_eq!(
        world.missed_contacts(),
        0,
        "a free robot was found touching another"
    );
}

/// Near a wall, a robot's own reach decides whether it stays in rapier (world.rs): one
/// driving along a wall 4 mm from it (its reach in a step is about 2.5 mm) is free, one a
/// little farther out driving into the wall is taken into rapier before it touches, stopped
/// by the wall, and never found touching it while free.
#[test]
fn near_a_wall_a_robot_is_free_until_its_reach_meets_the_wall() {
    let gap = 0.004;
    // The disc centre is 9.2 mm ahead of the origin, so heading along x it is level with it.
    let along = Pose {
        x: 0.5,
        y: BODY_RADIUS + gap,
        theta: 0.0,
    };
    let into = Pose {
        x: 0.3,
        y: 0.05,
        theta: -PI / 2.0,
    };
    let mut world = World::new(1.0, 1.0, &[along, into], &Physics::default());
    let forward = actual_speeds(Motors::Forward, WheelBias::default(), Drive::default());
    let mut out = Vec::new();
    let (mut free_along, mut engaged_into_near_wall) = (0, 0);
    for _ in 0..100 {
        world.step(&[forward, forward]);
        world.poses(&mut out);
        let wall_gap = |p: Pose| disc_centre(p).1 - BODY_RADIUS;
        // Robot 0 stays 4 mm from the wall (it drives straight along it).
        assert!((wall_gap(out[0]) - gap).abs() < 1e-6, "{:?}", out[0]);
        free_along += usize::from(world.is_free(0));
        if !world.is_free(1) && wall_gap(out[1]) < 0.003 {
            engaged_into_near_wall += 1;
        }
        assert!(
            wall_gap(out[1]) > -0.001,
            "robot 1 went into the wall: {:?}",
            out[1]
        );
    }
    assert!(
        free_along >= 99,
        "the robot along the wall was free at {free_along} of 100 steps"
    );
    assert!(
        engaged_into_near_wall > 10,
        "robot 1 was in rapier near the wall at {engaged_into_near_wall} steps"
    );
    assert!(world.is_free(0) && !world.is_free(1));
    assert_eq!(
        world.missed_contacts(),
        0,
        "a free robot was found touching a wall"
    );
}

/// A robot that nothing can touch moves outside rapier (world.rs): exactly as rapier moves
/// it. One robot in an open 4 m arena drives a random pattern of straight runs and turns
/// for 5 min, once free and once kept in rapier: the tracked poses agree to 1e-9 at every
/// step (rounding only), and the robot was free at almost every step (not in rapier by
/// default).
/// The tracked poses the simulation reads (headings kept as rotations, the angle computed
/// when read) are the world's poses bit for bit, free robots and robots in contact alike.
#[test]
fn tracked_poses_are_the_worlds_poses_bit_for_bit() {
    // Three robots: two driven into each other (in rapier), one alone (free).
    let start = [
        Pose {
            x: 0.5,
            y: 0.5,
            theta: 0.0,
        },
        Pose {
            x: 0.56,
            y: 0.5,
            theta: PI,
        },
        Pose {
            x: 1.5,
            y: 1.5,
            theta: 1.0,
        },
    ];
    let mut world = World::new(2.0, 2.0, &start, &Physics::default());
    let bias = WheelBias {
        left: 0.0003,
        right: -0.0001,
    };
    let (mut exact, mut tracked) = (Vec::new(), Poses::default());
    let (mut turned, mut alone_free, mut pair_in_rapier) = (0, 0, 0);
    for step in 0..600 {
        let motors = if step % 100 < 70 {
            Motors::Forward
        } else {
            Motors::TurnLeft
        };
        world.step(&[actual_speeds(motors, bias, Drive::default()); 3]);
        world.poses(&mut exact);
        world.tracked_into(&mut tracked);
        assert_eq!(tracked.len(), exact.len());
        for (i, p) in exact.iter().enumerate() {
            assert_eq!(tracked.position(i), (p.x, p.y), "step {step}, robot {i}");
            assert_eq!(
                tracked.theta(i).to_bits(),
                p.theta.to_bits(),
                "step {step}, robot {i}"
            );
            assert_eq!(tracked.pose(i), *p);
        }
        turned += usize::from(exact[2].theta != start[2].theta);
        alone_free += usize::from(world.is_free(2));
        pair_in_rapier += usize::from(!world.is_free(0));
    }
    assert!(
        alone_free > 500,
        "the lone robot free at {alone_free} of 600 steps"
    );
    assert!(
        pair_in_rapier > 50,
        "the pair in rapier at {pair_in_rapier} steps"
    );
    assert!(turned > 500, "the headings changed ({turned} steps)");
}

#[test]
fn a_free_robot_moves_as_rapier_moves_it() {
    let start = [Pose {
        x: 2.0,
        y: 2.0,
        theta: 0.3,
    }];
    let run = |free_robots: bool| {
        let physics = Physics {
            free_robots,
            ..Physics::default()
        };
        let mut world = World::new(4.0, 4.0, &start, &physics);
        let mut rng = Stream::new(4, 0, 0);
        let bias = WheelBias {
            left: 0.0004,
            right: -0.0002,
        };
        let mut motors = Motors::Forward;
        let (mut poses, mut free_steps, mut out) = (Vec::new(), 0, Vec::new());
        for step in 0..3000 {
            if step % 25 == 0 {
                motors = [
                    Motors::Forward,
                    Motors::TurnLeft,
                    Motors::TurnRight,
                    Motors::Stop,
                ][(rng.uniform() * 4.0) as usize % 4];
            }
            world.step(&[actual_speeds(motors, bias, Drive::default())]);
            free_steps += world.free_robots();
            world.poses(&mut out);
            poses.push(out[0]);
        }
        (poses, free_steps)
    };
    let (free, free_steps) = run(true);
    let (rapier, rapier_free_steps) = run(false);
    assert_eq!(rapier_free_steps, 0);
    assert!(free_steps > 2900, "free at {free_steps} of 3000 steps");
    let moved = (free[2999].x - 2.0).hypot(free[2999].y - 2.0);
    assert!(moved > 0.05, "the robot moved {moved} m");
    for (step, (a, b)) in free.iter().zip(&rapier).enumerate() {
        let d = (a.x - b.x).hypot(a.y - b.y);
        let turn = ((a.theta - b.theta + PI).rem_euclid(TAU) - PI).abs();
        assert!(d < 1e-9 && turn < 1e-9, "step {step}: {a:?} vs {b:?}");
    }
}

/// Free robots need a disc's reach in a step to fit in the 1 cm margin: two robots far
/// apart in an open arena are free at 1 cm/s, and both stay in rapier at 10 cm/s (a reach
/// of 2 cm), as does a robot driving along a wall 2 mm from it (within its 2.5 mm reach at
/// 1 cm/s); a NaN wheel speed keeps them all there.
#[test]
fn fast_robots_and_robots_by_a_wall_stay_in_rapier() {
    let poses = [
        Pose {
            x: 1.0,
            y: 1.0,
            theta: 0.0,
        },
        Pose {
            x: 2.0,
            y: 2.0,
            theta: 1.0,
        },
        Pose {
            x: 1.5,
            y: BODY_RADIUS + 0.002,
            theta: 0.0,
        },
    ];
    let mut world = World::new(3.0, 3.0, &poses, &Physics::default());
    for _ in 0..3 {
        world.step(&[(0.01, 0.01); 3]);
    }
    assert_eq!(
        world.free_robots(),
        2,
        "the two in the open are free at 1 cm/s"
    );
    world.step(&[(0.1, 0.1); 3]);
    assert_eq!(
        world.free_robots(),
        0,
        "at 10 cm/s every robot stays in rapier"
    );
    for _ in 0..3 {
        world.step(&[(0.01, 0.01); 3]);
    }
    world.step(&[(f64::NAN, 0.01), (0.01, 0.01), (0.01, 0.01)]);
    assert_eq!(
        world.free_robots(),
        0,
        "a NaN speed keeps every robot in rapier"
    );
    let mut out = Vec::new();
    world.poses(&mut out);
    assert!(out[1..].iter().all(|p| p.x.is_finite() && p.y.is_finite()));
}

/// In an arena too large to raster (its area overflows to infinity; the language caps a
/// side at 1e6 m, the `World` API does not) the wall check cannot run, so no robot is free.
#[test]
fn an_arena_too_large_to_raster_frees_no_robot() {
    let start = [Pose {
        x: 1.0,
        y: 1.0,
        theta: 0.0,
    }];
    let mut world = World::new(1e200, 1e200, &start, &Physics::default());
    for _ in 0..5 {
        world.step(&[(0.01, 0.01)]);
        assert_eq!(world.free_robots(), 0);
    }
    let middle = [Pose {
        x: 5e5,
        y: 5e5,
        theta: 0.0,
    }];
    let mut wide = World::new(1e6, 1e6, &middle, &Physics::default());
    for _ in 0..5 {
        wide.step(&[(0.01, 0.01)]);
    }
    assert_eq!(wide.free_robots(), 1, "a 1e6 m arena still frees its robot");
}

/// A robot pushed during a step moves faster than its own speeds say: robot A drives at
/// 2-4 cm/s into B, at rest 1-5 mm ahead, and C rests 1.1-1.5 mm beyond B. C must be in
/// rapier before B reaches it: no free robot is ever found touching another, and the worst
/// overlap is rapier's own (the same run with every robot kept in rapier).
#[test]
fn a_robot_pushed_into_a_resting_one_meets_it_in_rapier() {
    let diameter = 2.0 * BODY_RADIUS;
    let run = |speed: f64, gap_ab: f64, gap_bc: f64, free_robots: bool| {
        let centre_a = 1.0;
        let centre_b = centre_a + diameter + gap_ab;
        let centre_c = centre_b + diameter + gap_bc;
        // Facing +x, an origin lies one eccentricity behind its disc centre.
        let poses: Vec<Pose> = [centre_a, centre_b, centre_c]
            .iter()
            .map(|c| Pose {
                x: c - 0.0092,
                y: 1.0,
                theta: 0.0,
            })
            .collect();
        let physics = Physics {
            free_robots,
            ..Physics::default()
        };
        let mut world = World::new(3.0, 2.0, &poses, &physics);
        let mut out = Vec::new();
        let mut worst: f64 = 0.0;
        for _ in 0..30 {
            world.step(&[(speed, speed), (0.0, 0.0), (0.0, 0.0)]);
            world.poses(&mut out);
            for i in 0..3 {
                for j in i + 1..3 {
                    let (a, b) = (disc_centre(out[i]), disc_centre(out[j]));
                    worst = worst.max(diameter - (a.0 - b.0).hypot(a.1 - b.1));
                }
            }
        }
        let moved_c = disc_centre(out[2]).0 - centre_c;
        (world.missed_contacts(), worst, moved_c)
    };
    for speed in [0.02, 0.03, 0.04] {
        for gap_ab in [0.001, 0.002, 0.003, 0.004, 0.005] {
            for gap_bc in [0.0011, 0.0012, 0.0013, 0.0014, 0.0015] {
                let case = format!("{speed} m/s, gaps {gap_ab} and {gap_bc} m");
                let (missed, worst, moved_c) = run(speed, gap_ab, gap_bc, true);
                let (_, rapier_worst, _) = run(speed, gap_ab, gap_bc, false);
                assert!(moved_c > 0.002, "{case}: C was pushed {moved_c} m");
                assert_eq!(missed, 0, "{case}: a free robot was found touching another");
                assert!(
                    worst <= rapier_worst + 1e-4,
                    "{case}: worst overlap {worst} m against rapier's {rapier_worst} m"
                );
            }
        }
    }
}

/// MSD of scenarios/ch3/fig3_8.swarm at 30, 60, 120 and 180 s for a sub-step count, 24
/// replicates. The sub-step count is a literal in the file, so every count runs the same
/// random streams (paired runs): differences come from the physics alone.
fn fig3_8_msd(substeps: u32, solver_iterations: u32) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(common::root().join("scenarios/ch3/fig3_8.swarm")).unwrap();
    let text = text
        .replace(
            "kilobot { friction = mu }",
            &format!(
                "kilobot {{ friction = mu, substeps = {substeps}, solver_iterations = {solver_iterations} }}"
            ),
        )
        .replace("replicates 20", "replicates 24")
        .replace("sample every 1 s", "sample every 30 s");
    // The scenario's expectations read the 1 s grid this coarser one lacks; this test
    // compares sub-stepping, not the claims.
    let text: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("expect "))
        .map(|l| format!("{l}\n"))
        .collect();
    let x = common::prepare_text("fig3_8_substeps.swarm", &text);
    let r = experiment::run(&x, 0, false).unwrap();
    r.runs[0]
        .iter()
        .map(|run| [1, 2, 4, 6].iter().map(|&k| run.samples[k].1[0]).collect())
        .collect()
}

/// The default physics (2 sub-steps of 1 solver iteration per 0.1 s step) was chosen by
/// this comparison: its Fig 3.8 MSD stays within 8 % of 10 sub-steps (ARGoS's 0.01 s) of
/// rapier's default 4 iterations at every time, where 1 sub-step falls 10 % short in the
/// first minute (BENCHMARKS.md).
#[test]
fn default_substeps_reproduce_the_fine_fig_3_8_msd() {
    let fine = fig3_8_msd(10, 4);
    let physics = Physics::default();
    let default = fig3_8_msd(physics.substeps, physics.solver_iterations);
    assert_eq!((physics.substeps, physics.solver_iterations), (2, 1));
    for (k, t) in [30, 60, 120, 180].iter().enumerate() {
        let mean = |runs: &[Vec<f64>]| runs.iter().map(|r| r[k]).sum::<f64>() / runs.len() as f64;
        let (a, b) = (mean(&default), mean(&fine));
        assert!(
            (a / b - 1.0).abs() < 0.08,
            "t = {t} s: MSD {a:.5} vs {b:.5} with 10 sub-steps"
        );
    }
    // Sanity: a dense swarm spreads, and the curve grows.
    let m: Vec<f64> = (0..4)
        .map(|k| fine.iter().map(|r| r[k]).sum::<f64>() / 24.0)
        .collect();
    assert!(m.windows(2).all(|w| w[1] > w[0]), "{m:?}");
}

/// The micro-macro link on robots: the CDCI behaviour's robot rules are the reactions of
/// the ssa plan, one for one (same name, source state, target state, trigger partner).
#[test]
fn robot_rules_are_the_ssa_reactions() {
    let x = common::prepare_text("kilobot_rules.swarm", &small_cdci(1, 1, 1));
    let plan = &x.conditions[0].plan;
    let program = plan.program().unwrap();
    assert_eq!(program.rules.len(), plan.net.reactions.len());
    for (rule, reaction) in program.rules.iter().zip(&plan.net.reactions) {
        assert_eq!(rule.name, reaction.name);
        let consumed: Vec<u32> = reaction
            .delta
            .iter()
            .filter(|d| d.1 < 0)
            .map(|d| d.0)
            .collect();
        let produced: Vec<u32> = reaction
            .delta
            .iter()
            .filter(|d| d.1 > 0)
            .map(|d| d.0)
            .collect();
        assert_eq!(consumed, vec![rule.from], "{}", rule.name);
        assert_eq!(produced, vec![rule.to], "{}", rule.name);
        let partners: Vec<u32> = reaction
            .reactants
            .iter()
            .map(|r| r.0)
            .filter(|&s| s != rule.from)
            .collect();
        match rule.trigger {
            RuleTrigger::Message(sender) => assert_eq!(partners, vec![sender], "{}", rule.name),
            _ => assert!(partners.is_empty(), "{}", rule.name),
        }
    }
    // Discovering option i leads to state C[i], which stands for site i.
    assert_eq!(program.state_site, vec![None, Some(0), Some(1), Some(2)]);
}

/// Fig 4.8 at reduced size (50 robots in 1 m x 1 m, options of radius 12.5 cm on a 25 cm
/// polygon, tau0 = 10 min, 40 min limit, 30 runs per strategy): the step strategy is more
/// accurate than constant r = 100 (two-proportion z > 2; 26 against 15 of 30 here),
/// decides correctly in at least 80 % of runs, and never before tau0.
#[test]
fn fig4_8_reduced_step_beats_constant_high_interaction() {
    let runs = 30;
    let outcomes =
        |strategy| reduced_runs("fig4_8_reduced.swarm", &small_cdci(strategy, runs, 2019));
    let high = outcomes(1);
    let step = outcomes(3);
    let n = runs as f64;
    let (ps, ph) = (correct(&step) as f64 / n, correct(&high) as f64 / n);
    let pooled = (ps + ph) / 2.0;
    let z = (ps - ph) / (2.0 * pooled * (1.0 - pooled) / n).sqrt();
    assert!(z > 2.0, "step {ps:.2} vs r = 100 {ph:.2} (z = {z:.2})");
    assert!(ps >= 0.8, "step decided correctly in {ps:.2} of runs");
    for r in step.iter().filter(|r| r.outcome == 0) {
        assert!(
            r.stop_time > 600.0,
            "a step run decided before tau0: {}",
            r.stop_time
        );
    }
}

/// Fig 4.2 at reduced size (50 robots in 1 m x 1 m, n = 6, kappa = 0.9, 20 min limit, 20
/// runs per noise level): direct comparison is accurate without noise and loses accuracy
/// quickly with it (sigma^2 = 2), as in the thesis.
#[test]
fn fig4_2_reduced_direct_comparison_suffers_from_noise() {
    let accuracy = |sigma2: f64| {
        let runs = reduced_runs("fig4_2_reduced.swarm", &small_dc(6, sigma2, 20, 20, 42));
        correct(&runs) as f64 / 20.0
    };
    let (clean, noisy) = (accuracy(0.0), accuracy(2.0));
    let pooled = (clean + noisy) / 2.0;
    let z = (clean - noisy) / (2.0 * pooled * (1.0 - pooled) / 20.0).sqrt();
    assert!(clean >= 0.9, "noise-free DC accuracy {clean}");
    assert!(
        z > 2.0,
        "accuracy {clean} without noise vs {noisy} with sigma^2 = 2 (z = {z:.2})"
    );
}

/// Fig 4.2's two strategies at reduced size (50 robots in 1 m x 1 m, n = 3, kappa = 0.9,
/// sigma^2 = 2, 40 min limit, 60 runs each): under noise the step r_step(t) (tau0 = 10
/// min) is more accurate than direct comparison (one-sided: Fisher's exact test, p < 0.01,
/// in the step's favour). Here 49 of 60 against 27 of 60 (p = 5e-5). The step is correct
/// in about 80 % of runs at this size (95, 93 and 99 of 120 at 1, 4 and 2 solver
/// iterations, another seed) and direct comparison in about 40 %: 60 runs each make a p
/// above 0.01 unlikely, 30 did not (22 of 30 against 13 gave p = 0.035). (At this size,
/// unlike the thesis's 200 robots, the step too loses accuracy at sigma^2 = 4: 55 % against
/// 45 %, measured at 4 solver iterations.)
#[test]
fn fig4_2_reduced_step_beats_direct_comparison_under_noise() {
    let runs = 60;
    let step = SmallCdci {
        schedule: 2,
        n: 3,
        tau0_min: 10.0,
        sigma2: 2.0,
    };
    let step = reduced_runs("fig4_2_step.swarm", &small_cdci_with(&step, runs, 2019));
    let dc = reduced_runs("fig4_2_dc.swarm", &small_dc(3, 2.0, 40, runs, 2019));
    let (ks, kd, n) = (correct(&step), correct(&dc), runs as usize);
    let p = fisher(ks, n, kd, n);
    assert!(
        ks > kd && p < 0.01,
        "correct: step {ks} of {n}, direct comparison {kd} of {n} (Fisher p = {p:.2e})"
    );
}

/// Fig 4.9 at reduced size (50 robots in 1 m x 1 m, n = 3, kappa = 0.9, sigma^2 = 1, 40
/// min limit, 30 runs each): a step at tau0 = 0, before the options are discovered,
/// decides faster but less accurately than one at tau0 = 10 min, after the exploration
/// (Fisher's exact test of the correct shares and Welch's test of the decision times, both
/// p < 0.01 in the claimed direction). Here 11 of 30 correct, deciding after 6.1 min on
/// average, against 26 of 30 after 14.8 min.
#[test]
fn fig4_9_reduced_an_early_step_decides_faster_but_less_accurately() {
    let runs = 30;
    let step_at = |tau0_min| {
        let c = SmallCdci {
            schedule: 2,
            n: 3,
            tau0_min,
            sigma2: 1.0,
        };
        reduced_runs("fig4_9_reduced.swarm", &small_cdci_with(&c, runs, 2019))
    };
    let (early, late) = (step_at(0.0), step_at(10.0));
    let (ke, kl, n) = (correct(&early), correct(&late), runs as usize);
    let p = fisher(ke, n, kl, n);
    assert!(
        ke < kl && p < 0.01,
        "correct: tau0 = 0 {ke} of {n}, tau0 = 10 min {kl} of {n} (Fisher p = {p:.2e})"
    );
    let (te, tl) = (decision_times(&early), decision_times(&late));
    let p = welch(&te, &tl);
    assert!(
        te.mean < tl.mean && p < 0.01,
        "mean decision time: tau0 = 0 {:.0} s ({} runs), tau0 = 10 min {:.0} s ({} runs), \
         Welch p = {p:.2e}",
        te.mean,
        te.n,
        tl.mean,
        tl.n
    );
}

/// `track every 1 s` records every robot's origin: at t = 0 the Fig 3.8 rings exactly (the
/// disc centres on the ring radii, the origins `ECCENTRICITY` further out), and
/// at every time the recorded `msd` column is the mean squared displacement of the tracks.
#[test]
fn tracked_positions_agree_with_the_placement_and_the_msd() {
    let path = common::root().join("scenarios/ch3/fig3_8.swarm");
    let (x, r) = common::run(&path, &[], Some(1), 0);
    let run = &r.runs[0][0];
    assert_eq!(run.tracks.len(), 181);
    let start = &run.tracks[0].1;
    assert_eq!(start.len(), 50);
    let origin_radius = 0.033 + swarmlang::backend::kilobot::world::ECCENTRICITY;
    assert!((start[0].x - (1.5 + origin_radius)).abs() < 1e-12);
    assert!((start[0].y - 1.5).abs() < 1e-12);
    let column = x.conditions[0]
        .plan
        .observables
        .iter()
        .position(|(n, _)| n == "msd")
        .unwrap();
    for ((t, robots), (ts, values)) in run.tracks.iter().zip(&run.samples) {
        assert_eq!(t, ts);
        let msd = robots
            .iter()
            .zip(start)
            .map(|(p, s)| (p.x - s.x).powi(2) + (p.y - s.y).powi(2))
            .sum::<f64>()
            / 50.0;
        assert!((msd - values[column]).abs() < 1e-12, "t = {t}");
    }
}

/// A wall inside the arena stops robots: 20 robots placed left of a wall across the arena
/// at x = 0.5 m all drive toward +x for 80 s (80 cm); none gets past the wall, and the
/// placement kept clear of it.
#[test]
fn an_internal_wall_stops_robots() {
    let text = "experiment {\n  backend kilobot\n  arena 1 m by 1 m\n  robots 20\n\
                place uniform margin 5 cm\n  wall from (0.5 m, 0 m) to (0.5 m, 1 m)\n\
                motion straight\n  track every 10 s\n  stop when t >= 80 s\n  replicates 1\n}\n";
    let x = common::prepare_text("wall_test.swarm", text);
    let r = experiment::run(&x, 1, false).unwrap();
    let tracks = &r.runs[0][0].tracks;
    let start = &tracks[0].1;
    for (k, p) in start.iter().enumerate() {
        let c = disc_centre(Pose {
            x: p.x,
            y: p.y,
            theta: p.theta,
        });
        assert!(
            (c.0 - 0.5).abs() > BODY_RADIUS,
            "robot {k} placed on the wall"
        );
    }
    for (t, robots) in tracks {
        for (k, (p, s)) in robots.iter().zip(start).enumerate() {
            let (c, c0) = (
                disc_centre(Pose {
                    x: p.x,
                    y: p.y,
                    theta: p.theta,
                }),
                disc_centre(Pose {
                    x: s.x,
                    y: s.y,
                    theta: s.theta,
                }),
            );
            assert_eq!(
                c.0 < 0.5,
                c0.0 < 0.5,
                "robot {k} crossed the wall by t = {t}"
            );
        }
    }
}

/// `after leave go to (x, y)`: robots navigate by the ARK's GPS (cells of 1/32 of the
/// arena, headings in 12-degree steps) to the point. 8 robots placed uniformly in a 1 m arena
/// all end within 15 cm of (0.8 m, 0.8 m) after 4 min (they crowd around the goal cell).
#[test]
fn robots_go_to_a_point_by_gps() {
    let text = "behaviour b {\n  states Home = 8, Away\n  transition leave: Home -> Away rate 1\n\
                transition back: Away -> Home rate 0\n\
                robot {\n    update every 10 ticks\n    after leave go to (0.8 m, 0.8 m)\n  }\n}\n\
                experiment {\n  backend kilobot\n  arena 1 m by 1 m\n  place uniform margin 5 cm\n\
                track every 60 s\n  stop when t >= 4 min\n  replicates 1\n  seed 5\n}\n";
    let x = common::prepare_text("go_to_test.swarm", text);
    let r = experiment::run(&x, 1, false).unwrap();
    let run = &r.runs[0][0];
    assert_eq!(
        run.final_state,
        vec![0, 8],
        "every robot took the transition"
    );
    let (_, end) = run.tracks.last().unwrap();
    for (k, p) in end.iter().enumerate() {
        let d = (p.x - 0.8).hypot(p.y - 0.8);
        assert!(d < 0.15, "robot {k} ended {d:.3} m from the goal");
    }
}

/// `rotate sites about (x, y) in k steps`: each run turns the sites by a uniformly drawn
/// multiple of 360/k degrees. 4000 draws for one site and k = 4: each of the four
/// positions comes up 1000 +- 4 sd (sd = 27.4) times, and the site stays at radius 25 cm.
#[test]
fn sites_rotate_by_a_uniform_multiple_of_the_step() {
    let text = "let q = 1\nexperiment {\n  backend kilobot\n  arena 1 m by 1 m\n  robots 1\n\
                site option at (0.75 m, 0.5 m) radius 10 cm quality q\n\
                rotate sites about (0.5 m, 0.5 m) in 4 steps\n  stop when t >= 1 s\n}\n";
    let x = common::prepare_text("rotate_test.swarm", text);
    let setup = x.conditions[0]
        .plan
        .world::<swarmlang::backend::kilobot::setup::Setup>()
        .unwrap();
    let mut rng = Stream::new(3, 0, 0);
    let mut counts = [0usize; 4];
    for _ in 0..4000 {
        let s = &swarmlang::backend::kilobot::sim::run_sites(setup, &mut rng).unwrap()[0];
        assert!(((s.x - 0.5).hypot(s.y - 0.5) - 0.25).abs() < 1e-12);
        let k = ((s.y - 0.5)
            .atan2(s.x - 0.5)
            .rem_euclid(std::f64::consts::TAU)
            / std::f64::consts::FRAC_PI_2)
            .round() as usize
            % 4;
        counts[k] += 1;
    }
    for c in counts {
        assert!((c as f64 - 1000.0).abs() < 4.0 * 27.4, "{counts:?}");
    }
}

/// Lowering checks that each site placed `at random` fits the arena alone, not that they
/// fit together: two sites of radius 45 cm in a 1 m arena pass it, but no placement keeps
/// their centres 90 cm apart, so the run fails with an error (it used to leave the second
/// site at NaN and run on).
#[test]
fn random_sites_that_cannot_fit_together_fail_the_run() {
    let text = "let q = 1\nexperiment {\n  backend kilobot\n  arena 1 m by 1 m\n  robots 1\n\
                site option[i in 1..2] at random radius 45 cm quality q\n\
                stop when t >= 1 s\n  replicates 1\n}\n";
    let x = common::prepare_text("crowded_sites_test.swarm", text);
    let failure = experiment::run(&x, 1, false)
        .err()
        .expect("the sites cannot be placed");
    assert!(
        failure.error.message.contains("do not fit in the arena"),
        "{}",
        failure.error.message
    );
}

/// The pose track of one noise-free robot in the middle of a 1 m arena for 10 s, with
/// these `motion` and extra `kilobot { ... }` settings.
fn one_robot_track(motion: &str, settings: &str) -> Vec<(f64, Vec<TrackedRobot>)> {
    let text = format!(
        "experiment {{\n  backend kilobot\n  arena 1 m by 1 m\n  robots 1\n\
         place rings [1] radius 1 cm\n  motion {motion}\n\
         kilobot {{ bias_mean = 0 mm/s, bias_sd = 0 mm/s, {settings} }}\n\
         track every 1 s\n  stop when t >= 10 s\n  replicates 1\n}}\n"
    );
    let x = common::prepare_text("drive_settings.swarm", &text);
    let r = experiment::run(&x, 1, false).unwrap();
    r.runs[0][0].tracks.clone()
}

/// `kilobot { speed, turn_rate }` set the motor mapping: once up to speed (t = 5 s to 6 s),
/// a noise-free robot driving straight covers `speed` in a second, twice the default's 1 cm,
/// and one turning on one wheel turns by `turn_rate` (1 rad, not the default's 0.785).
/// The tolerance, 2 %, is far above the drive's settling error and far below the change.
#[test]
fn the_speed_and_turn_rate_settings_drive_the_wheels() {
    let straight = one_robot_track("straight", "speed = 2 cm/s");
    let (a, b) = (&straight[5].1[0], &straight[6].1[0]);
    let (moved, want) = ((b.x - a.x).hypot(b.y - a.y), 0.02);
    assert!((moved - want).abs() < 0.02 * want, "moved {moved} m in 1 s");
    let spin = one_robot_track("{\n    spin: turn left\n  }", "turn_rate = 1 /s");
    let (a, b) = (&spin[5].1[0], &spin[6].1[0]);
    let turned = (b.theta - a.theta).rem_euclid(std::f64::consts::TAU);
    assert!(
        (turned - 1.0).abs() < 0.02 * 1.0,
        "turned {turned} rad in 1 s"
    );
}

/// The lowering errors of a kilobot experiment in a 1 m arena with these entries.
fn placement_errors(entries: &str) -> Vec<String> {
    let text = format!(
        "experiment {{\n  backend kilobot\n  arena 1 m by 1 m\n  {entries}\n\
         stop when t >= 1 s\n}}\n"
    );
    let path = common::root().join("scenarios").join("fit_test.swarm");
    let loaded = swarmlang::loader::load_source(&path, text).unwrap();
    let checked = swarmlang::check::check(&loaded);
    experiment::check_errors(&checked)
        .into_iter()
        .map(|d| d.message)
        .collect()
}

/// The fit checks count each robot as `PACKING_RADIUS` (17.5 mm: body plus 1 mm), not the
/// bare 16.5 mm body. Uniform placement takes at most 40 % of the arena: 0.4 / (pi 17.5^2
/// mm^2) = 415.8 robots per square metre (467.7 with the body alone). Rings must keep the
/// outer ring one packing radius inside the arena: rings [4, 8] radius r reach 2r, so r
/// must be below (0.5 - 0.0175) / 2 = 24.125 cm (24.175 cm with the body alone).
#[test]
fn placement_fit_checks_count_robots_at_the_packing_radius() {
    let crowded = |n: u32| placement_errors(&format!("robots {n}"));
    assert_eq!(crowded(415), Vec::<String>::new());
    assert!(
        crowded(416)[0].contains("416 robots do not fit"),
        "{:?}",
        crowded(416)
    );
    let rings = |r: &str| placement_errors(&format!("robots 12\n  place rings [4, 8] radius {r}"));
    assert_eq!(rings("24.1 cm"), Vec::<String>::new());
    let outside = rings("24.15 cm");
    assert!(
        outside[0].contains("does not fit in the arena"),
        "{outside:?}"
    );
}
