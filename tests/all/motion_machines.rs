//! Motion machines (`motion { ... }`) and LED colours (`led: C green`) on the kilobot
//! back-end: the machine that spells out the built-in random walk runs it exactly, a `when`
//! entry stops robots as they commit while the others keep driving, and every tracked LED
//! is its state's colour. And `on arrival` transitions (goal reached) on the kilobot and
//! points back-ends.

use crate::common;

use swarmlang::experiment;

/// Fig 3.8's dense swarm (50 robots in rings, 60 s instead of 3 min): the motion machine
/// `walk: forward for 10 s then spin; spin: turn either for uniform(0 s, 4 s) then walk`
/// is the built-in `random_walk(10 s, 0 s to 4 s)` and draws in the same order, so every
/// tracked pose of two seeded runs is identical.
#[test]
fn a_machine_spelling_out_the_random_walk_runs_it_exactly() {
    let scenario = |motion: &str| {
        format!(
            "experiment {{\n  backend kilobot\n  arena 3 m by 3 m\n\
             place rings [4, 8, 16, 22] radius 0.033 m\n  robots 50\n  {motion}\n\
             stop when t >= 60 s\n  track every 1 s\n  replicates 2\n  seed 38\n}}\n"
        )
    };
    let builtin = common::prepare_text(
        "walk_builtin.swarm",
        &scenario("motion random_walk(10 s, 0 s to 4 s)"),
    );
    let machine = common::prepare_text(
        "walk_machine.swarm",
        &scenario(
            "motion {\n    walk: forward for 10 s then spin\n\
             spin: turn either for uniform(0 s, 4 s) then walk\n  }",
        ),
    );
    let a = experiment::run(&builtin, 2, false).unwrap();
    let b = experiment::run(&machine, 2, false).unwrap();
    for (ra, rb) in a.runs[0].iter().zip(&b.runs[0]) {
        assert_eq!(ra.tracks.len(), 61);
        assert_eq!(ra.tracks, rb.tracks);
    }
    // The walk did turn robots: headings changed (not a straight drive).
    let (start, end) = (&a.runs[0][0].tracks[0].1, &a.runs[0][0].tracks[60].1);
    let turned = start
        .iter()
        .zip(end)
        .filter(|(s, e)| (s.theta - e.theta).abs() > 0.1)
        .count();
    assert!(turned > 25, "only {turned} of 50 robots turned");
}

/// Six robots far apart in a 3 m arena drive straight on (`walk: forward`) until they
/// commit (rate 0.2 per 10-tick update, so all have committed within a minute or so); the
/// `when: C -> rest` entry puts a committed robot into `rest: stop`. So an uncommitted
/// robot covers about 1 cm per second, a committed one does not move (1 mm slack), and
/// every tracked LED after t = 0 is blue for U and green for C.
#[test]
fn robots_stop_when_they_commit_and_show_their_state_colour() {
    let text = "behaviour b {\n  states U = 6, C\n  transition commit: U -> C rate 0.02\n\
                transition never: C -> U rate 0\n\
                robot {\n    update every 10 ticks\n    led: U blue\n    led: C green\n  }\n}\n\
                experiment {\n  backend kilobot\n  arena 3 m by 3 m\n  place rings [6] radius 1 m\n\
                motion {\n    walk: forward\n    rest: stop\n    when: C -> rest\n  }\n\
                track every 1 s\n  stop when t >= 120 s\n  replicates 1\n  seed 9\n}\n";
    let x = common::prepare_text("motion_when.swarm", text);
    let r = experiment::run(&x, 1, false).unwrap();
    let run = &r.runs[0][0];
    assert_eq!(run.final_state, vec![0, 6], "every robot committed");
    let (committed, uncommitted) = (1, 0);
    let mut moving_seconds = 0;
    for pair in run.tracks.windows(2) {
        let ((_, before), (t, after)) = (&pair[0], &pair[1]);
        for (k, (b, a)) in before.iter().zip(after).enumerate() {
            let moved = (a.x - b.x).hypot(a.y - b.y);
            // One step of latency: a robot that committed during this second may still
            // have driven part of it, so judge by its state at the start of the second.
            if b.state == committed {
                assert!(
                    moved < 1e-3,
                    "robot {k} moved {moved} m at t = {t} while committed"
                );
            } else if a.state == uncommitted {
                moving_seconds += 1;
                assert!(
                    (0.007..0.013).contains(&moved),
                    "robot {k} moved {moved} m in one second at t = {t} while uncommitted"
                );
            }
        }
        for (k, a) in after.iter().enumerate() {
            let want = if a.state == committed {
                [0, 3, 0]
            } else {
                [0, 0, 3]
            };
            assert_eq!(a.led, want, "robot {k}'s LED at t = {t}");
        }
    }
    assert!(
        moving_seconds > 30,
        "only {moving_seconds} robot-seconds of driving"
    );
}

