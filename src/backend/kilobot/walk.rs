//! The exploration motion of a robot that is not navigating (the movement machine of the
//! thesis's Fig 4.4 without its navigation states): stopped, straight on, the built-in
//! random walk, or a user's motion machine ([`MotionProgram`]), which runs beside the
//! decision machine.
//!
//! A motion machine starts every robot in its first state at t = 0. Entering a state draws
//! its turn side (for `turn either`, 50/50) and then its duration (uniform in [lo, hi], or
//! as the Kilobot's 8-bit `rand_soft() % span` with `kilobot { rand_soft = 1 }`);
//! when the duration is up the robot enters the state's `then` state (a chain of
//! zero-length states is followed at most once round the machine per step). A `when` entry
//! puts the machine into its state as soon as the decision machine enters the named
//! decision state. Navigation (`after ... go away | go to | resample`) overrides the motors;
//! on arrival the machine re-enters the state it is in, with a fresh duration.

use super::motion::Motors;
use super::setup::{Motion, MotionProgram};
use crate::ast::{MotorAction, TurnSide};
use crate::rng::Stream;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Walk {
    /// The built-in random walk: straight on until this tick, then a turn.
    Straight {
        until: f64,
    },
    Turn {
        left: bool,
        until: f64,
    },
    /// A motion machine in `state` (turning left if it turns) until this tick.
    Machine {
        state: usize,
        left: bool,
        until: f64,
    },
}

impl Walk {
    /// The walk at t = 0 (all robots start together).
    pub fn start(motion: &Motion, rng: &mut Stream) -> Walk {
        match motion {
            Motion::RandomWalk { straight, .. } => Walk::Straight { until: *straight },
            Motion::Machine(m) => enter(m, 0, 0.0, rng),
            Motion::Stop | Motion::Straight => Walk::Straight { until: 0.0 },
        }
    }

    /// The walk after navigation ends at `ticks`: the random walk turns first; a motion
    /// machine re-enters its state.
    pub fn resume(self, motion: &Motion, ticks: f64, rng: &mut Stream) -> Walk {
        match (motion, self) {
            (Motion::Machine(m), Walk::Machine { state, .. }) => enter(m, state, ticks, rng),
            _ => Walk::Straight { until: ticks },
        }
    }

    /// The decision machine entered `decision_state`: a motion machine's `when` entry for
    /// it takes effect now.
    pub fn on_decision(
        self,
        motion: &Motion,
        decision_state: u32,
        ticks: f64,
        rng: &mut Stream,
    ) -> Walk {
        match motion {
            Motion::Machine(m) => match m.when.iter().find(|(d, _)| *d == decision_state) {
                Some(&(_, to)) => enter(m, to, ticks, rng),
                None => self,
            },
            _ => self,
        }
    }

    /// Advance the walk to `ticks` and give the motors for this step.
    pub fn motors(&mut self, motion: &Motion, ticks: f64, rng: &mut Stream) -> Motors {
        match motion {
            Motion::Stop => Motors::Stop,
            Motion::Straight => Motors::Forward,
            Motion::RandomWalk {
                straight,
                turn_min,
                turn_max,
                draw,
            } => {
                match *self {
                    Walk::Straight { until } if ticks >= until => {
                        let left = rng.uniform() < 0.5;
                        let d = draw.draw(*turn_min, *turn_max, rng);
                        *self = Walk::Turn {
                            left,
                            until: ticks + d,
                        };
                    }
                    Walk::Turn { until, .. } if ticks >= until => {
                        *self = Walk::Straight {
                            until: ticks + straight,
                        };
                    }
                    _ => {}
                }
                match *self {
                    Walk::Turn { left, .. } => turn(left),
                    _ => Motors::Forward,
                }
            }
            Motion::Machine(m) => {
                for _ in 0..m.states.len() {
                    let Walk::Machine { state, until, .. } = *self else {
                        *self = enter(m, 0, ticks, rng);
                        continue;
                    };
                    match m.states[state].then {
                        Some((_, _, next)) if ticks >= until => *self = enter(m, next, ticks, rng),
                        _ => break,
                    }
                }
                match *self {
                    Walk::Machine { state, left, .. } => match m.states[state].action {
                        MotorAction::Forward => Motors::Forward,
                        MotorAction::Stop => Motors::Stop,
                        MotorAction::Turn(_) => turn(left),
                    },
                    _ => Motors::Stop,
                }
            }
        }
    }
}

/// Enter motion state k at `ticks`: draw the turn side (if either way), then the duration.
fn enter(m: &MotionProgram, k: usize, ticks: f64, rng: &mut Stream) -> Walk {
    let step = &m.states[k];
    let left = match step.action {
        MotorAction::Turn(Some(TurnSide::Left)) => true,
        MotorAction::Turn(Some(TurnSide::Right)) => false,
        MotorAction::Turn(None) => rng.uniform() < 0.5,
        MotorAction::Forward | MotorAction::Stop => false,
    };
    let until = match step.then {
        Some((lo, hi, _)) if hi > lo => ticks + m.draw.draw(lo, hi, rng),
        Some((lo, _, _)) => ticks + lo,
        None => f64::INFINITY,
    };
    Walk::Machine {
        state: k,
        left,
        until,
    }
}

pub fn turn(left: bool) -> Motors {
    if left {
        Motors::TurnLeft
    } else {
        Motors::TurnRight
    }
}
