//! Robot-controller constructs on the kilobot back-end (docs/language.md, "Robot
//! controllers"): `tests/fixtures/controller/every_construct.swarm` uses every one and its
//! runs are checked step by step (a `when` on a site input fires on the step the robot
//! enters the site, a tick timer fires on the first step past its ticks, an `any`
//! interrupt returns to the state it left, actions set LEDs and memory); `on ark message`
//! fires on the step of the first ARK message; `quantise percent` gives a tiny probability
//! the thesis code's 1 %; and the P_phi (eq 6.2) and P_d (eq 6.3) tables of the chapter-6
//! specification, written as user functions, in seconds and in the code's ticks.

use crate::common;
use swarmlang::agents::decide::percent;
use swarmlang::experiment;
use swarmlang::ir::TrackedRobot;

const RW: u32 = 0;
const GD: u32 = 1;
const TB: u32 = 2;
const AO: u32 = 3;

/// Kilobot ticks at control step k (3.1 per step, accumulated fractionally).
fn ticks(step: usize) -> u64 {
    step as u64 * 31 / 10
}

fn every_construct() -> Vec<Vec<(f64, Vec<TrackedRobot>)>> {
    let path = common::root().join("tests/fixtures/controller/every_construct.swarm");
    let (_, r) = common::run(&path, &[], None, 1);
    r.runs[0].iter().map(|run| run.tracks.clone()).collect()
}

fn in_source(r: &TrackedRobot) -> bool {
    (r.x - 1.0).hypot(r.y - 1.0) < 0.1
}

/// The robot's states, one per control step (tracks every 0.1 s from t = 0).
fn states(tracks: &[(f64, Vec<TrackedRobot>)], robot: usize) -> Vec<u32> {
    tracks.iter().map(|(_, rs)| rs[robot].state).collect()
}

/// `pickup: RW -> GD when site == 1`: a walking robot is in GD at exactly the steps where
/// it has just entered the source, and every robot gets there; `after pickup set` and
/// the GD entry's `set` and `led` have acted.
#[test]
fn a_when_on_the_site_input_fires_on_the_step_the_robot_enters_the_site() {
    for tracks in every_construct() {
        assert_eq!(tracks.len(), 601);
        for robot in 0..4 {
            let mut picked = 0;
            for k in 1..tracks.len() {
                let (before, now) = (&tracks[k - 1].1[robot], &tracks[k].1[robot]);
                if before.state != RW || now.state == AO {
                    continue;
                }
                let entered = in_source(now);
                assert_eq!(now.state == GD, entered, "robot {robot} at step {k}");
                if entered {
                    picked += 1;
                    let t = tracks[k].0;
                    // Qmax = max(1, quality 6), start = t, phi = P_phi(6) with Qmax 6 = 1.
                    assert_eq!(now.memory[..3], [6.0, t, 1.0], "robot {robot}");
                    assert_eq!(now.led, [0, 0, 3], "GD shows blue");
                }
            }
            assert!(picked >= 1, "robot {robot} never reached the source");
        }
    }
}

/// `rested: TB -> RW when ticks_in_state > 320`: a robot leaves TB at the first step whose
/// clock is more than 320 ticks past the step it entered TB (also when it re-entered TB
/// by `return`); TB shows red.
#[test]
fn a_tick_timer_fires_on_the_first_step_past_its_ticks() {
    let mut timed = 0;
    for tracks in every_construct() {
        for robot in 0..4 {
            let s = states(&tracks, robot);
            for entry in (1..s.len()).filter(|&k| s[k] == TB && s[k - 1] != TB) {
                let expected = (entry..s.len()).find(|&k| ticks(k) - ticks(entry) > 320);
                let left = (entry..s.len()).find(|&k| s[k] != TB);
                let interrupted = left.is_some_and(|k| s[k] == AO);
                if !interrupted {
                    assert_eq!(left, expected, "robot {robot} entered TB at step {entry}");
                    timed += usize::from(left.is_some());
                }
                assert_eq!(tracks[entry].1[robot].led, [3, 0, 0], "TB shows red");
            }
        }
    }
    assert!(timed >= 4, "only {timed} timed exits");
}

/// `avoid: any -> AO when t >= 30 s and avoided == 0` takes every robot into AO at the step
/// of 30 s, whatever its state, and `resume: AO -> return when time_in_state >= 2 s`
/// brings it back into that state 2 s later (re-entering it: its LED is that state's).
#[test]
fn an_interrupt_from_any_state_returns_to_the_state_it_left() {
    let mut from_tb = 0;
    for tracks in every_construct() {
        for robot in 0..4 {
            let s = states(&tracks, robot);
            assert!(s[..300].iter().all(|&x| x != AO));
            assert!(
                s[300..320].iter().all(|&x| x == AO),
                "robot {robot}: {:?}",
                &s[295..325]
            );
            assert_eq!(s[320], s[299], "robot {robot} returns to the state it left");
            from_tb += usize::from(s[299] == TB);
            assert_eq!(tracks[300].1[robot].memory[3], 1.0, "avoided is set");
        }
    }
    assert!(from_tb > 0, "no robot was interrupted while turning back");
}

