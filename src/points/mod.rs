//! The points back-end: point agents on a periodic (or walled) arena, moving a fixed
//! distance per step with random headings, sensing option sites within their radius and
//! hearing neighbours within the communication radius, running the scenario's behaviour
//! compiled to a [`crate::agents::program::Program`] (MODELS.md section 5.1, DeMaMAS).
//!
//! - [`settings`]: the `points { ... }` table.
//! - [`setup`]: what one condition runs.
//! - [`grid`]: neighbours within a radius on the torus.
//! - [`sim`]: one replicate, step by step.

pub mod grid;
pub mod settings;
pub mod setup;
pub mod sim;
