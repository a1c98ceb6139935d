//! SW103 negative-rate.
//!
//! **What it does.** Evaluates every rate constant and every state-free propensity at each
//! condition of the declared sweep, at 256 times across the run and just before and after
//! each breakpoint, and reports the first negative value found, with the condition and time.
//!
//! **Why is this bad.** A negative propensity has no meaning; the engine stops the run with
//! an error when it meets one, possibly after hours of a sweep.
//!
//! **Example.** `rate k * (1 - kappa * 2)` with `sweep kappa in [0.4, 0.6]`: negative at 0.6.

use super::Context;
use crate::diagnostic::Diagnostic;
use crate::experiment::summary::num;
use crate::ir::Ex;
use std::collections::BTreeSet;

const SAMPLES: usize = 256;

pub fn check(linted: &Context) -> Vec<Diagnostic> {
    let Some(x) = linted.experiment else {
        return vec![];
    };
    let mut reported = BTreeSet::new();
    let mut out = Vec::new();
    for c in &x.conditions {
        let times = sample_times(c.plan.horizon, &c.plan);
        for r in &c.plan.net.reactions {
            let e = r.law.expr();
            if !e.species().is_empty() || reported.contains(&r.span) {
                continue;
            }
            if let Some((t, v)) = first_negative(e, &times) {
                reported.insert(r.span);
                let when = if c.swept.is_empty() {
                    String::new()
                } else {
                    format!(
                        " when {}",
                        c.swept
                            .iter()
                            .map(|(n, v)| format!("{n} = {}", num(*v)))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                };
                out.push(
                    Diagnostic::error("SW103", format!("the rate of reaction `{}` is {} at t = {} s{when}", r.name, num(v), num(t)))
                        .at(r.span, "can be negative")
                        .help("rates and propensities must be >= 0 for every value in the sweep; clamp it with max(.., 0) if that is intended"),
                );
            }
        }
    }
    out
}

fn sample_times(horizon: f64, plan: &crate::ir::Plan) -> Vec<f64> {
    let mut ts: Vec<f64> = (0..=SAMPLES)
        .map(|k| horizon * k as f64 / SAMPLES as f64)
        .collect();
    let mut bps = Vec::new();
    for r in &plan.net.reactions {
        r.law.expr().breakpoints(&mut bps);
    }
    for b in bps.into_iter().filter(|b| (0.0..=horizon).contains(b)) {
        let eps = 1e-9 * horizon.max(1.0);
        ts.extend([b - eps, b, b + eps]);
    }
    ts.retain(|t| *t >= 0.0);
    ts
}

fn first_negative(e: &Ex, times: &[f64]) -> Option<(f64, f64)> {
    times
        .iter()
        .map(|&t| (t, e.eval(&[], t)))
        .find(|(_, v)| *v < 0.0)
}
