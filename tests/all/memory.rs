//! Robot memory (`memory laps = 0`, `after go set laps = laps + 1`): numbers each agent
//! keeps, changed after its transitions and read by its rates, on the points and kilobot
//! back-ends; tracked in positions; an error on the ssa back-end, which has no robots.

use crate::common;

use swarmlang::experiment;

/// Agents alternate between A and B[i] at every update (probability 1 each way) until a
/// counter stops them: `back` has rate 0 once `laps` reaches 3. So every agent ends in B
/// after exactly three trips, in the B[i] its memory `last = i` names (the transition's
/// index), and `since` holds the step of its third trip. Without the memory they would
/// never settle.
const LAPS: &str = "param S = 20\n\
behaviour laps {\n  states A = S, B[i in 1..2]\n\
  transition go[i in 1..2]: A -> B[i] rate 0.5\n\
  transition back[i in 1..2]: B[i] -> A rate if laps < 3 then 1 else 0\n\
  robot {\n    update every 10 ticks\n    memory laps = 0\n    memory last = 0\n\
    memory since = -1 steps\n    after go set laps = laps + 1, last = i, since = t\n  }\n}\n";

fn laps_scenario(backend: &str, world: &str) -> String {
    format!(
        "{LAPS}experiment {{\n  backend {backend}\n  {world}\n\
         stop when t >= 30 s\n  track every 30 s\n  replicates 2\n  seed 4\n}}\n"
    )
}

/// The final tracked memory of every agent of every run: (state, laps, last, since).
fn final_memory(x: &experiment::Experiment) -> Vec<(String, f64, f64, f64)> {
    let r = experiment::run(x, 2, false).unwrap();
    let states = &x.conditions[0].plan.net.species;
    let mut out = Vec::new();
    for run in &r.runs[0] {
        assert_eq!(run.final_state[0], 0, "an agent is still in A");
        let (_, last) = run.tracks.last().expect("tracked");
        for a in last {
            let m = a.memory;
            out.push((states[a.state as usize].clone(), m[0], m[1], m[2]));
        }
    }
    out
}

#[test]
fn a_memory_counter_stops_agents_after_three_trips_on_points() {
    let x = common::prepare_text(
        "memory_points.swarm",
        &laps_scenario("points", "arena 1 m by 1 m"),
    );
    let agents = final_memory(&x);
    assert_eq!(agents.len(), 40);
    for (state, laps, last, since) in agents {
        assert_eq!(laps, 3.0);
        assert_eq!(state, format!("B[{last}]"), "memory `last` names the state");
        // One update per step from step 0: trips at steps 0, 2 and 4.
        assert_eq!(since, 4.0);
    }
}

#[test]
fn a_memory_counter_stops_robots_after_three_trips_on_kilobots() {
    let x = common::prepare_text(
        "memory_kilobot.swarm",
        &laps_scenario("kilobot", "arena 1 m by 1 m\n  robots 20"),
    );
    let agents = final_memory(&x);
    assert_eq!(agents.len(), 40);
    let mut seen = [0; 2];
    for (state, laps, last, since) in agents {
        assert_eq!(laps, 3.0);
        assert_eq!(state, format!("B[{last}]"));
        seen[last as usize - 1] += 1;
        // An update is due 10 ticks after the last, checked at 3.1-tick control steps:
        // every 4 steps (0.4 s), the first within 0.4 s. The third trip is the fifth
        // update, by 2 s.
        assert!(
            (0.0..=2.0 + 1e-9).contains(&since),
            "third trip at {since} s"
        );
    }
    // Both options are taken (each trip picks B[1] or B[2] with probability 1/2).
    assert!(seen[0] > 5 && seen[1] > 5, "{seen:?}");
}

