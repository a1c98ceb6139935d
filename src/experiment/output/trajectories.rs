//! `trajectories.csv`: every run's observables on the sampling grid (when the experiment
//! samples).

use super::Inputs;
use super::{cells, field, observable_names, swept_header, swept_values, time_cell};
use crate::experiment::Experiment;
use crate::experiment::Results;
use std::fmt::Write as _;

/// The file's text.
pub fn write(o: &Inputs) -> String {
    trajectories_csv(o.x, o.results)
}

fn trajectories_csv(x: &Experiment, r: &Results) -> String {
    let obs = observable_names(x);
    let mut out = format!(
        "condition{},replicate,time{}\n",
        swept_header(x),
        obs.iter()
            .map(|o| format!(",{}", field(o)))
            .collect::<String>()
    );
    for (c, runs) in x.conditions.iter().zip(&r.runs) {
        for (k, run) in runs.iter().enumerate() {
            for (t, vals) in &run.samples {
                let vals = cells(c, &obs, vals);
                let t = time_cell(*t);
                let _ = writeln!(out, "{}{},{k},{t}{vals}", c.index + 1, swept_values(c));
            }
        }
    }
    out
}
