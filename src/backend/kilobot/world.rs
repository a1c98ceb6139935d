//! The Kilobot rigid-body world on rapier2d (thesis ch. 3): one dynamic disc per robot, the
//! arena's static walls, and the ARGoS way of driving a body.
//!
//! - **Body.** A disc of radius 16.5 mm whose centre sits 9.2 mm ahead of the body origin;
//!   the origin (the axle midpoint) is the body's frame and its centre of mass, as in the
//!   Chipmunk model ARGoS uses. Mass 10 g; moment of inertia m·(½(2R)² + e²), keeping the
//!   ARGoS quirk of passing the diameter where a radius belongs.
//! - **Friction.** Coefficients combine by product, as in Chipmunk: robots carry 0.7 and
//!   walls 0.1 by default, so robot-robot contacts have 0.49 and robot-wall 0.07.
//!   Restitution 0.
//! - **Drive.** ARGoS drags each body behind a kinematic control body through a pivot and a
//!   gear joint whose force and torque are capped at 0.001 N and 0.001 N·m. Here each
//!   sub-step applies the impulse that would bring the body to its commanded velocity,
//!   capped at the same force and torque times the sub-step. A robot therefore needs about
//!   0.1 s to reach 1 cm/s from rest (the ARGoS "full speed one step later"), a turn rate
//!   is reached within a sub-step, and a pushed robot resists with at most 0.001 N.
//! - **Walls.** The arena [0, W] x [0, H] is closed by four 1 cm boxes outside it.
//! - **Steps.** `substeps` rapier steps per 0.1 s control step, each of `solver_iterations`
//!   solver iterations: 2 and 1 by default, the cheapest setting whose Fig 3.8 MSD, disc
//!   overlaps and Fig 4.8 decisions match finer ones within noise (BENCHMARKS.md).
//! - **Free robots.** rapier's step costs by the body, and most robots of a thesis swarm
//!   touch nothing most of the time. At the start of each control step every robot gets a
//!   reach: twice the farthest its disc can move in the step at its current and commanded
//!   speeds, plus 0.5 mm. A robot whose disc no other robot's can reach (centres at least
//!   2 R + its reach + the widest reach apart: a robot at rest can be pushed by the fastest)
//!   and whose reach meets no wall is *free*: its rapier body is disabled and it moves here
//!   exactly as rapier moves a body without contacts (the same capped drive impulses, then
//!   the pose update of rapier's solver iterations; `a_free_robot_moves_as_rapier_moves_it`
//!   checks the poses agree to 1e-9). Every contact goes through rapier. When a reach
//!   exceeds the margin, every robot stays in rapier for the step; [`World::missed_contacts`]
//!   counts free robots ever found touching another robot or a wall (the tests check it
//!   stays 0). The first control step is taken in rapier, which sets a body's mass at its
//!   first step (so the robots stand still in it, as they always have).

use super::grid::Grid;
use super::motion::{AXLE, Pose};
use super::poses::Poses;
use super::raster::{BoxFrame, Raster, WallBox, arena_boxes};
use crate::ir::catalogue::kilobot::default_of;
use rapier2d_f64::geometry::BvhOptimizationStrategy;
use rapier2d_f64::prelude::*;

