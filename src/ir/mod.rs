//! The intermediate representation: span-free, name-free data that lowering produces and
//! back-ends run, and nothing that simulates. Expressions ([`Ex`]) with their evaluation
//! and interval bounds, the builtins, the condition [`plan::Plan`], the agent
//! [`program::Program`], option sites, run results with the time grids they are recorded
//! on ([`time_grid`]), and the back-end catalogue.
//! May import: foundation, `ast` (operator enums only).

pub mod bounds;
pub mod builtin;
pub mod catalogue;
pub mod ex;
pub mod expect;
pub mod interval;
pub mod plan;
pub mod plot;
pub mod program;
pub mod result;
pub mod scene;
pub mod sites;
pub mod time_grid;

pub use ex::Ex;
pub use plan::{BackendPlan, Law, LoweredReaction, Plan, ReactionSet, TimedChange};
pub use result::{FieldFrame, RunEnd, RunError, RunResult, TrackedRobot};