/// `transition home: Away -> There on arrival rate 1` fires once a robot has reached the
/// point it was sent to (`after leave go to`), and not before: on the kilobot back-end 8
/// robots all end in `There` near the goal, at every tracked second a robot in `There` is
/// within 15 cm of it, and no
/// robot is in `There` sooner than it could have driven from its start to the goal (with
/// the seed's robots first there 2-4 times later than that bound, as they drive at about
/// 1 cm/s and turn on the way); on the points back-end (20 agents, walled 1 m arena) the
/// same behaviour file sends every agent there too. A transition on arrival cannot run on
/// ssa.
#[test]
fn on_arrival_fires_when_the_goal_is_reached() {
    let behaviour = "behaviour b {\n  states Home = N, Away, There\n\
                     transition leave: Home -> Away rate 1\n\
                     transition home: Away -> There on arrival rate 1\n\
                     robot {\n    update every 10 ticks\n    after leave go to (0.8 m, 0.8 m)\n  }\n}\n";
    let kilobot = format!(
        "param N = 8\n{behaviour}experiment {{\n  backend kilobot\n  arena 1 m by 1 m\n\
         place uniform margin 5 cm\n  track every 1 s\n  stop when t >= 4 min\n\
         replicates 1\n  seed 5\n}}\n"
    );
    let x = common::prepare_text("arrival_kilobot.swarm", &kilobot);
    let r = experiment::run(&x, 1, false).unwrap();
    let run = &r.runs[0][0];
    assert_eq!(run.final_state, vec![0, 0, 8], "every robot arrived");
    for (t, robots) in &run.tracks {
        for (k, p) in robots.iter().enumerate() {
            if p.state == 2 {
                let d = (p.x - 0.8).hypot(p.y - 0.8);
                assert!(
                    d < 0.15,
                    "robot {k} is There at t = {t} but {d:.3} m from the goal"
                );
            }
        }
    }
    for (k, start) in run.tracks[0].1.iter().enumerate() {
        let arrived = run.tracks.iter().find(|(_, robots)| robots[k].state == 2);
        let (t, _) = arrived.expect("every robot arrived");
        let soonest = soonest_arrival((start.x, start.y), (0.8, 0.8));
        assert!(
            *t >= soonest,
            "robot {k} is There at t = {t} s, before it could have driven there ({soonest:.1} s)"
        );
    }
    let points = format!(
        "param N = 20\n{behaviour}experiment {{\n  backend points\n  arena 1 m by 1 m\n\
         points {{ torus = 0 }}\n  stop when t >= 400 steps\n  replicates 1\n  seed 5\n}}\n"
    );
    let x = common::prepare_text("arrival_points.swarm", &points);
    let r = experiment::run(&x, 1, false).unwrap();
    assert_eq!(
        r.runs[0][0].final_state,
        vec![0, 0, 20],
        "every agent arrived"
    );
    let ssa =
        format!("param N = 8\n{behaviour}experiment {{\n  backend ssa\n  stop when t >= 1 s\n}}\n");
    let path = common::root().join("scenarios").join("arrival_ssa.swarm");
    let loaded = swarmlang::loader::load_source(&path, ssa).unwrap();
    let checked = swarmlang::check::check(&loaded);
    let errors = swarmlang::experiment::check_errors(&checked);
    assert!(
        errors
            .iter()
            .any(|d| d.message.contains("`on arrival` needs a robot back-end")),
        "{errors:?}"
    );
}

/// The earliest time a robot starting at `start` can have arrived at `goal` in a 1 m
/// kilobot arena with the default settings. Arrival means the robot's GPS cell is the
/// goal's, so it is then within a cell diagonal of the goal. And no robot's origin moves
/// faster than the forward speed plus five standard deviations of a wheel's bias, 1.93 cm/s
/// (faster takes a wheel 5 sd fast: probability 5e-6 for 16 wheels): a one-wheel turn moves
/// it at half the turning wheel's 2 cm/s, and a pushed robot moves at most as fast as its
/// pusher.
fn soonest_arrival(start: (f64, f64), goal: (f64, f64)) -> f64 {
    use swarmlang::backend::kilobot::{motion::Drive, setup::Noise};
    use swarmlang::ir::catalogue::kilobot::default_of;
    let cell = 1.0 / default_of("gps_cells");
    let v_max = Drive::default().speed + 5.0 * Noise::default().bias_sd;
    let d = (start.0 - goal.0).hypot(start.1 - goal.1);
    (d - cell * 2f64.sqrt()).max(0.0) / v_max
}
