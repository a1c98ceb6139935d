//! The points back-end: point agents on a periodic (or walled) arena, moving a fixed
//! distance per step with random headings, sensing option sites within their radius and
//! hearing neighbours within the communication radius, running the scenario's behaviour
//! compiled to an agent program (thesis ch. 5, DeMaMAS).
//! May import: foundation, front end, `ir`, `check`, `lower`, `agents`; not a sibling.
//!
//! - [`lower`]: the experiment's world and `points { ... }` settings become a
//!   [`setup::PointsSetup`].
//! - [`setup`]: what one condition runs.
//! - [`grid`]: neighbours within a radius on the torus.
//! - [`block_lists`]: the grid's findable points copied into one list per 3 x 3 block,
//!   for its masked path.
//! - [`site_cells`]: which sites a point may be inside.
//! - [`sim`]: one replicate, step by step.

pub mod block_lists;
pub mod grid;
pub mod lower;
pub mod setup;
pub mod sim;
pub mod site_cells;

use super::Backend;
use crate::ir::catalogue;
use crate::ir::program::Program;
use crate::ir::{BackendPlan, Plan};
use crate::lower::Lowerer;
use std::sync::Arc;

pub const BACKEND: Backend = Backend {
    info: &catalogue::POINTS,
    lower: lower_world,
    run: sim::run_replicate,
};

impl BackendPlan for setup::PointsSetup {
    fn program(&self) -> Option<&Program> {
        Some(&self.program)
    }
    fn tracked_per_run(&self, horizon: f64) -> f64 {
        crate::ir::time_grid::most_points(self.track_every, horizon) * self.agents as f64
    }
    fn scene(&self) -> Option<crate::ir::scene::Scene> {
        Some(crate::ir::scene::Scene {
            width: self.width,
            height: self.height,
            torus: self.torus,
            body_radius: 0.0,
            walls: vec![],
            sites: self.sites.clone(),
            fields: vec![],
        })
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

fn lower_world(lw: &mut Lowerer, plan: &mut Plan) -> Option<Arc<dyn BackendPlan>> {
    Some(Arc::new(lower::build(lw, plan)?))
}
