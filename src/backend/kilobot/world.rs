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

use super::motion::{AXLE, Pose};
use super::raster::WallBox;
use crate::ir::catalogue::kilobot::default_of;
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
        let robots = poses
            .iter()
            .map(|p| add_robot(&mut bodies, &mut colliders, *p, physics))
            .collect();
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
        let mut broad_phase = DefaultBroadPhase::default();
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
            robots,
            substeps,
        }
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
        let h = self.params.dt;
        let max_impulse = (MAX_FORCE) * h;
        let max_angular = (MAX_TORQUE) * h;
        let inertia = moment_of_inertia();
        for _ in 0..self.substeps {
            for (handle, &(left, right)) in self.robots.iter().zip(wheels) {
                let body = &mut self.bodies[*handle];
                let v = (left + right) / 2.0;
                let omega = (right - left) / AXLE;
                let rot = body.rotation();
                let want = Vector::new(rot.re, rot.im) * v;
                let dv = want - body.linvel();
                let impulse = (dv * MASS).clamp_length_max(max_impulse);
                let dw = omega - body.angvel();
                let torque = (dw * inertia).clamp(-max_angular, max_angular);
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

    /// The tracked pose (origin and heading) of robot `i`.
    pub fn pose(&self, i: usize) -> Pose {
        let body = &self.bodies[self.robots[i]];
        let p = body.translation();
        Pose {
            x: p.x,
            y: p.y,
            theta: body.rotation().angle(),
        }
    }

    pub fn poses(&self, out: &mut Vec<Pose>) {
        out.clear();
        out.extend((0..self.robots.len()).map(|i| self.pose(i)));
    }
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
