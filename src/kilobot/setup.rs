//! What one condition of a kilobot experiment runs: the lowered, span-free world (arena,
//! swarm, placement, motion, physics, noise, IR, ARK, option sites) and the compiled robot
//! [`Program`] of the scenario's behaviour.

use super::world::Physics;
use crate::lower::Ex;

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
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    pub bias_mean: f64,
    pub bias_sd: f64,
    pub factor_sd: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SiteSpec {
    pub name: String,
    /// The site's index tuple (`option[2]` has `[2]`); `on discovery(i)` matches `[i]`.
    pub index: Vec<i64>,
    pub x: f64,
    pub y: f64,
    pub radius: f64,
    pub quality: f64,
}

/// A behaviour compiled for robots: its states (the plan's species, in order), the robots
/// starting in each, and its transitions as rules with compiled rate expressions.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    pub states: Vec<String>,
    pub initial: Vec<i64>,
    /// Decision-update period, ticks.
    pub update_ticks: f64,
    /// Broadcast period, ticks.
    pub broadcast_ticks: f64,
    /// A rule with rate r fires with probability min(1, scale * r) at an update.
    pub scale: f64,
    pub estimate: Option<EstimateSpec>,
    pub rules: Vec<Rule>,
    /// The site a state stands for (from the discovery rules into it), if any.
    pub state_site: Vec<Option<usize>>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimateSpec {
    pub noise: f64,
    pub low: f64,
    pub high: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Rule {
    pub name: String,
    pub from: u32,
    pub to: u32,
    pub trigger: RuleTrigger,
    /// The rate, over the robot's context: `Ex::Species(0)` is its own quality estimate
    /// (for a discovery, that of the site found), `Ex::Species(1)` the sender's.
    pub rate: Ex,
    pub after: Option<AfterSpec>,
    /// The transition in the source (for diagnostics).
    pub span: crate::span::Span,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RuleTrigger {
    Spontaneous,
    /// The robot has found this site (an ARK discovery message).
    Discovery(usize),
    /// The robot's last message came from a robot in this state.
    Message(u32),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AfterSpec {
    /// Go (by GPS) to a random point at least this far away, m.
    GoAway(f64),
    /// Go (by GPS) to this point, m.
    GoTo(f64, f64),
    /// Go to the new state's site and estimate its quality there.
    Resample,
}
