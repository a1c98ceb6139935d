//! The Kilobot back-end (thesis ch. 3-4): simulated Kilobots in a rapier2d world
//! with a simulated ARK, running behaviours compiled to controllers.
//! May import: foundation, front end, `ir`, `check`, `lower`, `agents`; not a sibling.
//!
//! - [`lower`] (with [`lower_motion`]): the experiment's world and `kilobot { ... }`
//!   settings become a [`setup::Setup`];
//! - [`setup`]: what one condition runs, incl. the robot program compiled from the
//!   scenario's behaviour;
//! - [`world`]: rigid discs, walls and the ARGoS-style capped velocity drive; [`poses`]:
//!   the tracked poses it hands on after each step;
//! - [`motion`]: the thesis's motor-to-wheel mapping and the wheel-bias noise of eq 3.1;
//! - [`ir`]: one step of infrared messaging over a uniform [`grid`];
//! - [`ark`]: encounters, discovery and GPS messages, and the message-rate limit;
//! - [`robot`]: one robot's controller (decision updates, `when` rules, broadcasts,
//!   exploration and navigation); [`actions`]: its per-state actions (`entry`, `while`);
//!   [`walk`]: its random walk and motion machines; [`sensors`]: its inputs;
//! - [`placement`]: the Fig 3.8 concentric-polygon layout;
//! - thesis ch. 6 ([`lower_env`] lowers them into an [`env::EnvSpec`]): [`field`], the
//!   scalar grid fields (eq 6.1); [`raster`], wall boxes and the wall raster; [`mod@env`], one
//!   run's fields, items and counters and the ARK cycle; [`sense`], the virtual sensors
//!   written into each robot's inputs and the ARK message;
//! - [`sim`]: one replicate, step by step, in the ARGoS order.

pub mod actions;
pub mod ark;
pub mod env;
pub mod field;
pub mod grid;
pub mod ir;
pub mod lower;
pub mod lower_env;
pub mod lower_motion;
pub mod motion;
pub mod placement;
pub mod poses;
pub mod raster;
pub mod robot;
pub mod sense;
pub mod sensors;
pub mod setup;
pub mod sim;
pub mod walk;
pub mod world;

use super::Backend;
use crate::ir::catalogue;
use crate::ir::program::Program;
use crate::ir::{BackendPlan, Ex, Plan};
use crate::lower::Lowerer;
use std::sync::Arc;

pub const BACKEND: Backend = Backend {
    info: &catalogue::KILOBOT,
    lower: lower_world,
    run: sim::run_replicate,
};

impl BackendPlan for setup::Setup {
    fn program(&self) -> Option<&Program> {
        self.program.as_ref()
    }
    fn tracked_per_run(&self, horizon: f64) -> f64 {
        crate::ir::time_grid::most_points(self.track_every, horizon) * self.robots as f64
    }
    fn scene(&self) -> Option<crate::ir::scene::Scene> {
        Some(crate::ir::scene::Scene {
            width: self.width,
            height: self.height,
            torus: false,
            body_radius: world::BODY_RADIUS,
            walls: self.walls.iter().map(|w| (w.from, w.to)).collect(),
            sites: self.sites.clone(),
            fields: self.tracked_fields(),
        })
    }
    fn tracked_field_cells(&self, horizon: f64) -> f64 {
        let cells: usize = self
            .tracked_fields()
            .iter()
            .map(|g| g.columns * g.rows)
            .sum();
        crate::ir::time_grid::most_points(self.track_every, horizon) * cells as f64
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

fn lower_world(lw: &mut Lowerer, plan: &mut Plan) -> Option<Arc<dyn BackendPlan>> {
    let setup = lower::build(lw, plan)?;
    // The back-end fills these columns: items collected per source, robots per path, Q_max.
    let names: Vec<String> = setup.sites.iter().map(|s| s.name.clone()).collect();
    for (name, _) in setup.env.columns(&names) {
        if !plan.observables.iter().any(|(n, _)| *n == name) {
            plan.observables.push((name, Ex::Const(f64::NAN)));
        }
    }
    // The back-end fills this column with the swarm's mean squared displacement.
    if !plan.observables.iter().any(|(n, _)| n == sim::MSD) {
        plan.observables
            .push((sim::MSD.to_string(), Ex::Const(f64::NAN)));
    }
    Some(Arc::new(setup))
}
