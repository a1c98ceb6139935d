//! Per-condition summaries: for each outcome its count, fraction with a 95 % Wilson interval
//! and the statistics of the stop (decision) time, plus the human-readable table.

use super::stats::{self, Moments};
use super::{Condition, Experiment, Results};
use crate::ir::RunResult;
use std::fmt::Write;

#[derive(Clone, Debug, PartialEq)]
pub struct OutcomeRow {
    pub outcome: String,
    pub count: usize,
    pub fraction: f64,
    pub ci: (f64, f64),
    pub time: Option<Moments>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ConditionSummary {
    pub index: usize,
    pub swept: Vec<(String, f64)>,
    pub replicates: usize,
    pub rows: Vec<OutcomeRow>,
    pub mean_events: f64,
    /// Mean over all runs of each observable at each sampling time, when the experiment
    /// samples (a run that stopped earlier counts with its final state).
    pub series: Vec<(f64, Vec<f64>)>,
    pub observable_names: Vec<String>,
    /// Outcome times are measured from here (`times from`).
    pub times_from: f64,
}

/// The sampling times of a condition: those of its longest run.
pub fn grid_times(runs: &[RunResult]) -> Vec<f64> {
    runs.iter()
        .max_by_key(|r| r.samples.len())
        .map(|r| r.samples.iter().map(|(t, _)| *t).collect())
        .unwrap_or_default()
}

/// A run's observables at the `k`-th sampling time: what it sampled there, or, when it
/// had stopped before, its final state (a stopped run stays as it ended).
pub fn sampled_or_final(run: &RunResult, k: usize) -> &[f64] {
    run.samples
        .get(k)
        .map_or(run.final_values.as_slice(), |(_, v)| v.as_slice())
}

/// The mean of each observable over all runs at each sampling time (runs that stopped
/// earlier with their final state; non-finite values left out).
fn mean_series(runs: &[RunResult], width: usize) -> Vec<(f64, Vec<f64>)> {
    grid_times(runs)
        .into_iter()
        .enumerate()
        .map(|(k, time)| {
            let means = (0..width)
                .map(|j| {
                    let values: Vec<f64> = runs
                        .iter()
                        .map(|r| sampled_or_final(r, k)[j])
                        .filter(|v| v.is_finite())
                        .collect();
                    values.iter().sum::<f64>() / values.len() as f64
                })
                .collect();
            (time, means)
        })
        .collect()
}

/// What a user should know about the numbers written: observables that were not finite
/// numbers (written as empty cells and left out of the means) and conditions of a single
/// run (no spread: empty sd and interval), one line each.
pub fn warnings(x: &Experiment, r: &Results) -> Vec<String> {
    let mut out = vec![];
    for (c, runs) in x.conditions.iter().zip(&r.runs) {
        for (j, (name, _)) in c.plan.observables.iter().enumerate() {
            let bad = runs
                .iter()
                .filter(|run| {
                    !run.final_values[j].is_finite()
                        || run.samples.iter().any(|(_, v)| !v[j].is_finite())
                })
                .count();
            if bad > 0 {
                out.push(format!(
                    "observable `{name}` is not a finite number (NaN or infinite) in {bad} of {} runs of condition {}; those values are empty cells, left out of the means",
                    runs.len(),
                    c.index + 1
                ));
            }
        }
    }
    if x.settings.replicates == 1 {
        out.push("one run per condition: standard deviations and intervals need two or more, so they are left empty (set `replicates` or --replicates)".into());
    }
    out
}

/// Outcome names of a plan; a plan without outcomes has the single class `done`.
pub fn outcome_names(c: &Condition) -> Vec<String> {
    let mut names: Vec<String> = c.plan.outcomes.iter().map(|(n, _)| n.clone()).collect();
    if c.plan.outcomes.iter().all(|(_, w)| w.is_some()) {
        names.push(if names.is_empty() {
            "done".into()
        } else {
            "unclassified".into()
        });
    }
    names
}

pub fn summarise(c: &Condition, runs: &[RunResult]) -> ConditionSummary {
    let names = outcome_names(c);
    let n = runs.len();
    let rows = names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let times: Vec<f64> = runs
                .iter()
                .filter(|r| r.outcome == k)
                .map(|r| r.stop_time - c.plan.times_from)
                .collect();
            OutcomeRow {
                outcome: name.clone(),
                count: times.len(),
                fraction: times.len() as f64 / n.max(1) as f64,
                ci: stats::wilson(times.len(), n),
                time: stats::moments(&times),
            }
        })
        .collect();
    let mean_events = runs.iter().map(|r| r.events as f64).sum::<f64>() / n.max(1) as f64;
    let observable_names: Vec<String> = c.plan.observables.iter().map(|(n, _)| n.clone()).collect();
    ConditionSummary {
        index: c.index,
        swept: c.swept.clone(),
        replicates: n,
        rows,
        mean_events,
        series: mean_series(runs, observable_names.len()),
        observable_names,
        times_from: c.plan.times_from,
    }
}

