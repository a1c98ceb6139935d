//! A uniform grid over the plane for neighbour queries: points are binned into square cells
//! of the query radius, so all neighbours within the radius lie in the 3 x 3 block around a
//! point's cell. Built once per step; a faster flat layout can replace the map when the
//! robot world's benchmarks ask for it.

pub struct Grid {
    cell: f64,
    /// Cell of each point, the points sorted by cell, and each cell's run in that order.
    keys: Vec<(i64, i64)>,
    order: Vec<u32>,
    starts: std::collections::BTreeMap<(i64, i64), (usize, usize)>,
}

impl Grid {
    /// Bin `points` into cells of side `radius` (> 0).
    pub fn new(points: &[(f64, f64)], radius: f64) -> Grid {
        assert!(radius > 0.0, "a grid needs a positive cell size");
        let key = |(x, y): (f64, f64)| ((x / radius).floor() as i64, (y / radius).floor() as i64);
        let keys: Vec<(i64, i64)> = points.iter().map(|p| key(*p)).collect();
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        order.sort_by_key(|i| (keys[*i as usize], *i));
        let mut starts = std::collections::BTreeMap::new();
        let mut k = 0;
        while k < order.len() {
            let cell = keys[order[k] as usize];
            let start = k;
            while k < order.len() && keys[order[k] as usize] == cell {
                k += 1;
            }
            starts.insert(cell, (start, k));
        }
        Grid {
            cell: radius,
            keys,
            order,
            starts,
        }
    }

    /// Indices of the points strictly closer than `radius` to point `i` (itself excluded),
    /// in increasing index order. `radius` must not exceed the cell size.
    pub fn neighbours(&self, points: &[(f64, f64)], i: usize, radius: f64) -> Vec<u32> {
        debug_assert!(radius <= self.cell);
        let (cx, cy) = self.keys[i];
        let (px, py) = points[i];
        let mut out = Vec::new();
        for gx in cx - 1..=cx + 1 {
            for gy in cy - 1..=cy + 1 {
                let Some(&(a, b)) = self.starts.get(&(gx, gy)) else {
                    continue;
                };
                for &j in &self.order[a..b] {
                    let (qx, qy) = points[j as usize];
                    if j as usize != i && (qx - px).powi(2) + (qy - py).powi(2) < radius * radius {
                        out.push(j);
                    }
                }
            }
        }
        out.sort_unstable();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::Grid;
    use crate::ssa::Stream;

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
}
