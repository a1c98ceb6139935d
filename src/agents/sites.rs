//! Option sites as agents perceive them: where they are (declared, or placed at random per
//! run), their quality, and their timed changes (`at T: option[1] appears | disappears |
//! quality q | swap option[2] and option[3]`), applied as time passes.

use crate::ir::RunError;
use crate::rng::Stream;

pub use crate::ir::sites::{SiteEvent, SiteEventKind, SiteSpec};

/// Whether agents can perceive a site.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Presence {
    /// Not yet appeared: invisible.
    Hidden,
    Present,
    /// Disappeared: an agent at the site notices it has gone (its estimate becomes 0), but
    /// nobody can adopt it.
    Gone,
}

/// The sites of one run, as they are now.
#[derive(Clone, Debug)]
pub struct Sites {
    pub specs: Vec<SiteSpec>,
    pub presence: Vec<Presence>,
    events: Vec<SiteEvent>,
    next_event: usize,
}

impl Sites {
    /// At t = 0: a site that appears later is hidden until then.
    pub fn new(specs: Vec<SiteSpec>, events: &[SiteEvent]) -> Sites {
        let presence = (0..specs.len())
            .map(|k| {
                let appears = events
                    .iter()
                    .any(|e| e.site == k && e.kind == SiteEventKind::Appear);
                if appears {
                    Presence::Hidden
                } else {
                    Presence::Present
                }
            })
            .collect();
        let mut events = events.to_vec();
        events.sort_by(|a, b| a.time.total_cmp(&b.time));
        let mut sites = Sites {
            specs,
            presence,
            events,
            next_event: 0,
        };
        sites.advance(0.0);
        sites
    }

    /// Apply every change due at or before `t`. Returns whether anything changed.
    pub fn advance(&mut self, t: f64) -> bool {
        let mut changed = false;
        while let Some(e) = self.events.get(self.next_event).copied() {
            if e.time > t + 1e-9 {
                break;
            }
            // An appearance at t = 0 is just a site that is there from the start.
            match e.kind {
                SiteEventKind::Appear => self.presence[e.site] = Presence::Present,
                SiteEventKind::Disappear => self.presence[e.site] = Presence::Gone,
                SiteEventKind::Quality(q) => self.specs[e.site].quality = q,
                SiteEventKind::Swap(other) => {
                    let q = self.specs[e.site].quality;
                    self.specs[e.site].quality = self.specs[other].quality;
                    self.specs[other].quality = q;
                }
            }
            self.next_event += 1;
            changed = true;
        }
        changed
    }

    /// Can agents sense this site at all (present or gone)?
    pub fn visible(&self, k: usize) -> bool {
        self.presence[k] != Presence::Hidden
    }

    pub fn gone(&self, k: usize) -> bool {
        self.presence[k] == Presence::Gone
    }
}

/// Place the `random` sites uniformly in a `width` x `height` region, each at least its
/// radius from the edges unless the region is periodic (`torus`), no two closer than the
/// sum of their radii (on the torus: by the wrapped distance), by rejection. An error when
/// 10,000 tries do not fit them: lowering checks that each site fits the arena alone, not
/// that they fit together, so a crowded arena fails here, in the run.
pub fn place_random(
    sites: &mut [SiteSpec],
    width: f64,
    height: f64,
    torus: bool,
    rng: &mut Stream,
) -> Result<(), RunError> {
    place_each(sites, width, height, torus, rng).ok_or_else(|| {
        RunError::new(
            "the sites placed `at random` do not fit in the arena without overlapping".to_string(),
        )
    })
}

