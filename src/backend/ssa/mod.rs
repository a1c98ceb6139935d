//! The `ssa` back-end: exact stochastic simulation of a lowered reaction set.
//! [`Network`] compiles the reaction set once per condition (the back-end's world);
//! [`Engine`] runs one replicate; `lanes` holds the vector tables and type of its loop for
//! small constant networks.
//! May import: foundation, front end, `ir`, `check`, `lower`, `agents`; not a sibling.

mod engine;
mod lanes;
mod network;
pub mod program;

pub use engine::Engine;
pub use network::Network;

use super::Backend;
use crate::ir::catalogue::{self, ssa::SETTINGS};
use crate::ir::{BackendPlan, Plan, RunError, RunResult};
use crate::lower::Lowerer;
use crate::lower::agents::settings_table;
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
    fn event_cap(&self) -> Option<u64> {
        Some(self.max_events)
    }
}

/// The world of the ssa back-end: the compiled network, carrying the `ssa { ... }`
/// settings (`max_events`).
fn lower(lw: &mut Lowerer, plan: &mut Plan) -> Option<Arc<dyn BackendPlan>> {
    let settings = settings_table(lw, &catalogue::SSA)?;
    let get = |name: &str| settings[SETTINGS.iter().position(|s| s.name == name).unwrap()];
    let mut net = Network::new(plan);
    net.max_events = get("max_events") as u64;
    Some(Arc::new(net))
}

/// Run one replicate of a condition lowered for this back-end.
pub fn run_replicate(plan: &Plan, rng: &mut Stream) -> Result<RunResult, RunError> {
    let net = plan
        .world::<Network>()
        .ok_or_else(|| RunError::new("the plan has no compiled reaction network".to_string()))?;
    Engine::new(plan, net).run(rng)
}
