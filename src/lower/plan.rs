//! Builds a condition's [`Plan`] core (reaction set, stop rule, outcomes, observables) from
//! the checked model.

use super::{Lowerer, display_name};
use crate::ast::{self, BinaryOp, RateLaw};
use crate::diagnostic::Diagnostic;
use crate::ir::Ex;
use crate::ir::plan::{Law, LoweredReaction, Plan, ReactionSet, TimedChange};
use crate::ir::time_grid::most_points;

/// The plan of one condition; `robots`: for an agent back-end, where transitions may
/// read robot memory (their reactions are then not run, only the robots' rules).
pub(super) fn build(lw: &mut Lowerer, robots: bool) -> Plan {
    let initial = initial_counts(lw);
    let size = size(lw);
    lw.memory = robots;
    let reactions = lw
        .model
        .reactions
        .iter()
        .flat_map(|r| reactions(lw, r))
        .collect();
    lw.memory = false;
    let mut changes: Vec<TimedChange> = lw
        .model
        .events
        .iter()
        .filter_map(|e| change(lw, e))
        .collect();
    changes.sort_by(|a, b| a.time.total_cmp(&b.time));
    let net = ReactionSet {
        species: lw.species_names.clone(),
        initial,
        size,
        reactions,
        changes,
    };
    let x = &lw.model.experiment;
    let stop = stop_rule(lw, x);
    let horizon = horizon(lw, x, stop.as_ref());
    let outcomes = x
        .outcomes
        .iter()
        .map(|o| (o.name.node.clone(), o.when.as_ref().and_then(|w| lw.ex(w))))
        .collect();
    let mut observables: Vec<(String, Ex)> = x
        .observables
        .iter()
        .filter_map(|o| Some((o.name.node.clone(), lw.ex(&o.value)?)))
        .collect();
    if x.observables.is_empty() {
        // Without `observe`, every species is recorded.
        observables = lw
            .species_names
            .iter()
            .enumerate()
            .map(|(k, n)| (n.clone(), Ex::Species(k as u32)))
            .collect();
    }
    let sample_every = x.sample_every.as_ref().and_then(|e| {
        let every = positive(lw, e, "the sampling interval")?;
        let points = most_points(Some(every), horizon);
        if points > MAX_SAMPLES_PER_RUN as f64 {
            lw.error(
                Diagnostic::error(
                    "SW008",
                    format!(
                        "sampling every {every} s up to t = {horizon} s records {} samples per run; the limit is {MAX_SAMPLES_PER_RUN}",
                        crate::diagnostic::format_count(points)
                    ),
                )
                .at(e.span, "too many samples")
                .help("sample less often (a larger `sample every`) or stop earlier: every sample of every run is kept in memory"),
            );
            return None;
        }
        Some(every)
    });
    let times_from = x
        .times_from
        .as_ref()
        .and_then(|e| lw.constant(e, "the origin of reported times"))
        .unwrap_or(0.0);
    Plan {
        net,
        stop: stop.unwrap_or(Ex::Const(1.0)),
        horizon,
        outcomes,
        averages: vec![],
        observables,
        sample_every,
        times_from,
        backend: None,
        expectations: vec![],
        params_read: vec![],
    }
}

/// The samples one run may record (`sample every` up to the time limit). Every sample of
/// every run is held until the summary, at 50 bytes or more each; a million is past any
/// plot (an hour at 4 ms) and a few dozen MB a run. Shipped scenarios take at most 182.
pub const MAX_SAMPLES_PER_RUN: u64 = 1_000_000;

fn positive(lw: &mut Lowerer, e: &ast::Expr, what: &str) -> Option<f64> {
    let v = lw.constant(e, what)?;
    if v <= 0.0 {
        lw.error(
            Diagnostic::error("SW008", format!("{what} must be positive, but it is {v}"))
                .at(e.span, "not positive"),
        );
        return None;
    }
    Some(v)
}