/// A timer kept in memory: a robot that commits stores `since = t` and returns to U only
/// once `t - since >= 20 s`. Every tracked committed robot has been committed for less
/// than 20 s plus an update period (0.4 s) and a step; robots do come back and commit again (`since` moves).
#[test]
fn a_timer_in_memory_keeps_robots_committed_for_its_duration() {
    let text = "behaviour timer {\n  states U = 12, C\n\
                transition commit: U -> C rate 0.1\n\
                transition tire: C -> U rate if t - since >= 20 s then 1 else 0\n\
                robot {\n    update every 10 ticks\n    memory since = 0 s\n\
                after commit set since = t\n  }\n}\n\
                experiment {\n  backend kilobot\n  arena 1 m by 1 m\n  track every 1 s\n\
                stop when t >= 120 s\n  replicates 1\n  seed 21\n}\n";
    let x = common::prepare_text("memory_timer.swarm", text);
    let r = experiment::run(&x, 1, false).unwrap();
    let tracks = &r.runs[0][0].tracks;
    let (committed, mut commitments) = (1, std::collections::BTreeSet::new());
    for (t, robots) in tracks {
        for (k, a) in robots.iter().enumerate() {
            if a.state == committed {
                let held = t - a.memory[0];
                assert!(
                    (0.0..20.0 + 0.4 + 0.1).contains(&held),
                    "robot {k} committed for {held} s at t = {t}"
                );
                commitments.insert((k, a.memory[0].to_bits()));
            }
        }
    }
    // 12 robots over 120 s with a 20 s hold: most commit several times.
    assert!(commitments.len() > 30, "{} commitments", commitments.len());
}

/// The ssa back-end has no robots, so a rate that reads a memory is an error there (the
/// same file runs on points).
#[test]
fn memory_in_a_rate_is_an_error_on_ssa() {
    let text = laps_scenario("points", "arena 1 m by 1 m");
    let path = common::root().join("scenarios").join("memory_ssa.swarm");
    let loaded = swarmlang::loader::load_source(&path, text).unwrap();
    let checked = swarmlang::check::check(&loaded);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    let ssa = experiment::Overrides {
        backend: Some(&swarmlang::ir::catalogue::SSA),
        ..Default::default()
    };
    let errors = experiment::prepare(&checked.model, &ssa).unwrap_err();
    assert!(
        errors
            .iter()
            .any(|d| d.code == "SW016" && d.message.contains("`laps` is a robot's memory")),
        "{errors:?}"
    );
}

/// `--out` writes each memory as a column of positions.csv.
#[test]
fn tracked_memory_is_written_to_positions_csv() {
    let x = common::prepare_text(
        "memory_csv.swarm",
        &laps_scenario("points", "arena 1 m by 1 m"),
    );
    let r = experiment::run(&x, 1, false).unwrap();
    let dir = std::env::temp_dir().join(format!("swarm-memory-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let prov = experiment::output::Provenance {
        scenario: "memory_csv.swarm".into(),
        scenario_hash: "h".into(),
        sources: vec![],
        command: vec![],
        threads: 1,
    };
    let summaries = experiment::summary::summarise_all(&x, &r);
    experiment::output::write_all(&dir, false, &x, &r, &summaries, &prov).unwrap();
    let csv = std::fs::read_to_string(dir.join("positions.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .ends_with(",state,led,laps,last,since")
    );
    let last: Vec<&str> = lines.last().unwrap().split(',').collect();
    assert_eq!(&last[last.len() - 3..][..1], ["3"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `after a, b set ...` is `after a set ...` and `after b set ...`: agents shuttle A -> B ->
/// A, each trip counted, until `laps` reaches 6; either way every agent ends in B with
/// laps = 7 (a list that dropped a transition's changes would stop at 6).
#[test]
fn one_after_for_several_transitions_is_one_for_each() {
    let scenario = |after: &str| {
        format!(
            "param S = 20\nbehaviour laps {{\n  states A = S, B\n  transition g1: A -> B rate 0.5\n\
             transition g2: B -> A rate if laps < 6 then 1 else 0\n  robot {{\n    update every 10 ticks\n\
             memory laps = 0\n{after}  }}\n}}\nexperiment {{\n  backend points\n  arena 1 m by 1 m\n\
             stop when t >= 30 s\n  track every 30 s\n  replicates 2\n  seed 4\n}}\n"
        )
    };
    let laps = |text: String| {
        let x = common::prepare_text("after_list.swarm", &text);
        let r = experiment::run(&x, 1, false).unwrap();
        r.runs[0]
            .iter()
            .flat_map(|run| {
                run.tracks
                    .last()
                    .unwrap()
                    .1
                    .iter()
                    .map(|a| (a.state, a.memory[0]))
            })
            .collect::<Vec<_>>()
    };
    let separate = laps(scenario(
        "    after g1 set laps = laps + 1\n    after g2 set laps = laps + 1\n",
    ));
    let listed = laps(scenario("    after g1, g2 set laps = laps + 1\n"));
    assert_eq!(listed, separate);
    assert_eq!(listed.len(), 40);
    assert!(listed.iter().all(|&(_, laps)| laps == 7.0), "{listed:?}");
}
