//! The robot inputs of the kilobot back-end (the rows of `ir::catalogue::kilobot::INPUTS`):
//! what each one reads and when it is written. The world inputs (`site`, `site_quality`)
//! are written by the simulation before every control step, from the tracked origin as
//! the ARK sees it after physics; the clocks (`kilo_ticks`, `ticks_in_state`,
//! `time_in_state`) by the robot itself whenever it evaluates something, so a state
//! entered in this step reads 0.
//! May import: foundation, `ir`, `agents`, this back-end.

use super::motion::Pose;
use crate::agents::sites::Sites;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sensor {
    /// 1 + the number of the first visible site the origin is strictly inside, else 0.
    Site,
    /// That site's quality (0 outside).
    SiteQuality,
    KiloTicks,
    TicksInState,
    TimeInState,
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
            _ => return None,
        })
    }

    /// The robot's clock (and entry time: ticks, s) makes its value.
    pub fn clock(self, ticks: f64, t: f64, entered: (f64, f64)) -> Option<f64> {
        match self {
            Sensor::KiloTicks => Some(ticks),
            Sensor::TicksInState => Some(ticks - entered.0),
            Sensor::TimeInState => Some(t - entered.1),
            Sensor::Site | Sensor::SiteQuality => None,
        }
    }
}

/// Writes the world inputs of one robot at `pose`; the clock slots are left as they are.
pub fn world_inputs(sensors: &[Sensor], pose: Pose, sites: &Sites, inputs: &mut [f64]) {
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
            world_inputs(&sensors, pose, &sites, &mut inputs);
            inputs
        };
        assert_eq!(read(0.8), [2.0, 7.0, 42.0]);
        assert_eq!(read(0.25), [1.0, 3.0, 42.0]);
        assert_eq!(read(0.875), [0.0, 0.0, 42.0], "on the rim");
        assert_eq!(read(0.5), [0.0, 0.0, 42.0]);
    }
}
