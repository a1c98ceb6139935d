//! A robot's per-state actions (`entry S: ...`, `while S: ...`): on entering a state it
//! runs the entry list in order, then repeats the `while` list for as long as it stays.
//! `led`, `set` and `go` take no time; a motion holds the motors until its end: `for D`
//! ends at the first step at which the clock has passed the start by more than D (ticks
//! compared with `>`, as the thesis's code does), `until C` at the first step at which C
//! holds, an open `pivot toward A` after the time a pivot of |A| takes at 45 degrees per
//! second (0.69 ticks per degree), an open `forward`/`stop`/`pivot` never. A pivot's side
//! (`either`, or `toward` exactly behind) is a fair coin, and a `uniform` duration a draw,
//! both when the motion starts. When the lists are done the experiment's `motion` drives
//! again. A robot runs at most [`MAX_ACTIONS_PER_STEP`] actions in one step.
//! May import: foundation, `ir`, `agents`, this back-end.

use super::motion::Motors;
use super::robot::{Context, Robot};
use super::walk::turn;
use crate::ir::program::{Action, CONTEXT, End, Move, Program};
use crate::rng::Stream;
use crate::units::TICK_RATE;

/// Instantaneous actions (and `go`s) one robot may run in one control step: a `while`
/// list of only `led`/`set` would otherwise never yield (lowering rejects one; this keeps
/// `go` loops between states finite too).
pub const MAX_ACTIONS_PER_STEP: usize = 64;

/// The pivot rate a `pivot toward` is timed at (the default `turn_rate`), degrees per s.
const TOWARD_DEGREES_PER_SECOND: f64 = 45.0;

#[derive(Clone, Debug, PartialEq)]
pub struct Running {
    /// In the `while` list (else the entry list).
    repeating: bool,
    index: usize,
    /// The motion in progress: its motors and when it ends.
    motion: Option<(Motors, Until)>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Until {
    Never,
    /// After this tick (`>`).
    Tick(f64),
    /// When the action's condition holds.
    Condition,
}

impl Running {
    /// The actions a robot starts on entering `state`, if it has any.
    pub fn on_entry(p: &Program, state: u32) -> Option<Running> {
        let s = state as usize;
        let repeating = if !p.entry[s].is_empty() {
            false
        } else if !p.during[s].is_empty() {
            true
        } else {
            return None;
        };
        Some(Running {
            repeating,
            index: 0,
            motion: None,
        })
    }

    /// The motors a motion in progress holds.
    pub fn motors(&self) -> Option<Motors> {
        self.motion.map(|(m, _)| m)
    }

    fn list<'p>(&self, p: &'p Program, state: u32) -> &'p [Action] {
        let s = state as usize;
        if self.repeating {
            &p.during[s]
        } else {
            &p.entry[s]
        }
    }
}

impl Robot {
    /// Run the state's actions up to the next motion that has not ended.
    pub(super) fn run_actions(&mut self, p: &Program, ctx: &Context, rng: &mut Stream) {
        for _ in 0..MAX_ACTIONS_PER_STEP {
            let Some(run) = self.running.clone() else {
                return;
            };
            let list = run.list(p, self.state);
            let Some(action) = list.get(run.index) else {
                self.running = (!p.during[self.state as usize].is_empty()).then_some(Running {
                    repeating: true,
                    index: 0,
                    motion: None,
                });
                continue;
            };
            if !self.act(p, action, run, ctx, rng) {
                return;
            }
        }
    }

    /// One action; false when a motion holds the robot at this step.
    fn act(
        &mut self,
        p: &Program,
        action: &Action,
        mut run: Running,
        ctx: &Context,
        rng: &mut Stream,
    ) -> bool {
        let next = |mut run: Running| {
            run.index += 1;
            run.motion = None;
            Some(run)
        };
        match action {
            Action::Led(c) => {
                self.led_override = Some(*c);
                self.running = next(run);
            }
            Action::LedOf(channels) => {
                let (c, len) = self.context();
                let channel =
                    |e: &crate::ir::Ex| e.eval_f(&c[..len], ctx.t).round().clamp(0.0, 3.0) as u8;
                self.led_override = Some([
                    channel(&channels[0]),
                    channel(&channels[1]),
                    channel(&channels[2]),
                ]);
                self.running = next(run);
            }
            Action::Set(k, value) => {
                let (c, len) = self.context();
                self.memory[*k as usize] = value.eval_f(&c[..len], ctx.t);
                self.running = next(run);
            }
            // Entering the state starts its own actions.
            Action::Go(s) => self.enter(p, *s, ctx, rng),
            Action::Move { motion, end } => {
                let started = match run.motion {
                    Some(m) => m,
                    None => self.start_motion(motion, end, ctx, rng),
                };
                run.motion = Some(started);
                if !self.motion_ended(started.1, end, ctx) {
                    self.running = Some(run);
                    return false;
                }
                self.running = next(run);
            }
        }
        true
    }

