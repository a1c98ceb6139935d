//! A uniform grid over the plane for neighbour queries: points are binned into square cells
//! at least as wide as the query radius, so all neighbours within the radius lie in the
//! 3 x 3 block around a point's cell. Flat layout (a counting sort of the points by cell),
//! rebuilt in place each step (its buffers are kept) without per-cell allocation.

pub struct Grid {
    cell: f64,
    nx: i64,
    ny: i64,
    /// Each point's cell, the points in cell order, and each cell's start in that order.
    cells: Vec<u32>,
    order: Vec<u32>,
    starts: Vec<u32>,
}

impl Grid {
    /// Bin `points` into cells of side at least `radius` (> 0). Sparse swarms in large
    /// arenas get wider cells so the grid stays near a few cells per point.
    pub fn new(points: &[(f64, f64)], radius: f64) -> Grid {
        let mut grid = Grid::empty();
        grid.rebuild(points, radius);
        grid
    }

    /// A grid of no points, whose buffers [`Self::rebuild`] fills.
    pub fn empty() -> Grid {
        Grid {
            cell: 1.0,
            nx: 1,
            ny: 1,
            cells: Vec::new(),
            order: Vec::new(),
            starts: vec![0, 0],
        }
    }

    /// As [`Self::new`], reusing this grid's buffers: a simulation rebuilds its grids every
    /// control step, and allocating them (with the infrared exchange's buffers) afresh each
    /// time was 6-10 % of a Kilobot step's instructions.
    pub fn rebuild(&mut self, points: &[(f64, f64)], radius: f64) {
        assert!(radius > 0.0, "a grid needs a positive cell size");
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for &(x, y) in points {
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
        if points.is_empty() {
            (x0, y0, x1, y1) = (0.0, 0.0, 0.0, 0.0);
        }
        let max_cells = (4 * points.len() + 64) as f64;
        let area = ((x1 - x0) * (y1 - y0)).max(0.0);
        // At least sqrt(area / max_cells) wide, and at least 1 / max_cells of the longer
        // side: then nx * ny <= 3 max_cells + 1 however the points spread (robots along a
        // line 10^17 m long asked for 10^10 cells). Wider cells give the same answers.
        let longer = (x1 - x0).max(y1 - y0);
        let cell = radius
            .max((area / max_cells).sqrt())
            .max(longer / max_cells);
        let nx = ((x1 - x0) / cell).floor() as i64 + 1;
        let ny = ((y1 - y0) / cell).floor() as i64 + 1;
        // x - x0 and y - y0 are never negative, so truncation is the floor (and skips a
        // libm call per coordinate: 0.7 % of a Fig 4.8 run's instructions).
        let cell_of = |(x, y): (f64, f64)| {
            let cell_x = (((x - x0) / cell) as i64).clamp(0, nx - 1);
            let cell_y = (((y - y0) / cell) as i64).clamp(0, ny - 1);
            (cell_y * nx + cell_x) as u32
        };
        (self.cell, self.nx, self.ny) = (cell, nx, ny);
        self.cells.clear();
        self.cells.extend(points.iter().map(|p| cell_of(*p)));
        let starts = &mut self.starts;
        starts.clear();
        starts.resize((nx * ny) as usize + 1, 0);
        for &c in &self.cells {
            starts[c as usize + 1] += 1;
        }
        for k in 1..starts.len() {
            starts[k] += starts[k - 1];
        }
        // Each point goes to its cell's next free slot; `starts[c]` serves as that cursor
        // and ends at cell c + 1's start, so shifting back by one cell restores it.
        self.order.clear();
        self.order.resize(points.len(), 0);
        for (i, &c) in self.cells.iter().enumerate() {
            self.order[starts[c as usize] as usize] = i as u32;
            starts[c as usize] += 1;
        }
        for k in (1..starts.len()).rev() {
            starts[k] = starts[k - 1];
        }
        starts[0] = 0;
    }

    /// Indices of the points strictly closer than `radius` to point `i` (itself excluded),
    /// in increasing index order. `radius` must not exceed the cell size.
    pub fn neighbours(&self, points: &[(f64, f64)], i: usize, radius: f64) -> Vec<u32> {
        let mut out = Vec::new();
        self.neighbours_into(points, i, radius, &mut out);
        out
    }

    /// Call `f(j, squared distance)` for every other point j strictly closer than `radius`
    /// to point `i` (in cell order; `radius` must not exceed the cell size).
    pub fn for_each_within(
        &self,
        points: &[(f64, f64)],
        i: usize,
        radius: f64,
        mut f: impl FnMut(usize, f64),
    ) {
        debug_assert!(radius <= self.cell);
        let c = self.cells[i] as i64;
        let (cell_x, cell_y) = (c % self.nx, c / self.nx);
        let (px, py) = points[i];
        for gy in (cell_y - 1).max(0)..=(cell_y + 1).min(self.ny - 1) {
            let row = gy * self.nx;
            let a = self.starts[(row + (cell_x - 1).max(0)) as usize] as usize;
            let b = self.starts[(row + (cell_x + 1).min(self.nx - 1)) as usize + 1] as usize;
            for &j in &self.order[a..b] {
                let (qx, qy) = points[j as usize];
                let d2 = (qx - px).powi(2) + (qy - py).powi(2);
                if j as usize != i && d2 < radius * radius {
                    f(j as usize, d2);
                }
            }
        }
    }

    /// As [`Self::neighbours`], appending to `out` (which is cleared first).
    pub fn neighbours_into(
        &self,
        points: &[(f64, f64)],
        i: usize,
        radius: f64,
        out: &mut Vec<u32>,
    ) {
        out.clear();
        self.for_each_within(points, i, radius, |j, _| out.push(j as u32));
        out.sort_unstable();
    }
}

#[cfg(test)]
mod tests {
    use super::Grid;
    use crate::rng::Stream;

