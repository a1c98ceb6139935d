//! Lowering `expect` entries for one condition: keep those whose `when` holds, resolve the
//! target to an outcome class, the decision time or an observable (at a sampling time),
//! and the claim to bounds in base units.

use super::{Lowerer, display_name};
use crate::ast::{self, Claim, ExpectStat};
use crate::diagnostic::Diagnostic;
use crate::ir::Plan;
use crate::ir::expect::{Bound, DECISION_TIME, Expectation, Quantity};

/// The expectations that hold in this condition, lowered; errors go to the lowerer.
pub(super) fn expectations(lw: &mut Lowerer, plan: &Plan) -> Vec<Expectation> {
    let entries = lw.model.experiment.expectations.clone();
    let mut out = vec![];
    for (entry, e) in entries.iter().enumerate() {
        if applies(lw, e)
            && let Some(lowered) = expectation(lw, plan, e, entry)
        {
            out.push(lowered);
        }
    }
    out
}

fn applies(lw: &mut Lowerer, e: &ast::Expectation) -> bool {
    match &e.when {
        None => true,
        Some(w) => lw.constant(w, "the condition of an expectation") == Some(1.0),
    }
}

fn expectation(
    lw: &mut Lowerer,
    plan: &Plan,
    e: &ast::Expectation,
    entry: usize,
) -> Option<Expectation> {
    let (mut quantity, mut target) = quantity(lw, plan, e)?;
    if let Some(minus) = crate::check::subtracted_expectation(e) {
        let (other, shown) = self::quantity(lw, plan, &minus)?;
        quantity = Quantity::Difference(Box::new(quantity), Box::new(other));
        target = format!("{target} - {shown}");
    }
    let bound = bound(lw, e)?;
    if matches!(quantity, Quantity::Share(_)) && !share_bound_fits(bound) {
        lw.error(
            Diagnostic::error(
                "SW008",
                "a share lies in [0, 1]; this claim is about values outside it",
            )
            .at(e.span, "claimed share")
            .help("write the share as a fraction, e.g. `share(correct) >= 0.95`"),
        );
        return None;
    }
    let dim = match quantity {
        Quantity::DecisionTime => crate::units::Dim::TIME,
        _ => crate::units::Dim::NONE,
    };
    let text = format!("{}({target}) {}", stat_name(e.stat), bound_text(bound, dim));
    Some(Expectation {
        entry,
        text,
        quantity,
        bound,
        span: e.span,
    })
}

fn stat_name(s: ExpectStat) -> &'static str {
    match s {
        ExpectStat::Share => "share",
        ExpectStat::Mean => "mean",
    }
}

/// The claim in base units, with the unit's symbol (`< 1 s`, `within [4.9 s, 5.1 s]`).
fn bound_text(b: Bound, dim: crate::units::Dim) -> String {
    let num = |v: f64| crate::units::with_symbol(crate::diagnostic::format_number(v), dim);
    match b {
        Bound::Above { value, strict } => {
            format!("{} {}", if strict { ">" } else { ">=" }, num(value))
        }
        Bound::Below { value, strict } => {
            format!("{} {}", if strict { "<" } else { "<=" }, num(value))
        }
        Bound::Within { lo, hi } => format!("within [{}, {}]", num(lo), num(hi)),
    }
}

fn share_bound_fits(b: Bound) -> bool {
    let unit = |v: f64| (0.0..=1.0).contains(&v);
    match b {
        Bound::Above { value, .. } | Bound::Below { value, .. } => unit(value),
        Bound::Within { lo, hi } => lo <= 1.0 && hi >= 0.0,
    }
}

/// What the claim is about, and its name as shown.
fn quantity(lw: &mut Lowerer, plan: &Plan, e: &ast::Expectation) -> Option<(Quantity, String)> {
    let name = &e.target.name.node;
    if e.stat == ExpectStat::Share {
        let k = plan.outcomes.iter().position(|(n, _)| n == name)?;
        return Some((Quantity::Share(k), name.clone()));
    }
    if name == DECISION_TIME {
        return Some((Quantity::DecisionTime, name.clone()));
    }
    let mut tuple = vec![];
    for i in &e.target.indices {
        tuple.push(lw.constant(i, "an index")? as i64);
    }
    let column = display_name(name, &tuple);
    let Some(observable) = plan.observables.iter().position(|(n, _)| *n == column) else {
        lw.error(
            Diagnostic::error("SW007", format!("`{column}` is not recorded by the run"))
                .at(e.target.span, "no such observable")
                .help("an index of a species family must lie in its range"),
        );
        return None;
    };
    match &e.at {
        None => Some((Quantity::Final(observable), column)),
        Some(at) => {
            let time = lw.constant(at, "the time of an expectation")?;
            let sample = sample_index(lw, plan, time, at.span)?;
            let shown = format!("{column} at {} s", crate::diagnostic::format_number(time));
            Some((Quantity::Sampled { observable, sample }, shown))
        }
    }
}

/// The sampling-grid index of time `t`, which must be a grid time within the run.
fn sample_index(lw: &mut Lowerer, plan: &Plan, t: f64, span: crate::span::Span) -> Option<usize> {
    let every = plan.sample_every?;
    let k = (t / every).round();
    let on_grid = (t / every - k).abs() < 1e-9 && k >= 0.0;
    if on_grid && t <= plan.horizon {
        return Some(k as usize);
    }
    let why = if on_grid {
        format!(
            "after the run's time limit ({} s)",
            crate::diagnostic::format_number(plan.horizon)
        )
    } else {
        format!(
            "not a multiple of the sampling interval ({} s)",
            crate::diagnostic::format_number(every)
        )
    };
    lw.error(
        Diagnostic::error(
            "SW008",
            format!(
                "no sample is taken at {} s: {why}",
                crate::diagnostic::format_number(t)
            ),
        )
        .at(span, "not a sampling time"),
    );
    None
}

fn bound(lw: &mut Lowerer, e: &ast::Expectation) -> Option<Bound> {
    match &e.claim {
        Claim::Compare {
            above,
            strict,
            value,
        } => {
            let value = lw.constant(value, "the claimed value")?;
            Some(if *above {
                Bound::Above {
                    value,
                    strict: *strict,
                }
            } else {
                Bound::Below {
                    value,
                    strict: *strict,
                }
            })
        }
        Claim::Within { centre, tolerance } => {
            let c = lw.constant(centre, "the claimed value")?;
            let d = lw.constant(tolerance, "the claimed tolerance")?;
            if d < 0.0 {
                lw.error(
                    Diagnostic::error(
                        "SW008",
                        format!("the tolerance is {d}; it must not be negative"),
                    )
                    .at(tolerance.span, "negative tolerance"),
                );
                return None;
            }
            Some(Bound::Within {
                lo: c - d,
                hi: c + d,
            })
        }
    }
}
