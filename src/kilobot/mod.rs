//! The Kilobot back-end (MODELS.md sections 1-3): simulated Kilobots in a rapier2d world
//! with a simulated ARK, running behaviours compiled to controllers.
//!
//! - [`setup`]: what one condition runs (lowered by `lower::robots`), incl. the robot
//!   [`setup::Program`] compiled from the scenario's behaviour;
//! - [`settings`]: the `kilobot { ... }` settings, units, defaults and ranges;
//! - [`world`]: rigid discs, walls and the ARGoS-style capped velocity drive;
//! - [`motion`]: the thesis's motor-to-wheel mapping and the wheel-bias noise of eq 3.1;
//! - [`ir`]: one step of infrared messaging over a uniform [`grid`];
//! - [`ark`]: encounters, discovery and GPS messages, and the message-rate limit;
//! - [`robot`]: one robot's controller (decision updates, broadcasts, exploration and
//!   navigation);
//! - [`placement`]: the Fig 3.8 concentric-polygon layout;
//! - [`sim`]: one replicate, step by step, in the ARGoS order.

pub mod ark;
pub mod grid;
pub mod ir;
pub mod motion;
pub mod placement;
pub mod robot;
pub mod settings;
pub mod setup;
pub mod sim;
pub mod walk;
pub mod world;
