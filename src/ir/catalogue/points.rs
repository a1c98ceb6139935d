//! The `points { name = value, ... }` settings of an experiment on the points back-end
//! (DeMaMAS defaults, thesis ch. 5), with units, defaults and valid ranges; the
//! same table shape as the kilobot one.

use super::Setting;
use crate::units::Dim;

pub const SETTINGS: &[Setting] = &[
    Setting {
        name: "torus",
        dim: Dim::NONE,
        default: 1.0,
        min: 0.0,
        max: 1.0,
        integer: true,
        what: "1: the arena is periodic (a torus); 0: agents reflect off its walls",
    },
    Setting {
        name: "step_length",
        dim: Dim::LENGTH,
        default: 0.005,
        min: 0.0,
        max: 1.0,
        integer: false,
        what: "distance an agent moves per step",
    },
    Setting {
        name: "straight_steps",
        dim: Dim::NONE,
        default: 20.0,
        min: 1.0,
        max: 1e9,
        integer: true,
        what: "steps between two random headings",
    },
    Setting {
        name: "comm_radius",
        dim: Dim::LENGTH,
        default: 0.1,
        min: 0.0,
        max: 100.0,
        integer: false,
        what: "communication radius C_r: agents hear neighbours within it",
    },
    Setting {
        name: "latent_hears_higher_index",
        dim: Dim::NONE,
        default: 0.0,
        min: 0.0,
        max: 1.0,
        integer: true,
        what: "1: an agent going to resample hears only neighbours of higher index (DeMaMAS's pair-loop quirk, which the thesis's results depend on); 0: all neighbours",
    },
];

pub fn find(name: &str) -> Option<&'static Setting> {
    SETTINGS.iter().find(|s| s.name == name)
}
