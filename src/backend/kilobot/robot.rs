//! One robot's controller: the compiled behaviour [`Program`] run as the thesis's Kilobot
//! code runs CDCI (thesis ch. 4), plus the exploration and navigation motion of Fig 4.4.
//!
//! Each control step a robot (1) reads its ARK message, then its infrared messages (the
//! last one wins; none while it goes to resample), (2) steers if it navigates and a GPS
//! message arrived, (3) takes a `when` rule whose condition holds (or an `on ark message`
//! rule, if an ARK message arrived), (4) runs a decision update when its update timer has
//! passed (not while it goes to resample), (5) broadcasts when its broadcast timer has
//! passed, (6) runs its state's actions ([`super::actions`]) and (7) sets its motors and
//! LED, which take effect at the next step. Timers compare Kilobot ticks with `>`, as the
//! thesis's code does, so a 50-tick period lasts 51-53 ticks.

use super::actions::Running;
use super::ark::{ArkMessage, HEADING_STEP_DEGREES};
use super::motion::{Motors, WheelBias};
use super::sensors::Sensor;
use super::setup::{AfterSpec, Motion, Program};
use super::walk::{Walk, turn};
use crate::agents::decide::{self, Choice, Found, View};
use crate::agents::sites::Sites;
use crate::ir::program::{RED, RETURN, Rgb};
use crate::rng::Stream;

pub use crate::agents::decide::Message;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Goal {
    /// Go to this GPS cell, then resume exploring.
    Away { column: i32, row: i32 },
    /// Go to this site's cell and wait there for its discovery message.
    Resample { site: usize, column: i32, row: i32 },
}

/// Navigation's steering after a GPS fix: turn toward the goal until a tick, then forward.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Steer {
    /// Turn counter-clockwise (left motor), else clockwise.
    left: bool,
    /// The Kilobot tick at which the turn ends and the robot drives forward.
    turn_until: f64,
}

#[derive(Clone, Debug)]
pub struct Robot {
    pub state: u32,
    /// The quality estimate of the robot's option (0 when it has none).
    pub estimate: f64,
    pub bias: WheelBias,
    pub motors: Motors,
    /// The LED colour (red asks the ARK for GPS): red while navigating, otherwise the
    /// state's `led` colour.
    pub led: Rgb,
    pub tx: Option<Message>,
    walk: Walk,
    goal: Option<Goal>,
    /// Navigation's steering since the last GPS fix.
    steer: Option<Steer>,
    last_update: f64,
    last_broadcast: f64,
    discovered: Option<(usize, f64)>,
    last_message: Option<Message>,
    /// Reached its navigation goal since the last update (`on arrival` rules).
    arrived: bool,
    /// `memory x = ...`, in the program's order.
    pub memory: Vec<f64>,
    /// The program's inputs (`Program::inputs`): world inputs written by the simulation
    /// before the step, clocks by the robot itself (see [`super::sensors`]).
    pub inputs: Vec<f64>,
    /// When it entered its state: (Kilobot ticks, s).
    pub(super) entered: (f64, f64),
    /// The state the last `any -> S` rule interrupted (for `return`).
    saved: Option<u32>,
    /// An ARK message arrived at this step (`on ark message` rules).
    ark_received: bool,
    /// `led C` in its state's actions: shown instead of the state's colour until it
    /// leaves the state.
    pub(super) led_override: Option<Rgb>,
    /// Its state's actions in progress.
    pub(super) running: Option<Running>,
    /// The rules the robot took during its last step (for `deposit ... on T`).
    pub took: Vec<u32>,
}

/// What a robot's step needs to know of the world.
pub struct Context<'a> {
    pub program: Option<&'a Program>,
    pub motion: &'a Motion,
    pub sites: &'a Sites,
    /// Kilobot ticks since the start.
    pub ticks: f64,
    /// Seconds since the start.
    pub t: f64,
    pub gps_cells: i32,
    /// The cell size of the ARK's GPS grid, m.
    pub cell: f64,
    /// Probabilities are drawn on this grid, as the thesis's C code does (0 = exact).
    pub quantum: f64,
    /// What each input of the program reads (`Setup::sensors`).
    pub sensors: &'a [Sensor],
    /// This step runs a ch. 6 ARK cycle: every robot gets the ARK's message (its
    /// ARK-cycle inputs are fresh), which `on ark message` rules hear.
    pub ark_cycle: bool,
    /// The program has `when` or `on ark message` rules (see [`Robot::step`]): found once
    /// per run instead of by scanning the rules in every robot's step.
    pub step_rules: bool,
}

