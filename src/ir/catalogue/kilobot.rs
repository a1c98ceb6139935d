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

/// Cells per metre.
pub const PER_METRE: Dim = Dim {
    time: 0,
    length: -1,
};

/// `msd`: the robots' mean squared displacement from t = 0 (m^2), always recorded.
pub const RECORDS: &[(&str, Dim)] = &[("msd", Dim { time: 0, length: 2 })];

/// The columns a world with `items` records (plain numbers): items collected per source
/// (`collected[j]`, cumulative), robots per path (`on_path[k]`) and the best delivered
/// quality; whether each is indexed.
pub const ITEM_RECORDS: &[(&str, bool)] = &[
    ("collected", true),
    ("on_path", true),
    ("best_quality", false),
];

/// Whether a world with `items` records the column `name` (indexed or not).
pub fn item_record(name: &str, indexed: bool) -> bool {
    ITEM_RECORDS.iter().any(|&(n, i)| n == name && i == indexed)
}

/// The series a run with `items` records per source (`collected[j]`, cumulative; the
/// plots' `collection_rate[j]`, derived from it by `swarm plot`), per path (`on_path[k]`)
/// and the best quality delivered, with the unit a plot labels them in.
pub const ITEM_SERIES: &[(&str, &str)] = &[
    ("collected", "items"),
    ("collection_rate", "items/min"),
    ("on_path", "robots"),
    ("best_quality", ""),
];

/// The per-robot inputs a kilobot behaviour may read (see `backend::kilobot::sensors`, which
/// computes each): the site the robot's origin is in and its quality, as the ARK tracks
/// it every control step, the robot's own clocks, then (from [`ARK_INPUTS_FROM`]) the
/// ARK's ch. 6 virtual sensors, written every ARK cycle.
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
    // From here on (`ARK_INPUTS_FROM`): the ARK's virtual sensors as a robot reads them
    // (thesis ch. 6, as its simulated ARK computes them), rewritten every ARK cycle
    // (`ark_period`) from the tracked pose by `backend::kilobot::sense::sense`, in this order (positions
    // in `input`). Angles are in the robot's frame, counter-clockwise; sector bits are
    // bit 0 = [-90, -45) degrees (right) .. bit 3 = [45, 90) (left), so a mask is 0..15.
    Input {
        name: "ark_type",
        dim: Dim::NONE,
        what: "the type of this cycle's ARK message by the priority depot > wall > source > pheromone: 0 pheromone (or nothing), 1 depot, 2 source, 3 wall (the AA bits of the thesis's message)",
    },
    Input {
        name: "ark_value",
        dim: Dim::NONE,
        what: "the message's 4-bit value: the sector mask (pheromone, wall), the swarm's best delivered quality (depot) or the source's quality (source)",
    },
    Input {
        name: "depot_direction",
        dim: Dim::NONE,
        what: "direction of the depot, round(angle / 45 degrees) mod 8, counter-clockwise from the heading (0: ahead, 2: left, 4: behind)",
    },
    Input {
        name: "area",
        dim: Dim::NONE,
        what: "the area the robot's origin is in (within its radius): 0 the depot, j the source j, -1 none",
    },
    Input {
        name: "area_quality",
        dim: Dim::NONE,
        what: "the quality of that area (0 when in none)",
    },
    Input {
        name: "carrying",
        dim: Dim::NONE,
        what: "the source the ARK's item of this robot comes from (0: it carries none)",
    },
    Input {
        name: "pheromone_sectors",
        dim: Dim::NONE,
        what: "4-bit mask of the front sectors where a cell of the sensed field (the first `field`) in the antenna window is > 0, own cell skipped",
    },
    Input {
        name: "wall_sectors",
        dim: Dim::NONE,
        what: "4-bit mask of the front sectors where a cell of the wall raster in the wall window is a wall, own cell skipped",
    },
    Input {
        name: "best_quality",
        dim: Dim::NONE,
        what: "the best quality of an item delivered to the depot so far (the ARK's Q_max)",
    },
    Input {
        name: "led_red",
        dim: Dim::NONE,
        what: "the red channel (0..3) of the robot's LED as the ARK sees it",
    },
    Input {
        name: "led_green",
        dim: Dim::NONE,
        what: "the green channel (0..3) of the robot's LED",
    },
    Input {
        name: "led_blue",
        dim: Dim::NONE,
        what: "the blue channel (0..3) of the robot's LED",
    },
];

/// The position in [`INPUTS`] of the first ARK-cycle input (`ark_type`).
pub const ARK_INPUTS_FROM: usize = 5;
/// How many ARK-cycle inputs there are (the length of the buffer `sense::sense` fills).
pub const ARK_INPUTS: usize = INPUTS.len() - ARK_INPUTS_FROM;

/// Positions of the ARK-cycle inputs in the buffer `sense::sense` fills (row
/// `ARK_INPUTS_FROM + k` of [`INPUTS`]).
pub mod input {
    pub const ARK_TYPE: usize = 0;
    pub const ARK_VALUE: usize = 1;
    pub const DEPOT_DIRECTION: usize = 2;
    pub const AREA: usize = 3;
    pub const AREA_QUALITY: usize = 4;
    pub const CARRYING: usize = 5;
    pub const PHEROMONE_SECTORS: usize = 6;
    pub const WALL_SECTORS: usize = 7;
    pub const BEST_QUALITY: usize = 8;
    pub const LED_RED: usize = 9;
}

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
        default: 1.0,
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
        name: "collisions",
        dim: Dim::NONE,
        default: 1.0,
        min: 0.0,
        max: 1.0,
        integer: true,
        what: "1: robots collide with each other; 0: they pass through each other and still collide with walls (thesis Fig 6.9)",
    },
    Setting {
        name: "ark_period",
        dim: Dim::TIME,
        default: 0.2,
        min: 0.1,
        max: 60.0,
        integer: false,
        what: "period of the ARK's sensing cycle (inputs, `deposit ... while`, items), a whole number of 0.1 s control steps (0.2 s: the thesis's simulated ARK)",
    },
    Setting {
        name: "wall_cells",
        dim: PER_METRE,
        default: 1000.0,
        min: 1.0,
        max: 10000.0,
        integer: false,
        what: "cells per metre of the wall raster the wall sensor reads",
    },
    Setting {
        name: "wall_inflation",
        dim: Dim::LENGTH,
        default: 0.01,
        min: 0.0,
        max: 1.0,
        integer: false,
        what: "how far beyond a `box` the wall raster marks cells as wall",
    },
    Setting {
        name: "wall_window",
        dim: Dim::NONE,
        default: 30.0,
        min: 1.0,
        max: 200.0,
        integer: true,
        what: "the wall sensor reads the square of wall-raster cells -k..k around the robot's cell",
    },
    Setting {
        name: "antenna_from",
        dim: Dim::NONE,
        default: -5.0,
        min: -50.0,
        max: 0.0,
        integer: true,
        what: "the pheromone sensor reads the field cells from this offset ...",
    },
    Setting {
        name: "antenna_to",
        dim: Dim::NONE,
        default: 4.0,
        min: 0.0,
        max: 50.0,
        integer: true,
        what: "... to this one, in both directions around the robot's cell (-5..4: the thesis's code)",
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
