//! One replicate on the kilobot back-end: place the swarm, then repeat the ARGoS control
//! step (thesis ch. 3) until the stop condition holds or the horizon is reached:
//!
//! 1. the clock advances 0.1 s and 3.1 Kilobot ticks (3, 3, 3, ..., 4: accumulated
//!    fractionally);
//! 2. the motors set at the previous step drive the wheels (with each robot's bias noise);
//! 3. physics ([`World::step`]);
//! 4. infrared messages go out and arrive ([`super::ir`]);
//! 5. the ARK reads poses and LEDs and sends its messages ([`Ark`]);
//! 6. every controller runs ([`Robot::step`]), in robot order;
//! 7. state counts are observed, samples recorded, the stop condition checked.
//!
//! All randomness of a replicate comes from its one stream, drawn in a fixed order, so a
//! replicate is the same on any number of threads.

use super::ark::Ark;
use super::env::{Column, DepositWhen, Env};
use super::ir;
use super::motion::{Motors, Pose, WheelBias, actual_speeds};
use super::placement::concentric_polygons;
use super::poses::Poses;
use super::robot::{Context, Message, Robot};
use super::sensors;
use super::setup::{Placement, Setup, SiteSpec};
use super::world::{
    BODY_RADIUS, CLEARANCE, CONTROL_STEP, ECCENTRICITY, STEPS_PER_SECOND, WALL_THICKNESS, World,
};
use crate::agents::decide;
use crate::agents::record::Recorder;
use crate::agents::sites::{self, Sites};
use crate::ir::Plan;
use crate::ir::program::CONTEXT;
use crate::ir::time_grid::{Rounding, Series};
use crate::ir::{FieldFrame, RunError, RunResult, TrackedRobot};
use crate::rng::Stream;
use crate::units::TICKS_PER_SECOND;

/// The observable column the back-end fills with the mean squared displacement (m^2), as
/// the catalogue declares it (`expect mean(msd ...)` is checked against that).
pub const MSD: &str = crate::ir::catalogue::kilobot::RECORDS[0].0;

pub fn run_replicate(plan: &Plan, rng: &mut Stream) -> Result<RunResult, RunError> {
    let setup = plan
        .world::<Setup>()
        .ok_or_else(|| error("the plan has no kilobot world"))?;
    let poses = place(setup, rng)?;
    let mut sim = Sim::new(plan, setup, poses, rng)?;
    sim.run(rng);
    Ok(sim.finish())
}

fn error(message: &str) -> RunError {
    RunError::new(message.to_string())
}

/// Initial poses of the swarm.
pub fn place(setup: &Setup, rng: &mut Stream) -> Result<Vec<Pose>, RunError> {
    match &setup.placement {
        Placement::Rings(rings) => {
            let total: usize = rings.iter().map(|r| r.0).sum();
            if total != setup.robots {
                return Err(error(&format!(
                    "the rings hold {total} robots but the swarm has {}",
                    setup.robots
                )));
            }
            Ok(concentric_polygons(
                (setup.width / 2.0, setup.height / 2.0),
                rings,
            ))
        }
        Placement::Uniform { margin } => {
            let lo = margin + BODY_RADIUS;
            let (hx, hy) = (setup.width - lo, setup.height - lo);
            uniform(setup, (lo, hx), (lo, hy), rng)
        }
        Placement::Within { x, y } => {
            let (w, h) = (setup.width - BODY_RADIUS, setup.height - BODY_RADIUS);
            let clip = |(a, b): (f64, f64), hi: f64| (a.max(BODY_RADIUS), b.min(hi));
            uniform(setup, clip(*x, w), clip(*y, h), rng)
        }
    }
}