impl Robot {
    pub fn new(state: u32, bias: WheelBias, program: Option<&Program>, rng: &mut Stream) -> Robot {
        // Timers start at random phases, as in the thesis's controllers.
        let (update, broadcast) = match program {
            Some(p) => (
                -rng.uniform() * p.update_ticks,
                -rng.uniform() * p.broadcast_ticks,
            ),
            None => (0.0, 0.0),
        };
        Robot {
            state,
            estimate: 0.0,
            bias,
            motors: Motors::Stop,
            led: [0, 0, 0],
            tx: None,
            walk: Walk::Straight { until: 0.0 },
            goal: None,
            steer: None,
            last_update: update,
            last_broadcast: broadcast,
            discovered: None,
            last_message: None,
            arrived: false,
            memory: program.map_or_else(Vec::new, |p| p.memory.iter().map(|m| m.1).collect()),
            inputs: program.map_or_else(Vec::new, |p| vec![0.0; p.inputs.len()]),
            entered: (0.0, 0.0),
            saved: None,
            ark_received: false,
            led_override: None,
            running: None,
            took: Vec::new(),
        }
    }

    /// Start the exploration walk (all robots together at t = 0), and the starting
    /// state's actions.
    pub fn start(&mut self, motion: &Motion, program: Option<&Program>, rng: &mut Stream) {
        self.walk = Walk::start(motion, rng);
        if let Some(p) = program {
            self.running = Running::on_entry(p, self.state);
        }
    }

    /// The clock inputs at this step (see [`super::sensors`]).
    pub(super) fn refresh_clocks(&mut self, ctx: &Context) {
        for (slot, sensor) in self.inputs.iter_mut().zip(ctx.sensors) {
            if let Some(v) = sensor.clock(ctx.ticks, ctx.t, self.entered) {
                *slot = v;
            }
        }
    }

    /// Enter `to` (by a rule or a `go`): its clocks start, its LED is the state's, its
    /// actions begin.
    pub(super) fn enter(&mut self, p: &Program, to: u32, ctx: &Context, rng: &mut Stream) {
        self.state = to;
        self.walk = self.walk.on_decision(ctx.motion, to, ctx.ticks, rng);
        self.entered = (ctx.ticks, ctx.t);
        self.led_override = None;
        self.running = Running::on_entry(p, to);
        self.refresh_clocks(ctx);
    }

    /// One control step of the controller.
    pub fn step(
        &mut self,
        ctx: &Context,
        ark: Option<ArkMessage>,
        inbox: impl Iterator<Item = Message>,
        rng: &mut Stream,
    ) {
        self.took.clear();
        self.ark_received = ark.is_some() || ctx.ark_cycle;
        let gps = self.receive(ctx, ark, inbox, rng);
        if let Some(p) = ctx.program {
            self.refresh_clocks(ctx);
            if ctx.step_rules {
                self.step_rules(p, ctx, rng);
            }
            if ctx.ticks > self.last_update + p.update_ticks {
                if !matches!(self.goal, Some(Goal::Resample { .. })) {
                    self.last_update = ctx.ticks;
                    self.update(p, ctx, rng);
                } else if p.listen_while_resampling {
                    self.last_update = ctx.ticks;
                    self.update_social(p, ctx, rng);
                }
            }
            if ctx.ticks > self.last_broadcast + p.broadcast_ticks {
                self.last_broadcast = ctx.ticks;
                let values = (&self.memory[..], &self.inputs[..]);
                self.tx = decide::shares(p, self.state, self.estimate, values, ctx.t, rng)
                    .then(|| self.broadcast());
            }
            if self.running.is_some() {
                self.run_actions(p, ctx, rng);
            }
        }
        self.move_on(ctx, gps, rng);
    }

    /// The `when` and `on ark message` rules of this control step.
    fn step_rules(&mut self, p: &Program, ctx: &Context, rng: &mut Stream) {
        let view = self.view(ctx, false);
        if let Some(c) = decide::decide_step(p, &view, self.ark_received, rng) {
            self.take(p, &c, ctx, rng);
        }
    }

    /// Messages in: the ARK's first, then the neighbours' (the last one wins). Returns a GPS
    /// fix if one arrived.
    fn receive(
        &mut self,
        ctx: &Context,
        ark: Option<ArkMessage>,
        inbox: impl Iterator<Item = Message>,
        rng: &mut Stream,
    ) -> Option<(i32, i32, i32)> {
        let mut gps = None;
        match ark {
            Some(ArkMessage::Discovery(site)) => {
                // A robot at a site that has gone sees that it is not there: estimate 0.
                let gone = ctx.sites.gone(site);
                let q = if gone {
                    0.0
                } else {
                    decide::sense(ctx.program, ctx.sites.specs[site].quality, rng)
                };
                let own = ctx.program.and_then(|p| p.state_site[self.state as usize]) == Some(site);
                let reestimate = ctx.program.is_some_and(|p| p.reestimate);
                match self.goal {
                    Some(Goal::Resample { site: s, .. }) if s == site => {
                        self.estimate = q;
                        self.goal = None;
                        self.steer = None;
                        self.go_away_after_resample(ctx, site, rng);
                    }
                    _ if own && reestimate => self.estimate = q,
                    _ if !gone => self.discovered = Some((site, q)),
                    _ => {}
                }
            }
            Some(ArkMessage::Gps {
                column: x,
                row: y,
                heading,
            }) => gps = Some((x, y, heading)),
            None => {}
        }
        let listening = ctx.program.is_some_and(|p| p.listen_while_resampling);
        if matches!(self.goal, Some(Goal::Resample { .. })) && !listening {
            return gps;
        }
        for m in inbox {
            self.last_message = Some(m);
        }
        gps
    }

