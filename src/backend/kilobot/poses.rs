//! The swarm's tracked poses after a control step, as the ARK, the sensors and the
//! recorder read them: each robot's origin, and its heading kept as the body's rotation
//! (cosine and sine) until an angle is asked for. Only a GPS message, a heading sensor, the
//! ch. 6 ARK cycle and the recorded tracks read the angle, and an `atan2` for every robot
//! at every step was 3.5 % of a Fig 4.8 run's time. The angle, once asked for, is exactly
//! the one [`Pose`] always had (`atan2(sin, cos)`), so the outputs do not change.
//! May import: [`super::motion`].

use super::motion::Pose;
use std::cell::Cell;

/// One robot's tracked pose with its heading as a rotation.
#[derive(Clone, Debug)]
struct Tracked {
    x: f64,
    y: f64,
    cos: f64,
    sin: f64,
    /// The heading angle once computed this step; NaN until then.
    theta: Cell<f64>,
}

/// The tracked poses of every robot (see the module docs).
#[derive(Clone, Debug, Default)]
pub struct Poses {
    robots: Vec<Tracked>,
}

impl Poses {
    /// Poses given with their angles (the placement).
    pub fn from_poses(poses: &[Pose]) -> Poses {
        let robots = poses
            .iter()
            .map(|p| {
                let (sin, cos) = p.theta.sin_cos();
                Tracked {
                    x: p.x,
                    y: p.y,
                    cos,
                    sin,
                    theta: Cell::new(p.theta),
                }
            })
            .collect();
        Poses { robots }
    }

    pub fn clear(&mut self) {
        self.robots.clear();
    }

    /// Add a robot at origin (x, y) whose body is turned by the rotation (cos, sin).
    pub fn push(&mut self, x: f64, y: f64, (cos, sin): (f64, f64)) {
        let theta = Cell::new(f64::NAN);
        self.robots.push(Tracked {
            x,
            y,
            cos,
            sin,
            theta,
        });
    }

    pub fn len(&self) -> usize {
        self.robots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.robots.is_empty()
    }

    /// Robot i's origin.
    pub fn position(&self, i: usize) -> (f64, f64) {
        let r = &self.robots[i];
        (r.x, r.y)
    }

    /// Every robot's origin, in robot order.
    pub fn positions(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.robots.iter().map(|r| (r.x, r.y))
    }

    /// Robot i's heading angle, radians in (-pi, pi].
    pub fn theta(&self, i: usize) -> f64 {
        let r = &self.robots[i];
        let known = r.theta.get();
        if !known.is_nan() {
            return known;
        }
        let theta = r.sin.atan2(r.cos);
        r.theta.set(theta);
        theta
    }

    /// Robot i's pose, angle included.
    pub fn pose(&self, i: usize) -> Pose {
        let (x, y) = self.position(i);
        Pose {
            x,
            y,
            theta: self.theta(i),
        }
    }

    /// Every robot's pose, in robot order.
    pub fn iter(&self) -> impl Iterator<Item = Pose> + '_ {
        (0..self.len()).map(|i| self.pose(i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_angle_is_the_rotations_and_placed_poses_keep_theirs() {
        let mut poses = Poses::default();
        let turned = 2.5f64;
        poses.push(0.1, 0.2, (turned.cos(), turned.sin()));
        assert_eq!(poses.theta(0), turned.sin().atan2(turned.cos()));
        assert!((poses.theta(0) - turned).abs() < 1e-12);
        // Asked again, the same bits.
        assert_eq!(poses.pose(0).theta, poses.theta(0));
        assert_eq!(poses.position(0), (0.1, 0.2));
        let placed = Poses::from_poses(&[Pose {
            x: 1.0,
            y: 2.0,
            theta: 7.0,
        }]);
        assert_eq!(placed.theta(0), 7.0, "a placed heading is kept as given");
    }
}
