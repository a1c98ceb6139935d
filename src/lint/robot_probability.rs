//! SW109 robot-probability-out-of-range.
//!
//! **What it does.** On the kilobot back-end a robot takes a transition of rate r with
//! probability `scale * r` per decision update. For every condition of the sweep, this
//! rule evaluates that product at 64 times across the run and just before and after each
//! breakpoint, with the robot's estimates at 9 values across the estimate's range, and
//! reports the first value above 1 or below 0. Rates that read the robot's memory or
//! inputs are not checked (their values are not known before the run), nor transitions
//! given a `probability` (clipped to [0, 1] by definition). A `share ... probability p`
//! entry is checked the same way: p itself must lie in [0, 1].
//!
//! **Why is this bad.** The robot clamps the probability to [0, 1], so the transition fires
//! less often than the rate says: the robot model and the ssa model drift apart silently.
//!
//! **Example.** `probability scale 0.01` with a rate `h * v[i]`, `h = 100` and `v[i]` up to
//! 10: the probability reaches 10.

use super::Context;
use crate::backend::kilobot::setup::Program;
use crate::diagnostic::Diagnostic;
use crate::experiment::summary::num;
use crate::ir::program::MEMORY_SLOTS_FROM;

const TIMES: usize = 64;
const LEVELS: usize = 9;

pub fn check(linted: &Context) -> Vec<Diagnostic> {
    let mut out = rules(linted);
    out.extend(shares(linted));
    out
}

/// Where each condition's probabilities are evaluated: times across the run (and around
/// each breakpoint) and the robot's estimate levels.
struct Grid {
    times: Vec<f64>,
    levels: Vec<f64>,
}

impl Grid {
    fn of(horizon: f64, p: &Program) -> Grid {
        Grid {
            times: sample_times(horizon, p),
            levels: estimate_levels(p),
        }
    }

    /// The first (t, probability) outside [0, 1], over the times and the robot's own
    /// estimate (and, if `pairs`, the estimate it heard).
    fn first_outside(
        &self,
        pairs: bool,
        prob: impl Fn(f64, f64, f64) -> f64,
    ) -> Option<(f64, f64)> {
        self.times.iter().find_map(|&t| {
            self.levels.iter().find_map(|&own| {
                let heard: &[f64] = if pairs {
                    &self.levels
                } else {
                    std::slice::from_ref(&own)
                };
                heard.iter().find_map(|&other| {
                    let p = prob(own, other, t);
                    (!(0.0..=1.0 + 1e-12).contains(&p)).then_some((t, p))
                })
            })
        })
    }
}

/// Each condition that runs a robot program, with its program and grid.
fn each_program(
    x: &crate::experiment::Experiment,
    mut f: impl FnMut(&crate::experiment::Condition, &Program, &Grid),
) {
    for c in &x.conditions {
        if let Some(p) = c.plan.program() {
            f(c, p, &Grid::of(c.plan.horizon, p));
        }
    }
}

/// Whether `ex` reads the robot's memory (its range is not known before the run).
fn reads_memory(ex: &crate::ir::ex::Ex) -> bool {
    ex.context_slots().iter().any(|&k| k >= MEMORY_SLOTS_FROM)
}

/// `share C[i] probability p` on robots: p (over the robot's own estimate) must be a
/// probability, for every condition, time and estimate level. Not clipped by intent.
fn shares(linted: &Context) -> Vec<Diagnostic> {
    let Some(x) = linted.experiment else {
        return vec![];
    };
    let entries: Vec<&crate::ast::Share> = linted
        .checked
        .model
        .behaviours
        .iter()
        .filter_map(|b| b.robot.as_ref())
        .flat_map(|r| &r.share)
        .collect();
    let mut out: Vec<Diagnostic> = Vec::new();
    let mut reported = std::collections::BTreeSet::new();
    each_program(x, |c, p, grid| {
        for (state, ex) in p.share.iter().enumerate() {
            let Some(ex) = ex else { continue };
            let name = &p.states[state];
            let Some(entry) = entries.iter().find(|e| {
                let family = &e.state.name.node;
                name == family
                    || name
                        .strip_prefix(family.as_str())
                        .is_some_and(|r| r.starts_with('['))
            }) else {
                continue;
            };
            if reads_memory(ex) || reported.contains(&entry.span) {
                continue;
            }
            let found = grid.first_outside(false, |own, _, t| ex.eval_f(&[own, own], t));
            let Some((t, prob)) = found else { continue };
            reported.insert(entry.span);
            out.push(
                Diagnostic::warning(
                    "SW109",
                    format!(
                        "on robots, a robot in {name} shares its message with probability {} at t = {} s{}",
                        num(prob),
                        num(t),
                        when(c)
                    ),
                )
                .at(entry.probability.span, "probability outside [0, 1]")
                .help("robots clamp it to [0, 1]; scale the share probability into [0, 1]"),
            );
        }
    });
    out
}

/// ` when a = 1, b = 2` for a swept condition, empty otherwise.
fn when(c: &crate::experiment::Condition) -> String {
    if c.swept.is_empty() {
        return String::new();
    }
    let values: Vec<String> = c
        .swept
        .iter()
        .map(|(n, v)| format!("{n} = {}", num(*v)))
        .collect();
    format!(" when {}", values.join(", "))
}

fn rules(linted: &Context) -> Vec<Diagnostic> {
    let Some(x) = linted.experiment else {
        return vec![];
    };
    let mut out: Vec<Diagnostic> = Vec::new();
    let mut reported = std::collections::BTreeSet::new();
    each_program(x, |c, p, grid| {
        for r in &p.rules {
            // A rate that reads the robot's memory is not checked: its range is not known.
            // A `probability p` is clipped to [0, 1] by definition, not by accident.
            if reported.contains(&r.span) || reads_memory(&r.rate) || r.probability {
                continue;
            }
            let found = grid.first_outside(true, |own, other, t| {
                p.scale * r.rate.eval_f(&[own, other], t)
            });
            let Some((t, prob)) = found else {
                continue;
            };
            reported.insert(r.span);
            let when = when(c);
            out.push(
                Diagnostic::warning(
                    "SW109",
                    format!(
                        "on robots, transition {} fires with probability {} per update at t = {} s{when}",
                        r.name,
                        num(prob),
                        num(t)
                    ),
                )
                .at(r.span, "probability outside [0, 1]")
                .help("robots clamp it to [0, 1]; lower the `probability scale` or the rate"),
            );
        }
    });
    out
}

fn estimate_levels(p: &Program) -> Vec<f64> {
    match p.estimate {
        Some(e) => (0..LEVELS)
            .map(|k| e.low + (e.high - e.low) * k as f64 / (LEVELS - 1) as f64)
            .collect(),
        None => vec![0.0],
    }
}

fn sample_times(horizon: f64, p: &Program) -> Vec<f64> {
    let mut ts: Vec<f64> = (0..=TIMES)
        .map(|k| horizon * k as f64 / TIMES as f64)
        .collect();
    let mut bps = Vec::new();
    for r in &p.rules {
        r.rate.breakpoints(&mut bps);
    }
    let eps = 1e-9 * horizon.max(1.0);
    for b in bps.into_iter().filter(|b| (0.0..=horizon).contains(b)) {
        ts.extend([b - eps, b, b + eps]);
    }
    ts.retain(|t| *t >= 0.0);
    ts
}