    /// The decision update ([`decide`]); a rule taken on a message adopts the sender's
    /// estimate (second-hand), unless the robot goes to resample.
    fn update(&mut self, p: &Program, ctx: &Context, rng: &mut Stream) {
        let view = self.view(ctx, true);
        if let Some(c) = decide::decide(p, &view, rng) {
            self.take(p, &c, ctx, rng);
        }
        self.discovered = None;
        self.last_message = None;
        self.arrived = false;
    }

    /// On the way to resample (`listen while resampling`): only the message rules.
    fn update_social(&mut self, p: &Program, ctx: &Context, rng: &mut Stream) {
        let view = self.view(ctx, false);
        if let Some(c) = decide::decide_social(p, &view, rng) {
            self.take(p, &c, ctx, rng);
        }
        self.discovered = None;
        self.last_message = None;
    }

    /// What the robot knows at an update (the site it found only when `with_found`).
    fn view(&self, ctx: &Context, with_found: bool) -> View<'_> {
        View {
            state: self.state,
            estimate: self.estimate,
            memory: &self.memory,
            inputs: &self.inputs,
            found: self
                .discovered
                .filter(|_| with_found)
                .map(|(site, estimate)| Found { site, estimate }),
            heard: self.last_message,
            arrived: self.arrived,
            t: ctx.t,
            quantum: ctx.quantum,
        }
    }

    fn take(&mut self, p: &Program, c: &Choice, ctx: &Context, rng: &mut Stream) {
        let (r, estimate) = (&p.rules[c.rule], c.estimate);
        // `return` with nothing interrupted stays where it is.
        let Some(to) = self.target(r) else {
            return;
        };
        decide::remember(p, c, &mut self.memory, &self.inputs, ctx.t);
        self.took.push(c.rule as u32);
        self.enter(p, to, ctx, rng);
        let site = p.state_site[to as usize];
        self.estimate = decide::estimate_after(p, to, estimate);
        self.goal = None;
        self.steer = None;
        match r.after {
            Some(AfterSpec::GoAway(d)) => {
                let from = site.map(|s| site_cell(ctx, s));
                self.goal = Some(away_goal(ctx, d, from, rng));
            }
            Some(AfterSpec::GoTo(x, y)) => {
                let n = ctx.gps_cells - 1;
                self.goal = Some(Goal::Away {
                    column: cell_of(x, ctx.cell).clamp(0, n),
                    row: cell_of(y, ctx.cell).clamp(0, n),
                });
            }
            Some(AfterSpec::Resample) => {
                if let Some(s) = site {
                    let (x, y) = site_cell(ctx, s);
                    self.estimate = 0.0;
                    self.goal = Some(Goal::Resample {
                        site: s,
                        column: x,
                        row: y,
                    });
                }
            }
            None => {}
        }
    }

    /// Where rule `r` takes the robot: its state, or the one the last interrupt left (for
    /// `return`, `None` if there is none); an interrupt from another state saves it.
    fn target(&mut self, r: &crate::ir::program::Rule) -> Option<u32> {
        if r.to == RETURN {
            return self.saved.take();
        }
        if r.interrupt && self.state != r.to {
            self.saved = Some(self.state);
        }
        Some(r.to)
    }

    /// After resampling, a robot leaves the site as it does after a discovery, if the
    /// behaviour says how far.
    fn go_away_after_resample(&mut self, ctx: &Context, site: usize, rng: &mut Stream) {
        let Some(p) = ctx.program else {
            return;
        };
        let d = p.rules.iter().find_map(|r| match r.after {
            Some(AfterSpec::GoAway(d)) => Some(d),
            _ => None,
        });
        if let Some(d) = d {
            self.goal = Some(away_goal(ctx, d, Some(site_cell(ctx, site)), rng));
        }
    }

    fn broadcast(&self) -> Message {
        Message {
            sender_state: self.state,
            estimate: self.estimate,
        }
    }

    /// Motors and LED for the next step: navigation when the robot has a goal, the
    /// exploration walk otherwise.
    fn move_on(&mut self, ctx: &Context, gps: Option<(i32, i32, i32)>, rng: &mut Stream) {
        if let Some(goal) = self.goal {
            self.led = RED;
            if let Some((x, y, heading)) = gps {
                self.navigate(goal, (x, y, heading), ctx, rng);
            }
            if self.goal.is_some() {
                self.motors = match self.steer {
                    Some(s) if ctx.ticks < s.turn_until => turn(s.left),
                    Some(_) => Motors::Forward,
                    None => self.motors,
                };
                return;
            }
        }
        self.led = self
            .led_override
            .or_else(|| ctx.program.and_then(|p| p.leds[self.state as usize]))
            .unwrap_or([0, 0, 0]);
        // The walk advances even while an action drives the motors (its draws stay where
        // they were without actions).
        let walk = self.walk.motors(ctx.motion, ctx.ticks, rng);
        self.motors = self
            .running
            .as_ref()
            .and_then(|r| r.motors())
            .unwrap_or(walk);
    }

    /// On a GPS fix: arrived, or head straight on, or turn toward the goal (thesis ch. 4).
    fn navigate(
        &mut self,
        goal: Goal,
        (x, y, heading): (i32, i32, i32),
        ctx: &Context,
        rng: &mut Stream,
    ) {
        let (gx, gy) = match goal {
            Goal::Away { column, row } | Goal::Resample { column, row, .. } => (column, row),
        };
        if (x, y) == (gx, gy) {
            match goal {
                Goal::Away { .. } => {
                    self.arrived = true;
                    self.goal = None;
                    self.steer = None;
                    self.walk = self.walk.resume(ctx.motion, ctx.ticks, rng);
                }
                Goal::Resample { .. } => {
                    self.steer = None;
                    self.motors = Motors::Stop;
                }
            }
            return;
        }
        let bearing = ((gy - y) as f64).atan2((gx - x) as f64).to_degrees();
        let facing = heading as f64 * HEADING_STEP_DEGREES;
        let off = (bearing - facing + 180.0).rem_euclid(360.0) - 180.0;
        self.steer = Some(if off.abs() <= NAV_STRAIGHT_ON_DEGREES {
            // A turn that ends now: straight on.
            Steer {
                left: true,
                turn_until: ctx.ticks,
            }
        } else {
            Steer {
                left: off > 0.0,
                turn_until: ctx.ticks + off.abs() / NAV_DEGREES_PER_SECOND * NAV_TICKS_PER_SECOND,
            }
        });
    }
}

