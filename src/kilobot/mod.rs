//! The Kilobot back-end (in progress; see issue 3). What exists so far:
//! - [`motion`]: the thesis's motor-to-wheel mapping and the per-robot wheel-bias noise of
//!   eq 3.1, integrated exactly over a control step;
//! - [`ir`]: one step of infrared messaging (1/(k+1) collisions, range, drops, 4-packet
//!   receive limit) over a uniform [`grid`];
//! - [`placement`]: the Fig 3.8 concentric-polygon layout.
//!
//! The rigid-body world (rapier2d), the ARK and compiled controllers are not written yet,
//! and no scenario can select `backend kilobot`.

pub mod ark;
pub mod grid;
pub mod ir;
pub mod motion;
pub mod placement;
pub mod robot;
pub mod settings;
pub mod setup;
pub mod sim;
pub mod world;
