//! Which option sites a point may be inside, from a uniform grid over the arena: each cell
//! holds the set of sites that reach into it (a bit per site), so that sensing tests only
//! those, usually none or one, instead of every site at every step. A cell's set is
//! conservative: it holds every site that contains some point of the cell (and perhaps a
//! few more), so the exact test on its sites decides the same as the test on all of them.

use crate::ir::sites::SiteSpec;

/// At most this many sites (one bit each in a cell's set).
pub const MAX_SITES: usize = 64;

/// At most this many cells along a side.
const MOST_CELLS: usize = 64;

pub struct SiteCells {
    nx: usize,
    ny: usize,
    /// Cells per metre along x and y.
    per_x: f64,
    per_y: f64,
    /// Per cell (row-major), the sites that may contain one of its points.
    sets: Vec<u64>,
}

impl SiteCells {
    /// The cells over a `width` x `height` arena (periodic if `torus`), about an eighth of
    /// the smallest site across; `None` with more than [`MAX_SITES`] sites.
    pub fn new(sites: &[SiteSpec], width: f64, height: f64, torus: bool) -> Option<SiteCells> {
        if sites.len() > MAX_SITES {
            return None;
        }
        let smallest = sites
            .iter()
            .map(|s| {
                let (hw, hh) = half_extent(s);
                hw.min(hh)
            })
            .fold(f64::INFINITY, f64::min);
        // (A site of size 0 asks for the most cells; no sites for one.)
        let cells = |len: f64| {
            let n = if smallest > 0.0 {
                (8.0 * len / (2.0 * smallest)).ceil()
            } else {
                MOST_CELLS as f64
            };
            (n as usize).clamp(1, MOST_CELLS)
        };
        let (nx, ny) = (cells(width), cells(height));
        let mut grid = SiteCells {
            nx,
            ny,
            per_x: nx as f64 / width,
            per_y: ny as f64 / height,
            sets: vec![0; nx * ny],
        };
        // Rounding can put a point that lies a hair outside a cell into it (the cell of x
        // is floor(x * per_x)): reach that much further.
        let margin = 1e-9 * (width + height);
        let (cell_w, cell_h) = (width / nx as f64, height / ny as f64);
        for (k, s) in sites.iter().enumerate() {
            let (hw, hh) = half_extent(s);
            for cy in 0..ny {
                let dy = gap(s.y, (cy as f64 + 0.5) * cell_h, cell_h / 2.0, height, torus);
                for cx in 0..nx {
                    let dx = gap(s.x, (cx as f64 + 0.5) * cell_w, cell_w / 2.0, width, torus);
                    let reaches = match s.half {
                        Some(_) => dx <= hw + margin && dy <= hh + margin,
                        None => dx * dx + dy * dy <= (s.radius + margin).powi(2),
                    };
                    if reaches {
                        grid.sets[cy * nx + cx] |= 1 << k;
                    }
                }
            }
        }
        Some(grid)
    }

    /// The sites that may contain (x, y), a point of the arena (one bit per site, bit k
    /// for site k).
    pub fn at(&self, x: f64, y: f64) -> u64 {
        // Through u32, as the neighbour grid does (both casts saturate alike).
        let cx = ((x * self.per_x) as u32).min(self.nx as u32 - 1) as usize;
        let cy = ((y * self.per_y) as u32).min(self.ny as u32 - 1) as usize;
        self.sets[cy * self.nx + cx]
    }
}

/// A site's half-width and half-height (a disc's: its radius).
fn half_extent(s: &SiteSpec) -> (f64, f64) {
    s.half.unwrap_or((s.radius, s.radius))
}

/// The distance along one axis from `at` to the nearest point of the interval
/// `centre +- half` (wrapped on a periodic axis of length `len`), 0 inside it.
fn gap(at: f64, centre: f64, half: f64, len: f64, torus: bool) -> f64 {
    let mut d = (at - centre).abs();
    if torus {
        d = d.min(len - d);
    }
    (d - half).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::SiteCells;
    use crate::ir::sites::SiteSpec;
    use crate::rng::Stream;

    fn site(x: f64, y: f64, radius: f64, half: Option<(f64, f64)>) -> SiteSpec {
        SiteSpec {
            half,
            name: "s".into(),
            index: vec![1],
            x,
            y,
            random: false,
            radius,
            quality: 1.0,
        }
    }

    /// The set of a point's cell holds every site that contains the point (by the exact
    /// test sensing uses), on the torus and in a box, for discs and rectangles, also
    /// for points on a site's boundary and on the arena's edges.
    #[test]
    fn a_cell_holds_every_site_that_contains_one_of_its_points() {
        let sites = [
            site(0.1, 0.9, 0.2, None),
            site(0.5, 0.5, 0.15, None),
            site(0.95, 0.2, 0.0, Some((0.12, 0.05))),
            site(0.7, 0.03, 0.07, None),
        ];
        let mut rng = Stream::new(5, 0, 0);
        for torus in [true, false] {
            let (w, h) = (1.0, 0.8);
            let cells = SiteCells::new(&sites, w, h, torus).unwrap();
            let mut points: Vec<(f64, f64)> = (0..200_000)
                .map(|_| (rng.uniform() * w, rng.uniform() * h))
                .collect();
            // Points exactly on the boundaries (where `<=` decides) and on the edges.
            for s in &sites {
                let (hw, hh) = s.half.unwrap_or((s.radius, s.radius));
                for (dx, dy) in [(hw, 0.0), (-hw, 0.0), (0.0, hh), (0.0, -hh), (hw, hh)] {
                    points.push(((s.x + dx).rem_euclid(w), (s.y + dy).rem_euclid(h)));
                }
            }
            points.extend([(0.0, 0.0), (w, h), (w, 0.0), (0.0, h)]);
            let mut inside = 0;
            for &(x, y) in &points {
                let set = cells.at(x, y);
                for (k, s) in sites.iter().enumerate() {
                    let (mut dx, mut dy) = ((x - s.x).abs(), (y - s.y).abs());
                    if torus {
                        dx = dx.min(w - dx);
                        dy = dy.min(h - dy);
                    }
                    if s.contains(dx, dy, false) {
                        inside += 1;
                        assert!(set & (1 << k) != 0, "torus {torus}: ({x}, {y}) in site {k}");
                    }
                }
            }
            assert!(inside > 10_000, "{inside}");
            // Sets are mostly small: far fewer site tests than points x sites.
            let tested: u32 = points
                .iter()
                .map(|&(x, y)| cells.at(x, y).count_ones())
                .sum();
            assert!(
                (tested as f64) < 0.5 * (points.len() * sites.len()) as f64,
                "{tested}"
            );
        }
    }

    #[test]
    fn more_sites_than_bits_have_no_cells() {
        let many = vec![site(0.5, 0.5, 0.01, None); super::MAX_SITES + 1];
        assert!(SiteCells::new(&many, 1.0, 1.0, true).is_none());
        assert!(SiteCells::new(&many[..super::MAX_SITES], 1.0, 1.0, true).is_some());
    }
}
