//! The back-ends and their registry. Each back-end is a folder that lowers its own world
//! (`<name>/lower.rs`, over the plan core and the shared agent lowering) and runs one
//! replicate of a condition; [`REGISTRY`] holds one row per back-end of the catalogue
//! (`ir::catalogue`), in the same order. A back-end never imports a sibling.
//! May import: foundation, front end, `ir`, `check`, `lower`, `agents`.

pub mod kilobot;
pub mod points;
pub mod ssa;

use crate::check::Model;
use crate::diagnostic::Diagnostic;
use crate::ir::catalogue::BackendInfo;
use crate::ir::{BackendPlan, Plan, RunError, RunResult};
use crate::lower::{self, Lowerer, ParamValues};
use crate::rng::Stream;
use std::sync::Arc;

/// What a back-end does, beside what the catalogue says of it.
pub struct Backend {
    pub info: &'static BackendInfo,
    /// Lowers the back-end's world of one condition, after the plan core (it may add
    /// observables it fills itself); errors go to the lowerer.
    pub lower: fn(&mut Lowerer, &mut Plan) -> Option<Arc<dyn BackendPlan>>,
    /// Runs one replicate on its own stream.
    pub run: fn(&Plan, &mut Stream) -> Result<RunResult, RunError>,
}

/// One row per back-end, in the catalogue's order.
pub static REGISTRY: &[Backend] = &[ssa::BACKEND, kilobot::BACKEND, points::BACKEND];

/// The registry row of a catalogue entry.
pub fn get(info: &BackendInfo) -> &'static Backend {
    REGISTRY
        .iter()
        .find(|b| b.info.name == info.name)
        .expect("every catalogue entry has a registry row (tested)")
}

/// Lower one condition for `backend`: the plan core, then the back-end's world.
pub fn lower(
    model: &Model,
    params: &ParamValues,
    backend: &BackendInfo,
) -> Result<Plan, Vec<Diagnostic>> {
    let row = get(backend);
    lower::lower(model, params, row.info, row.lower)
}

/// Run one replicate of a condition lowered for `backend`.
pub fn run_replicate(
    backend: &BackendInfo,
    plan: &Plan,
    rng: &mut Stream,
) -> Result<RunResult, RunError> {
    (get(backend).run)(plan, rng)
}

#[cfg(test)]
mod tests {
    use crate::ir::catalogue::CATALOGUE;

    #[test]
    fn the_registry_has_one_row_per_catalogue_entry_in_order() {
        let registered: Vec<&str> = super::REGISTRY.iter().map(|b| b.info.name).collect();
        let catalogued: Vec<&str> = CATALOGUE.iter().map(|b| b.name).collect();
        assert_eq!(registered, catalogued);
    }
}