/// Uniform positions and headings, by rejection: no disc overlaps another or a wall.
fn uniform(
    setup: &Setup,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    rng: &mut Stream,
) -> Result<Vec<Pose>, RunError> {
    let mut poses: Vec<Pose> = Vec::with_capacity(setup.robots);
    let gap = 2.0 * BODY_RADIUS;
    // Placed disc centres binned in cells of one diameter: an overlapping disc lies in
    // the 3 x 3 cells around a candidate.
    let cell = |x: f64, y: f64| ((x / gap).floor() as i64, (y / gap).floor() as i64);
    let mut discs: std::collections::HashMap<(i64, i64), Vec<(f64, f64)>> =
        std::collections::HashMap::new();
    let mut attempts = 0u64;
    while poses.len() < setup.robots {
        attempts += 1;
        if attempts > 1_000_000 + 1000 * setup.robots as u64 {
            return Err(error("could not place the swarm without overlaps"));
        }
        let (disc_x, disc_y) = (
            x0 + rng.uniform() * (x1 - x0),
            y0 + rng.uniform() * (y1 - y0),
        );
        let theta = rng.uniform() * std::f64::consts::TAU;
        let on_wall = setup
            .walls
            .iter()
            .any(|w| w.distance_to((disc_x, disc_y)) < BODY_RADIUS + WALL_GAP)
            || setup
                .env
                .boxes
                .iter()
                .any(|b| b.distance_to((disc_x, disc_y)) < BODY_RADIUS + CLEARANCE);
        let (kx, ky) = cell(disc_x, disc_y);
        let overlaps = || {
            (kx - 1..=kx + 1).any(|gx| {
                (ky - 1..=ky + 1).any(|gy| {
                    discs.get(&(gx, gy)).is_some_and(|v| {
                        v.iter()
                            .any(|(x, y)| (x - disc_x).powi(2) + (y - disc_y).powi(2) < gap * gap)
                    })
                })
            })
        };
        if on_wall || overlaps() {
            continue;
        }
        discs.entry((kx, ky)).or_default().push((disc_x, disc_y));
        poses.push(Pose {
            x: disc_x - ECCENTRICITY * theta.cos(),
            y: disc_y - ECCENTRICITY * theta.sin(),
            theta,
        });
    }
    Ok(poses)
}

/// How far a placed disc keeps from an internal wall's centre line beyond its own radius:
/// half the wall's thickness plus [`CLEARANCE`], 6 mm. (Kept as one sum: adding 5 mm and
/// then 1 mm to the radius would round to a different last bit.)
const WALL_GAP: f64 = WALL_THICKNESS / 2.0 + CLEARANCE;

struct Sim<'a> {
    plan: &'a Plan,
    setup: &'a Setup,
    /// The option sites of this run (turned when the experiment rotates them), as they
    /// are now.
    sites: Sites,
    world: World,
    ark: Ark,
    robots: Vec<Robot>,
    start: Vec<Pose>,
    poses: Poses,
    counts: Vec<i64>,
    step: u64,
    t: f64,
    recorder: Recorder<'a>,
    /// The fields on the tracking grid (when the run tracks and has fields).
    field_frames: Series<Vec<FieldFrame>>,
    /// Fields, items and the ARK cycle of thesis ch. 6, when the scenario has them.
    env: Option<Env>,
    /// The observable columns the back-end fills, and with what.
    columns: Vec<(usize, Column)>,
    /// Some rule is taken on another robot's message (else no infrared exchange runs).
    listens: bool,
    /// The program has `when` or `on ark message` rules (see [`Context::step_rules`]).
    step_rules: bool,
    /// The messages each robot received in the current step, and the exchange's buffers,
    /// kept from step to step.
    inbox: Inbox,
    ir_scratch: IrScratch,
}

/// The messages each robot received in one step: robot i's are
/// `messages[start[i]..start[i + 1]]`, in sender order.
#[derive(Default)]
struct Inbox {
    messages: Vec<Message>,
    start: Vec<u32>,
}

impl Inbox {
    /// No messages for any of `robots` robots.
    fn clear(&mut self, robots: usize) {
        self.messages.clear();
        self.start.clear();
        self.start.resize(robots + 1, 0);
    }

