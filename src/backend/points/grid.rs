//! Neighbours within a radius among points in a `width` x `height` region, periodic or
//! not, from a uniform grid of cells at least the radius wide (so only the 3 x 3 block of
//! cells around a point can hold its neighbours). Distances compare with `<=`, as
//! DeMaMAS does.
//!
//! Every point is placed in a cell (a listener asks about its own neighbours), but only
//! the *findable* ones are sorted into the cells' runs: on the points back-end these are
//! the agents with a message out, so a listener's candidates are only those it could
//! hear, and sampling one wastes no draws on silent neighbours.
//!
//! A sparse swarm (fewer points than cells) also copies them into [`BlockLists`], one list
//! per cell's 3 x 3 block tested with bit masks: the path most listeners of the thesis's
//! S = 50 take. It lists and draws exactly as the scan of the cells' runs does.

use super::block_lists::{BlockLists, Hits};

/// Up to this many points in the 3 x 3 block, scanning them all is cheaper than
/// rejection sampling (measured with the points benchmark).
const SCAN: usize = 32;

/// Gather each cell's 3 x 3 block into one list once there are this many points per
/// cell (measured with the points benchmark: a loss at 0.5 and 2 points per cell, a gain
/// at 10).
const GATHER_FROM: usize = 4;

/// A point of the last rebuild.
struct Point {
    x: f64,
    y: f64,
    cell: u32,
    findable: bool,
}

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
    /// each cell's run starts (then a bin for the points that cannot be found, and the
    /// end).
    sorted: Vec<(f64, f64, u32)>,
    start: Vec<u32>,
    /// Per cell: the points of its 3 x 3 block, valid if `gathered` has this rebuild's
    /// `generation` (see [`Grid::gather_block`]).
    blocks: Vec<Vec<(f64, f64, u32)>>,
    gathered: Vec<u64>,
    generation: u64,
    /// Gather blocks only when the swarm is dense enough that each is asked about several
    /// times per rebuild; otherwise reading the nine runs in place is cheaper.
    gather: bool,
    /// The findable points of each block in one list, for the masked path, kept when the
    /// swarm has fewer points than cells (the threshold of the masked scan of runs they
    /// replace, measured with the points benchmark: a gain at 0.5 points per cell, a loss
    /// at 2; not measured again for the lists).
    lists: Option<BlockLists>,
    /// Every point of the last rebuild: position, cell and whether it can be found.
    points: Vec<Point>,
    /// Each cell's distinct neighbouring cells (itself included) as ranges of consecutive
    /// cells (first, last), computed once.
    around: Vec<([(u32, u32); 9], u8)>,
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
            points: vec![],
            blocks: vec![vec![]; nx * ny],
            gathered: vec![0; nx * ny],
            generation: 0,
            gather: points >= GATHER_FROM * nx * ny,
            lists: if points < nx * ny && radius > 0.0 {
                BlockLists::new(nx, ny, (width, height), torus, radius)
            } else {
                None
            },
            start: vec![0; nx * ny + 2],
            around: vec![],
            fill: vec![],
        };
        g.around = (0..nx * ny)
            .map(|c| {
                // Cells next to each other in a row are next to each other in `sorted`:
                // merge them into one range (usually three ranges per block, not nine).
                let mut list = [(0u32, 0u32); 9];
                let mut len = 0;
                for y in g.span(c / nx, ny) {
                    let mut xs: Vec<usize> = g.span(c % nx, nx).collect();
                    xs.sort_unstable();
                    for x in xs {
                        let cell = (y * nx + x) as u32;
                        if len > 0 && list[len - 1].1 + 1 == cell {
                            list[len - 1].1 = cell;
                        } else {
                            list[len] = (cell, cell);
                            len += 1;
                        }
                    }
                }
                (list, len as u8)
            })
            .collect();
        g
    }

    fn cell(&self, x: f64, y: f64) -> (usize, usize) {
        // Through u32 (a grid has fewer cells per side): the same cell as through usize
        // (both casts saturate, negatives and NaN to 0), in half the instructions.
        let cell_x = ((x * self.per_x) as u32).min(self.nx as u32 - 1);
        let cell_y = ((y * self.per_y) as u32).min(self.ny as u32 - 1);
        (cell_x as usize, cell_y as usize)
    }

    /// Takes the points 0, 1, ... (position, and whether it is one of the points that
    /// can be found: only those are sorted into the cells; the others go to the bin
    /// after the last cell, so that no branch depends on which a point is).
    pub fn rebuild(&mut self, points: impl Iterator<Item = (f64, f64, bool)>) {
        self.generation += 1;
        self.start.iter_mut().for_each(|s| *s = 0);
        self.points.clear();
        let bin = self.nx * self.ny;
        for (x, y, findable) in points {
            let (cell_x, cell_y) = self.cell(x, y);
            let c = cell_y * self.nx + cell_x;
            self.points.push(Point {
                x,
                y,
                cell: c as u32,
                findable,
            });
            self.start[pick_cell(findable, c, bin) + 1] += 1;
        }
        let mut total = 0;
        for s in self.start.iter_mut() {
            total += *s;
            *s = total;
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.start);
        self.sorted.clear();
        self.sorted.resize(self.points.len(), (0.0, 0.0, 0));
        for (i, p) in self.points.iter().enumerate() {
            let c = pick_cell(p.findable, p.cell as usize, bin);
            let k = self.fill[c] as usize;
            self.sorted[k] = (p.x, p.y, i as u32);
            self.fill[c] += 1;
        }
        if let Some(lists) = &mut self.lists {
            let (points, start) = (&self.points, &self.start);
            lists.rebuild(
                &self.sorted[..start[bin] as usize],
                |id| points[id as usize].cell,
                |c| start[c as usize + 1] - start[c as usize],
            );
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

    /// The cell ranges of the 3 x 3 block around point i.
    fn block(&self, i: u32) -> &[(u32, u32)] {
        let (list, len) = &self.around[self.points[i as usize].cell as usize];
        &list[..*len as usize]
    }

    /// The points of the cells first..=last.
    fn run(&self, (first, last): (u32, u32)) -> &[(f64, f64, u32)] {
        &self.sorted[self.start[first as usize] as usize..self.start[last as usize + 1] as usize]
    }

    /// Every findable point within the radius of point `me`, other than itself, in grid
    /// order: the first n entries of `out`, n returned (`out` is scratch space, grown to
    /// hold every point).
    pub fn neighbours(&self, me: u32, out: &mut Vec<u32>) -> usize {
        let found = self.start[self.nx * self.ny] as usize;
        if out.len() < found {
            out.resize(found, 0);
        }
        let p = &self.points[me as usize];
        self.compact_near((p.x, p.y), me, self.block(me), out)
    }

    /// Branch-free compaction: write every candidate of the cells, keep it only if it is
    /// near (the test's outcome is unpredictable, so a branch on it would mostly
    /// mispredict). `out` must hold every candidate.
    fn compact_near(&self, p: (f64, f64), me: u32, cells: &[(u32, u32)], out: &mut [u32]) -> usize {
        let r2 = self.radius * self.radius;
        let mut n = 0;
        for &c in cells {
            for &(x, y, j) in self.run(c) {
                out[n] = j;
                n += usize::from((self.distance2(p, (x, y)) <= r2) & (j != me));
            }
        }
        n
    }

    /// One point chosen uniformly among the findable points within the radius of point
    /// `me`, other than itself, numbered `from` or above, or `None` if there is none.
    /// When the 3 x 3 block of cells holds few points, an exact scan decides; otherwise by
    /// rejection: a uniform candidate of the block is kept if it qualifies (uniform over
    /// those that do), and after `TRIES` misses an exact scan decides. Either way the
    /// choice is uniform, at O(1) expected cost in dense swarms.
    // Inlined, with the other paths out of line: its one caller runs it for every
    // listener at every step, and a sparse swarm mostly takes the block lists.
    #[inline(always)]
    pub fn sample_neighbour(
        &mut self,
        me: u32,
        rng: &mut crate::rng::Stream,
        from: u32,
    ) -> Option<u32> {
        if let (Some(lists), Some(p)) = (&self.lists, self.points.get(me as usize)) {
            let mut hits = Hits::default();
            if lists.mask(p.cell as usize, (p.x, p.y), me, from, &mut hits) {
                return lists.pick(&hits, rng);
            }
        }
        self.sample_in_runs(me, rng, from)
    }

    /// [`Grid::sample_neighbour`] from the cells' runs (or gathered blocks).
    #[inline(never)]
    fn sample_in_runs(&mut self, me: u32, rng: &mut crate::rng::Stream, from: u32) -> Option<u32> {
        if self.radius <= 0.0 {
            return None;
        }
        let (p, c) = {
            let p = &self.points[me as usize];
            ((p.x, p.y), p.cell as usize)
        };
        let accept = |j: u32| j >= from;
        let mut near = Near {
            ids: [0; SCAN],
            len: 0,
        };
        if !self.gather && self.scan_block(c, p, me, &mut near) {
            return pick(near.as_slice(), &accept, rng);
        }
        let mut runs: [&[(f64, f64, u32)]; 9] = [&[]; 9];
        let len = if self.gather {
            self.gather_block(c);
            runs[0] = &self.blocks[c];
            1
        } else {
            let (list, len) = &self.around[c];
            for (run, &k) in runs.iter_mut().zip(&list[..*len as usize]) {
                *run = self.run(k);
            }
            *len as usize
        };
        self.sample_among(&runs[..len], p, me, rng, accept)
    }

    /// Into `near`, the findable points within the radius of `p` (other than `me`) in
    /// cell c's 3 x 3 block, read in place, in grid order; false (having drawn nothing)
    /// when the block holds more than `SCAN` points. The same list, in the same order, as
    /// [`Grid::sample_among`]'s exact scan, without first collecting the runs.
    // Inlined: its one caller runs it for every listener at every step.
    #[inline(always)]
    fn scan_block(&self, c: usize, p: (f64, f64), me: u32, near: &mut Near) -> bool {
        let (list, len) = &self.around[c];
        let r2 = self.radius * self.radius;
        let (mut total, mut n) = (0, 0);
        for &(first, last) in &list[..*len as usize] {
            let run = self.run((first, last));
            total += run.len();
            if total > SCAN {
                return false;
            }
            // Branch-free compaction (see `compact_near`); `n < total <= SCAN`.
            for &(x, y, j) in run {
                near.ids[n % SCAN] = j;
                n += usize::from((self.distance2(p, (x, y)) <= r2) & (j != me));
            }
        }
        near.len = n;
        true
    }

    /// [`Grid::sample_neighbour`] among the candidates in `runs`.
    fn sample_among(
        &self,
        runs: &[&[(f64, f64, u32)]],
        p: (f64, f64),
        me: u32,
        rng: &mut crate::rng::Stream,
        accept: impl Fn(u32) -> bool,
    ) -> Option<u32> {
        const TRIES: usize = 16;
        let mut upto = [0usize; 10];
        for (k, run) in runs.iter().enumerate() {
            upto[k + 1] = upto[k] + run.len();
        }
        let total = upto[runs.len()];
        let r2 = self.radius * self.radius;
        if total <= SCAN {
            // Branch-free compaction (see `compact_near`).
            let mut near = [0u32; SCAN];
            let mut n = 0;
            // Nested loops, not `flat_map`: its per-item bookkeeping cost more than the
            // distance test (callgrind).
            for run in runs {
                for &(x, y, j) in run.iter() {
                    near[n] = j;
                    n += usize::from((self.distance2(p, (x, y)) <= r2) & (j != me));
                }
            }
            return pick(&near[..n], &accept, rng);
        }
        let qualifies =
            |&(x, y, j): &(f64, f64, u32)| j != me && self.distance2(p, (x, y)) <= r2 && accept(j);
        for _ in 0..TRIES {
            let r = ((rng.uniform() * total as f64) as usize).min(total - 1);
            let k = (0..runs.len()).find(|&k| r < upto[k + 1]).unwrap_or(0);
            let e = &runs[k][r - upto[k]];
            if qualifies(e) {
                return Some(e.2);
            }
        }
        let all = runs.iter().flat_map(|r| r.iter());
        let count = all.clone().filter(|e| qualifies(e)).count();
        if count == 0 {
            return None;
        }
        let pick = ((rng.uniform() * count as f64) as usize).min(count - 1);
        all.filter(|e| qualifies(e)).nth(pick).map(|e| e.2)
    }

    /// Copies the points of cell c's 3 x 3 block into one contiguous list, once per
    /// rebuild and only for cells that are asked about (a sparse swarm leaves most cells
    /// unasked): sampling then indexes one slice instead of nine runs.
    fn gather_block(&mut self, c: usize) {
        if self.gathered[c] == self.generation {
            return;
        }
        self.gathered[c] = self.generation;
        let mut block = std::mem::take(&mut self.blocks[c]);
        block.clear();
        let (list, len) = self.around[c];
        for &k in &list[..len as usize] {
            block.extend_from_slice(self.run(k));
        }
        self.blocks[c] = block;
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

/// `cell` if the point can be found, else `bin`, with no branch (the kind of point is
/// unpredictable: a branch on it mispredicted about every other point).
fn pick_cell(findable: bool, cell: usize, bin: usize) -> usize {
    let other = usize::from(findable).wrapping_sub(1);
    cell ^ ((cell ^ bin) & other)
}

/// At most `SCAN` neighbours, found by [`Grid::scan_block`].
struct Near {
    ids: [u32; SCAN],
    len: usize,
}

impl Near {
    fn as_slice(&self) -> &[u32] {
        &self.ids[..self.len]
    }
}

/// A uniform choice among the near points that `accept` takes (all of them, in the
/// usual case that it takes every one: no second pass).
fn pick(near: &[u32], accept: &impl Fn(u32) -> bool, rng: &mut crate::rng::Stream) -> Option<u32> {
    // The index through u32 (n <= SCAN): the same as through usize, with a cheaper cast.
    let choose = |from: &[u32], rng: &mut crate::rng::Stream| match from.len() {
        0 => None,
        1 => Some(from[0]),
        n => Some(from[((rng.uniform() * n as f64) as u32).min(n as u32 - 1) as usize]),
    };
    if near.iter().all(|&j| accept(j)) {
        return choose(near, rng);
    }
    let mut kept = [0u32; SCAN];
    let mut n = 0;
    for &j in near.iter().filter(|&&j| accept(j)) {
        kept[n] = j;
        n += 1;
    }
    choose(&kept[..n], rng)
}

#[cfg(test)]
mod tests {
    use super::Grid;
    use crate::rng::Stream;

    fn ids(points: &[(f64, f64)]) -> impl Iterator<Item = (f64, f64, bool)> + '_ {
        points.iter().map(|&(x, y)| (x, y, true))
    }

    /// Sampling is uniform over the qualifying neighbours, on each of its paths (block
    /// lists with masks; block read in place or gathered; exact scan or rejection): every third point
    /// cannot be found, those numbered from a third of the count are accepted; each of
    /// point 0's qualifying neighbours (by brute force) is drawn with frequency 1/k
    /// (chi-square over 40,000 draws, 99.9 % critical value), and nothing else is ever
    /// drawn.
    #[test]
    fn sampled_neighbours_are_uniform_over_those_that_qualify() {
        // (points, spread of their positions, radius, of which the last `cluster` are
        // around point 0; gathered?, more than SCAN in the block?, masked path?)
        let cases = [
            (300, 1.0, 0.3, 0, true, true, false),
            (48, 1.0, 0.33, 0, true, false, false),
            (200, 0.3, 0.1, 0, false, true, false),
            (150, 1.0, 0.1, 8, false, false, false),
            (45, 0.2, 0.1, 0, false, false, true),
            (40, 1.0, 0.1, 8, false, false, true),
        ];
        for (case, (count, spread, radius, cluster, gathered, dense, masked)) in
            cases.into_iter().enumerate()
        {
            // A stream per case, so that each case's points do not depend on how many
            // draws the sampling of the cases before it took.
            let mut rng = Stream::new(11, 0, case as u64);
            let label = format!("{count} points in {spread} square, radius {radius}");
            let mut points: Vec<(f64, f64)> = (0..count)
                .map(|_| (spread * rng.uniform(), spread * rng.uniform()))
                .collect();
            for j in count - cluster..count {
                let angle = j as f64;
                points[j] = (
                    points[0].0 + 0.06 * angle.cos(),
                    points[0].1 + 0.06 * angle.sin(),
                );
            }
            let findable = |j: usize| j % 3 != 1;
            let from = count as u32 / 3;
            let mut g = Grid::new(1.0, 1.0, radius, true, points.len());
            g.rebuild(
                points
                    .iter()
                    .enumerate()
                    .map(|(j, &(x, y))| (x, y, findable(j))),
            );
            let block: usize = g.block(0).iter().map(|&c| g.run(c).len()).sum();
            let c = g.points[0].cell as usize;
            let hits = &mut super::Hits::default();
            let on_mask = (g.lists.as_ref()).is_some_and(|s| s.mask(c, points[0], 0, from, hits));
            assert_eq!(
                (g.gather, block > super::SCAN, on_mask),
                (gathered, dense, masked),
                "{label}"
            );
            let want: Vec<u32> = (1..count)
                .filter(|&j| findable(j) && j as u32 >= from)
                .filter(|&j| g.distance2(points[0], points[j]) <= radius * radius)
                .map(|j| j as u32)
                .collect();
            assert!(
                want.len() >= 3,
                "{label}: {} qualifying neighbours",
                want.len()
            );
            let draws = 40_000;
            let mut seen = std::collections::BTreeMap::new();
            for _ in 0..draws {
                let j = g.sample_neighbour(0, &mut rng, from).unwrap();
                *seen.entry(j).or_insert(0usize) += 1;
            }
            assert_eq!(seen.keys().copied().collect::<Vec<_>>(), want, "{label}");
            let e = draws as f64 / want.len() as f64;
            let chi2: f64 = seen.values().map(|&o| (o as f64 - e).powi(2) / e).sum();
            let df = (want.len() - 1) as f64;
            // Wilson-Hilferty approximation of the 99.9 % quantile of chi-square(df).
            let crit = df * (1.0 - 2.0 / (9.0 * df) + 3.09 * (2.0 / (9.0 * df)).sqrt()).powi(3);
            assert!(
                chi2 < crit,
                "{label}: chi2 = {chi2:.1} > {crit:.1} (df {df})"
            );
            assert_eq!(
                g.sample_neighbour(0, &mut rng, count as u32),
                None,
                "{label}"
            );
        }
    }

    /// The masked path (block lists) draws exactly what the scan of the cells' runs draws:
    /// for every point of sparse swarms (torus and box, square and not, and one crowded
    /// into the edge columns and rows, whose blocks wrap and rotate their bits), with
    /// and without the `from` filter, the same point and the same stream afterwards; and
    /// it is the path most points take.
    #[test]
    fn masked_sampling_draws_what_the_scan_draws() {
        let mut rng = Stream::new(5, 0, 0);
        let cases = [
            (true, 0.1, 60, (1.0, 1.0), false),
            (false, 0.1, 60, (1.0, 1.0), false),
            (true, 0.15, 30, (1.0, 1.0), false),
            (true, 0.1, 40, (1.0, 0.6), false),
            (false, 0.1, 40, (0.6, 1.0), false),
            (true, 0.1, 30, (1.0, 1.0), true),
            (false, 0.1, 30, (1.0, 1.0), true),
        ];
        for (torus, radius, count, (w, h), edges) in cases {
            let label = format!("torus {torus}, {w} x {h}, radius {radius}, edges {edges}");
            // Crowded: within 0.1 of a side, both coordinates (on the torus, into the
            // four corner cells, whose blocks all wrap).
            let at = |u: f64, len: f64| {
                if edges {
                    (u - 0.5) * 0.2 + len
                } else {
                    u * len
                }
            };
            let points: Vec<(f64, f64)> = (0..count)
                .map(|_| (at(rng.uniform(), w) % w, at(rng.uniform(), h) % h))
                .collect();
            let mut g = Grid::new(w, h, radius, torus, points.len());
            g.rebuild(
                points
                    .iter()
                    .enumerate()
                    .map(|(j, &(x, y))| (x, y, j % 3 != 1)),
            );
            let lists = g.lists.take();
            assert!(lists.is_some(), "{label}");
            let (mut on_mask, mut heard) = (0, 0);
            for i in 0..count as u32 {
                for from in [0, i + 1] {
                    let c = g.points[i as usize].cell as usize;
                    let hits = &mut super::Hits::default();
                    let p = points[i as usize];
                    on_mask += usize::from(lists.as_ref().unwrap().mask(c, p, i, from, hits));
                    let mut draws = [rng.clone(), rng.clone()];
                    let got: Vec<_> = [false, true]
                        .into_iter()
                        .zip(&mut draws)
                        .map(|(masked, r)| {
                            if masked {
                                g.lists = lists.clone();
                            }
                            let got = (g.sample_neighbour(i, r, from), r.uniform());
                            g.lists = None;
                            got
                        })
                        .collect();
                    assert_eq!(got[0], got[1], "{label}, point {i}, from {from}");
                    heard += usize::from(got[0].0.is_some());
                    rng.uniform();
                }
            }
            assert!(
                on_mask * 10 >= 2 * count * 9,
                "{label}: {on_mask} of {}",
                2 * count
            );
            assert!(heard >= count / 2, "{label}: {heard} heard");
        }
    }

    #[test]
    fn grid_neighbours_match_brute_force_on_the_torus_and_in_a_box() {
        let mut rng = Stream::new(3, 0, 0);
        for (torus, radius) in [(true, 0.1), (false, 0.1), (true, 0.45), (true, 0.03)] {
            let points: Vec<(f64, f64)> =
                (0..300).map(|_| (rng.uniform(), rng.uniform())).collect();
            let mut g = Grid::new(1.0, 1.0, radius, torus, points.len());
            g.rebuild(ids(&points));
            for i in 0..points.len() {
                let mut got = vec![];
                let n = g.neighbours(i as u32, &mut got);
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
