//! What one replicate of any back-end produces, and how a run fails. Every back-end
//! assembles its result through [`RunResult::new`], which classifies the outcome
//! ([`classify`]), so results are built and classified one way.

use super::Ex;
use super::ex::WithAverages;
use super::plan::Plan;
use super::program::MAX_MEMORY;

/// What one replicate produced. Serialisable so a shard of a sweep can hand its runs to
/// the merge bit for bit (`experiment::shard`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// The fields on the same grid (kilobot `field` entries with `track every`), coarsened.
    pub fields: Vec<FieldFrame>,
}

/// How a replicate ended: what a back-end knows at its stop.
#[derive(Clone, Debug)]
pub struct RunEnd<'a> {
    pub time: f64,
    pub events: u64,
    /// The state counts.
    pub state: Vec<i64>,
    /// The trailing averages (`average(x, W)`, agent back-ends; empty on the SSA).
    pub averages: &'a [f64],
    /// The observables.
    pub values: Vec<f64>,
}

impl RunResult {
    /// The result of a replicate that ended as `end`, with what it recorded on its grids.
    pub fn new(
        plan: &Plan,
        end: RunEnd,
        samples: Vec<(f64, Vec<f64>)>,
        tracks: Vec<(f64, Vec<TrackedRobot>)>,
    ) -> RunResult {
        let state = WithAverages {
            counts: &end.state,
            averages: end.averages,
        };
        RunResult {
            outcome: classify(&plan.outcomes, &state, end.time),
            stop_time: end.time,
            events: end.events,
            final_values: end.values,
            samples,
            final_state: end.state,
            tracks,
            fields: vec![],
        }
    }

    /// The result with the fields it tracked.
    pub fn with_fields(mut self, fields: Vec<FieldFrame>) -> RunResult {
        self.fields = fields;
        self
    }
}

/// One field at one tracked time, on the coarse grid the scene gives
/// ([`super::scene::FieldGrid`]): each coarse cell holds the largest value of its block of
/// the field's cells, as a level 0-255 of `max` (the frame's largest value; level 0 only
/// where the whole block is 0, so a faint trail still shows).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FieldFrame {
    pub time: f64,
    /// The field's index in the scene's `fields`.
    pub field: u32,
    pub max: f64,
    /// Row-major from the south-west corner: `levels[row * columns + column]`.
    pub levels: Vec<u8>,
}

/// One robot's tracked pose and state.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// The event cap the run reached, when that is why it stopped: the one failure a rerun
    /// gets past without changing what any run draws (a larger cap lets it finish, and
    /// changes no run that finished under the smaller one).
    pub event_cap: Option<u64>,
}

impl RunError {
    pub fn new(message: impl Into<String>) -> RunError {
        RunError {
            message: message.into(),
            event_cap: None,
        }
    }

    /// The run took `cap` events, the most it may take.
    pub fn event_cap(message: impl Into<String>, cap: u64) -> RunError {
        RunError {
            message: message.into(),
            event_cap: Some(cap),
        }
    }
}

/// The first outcome whose condition holds (the count of outcomes if none does);
/// `otherwise` (None) always holds. On the SSA `x` has no averages (checking rejects
/// `average` there), which reads exactly as the bare counts.
pub fn classify(outcomes: &[(String, Option<Ex>)], x: &WithAverages, t: f64) -> usize {
    outcomes
        .iter()
        .position(|(_, when)| when.as_ref().is_none_or(|w| w.eval_averaged(x, t) != 0.0))
        .unwrap_or(outcomes.len())
}
