//! `positions.csv`: every tracked robot's pose, state, LED and memory (when the experiment
//! tracks them).

use super::Inputs;
use super::{field, swept_header, swept_values};
use crate::experiment::Experiment;
use crate::experiment::Results;
use std::fmt::Write as _;

/// The file's text.
pub fn write(o: &Inputs) -> String {
    positions_csv(o.x, o.results)
}

/// Every robot's tracked origin (m), heading (rad), state and LED colour, on the
/// `track every` grid.
fn positions_csv(x: &Experiment, r: &Results) -> String {
    // Memory columns are named after the first condition's program (every condition
    // lowers the same behaviour).
    let memory = x
        .conditions
        .first()
        .map(|c| c.plan.memory_names())
        .unwrap_or_default();
    let mut out = format!(
        "condition{},replicate,time,robot,x,y,heading,state,led{}\n",
        swept_header(x),
        memory.iter().map(|m| format!(",{m}")).collect::<String>()
    );
    for (c, runs) in x.conditions.iter().zip(&r.runs) {
        let states = &c.plan.net.species;
        for (k, run) in runs.iter().enumerate() {
            for (t, robots) in &run.tracks {
                for (i, p) in robots.iter().enumerate() {
                    let state = states.get(p.state as usize).map_or("", |s| s.as_str());
                    let _ = write!(
                        out,
                        "{}{},{k},{t},{i},{},{},{},{},{}",
                        c.index + 1,
                        swept_values(c),
                        p.x,
                        p.y,
                        p.theta,
                        field(state),
                        crate::ir::program::colour_name(p.led)
                    );
                    for v in &p.memory[..memory.len()] {
                        let _ = write!(out, ",{v}");
                    }
                    out.push('\n');
                }
            }
        }
    }
    out
}
