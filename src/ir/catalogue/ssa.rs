//! The `ssa { name = value, ... }` settings of an experiment on the ssa back-end, with
//! units, defaults and valid ranges; the same table shape as the agent back-ends' ones.

use super::Setting;
use crate::units::Dim;

/// The default cap on the events of one run: a model whose species grows without bound
/// takes events ever faster and would never reach its time limit, so the cap stops it
/// (after a few minutes) with an error rather than hanging.
pub const DEFAULT_MAX_EVENTS: f64 = 2e9;

pub const SETTINGS: &[Setting] = &[Setting {
    name: "max_events",
    dim: Dim::NONE,
    default: DEFAULT_MAX_EVENTS,
    min: 1.0,
    max: 1e18,
    integer: true,
    what: "events one run may take before it stops with an error: a guard against a runaway model (a species growing without bound); raise it for a long run that is meant to take that many",
}];
