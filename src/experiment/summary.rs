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
    /// Mean over runs of each observable at each sampling time, when the experiment
    /// samples (runs that stopped earlier drop out of later rows).
    pub series: Vec<(f64, Vec<f64>)>,
    pub observable_names: Vec<String>,
    /// Outcome times are measured from here (`times from`).
    pub times_from: f64,
}

/// The mean of each observable over the runs still going at each sampling time.
fn mean_series(runs: &[RunResult], width: usize) -> Vec<(f64, Vec<f64>)> {
    let longest = runs.iter().map(|r| r.samples.len()).max().unwrap_or(0);
    (0..longest)
        .filter_map(|k| {
            let rows: Vec<&(f64, Vec<f64>)> =
                runs.iter().filter_map(|r| r.samples.get(k)).collect();
            let time = rows.first()?.0;
            let means = (0..width)
                .map(|j| rows.iter().map(|(_, v)| v[j]).sum::<f64>() / rows.len() as f64)
                .collect();
            Some((time, means))
        })
        .collect()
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
