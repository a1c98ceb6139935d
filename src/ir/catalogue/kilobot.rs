//! The `kilobot { name = value, ... }` settings of an experiment: every physical and ARK
//! parameter a scenario may change, with its unit, default and valid range. The checker
//! uses the table for unknown names and units, lowering for defaults and ranges, and the
//! back-end's `Default`s ([`default_of`]) for its physics, drive and noise.

use super::{Input, Setting};
use crate::units::Dim;

const SPEED: Dim = Dim {
    time: -1,
    length: 1,
};

/// `msd`: the robots' mean squared displacement from t = 0 (m^2), always recorded.
pub const RECORDS: &[(&str, Dim)] = &[("msd", Dim { time: 0, length: 2 })];

/// The per-robot inputs a kilobot behaviour may read (see `backend::kilobot::sensors`, which
/// computes each): the site the robot's origin is in and its quality, as the ARK tracks
/// it every control step, and the robot's own clocks.
pub const INPUTS: &[Input] = &[
    Input {
        name: "site",
        dim: Dim::NONE,
        what: "the site the robot's origin is strictly inside: its number in declaration order, from 1 (0 outside every site); the first such site when sites overlap",
    },
    Input {
        name: "site_quality",
        dim: Dim::NONE,
        what: "the quality of the site the robot is in (0 outside every site)",
    },
    Input {
        name: "kilo_ticks",
        dim: Dim::NONE,
        what: "the robot's clock in Kilobot ticks (31 per second, accumulated fractionally: 3.1 per 0.1 s control step)",
    },
    Input {
        name: "ticks_in_state",
        dim: Dim::NONE,
        what: "Kilobot ticks since the robot entered its current state",
    },
    Input {
        name: "time_in_state",
        dim: Dim::TIME,
        what: "the time since the robot entered its current state (control-step resolution, 0.1 s)",
    },
];

pub const SETTINGS: &[Setting] = &[
    Setting {
        name: "friction",
        dim: Dim::NONE,
        default: 0.7,
        min: 0.0,
        max: 10.0,
        integer: false,
        what: "friction coefficient of a robot (contacts multiply the two coefficients)",
    },
    Setting {
        name: "wall_friction",
        dim: Dim::NONE,
        default: 0.1,
        min: 0.0,
        max: 10.0,
        integer: false,
        what: "friction coefficient of a wall",
    },
    Setting {
        name: "substeps",
        dim: Dim::NONE,
        default: 2.0,
        min: 1.0,
        max: 100.0,
        integer: true,
        what: "physics sub-steps per 0.1 s control step",
    },
    Setting {
        name: "solver_iterations",
        dim: Dim::NONE,
        default: 4.0,
        min: 1.0,
        max: 64.0,
        integer: true,
        what: "rapier solver iterations per physics sub-step",
    },
    Setting {
        name: "speed",
        dim: SPEED,
        default: 0.01,
        min: 0.0,
        max: 0.1,
        integer: false,
        what: "forward speed of both wheels (1 cm/s, the thesis's calibration)",
    },
    Setting {
        name: "turn_rate",
        dim: Dim::RATE,
        default: std::f64::consts::FRAC_PI_4,
        min: 0.0,
        max: 10.0,
        integer: false,
        what: "one-wheel turning rate, radians per second (0.785 /s = 45 degrees per second); navigation times its turns at 45 degrees per second whatever this is, as the thesis's code does",
    },
    Setting {
        name: "bias_mean",
        dim: SPEED,
        default: 0.000_015,
        min: -0.01,
        max: 0.01,
        integer: false,
        what: "mean of the per-wheel speed bias b (eq 3.1)",
    },
    Setting {
        name: "bias_sd",
        dim: SPEED,
        default: 0.001_86,
        min: 0.0,
        max: 0.01,
        integer: false,
        what: "standard deviation of the per-wheel speed bias b (eq 3.1)",
    },
    Setting {
        name: "factor_sd",
        dim: Dim::NONE,
        default: 0.0,
        min: 0.0,
        max: 1.0,
        integer: false,
        what: "standard deviation of the per-step speed factor f ~ N(1, sd) (eq 3.1)",
    },
    Setting {
        name: "ir_range",
        dim: Dim::LENGTH,
        default: 0.1,
        min: 0.0,
        max: 1.0,
        integer: false,
        what: "infrared communication range (origin to origin, strict)",
    },
    Setting {
        name: "ir_drop",
        dim: Dim::NONE,
        default: 0.0,
        min: 0.0,
        max: 1.0,
        integer: false,
        what: "probability that a receiver in range misses a sent message",
    },
    Setting {
        name: "ark_message_time",
        dim: Dim::TIME,
        default: 0.05,
        min: 0.0,
        max: 10.0,
        integer: false,
        what: "ARK time per message (0.05 s = 60 messages/s shared by the swarm; 0 = unlimited)",
    },
    Setting {
        name: "probability_quantum",
        dim: Dim::NONE,
        default: 0.0,
        min: 0.0,
        max: 0.1,
        integer: false,
        what: "draw robot probabilities as the thesis's C code does: P -> min(1, (floor(P / q) + 1) q) for P > 0 (q = 1e-4 in ch. 4; 0 = exact)",
    },
    Setting {
        name: "rand_soft",
        dim: Dim::NONE,
        default: 0.0,
        min: 0.0,
        max: 1.0,
        integer: true,
        what: "1: draw random motion durations as the Kilobot code does, lo + rand_soft() % (hi - lo + 1) whole ticks with an 8-bit rand_soft (for 1..150 ticks, 1-106 are twice as likely as 107-150); 0: uniform in [lo, hi]",
    },
    Setting {
        name: "gps_cells",
        dim: Dim::NONE,
        default: 32.0,
        min: 1.0,
        max: 1024.0,
        integer: true,
        what: "ARK GPS grid cells along each side of the arena",
    },
];

pub fn find(name: &str) -> Option<&'static Setting> {
    SETTINGS.iter().find(|s| s.name == name)
}

/// The default of the setting called `name`: the back-end's defaults are read from here, so
/// each has this one home. Panics on a name the table does not have (a programming error).
pub fn default_of(name: &str) -> f64 {
    match find(name) {
        Some(s) => s.default,
        None => panic!("`{name}` is not a kilobot setting"),
    }
}
