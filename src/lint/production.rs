//! SW105 species-never-produced and SW106 species-never-consumed.
//!
//! **What it does.** Reports a species family none of whose members is ever increased (by a
//! reaction or a timed change), or ever decreased by a reaction, in the default condition.
//!
//! **Why is this bad.** A species that starts at 0 and nothing produces stays 0 (what
//! consumes it never fires); one that is produced, never consumed and read by nothing
//! (no rate, stop, outcome or `observe`) piles up unseen: a reaction written the wrong way
//! round or a product forgotten. A source that starts above 0 (S of an epidemic) and a
//! sink that is recorded or read (R) are what textbook models do, and are not reported.
//!
//! **Example.** `reaction recruit[i in 1..n]: C[i] + U -> C[i] + U rate ...` changes nothing.
//!
//! A behaviour's start state (robots start in it and only leave it, like the uncommitted
//! state of direct comparison) is not reported by SW105: that is what a start state is.
//! A behaviour state that no transition enters and no robot starts in is reported as
//! unreachable.

use super::Context;
use crate::diagnostic::Diagnostic;

pub fn never_produced(linted: &Context) -> Vec<Diagnostic> {
    family_check(
        linted,
        |d| d > 0,
        true,
        "SW105",
        "is never produced",
        "no reaction or timed change increases it",
    )
}

pub fn never_consumed(linted: &Context) -> Vec<Diagnostic> {
    family_check(
        linted,
        |d| d < 0,
        false,
        "SW106",
        "is never consumed",
        "no reaction decreases it",
    )
}

fn family_check(
    linted: &Context,
    changes: fn(i64) -> bool,
    timed_counts: bool,
    code: &'static str,
    what: &str,
    label: &str,
) -> Vec<Diagnostic> {
    let Some(x) = linted.experiment else {
        return vec![];
    };
    let Some(c) = x.conditions.first() else {
        return vec![];
    };
    let net = &c.plan.net;
    let mut touched = vec![false; net.species.len()];
    for r in &net.reactions {
        for (s, d) in &r.delta {
            touched[*s as usize] |= changes(*d);
        }
    }
    if let Some(p) = c.plan.program() {
        for s in robot_moves(p, timed_counts) {
            touched[s as usize] = true;
        }
    }
    if timed_counts {
        for ch in &net.changes {
            for (s, _) in &ch.sets {
                touched[*s as usize] = true;
            }
        }
    }
    let read = read_species(c, model_observes(linted));
    let model = &linted.checked.model;
    model
        .species
        .iter()
        .filter(|s| linted.checked.used.contains(&s.name.node))
        .filter(|s| {
            let prefix = format!("{}[", s.name.node);
            let members: Vec<usize> = (0..net.species.len())
                .filter(|&k| net.species[k] == s.name.node || net.species[k].starts_with(&prefix))
                .collect();
            let state = is_behaviour_state(model, &s.name.node);
            let start_state = timed_counts && state && members.iter().any(|&k| net.initial[k] > 0);
            // A species that starts above 0 and is only consumed is a source (S of an
            // epidemic), and one that is read (an output, a catalyst, a rate) is a sink
            // on purpose (R): only one that can never change from 0, or that piles up
            // unread, is reported.
            let intended = !state
                && if timed_counts {
                    members.iter().any(|&k| net.initial[k] > 0)
                } else {
                    members.iter().any(|&k| read[k])
                };
            !start_state && !intended && !members.is_empty() && members.iter().all(|&k| !touched[k])
        })
        .map(|s| {
            if timed_counts && is_behaviour_state(model, &s.name.node) {
                // A state no transition enters and no robot starts in.
                return Diagnostic::warning(
                    code,
                    format!("state `{}` is unreachable", s.name.node),
                )
                .at(
                    s.name.span,
                    "no transition enters it and no robot starts in it",
                );
            }
            Diagnostic::warning(code, format!("species `{}` {what}", s.name.node))
                .at(s.name.span, label.to_string())
        })
        .collect()
}

/// Whether the experiment names what it records (`observe`); without, every species is
/// recorded, so every species is read as an output.
fn model_observes(linted: &Context) -> bool {
    !linted.checked.model.experiment.observables.is_empty()
}

/// Which species the condition reads: as a reactant (a catalyst too), in a rate or
/// propensity, the stop condition, an outcome or an observable (every species when the
/// experiment records all of them).
fn read_species(c: &crate::experiment::Condition, observes: bool) -> Vec<bool> {
    let plan = &c.plan;
    let mut read = vec![!observes; plan.net.species.len()];
    let mut mark = |ids: Vec<u32>| {
        for s in ids {
            if let Some(r) = read.get_mut(s as usize) {
                *r = true;
            }
        }
    };
    for r in &plan.net.reactions {
        mark(r.reactants.iter().map(|(s, _)| *s).collect());
        mark(r.law.expr().species());
    }
    mark(plan.stop.species());
    for (_, e) in plan
        .outcomes
        .iter()
        .filter_map(|(n, e)| e.as_ref().map(|e| (n, e)))
    {
        mark(e.species());
    }
    for (_, e) in &plan.observables {
        mark(e.species());
    }
    read
}

fn is_behaviour_state(model: &crate::check::Model, name: &str) -> bool {
    model
        .behaviours
        .iter()
        .any(|b| b.states.iter().any(|st| st.name.node == name))
}

/// The states robots enter (`entered`) or leave by what is not a reaction: robot-only rules
/// (`when`, `any`, `return`, ...) and `go` actions. A `return` may enter any state an
/// interrupt leaves, which is every state.
fn robot_moves(p: &crate::ir::program::Program, entered: bool) -> Vec<u32> {
    use crate::ir::program::{Action, RETURN};
    let mut out = Vec::new();
    let interrupts = p.rules.iter().any(|r| r.interrupt);
    for r in &p.rules {
        match (entered, r.to) {
            (true, RETURN) if interrupts => out.extend(0..p.states.len() as u32),
            (true, RETURN) => {}
            (true, to) => out.push(to),
            (false, _) => out.push(r.from),
        }
    }
    for (state, list) in p.entry.iter().chain(&p.during).enumerate() {
        for a in list {
            if let Action::Go(to) = a {
                let state = (state % p.states.len()) as u32;
                out.push(if entered { *to } else { state });
            }
        }
    }
    out
}