/// A Kilobot is 33 mm across.
pub const BODY_RADIUS: f64 = 0.0165;
/// The gap placement keeps beyond a body, m: 1 mm, so that no robot starts touching a wall
/// and the fit checks leave a little room.
pub const CLEARANCE: f64 = 0.001;
/// The room one robot claims in lowering's fit checks (the uniform packing density and the
/// outer ring's distance from the walls): its body plus [`CLEARANCE`], 17.5 mm.
pub const PACKING_RADIUS: f64 = BODY_RADIUS + CLEARANCE;
/// Distance from the body origin (axle midpoint) forward to the disc centre.
pub const ECCENTRICITY: f64 = 0.0092;
pub const MASS: f64 = 0.01;
/// The force and torque caps of the ARGoS velocity-control joints.
pub const MAX_FORCE: f64 = 0.001;
pub const MAX_TORQUE: f64 = 0.001;
/// Walls are 1 cm boxes: the arena's lie outside it, internal ones centred on their segment.
pub const WALL_THICKNESS: f64 = 0.01;
/// The largest reach a free robot may have (1 cm, ten times what a disc driving at 1 cm/s
/// covers in a 0.1 s control step): a step in which a disc's reach exceeds it keeps every
/// robot in rapier, and the wall raster marks the band this wide along the walls in which
/// discs are measured against the walls.
pub const ENGAGE_MARGIN: f64 = 0.01;
/// A disc's reach in a control step is this many times the farthest its speeds at the step's
/// start and its commanded ones take it (contacts can push an engaged robot faster than it
/// drives), plus [`ENGAGE_SLACK`]; two robots whose reaches may meet both stay in rapier.
const ENGAGE_SAFETY: f64 = 2.0;
/// Added to each disc's reach, m (0.5 mm: rapier's contact tolerances are 0.05 mm).
const ENGAGE_SLACK: f64 = 0.0005;
/// The finest wall-nearness raster, cells per metre (1 cm cells), and its largest size.
const NEAR_WALL_CELLS_PER_METRE: f64 = 100.0;
const NEAR_WALL_MAX_CELLS: f64 = 4_000_000.0;
/// Up to this many wall boxes (the arena's four included), a disc in a near-wall cell is
/// measured against each; with more, every disc in such a cell stays in rapier.
const MAX_MEASURED_WALLS: usize = 32;

/// A straight wall inside the arena (`wall from (x, y) to (x, y)`), its ends in m: a box
/// [`WALL_THICKNESS`] thick along the segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall {
    pub from: (f64, f64),
    pub to: (f64, f64),
}

