//! The micro-macro link: the CDCI robot behaviour (stdlib/decision/cdci_behaviour.swarm,
//! states and transitions) lowers to exactly the reaction network written by hand in
//! stdlib/decision/cdci.swarm (thesis eq 4.3), for every interaction schedule, and the two
//! run identically under the same seed.

use crate::common;

use swarmlang::experiment::{self, Experiment};
use swarmlang::ir::LoweredReaction;

fn scenario(module: &str, sets: &str) -> Experiment {
    let text = format!(
        "import stdlib/decision/{module} with {{ {sets} }}\n\
         experiment {{\n  replicates 40\n  seed 7\n  stop when max(C) >= 0.8 * S or t >= 10 s\n\
           outcome correct when max(C) >= 0.8 * S and argmax(C) == 1\n  outcome other otherwise\n}}\n"
    );
    let path = common::root().join("scenarios/micro_macro_test.swarm");
    let loaded =
        swarmlang::loader::load_source(&path, text).unwrap_or_else(|(_, e)| panic!("{e:?}"));
    let checked = swarmlang::check::check(&loaded);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    experiment::prepare(&checked.model, &Default::default()).unwrap()
}

fn sorted<T: Ord + Clone>(v: &[T]) -> Vec<T> {
    let mut v = v.to_vec();
    v.sort();
    v
}

fn same_reaction(a: &LoweredReaction, b: &LoweredReaction) {
    assert_eq!(a.name, b.name);
    assert_eq!(
        sorted(&a.reactants),
        sorted(&b.reactants),
        "{}: reactants",
        a.name
    );
    assert_eq!(
        sorted(&a.delta),
        sorted(&b.delta),
        "{}: change of state",
        a.name
    );
    assert_eq!(a.law, b.law, "{}: rate law", a.name);
}

const SETTINGS: &[&str] = &[
    "n = 3, r = 1",
    "n = 6, r = 100",
    "n = 6, schedule = 1",
    "n = 9, schedule = 2, kappa = 0.8",
];

#[test]
fn the_behaviour_lowers_to_the_hand_written_reactions() {
    for sets in SETTINGS {
        let hand = scenario("cdci", sets);
        let robots = scenario("cdci_behaviour", sets);
        let (h, r) = (&hand.conditions[0].plan.net, &robots.conditions[0].plan.net);
        assert_eq!(h.species, r.species, "{sets}");
        assert_eq!(h.initial, r.initial, "{sets}");
        assert_eq!(h.size, r.size);
        assert_eq!(h.reactions.len(), r.reactions.len(), "{sets}");
        for (a, b) in h.reactions.iter().zip(&r.reactions) {
            same_reaction(a, b);
        }
    }
}

#[test]
fn the_behaviour_and_the_network_run_identically() {
    for sets in SETTINGS {
        let hand = experiment::run(&scenario("cdci", sets), 0, false).unwrap();
        let robots = experiment::run(&scenario("cdci_behaviour", sets), 0, false).unwrap();
        assert_eq!(hand.runs, robots.runs, "{sets}");
    }
}
