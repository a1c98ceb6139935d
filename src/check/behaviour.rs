//! Behaviours (probabilistic finite state machines) as seen by the ssa back-end: each state
//! is a species counting the robots in it, each transition a reaction (the micro-macro
//! link of the thesis, eq 4.3):
//!
//! - a spontaneous transition `A -> B rate r` is the unimolecular `A -> B` at rate r;
//! - a discovery `A -> B on discovery(i) rate r` fires at the discovery rate: `A -> B`;
//! - a transition on a message `A -> B on message from X rate r` is the bimolecular
//!   `A + X -> B + X` with mass-action constant r (propensity r A X / S).
//!
//! Desugaring happens while collecting definitions, so names, units, indices and lints are
//! checked once, on the generated reactions, with spans pointing at the transitions.

use super::suggest;
use crate::ast::{Behaviour, Reaction, RobotBlock, SpeciesRef, Term, Transition, Trigger};
use crate::diagnostic::Diagnostic;

/// The reactions of a behaviour's transitions; references to names that are not states of
/// this behaviour are reported (a transition may only move robots between its own states).
pub fn reactions(b: &Behaviour, errors: &mut Vec<Diagnostic>) -> Vec<Reaction> {
    b.transitions
        .iter()
        .filter_map(|t| reaction(b, t, errors))
        .collect()
}

fn reaction(b: &Behaviour, t: &Transition, errors: &mut Vec<Diagnostic>) -> Option<Reaction> {
    if t.is_robot_only() {
        // No reaction-network meaning: checked on its own (`check::infer`), run only by
        // robots, rejected by `backend ssa`.
        robot_only_states(b, t, errors);
        return None;
    }
    let mut ok = is_state(b, &t.from, errors) & is_state(b, &t.to, errors);
    let term = |r: &SpeciesRef| Term {
        coefficient: None,
        species: r.clone(),
    };
    let (reactants, products) = match &t.trigger {
        None | Some(Trigger::Discovery(_)) | Some(Trigger::Arrival(_)) | Some(Trigger::Ark(_)) => {
            (vec![term(&t.from)], vec![term(&t.to)])
        }
        Some(Trigger::Message(sender)) => {
            ok &= is_state(b, sender, errors);
            (
                vec![term(&t.from), term(sender)],
                vec![term(&t.to), term(sender)],
            )
        }
    };
    ok.then(|| Reaction {
        name: t.name.clone(),
        binders: t.binders.clone(),
        reactants,
        products,
        law: t.law.clone(),
        span: t.span,
        transition: Some(Box::new(t.clone())),
    })
}

/// The states a robot-only transition names (not `any` or `return`) are the behaviour's;
/// `any -> return` goes nowhere, and a `when` goes with no trigger but `on ark message`.
fn robot_only_states(b: &Behaviour, t: &Transition, errors: &mut Vec<Diagnostic>) {
    if t.robot.from_any.is_none() {
        is_state(b, &t.from, errors);
    }
    if t.robot.to_return.is_none() {
        is_state(b, &t.to, errors);
    }
    if let Some(Trigger::Message(sender)) = &t.trigger {
        is_state(b, sender, errors);
    }
    if let (Some(any), Some(_)) = (t.robot.from_any, t.robot.to_return) {
        errors.push(
            Diagnostic::error("SW016", "`any -> return` goes nowhere")
                .at(any, "from every state")
                .help("an interrupt goes from `any` state into a named one; `return` leaves that state"),
        );
    }
    if let (Some(w), Some(trigger)) = (&t.robot.when, &t.trigger)
        && !matches!(trigger, Trigger::Ark(_))
    {
        errors.push(
            Diagnostic::error(
                "SW016",
                "a `when` condition goes with no trigger or with `on ark message`",
            )
            .at(w.span, "condition")
            .help("fold the condition into the rate instead: `rate if COND then r else 0`"),
        );
    }
    if t.is_step_rule() && t.robot.probability.is_none() && t.robot.no_law.is_none() {
        let span = match &t.law {
            crate::ast::RateLaw::MassAction(e) | crate::ast::RateLaw::Propensity(e) => e.span,
        };
        errors.push(
            Diagnostic::error("SW016", "a transition checked at every control step takes a probability, not a rate")
                .at(span, "a rate")
                .help("write `probability p` (or nothing, for certainty): `when` and `on ark message` transitions are not decision updates"),
        );
    }
}

fn is_state(b: &Behaviour, r: &SpeciesRef, errors: &mut Vec<Diagnostic>) -> bool {
    if b.states.iter().any(|s| s.name.node == r.name.node) {
        return true;
    }
    let mut d = Diagnostic::error(
        "SW015",
        format!(
            "`{}` is not a state of behaviour `{}`",
            r.name.node, b.name.node
        ),
    )
    .at(r.name.span, "unknown state")
    .at(b.name.span, "behaviour declared here");
    if let Some(s) = suggest(&r.name.node, b.states.iter().map(|s| s.name.node.as_str())) {
        d = d.help(format!("did you mean `{s}`?"));
    } else {
        let names: Vec<&str> = b.states.iter().map(|s| s.name.node.as_str()).collect();
        d = d.help(format!("its states are: {}", names.join(", ")));
    }
    errors.push(d);
    false
}

/// Names in a behaviour's `robot` block that must refer to its own transitions.
pub fn check_robot_block(b: &Behaviour, robot: &RobotBlock, errors: &mut Vec<Diagnostic>) {
    for a in &robot.after {
        let name = &a.transition.node;
        if b.transitions.iter().any(|t| &t.name.node == name) {
            continue;
        }
        let mut d = Diagnostic::error(
            "SW016",
            format!(
                "`{name}` is not a transition of behaviour `{}`",
                b.name.node
            ),
        )
        .at(a.transition.span, "unknown transition");
        if let Some(s) = suggest(name, b.transitions.iter().map(|t| t.name.node.as_str())) {
            d = d.help(format!("did you mean `{s}`?"));
        }
        errors.push(d);
    }
    if let Some(first) = robot.after.iter().enumerate().find_map(|(k, a)| {
        robot.after[..k]
            .iter()
            .find(|f| f.transition.node == a.transition.node)
            .map(|f| (f, a))
    }) {
        errors.push(
            Diagnostic::error(
                "SW002",
                format!("`after {}` is given twice", first.0.transition.node),
            )
            .at(first.1.transition.span, "second one")
            .at(first.0.transition.span, "first one here"),
        );
    }
}