impl Wall {
    /// Distance from point `p` to the wall's centre line (the segment).
    pub fn distance_to(&self, (px, py): (f64, f64)) -> f64 {
        let ((x0, y0), (x1, y1)) = (self.from, self.to);
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len2 = dx * dx + dy * dy;
        let s = if len2 > 0.0 {
            (((px - x0) * dx + (py - y0) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (px - x0 - s * dx).hypot(py - y0 - s * dy)
    }
}

/// The physical settings a scenario may change.
#[derive(Clone, Debug, PartialEq)]
pub struct Physics {
    /// Friction coefficient of a robot's shape (combined by product).
    pub robot_friction: f64,
    /// Friction coefficient of a wall's shape.
    pub wall_friction: f64,
    /// Physics sub-steps per 0.1 s control step (default 2: chosen by the Fig 3.8 MSD, see
    /// BENCHMARKS.md).
    pub substeps: u32,
    /// rapier's solver iterations per sub-step.
    pub solver_iterations: u32,
    /// Robots collide with each other (`kilobot { collisions = 0 }`: they pass through
    /// each other and still collide with walls, thesis Fig 6.9).
    pub robot_collisions: bool,
    /// Move robots that nothing can touch outside rapier (see the module docs). Not a
    /// scenario setting: always on in runs; off only to check that it changes nothing.
    pub free_robots: bool,
}

impl Physics {
    /// The physics from the `kilobot { ... }` values, looked up by setting name.
    pub fn from_settings(value: impl Fn(&str) -> f64) -> Physics {
        Physics {
            robot_friction: value("friction"),
            wall_friction: value("wall_friction"),
            substeps: value("substeps") as u32,
            solver_iterations: value("solver_iterations") as u32,
            robot_collisions: value("collisions") == 1.0,
            free_robots: true,
        }
    }
}

impl Default for Physics {
    /// The settings table's defaults.
    fn default() -> Self {
        Physics::from_settings(default_of)
    }
}

/// The moment of inertia ARGoS gives a Kilobot (see the module docs).
pub fn moment_of_inertia() -> f64 {
    let d = 2.0 * BODY_RADIUS;
    MASS * (0.5 * d * d + ECCENTRICITY * ECCENTRICITY)
}

pub struct World {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    params: IntegrationParameters,
    robots: Vec<RigidBodyHandle>,
    substeps: u32,
    /// `Some` while robot i is free (its rapier body disabled), with its motion.
    free: Vec<Option<FreeBody>>,
    /// Which discs are near a wall; `None` for an arena too large to raster (then no robot
    /// is free).
    near_wall: Option<NearWalls>,
    robot_collisions: bool,
    free_robots: bool,
    /// Whether a control step was taken (see [`World::choose_free`]).
    stepped: bool,
    /// Scratch of [`World::step`]: disc centres and which robots must stay in rapier.
    centres: Vec<(f64, f64)>,
    reach: Vec<f64>,
    engaged: Vec<bool>,
    /// The robots in rapier this step, in robot order.
    in_rapier: Vec<u32>,
    grid: Grid,
    /// Free robots found touching something at a step's start (a margin too small for what
    /// happened in the step): zero unless the free-robot bound is wrong; see
    /// [`World::missed_contacts`].
    missed_contacts: u64,
}

/// A free robot's motion (see the module docs): rapier's state of its body, kept here while
/// the body is disabled.
#[derive(Clone, Copy, Debug)]
struct FreeBody {
    translation: Vector,
    rotation: Rotation,
    linvel: Vector,
    angvel: f64,
}

/// The capped drive impulses (linear, angular) that bring a body at `linvel`, `angvel`,
/// heading `rotation`, towards wheel speeds (left, right) within one sub-step, as in
/// [`World::step`]; `max_impulse` and `max_angular` are the caps times the sub-step.
fn drive_impulses(
    rotation: &Rotation,
    linvel: Vector,
    angvel: f64,
    (left, right): (f64, f64),
    max_impulse: f64,
    max_angular: f64,
) -> (Vector, f64) {
    let v = (left + right) / 2.0;
    let omega = (right - left) / AXLE;
    let want = Vector::new(rotation.re, rotation.im) * v;
    let impulse = ((want - linvel) * MASS).clamp_length_max(max_impulse);
    let torque = ((omega - angvel) * moment_of_inertia()).clamp(-max_angular, max_angular);
    (impulse, torque)
}

impl FreeBody {
    /// One sub-step of length `h` as rapier takes it for a body without contacts: the drive
    /// impulses change the velocities at once, then each of the `iterations` solver
    /// iterations moves the pose by `h / iterations`, its rotation linearised and
    /// renormalised (rapier's `integrate_linearized`). The velocities do not change between
    /// iterations, so the iterations are taken at once: `iterations` turns by the complex
    /// number 1 + i dang are one turn by their power (normalising once gives the same
    /// direction), and the translation moves by `linvel h`.
    fn substep(&mut self, wheels: (f64, f64), h: f64, iterations: usize) {
        let (impulse, torque) = drive_impulses(
            &self.rotation,
            self.linvel,
            self.angvel,
            wheels,
            MAX_FORCE * h,
            MAX_TORQUE * h,
        );
        self.linvel += impulse * (1.0 / MASS);
        self.angvel += torque * (1.0 / moment_of_inertia());
        if self.angvel != 0.0 {
            let dang = self.angvel * (h / iterations as f64);
            let (mut re, mut im) = (1.0, 0.0);
            for _ in 0..iterations {
                (re, im) = (re - dang * im, im + dang * re);
            }
            let r = self.rotation;
            self.rotation =
                Rotation::from_cos_sin_unchecked(r.re * re - r.im * im, r.re * im + r.im * re)
                    .normalize();
        }
        self.translation += self.linvel * h;
    }
}

/// Control steps per second, as in ARGoS.
pub const STEPS_PER_SECOND: u32 = 10;
/// The control step, s (0.1).
pub const CONTROL_STEP: f64 = 1.0 / STEPS_PER_SECOND as f64;

impl World {
    /// A world of `poses.len()` robots (poses of their origins) in a `width` x `height` arena.
    pub fn new(width: f64, height: f64, poses: &[Pose], physics: &Physics) -> World {
        World::with_walls(width, height, &[], &[], poses, physics)
    }

    /// As [`World::new`], with straight walls and wall boxes inside the arena.
    pub fn with_walls(
        width: f64,
        height: f64,
        walls: &[Wall],
        boxes: &[WallBox],
        poses: &[Pose],
        physics: &Physics,
    ) -> World {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        add_walls(&mut bodies, &mut colliders, width, height, physics);
        for wall in walls {
            add_wall(&mut bodies, &mut colliders, wall, physics);
        }
        for b in boxes {
            add_box(&mut bodies, &mut colliders, b, physics);
        }
        let robots: Vec<RigidBodyHandle> = poses
            .iter()
            .map(|p| add_robot(&mut bodies, &mut colliders, *p, physics))
            .collect();
        let near_wall = NearWalls::new(width, height, walls, boxes);
        let substeps = physics.substeps.max(1);
        let params = IntegrationParameters {
            dt: CONTROL_STEP / substeps as f64,
            // Tolerances scale with the length unit: robots are centimetres across, so
            // allow 0.05 mm of penetration rather than rapier's metre-scale default.
            length_unit: 0.01,
            num_solver_iterations: physics.solver_iterations.max(1) as usize,
            // No continuous collision detection: rapier sweeps only bodies that move a
            // good part of their size in one step, and a Kilobot moves 0.5 mm (1 cm/s) per
            // 0.05 s sub-step against a 33 mm body and 1 cm walls, so the sweep never acts
            // and only costs its per-body test (7 % of the step's instructions).
            max_ccd_substeps: 0,
            ..IntegrationParameters::default()
        };
        // No incremental optimisation of the broad phase's tree. rapier's optimiser rebuilds
        // subtrees whenever a sixteenth of the leaves moved, which a wandering swarm does
        // every sub-step, and here the tree keeps its quality anyway: free robots leave it
        // and come back by SAH insertion all the time. Off, a Fig 4.8 run costs 4-5 % fewer
        // instructions and 13 % less time, and the Fig 3.8, 4.8 and 6.7 runs write the same
        // files byte for byte (the optimiser reshapes the tree, not the leaves' boxes, so
        // the same pairs are found; BENCHMARKS.md). Before free robots it was the other
        // way round (the tree decayed, +7.8 % over 10 min at 200 robots), so a run in which
        // no robot is ever free (a swarm packed tight, an arena too large for the wall
        // raster) may still pay a little for this.
        let mut broad_phase =
            DefaultBroadPhase::with_optimization_strategy(BvhOptimizationStrategy::None);
        // Fatten each tree leaf by 2.5 mm (rapier's cap for a 33 mm disc) instead of
        // 0.4 mm: a robot then keeps its leaf for about five sub-steps instead of leaving
        // it every sub-step. Only the candidate pairs change; the contacts, which come from
        // the narrow phase, do not.
        broad_phase.adaptive_change_detection_margin = true;
        World {
            bodies,
            colliders,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase,
            narrow_phase: NarrowPhase::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            params,
            free: vec![None; robots.len()],
            centres: Vec::with_capacity(robots.len()),
            reach: Vec::with_capacity(robots.len()),
            engaged: Vec::with_capacity(robots.len()),
            in_rapier: Vec::with_capacity(robots.len()),
            grid: Grid::empty(),
            robots,
            substeps,
            near_wall,
            robot_collisions: physics.robot_collisions,
            free_robots: physics.free_robots,
            stepped: false,
            missed_contacts: 0,
        }
    }

    /// Free robots found touching another robot or a wall at a step's start since the world
    /// was built: a robot left out of rapier should never be, so this counts failures of the
    /// free-robot bound (the tests check it stays 0).
    pub fn missed_contacts(&self) -> u64 {
        self.missed_contacts
    }

    /// How many robots are free (moved outside rapier) in the current step.
    pub fn free_robots(&self) -> usize {
        self.free.iter().filter(|f| f.is_some()).count()
    }

    /// Whether robot `i` is free (moved outside rapier) in the current step.
    pub fn is_free(&self, i: usize) -> bool {
        self.free[i].is_some()
    }

    pub fn len(&self) -> usize {
        self.robots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.robots.is_empty()
    }

    /// Advance one control step with each robot's actual wheel speeds (left, right), m/s.
    pub fn step(&mut self, wheels: &[(f64, f64)]) {
        assert_eq!(wheels.len(), self.robots.len(), "one wheel pair per robot");
        self.choose_free(wheels);
        let h = self.params.dt;
        let (max_impulse, max_angular) = (MAX_FORCE * h, MAX_TORQUE * h);
        let iterations = self.params.num_solver_iterations;
        // A free robot meets nothing in the step (that is what makes it free), so its
        // sub-steps are taken at once, apart from rapier's.
        self.in_rapier.clear();
        for (i, (&w, free)) in wheels.iter().zip(&mut self.free).enumerate() {
            match free {
                Some(free) => (0..self.substeps).for_each(|_| free.substep(w, h, iterations)),
                None => self.in_rapier.push(i as u32),
            }
        }
        for _ in 0..self.substeps {
            for &i in &self.in_rapier {
                let (handle, w) = (self.robots[i as usize], wheels[i as usize]);
                let body = &mut self.bodies[handle];
                let (impulse, torque) = drive_impulses(
                    body.rotation(),
                    body.linvel(),
                    body.angvel(),
                    w,
                    max_impulse,
                    max_angular,
                );
                body.apply_impulse(impulse, true);
                body.apply_torque_impulse(torque, true);
            }
            self.pipeline.step(
                Vector::ZERO,
                &self.params,
                &mut self.islands,
                &mut self.broad_phase,
                &mut self.narrow_phase,
                &mut self.bodies,
                &mut self.colliders,
                &mut self.impulse_joints,
                &mut self.multibody_joints,
                &mut self.soft_bodies,
                &mut self.ccd,
                &(),
                &(),
            );
        }
    }

    /// Decide which robots move outside rapier this control step (see the module docs) and
    /// hand robots between rapier and [`FreeBody`] accordingly.
    fn choose_free(&mut self, wheels: &[(f64, f64)]) {
        // rapier computes a new body's mass properties in its first step, so the drive
        // impulses before it do nothing: every robot takes the first control step in
        // rapier, standing still as it always has.
        if !self.stepped {
            self.stepped = true;
            return;
        }
        self.centres.clear();
        self.reach.clear();
        for (i, &(left, right)) in wheels.iter().enumerate() {
            let (translation, rotation, linvel, angvel) = self.state(i);
            self.centres.push((
                translation.x + ECCENTRICITY * rotation.re,
                translation.y + ECCENTRICITY * rotation.im,
            ));
            // The disc centre moves at most |v| + |omega| e; through the step the drive moves
            // each speed from its value at the start towards the commanded one.
            let linear = linvel.length().max(((left + right) / 2.0).abs());
            let angular = angvel.abs().max(((right - left) / AXLE).abs());
            let reach = ENGAGE_SAFETY * (linear + angular * ECCENTRICITY) * CONTROL_STEP;
            // `max` drops a NaN: a speed that is not finite keeps every robot in rapier.
            let finite = [linvel.x, linvel.y, angvel, left, right]
                .iter()
                .all(|v| v.is_finite());
            self.reach.push(if finite {
                reach + ENGAGE_SLACK
            } else {
                f64::NAN
            });
        }
        // A disc that may move farther than the margin (or a NaN speed) keeps every robot
        // in rapier this step: the wall raster and the pair query assume the margin.
        let all = !self.free_robots
            || self.near_wall.is_none()
            || self.reach.iter().any(|r| r.is_nan() || *r > ENGAGE_MARGIN);
        self.engaged.clear();
        match (&self.near_wall, all) {
            (Some(walls), false) => {
                for (i, (&centre, &reach)) in self.centres.iter().zip(&self.reach).enumerate() {
                    let (near, touching) = walls.near(centre, reach);
                    self.engaged.push(near);
                    if touching && self.free[i].is_some() {
                        self.missed_contacts += 1;
                    }
                }
            }
            _ => self.engaged.resize(self.centres.len(), true),
        }
        if self.robot_collisions && !all {
            self.engage_near_robots();
        }
        for i in 0..self.robots.len() {
            match (self.engaged[i], self.free[i].is_some()) {
                (true, true) => self.engage(i),
                (false, false) => self.release(i),
                _ => {}
            }
        }
    }

    /// Mark the robots whose disc another robot's may reach in this step, and count free
    /// robots found already touching. Robot j may be pushed by a faster one during the step,
    /// so it may move as far as the widest reach, not only its own: discs i and j are near
    /// when closer than 2 R + reach_i + the widest reach (every reach is within
    /// [`ENGAGE_MARGIN`]).
    fn engage_near_robots(&mut self) {
        let widest = self.reach.iter().fold(0.0f64, |m, r| m.max(*r));
        let query = 2.0 * BODY_RADIUS + 2.0 * ENGAGE_MARGIN;
        self.grid.rebuild(&self.centres, query);
        let grid = &self.grid;
        for i in 0..self.centres.len() {
            if self.engaged[i] && self.free[i].is_none() {
                continue;
            }
            let (mut near, mut touching) = (false, false);
            let limit = 2.0 * BODY_RADIUS + self.reach[i] + widest;
            grid.for_each_within(&self.centres, i, query, |_, d2| {
                near |= d2 < limit * limit;
                touching |= d2 < (2.0 * BODY_RADIUS).powi(2);
            });
            self.engaged[i] |= near;
            if touching && self.free[i].is_some() {
                self.missed_contacts += 1;
            }
        }
    }

    /// Robot i's translation, rotation, linear and angular velocity, wherever it is kept.
    fn state(&self, i: usize) -> (Vector, Rotation, Vector, f64) {
        match &self.free[i] {
            Some(f) => (f.translation, f.rotation, f.linvel, f.angvel),
            None => {
                let body = &self.bodies[self.robots[i]];
                (
                    body.translation(),
                    *body.rotation(),
                    body.linvel(),
                    body.angvel(),
                )
            }
        }
    }

    /// Put free robot i back into rapier with its current motion.
    fn engage(&mut self, i: usize) {
        let Some(f) = self.free[i].take() else {
            return;
        };
        let body = &mut self.bodies[self.robots[i]];
        body.set_enabled(true);
        body.set_translation(f.translation, true);
        body.set_rotation(f.rotation, true);
        body.set_linvel(f.linvel, true);
        body.set_angvel(f.angvel, true);
    }

    /// Take robot i out of rapier, keeping its motion in a [`FreeBody`].
    fn release(&mut self, i: usize) {
        let body = &mut self.bodies[self.robots[i]];
        self.free[i] = Some(FreeBody {
            translation: body.translation(),
            rotation: *body.rotation(),
            linvel: body.linvel(),
            angvel: body.angvel(),
        });
        body.set_enabled(false);
    }

    /// The tracked pose (origin and heading) of robot `i`.
    pub fn pose(&self, i: usize) -> Pose {
        let (p, rotation, _, _) = self.state(i);
        Pose {
            x: p.x,
            y: p.y,
            theta: rotation.angle(),
        }
    }

    pub fn poses(&self, out: &mut Vec<Pose>) {
        out.clear();
        out.extend((0..self.robots.len()).map(|i| self.pose(i)));
    }

    /// Every robot's tracked pose into `out`, the heading left as a rotation until asked
    /// for (see [`Poses`]): the same angles as [`World::poses`].
    pub fn tracked_into(&self, out: &mut Poses) {
        out.clear();
        for i in 0..self.robots.len() {
            let (p, rotation, _, _) = self.state(i);
            out.push(p.x, p.y, (rotation.re, rotation.im));
        }
    }
}

/// Which disc centres are near a wall. The raster marks the cells whose centre lies within
/// the disc's radius plus [`ENGAGE_MARGIN`] (and half a cell's diagonal) of a wall box, so a
/// disc outside a marked cell cannot reach a wall in a step whose reaches are within the
/// margin; a disc in a marked cell is measured against every box, so only discs whose own
/// reach meets a wall stay in rapier for it, the rule robot pairs have (in a Fig 4.8 run the
/// band holds 7.5 % of the robot-steps, 1.5 % with no wall within reach).
struct NearWalls {
    raster: Raster,
    /// Every wall box, or `None` past [`MAX_MEASURED_WALLS`] (then a marked cell is near).
    boxes: Option<Vec<BoxFrame>>,
}

impl NearWalls {
    fn new(width: f64, height: f64, walls: &[Wall], boxes: &[WallBox]) -> Option<NearWalls> {
        let all: Vec<WallBox> = arena_boxes(width, height)
            .into_iter()
            .chain(walls.iter().map(WallBox::of_wall))
            .chain(boxes.iter().copied())
            .collect();
        let raster = near_wall_raster(width, height, &all)?;
        let boxes =
            (all.len() <= MAX_MEASURED_WALLS).then(|| all.iter().map(BoxFrame::of).collect());
        Some(NearWalls { raster, boxes })
    }

    /// Whether a disc centred at `centre` whose reach in the step is `reach` (at most
    /// [`ENGAGE_MARGIN`]) may meet a wall, and whether it overlaps one already.
    fn near(&self, centre: (f64, f64), reach: f64) -> (bool, bool) {
        let (i, j) = self.raster.cell_of(centre.0, centre.1);
        if !self.raster.is_wall(i, j) {
            return (false, false);
        }
        let Some(boxes) = &self.boxes else {
            return (true, false);
        };
        let nearest = boxes
            .iter()
            .map(|b| b.distance_to(centre))
            .fold(f64::INFINITY, f64::min);
        (nearest < BODY_RADIUS + reach, nearest < BODY_RADIUS)
    }
}

/// The raster of the cells where a disc centre lies within [`ENGAGE_MARGIN`] of touching a
/// wall (the arena's, internal `wall`s and wall boxes). A cell is marked when its centre is
/// within that reach plus half its diagonal, so every point of an unmarked cell is clear.
/// Cells are 1 cm where the arena is up to 400 m^2, coarser beyond (still clear, more
/// robots kept in rapier); `None` where the area is infinite.
fn near_wall_raster(width: f64, height: f64, all: &[WallBox]) -> Option<Raster> {
    let area = (width * height).max(1e-12);
    let cells_per_metre = NEAR_WALL_CELLS_PER_METRE.min((NEAR_WALL_MAX_CELLS / area).sqrt());
    // An infinite area gives 0 cells per metre, and a raster that marks nothing.
    if !(cells_per_metre > 0.0 && cells_per_metre.is_finite()) {
        return None;
    }
    let half_diagonal = std::f64::consts::FRAC_1_SQRT_2 / cells_per_metre;
    let reach = BODY_RADIUS + ENGAGE_MARGIN + half_diagonal;
    Some(Raster::new(width, height, cells_per_metre, all, reach))
}

/// The centre of robot `p`'s disc.
pub fn disc_centre(p: Pose) -> (f64, f64) {
    (
        p.x + ECCENTRICITY * p.theta.cos(),
        p.y + ECCENTRICITY * p.theta.sin(),
    )
}

fn add_robot(
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    p: Pose,
    physics: &Physics,
) -> RigidBodyHandle {
    let body = RigidBodyBuilder::dynamic()
        .translation(Vector::new(p.x, p.y))
        .rotation(p.theta)
        .additional_mass_properties(MassProperties::new(Vector::ZERO, MASS, moment_of_inertia()))
        .can_sleep(false)
        .build();
    let handle = bodies.insert(body);
    let shape = ColliderBuilder::ball(BODY_RADIUS)
        .translation(Vector::new(ECCENTRICITY, 0.0))
        .density(0.0)
        .friction(physics.robot_friction)
        .friction_combine_rule(CoefficientCombineRule::Multiply)
        .restitution(0.0)
        .restitution_combine_rule(CoefficientCombineRule::Multiply)
        .collision_groups(robot_groups(physics))
        .build();
    colliders.insert_with_parent(shape, handle, bodies);
    handle
}

/// Robots are in group 1 and walls in group 2; without robot collisions a robot's disc
/// meets only walls.
fn robot_groups(physics: &Physics) -> InteractionGroups {
    let filter = if physics.robot_collisions {
        Group::ALL
    } else {
        Group::GROUP_2
    };
    InteractionGroups::new(Group::GROUP_1, filter, InteractionTestMode::And)
}

/// A static wall box (`box at (x, y) size w by h yaw a`).
fn add_box(bodies: &mut RigidBodySet, colliders: &mut ColliderSet, b: &WallBox, physics: &Physics) {
    let body = bodies.insert(
        RigidBodyBuilder::fixed()
            .translation(Vector::new(b.centre.0, b.centre.1))
            .rotation(b.yaw)
            .build(),
    );
    colliders.insert_with_parent(wall_collider(b.half.0, b.half.1, physics), body, bodies);
}

fn wall_collider(hx: f64, hy: f64, physics: &Physics) -> Collider {
    ColliderBuilder::cuboid(hx, hy)
        .friction(physics.wall_friction)
        .friction_combine_rule(CoefficientCombineRule::Multiply)
        .restitution(0.0)
        .collision_groups(InteractionGroups::new(
            Group::GROUP_2,
            Group::ALL,
            InteractionTestMode::And,
        ))
        .build()
}

fn add_wall(
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    &Wall { from: a, to: b }: &Wall,
    physics: &Physics,
) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let body = bodies.insert(
        RigidBodyBuilder::fixed()
            .translation(Vector::new((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0))
            .rotation(dy.atan2(dx))
            .build(),
    );
    let wall = wall_collider(dx.hypot(dy) / 2.0, WALL_THICKNESS / 2.0, physics);
    colliders.insert_with_parent(wall, body, bodies);
}

fn add_walls(
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    width: f64,
    height: f64,
    physics: &Physics,
) {
    let t = WALL_THICKNESS;
    let boxes = [
        // (centre x, centre y, half width, half height)
        (width / 2.0, -t / 2.0, width / 2.0 + t, t / 2.0),
        (width / 2.0, height + t / 2.0, width / 2.0 + t, t / 2.0),
        (-t / 2.0, height / 2.0, t / 2.0, height / 2.0 + t),
        (width + t / 2.0, height / 2.0, t / 2.0, height / 2.0 + t),
    ];
    for (x, y, hx, hy) in boxes {
        let body = bodies.insert(
            RigidBodyBuilder::fixed()
                .translation(Vector::new(x, y))
                .build(),
        );
        let wall = wall_collider(hx, hy, physics);
        colliders.insert_with_parent(wall, body, bodies);
    }
}
