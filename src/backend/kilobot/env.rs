//! The kilobot world's stigmergy parts (thesis ch. 6): fields, deposits, the wall raster,
//! areas with the ARK-side items and their counters. [`EnvSpec`] is what lowering makes of
//! `field`, `deposit`, `box` and `items`; [`Env`] is one run's state.
//!
//! The ARK cycle (every `ark_period`, run by `sim`), for each robot in order:
//! 1. **items**: a robot whose origin is in a source while it carries nothing picks an
//!    item of it (whatever its own state: the thesis's simulated ARK); one in the depot
//!    with an item delivers it: `collected[j]` grows and the best delivered quality
//!    (Q_max) rises to the item's quality if that is higher;
//! 2. **inputs**: [`super::sense::sense`] writes the robot's sensor values into its ARK
//!    buffer here ([`Env::ark_inputs`]), which `super::sensors::world_inputs` copies into
//!    the robot's input slots (the ones its program reads) now and at every control step;
//! 3. **deposits** `while`: each one whose condition holds over the robot's fresh inputs
//!    and memory adds its amount to the field cell under the origin.
//!
//! A `deposit ... on T` adds its amount each time the robot takes transition T (after its
//! step). Each field updates every `period` (before the ARK cycle of that step).

use super::field::{Field, FieldSpec};
use super::motion::Pose;
use super::raster::{Raster, WallBox};
use super::sense::Window;
use crate::agents::sites::Sites;
use crate::ast::PathRule;
use crate::ir::Ex;
use crate::ir::catalogue::kilobot::ARK_INPUTS;

/// When a deposit happens.
#[derive(Clone, Debug, PartialEq)]
pub enum DepositWhen {
    /// Every ARK cycle while this holds over the robot's context.
    While(Ex),
    /// Each time the robot takes one of these rules.
    On(Vec<u32>),
}

#[derive(Clone, Debug, PartialEq)]
pub struct DepositSpec {
    pub field: usize,
    pub amount: f64,
    pub when: DepositWhen,
}

/// `items from source to depot`: site indices.
#[derive(Clone, Debug, PartialEq)]
pub struct ItemsSpec {
    pub depot: usize,
    /// (site, id): source j is the site whose first index is j.
    pub sources: Vec<(usize, i64)>,
    /// Robots-per-path counters: the rule and who counts (over the robot's context).
    pub paths: Option<(PathRule, Ex)>,
}

/// The wall raster's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RasterSpec {
    pub cells_per_metre: f64,
    pub inflation: f64,
}

#[derive(Clone, Debug, PartialEq, Default)]
pub struct EnvSpec {
    pub fields: Vec<FieldSpec>,
    pub deposits: Vec<DepositSpec>,
    /// Wall boxes (`box`), beside the straight walls.
    pub boxes: Vec<WallBox>,
    /// Every box the wall raster holds: the arena's walls, the `wall`s and the `box`es.
    pub raster_boxes: Vec<WallBox>,
    pub raster: Option<RasterSpec>,
    pub items: Option<ItemsSpec>,
    /// Control steps per ARK cycle (2: 0.2 s).
    pub ark_steps: u64,
    /// Control steps per update, per field.
    pub field_steps: Vec<u64>,
    pub antenna: Option<Window>,
    pub wall_window: Option<Window>,
    /// Whether the ARK cycle runs at all (a ch. 6 entry, or a behaviour reading inputs).
    pub active: bool,
}

impl EnvSpec {
    /// The columns the back-end fills: `collected[j]` per source, `on_path[k]` per path,
    /// and `best_quality`.
    pub fn columns(&self, site_names: &[String]) -> Vec<(String, Column)> {
        let Some(items) = &self.items else {
            return vec![];
        };
        let mut out = vec![];
        for (k, (site, _)) in items.sources.iter().enumerate() {
            let index = site_names[*site]
                .find('[')
                .map_or("", |p| &site_names[*site][p..]);
            out.push((format!("collected{index}"), Column::Collected(k)));
        }
        let paths = match &items.paths {
            Some((PathRule::Angle, _)) => items.sources.len(),
            Some((PathRule::Side, _)) => 2,
            None => 0,
        };
        for k in 0..paths {
            out.push((format!("on_path[{}]", k + 1), Column::OnPath(k)));
        }
        out.push(("best_quality".to_string(), Column::BestQuality));
        out
    }
}

