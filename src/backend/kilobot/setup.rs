//! What one condition of a kilobot experiment runs: the lowered, span-free world (arena,
//! swarm, placement, motion, physics, noise, IR, ARK, option sites) and the compiled robot
//! [`Program`] of the scenario's behaviour.

use super::motion::Drive;
use super::world::{Physics, Wall};
pub use crate::ir::program::*;
pub use crate::ir::sites::{SiteEvent, SiteSpec};

#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    pub width: f64,
    pub height: f64,
    pub robots: usize,
    pub placement: Placement,
    pub motion: Motion,
    pub physics: Physics,
    pub drive: Drive,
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
    /// What each of the program's inputs reads (`Program::inputs`, in order).
    pub sensors: Vec<super::sensors::Sensor>,
    /// Record every robot's pose on this time grid (`track every`), s.
    pub track_every: Option<f64>,
    /// Straight walls inside the arena.
    pub walls: Vec<Wall>,
    /// Each run turns the sites about (x, y) by a random multiple of 2 pi / k.
    pub rotate_sites: Option<(f64, f64, u32)>,
    /// Fields, deposits, wall boxes, items and the ARK cycle (thesis ch. 6).
    pub env: super::env::EnvSpec,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Placement {
    /// Uniform in the arena, keeping `margin` (plus a body radius) from the walls, random
    /// headings, no two bodies overlapping.
    Uniform { margin: f64 },
    /// Uniform disc centres in the box [x0, x1] x [y0, y1] (kept a body radius from the
    /// arena's walls), random headings, no two bodies overlapping.
    Within { x: (f64, f64), y: (f64, f64) },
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
        draw: DurationDraw,
    },
    /// A user-defined motion machine (`motion { ... }`), run by [`super::walk`].
    Machine(MotionProgram),
}

/// How a random duration in [lo, hi] ticks is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum DurationDraw {
    /// Uniform in [lo, hi].
    #[default]
    Uniform,
    /// As the Kilobot code: lo + rand_soft() % (hi - lo + 1) whole ticks, rand_soft
    /// uniform in 0..=255 (`kilobot { rand_soft = 1 }`).
    RandSoft,
}

impl DurationDraw {
    /// A duration in [lo, hi] ticks.
    pub fn draw(self, lo: f64, hi: f64, rng: &mut crate::rng::Stream) -> f64 {
        match self {
            DurationDraw::Uniform => lo + rng.uniform() * (hi - lo),
            DurationDraw::RandSoft => {
                let byte = ((rng.uniform() * 256.0) as u32).min(255);
                let span = (hi - lo).round() as u32 + 1;
                lo.round() + f64::from(byte % span)
            }
        }
    }
}

/// A compiled motion machine: robots start in state 0.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionProgram {
    pub draw: DurationDraw,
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

/// The wheel noise of eq 3.1 ([`super::motion`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    /// Mean and standard deviation of each wheel's fixed speed bias, m/s.
    pub bias_mean: f64,
    pub bias_sd: f64,
    /// Standard deviation of the per-step speed factor.
    pub factor_sd: f64,
}

impl Noise {
    /// The noise from the `kilobot { ... }` values, looked up by setting name.
    pub fn from_settings(value: impl Fn(&str) -> f64) -> Noise {
        Noise {
            bias_mean: value("bias_mean"),
            bias_sd: value("bias_sd"),
            factor_sd: value("factor_sd"),
        }
    }
}

impl Default for Noise {
    /// The settings table's defaults (0.015 mm/s and 1.86 mm/s, no per-step factor).
    fn default() -> Self {
        Noise::from_settings(crate::ir::catalogue::kilobot::default_of)
    }
}

impl Setup {
    /// The coarse grids a tracked run records its fields on (see `super::field`).
    pub fn tracked_fields(&self) -> Vec<crate::ir::scene::FieldGrid> {
        self.env
            .fields
            .iter()
            .map(|f| f.tracked_grid(self.width, self.height))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::DurationDraw;
    use crate::rng::Stream;

    /// `rand_soft() % 150 + 1` with an 8-bit rand_soft (thesis ch. 4): whole ticks
    /// in 1..=150, 1-106 each with probability 2/256 and 107-150 with 1/256, so P(<= 106)
    /// = 212/256 = 0.828 where a uniform draw gives 105/149 = 0.705. Both proportions are
    /// checked within 4 standard errors (n = 40,000: about 0.008), and the per-tick
    /// frequencies by a chi-square test (149 degrees of freedom; 99.9 % point 205).
    #[test]
    fn rand_soft_durations_follow_the_kilobot_code() {
        let n = 40_000;
        let mut rng = Stream::new(11, 0, 0);
        let mut counts = [0u32; 151];
        for _ in 0..n {
            let d = DurationDraw::RandSoft.draw(1.0, 150.0, &mut rng);
            assert_eq!(d, d.round(), "whole ticks");
            assert!((1.0..=150.0).contains(&d), "{d}");
            counts[d as usize] += 1;
        }
        let short: u32 = counts[1..=106].iter().sum();
        let p = f64::from(short) / n as f64;
        let se = (0.828 * 0.172 / n as f64).sqrt();
        assert!(
            (p - 212.0 / 256.0).abs() < 4.0 * se,
            "P(<= 106 ticks) = {p}"
        );
        let chi2: f64 = (1..=150)
            .map(|k| {
                let expected = n as f64 * if k <= 106 { 2.0 } else { 1.0 } / 256.0;
                (f64::from(counts[k]) - expected).powi(2) / expected
            })
            .sum();
        assert!(chi2 < 205.0, "chi-square {chi2}");
        let mut uniform = 0;
        for _ in 0..n {
            if DurationDraw::Uniform.draw(1.0, 150.0, &mut rng) <= 106.0 {
                uniform += 1;
            }
        }
        let q = f64::from(uniform) / n as f64;
        assert!(
            (q - 105.0 / 149.0).abs() < 4.0 * se,
            "uniform P(<= 106) = {q}"
        );
    }
}
