//! What one condition of a kilobot experiment runs: the lowered, span-free world (arena,
//! swarm, placement, motion, physics, noise, IR, ARK, option sites) and the compiled robot
//! [`Program`] of the scenario's behaviour.

use super::world::Physics;
pub use crate::agents::program::*;
pub use crate::agents::sites::{SiteEvent, SiteSpec};

#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    pub width: f64,
    pub height: f64,
    pub robots: usize,
    pub placement: Placement,
    pub motion: Motion,
    pub physics: Physics,
    pub noise: Noise,
    pub ir_range: f64,
    pub ir_drop: f64,
    /// ARK time per message, s (0 = unlimited); see [`super::ark`].
    pub ark_message_time: f64,
    pub gps_cells: u32,
    /// Quantum of robot probabilities (0 = exact); see [`super::robot`].
    pub probability_quantum: f64,
    pub sites: Vec<SiteSpec>,
    /// Timed changes of the sites, sorted by time.
    pub site_events: Vec<SiteEvent>,
    pub program: Option<Program>,
    /// Record every robot's pose on this time grid (`track every`), s.
    pub track_every: Option<f64>,
    /// Straight walls inside the arena: (x0, y0, x1, y1), m.
    pub walls: Vec<(f64, f64, f64, f64)>,
    /// Each run turns the sites about (x, y) by a random multiple of 2 pi / k.
    pub rotate_sites: Option<(f64, f64, u32)>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Placement {
    /// Uniform in the arena, keeping `margin` (plus a body radius) from the walls, random
    /// headings, no two bodies overlapping.
    Uniform { margin: f64 },
    /// Concentric polygons around the arena centre: (robots, radius) per ring.
    Rings(Vec<(usize, f64)>),
}

/// The exploration motion of a robot that is not navigating.
#[derive(Clone, Debug, PartialEq)]
pub enum Motion {
    Stop,
    Straight,
    /// Durations in Kilobot ticks (31 per second).
    RandomWalk {
        straight: f64,
        turn_min: f64,
        turn_max: f64,
    },
    /// A user-defined motion machine (`motion { ... }`), run by [`super::walk`].
    Machine(MotionProgram),
}

/// A compiled motion machine: robots start in state 0.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionProgram {
    pub states: Vec<MotionStep>,
    pub names: Vec<String>,
    /// (decision state, motion state): entering the decision state puts the motion machine
    /// into the motion state.
    pub when: Vec<(u32, usize)>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionStep {
    pub action: crate::ast::MotorAction,
    /// The duration, uniform in [lo, hi] ticks, and the next state (`None`: for ever).
    pub then: Option<(f64, f64, usize)>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    pub bias_mean: f64,
    pub bias_sd: f64,
    pub factor_sd: f64,
}