/// A column the back-end fills.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Column {
    /// The mean squared displacement (`msd`).
    Msd,
    Collected(usize),
    OnPath(usize),
    BestQuality,
}

/// A circular (or rectangular) area of the items world: centre, shape and id.
#[derive(Clone, Debug)]
struct Area {
    site: usize,
    id: i64,
}

#[derive(Clone, Debug)]
pub struct Env {
    pub fields: Vec<Field>,
    pub raster: Option<Raster>,
    pub antenna: Window,
    pub wall_window: Window,
    areas: Vec<Area>,
    /// Per area: centre, site spec (current quality) from the run's sites.
    site_state: Vec<crate::ir::sites::SiteSpec>,
    carrying: Vec<f64>,
    collected: Vec<u64>,
    best: f64,
    /// Per robot, the ARK-cycle inputs its last cycle sensed ([`ARK_INPUTS`] each, in the
    /// order of `catalogue::kilobot::input`).
    sensed: Vec<f64>,
}

impl Env {
    pub fn new(spec: &EnvSpec, width: f64, height: f64, robots: usize, sites: &Sites) -> Env {
        let fields = spec
            .fields
            .iter()
            .map(|f| Field::new(f.clone(), width, height))
            .collect();
        let raster = spec.raster.map(|r| {
            Raster::new(
                width,
                height,
                r.cells_per_metre,
                &spec.raster_boxes,
                r.inflation,
            )
        });
        let mut areas = vec![];
        let mut sources = 0;
        if let Some(items) = &spec.items {
            areas.push(Area {
                site: items.depot,
                id: 0,
            });
            areas.extend(items.sources.iter().map(|&(site, id)| Area { site, id }));
            sources = items.sources.len();
        }
        let none = Window { from: 0, to: 0 };
        Env {
            fields,
            raster,
            antenna: spec.antenna.unwrap_or(none),
            wall_window: spec.wall_window.unwrap_or(none),
            areas,
            site_state: sites.specs.clone(),
            carrying: vec![0.0; robots],
            collected: vec![0; sources],
            best: 0.0,
            sensed: vec![0.0; robots * ARK_INPUTS],
        }
    }

    /// Robot i's ARK-cycle inputs as its last cycle sensed them (0 before the first).
    pub fn ark_inputs(&self, i: usize) -> &[f64] {
        &self.sensed[i * ARK_INPUTS..(i + 1) * ARK_INPUTS]
    }

    /// Senses robot i's ARK-cycle inputs at `pose` with LED `led` (see
    /// [`super::sense::sense`]).
    pub fn sense(&mut self, i: usize, pose: Pose, led: [u8; 3]) {
        let mut buffer = [0.0; ARK_INPUTS];
        super::sense::sense(self, i, pose, led, &mut buffer);
        self.sensed[i * ARK_INPUTS..(i + 1) * ARK_INPUTS].copy_from_slice(&buffer);
    }

    /// The field the pheromone sensor reads (the first declared).
    pub fn sensed_field(&self) -> Option<&Field> {
        self.fields.first()
    }

    pub fn depot_centre(&self) -> Option<(f64, f64)> {
        let depot = self.areas.first()?;
        let s = &self.site_state[depot.site];
        Some((s.x, s.y))
    }

    /// The first area (depot, then the sources) containing point p (on the boundary
    /// counts as inside), as (id, quality); (-1, 0) in none.
    pub fn area_at(&self, (x, y): (f64, f64)) -> (i64, f64) {
        for a in &self.areas {
            let s = &self.site_state[a.site];
            if s.contains(x - s.x, y - s.y, false) {
                return (a.id, s.quality);
            }
        }
        (-1, 0.0)
    }

