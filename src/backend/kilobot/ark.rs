//! The simulated ARK (augmented reality for Kilobots), as the thesis's ch. 4 loop function
//! runs it (thesis ch. 3): each control step, after physics, it reads every robot's
//! tracked origin and LED and may send the robot one message.
//!
//! - **Encounters.** A robot whose origin is strictly inside one or more option sites has
//!   an encounter pending with one of them (chosen uniformly). Leaving does not clear it;
//!   sending the discovery message does. Sites that have not appeared yet are skipped; a
//!   site that has disappeared still gives encounters (the robot learns it has gone).
//! - **Discovery message.** Sent when an encounter is pending and more than the minimum
//!   time between two messages to this robot has passed since its last discovery message.
//! - **GPS message.** Otherwise, when the robot's LED is red (it asks for its position)
//!   and its GPS timer has elapsed: its cell on a `cells` x `cells` grid and its heading in
//!   12-degree steps.
//! - **Rate limit.** The minimum time between two messages to one robot is
//!   max(1 s, N t_msg / 3): three ARK messages share one 9-byte infrared packet, and the
//!   overhead controller sends one packet per t_msg (0.05 s: 60 ARK messages/s shared by
//!   the swarm). With t_msg = 0 the 1 s floor remains, as in the thesis's loop function.

use crate::agents::sites::Sites;
use crate::rng::Stream;

/// A GPS message gives the robot's heading in whole steps of 12 degrees ...
pub const HEADING_STEP_DEGREES: f64 = 12.0;
/// ... coded 0..=29: 30 steps make the circle.
pub const HEADING_CODES: i32 = 30;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ArkMessage {
    /// The robot is on this site.
    Discovery(usize),
    /// GPS cell (column and row from 0) and heading code (0..29, 12-degree steps).
    Gps { column: i32, row: i32, heading: i32 },
}

#[derive(Clone, Debug)]
pub struct Ark {
    min_gap: f64,
    cell: f64,
    pending: Vec<Option<usize>>,
    last_discovery: Vec<f64>,
    last_gps: Vec<f64>,
    in_sites: Vec<usize>,
    /// The sites robots can encounter this step (see [`Ark::see_sites`]): a compact copy,
    /// because every robot is tested against every site every step.
    visible: Vec<VisibleSite>,
}

/// A site that has appeared, as the encounter test reads it.
#[derive(Clone, Copy, Debug)]
struct VisibleSite {
    index: usize,
    x: f64,
    y: f64,
    shape: SiteShape,
}

#[derive(Clone, Copy, Debug)]
enum SiteShape {
    /// The squared radius.
    Disc(f64),
    /// Half width and half height.
    Rectangle(f64, f64),
}

impl VisibleSite {
    /// Strictly inside, as `SiteSpec::contains(dx, dy, true)`.
    fn contains(&self, x: f64, y: f64) -> bool {
        let (dx, dy) = (x - self.x, y - self.y);
        match self.shape {
            SiteShape::Disc(r2) => dx * dx + dy * dy < r2,
            SiteShape::Rectangle(hw, hh) => dx.abs() < hw && dy.abs() < hh,
        }
    }
}

impl Ark {
    pub fn new(robots: usize, message_time: f64, width: f64, cells: u32) -> Ark {
        Ark {
            min_gap: (robots as f64 * message_time / 3.0).max(1.0),
            cell: width / cells as f64,
            pending: vec![None; robots],
            last_discovery: vec![f64::NEG_INFINITY; robots],
            last_gps: vec![f64::NEG_INFINITY; robots],
            in_sites: Vec::new(),
            visible: Vec::new(),
        }
    }

    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// GPS(x) = ceil(x / cell) - 1, as the loop function computes it.
    pub fn cell_of(&self, v: f64) -> i32 {
        (v / self.cell).ceil() as i32 - 1
    }

    /// Take the sites as they are at this step (before the step's [`Ark::message`] calls):
    /// those that have appeared give encounters.
    pub fn see_sites(&mut self, sites: &Sites) {
        self.visible.clear();
        for (index, s) in sites.specs.iter().enumerate() {
            if !sites.visible(index) {
                continue;
            }
            let shape = match s.half {
                Some((hw, hh)) => SiteShape::Rectangle(hw, hh),
                None => SiteShape::Disc(s.radius * s.radius),
            };
            let (x, y) = (s.x, s.y);
            self.visible.push(VisibleSite { index, x, y, shape });
        }
    }

    /// The message (if any) the ARK sends robot `i` at time `t`, with the sites of the
    /// last [`Ark::see_sites`].
    /// `theta` gives the robot's heading, read only for a GPS message.
    pub fn message(
        &mut self,
        i: usize,
        (x, y): (f64, f64),
        theta: impl FnOnce() -> f64,
        led_red: bool,
        t: f64,
        rng: &mut Stream,
    ) -> Option<ArkMessage> {
        self.in_sites.clear();
        for s in &self.visible {
            if s.contains(x, y) {
                self.in_sites.push(s.index);
            }
        }
        if !self.in_sites.is_empty() {
            let pick = (rng.uniform() * self.in_sites.len() as f64) as usize;
            self.pending[i] = Some(self.in_sites[pick.min(self.in_sites.len() - 1)]);
        }
        if let Some(site) = self.pending[i]
            && t - self.last_discovery[i] > self.min_gap
        {
            self.pending[i] = None;
            self.last_discovery[i] = t;
            return Some(ArkMessage::Discovery(site));
        }
        if led_red && t - self.last_gps[i] > self.min_gap {
            self.last_gps[i] = t;
            let degrees = theta().to_degrees().rem_euclid(360.0);
            return Some(ArkMessage::Gps {
                column: self.cell_of(x),
                row: self.cell_of(y),
                heading: ((degrees / HEADING_STEP_DEGREES) as i32).min(HEADING_CODES - 1),
            });
        }
        None
    }
}
