//! `series.csv`: per condition and grid time, each observable's mean over the runs with its
//! standard deviation and 95 % interval (when the experiment samples).

use super::Inputs;
use super::{field, swept_header, swept_values, time_cell, value_cell};
use crate::experiment::Experiment;
use crate::experiment::Results;
use std::fmt::Write as _;

/// The file's text.
pub fn write(o: &Inputs) -> String {
    series_csv(o.x, o.results)
}

/// Per condition, sampling time and observable: the mean over the runs still going, its
/// standard deviation and a 95 % interval for the mean (normal approximation; the
/// thesis's bands), and the number of runs. One run has no spread: its sd and interval
/// are empty, not a zero-width band; non-finite values are left out of the statistics.
fn series_csv(x: &Experiment, r: &Results) -> String {
    let mut out = format!(
        "condition{},time,observable,runs,mean,sd,ci_low,ci_high\n",
        swept_header(x)
    );
    for (c, runs) in x.conditions.iter().zip(&r.runs) {
        let longest = runs.iter().map(|run| run.samples.len()).max().unwrap_or(0);
        for k in 0..longest {
            let rows: Vec<&(f64, Vec<f64>)> =
                runs.iter().filter_map(|run| run.samples.get(k)).collect();
            let time = rows[0].0;
            // Long format: each condition lists its own observables.
            for (j, (name, _)) in c.plan.observables.iter().enumerate() {
                let values: Vec<f64> = rows
                    .iter()
                    .map(|(_, v)| v[j])
                    .filter(|v| v.is_finite())
                    .collect();
                let Some(m) = crate::experiment::stats::moments(&values) else {
                    continue;
                };
                let spread = match values.len() {
                    1 => ",,,".to_string(),
                    n => {
                        let half = 1.96 * m.sd / (n as f64).sqrt();
                        let end = |v: f64| value_cell(exact_zero(v, m.mean.abs() + half));
                        format!(",{},{},{}", m.sd, end(m.mean - half), end(m.mean + half))
                    }
                };
                let _ = writeln!(
                    out,
                    "{}{},{},{},{},{}{spread}",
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