/// Robots start in W, shown red (a GPS request); the ARK first sees the LED at the second
/// step and answers with a GPS message, on which `go: W -> X on ark message` fires: every
/// robot is in X from the second step on, none before.
#[test]
fn on_ark_message_fires_at_the_step_of_the_first_ark_message() {
    let text = "behaviour b {\n  states W = 5, X\n  transition go: W -> X on ark message\n\
                robot {\n    led: W red\n  }\n}\n\
                experiment {\n  backend kilobot\n  arena 2 m by 2 m\n  place rings [5] radius 0.5 m\n\
                track every 0.1 s\n  stop when t >= 1 s\n  replicates 1\n  seed 3\n}\n";
    let x = common::prepare_text("ark_event.swarm", text);
    let r = experiment::run(&x, 1, false).unwrap();
    let tracks = &r.runs[0][0].tracks;
    for (k, (_, robots)) in tracks.iter().enumerate() {
        let want = if k >= 2 { 1 } else { 0 };
        assert!(robots.iter().all(|r| r.state == want), "step {k}");
    }
}

/// `when t >= 0 s probability 1e-7` leaves W at a rate of 1e-7 per step: with `quantise
/// percent` the thesis code's 1 % per step. Of 200 robots, the number gone after 100 steps
/// is Binomial(200, 1 - 0.99^100 = 0.634) (checked within 4 standard deviations, 27.3);
/// exact, it is Binomial(200, 1e-5): none, but for a chance of 0.2 %.
#[test]
fn percent_quantisation_draws_a_tiny_probability_as_one_percent() {
    let scenario = |quantise: &str| {
        format!(
            "behaviour b {{\n  states W = 200, X\n  transition leave: W -> X when t >= 0 s probability 1e-7\n\
             robot {{\n    {quantise}\n  }}\n}}\n\
             experiment {{\n  backend kilobot\n  arena 10 m by 10 m\n  place uniform\n\
             stop when t >= 10 s\n  replicates 1\n  seed 17\n}}\n"
        )
    };
    let gone = |text: &str| {
        let x = common::prepare_text("percent.swarm", text);
        let r = experiment::run(&x, 1, false).unwrap();
        r.runs[0][0].final_state[1]
    };
    let quantised = gone(&scenario("quantise percent")) as f64;
    let p = 1.0 - 0.99f64.powi(100);
    let sd = (200.0 * p * (1.0 - p)).sqrt();
    assert!((quantised - 200.0 * p).abs() < 4.0 * sd, "{quantised} gone");
    assert_eq!(gone(&scenario("")), 0);
}

