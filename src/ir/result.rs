//! What one replicate of any back-end produces, and how a run fails.

use super::Ex;
use super::program::MAX_MEMORY;

/// What one replicate produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// Index into the plan's outcomes (or 0 when it declares none).
    pub outcome: usize,
    /// When the stop condition held.
    pub stop_time: f64,
    pub events: u64,
    /// Observables at the stop time.
    pub final_values: Vec<f64>,
    /// Observables at each sampling time up to the stop (post-event convention).
    pub samples: Vec<(f64, Vec<f64>)>,
    pub final_state: Vec<i64>,
    /// Robot poses on the tracking grid (kilobot back-end with `track every`): per time,
    /// per robot (x, y, heading, state, LED).
    pub tracks: Vec<(f64, Vec<TrackedRobot>)>,
}

/// One robot's tracked pose and state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackedRobot {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub state: u32,
    /// The LED colour (kilobot back-end; off elsewhere).
    pub led: [u8; 3],
    /// The robot's memory (`memory x = ...`), in the program's order; unused slots 0.
    pub memory: [f64; MAX_MEMORY],
}

impl TrackedRobot {
    /// A memory as a tracked record keeps it (unused slots 0).
    pub fn memory_of(memory: &[f64]) -> [f64; MAX_MEMORY] {
        let mut out = [0.0; MAX_MEMORY];
        out[..memory.len()].copy_from_slice(memory);
        out
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct RunError {
    pub message: String,
}

/// The first outcome whose condition holds; `otherwise` (None) always holds.
pub fn classify(outcomes: &[(String, Option<Ex>)], x: &[i64], t: f64) -> usize {
    outcomes
        .iter()
        .position(|(_, when)| when.as_ref().is_none_or(|w| w.eval(x, t) != 0.0))
        .unwrap_or(outcomes.len())
}
