//! Kilobot differential-drive kinematics with the thesis's motor mapping (thesis ch. 3,
//! the AK fork of the ARGoS plugin) and the wheel noise of eq 3.1.
//!
//! - both motors on: both wheels at the forward speed (`speed`, 1 cm/s);
//! - one motor on: the opposite wheel at ω0·L (`turn_rate`, 45 °/s, times the axle
//!   length), the other stopped, so the robot pivots about the stopped wheel and its origin
//!   translates;
//! - noise: each wheel's actual speed is f·(w + b), with b drawn once per wheel per robot
//!   from N(μ_b, σ_b) and f = 1 (no thesis experiment enables the per-step factor); noise
//!   applies whenever a motor is on, so a stopped wheel of a turning robot creeps at b.
//!
//! The pose is the tracked origin, the axle midpoint (9.2 mm behind the disc centre).

use crate::ir::catalogue::kilobot::default_of;

/// Axle length L (distance between the wheels), m.
pub const AXLE: f64 = 0.025;

/// The motor mapping a scenario may change (`kilobot { speed, turn_rate }`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Straight-line speed of both wheels, m/s.
    pub speed: f64,
    /// One-wheel turning rate, rad/s.
    pub turn_rate: f64,
}

impl Drive {
    /// The drive from the `kilobot { ... }` values, looked up by setting name.
    pub fn from_settings(value: impl Fn(&str) -> f64) -> Drive {
        Drive {
            speed: value("speed"),
            turn_rate: value("turn_rate"),
        }
    }
}

impl Default for Drive {
    /// The settings table's defaults: 1 cm/s and 45 degrees per second.
    fn default() -> Self {
        Drive::from_settings(default_of)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motors {
    Stop,
    Forward,
    /// Left motor on only: counter-clockwise pivot.
    TurnLeft,
    /// Right motor on only: clockwise pivot.
    TurnRight,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    /// Heading, radians, counter-clockwise from +x.
    pub theta: f64,
}

/// A robot's fixed wheel biases (m/s).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct WheelBias {
    pub left: f64,
    pub right: f64,
}

/// Commanded (left, right) wheel speeds for a motor state, m/s.
pub fn wheel_speeds(m: Motors, drive: Drive) -> (f64, f64) {
    let turn = drive.turn_rate * AXLE;
    match m {
        Motors::Stop => (0.0, 0.0),
        Motors::Forward => (drive.speed, drive.speed),
        Motors::TurnLeft => (0.0, turn),
        Motors::TurnRight => (turn, 0.0),
    }
}

/// Actual wheel speeds: the bias is added to both wheels whenever a motor is on.
pub fn actual_speeds(m: Motors, bias: WheelBias, drive: Drive) -> (f64, f64) {
    let (l, r) = wheel_speeds(m, drive);
    if m == Motors::Stop {
        (0.0, 0.0)
    } else {
        (l + bias.left, r + bias.right)
    }
}

/// Advance a pose by `dt` seconds at constant wheel speeds, integrating the arc exactly.
pub fn advance(p: Pose, (left, right): (f64, f64), dt: f64) -> Pose {
    let v = 0.5 * (left + right);
    let omega = (right - left) / AXLE;
    let turn = omega * dt;
    // Straight-line limit of the arc (also avoids dividing by a vanishing omega).
    let (dx, dy) = if turn.abs() < 1e-9 {
        let d = v * dt;
        (d * p.theta.cos(), d * p.theta.sin())
    } else {
        let radius = v / omega;
        (
            radius * ((p.theta + turn).sin() - p.theta.sin()),
            -radius * ((p.theta + turn).cos() - p.theta.cos()),
        )
    };
    Pose {
        x: p.x + dx,
        y: p.y + dy,
        theta: p.theta + turn,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_free_straight_motion_covers_v_t() {
        let mut p = Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.3,
        };
        for _ in 0..600 {
            let speeds = actual_speeds(Motors::Forward, WheelBias::default(), Drive::default());
            p = advance(p, speeds, 0.1);
        }
        let d2 = p.x * p.x + p.y * p.y;
        let v = Drive::default().speed;
        assert!((d2 - (v * 60.0).powi(2)).abs() < 1e-12, "{d2}");
    }

    #[test]
    fn a_one_wheel_turn_pivots_about_the_stopped_wheel_at_45_degrees_per_second() {
        let mut p = Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        };
        for _ in 0..20 {
            p = advance(
                p,
                actual_speeds(Motors::TurnLeft, WheelBias::default(), Drive::default()),
                0.1,
            );
        }
        // 2 s at 45 deg/s is a quarter turn about the left wheel at (0, L/2).
        assert!((p.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let (pivot_x, pivot_y) = (0.0, AXLE / 2.0);
        let r = ((p.x - pivot_x).powi(2) + (p.y - pivot_y).powi(2)).sqrt();
        assert!(
            (r - AXLE / 2.0).abs() < 1e-12,
            "the origin stays L/2 from the pivot"
        );
    }

    #[test]
    fn stepping_is_exact_whatever_the_step() {
        let speeds = actual_speeds(
            Motors::Forward,
            WheelBias {
                left: 0.001,
                right: -0.0005,
            },
            Drive::default(),
        );
        let one = advance(
            Pose {
                x: 0.1,
                y: -0.2,
                theta: 1.0,
            },
            speeds,
            6.0,
        );
        let mut many = Pose {
            x: 0.1,
            y: -0.2,
            theta: 1.0,
        };
        for _ in 0..60 {
            many = advance(many, speeds, 0.1);
        }
        assert!(
            (one.x - many.x).abs() < 1e-12
                && (one.y - many.y).abs() < 1e-12
                && (one.theta - many.theta).abs() < 1e-12
        );
    }

    /// Opposite biases turn a forward drive into a circle arc (speed v, rate (b_r - b_l)/L),
    /// which ends nearer the start than the straight v t.
    #[test]
    fn a_biased_robot_falls_short_of_v_t() {
        let sd = default_of("bias_sd");
        let bias = WheelBias {
            left: -sd,
            right: sd,
        };
        let start = Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        };
        let end = advance(
            start,
            actual_speeds(Motors::Forward, bias, Drive::default()),
            60.0,
        );
        let v = Drive::default().speed;
        assert!(end.x.hypot(end.y) < v * 60.0);
    }
}