/// [`place_random`]'s rejection sampling; `None` when a site does not fit.
fn place_each(
    sites: &mut [SiteSpec],
    width: f64,
    height: f64,
    torus: bool,
    rng: &mut Stream,
) -> Option<()> {
    for k in 0..sites.len() {
        if !sites[k].random {
            continue;
        }
        let r = sites[k].radius;
        let (lo_x, lo_y, span_x, span_y) = if torus {
            (0.0, 0.0, width, height)
        } else {
            (r, r, width - 2.0 * r, height - 2.0 * r)
        };
        if span_x < 0.0 || span_y < 0.0 {
            return None;
        }
        let mut placed = false;
        for _ in 0..10_000 {
            let x = lo_x + rng.uniform() * span_x.max(0.0);
            let y = lo_y + rng.uniform() * span_y.max(0.0);
            // Against the fixed sites and the random ones already placed.
            let clear = sites.iter().enumerate().all(|(j, o)| {
                if j == k || (o.random && j > k) {
                    return true;
                }
                let (mut dx, mut dy) = ((x - o.x).abs(), (y - o.y).abs());
                if torus {
                    dx = dx.min(width - dx);
                    dy = dy.min(height - dy);
                }
                dx.hypot(dy) >= r + o.radius
            });
            if clear {
                sites[k].x = x;
                sites[k].y = y;
                placed = true;
                break;
            }
        }
        if !placed {
            return None;
        }
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Discs and rectangles, with the boundary inside (DeMaMAS) or outside (the ARK).
    #[test]
    fn sites_contain_points_by_shape_and_boundary_rule() {
        let disc = SiteSpec {
            radius: 0.5,
            ..spec(1.0, false)
        };
        assert!(disc.contains(0.0, -0.5, false) && !disc.contains(0.0, -0.5, true));
        assert!(disc.contains(0.25, 0.25, true) && !disc.contains(0.375, 0.375, false));
        let rect = SiteSpec {
            half: Some((0.25, 0.0625)),
            ..spec(1.0, false)
        };
        assert!(rect.contains(0.2, -0.05, true) && rect.contains(-0.25, 0.0625, false));
        assert!(!rect.contains(-0.25, 0.0, true) && !rect.contains(0.0, 0.07, false));
    }

    fn spec(q: f64, random: bool) -> SiteSpec {
        SiteSpec {
            half: None,
            name: "s".into(),
            index: vec![1],
            x: 0.5,
            y: 0.5,
            random,
            radius: 0.2,
            quality: q,
        }
    }

    #[test]
    fn changes_apply_in_time_order() {
        let events = [
            SiteEvent {
                time: 20.0,
                site: 0,
                kind: SiteEventKind::Swap(1),
            },
            SiteEvent {
                time: 10.0,
                site: 1,
                kind: SiteEventKind::Appear,
            },
            SiteEvent {
                time: 30.0,
                site: 0,
                kind: SiteEventKind::Disappear,
            },
        ];
        let mut s = Sites::new(vec![spec(0.8, false), spec(0.4, false)], &events);
        assert!(s.visible(0) && !s.visible(1));
        assert!(!s.advance(9.0));
        assert!(s.advance(10.0) && s.visible(1));
        s.advance(25.0);
        assert_eq!((s.specs[0].quality, s.specs[1].quality), (0.4, 0.8));
        assert!(!s.gone(0));
        s.advance(30.0);
        assert!(s.gone(0) && s.visible(0));
    }

    #[test]
    fn random_sites_do_not_overlap_on_the_torus() {
        let mut rng = Stream::new(7, 0, 0);
        for _ in 0..50 {
            let mut sites = vec![spec(0.1, true), spec(0.2, true), spec(0.3, true)];
            place_random(&mut sites, 1.0, 1.0, true, &mut rng).unwrap();
            for a in 0..3 {
                for b in a + 1..3 {
                    let dx = (sites[a].x - sites[b].x).abs();
                    let dy = (sites[a].y - sites[b].y).abs();
                    let d = dx.min(1.0 - dx).hypot(dy.min(1.0 - dy));
                    assert!(d >= 0.4 - 1e-12, "{d}");
                }
            }
        }
    }
}
