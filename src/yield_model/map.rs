//! The yield R of eq 6.4 over the (rho/rho_w, rho_w S) grid of Fig 6.8 and 6.9 for two
//! sources: x is the share of the workers on source A_1, y the number of workers. Written
//! as CSV for a heat map, with the best share for every worker count.

use super::source::{Congestion, Source};
use std::fmt::Write as _;

/// Grids larger than this are refused: 10 million points are a 400 MB CSV.
pub const MAX_POINTS: usize = 10_000_000;

/// The grid: `shares` equally spaced shares in [0, 1] (both ends included) times worker
/// counts 0, step, 2 step, ... up to `max_workers`.
#[derive(Clone, Copy, Debug)]
pub struct Grid {
    pub shares: usize,
    pub max_workers: u32,
    pub step: u32,
}

impl Grid {
    pub fn points(&self) -> usize {
        self.shares * (self.max_workers / self.step.max(1) + 1) as usize
    }

    fn share(&self, i: usize) -> f64 {
        i as f64 / (self.shares - 1).max(1) as f64
    }

    fn workers(&self) -> impl Iterator<Item = u32> + '_ {
        (0..=self.max_workers).step_by(self.step.max(1) as usize)
    }
}

/// R (eq 6.4) with `workers` robots on the two trails, a share x of them on the first.
pub fn yield_of(sources: &[Source; 2], share: f64, workers: f64, congestion: Congestion) -> f64 {
    let [a, b] = sources;
    a.yield_term(share * workers, congestion) + b.yield_term((1.0 - share) * workers, congestion)
}

/// The grid as CSV: `share_1,workers,robots_1,robots_2,yield`, workers outer, share inner.
pub fn csv(sources: &[Source; 2], grid: Grid, congestion: Congestion) -> String {
    let mut out = String::from("share_1,workers,robots_1,robots_2,yield\n");
    for w in grid.workers() {
        for i in 0..grid.shares {
            let x = grid.share(i);
            let r = yield_of(sources, x, w as f64, congestion);
            let (n1, n2) = (x * w as f64, (1.0 - x) * w as f64);
            let _ = writeln!(out, "{},{w},{},{},{}", cell(x), cell(n1), cell(n2), cell(r));
        }
    }
    out
}

/// The share of the grid with the largest R for a worker count, and that R (the first
/// share on ties, so the answer does not depend on rounding noise between equal shares).
pub fn best_share(
    sources: &[Source; 2],
    shares: usize,
    workers: f64,
    congestion: Congestion,
) -> (f64, f64) {
    let grid = Grid {
        shares,
        max_workers: 0,
        step: 1,
    };
    let at = |i: usize| {
        let x = grid.share(i);
        (x, yield_of(sources, x, workers, congestion))
    };
    (1..shares).map(at).fold(at(0), |best, (x, r)| {
        if r > best.1 + 1e-12 * best.1.abs() {
            (x, r)
        } else {
            best
        }
    })
}

/// The best allocation of a swarm of `size` robots: how many work (0, step, ... up to
/// `size`; the others explore), the share of them on A_1, and R.
pub fn best_allocation(
    sources: &[Source; 2],
    grid: Grid,
    size: u32,
    congestion: Congestion,
) -> (u32, f64, f64) {
    let mut best = (0, 0.0, 0.0);
    for w in grid.workers().take_while(|w| *w <= size) {
        let (x, r) = best_share(sources, grid.shares, w as f64, congestion);
        if r > best.2 * (1.0 + 1e-12) {
            best = (w, x, r);
        }
    }
    best
}

/// A number as the CSV writes it: at most 6 decimals, no trailing zeros.
fn cell(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn source(id: u32, quality: f64, distance: f64) -> Source {
        Source {
            id,
            quality,
            distance,
            beta: 1.0,
            t0: 0.5,
            kappa: 1.0,
            n_crit: 50.0,
        }
    }

    /// Without congestion R is linear in each source's robots, so every worker goes to
    /// the source with the larger q beta / d^2 (docs/yield.md): the best quality at equal
    /// distance, the nearest at equal quality.
    #[test]
    fn without_congestion_all_workers_go_to_the_best_source() {
        let better = [source(1, 1.0, 0.6), source(2, 0.5, 0.6)];
        let nearer = [source(1, 1.0, 1.0), source(2, 1.0, 0.5)];
        for w in [1.0, 50.0, 500.0] {
            assert_eq!(best_share(&better, 101, w, Congestion::Off).0, 1.0);
            assert_eq!(best_share(&nearer, 101, w, Congestion::Off).0, 0.0);
        }
        // By hand: 200 workers all at A_2 at 0.5 m: 1 * 200 / 0.25 = 800 per m^2.
        assert!((best_share(&nearer, 101, 200.0, Congestion::Off).1 - 800.0).abs() < 1e-9);
    }

    /// With congestion two equal sources share a large workforce equally, and the best
    /// share of a small one stays where the free model puts it.
    #[test]
    fn with_congestion_equal_sources_split_a_large_workforce() {
        let equal = [source(1, 1.0, 1.0), source(2, 1.0, 1.0)];
        let (x, r) = best_share(&equal, 101, 500.0, Congestion::On);
        assert_eq!(x, 0.5);
        let one_side = yield_of(&equal, 1.0, 500.0, Congestion::On);
        assert!(r > one_side, "{r} vs {one_side}");
    }

    /// Without congestion R grows with every worker, so the best swarm puts all to work;
    /// with it, a large swarm keeps some robots off the trails.
    #[test]
    fn the_best_allocation_of_a_large_congested_swarm_leaves_robots_idle() {
        let s = [source(1, 1.0, 1.0), source(2, 1.0, 0.5)];
        let grid = Grid {
            shares: 101,
            max_workers: 2000,
            step: 1,
        };
        assert_eq!(best_allocation(&s, grid, 300, Congestion::Off).0, 300);
        let (w, _, r) = best_allocation(&s, grid, 2000, Congestion::On);
        assert!(w < 2000, "{w}");
        assert!(
            r >= yield_of(
                &s,
                best_share(&s, 101, 2000.0, Congestion::On).0,
                2000.0,
                Congestion::On
            )
        );
    }

    #[test]
    fn the_csv_has_a_row_per_grid_point() {
        let s = [source(1, 1.0, 1.0), source(2, 1.0, 0.5)];
        let grid = Grid {
            shares: 3,
            max_workers: 10,
            step: 5,
        };
        let text = csv(&s, grid, Congestion::Off);
        assert_eq!(text.lines().count(), 1 + grid.points());
        assert_eq!(text.lines().nth(6), Some("1,5,5,0,5"));
    }
}
