//! SW105 species-never-produced and SW106 species-never-consumed.
//!
//! **What it does.** Reports a species family none of whose members is ever increased (by a
//! reaction or a timed change), or ever decreased by a reaction, in the default condition.
//!
//! **Why is this bad.** Often intended (a pure-death process), but as often a reaction
//! written the wrong way round or a product forgotten. The warning names the species so the
//! intent can be checked.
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
            let start_state = timed_counts
                && is_behaviour_state(model, &s.name.node)
                && members.iter().any(|&k| net.initial[k] > 0);
            !start_state && !members.is_empty() && members.iter().all(|&k| !touched[k])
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