    pub fn carrying(&self, i: usize) -> f64 {
        self.carrying[i]
    }

    pub fn best_quality(&self) -> f64 {
        self.best
    }

    pub fn collected(&self, k: usize) -> u64 {
        self.collected[k]
    }

    /// The sites as they are now (timed quality changes).
    pub fn refresh_sites(&mut self, sites: &Sites) {
        self.site_state.clone_from(&sites.specs);
    }

    /// Step 1 of the ARK cycle for robot i at `pose`: pick up or deliver.
    pub fn items(&mut self, i: usize, pose: Pose) {
        let (area, _) = self.area_at((pose.x, pose.y));
        if area > 0 && self.carrying[i] == 0.0 {
            self.carrying[i] = area as f64;
        } else if area == 0 && self.carrying[i] > 0.0 {
            let id = self.carrying[i] as i64;
            if let Some(k) = self.areas[1..].iter().position(|a| a.id == id) {
                self.collected[k] += 1;
                self.best = self
                    .best
                    .max(self.site_state[self.areas[1 + k].site].quality);
            }
            self.carrying[i] = 0.0;
        }
    }

    /// Add `amount` to field f under point p.
    pub fn deposit(&mut self, f: usize, (x, y): (f64, f64), amount: f64) {
        self.fields[f].deposit(x, y, amount);
    }

    /// Update the fields due at control step `step`.
    pub fn update_fields(&mut self, spec: &EnvSpec, step: u64) {
        for (f, every) in self.fields.iter_mut().zip(&spec.field_steps) {
            if step.is_multiple_of(*every) {
                f.update();
            }
        }
    }

    /// The path robot i counts on (0-based), if any, by the rule; `counts` says whether
    /// it is a worker by the rule's condition.
    pub fn path_of(&self, rule: PathRule, pose: Pose, counts: bool) -> Option<usize> {
        let (area, _) = self.area_at((pose.x, pose.y));
        let depot = self.depot_centre()?;
        let sources = &self.areas[1..];
        let in_source = sources.iter().position(|a| a.id == area);
        match rule {
            PathRule::Angle => in_source
                .or_else(|| counts.then(|| self.nearest_in_angle(depot, (pose.x, pose.y)))?),
            PathRule::Side => {
                let s = &self.site_state[sources.first()?.site];
                if in_source.is_none() && !counts {
                    return None;
                }
                side_of(depot, (s.x, s.y), (pose.x, pose.y))
            }
        }
    }

    /// The source whose polar angle about the depot is nearest the point's.
    fn nearest_in_angle(&self, depot: (f64, f64), p: (f64, f64)) -> Option<usize> {
        let angle = |q: (f64, f64)| (q.1 - depot.1).atan2(q.0 - depot.0);
        let a = angle(p);
        let gap = |b: f64| {
            let d = (a - b).rem_euclid(std::f64::consts::TAU);
            d.min(std::f64::consts::TAU - d)
        };
        let mut best: Option<(usize, f64)> = None;
        for (k, src) in self.areas[1..].iter().enumerate() {
            let s = &self.site_state[src.site];
            let g = gap(angle((s.x, s.y)));
            if best.is_none_or(|(_, b)| g < b) {
                best = Some((k, g));
            }
        }
        best.map(|(k, _)| k)
    }
}

