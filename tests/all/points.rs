//! The points back-end and the chapter-5 adaptation study end to end, at fixed seeds and
//! reduced sizes (stated per test): determinism, the trailing-average consensus, Compare
//! adapting exactly when the new option is better by k, Forget adapting more slowly, and
//! the same behaviour file running unchanged on `points` and on `kilobot`.

use crate::common;

use swarmlang::experiment;
use swarmlang::experiment::stats::wilson;
use swarmlang::ir::RunResult;

fn fig5_9() -> std::path::PathBuf {
    common::root().join("scenarios/ch5/fig5_9_10.swarm")
}

/// Runs of one Fig 5.9/5.10 condition (S = 50, 60,000 steps, as in the thesis).
fn fig5_9_runs(rule: f64, change: f64, dv: f64, runs: u64) -> Vec<RunResult> {
    let sets = [("rule_used", rule), ("change", change), ("dv", dv)];
    let (_, r) = common::run(&fig5_9(), &sets, Some(runs), 0);
    r.runs[0].clone()
}

const ADAPTED: usize = 0;
const STAGNATED: usize = 1;

fn count(runs: &[RunResult], outcome: usize) -> usize {
    runs.iter().filter(|r| r.outcome == outcome).count()
}

#[test]
fn same_seed_same_runs_on_any_number_of_threads() {
    let sets = [("rule_used", 0.0), ("change", 0.0), ("dv", 0.3)];
    let (_, one) = common::run(&fig5_9(), &sets, Some(3), 1);
    let (_, two) = common::run(&fig5_9(), &sets, Some(3), 2);
    for (a, b) in one.runs[0].iter().zip(&two.runs[0]) {
        assert_eq!(a.final_state, b.final_state);
        assert_eq!(a.stop_time, b.stop_time);
        assert_eq!(a.samples, b.samples);
    }
    assert_ne!(one.runs[0][0].stop_time, one.runs[0][1].stop_time);
}

/// Fig 5.9(a) at 12 and 6 runs per condition (the thesis: 100): with Compare (k = 0.1) the
/// swarm switches to an appeared option better by dv = 0.2 >= k, and keeps its decision
/// when the new option is no better (dv = 0). A 5000-step average share of 0.8 cannot be
/// reached sooner than 4000 steps after the option appears, which every adaptation time
/// must respect.
#[test]
fn compare_adapts_when_the_new_option_is_better_by_k_and_only_then() {
    let better = fig5_9_runs(0.0, 0.0, 0.2, 12);
    let (lo, _) = wilson(count(&better, ADAPTED), better.len());
    assert!(
        lo > 0.6,
        "dv = 0.2: {} of 12 adapted",
        count(&better, ADAPTED)
    );
    for r in better.iter().filter(|r| r.outcome == ADAPTED) {
        let since_change = r.stop_time - 10_000.0;
        assert!(since_change >= 4000.0, "adapted after {since_change} steps");
    }
    let same = fig5_9_runs(0.0, 0.0, 0.0, 6);
    let (lo, _) = wilson(count(&same, STAGNATED), same.len());
    let (_, hi) = wilson(count(&same, ADAPTED), same.len());
    assert!(
        lo > 0.5 && hi < 0.5,
        "dv = 0: {:?}",
        same.iter().map(|r| r.outcome).collect::<Vec<_>>()
    );
}

/// Fig 5.9(a) vs 5.10(a) at dv = 0.1, 24 runs each: Forget adapts more slowly than
/// Compare (the thesis: about 12,000 vs 5,500 steps; Welch z > 2, one-sided 2.3 %). Runs
/// that never adapt count with the whole remaining time, which only makes Forget look
/// faster.
#[test]
fn forget_adapts_more_slowly_than_compare() {
    let time =
        |runs: &[RunResult]| -> Vec<f64> { runs.iter().map(|r| r.stop_time - 10_000.0).collect() };
    let compare = time(&fig5_9_runs(0.0, 0.0, 0.1, 24));
    let forget = time(&fig5_9_runs(1.0, 0.0, 0.1, 24));
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let var = |v: &[f64]| {
        let m = mean(v);
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
    };
    let se = (var(&compare) / 24.0 + var(&forget) / 24.0).sqrt();
    let z = (mean(&forget) - mean(&compare)) / se;
    assert!(
        z > 2.0,
        "Forget {:.0} vs Compare {:.0} steps (z = {z:.2})",
        mean(&forget),
        mean(&compare)
    );
}

