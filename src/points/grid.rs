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
    /// Cells per metre along x and y.
    per_x: f64,
    per_y: f64,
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
    /// A grid with cells at least `radius` wide (as small as that allows, so that a
    /// random point of the 3 x 3 block is often within the radius: see
    /// [`Grid::sample_neighbour`]).
    /// (At most about 2 sqrt(points) cells per side: a tiny radius must not make a huge,
    /// mostly empty grid.)
    pub fn new(width: f64, height: f64, radius: f64, torus: bool, points: usize) -> Grid {
        let most = (2.0 * (points as f64).sqrt()).ceil().max(1.0) as usize;
        let cells = |len: f64| {
            if radius > 0.0 {
                ((len / radius).floor() as usize).clamp(1, most)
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
            per_x: nx as f64 / width,
            per_y: ny as f64 / height,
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
        let cx = ((x * self.per_x) as usize).min(self.nx - 1);
        let cy = ((y * self.per_y) as usize).min(self.ny - 1);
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
            // min without NaN handling, so it compiles to a plain minsd.
            let fold = |d: f64, len: f64| if len - d < d { len - d } else { d };
            dx = fold(dx, self.width);
            dy = fold(dy, self.height);
        }
        dx * dx + dy * dy
    }

    /// Every point j != i within the radius of point i, in grid order: the first n
    /// entries of `out`, n returned (`out` is scratch space, grown to hold every point).
    pub fn neighbours(&self, points: &[(f64, f64)], i: usize, out: &mut Vec<u32>) -> usize {
        let p = points[i];
        let (cx, cy) = self.cell(p.0, p.1);
        let r2 = self.radius * self.radius;
        let (list, len) = &self.around[cy * self.nx + cx];
        // Branch-free compaction: write every candidate, keep it only if it is near (the
        // test's outcome is unpredictable, so a branch on it would mostly mispredict).
        if out.len() < self.sorted.len() {
            out.resize(self.sorted.len(), 0);
        }
        let mut n = 0;
        for &c in &list[..*len as usize] {
            let c = c as usize;
            for &(x, y, j) in &self.sorted[self.start[c] as usize..self.start[c + 1] as usize] {
                out[n] = j;
                n += usize::from((self.distance2(p, (x, y)) <= r2) & (j as usize != i));
            }
        }
        n
    }

    /// One point chosen uniformly among the points j != i within the radius of point i
    /// that `accept` takes, or `None` if there is none. By rejection: a uniform candidate
    /// of the 3 x 3 block of cells is kept if it qualifies (uniform over those that do);
    /// after `TRIES` misses, or when the block holds few points, an exact scan decides.
    /// Either way the choice is uniform, at O(1) expected cost in dense swarms.
    pub fn sample_neighbour(
        &self,
        points: &[(f64, f64)],
        i: usize,
        rng: &mut crate::ssa::Stream,
        accept: impl Fn(u32) -> bool,
    ) -> Option<u32> {
        const TRIES: usize = 16;
        if self.radius <= 0.0 {
            return None;
        }
        let p = points[i];
        let (cx, cy) = self.cell(p.0, p.1);
        let r2 = self.radius * self.radius;
        let (list, len) = &self.around[cy * self.nx + cx];
        let cells = &list[..*len as usize];
        let mut upto = [0usize; 10];
        for (k, &c) in cells.iter().enumerate() {
            let c = c as usize;
            upto[k + 1] = upto[k] + (self.start[c + 1] - self.start[c]) as usize;
        }
        let total = upto[cells.len()];
        let qualifies = |(x, y, j): (f64, f64, u32)| {
            j as usize != i && self.distance2(p, (x, y)) <= r2 && accept(j)
        };
        if total <= TRIES {
            // Few candidates: one pass into a buffer on the stack.
            let mut found = [0u32; TRIES];
            let mut n = 0;
            for &c in cells {
                let c = c as usize;
                for &e in &self.sorted[self.start[c] as usize..self.start[c + 1] as usize] {
                    if qualifies(e) {
                        found[n] = e.2;
                        n += 1;
                    }
                }
            }
            return match n {
                0 => None,
                1 => Some(found[0]),
                _ => Some(found[((rng.uniform() * n as f64) as usize).min(n - 1)]),
            };
        }
        {
            for _ in 0..TRIES {
                let r = ((rng.uniform() * total as f64) as usize).min(total - 1);
                let k = (0..cells.len()).find(|&k| r < upto[k + 1]).unwrap_or(0);
                let at = self.start[cells[k] as usize] as usize + (r - upto[k]);
                if qualifies(self.sorted[at]) {
                    return Some(self.sorted[at].2);
                }
            }
        }
        let block = cells.iter().flat_map(|&c| {
            let c = c as usize;
            &self.sorted[self.start[c] as usize..self.start[c + 1] as usize]
        });
        let count = block.clone().filter(|&&e| qualifies(e)).count();
        if count == 0 {
            return None;
        }
        let pick = ((rng.uniform() * count as f64) as usize).min(count - 1);
        block.filter(|&&e| qualifies(e)).nth(pick).map(|e| e.2)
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

    /// Sampling by rejection is uniform over the qualifying neighbours: 300 points, the
    /// even-numbered ones qualify; each of point 0's qualifying neighbours is drawn with
    /// frequency 1/k (chi-square over 40,000 draws, 99.9 % critical value).
    #[test]
    fn sampled_neighbours_are_uniform_over_those_that_qualify() {
        let mut rng = Stream::new(11, 0, 0);
        let points: Vec<(f64, f64)> = (0..300).map(|_| (rng.uniform(), rng.uniform())).collect();
        let mut g = Grid::new(1.0, 1.0, 0.3, true, points.len());
        g.rebuild(&points);
        let mut all = vec![];
        let n = g.neighbours(&points, 0, &mut all);
        let want: Vec<u32> = all[..n].iter().copied().filter(|j| j % 2 == 0).collect();
        assert!(want.len() > 20, "{} qualifying neighbours", want.len());
        let draws = 40_000;
        let mut seen = std::collections::BTreeMap::new();
        for _ in 0..draws {
            let j = g
                .sample_neighbour(&points, 0, &mut rng, |j| j % 2 == 0)
                .unwrap();
            *seen.entry(j).or_insert(0usize) += 1;
        }
        assert_eq!(seen.keys().copied().collect::<Vec<_>>(), {
            let mut w = want.clone();
            w.sort();
            w
        });
        let e = draws as f64 / want.len() as f64;
        let chi2: f64 = seen.values().map(|&o| (o as f64 - e).powi(2) / e).sum();
        let df = (want.len() - 1) as f64;
        // Wilson-Hilferty approximation of the 99.9 % quantile of chi-square(df).
        let crit = df * (1.0 - 2.0 / (9.0 * df) + 3.09 * (2.0 / (9.0 * df)).sqrt()).powi(3);
        assert!(chi2 < crit, "chi2 = {chi2:.1} > {crit:.1} (df {df})");
        assert_eq!(g.sample_neighbour(&points, 0, &mut rng, |_| false), None);
    }

    #[test]
    fn grid_neighbours_match_brute_force_on_the_torus_and_in_a_box() {
        let mut rng = Stream::new(3, 0, 0);
        for (torus, radius) in [(true, 0.1), (false, 0.1), (true, 0.45), (true, 0.03)] {
            let points: Vec<(f64, f64)> =
                (0..300).map(|_| (rng.uniform(), rng.uniform())).collect();
            let mut g = Grid::new(1.0, 1.0, radius, torus, points.len());
            g.rebuild(&points);
            for i in 0..points.len() {
                let mut got = vec![];
                let n = g.neighbours(&points, i, &mut got);
                let mut got: Vec<usize> = got[..n].iter().map(|&j| j as usize).collect();
                got.sort();
                let want: Vec<usize> = (0..points.len())
                    .filter(|&j| j != i && g.distance2(points[i], points[j]) <= radius * radius)
                    .collect();
                assert_eq!(got, want, "torus {torus}, radius {radius}, point {i}");
            }
        }
    }
}
