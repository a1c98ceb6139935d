//! SW104 reaction-never-fires.
//!
//! **What it does.** Reports a reaction whose every instance, in every condition of the
//! sweep, either has a rate that is zero at all sampled times, or consumes a species that
//! starts below the amount needed and that no reaction or timed change ever produces.
//!
//! **Why is this bad.** A reaction that cannot fire is dead code and usually a mistake: a
//! wrong index, a rate that multiplies by a zero parameter, a reactant nobody makes.
//!
//! **Example.** `reaction decay: Y -> 0 rate 1` with `species Y = 0` and nothing producing Y.

use super::Context;
use crate::diagnostic::Diagnostic;
use crate::ir::{LoweredReaction, Plan};
use crate::span::Span;
use std::collections::BTreeMap;

pub fn check(linted: &Context) -> Vec<Diagnostic> {
    let Some(x) = linted.experiment else {
        return vec![];
    };
    // For each source reaction: can any instance fire in any condition?
    let mut can_fire: BTreeMap<Span, (String, bool)> = BTreeMap::new();
    for c in &x.conditions {
        let produced = produced(&c.plan);
        for r in &c.plan.net.reactions {
            let fires = !always_zero(r, c.plan.horizon)
                && r.reactants.iter().all(|(s, m)| {
                    produced[*s as usize] || c.plan.net.initial[*s as usize] >= *m as i64
                });
            let entry = can_fire.entry(r.span).or_insert((r.name.clone(), false));
            entry.1 |= fires;
        }
    }
    can_fire
        .into_iter()
        .filter(|(_, (_, fires))| !fires)
        .map(|(span, (name, _))| {
            Diagnostic::warning(
                "SW104",
                format!("reaction `{}` can never fire", base_name(&name)),
            )
            .at(
                span,
                "its rate is always zero or a reactant is never present",
            )
        })
        .collect()
}

fn base_name(name: &str) -> &str {
    name.split('[').next().unwrap_or(name)
}

fn produced(plan: &Plan) -> Vec<bool> {
    let mut p = vec![false; plan.net.species.len()];
    for r in &plan.net.reactions {
        for (s, d) in &r.delta {
            if *d > 0 {
                p[*s as usize] = true;
            }
        }
    }
    for ch in &plan.net.changes {
        for (s, _) in &ch.sets {
            p[*s as usize] = true;
        }
    }
    p
}

fn always_zero(r: &LoweredReaction, horizon: f64) -> bool {
    let e = r.law.expr();
    if !e.species().is_empty() {
        return false;
    }
    (0..=64).all(|k| e.eval(&[], horizon * k as f64 / 64.0) == 0.0)
}