/// The P_phi and P_d tables of the chapter-6 specification (section 3.4), with eqs 6.2 and
/// 6.3 written as user functions clipped to [0, 1] and evaluated by the language: exact,
/// and quantised as `quantise percent` draws them; P_d in seconds (the thesis) and in
/// Kilobot ticks (the code: t in ticks at 31 per second, t_max = 100 x 30 ticks).
#[test]
fn eq_6_2_and_6_3_as_user_functions_match_the_specification_tables() {
    let cells = [
        // P_phi(Q) with Q / Q_max = r, Q_max = 10
        ("phi(0.85, 4)", 0.2794, 0.28),
        ("phi(0.85, 5)", 0.4274, 0.43),
        ("phi(0.85, 6)", 0.5674, 0.57),
        ("phi(1, 4)", 0.2231, 0.23),
        ("phi(10, 4)", 3.06e-7, 0.01),
        ("phi(0.85, 15)", 1.0, 1.0),
        // P_d in seconds
        ("pd(0, 30)", 2.8e-6, 0.01),
        ("pd(0, 60)", 0.0057, 0.01),
        ("pd(0, 80)", 0.1069, 0.11),
        ("pd(0, 90)", 0.3485, 0.35),
        ("pd(0, 100)", 1.0, 1.0),
        ("pd(0, 120)", 1.0, 1.0),
        ("pd(0.85, 30)", 2.9e-4, 0.01),
        ("pd(0.85, 60)", 0.0179, 0.02),
        ("pd(0.85, 80)", 0.0872, 0.09),
        ("pd(0.85, 90)", 0.1653, 0.17),
        ("pd(0.85, 100)", 0.2922, 0.3),
        ("pd(0.85, 120)", 0.7839, 0.79),
        ("pd(10, 30)", 0.0026, 0.01),
        ("pd(10, 60)", 0.0052, 0.01),
        ("pd(10, 80)", 0.0067, 0.01),
        ("pd(10, 90)", 0.0075, 0.01),
        ("pd(10, 100)", 0.0083, 0.01),
        ("pd(10, 120)", 0.0098, 0.01),
    ];
    // The code's variant, quantised (the specification gives only these).
    let ticks_cells = [
        ("pd_ticks(0, 80 s)", 0.01),
        ("pd_ticks(0, 90 s)", 0.02),
        ("pd_ticks(0, 95 s)", 0.37),
        ("pd_ticks(0, 97 s)", 1.0),
        ("pd_ticks(0.85, 80 s)", 0.01),
        ("pd_ticks(0.85, 90 s)", 0.04),
        ("pd_ticks(0.85, 100 s)", 0.78),
        ("pd_ticks(0.85, 110 s)", 1.0),
        ("pd_ticks(10, 100 s)", 0.01),
        ("pd_ticks(10, 110 s)", 0.02),
    ];
    let mut text = String::from(
        "param Qmax = 10\nparam t_max = 100 s\n\
         fn phi(a, Q) = clamp(exp(a * (Q - Qmax) / Q), 0, 1)\n\
         fn pd(a, x) = clamp((a + 1)^-2 * exp((x - t_max / 1 s) / ((a + 1) * sqrt(x))), 0, 1)\n\
         fn pd_ticks(a, tt) = pd_code(a, tt / 1 ticks, 30 * t_max / 1 s)\n\
         fn pd_code(a, x, xmax) = clamp((a + 1)^-2 * exp((x - xmax) / ((a + 1) * sqrt(x))), 0, 1)\n",
    );
    for (k, (call, _, _)) in cells.iter().enumerate() {
        text += &format!("param c{k} = {call}\n");
    }
    for (k, (call, _)) in ticks_cells.iter().enumerate() {
        text += &format!("param d{k} = {call}\n");
    }
    let path = common::root().join("scenarios/tables.swarm");
    let loaded = swarmlang::loader::load_source(&path, text).unwrap();
    let checked = swarmlang::check::check(&loaded);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    let m = &checked.model;
    let values = swarmlang::lower::resolve_params(m, &Default::default()).unwrap();
    let value = |name: &str| values[m.param_index(name).unwrap()];
    for (k, (call, exact, quantised)) in cells.iter().enumerate() {
        let v = value(&format!("c{k}"));
        // The table gives 4 decimals (2 significant digits below 0.01).
        let tolerance = if *exact < 0.01 { 0.01 * exact } else { 5e-5 };
        assert!((v - exact).abs() <= tolerance, "{call} = {v}, not {exact}");
        assert!((percent(v) - quantised).abs() < 1e-12, "{call} quantised");
    }
    for (k, (call, quantised)) in ticks_cells.iter().enumerate() {
        let v = value(&format!("d{k}"));
        assert!((percent(v) - quantised).abs() < 1e-12, "{call} = {v}");
    }
}

/// Same seed, same runs on 1 and 2 threads, with every construct in play (a coin-side
/// pivot and percent draws included).
#[test]
fn the_fixture_runs_the_same_on_any_number_of_threads() {
    let path = common::root().join("tests/fixtures/controller/every_construct.swarm");
    let (_, one) = common::run(&path, &[], None, 1);
    let (_, two) = common::run(&path, &[], None, 2);
    for (a, b) in one.runs[0].iter().zip(&two.runs[0]) {
        assert_eq!(a.tracks, b.tracks);
        assert_eq!(a.final_state, b.final_state);
    }
}

/// A step rule that cannot fire draws nothing: a random-walking swarm with a rate rule runs
/// the same, pose for pose, when a `when` rule whose condition never holds (and a
/// `while` list in a state no robot enters) is added.
#[test]
fn step_rules_that_cannot_fire_leave_every_draw_where_it_was() {
    let scenario = |extra: &str, actions: &str| {
        format!(
            "behaviour b {{\n  states U = 8, C, D\n  transition commit: U -> C rate 0.05\n{extra}\
             robot {{\n    update every 10 ticks\n{actions}  }}\n}}\n\
             experiment {{\n  backend kilobot\n  arena 2 m by 2 m\n  place uniform\n\
             motion random_walk(5 s, 0 s to 3 s)\n  track every 1 s\n\
             stop when t >= 40 s\n  replicates 2\n  seed 21\n}}\n"
        )
    };
    let plain = common::prepare_text("plain.swarm", &scenario("", ""));
    let with = common::prepare_text(
        "with_step_rule.swarm",
        &scenario(
            "  transition never: any -> D when t < 0 s probability 0.5\n",
            "    while D: pivot either for 1 s\n",
        ),
    );
    let (a, b) = (
        experiment::run(&plain, 1, false).unwrap(),
        experiment::run(&with, 1, false).unwrap(),
    );
    for (ra, rb) in a.runs[0].iter().zip(&b.runs[0]) {
        assert_eq!(ra.tracks, rb.tracks);
    }
    assert!(a.runs[0][0].final_state[1] > 0, "some robots committed");
}
