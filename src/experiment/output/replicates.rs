//! `replicates.csv`: one row per run: condition, replicate, outcome, stop time, events,
//! final observables.

use super::Inputs;
use super::{cells, field, observable_names, swept_header, swept_values};
use crate::experiment::Experiment;
use crate::experiment::Results;
use crate::experiment::summary::outcome_names;
use std::fmt::Write as _;

/// The file's text.
pub fn write(o: &Inputs) -> String {
    replicates_csv(o.x, o.results)
}

fn replicates_csv(x: &Experiment, r: &Results) -> String {
    let obs = observable_names(x);
    let mut out = format!(
        "condition{},replicate,outcome,stop_time,events{}\n",
        swept_header(x),
        obs.iter()
            .map(|o| format!(",{}", field(o)))
            .collect::<String>()
    );
    for (c, runs) in x.conditions.iter().zip(&r.runs) {
        let names = outcome_names(c);
        for (k, run) in runs.iter().enumerate() {
            let vals = cells(c, &obs, &run.final_values);
            let _ = writeln!(
                out,
                "{}{},{k},{},{},{}{vals}",
                c.index + 1,
                swept_values(c),
                names[run.outcome],
                run.stop_time,
                run.events
            );
        }
    }
    out
}