    #[test]
    fn grid_neighbours_equal_brute_force() {
        let mut rng = Stream::new(5, 0, 0);
        let points: Vec<(f64, f64)> = (0..400)
            .map(|_| (rng.uniform() * 2.0 - 1.0, rng.uniform() * 2.0))
            .collect();
        let r = 0.1;
        let grid = Grid::new(&points, r);
        for i in 0..points.len() {
            let brute: Vec<u32> = (0..points.len() as u32)
                .filter(|&j| {
                    j as usize != i
                        && (points[j as usize].0 - points[i].0).powi(2)
                            + (points[j as usize].1 - points[i].1).powi(2)
                            < r * r
                })
                .collect();
            assert_eq!(grid.neighbours(&points, i, r), brute, "point {i}");
        }
    }

    /// A grid rebuilt in place over point sets of other sizes and spreads answers as a
    /// fresh one does.
    #[test]
    fn a_rebuilt_grid_answers_as_a_fresh_one() {
        let mut rng = Stream::new(7, 0, 0);
        let mut grid = Grid::empty();
        for (n, side) in [(300, 2.0), (5, 0.3), (0, 1.0), (120, 40.0), (400, 1.0)] {
            let points: Vec<(f64, f64)> = (0..n)
                .map(|_| (rng.uniform() * side, rng.uniform() * side - 0.5))
                .collect();
            grid.rebuild(&points, 0.1);
            let fresh = Grid::new(&points, 0.1);
            assert_eq!(grid.starts, fresh.starts, "{n} points");
            for i in 0..points.len() {
                assert_eq!(
                    grid.neighbours(&points, i, 0.1),
                    fresh.neighbours(&points, i, 0.1)
                );
            }
        }
    }

    #[test]
    fn sparse_points_get_wide_cells_and_the_same_answers() {
        let mut rng = Stream::new(6, 0, 0);
        // 50 points over 100 m x 100 m, plus a tight pair: the grid stays small.
        let mut points: Vec<(f64, f64)> = (0..50)
            .map(|_| (rng.uniform() * 100.0, rng.uniform() * 100.0))
            .collect();
        points.push((50.0, 50.0));
        points.push((50.05, 50.0));
        let grid = Grid::new(&points, 0.1);
        assert!(grid.starts.len() <= 2 * (4 * points.len() + 64));
        assert_eq!(grid.neighbours(&points, 50, 0.1), vec![51]);
        assert_eq!(grid.neighbours(&points, 51, 0.1), vec![50]);
        assert_eq!(Grid::new(&[], 0.1).order.len(), 0);
    }

    /// Points along a very long thin strip get a grid of a few cells per point, not one
    /// cell per radius of its length (10^10 cells), and the same answers.
    #[test]
    fn points_on_a_long_line_get_a_small_grid() {
        let mut points: Vec<(f64, f64)> = (0..50).map(|k| (k as f64 * 2e15, 0.01)).collect();
        points.push((1e12, 0.0));
        points.push((1e12 + 0.05, 0.0));
        let grid = Grid::new(&points, 0.1);
        assert!(grid.starts.len() <= 3 * (4 * points.len() + 64) + 2);
        assert_eq!(grid.neighbours(&points, 50, 0.1), vec![51]);
    }
}