    fn start_motion(
        &self,
        m: &Move,
        end: &End,
        ctx: &Context,
        rng: &mut Stream,
    ) -> (Motors, Until) {
        let (c, len) = self.context();
        let context = &c[..len];
        let (motors, natural) = match m {
            Move::Forward => (Motors::Forward, Until::Never),
            Move::Stop => (Motors::Stop, Until::Never),
            Move::Pivot(side) => (
                turn(side.unwrap_or_else(|| rng.uniform() < 0.5)),
                Until::Never,
            ),
            Move::Toward(angle) => toward(angle.eval_f(context, ctx.t), ctx.ticks, rng),
        };
        let until = match end {
            End::Open => natural,
            End::For(d) => Until::Tick(ctx.ticks + d.eval_f(context, ctx.t) * TICK_RATE),
            End::Uniform(lo, hi) => {
                Until::Tick(ctx.ticks + (lo + rng.uniform() * (hi - lo)) * TICK_RATE)
            }
            End::Until(_) => Until::Condition,
        };
        (motors, until)
    }

    fn motion_ended(&self, until: Until, end: &End, ctx: &Context) -> bool {
        match (until, end) {
            (Until::Never, _) => false,
            (Until::Tick(t), _) => ctx.ticks > t,
            (Until::Condition, End::Until(c)) => {
                let (context, len) = self.context();
                c.eval_f(&context[..len], ctx.t) != 0.0
            }
            (Until::Condition, _) => false,
        }
    }

    /// The robot's context: its estimate, memory and inputs (slot 1, the sender's
    /// estimate, is 0 outside a message rule).
    fn context(&self) -> ([f64; CONTEXT], usize) {
        let mut c = [0.0; CONTEXT];
        c[0] = self.estimate;
        let len = crate::agents::decide::fill(&mut c, &self.memory, &self.inputs);
        (c, len)
    }
}

/// A pivot toward `angle` (radians, counter-clockwise): the side by its sign (a coin at
/// exactly pi), ending after |angle| at [`TOWARD_DEGREES_PER_SECOND`]; facing it
/// already, it ends at once.
fn toward(angle: f64, ticks: f64, rng: &mut Stream) -> (Motors, Until) {
    let pi = std::f64::consts::PI;
    let a = (angle + pi).rem_euclid(2.0 * pi) - pi;
    if a == 0.0 {
        return (Motors::Stop, Until::Tick(f64::NEG_INFINITY));
    }
    let left = if a.abs() == pi {
        rng.uniform() < 0.5
    } else {
        a > 0.0
    };
    let duration = a.abs().to_degrees() / TOWARD_DEGREES_PER_SECOND * TICK_RATE;
    (turn(left), Until::Tick(ticks + duration))
}

#[cfg(test)]
mod tests {
    use super::{Until, toward};
    use crate::backend::kilobot::motion::Motors;
    use crate::rng::Stream;

    /// 45 degrees left take 31 ticks (one second at 45 degrees per second), 90 right 62;
    /// facing the angle ends at once; right behind, a coin picks the side (both occur)
    /// and the turn takes 124 ticks.
    #[test]
    fn a_pivot_toward_an_angle_picks_its_side_and_time_from_the_angle() {
        let pi = std::f64::consts::PI;
        let mut rng = Stream::new(1, 0, 0);
        assert_eq!(
            toward(pi / 4.0, 100.0, &mut rng),
            (Motors::TurnLeft, Until::Tick(131.0))
        );
        let (m, until) = toward(-pi / 2.0 + 2.0 * pi * 3.0, 0.0, &mut rng);
        assert_eq!(m, Motors::TurnRight);
        assert!(matches!(until, Until::Tick(t) if (t - 62.0).abs() < 1e-9));
        assert_eq!(toward(0.0, 5.0, &mut rng).1, Until::Tick(f64::NEG_INFINITY));
        let sides: Vec<Motors> = (0..40).map(|_| toward(pi, 0.0, &mut rng).0).collect();
        assert!(sides.contains(&Motors::TurnLeft) && sides.contains(&Motors::TurnRight));
        assert!(matches!(toward(-pi, 0.0, &mut rng).1, Until::Tick(t) if (t - 124.0).abs() < 1e-9));
    }
}