/// The weighted voter file, unchanged, on both agent back-ends: every agent starts
/// committed to option 2 (0.6) while option 1 (0.8) is there, so Compare (k = 0.1) moves
/// the swarm to option 1; when option 1 then disappears the swarm leaves it. Points: 50
/// agents, the change at step 6000 of 9000. Kilobot: 50 robots in 1 m x 1 m, the change at
/// 10 of 20 min. Eight runs each; the share on option 1 is read from the samples: at least
/// half of the swarm on option 1 on average before it goes (robots: about 0.62, single
/// runs from 0.3 to 0.9), at most a tenth in every run after.
#[test]
fn the_same_behaviour_file_runs_on_points_and_on_kilobot() {
    let behaviour = "import stdlib/adaptation/weighted_voter with {\n\
        S = 50, n = 4, q1 = 0.8, q2 = 0.6, q3 = 0.4, q4 = 0.2, rule = 0, start_option = 2 }\n";
    let sites = "site option[i in 1..4] at (if i == 1 or i == 3 then 25 cm else 75 cm, \
        if i <= 2 then 25 cm else 75 cm) radius 20 cm quality v[i]\n";
    let points = format!(
        "{behaviour}experiment {{\n  backend points\n  arena 1 m by 1 m\n  {sites}\
         at 6000 steps: option[1] disappears\n  replicates 8\n  seed 5\n\
         stop when t >= 9000 steps\n  observe on1 = C[1] / S\n  sample every 3000 steps\n}}\n"
    );
    let kilobot = format!(
        "{behaviour}experiment {{\n  backend kilobot\n  arena 1 m by 1 m\n  place uniform margin 2 cm\n\
         motion random_walk(300 ticks, 1 ticks to 150 ticks)\n  {sites}\
         at 10 min: option[1] disappears\n  replicates 8\n  seed 5\n\
         stop when t >= 20 min\n  observe on1 = C[1] / S\n  sample every 10 min\n}}\n"
    );
    for (name, text, before, after) in [
        ("voter_points.swarm", points, 2, 3),
        ("voter_kilobot.swarm", kilobot, 1, 2),
    ] {
        let x = common::prepare_text(name, &text);
        let r = experiment::run(&x, 0, false).unwrap();
        let runs = &r.runs[0];
        assert_eq!(runs.len(), 8, "{name}");
        let mut before_sum = 0.0;
        for run in runs {
            assert_eq!(run.final_state.iter().sum::<i64>(), 50, "{name}");
            let share = |k: usize| run.samples[k].1[0];
            assert_eq!(share(0), 0.0, "{name}: nobody starts on option 1");
            before_sum += share(before);
            assert!(
                share(after) <= 0.1,
                "{name}: {} still on option 1 after it went",
                share(after)
            );
        }
        let before_mean = before_sum / runs.len() as f64;
        assert!(
            before_mean >= 0.5,
            "{name}: {before_mean} on option 1 on average before it goes"
        );
    }
}

/// Fig 5.13 at two of its communication ranges, 8 runs each (the thesis: 100), S = 200:
/// with C_r = 0.05 the swarm adapts to the better option that appears, with C_r = 0.5 it
/// keeps its old decision (a newly committed agent hears too many peers of the old
/// opinion). Two-proportion z-test.
#[test]
fn adaptation_falls_as_the_communication_range_grows() {
    let path = common::root().join("scenarios/ch5/fig5_13.swarm");
    let adapted = |cr: f64| {
        let (_, r) = common::run(&path, &[("rule_used", 0.0), ("Cr", cr)], Some(8), 0);
        count(&r.runs[0], ADAPTED) as f64 / 8.0
    };
    let (near, far) = (adapted(0.05), adapted(0.5));
    let pooled = (near + far) / 2.0;
    let z = (near - far) / (pooled * (1.0 - pooled) * 2.0 / 8.0).sqrt();
    assert!(
        z > 2.5,
        "C_r = 0.05: {near} adapted; C_r = 0.5: {far} (z = {z:.2})"
    );
}

/// A rectangular area (`site nest at (0.5 m, 0.5 m) size 40 cm by 10 cm`) is found only
/// inside it: 300 agents on the torus commit on first entering it (probability 1), and every
/// agent that commits in a step started that step within the rectangle (tracked every
/// step), and many commit more than 5 cm from its centre along x (it is 40 cm wide, not a
/// 10 cm disc).
#[test]
fn a_rectangular_area_is_found_only_inside_it() {
    let text = "behaviour b {\n  states U = 300, C[i in 1..1]\n\
                transition find[i in 1..1]: U -> C[i] on discovery(i) rate 1\n}\n\
                experiment {\n  backend points\n  arena 1 m by 1 m\n\
                site nest[i in 1..1] at (0.5 m, 0.5 m) size 40 cm by 10 cm quality 1\n\
                track every 1 steps\n  stop when t >= 300 steps\n  replicates 1\n  seed 3\n}\n";
    let x = common::prepare_text("rect_area.swarm", text);
    let r = experiment::run(&x, 1, false).unwrap();
    let tracks = &r.runs[0][0].tracks;
    let (mut commits, mut off_axis) = (0, 0);
    for pair in tracks.windows(2) {
        let ((_, before), (t, after)) = (&pair[0], &pair[1]);
        for (k, (b, a)) in before.iter().zip(after).enumerate() {
            if b.state == 0 && a.state == 1 {
                let (dx, dy) = ((b.x - 0.5).abs(), (b.y - 0.5).abs());
                assert!(
                    dx <= 0.2 + 1e-12 && dy <= 0.05 + 1e-12,
                    "agent {k} committed at step {t} from ({:.3}, {:.3}), outside the area",
                    b.x,
                    b.y
                );
                commits += 1;
                off_axis += usize::from(dx > 0.05);
            }
        }
    }
    assert!(commits > 50, "only {commits} agents found the area");
    assert!(
        off_axis > 10,
        "only {off_axis} found it away from its centre"
    );
}