    /// Give robot i, the next after those already given, these messages (after
    /// [`Self::clear`], which left every robot none).
    fn push(&mut self, i: usize, messages: impl Iterator<Item = Message>) {
        self.messages.extend(messages);
        self.start[i + 1] = self.messages.len() as u32;
    }

    fn of(&self, i: usize) -> &[Message] {
        &self.messages[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// The infrared exchange's inputs and buffers, reused from step to step.
#[derive(Default)]
struct IrScratch {
    origins: Vec<(f64, f64)>,
    attempting: Vec<bool>,
    exchange: ir::Exchange,
}

impl<'a> Sim<'a> {
    fn new(
        plan: &'a Plan,
        setup: &'a Setup,
        poses: Vec<Pose>,
        rng: &mut Stream,
    ) -> Result<Sim<'a>, RunError> {
        let program = setup.program.as_ref();
        let states = initial_states(setup, rng);
        let robots: Vec<Robot> = states
            .iter()
            .map(|&s| {
                let bias = WheelBias {
                    left: setup.noise.bias_mean + setup.noise.bias_sd * rng.normal(),
                    right: setup.noise.bias_mean + setup.noise.bias_sd * rng.normal(),
                };
                let mut r = Robot::new(s, bias, program, rng);
                r.start(&setup.motion, program, rng);
                r
            })
            .collect();
        let mut counts = vec![0; plan.net.species.len()];
        if program.is_some() {
            for &s in &states {
                counts[s as usize] += 1;
            }
        }
        let sites = Sites::new(run_sites(setup, rng)?, &setup.site_events);
        let mut robots: Vec<Robot> = robots;
        initial_estimates(&mut robots, program, &sites, rng);
        let world = World::with_walls(
            setup.width,
            setup.height,
            &setup.walls,
            &setup.env.boxes,
            &poses,
            &setup.physics,
        );
        let env = setup
            .env
            .active
            .then(|| Env::new(&setup.env, setup.width, setup.height, setup.robots, &sites));
        // The inputs the world's conditions read follow the program's (see `lower`).
        for r in &mut robots {
            r.inputs.resize(setup.sensors.len(), 0.0);
        }
        let names: Vec<String> = setup.sites.iter().map(|s| s.name.clone()).collect();
        let mut columns: Vec<(usize, Column)> = setup
            .env
            .columns(&names)
            .into_iter()
            .filter_map(|(n, c)| {
                plan.observables
                    .iter()
                    .position(|(o, _)| *o == n)
                    .map(|k| (k, c))
            })
            .collect();
        if let Some(k) = plan.observables.iter().position(|(n, _)| n == MSD) {
            columns.push((k, Column::Msd));
        }
        Ok(Sim {
            plan,
            setup,
            sites,
            world,
            ark: Ark::new(
                setup.robots,
                setup.ark_message_time,
                setup.width,
                setup.gps_cells,
            ),
            robots,
            poses: Poses::from_poses(&poses),
            start: poses,
            counts,
            step: 0,
            t: 0.0,
            recorder: Recorder::new(plan, setup.track_every),
            field_frames: Series::new(
                setup.track_every.filter(|_| !setup.env.fields.is_empty()),
                plan.horizon,
                Rounding::StepTolerant,
            ),
            env,
            columns,
            listens: program.is_some_and(|p| p.listens()),
            step_rules: program.is_some_and(|p| p.rules.iter().any(|r| r.trigger.is_step())),
            inbox: Inbox::default(),
            ir_scratch: IrScratch::default(),
        })
    }

    fn run(&mut self, rng: &mut Stream) {
        let steps = (self.plan.horizon / CONTROL_STEP - 1e-9).ceil().max(0.0) as u64;
        // As in ARGoS, controllers first run at the end of step 1, so their first motor
        // command moves the robot from step 2 on: with the drive's acceleration limit a
        // robot moves as if it started about 0.15 s late.
        self.record_samples();
        if self.stopped() {
            return;
        }
        let mut wheels = vec![(0.0, 0.0); self.robots.len()];
        while self.step < steps {
            self.step += 1;
            self.t = self.step as f64 * CONTROL_STEP;
            self.sites.advance(self.t);
            self.drive(&mut wheels, rng);
            self.world.step(&wheels);
            self.world.tracked_into(&mut self.poses);
            self.ark_cycle();
            let mut inbox = std::mem::take(&mut self.inbox);
            self.infrared(&mut inbox, rng);
            self.control(&inbox, rng);
            self.inbox = inbox;
            self.deposits_on_rules();
            self.record_samples();
            if self.stopped() {
                break;
            }
        }
    }

    /// Kilobot ticks at the current step: 3.1 per step, accumulated fractionally.
    fn ticks(&self) -> f64 {
        ((self.step * u64::from(TICKS_PER_SECOND)) / u64::from(STEPS_PER_SECOND)) as f64
    }

    fn drive(&self, wheels: &mut [(f64, f64)], rng: &mut Stream) {
        let factor_sd = self.setup.noise.factor_sd;
        for (w, r) in wheels.iter_mut().zip(&self.robots) {
            let (l, rt) = actual_speeds(r.motors, r.bias, self.setup.drive);
            *w = if factor_sd > 0.0 && r.motors != Motors::Stop {
                let f = 1.0 + factor_sd * rng.normal();
                (f * l, f * rt)
            } else {
                (l, rt)
            };
        }
    }

    /// Messages that went out this step, per receiver, into `inbox`.
    fn infrared(&mut self, inbox: &mut Inbox, rng: &mut Stream) {
        inbox.clear(self.robots.len());
        if !self.listens {
            // No rule reads another robot's message: the exchange (its losses draw random
            // numbers) would change nothing.
            self.robots.iter_mut().for_each(|r| r.tx = None);
            return;
        }
        let scratch = &mut self.ir_scratch;
        scratch.origins.clear();
        scratch.origins.extend(self.poses.positions());
        scratch.attempting.clear();
        scratch
            .attempting
            .extend(self.robots.iter().map(|r| r.tx.is_some()));
        if !scratch.attempting.iter().any(|a| *a) {
            return;
        }
        scratch.exchange.run(
            &scratch.origins,
            &scratch.attempting,
            self.setup.ir_range,
            self.setup.ir_drop,
            ir::MAX_RX,
            rng,
        );
        let (ex, robots) = (&scratch.exchange, &self.robots);
        for i in 0..robots.len() {
            let senders = ex.inbox(i).iter();
            inbox.push(i, senders.filter_map(|&s| robots[s as usize].tx));
        }
        for (i, r) in self.robots.iter_mut().enumerate() {
            if ex.sent(i) {
                r.tx = None;
            }
        }
    }

    /// The ARK and every controller.
    fn control(&mut self, inbox: &Inbox, rng: &mut Stream) {
        let setup = self.setup;
        let ctx = Context {
            program: setup.program.as_ref(),
            motion: &setup.motion,
            sites: &self.sites,
            ticks: self.ticks(),
            t: self.t,
            gps_cells: setup.gps_cells as i32,
            cell: self.ark.cell_size(),
            quantum: setup.probability_quantum,
            sensors: &setup.sensors,
            ark_cycle: self.env.is_some() && self.step.is_multiple_of(setup.env.ark_steps),
            step_rules: self.step_rules,
        };
        self.ark.see_sites(&self.sites);
        for (i, robot) in self.robots.iter_mut().enumerate() {
            let poses = &self.poses;
            let message = self.ark.message(
                i,
                poses.position(i),
                || poses.theta(i),
                robot.led == crate::ir::program::RED,
                self.t,
                rng,
            );
            if !setup.sensors.is_empty() {
                let ark = self.env.as_ref().map_or(&[][..], |e| e.ark_inputs(i));
                let seen = (self.poses.pose(i), ark);
                sensors::world_inputs(&setup.sensors, seen, &self.sites, &mut robot.inputs);
            }
            let before = robot.state;
            // At most 4 packets per step, the ARK's first.
            let room = ir::MAX_RX - usize::from(message.is_some());
            robot.step(&ctx, message, inbox.of(i).iter().take(room).copied(), rng);
            if robot.state != before {
                self.counts[before as usize] -= 1;
                self.counts[robot.state as usize] += 1;
            }
        }
    }

    /// Thesis ch. 6: fields due are updated, then every `ark_period` each robot's items,
    /// inputs and `while` deposits, in robot order (see [`super::env`]).
    fn ark_cycle(&mut self) {
        let (Some(env), spec, sensors) = (self.env.as_mut(), &self.setup.env, &self.setup.sensors)
        else {
            return;
        };
        env.update_fields(spec, self.step);
        if !self.step.is_multiple_of(spec.ark_steps) {
            return;
        }
        env.refresh_sites(&self.sites);
        for (i, robot) in self.robots.iter_mut().enumerate() {
            let pose = self.poses.pose(i);
            env.items(i, pose);
            env.sense(i, pose, robot.led);
            let seen = (pose, env.ark_inputs(i));
            sensors::world_inputs(sensors, seen, &self.sites, &mut robot.inputs);
            let mut context = [0.0; CONTEXT];
            let len = decide::fill(&mut context, &robot.memory, &robot.inputs);
            for d in &spec.deposits {
                if let DepositWhen::While(c) = &d.when
                    && c.eval_f(&context[..len], self.t) != 0.0
                {
                    env.deposit(d.field, (pose.x, pose.y), d.amount);
                }
            }
        }
    }

    /// `deposit ... on T`: once for each rule T a robot took in its step.
    fn deposits_on_rules(&mut self) {
        let Some(env) = self.env.as_mut() else {
            return;
        };
        for (robot, (x, y)) in self.robots.iter().zip(self.poses.positions()) {
            for d in &self.setup.env.deposits {
                if let DepositWhen::On(rules) = &d.when {
                    let times = robot.took.iter().filter(|r| rules.contains(r)).count();
                    for _ in 0..times {
                        env.deposit(d.field, (x, y), d.amount);
                    }
                }
            }
        }
    }

    /// The value of a column the back-end fills, now.
    fn column(&self, c: Column) -> f64 {
        let Some(env) = &self.env else {
            return self.msd();
        };
        match c {
            Column::Msd => self.msd(),
            Column::Collected(k) => env.collected(k) as f64,
            Column::BestQuality => env.best_quality(),
            Column::OnPath(k) => self.on_path(env, k),
        }
    }

    /// Robots counted on path k (`items ... paths by ...`).
    fn on_path(&self, env: &Env, k: usize) -> f64 {
        let Some(Some((rule, cond))) = self.setup.env.items.as_ref().map(|i| i.paths.as_ref())
        else {
            return 0.0;
        };
        let mut n = 0;
        for (robot, pose) in self.robots.iter().zip(self.poses.iter()) {
            let mut context = [0.0; CONTEXT];
            let len = decide::fill(&mut context, &robot.memory, &robot.inputs);
            let counts = cond.eval_f(&context[..len], self.t) != 0.0;
            if env.path_of(*rule, pose, counts) == Some(k) {
                n += 1;
            }
        }
        n as f64
    }

    fn stopped(&self) -> bool {
        self.recorder.stopped(&self.counts, self.t)
    }

    fn record_samples(&mut self) {
        self.record_tracks();
        let extra = self.extra_values();
        let extra = |k: usize| extra.iter().find(|(c, _)| *c == k).map(|(_, v)| *v);
        self.recorder.step(&self.counts, self.t, extra);
    }

    /// The back-end's columns (only when the recorder samples now: they cost a pass over
    /// the swarm).
    fn extra_values(&self) -> Vec<(usize, f64)> {
        // A sample may be due up to a step early (the grid is step-tolerant).
        let due = self
            .recorder
            .next_sample()
            .is_some_and(|next| next <= self.t + CONTROL_STEP);
        if !due {
            return vec![];
        }
        self.columns
            .iter()
            .map(|&(k, c)| (k, self.column(c)))
            .collect()
    }

    fn record_tracks(&mut self) {
        let (poses, robots) = (&self.poses, &self.robots);
        self.recorder.track(self.t, || tracked(poses, robots));
        if let Some(env) = &self.env {
            let t = self.t;
            self.field_frames.record(t, || {
                let frames = env.fields.iter().enumerate();
                frames.map(|(k, f)| f.snapshot(t, k as u32)).collect()
            });
        }
    }

    fn msd(&self) -> f64 {
        let n = self.poses.len().max(1) as f64;
        self.poses
            .positions()
            .zip(&self.start)
            .map(|((x, y), s)| (x - s.x).powi(2) + (y - s.y).powi(2))
            .sum::<f64>()
            / n
    }

    fn finish(self) -> RunResult {
        let values: Vec<(usize, f64)> = self
            .columns
            .iter()
            .map(|&(k, c)| (k, self.column(c)))
            .collect();
        let extra = |k: usize| values.iter().find(|(c, _)| *c == k).map(|(_, v)| *v);
        let events = self.step * self.robots.len() as u64;
        // Each point's frames carry the grid time, as the poses do.
        let fields = self.field_frames.into_points().into_iter();
        let fields = fields
            .flat_map(|(t, frames)| frames.into_iter().map(move |f| FieldFrame { time: t, ..f }))
            .collect();
        self.recorder
            .finish(self.counts, self.t, events, extra)
            .with_fields(fields)
    }
}

/// The swarm as the tracks record it.
fn tracked(poses: &Poses, robots: &[Robot]) -> Vec<TrackedRobot> {
    poses
        .iter()
        .zip(robots)
        .map(|(p, r)| TrackedRobot {
            x: p.x,
            y: p.y,
            theta: p.theta,
            state: r.state,
            led: r.led,
            memory: TrackedRobot::memory_of(&r.memory),
        })
        .collect()
}

/// The sites of one run: as declared, or all turned about the rotation centre by a random
/// multiple of 2 pi / k (the thesis's loop function randomises where the best option sits).
/// An error when the sites placed at random do not fit together.
pub fn run_sites(setup: &Setup, rng: &mut Stream) -> Result<Vec<SiteSpec>, RunError> {
    let mut sites = setup.sites.clone();
    if sites.iter().any(|s| s.random) {
        sites::place_random(&mut sites, setup.width, setup.height, false, rng)?;
    }
    if let Some((centre_x, centre_y, k)) = setup.rotate_sites {
        let turn = ((rng.uniform() * k as f64) as u32).min(k - 1);
        let angle = turn as f64 * std::f64::consts::TAU / k as f64;
        let (s, c) = angle.sin_cos();
        for site in &mut sites {
            let (dx, dy) = (site.x - centre_x, site.y - centre_y);
            site.x = centre_x + c * dx - s * dy;
            site.y = centre_y + s * dx + c * dy;
        }
    }
    Ok(sites)
}

/// Robots that start committed to a site start with an estimate of its quality.
fn initial_estimates(
    robots: &mut [Robot],
    program: Option<&crate::backend::kilobot::setup::Program>,
    sites: &Sites,
    rng: &mut Stream,
) {
    let Some(p) = program else {
        return;
    };
    for r in robots {
        if let Some(site) = p.state_site[r.state as usize]
            && sites.visible(site)
            && !sites.gone(site)
        {
            r.estimate = decide::sense(Some(p), sites.specs[site].quality, rng);
        }
    }
}

/// Each robot's starting state (all in state 0 without a behaviour).
fn initial_states(setup: &Setup, rng: &mut Stream) -> Vec<u32> {
    match &setup.program {
        Some(p) => p.starting_states(setup.robots, rng),
        None => vec![0; setup.robots],
    }
}