pub fn summarise_all(x: &Experiment, r: &Results) -> Vec<ConditionSummary> {
    x.conditions
        .iter()
        .zip(&r.runs)
        .map(|(c, runs)| summarise(c, runs))
        .collect()
}

pub use crate::diagnostic::format_number as num;

/// The text shown on stdout after `swarm run`.
pub fn render(title: &str, x: &Experiment, summaries: &[ConditionSummary]) -> String {
    let mut out = String::new();
    let s = &x.settings;
    let _ = writeln!(
        out,
        "{title}: {} condition(s) x {} replicate(s), back-end {}, seed {}",
        summaries.len(),
        s.replicates,
        s.backend.name,
        s.seed
    );
    if !x.pinned.is_empty() {
        let pins: Vec<String> = x
            .pinned
            .iter()
            .map(|(n, v)| format!("{n} = {}", num(*v)))
            .collect();
        let _ = writeln!(out, "pinned: {}", pins.join(", "));
    }
    for c in summaries {
        let label = if c.swept.is_empty() {
            "all runs".to_string()
        } else {
            c.swept
                .iter()
                .map(|(n, v)| format!("{n} = {}", num(*v)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            out,
            "\ncondition {}: {label}  (mean {} events per run)",
            c.index + 1,
            num(c.mean_events.round())
        );
        if c.times_from != 0.0 {
            let _ = writeln!(out, "  (times t are measured from {})", num(c.times_from));
        }
        let _ = writeln!(
            out,
            "  {:<14} {:>6} {:>8}  {:<18} {:>10} {:>10} {:>10}",
            "outcome", "runs", "share", "95% interval", "mean t", "sd t", "median t"
        );
        for r in &c.rows {
            let interval = format!("[{:.3}, {:.3}]", r.ci.0, r.ci.1);
            let (mean, sd, median) = match r.time {
                Some(m) => (num(m.mean), num(m.sd), num(m.median)),
                None => ("-".into(), "-".into(), "-".into()),
            };
            let _ = writeln!(
                out,
                "  {:<14} {:>6} {:>7.1}%  {:<18} {:>10} {:>10} {:>10}",
                r.outcome,
                r.count,
                100.0 * r.fraction,
                interval,
                mean,
                sd,
                median
            );
        }
        render_series(&mut out, c);
    }
    out
}

/// At most this many rows of a sampled series are shown (evenly spaced, last included).
const SERIES_ROWS: usize = 13;
const SERIES_COLUMNS: usize = 8;

fn render_series(out: &mut String, c: &ConditionSummary) {
    if c.series.is_empty() {
        return;
    }
    let columns = c.observable_names.len().min(SERIES_COLUMNS);
    let _ = write!(out, "  {:>10}", "time");
    for name in &c.observable_names[..columns] {
        let _ = write!(out, " {:>12}", name);
    }
    let more = c.observable_names.len() - columns;
    let _ = writeln!(
        out,
        "{}   (mean over runs{})",
        if more > 0 {
            format!(" +{more} more")
        } else {
            String::new()
        },
        if more > 0 {
            "; all in trajectories.csv with --out"
        } else {
            ""
        }
    );
    let n = c.series.len();
    let stride = n.div_ceil(SERIES_ROWS).max(1);
    for (k, (time, values)) in c.series.iter().enumerate() {
        if k % stride != 0 && k != n - 1 {
            continue;
        }
        let _ = write!(out, "  {:>10}", num(*time));
        for v in &values[..columns] {
            let _ = write!(out, " {:>12}", sig(*v));
        }
        let _ = writeln!(out);
    }
}

/// Four significant digits, in plain or scientific notation.
fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return num(v);
    }
    let mag = v.abs().log10().floor() as i32;
    if (-3..6).contains(&mag) {
        let decimals = (3 - mag).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.3e}")
    }
}
