//! `series.csv`: per condition and grid time, each observable's mean over the runs with its
//! standard deviation and 95 % interval (when the experiment samples).

use super::Inputs;
use super::{field, swept_header, swept_values};
use crate::experiment::Experiment;
use crate::experiment::Results;
use std::fmt::Write as _;

/// The file's text.
pub fn write(o: &Inputs) -> String {
    series_csv(o.x, o.results)
}

/// Per condition, sampling time and observable: the mean over the runs still going, its
/// standard deviation and a 95 % interval for the mean (normal approximation; the
/// thesis's bands), and the number of runs.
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
                let values: Vec<f64> = rows.iter().map(|(_, v)| v[j]).collect();
                let Some(m) = crate::experiment::stats::moments(&values) else {
                    continue;
                };
                let half = 1.96 * m.sd / (values.len() as f64).sqrt();
                let _ = writeln!(
                    out,
                    "{}{},{time},{},{},{},{},{},{}",
                    c.index + 1,
                    swept_values(c),
                    field(name),
                    values.len(),
                    m.mean,
                    m.sd,
                    m.mean - half,
                    m.mean + half
                );
            }
        }
    }
    out
}
