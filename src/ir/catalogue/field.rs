//! The keys of a `field NAME { key = value, ... }` entry (a scalar grid field over the
//! arena, thesis eq 6.1): unit, default (the thesis's pheromone) and valid range. The
//! checker reads it for unknown keys and units, lowering for defaults and ranges. `border`
//! is not a number: its values are [`BORDERS`].

use super::Setting;
use super::kilobot::PER_METRE;
use crate::units::Dim;

pub const SETTINGS: &[Setting] = &[
    Setting {
        name: "cells",
        dim: PER_METRE,
        default: 150.0,
        min: 1.0,
        max: 10000.0,
        integer: false,
        what: "cells per metre (150 /m: 6.67 mm cells, the thesis's ARK)",
    },
    Setting {
        name: "period",
        dim: Dim::TIME,
        default: 0.5,
        min: 0.1,
        max: 3600.0,
        integer: false,
        what: "update period dt, a whole number of 0.1 s control steps (0.5 s: the thesis; 1 s: its simulated ARK)",
    },
    Setting {
        name: "evaporation",
        dim: Dim::RATE,
        default: 0.1,
        min: 0.0,
        max: 1000.0,
        integer: false,
        what: "evaporation rate eps in half-lives per second: each update multiplies a cell by 0.5^(eps dt)",
    },
    Setting {
        name: "diffusion",
        dim: Dim::RATE,
        default: 0.02,
        min: 0.0,
        max: 1000.0,
        integer: false,
        what: "lattice diffusion rate gamma: each update moves gamma dt of a cell to each of its 4 neighbours (stable when 4 gamma dt <= 1)",
    },
    Setting {
        name: "threshold",
        dim: Dim::NONE,
        default: 0.5,
        min: 0.0,
        max: 1e300,
        integer: false,
        what: "after an update, a cell below this becomes 0 (0: never)",
    },
    Setting {
        name: "cap",
        dim: Dim::NONE,
        default: 0.0,
        min: 0.0,
        max: 1e300,
        integer: false,
        what: "the largest value a cell may hold, at deposits and updates (0: no cap)",
    },
];

/// The values of `border = ...`: `frozen` (the outermost cells never change, the thesis's
/// code; the default) or `closed` (no flux across the edge).
pub const BORDERS: &[&str] = &["frozen", "closed"];

/// The key that takes a name, not a number.
pub const BORDER_KEY: &str = "border";
