//! The `ssa` back-end: exact stochastic simulation of a lowered reaction set.
//! [`Network`] compiles the reaction set once per condition; [`Engine`] runs one replicate.

mod engine;
mod network;
pub mod program;
pub mod rng;

pub use engine::{Engine, RunError, RunResult, TrackedRobot, classify};
pub use network::Network;
pub use rng::Stream;

use crate::lower::Plan;

/// Run one replicate of a condition.
pub fn run_replicate(plan: &Plan, net: &Network, rng: &mut Stream) -> Result<RunResult, RunError> {
    Engine::new(plan, net).run(rng)
}