fn initial_counts(lw: &mut Lowerer) -> Vec<i64> {
    let mut counts = vec![0; lw.species_names.len()];
    for (k, s) in lw.model.species.iter().enumerate() {
        let tuples: Vec<(Vec<i64>, u32)> = lw.layouts[k]
            .flat
            .iter()
            .map(|(t, id)| (t.clone(), *id))
            .collect();
        for (tuple, id) in tuples {
            let v = lw.with_indices(&s.binders, &tuple, |lw| {
                lw.constant(&s.initial, "an initial count")
            });
            match v {
                Some(v) if v >= 0.0 && v.fract() == 0.0 && v < 1e15 => {
                    counts[id as usize] = v as i64
                }
                Some(v) => lw.error(
                    Diagnostic::error(
                        "SW008",
                        format!(
                            "the initial count of {} is {v}; counts are whole numbers from 0 to below 1e15",
                            display_name(&s.name.node, &tuple)
                        ),
                    )
                    .at(s.initial.span, "not a count"),
                ),
                None => {}
            }
        }
    }
    counts
}

fn size(lw: &mut Lowerer) -> f64 {
    match &lw.model.size {
        Some(e) => positive(lw, e, "the system size").unwrap_or(1.0),
        None => 1.0,
    }
}

fn reactions(lw: &mut Lowerer, r: &ast::Reaction) -> Vec<LoweredReaction> {
    let Some(tuples) = lw.enumerate(&r.binders) else {
        return vec![];
    };
    let mut out = Vec::new();
    for tuple in tuples {
        if let Some(lowered) = lw.with_indices(&r.binders, &tuple, |lw| one_reaction(lw, r, &tuple))
        {
            out.push(lowered);
        }
    }
    out
}

fn one_reaction(lw: &mut Lowerer, r: &ast::Reaction, tuple: &[i64]) -> Option<LoweredReaction> {
    let reactants = side(lw, &r.reactants)?;
    let products = side(lw, &r.products)?;
    let mut delta: Vec<(u32, i64)> = Vec::new();
    for (s, m) in &products {
        add(&mut delta, *s, *m as i64);
    }
    for (s, m) in &reactants {
        add(&mut delta, *s, -(*m as i64));
    }
    delta.retain(|(_, d)| *d != 0);
    let law = match &r.law {
        RateLaw::MassAction(e) => Law::MassAction(lw.ex(e)?),
        RateLaw::Propensity(e) => Law::Propensity(lw.ex(e)?),
    };
    if let Some(v) = law.expr().constant()
        && !(v >= 0.0 && v.is_finite())
    {
        let e = match &r.law {
            RateLaw::MassAction(e) | RateLaw::Propensity(e) => e,
        };
        lw.error(
            Diagnostic::error(
                "SW020",
                format!(
                    "the rate of reaction {} is {v}",
                    display_name(&r.name.node, tuple)
                ),
            )
            .at(e.span, "rates must be finite and >= 0"),
        );
        return None;
    }
    Some(LoweredReaction {
        name: display_name(&r.name.node, tuple),
        reactants,
        delta,
        law,
        span: r.span,
    })
}

fn add(list: &mut Vec<(u32, i64)>, s: u32, m: i64) {
    match list.iter_mut().find(|(q, _)| *q == s) {
        Some((_, c)) => *c += m,
        None => list.push((s, m)),
    }
}

fn side(lw: &mut Lowerer, terms: &[ast::Term]) -> Option<Vec<(u32, u32)>> {
    let mut out: Vec<(u32, i64)> = Vec::new();
    let mut ok = true;
    for term in terms {
        let m = match &term.coefficient {
            None => Some(1),
            Some(c) => coefficient(lw, c),
        };
        let s = species_ref(lw, &term.species);
        match (s, m) {
            (Some(s), Some(m)) => add(&mut out, s, m),
            _ => ok = false,
        }
    }
    ok.then(|| out.into_iter().map(|(s, m)| (s, m as u32)).collect())
}