/// Path 0 (left of the line from the depot to the source, looking at the source) or 1
/// (right), for a point whose projection lies strictly between the two centres.
fn side_of(depot: (f64, f64), source: (f64, f64), p: (f64, f64)) -> Option<usize> {
    let (ux, uy) = (source.0 - depot.0, source.1 - depot.1);
    let (px, py) = (p.0 - depot.0, p.1 - depot.1);
    let along = (px * ux + py * uy) / (ux * ux + uy * uy);
    if along <= 0.0 || along >= 1.0 {
        return None;
    }
    Some(if ux * py - uy * px > 0.0 { 0 } else { 1 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::sites::SiteSpec;

    fn disc(name: &str, index: i64, x: f64, y: f64, quality: f64) -> SiteSpec {
        SiteSpec {
            name: name.into(),
            index: vec![index],
            x,
            y,
            random: false,
            radius: 0.125,
            half: None,
            quality,
        }
    }

    /// A depot at (1, 1) and sources 1 (quality 10) at (1.75, 1) and 2 (quality 4) at
    /// (1, 1.7), all of radius 12.5 cm.
    fn env(paths: Option<(PathRule, Ex)>) -> Env {
        let sites = Sites::new(
            vec![
                disc("depot", 0, 1.0, 1.0, 0.0),
                disc("source[1]", 1, 1.75, 1.0, 10.0),
                disc("source[2]", 2, 1.0, 1.7, 4.0),
            ],
            &[],
        );
        let spec = EnvSpec {
            items: Some(ItemsSpec {
                depot: 0,
                sources: vec![(1, 1), (2, 2)],
                paths,
            }),
            ark_steps: 2,
            active: true,
            ..EnvSpec::default()
        };
        Env::new(&spec, 2.0, 2.0, 2, &sites)
    }

    fn at(x: f64, y: f64) -> Pose {
        Pose { x, y, theta: 0.0 }
    }

    /// Areas are closed discs (on the radius is inside), the depot first.
    #[test]
    fn areas_are_found_by_the_origin_within_their_radius() {
        let e = env(None);
        assert_eq!(e.area_at((1.0, 1.0)), (0, 0.0));
        assert_eq!(e.area_at((1.875, 1.0)), (1, 10.0), "on the edge");
        assert_eq!(e.area_at((1.876, 1.0)), (-1, 0.0));
        assert_eq!(e.area_at((1.0, 1.61)), (2, 4.0));
        assert_eq!(e.area_at((1.4, 1.4)), (-1, 0.0));
    }

    /// One item at a time, picked up on entering a source, delivered in the depot, where
    /// it counts for its source and raises the best delivered quality.
    #[test]
    fn items_are_picked_in_sources_and_counted_in_the_depot() {
        let mut e = env(None);
        e.items(0, at(1.7, 1.0));
        assert_eq!(e.carrying(0), 1.0);
        e.items(0, at(1.0, 1.7));
        assert_eq!(e.carrying(0), 1.0, "carries one item at a time");
        e.items(0, at(1.0, 1.0));
        assert_eq!((e.carrying(0), e.collected(0), e.collected(1)), (0.0, 1, 0));
        assert_eq!(e.best_quality(), 10.0);
        e.items(1, at(1.0, 1.7));
        e.items(1, at(1.05, 1.0));
        assert_eq!(
            (e.collected(1), e.best_quality()),
            (1, 10.0),
            "Q_max never falls"
        );
        e.items(1, at(1.0, 1.0));
        assert_eq!(e.collected(1), 1, "nothing to deliver twice");
    }

    /// By angle: a robot in a source counts for it; a worker elsewhere for the source
    /// nearest in polar angle about the depot; others for none.
    #[test]
    fn paths_by_angle_follow_the_nearest_source_direction() {
        let e = env(Some((PathRule::Angle, Ex::Const(1.0))));
        assert_eq!(e.path_of(PathRule::Angle, at(1.7, 1.05), false), Some(0));
        assert_eq!(e.path_of(PathRule::Angle, at(1.3, 1.1), true), Some(0));
        assert_eq!(e.path_of(PathRule::Angle, at(1.1, 1.3), true), Some(1));
        assert_eq!(e.path_of(PathRule::Angle, at(1.1, 1.3), false), None);
    }

    #[test]
    fn sides_are_left_and_right_of_the_depot_source_line() {
        let (d, s) = ((0.25, 1.0), (1.75, 1.0));
        assert_eq!(side_of(d, s, (1.0, 1.5)), Some(0), "upper");
        assert_eq!(side_of(d, s, (1.0, 0.5)), Some(1), "lower");
        assert_eq!(side_of(d, s, (0.1, 1.5)), None, "behind the depot");
        assert_eq!(side_of(d, s, (1.9, 0.5)), None, "beyond the source");
    }
}
