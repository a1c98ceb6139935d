//! The experiment's motion as a second cluster: a user's motion machine (its states, their
//! durations, and dashed links from the decision states that set them), a random walk as
//! its two implicit states, straight motion as one.

use super::Cx;
use super::diagram::{Cluster, Edge, Node, Shape, node_id};
use super::machine::state_id;
use crate::ast::{Duration, MotionMachine, MotionSpec, MotorAction, TurnSide};

const ID: &str = "motion";

/// The motion cluster and its links from decision states, if the experiment sets a motion.
pub fn cluster(cx: &mut Cx) -> Option<(Cluster, Vec<Edge>)> {
    let motion = cx.model.experiment.world.motion.clone()?;
    let mut c = Cluster::new(ID, "motion".to_string());
    let links = match &motion {
        MotionSpec::Straight(_) => {
            c.node(state(cx, "forward", "forward for the whole run"));
            vec![]
        }
        MotionSpec::RandomWalk(w) => {
            let walk = c.node(state(cx, "walk", "forward"));
            let turn = c.node(state(cx, "turn", "turn either way"));
            let straight = format!("after {}", cx.src.slice(w.straight.span));
            let turning = format!(
                "after uniform({}, {})",
                cx.src.slice(w.turn_min.span),
                cx.src.slice(w.turn_max.span)
            );
            c.edges.push(edge(&walk, &turn, straight));
            c.edges.push(edge(&turn, &walk, turning));
            vec![]
        }
        MotionSpec::Machine(m) => machine(cx, m, &mut c),
    };
    Some((c, links))
}

fn state(_cx: &Cx, name: &str, action: &str) -> Node {
    Node {
        id: node_id(&[ID, name]),
        label: vec![name.to_string(), action.to_string()],
        shape: Shape::State,
        fills: vec![],
    }
}

fn edge(from: &str, to: &str, label: String) -> Edge {
    Edge {
        from: from.to_string(),
        to: to.to_string(),
        label: vec![label],
        dashed: false,
    }
}

/// A motion machine's states and timed edges; returns the links from decision states.
fn machine(cx: &mut Cx, m: &MotionMachine, c: &mut Cluster) -> Vec<Edge> {
    for s in &m.states {
        c.node(state(cx, &s.name.node, &action(s.action)));
    }
    for s in &m.states {
        if let Some((d, next)) = &s.then {
            let label = format!("after {}", duration(cx, d));
            let (from, to) = (node_id(&[ID, &s.name.node]), node_id(&[ID, &next.node]));
            c.edges.push(edge(&from, &to, label));
        }
    }
    m.whens.iter().flat_map(|w| links(cx, w)).collect()
}

fn action(a: MotorAction) -> String {
    match a {
        MotorAction::Forward => "forward".to_string(),
        MotorAction::Turn(None) => "turn either way".to_string(),
        MotorAction::Turn(Some(TurnSide::Left)) => "turn left".to_string(),
        MotorAction::Turn(Some(TurnSide::Right)) => "turn right".to_string(),
        MotorAction::Stop => "stop".to_string(),
    }
}

fn duration(cx: &Cx, d: &Duration) -> String {
    match d {
        Duration::Fixed(e) => cx.src.slice(e.span).to_string(),
        Duration::Uniform(a, b) => format!(
            "uniform({}, {})",
            cx.src.slice(a.span),
            cx.src.slice(b.span)
        ),
    }
}

/// `when[i in 1..n]: C[i] -> rest`: dashed links from the decision state(s) that put the
/// motion into a state (one per element when expanded).
fn links(cx: &mut Cx, w: &crate::ast::MotionWhen) -> Vec<Edge> {
    let Some(behaviour) = cx
        .model
        .behaviours
        .iter()
        .find(|b| b.states.iter().any(|s| s.name.node == w.state.name.node))
    else {
        return vec![];
    };
    let cluster = node_id(&[&behaviour.name.node]);
    let to = node_id(&[ID, &w.to.node]);
    let name = &w.state.name.node;
    let link = |from: String| Edge {
        from,
        to: to.clone(),
        label: vec!["on entering".to_string()],
        dashed: true,
    };
    if !cx.expand {
        return vec![link(state_id(&cluster, name, None))];
    }
    let tuples = cx.ex.tuples(&w.binders);
    tuples
        .iter()
        .filter_map(|t| cx.ex.indices(&w.binders, t, &w.state.indices))
        .map(|element| link(state_id(&cluster, name, Some(&element))))
        .collect()
}
