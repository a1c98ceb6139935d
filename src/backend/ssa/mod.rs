//! The `ssa` back-end: exact stochastic simulation of a lowered reaction set.
//! [`Network`] compiles the reaction set once per condition (the back-end's world);
//! [`Engine`] runs one replicate.
//! May import: foundation, front end, `ir`, `check`, `lower`, `agents`; not a sibling.

mod engine;
mod network;
pub mod program;

pub use engine::Engine;
pub use network::Network;

use super::Backend;
use crate::ir::catalogue;
use crate::ir::{BackendPlan, Plan, RunError, RunResult};
use crate::lower::Lowerer;
use crate::rng::Stream;
use std::sync::Arc;

pub const BACKEND: Backend = Backend {
    info: &catalogue::SSA,
    lower,
    run: run_replicate,
};

impl BackendPlan for Network {
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

fn lower(_: &mut Lowerer, plan: &mut Plan) -> Option<Arc<dyn BackendPlan>> {
    Some(Arc::new(Network::new(plan)))
}

/// Run one replicate of a condition lowered for this back-end.
pub fn run_replicate(plan: &Plan, rng: &mut Stream) -> Result<RunResult, RunError> {
    let net = plan.world::<Network>().ok_or_else(|| RunError {
        message: "the plan has no compiled reaction network".to_string(),
    })?;
    Engine::new(plan, net).run(rng)
}
