//! `conditions.csv`: one row per condition and outcome: share with its 95 % interval and
//! time statistics.

use super::Inputs;
use super::{swept_header, swept_values};
use crate::experiment::Experiment;
use crate::experiment::summary::ConditionSummary;
use std::fmt::Write as _;

/// The file's text.
pub fn write(o: &Inputs) -> String {
    conditions_csv(o.x, o.summaries)
}

fn conditions_csv(x: &Experiment, summaries: &[ConditionSummary]) -> String {
    let mut out = format!(
        "condition{},replicates,outcome,count,fraction,ci_low,ci_high,time_mean,time_sd,time_median\n",
        swept_header(x)
    );
    for (c, s) in x.conditions.iter().zip(summaries) {
        for row in &s.rows {
            let t = row
                .time
                .map(|m| format!("{},{},{}", m.mean, m.sd, m.median))
                .unwrap_or_else(|| ",,".into());
            let _ = writeln!(
                out,
                "{}{},{},{},{},{},{},{},{t}",
                c.index + 1,
                swept_values(c),
                s.replicates,
                row.outcome,
                row.count,
                row.fraction,
                row.ci.0,
                row.ci.1
            );
        }
    }
    out
}