fn coefficient(lw: &mut Lowerer, c: &ast::Expr) -> Option<i64> {
    let v = lw.index(c)?;
    if !(1..=1000).contains(&v) {
        lw.error(
            Diagnostic::error(
                "SW008",
                format!("a stoichiometric coefficient must be between 1 and 1000, not {v}"),
            )
            .at(c.span, "out of range"),
        );
        return None;
    }
    Some(v)
}

pub(super) fn species_ref(lw: &mut Lowerer, r: &ast::SpeciesRef) -> Option<u32> {
    let Some(crate::check::Symbol::Species(i)) = lw.model.symbols.get(&r.name.node).copied() else {
        return None;
    };
    let tuple: Vec<Option<i64>> = r.indices.iter().map(|e| lw.index(e)).collect();
    let tuple: Vec<i64> = tuple.into_iter().collect::<Option<_>>()?;
    lw.species_at(i, &tuple, r.span)
}

fn change(lw: &mut Lowerer, ev: &ast::TimedEvent) -> Option<TimedChange> {
    let time = lw.constant(&ev.time, "the time of a timed change")?;
    if time < 0.0 {
        lw.error(
            Diagnostic::error(
                "SW008",
                format!("a timed change at t = {time} s is before the start"),
            )
            .at(ev.time.span, "negative time"),
        );
        return None;
    }
    let sets = ev
        .assignments
        .iter()
        .filter_map(|(target, value)| Some((species_ref(lw, target)?, lw.ex(value)?)))
        .collect();
    Some(TimedChange { time, sets })
}

fn stop_rule(lw: &mut Lowerer, x: &ast::Experiment) -> Option<Ex> {
    match &x.stop {
        Some(e) => lw.ex(e),
        None => {
            let mut d = Diagnostic::error("SW009", "the experiment has no stop condition");
            if let Some(span) = x.span {
                d = d.at(span, "add `stop when ... or t >= T` here");
            }
            lw.error(d.help("every run needs a time limit, e.g. `stop when t >= 50 s`"));
            None
        }
    }
}

/// The earliest `t >= T` (or `t > T`) among the top-level `or` terms of the stop condition.
fn horizon(lw: &mut Lowerer, x: &ast::Experiment, stop: Option<&Ex>) -> f64 {
    let Some(stop) = stop else { return 0.0 };
    let mut limits = Vec::new();
    time_limits(stop, &mut limits);
    match limits.into_iter().reduce(f64::min) {
        Some(h) if h >= 0.0 && h.is_finite() => h,
        Some(h) if h > 0.0 => {
            let span = x.stop.as_ref().map_or_else(Default::default, |e| e.span);
            lw.error(
                Diagnostic::error(
                    "SW008",
                    format!("the time limit of the stop condition is {h}"),
                )
                .at(span, "runs would never end")
                .help("give a finite limit, e.g. `... or t >= 10 s`"),
            );
            0.0
        }
        _ => {
            let span = x.stop.as_ref().map(|e| e.span).expect("a stop rule exists");
            lw.error(
                Diagnostic::error("SW009", "the stop condition sets no time limit")
                    .at(span, "runs might never end")
                    .help("add a limit to the condition, e.g. `... or t >= 10 s`"),
            );
            0.0
        }
    }
}

fn time_limits(e: &Ex, out: &mut Vec<f64>) {
    match e {
        Ex::Bin(BinaryOp::Or, a, b) => {
            time_limits(a, out);
            time_limits(b, out);
        }
        Ex::Bin(BinaryOp::Ge | BinaryOp::Gt, a, b) if **a == Ex::Time => out.extend(b.constant()),
        Ex::Bin(BinaryOp::Le | BinaryOp::Lt, a, b) if **b == Ex::Time => out.extend(a.constant()),
        _ => {}
    }
}