/// The thesis's navigation code drives straight on when the goal's bearing is within this
/// many degrees of the heading (a GPS heading is only good to 12 degrees).
const NAV_STRAIGHT_ON_DEGREES: f64 = 20.0;
/// The turn rate the navigation code assumes when it times a turn: the default `turn_rate`
/// (45 degrees per second) as the code writes it; a robot set to turn at another rate
/// mistimes its turns, as a real one would.
const NAV_DEGREES_PER_SECOND: f64 = 45.0;
/// The thesis's navigation code times a turn of |angle| at 45 degrees per second counting
/// 30 ticks per second, not the clock's 31 (thesis ch. 4): kept, since the turn
/// lengths it produces are what the published runs did.
const NAV_TICKS_PER_SECOND: f64 = 30.0;

fn cell_of(v: f64, cell: f64) -> i32 {
    (v / cell).ceil() as i32 - 1
}

fn site_cell(ctx: &Context, site: usize) -> (i32, i32) {
    let s = &ctx.sites.specs[site];
    (cell_of(s.x, ctx.cell), cell_of(s.y, ctx.cell))
}

/// A random GPS cell more than `d` away from the cell `from` (the site the robot is at:
/// it knows the site's position, not its own), drawn by rejection on the grid.
fn away_goal(ctx: &Context, d: f64, from: Option<(i32, i32)>, rng: &mut Stream) -> Goal {
    let n = ctx.gps_cells.max(1);
    let min_cells = d / ctx.cell;
    for _ in 0..1000 {
        let gx = (rng.uniform() * n as f64) as i32;
        let gy = (rng.uniform() * n as f64) as i32;
        let far = match from {
            Some((x, y)) => (((gx - x).pow(2) + (gy - y).pow(2)) as f64).sqrt() > min_cells,
            None => true,
        };
        if far {
            return Goal::Away {
                column: gx.min(n - 1),
                row: gy.min(n - 1),
            };
        }
    }
    Goal::Away { column: 0, row: 0 }
}

#[cfg(test)]
mod tests {
    use super::NAV_DEGREES_PER_SECOND;
    use crate::backend::kilobot::motion::Drive;

    /// Navigation times its turns right only for robots that turn at the default rate.
    #[test]
    fn navigation_assumes_the_default_turn_rate() {
        let default = Drive::default().turn_rate.to_degrees();
        assert!(
            (default - NAV_DEGREES_PER_SECOND).abs() < 1e-12,
            "{default}"
        );
    }
}
