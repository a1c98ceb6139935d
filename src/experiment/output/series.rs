//! `series.csv`: per condition and grid time, each observable's mean over all runs with its
//! standard deviation and 95 % interval (when the experiment samples). A run that stopped
//! before a grid time counts there with its final state; `running` says how many were
//! still going.

use super::Inputs;
use super::{field, swept_header, swept_values, time_cell, value_cell};
use crate::experiment::Experiment;
use crate::experiment::Results;
use crate::experiment::summary::{grid_times, sampled_or_final};
use std::fmt::Write as _;

/// The file's text.
pub fn write(o: &Inputs) -> String {
    series_csv(o.x, o.results)
}

/// Per condition, sampling time and observable: the mean over every run (one that
/// stopped earlier keeps its final state), its standard deviation and a 95 % interval for
/// the mean (normal approximation; the thesis's bands), the number of runs it is over and
/// the number still running. One run has no spread: its sd and interval are empty, not a
/// zero-width band; non-finite values are left out of the statistics (and `runs`).
fn series_csv(x: &Experiment, r: &Results) -> String {
    let mut out = format!(
        "condition{},time,observable,runs,mean,sd,ci_low,ci_high,running\n",
        swept_header(x)
    );
    for (c, runs) in x.conditions.iter().zip(&r.runs) {
        for (k, time) in grid_times(runs).into_iter().enumerate() {
            let running = runs.iter().filter(|run| run.samples.len() > k).count();
            // Long format: each condition lists its own observables.
            for (j, (name, _)) in c.plan.observables.iter().enumerate() {
                let values: Vec<f64> = runs
                    .iter()
                    .map(|run| sampled_or_final(run, k)[j])
                    .filter(|v| v.is_finite())
                    .collect();
                let Some(m) = crate::experiment::stats::moments(&values) else {
                    continue;
                };
                let spread = match values.len() {
                    1 => ",,".to_string(),
                    n => {
                        let half = 1.96 * m.sd / (n as f64).sqrt();
                        let end = |v: f64| value_cell(exact_zero(v, m.mean.abs() + half));
                        format!("{},{},{}", m.sd, end(m.mean - half), end(m.mean + half))
                    }
                };
                let _ = writeln!(
                    out,
                    "{}{},{},{},{},{},{spread},{running}",
                    c.index + 1,
                    swept_values(c),
                    time_cell(time),
                    field(name),
                    values.len(),
                    m.mean,
                );
            }
        }
    }
    out
}

/// A difference of nearly equal numbers (mean - half-width when every run agrees) is
/// rounding noise below 1e-12 of the numbers' scale: write it as 0.
fn exact_zero(v: f64, scale: f64) -> f64 {
    if v.abs() <= 1e-12 * scale { 0.0 } else { v }
}
