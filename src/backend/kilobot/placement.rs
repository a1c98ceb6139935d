//! Initial placements of robots. [`concentric_polygons`] is the Fig 3.8 dense-swarm layout
//! as thesis Fig 3.8 fixes it: 4 + 8 + 16 + 22 robots on radii 0.033, 0.066, 0.132 and
//! 0.264 m, one vertex of every ring on the +x axis, robots evenly spaced and facing the
//! centre. The **disc centres** lie on the radii; the poses returned are the tracked
//! origins (axle midpoints), 9.2 mm further out, behind each disc centre.

use super::motion::Pose;
use super::world::ECCENTRICITY;

/// (robots, radius in m) per ring, inner to outer.
pub const FIG_3_8_RINGS: [(usize, f64); 4] = [(4, 0.033), (8, 0.066), (16, 0.132), (22, 0.264)];

/// Robots on concentric regular polygons around `centre`, disc centres on the radii, each
/// facing the centre.
pub fn concentric_polygons(centre: (f64, f64), rings: &[(usize, f64)]) -> Vec<Pose> {
    rings
        .iter()
        .flat_map(|&(count, radius)| {
            (0..count).map(move |k| {
                let angle = k as f64 * std::f64::consts::TAU / count as f64;
                // Facing the centre, the origin sits behind the disc centre: further out.
                let origin_radius = radius + ECCENTRICITY;
                let (x, y) = (
                    centre.0 + origin_radius * angle.cos(),
                    centre.1 + origin_radius * angle.sin(),
                );
                Pose {
                    x,
                    y,
                    theta: angle + std::f64::consts::PI,
                }
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::kilobot::world::{BODY_RADIUS, disc_centre};

    #[test]
    fn the_fig_3_8_layout_has_fifty_robots_none_overlapping() {
        let poses = concentric_polygons((1.5, 1.5), &FIG_3_8_RINGS);
        assert_eq!(poses.len(), 50);
        let mut closest = f64::INFINITY;
        for i in 0..poses.len() {
            for j in 0..i {
                let (a, b) = (disc_centre(poses[i]), disc_centre(poses[j]));
                closest = closest.min(((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt());
            }
        }
        // Inner and second-ring robots at the same angle touch.
        assert!(
            (closest - 2.0 * BODY_RADIUS).abs() < 1e-9,
            "closest disc centres {closest}"
        );
    }

    #[test]
    fn disc_centres_lie_on_the_ring_radii() {
        let poses = concentric_polygons((0.5, -0.25), &FIG_3_8_RINGS);
        let mut k = 0;
        for &(count, radius) in &FIG_3_8_RINGS {
            for p in &poses[k..k + count] {
                let (cx, cy) = disc_centre(*p);
                let r = ((cx - 0.5).powi(2) + (cy + 0.25).powi(2)).sqrt();
                assert!(
                    (r - radius).abs() < 1e-12,
                    "disc centre at {r}, ring {radius}"
                );
            }
            k += count;
        }
    }

    #[test]
    fn robots_face_the_centre() {
        for p in concentric_polygons((0.0, 0.0), &FIG_3_8_RINGS) {
            let towards = (-p.y).atan2(-p.x);
            let diff = (p.theta - towards).rem_euclid(std::f64::consts::TAU);
            assert!(diff < 1e-9 || (std::f64::consts::TAU - diff) < 1e-9);
        }
    }
}
