//! The robot inputs of the kilobot back-end (the rows of `ir::catalogue::kilobot::INPUTS`):
//! what each one reads and when it is written. The world inputs (`site`, `site_quality`)
//! are written by the simulation before every control step, from the tracked origin as
//! the ARK sees it after physics; the clocks (`kilo_ticks`, `ticks_in_state`,
//! `time_in_state`) by the robot itself whenever it evaluates something, so a state
//! entered in this step reads 0; the ARK-cycle inputs (`ark_type` .. `led_blue`, thesis
//! ch. 6) are copied, at the same time as the world inputs, from the buffer the last ARK
//! cycle sensed for the robot (`super::sense::sense`, kept in `super::env::Env`).
//! May import: foundation, `ir`, `agents`, this back-end.

use super::motion::Pose;
use crate::agents::sites::Sites;
use crate::ir::catalogue::kilobot::{ARK_INPUTS_FROM, INPUTS};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sensor {
    /// 1 + the number of the first visible site the origin is strictly inside, else 0.
    Site,
    /// That site's quality (0 outside).
    SiteQuality,
    KiloTicks,
    TicksInState,
    TimeInState,
    /// Position k of the ARK cycle's buffer (`catalogue::kilobot::input`).
    Ark(usize),
}

impl Sensor {
    /// The sensor behind a catalogue input.
    pub fn named(name: &str) -> Option<Sensor> {
        Some(match name {
            "site" => Sensor::Site,
            "site_quality" => Sensor::SiteQuality,
            "kilo_ticks" => Sensor::KiloTicks,
            "ticks_in_state" => Sensor::TicksInState,
            "time_in_state" => Sensor::TimeInState,
            _ => {
                let k = INPUTS.iter().position(|i| i.name == name)?;
                Sensor::Ark(k.checked_sub(ARK_INPUTS_FROM)?)
            }
        })
    }

    /// The robot's clock (and entry time: ticks, s) makes its value.
    pub fn clock(self, ticks: f64, t: f64, entered: (f64, f64)) -> Option<f64> {
        match self {
            Sensor::KiloTicks => Some(ticks),
            Sensor::TicksInState => Some(ticks - entered.0),
            Sensor::TimeInState => Some(t - entered.1),
            Sensor::Site | Sensor::SiteQuality | Sensor::Ark(_) => None,
        }
    }
}

/// Writes the world inputs of one robot at `pose`, the ARK-cycle ones from `ark` (the
/// buffer its last ARK cycle sensed; empty before the first or in a world without one,
/// which reads 0); the clock slots are left as they are.
pub fn world_inputs(
    sensors: &[Sensor],
    (pose, ark): (Pose, &[f64]),
    sites: &Sites,
    inputs: &mut [f64],
) {
    let inside = || {
        (0..sites.specs.len()).find(|&k| {
            let s = &sites.specs[k];
            sites.visible(k) && !sites.gone(k) && s.contains(pose.x - s.x, pose.y - s.y, true)
        })
    };
    let mut site = None;
    for (slot, sensor) in inputs.iter_mut().zip(sensors) {
        match sensor {
            Sensor::Site => {
                *slot = site
                    .get_or_insert_with(inside)
                    .map_or(0.0, |k| k as f64 + 1.0)
            }
            Sensor::SiteQuality => {
                *slot = site
                    .get_or_insert_with(inside)
                    .map_or(0.0, |k| sites.specs[k].quality)
            }
            Sensor::Ark(k) => *slot = ark.get(*k).copied().unwrap_or(0.0),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Sensor;

    /// Every input the catalogue lists for kilobot behaviours has a sensor here.
    #[test]
    fn every_catalogue_input_has_a_sensor() {
        for i in crate::ir::catalogue::kilobot::INPUTS {
            assert!(Sensor::named(i.name).is_some(), "{}", i.name);
        }
    }

    /// The ARK-cycle rows start at `ARK_INPUTS_FROM` in the order of the buffer
    /// `sense::sense` fills.
    #[test]
    fn ark_inputs_follow_the_buffer_positions() {
        use crate::ir::catalogue::kilobot::input;
        assert_eq!(
            Sensor::named("ark_type"),
            Some(Sensor::Ark(input::ARK_TYPE))
        );
        assert_eq!(Sensor::named("area"), Some(Sensor::Ark(input::AREA)));
        assert_eq!(
            Sensor::named("pheromone_sectors"),
            Some(Sensor::Ark(input::PHEROMONE_SECTORS))
        );
        assert_eq!(
            Sensor::named("led_blue"),
            Some(Sensor::Ark(input::LED_RED + 2))
        );
        assert_eq!(Sensor::named("nothing"), None);
    }
}

#[cfg(test)]
mod placed {
    use super::{Sensor, world_inputs};
    use crate::agents::sites::Sites;
    use crate::backend::kilobot::motion::Pose;
    use crate::ir::sites::SiteSpec;

    fn disc(name: &str, x: f64, quality: f64) -> SiteSpec {
        SiteSpec {
            name: name.to_string(),
            index: vec![],
            x,
            y: 0.5,
            random: false,
            radius: 0.125,
            half: None,
            quality,
        }
    }

    /// A robot's origin strictly inside the second site reads `site` 2 and its quality; on
    /// the rim (distance = radius) and outside, 0; clock slots are left alone.
    #[test]
    fn the_site_inputs_read_the_site_under_the_origin() {
        let sites = Sites::new(vec![disc("a", 0.25, 3.0), disc("b", 0.75, 7.0)], &[]);
        let sensors = [Sensor::Site, Sensor::SiteQuality, Sensor::KiloTicks];
        let read = |x: f64| {
            let mut inputs = [0.0, 0.0, 42.0];
            let pose = Pose {
                x,
                y: 0.5,
                theta: 0.0,
            };
            world_inputs(&sensors, (pose, &[]), &sites, &mut inputs);
            inputs
        };
        assert_eq!(read(0.8), [2.0, 7.0, 42.0]);
        assert_eq!(read(0.25), [1.0, 3.0, 42.0]);
        assert_eq!(read(0.875), [0.0, 0.0, 42.0], "on the rim");
        assert_eq!(read(0.5), [0.0, 0.0, 42.0]);
    }
}
