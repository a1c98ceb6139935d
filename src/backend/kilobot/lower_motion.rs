//! Lowering of how a Kilobot explores: a `motion { ... }` machine becomes a
//! [`MotionProgram`] (durations in Kilobot ticks, state names resolved).
//!
//! Errors name the entry and point at it: a motion state defined twice, a `then` or `when`
//! naming no motion state (with a did-you-mean), a negative or inverted duration.

use super::setup::{MotionProgram, MotionStep};
use crate::ast::{self, Duration};
use crate::diagnostic::Diagnostic;
use crate::lower::Lowerer;
use crate::lower::agents::{at_least, per_state};
use crate::units::TICK_RATE;

pub(super) fn machine(lw: &mut Lowerer, m: &ast::MotionMachine) -> Option<MotionProgram> {
    if m.states.is_empty() {
        lw.error(
            Diagnostic::error("SW017", "the motion machine has no states")
                .at(m.span, "empty motion machine")
                .help("add a state such as `walk: forward for 10 s then spin`"),
        );
        return None;
    }
    let names: Vec<String> = m.states.iter().map(|s| s.name.node.clone()).collect();
    let mut ok = true;
    for (k, s) in m.states.iter().enumerate() {
        if let Some(first) = m.states[..k].iter().find(|o| o.name.node == s.name.node) {
            lw.error(Diagnostic::defined_twice(
                "SW017",
                format!("motion state `{}` is defined twice", s.name.node),
                s.name.span,
                first.name.span,
            ));
            ok = false;
        }
    }
    let mut states = Vec::new();
    for s in &m.states {
        let then = match &s.then {
            None => Some(None),
            Some((d, next)) => duration(lw, d, &s.name.node)
                .zip(state_named(lw, &names, next))
                .map(|((lo, hi), k)| Some((lo, hi, k))),
        };
        match then {
            Some(then) => states.push(MotionStep {
                action: s.action,
                then,
            }),
            None => ok = false,
        }
    }
    let mut when = Vec::new();
    for w in &m.whens {
        let Some(to) = state_named(lw, &names, &w.to) else {
            ok = false;
            continue;
        };
        match per_state(lw, &w.binders, &w.state, |_, _| Some(to)) {
            Some(pairs) => when.extend(pairs),
            None => ok = false,
        }
    }
    ok.then_some(MotionProgram {
        // `kilobot { rand_soft = 1 }` changes this (see `robots::rand_soft_durations`).
        draw: crate::backend::kilobot::setup::DurationDraw::Uniform,
        states,
        names,
        when,
    })
}

/// A state's duration in ticks, as (lo, hi) of a uniform draw (lo = hi when fixed).
fn duration(lw: &mut Lowerer, d: &Duration, state: &str) -> Option<(f64, f64)> {
    let what = format!("the duration of motion state `{state}`");
    match d {
        Duration::Fixed(e) => {
            let v = at_least(lw, e, &what, 0.0)?;
            Some((v * TICK_RATE, v * TICK_RATE))
        }
        Duration::Uniform(lo, hi) => {
            let (l, h) = (at_least(lw, lo, &what, 0.0)?, at_least(lw, hi, &what, 0.0)?);
            if h < l {
                lw.error(
                    Diagnostic::error(
                        "SW008",
                        format!("{what}: the longest ({h} s) is shorter than the shortest ({l} s)"),
                    )
                    .at(hi.span, "below the shortest")
                    .help("write `uniform(shortest, longest)`"),
                );
                return None;
            }
            Some((l * TICK_RATE, h * TICK_RATE))
        }
    }
}

fn state_named(lw: &mut Lowerer, names: &[String], name: &ast::Ident) -> Option<usize> {
    if let Some(k) = names.iter().position(|n| *n == name.node) {
        return Some(k);
    }
    let mut d = Diagnostic::error(
        "SW017",
        format!("the motion machine has no state `{}`", name.node),
    )
    .at(name.span, "not a motion state");
    d = match crate::diagnostic::suggest(&name.node, names.iter().map(String::as_str)) {
        Some(s) => d.help(format!("did you mean `{s}`?")),
        None => {
            let mut distinct: Vec<&str> = vec![];
            for n in names {
                if !distinct.contains(&n.as_str()) {
                    distinct.push(n);
                }
            }
            d.help(format!("motion states: {}", distinct.join(", ")))
        }
    };
    lw.error(d);
    None
}