/// One file carries the settings of both agent back-ends: each back-end reads its own
/// block and ignores the other's, so `--backend` switches between them.
#[test]
fn a_file_with_both_settings_blocks_runs_on_either_back_end() {
    use swarmlang::backend::kilobot::setup::Setup;
    use swarmlang::backend::points::setup::PointsSetup;
    use swarmlang::ir::catalogue;
    let text = "behaviour b {\n  states U = 5, C\n  transition go: U -> C rate 0.01\n}\n\
                experiment {\n  arena 1 m by 1 m\n  kilobot { ir_range = 7 cm }\n\
                points { comm_radius = 3 cm }\n  stop when t >= 20 s\n}\n";
    let path = common::root().join("scenarios/both_blocks.swarm");
    let loaded = swarmlang::loader::load_source(&path, text.to_string()).unwrap();
    let checked = swarmlang::check::check(&loaded);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    let on = |b: &'static catalogue::BackendInfo| {
        let over = experiment::Overrides {
            backend: Some(b),
            replicates: Some(2),
            ..Default::default()
        };
        let x = experiment::prepare(&checked.model, &over).unwrap_or_else(|e| panic!("{e:?}"));
        let results = experiment::run(&x, 1, false).unwrap();
        assert_eq!(results.runs[0].len(), 2);
        x
    };
    let kilobot = on(&catalogue::KILOBOT);
    let setup = kilobot.conditions[0].plan.world::<Setup>().unwrap();
    assert_eq!(setup.ir_range, 0.07);
    let points = on(&catalogue::POINTS);
    let setup = points.conditions[0].plan.world::<PointsSetup>().unwrap();
    assert_eq!(setup.comm_radius, 0.03);
    assert!(points.conditions[0].plan.world::<Setup>().is_none());
}

/// The decision update reads each state's rules by trigger (`Program::by_trigger`): every
/// group is exactly the state's rules (`rules_from`) with those triggers, in rule order,
/// so a group draws what the whole list with the group's filter draws. On the weighted
/// voter model with Forget, where every committed state has all three kinds.
#[test]
fn rules_grouped_by_trigger_are_the_state_rules_in_order() {
    use swarmlang::ir::program::RuleTrigger;
    let m = common::model(&fig5_9());
    let sets = [("rule_used", 1.0), ("change", 0.0), ("dv", 0.1)];
    let x = experiment::prepare(&m, &common::overrides(&m, &sets, Some(1))).unwrap();
    let p = x.conditions[0].plan.program().unwrap();
    assert_eq!(p.by_trigger.len(), p.rules_from.len());
    let mut kinds = [0; 3];
    for (state, groups) in p.by_trigger.iter().enumerate() {
        let of = |pick: fn(RuleTrigger) -> bool| -> Vec<u32> {
            let from = &p.rules_from[state];
            from.iter()
                .copied()
                .filter(|&k| pick(p.rules[k as usize].trigger))
                .collect()
        };
        let spontaneous = of(|t| matches!(t, RuleTrigger::Spontaneous | RuleTrigger::Arrival));
        let discovery = of(|t| matches!(t, RuleTrigger::Discovery(_)));
        let message = of(|t| matches!(t, RuleTrigger::Message(_)));
        assert_eq!(groups.spontaneous, spontaneous, "state {state}");
        assert_eq!(groups.discovery, discovery, "state {state}");
        assert_eq!(groups.message, message, "state {state}");
        let grouped = spontaneous.len() + discovery.len() + message.len();
        assert_eq!(grouped, p.rules_from[state].len(), "state {state}");
        for (k, g) in kinds.iter_mut().zip([&spontaneous, &discovery, &message]) {
            *k += usize::from(!g.is_empty());
        }
    }
    // Forget (spontaneous) from each C[i]; discovery and messages from every state.
    assert_eq!(kinds, [3, 4, 4]);
}
