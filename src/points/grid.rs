//! Neighbours within a radius among points in a `width` x `height` region, periodic or
//! not, from a uniform grid of cells at least the radius wide (so only the 3 x 3 block of
//! cells around a point can hold its neighbours). Distances compare with `<=`, as
//! DeMaMAS does.

pub struct Grid {
    width: f64,
    height: f64,
    radius: f64,
    torus: bool,
    nx: usize,
    ny: usize,
    /// Points sorted by cell (a counting sort): their positions and numbers, and where
    /// each cell's run starts.
    sorted: Vec<(f64, f64, u32)>,
    start: Vec<u32>,
    /// Each cell's distinct neighbouring cells (itself included), computed once.
    around: Vec<([u32; 9], u8)>,
    cells: Vec<usize>,
    fill: Vec<u32>,
}

impl Grid {
    pub fn new(width: f64, height: f64, radius: f64, torus: bool) -> Grid {
        let cells = |len: f64| {
            if radius > 0.0 {
                ((len / radius).floor() as usize).clamp(1, 1024)
            } else {
                1
            }
        };
        let (nx, ny) = (cells(width), cells(height));
        let mut g = Grid {
            width,
            height,
            radius,
            torus,
            nx,
            ny,
            sorted: vec![],
            start: vec![0; nx * ny + 1],
            around: vec![],
            cells: vec![],
            fill: vec![],
        };
        g.around = (0..nx * ny)
            .map(|c| {
                let mut list = [0u32; 9];
                let mut len = 0;
                for y in g.span(c / nx, ny) {
                    for x in g.span(c % nx, nx) {
                        list[len] = (y * nx + x) as u32;
                        len += 1;
                    }
                }
                (list, len as u8)
            })
            .collect();
        g
    }

    fn cell(&self, x: f64, y: f64) -> (usize, usize) {
        let cx = ((x / self.width * self.nx as f64) as usize).min(self.nx - 1);
        let cy = ((y / self.height * self.ny as f64) as usize).min(self.ny - 1);
        (cx, cy)
    }

    pub fn rebuild(&mut self, points: &[(f64, f64)]) {
        self.start.iter_mut().for_each(|s| *s = 0);
        self.cells.clear();
        for &(x, y) in points {
            let (cx, cy) = self.cell(x, y);
            self.cells.push(cy * self.nx + cx);
        }
        for &c in &self.cells {
            self.start[c + 1] += 1;
        }
        for k in 1..self.start.len() {
            self.start[k] += self.start[k - 1];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.start);
        self.sorted.clear();
        self.sorted.resize(points.len(), (0.0, 0.0, 0));
        for (i, &c) in self.cells.iter().enumerate() {
            let (x, y) = points[i];
            self.sorted[self.fill[c] as usize] = (x, y, i as u32);
            self.fill[c] += 1;
        }
    }

    /// Squared distance, wrapped on the torus.
    pub fn distance2(&self, a: (f64, f64), b: (f64, f64)) -> f64 {
        let (mut dx, mut dy) = ((a.0 - b.0).abs(), (a.1 - b.1).abs());
        if self.torus {
            if dx > 0.5 * self.width {
                dx = self.width - dx;
            }
            if dy > 0.5 * self.height {
                dy = self.height - dy;
            }
        }
        dx * dx + dy * dy
    }

    /// Calls `f(j)` for every point j != i within the radius of point i, in grid order.
    pub fn neighbours(&self, points: &[(f64, f64)], i: usize, mut f: impl FnMut(usize)) {
        let p = points[i];
        let (cx, cy) = self.cell(p.0, p.1);
        let r2 = self.radius * self.radius;
        let (list, len) = &self.around[cy * self.nx + cx];
        for &c in &list[..*len as usize] {
            let c = c as usize;
            for &(x, y, j) in &self.sorted[self.start[c] as usize..self.start[c + 1] as usize] {
                if j as usize != i && self.distance2(p, (x, y)) <= r2 {
                    f(j as usize);
                }
            }
        }
    }

    /// The distinct cells c - 1, c, c + 1 along an axis of n cells (wrapped on the torus).
    fn span(&self, c: usize, n: usize) -> impl Iterator<Item = usize> + use<> {
        let mut out = [usize::MAX; 3];
        let mut len = 0;
        for d in [-1i64, 0, 1] {
            let k = c as i64 + d;
            let k = if self.torus {
                k.rem_euclid(n as i64)
            } else if (0..n as i64).contains(&k) {
                k
            } else {
                continue;
            } as usize;
            if !out[..len].contains(&k) {
                out[len] = k;
                len += 1;
            }
        }
        out.into_iter().take(len)
    }
}

#[cfg(test)]
mod tests {
    use super::Grid;
    use crate::ssa::Stream;

    #[test]
    fn grid_neighbours_match_brute_force_on_the_torus_and_in_a_box() {
        let mut rng = Stream::new(3, 0, 0);
        for (torus, radius) in [(true, 0.1), (false, 0.1), (true, 0.45), (true, 0.03)] {
            let points: Vec<(f64, f64)> =
                (0..300).map(|_| (rng.uniform(), rng.uniform())).collect();
            let mut g = Grid::new(1.0, 1.0, radius, torus);
            g.rebuild(&points);
            for i in 0..points.len() {
                let mut got = vec![];
                g.neighbours(&points, i, |j| got.push(j));
                got.sort();
                let want: Vec<usize> = (0..points.len())
                    .filter(|&j| j != i && g.distance2(points[i], points[j]) <= radius * radius)
                    .collect();
                assert_eq!(got, want, "torus {torus}, radius {radius}, point {i}");
            }
        }
    }
}
