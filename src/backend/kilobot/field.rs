//! A named scalar grid field over the arena (the virtual pheromone of thesis ch. 6, eq 6.1),
//! updated explicitly every `period` seconds:
//!
//! `m(i,j) <- m(i,j) [0.5^(eps dt) - 4 gamma dt] + gamma dt [sum of the 4 neighbours]`
//!
//! - **Double buffer.** Every neighbour read uses the values before the update.
//! - **Border.** `Frozen` (the thesis's code): the outermost rows and columns are never
//!   updated nor thresholded, and act as fixed neighbours. `Closed` (Neumann, no flux): every
//!   cell is updated and a neighbour outside the grid reads as the cell itself, so diffusion
//!   conserves mass.
//! - **Threshold.** After an update, a cell below it becomes 0 (the robots' sensor tests
//!   `> 0`). **Cap**: a cell above it is lowered to it, at the update and at a deposit.
//! - **Cheap updates.** Each row keeps the span of columns that may be non-zero; a cell whose
//!   neighbourhood is all zero stays zero, so only the span of a row and its two neighbour
//!   rows (widened by one) is computed. Trails cover a small part of an arena, so an update
//!   costs about the trail's area, not the arena's.
//!
//! Cell (i, j) is column i, row j: the square [i h, (i+1) h) x [j h, (j+1) h) of the arena
//! [0, W] x [0, H], h = 1 / cells per metre. A point outside the grid reads and writes the
//! nearest cell (indices clamped, as the real ARK does).

use crate::ir::FieldFrame;
use crate::ir::scene::FieldGrid;

/// What happens at the grid's edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Border {
    /// The outermost cells are never updated (the thesis's ARK code).
    Frozen,
    /// No flux across the edge (Neumann): mass leaves only by evaporation.
    Closed,
}

/// A field's parameters, in base units.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldSpec {
    pub name: String,
    /// Cells per metre (150: 6.67 mm cells).
    pub cells_per_metre: f64,
    /// Update period dt, s.
    pub period: f64,
    /// Evaporation eps, half-lives per second: a factor 0.5^(eps dt) per update.
    pub evaporation: f64,
    /// Lattice diffusion gamma, 1/s.
    pub diffusion: f64,
    /// Cells below this become 0 after an update (0: never).
    pub threshold: f64,
    /// The largest value of a cell (`None`: unbounded).
    pub cap: Option<f64>,
    pub border: Border,
}

impl FieldSpec {
    /// The explicit scheme is stable (no cell turns negative) when 4 gamma dt <= 1.
    pub fn stability(&self) -> f64 {
        4.0 * self.diffusion * self.period
    }
}

/// A tracked field is recorded on at most this many coarse cells along a side (a block of
/// the field's cells each): the thesis's 300 x 300 field becomes 60 x 60 cells of 3.3 cm,
/// about a robot's width, so a trail shows, and 2 hours tracked every second keep about
/// 26 MB of levels.
pub const TRACKED_SIDE: usize = 64;

impl FieldSpec {
    /// The coarse grid a tracked run records this field on, over a `width` x `height`
    /// arena: blocks of b x b cells, b the smallest with at most [`TRACKED_SIDE`] blocks
    /// along either side.
    pub fn tracked_grid(&self, width: f64, height: f64) -> FieldGrid {
        let nx = cells_along(width, self.cells_per_metre);
        let ny = cells_along(height, self.cells_per_metre);
        let b = block(nx, ny);
        let side = b as f64 / self.cells_per_metre;
        FieldGrid {
            name: self.name.clone(),
            columns: nx.div_ceil(b),
            rows: ny.div_ceil(b),
            cell_width: side,
            cell_height: side,
        }
    }
}

fn block(nx: usize, ny: usize) -> usize {
    nx.max(ny).div_ceil(TRACKED_SIDE).max(1)
}

/// The largest number of cells one field may have (see `docs/language.md`, Limits): 16 M
/// cells of 8 bytes, two buffers, is 256 MB per run; the thesis's field has 90,000.
pub const MAX_FIELD_CELLS: f64 = 16_000_000.0;

/// The number of cells along a side of `length` m.
pub fn cells_along(length: f64, cells_per_metre: f64) -> usize {
    ((length * cells_per_metre) - 1e-9).ceil().max(1.0) as usize
}

#[derive(Clone, Debug)]
pub struct Field {
    pub spec: FieldSpec,
    pub nx: usize,
    pub ny: usize,
    values: Vec<f64>,
    before: Vec<f64>,
    /// Per row, the columns [lo, hi) outside which every cell is 0 (lo >= hi: all 0).
    span: Vec<(usize, usize)>,
    /// The same for `before`.
    before_span: Vec<(usize, usize)>,
    keep: f64,
    spread: f64,
}

impl Field {
    /// An empty field over a `width` x `height` arena.
    pub fn new(spec: FieldSpec, width: f64, height: f64) -> Field {
        let nx = cells_along(width, spec.cells_per_metre);
        let ny = cells_along(height, spec.cells_per_metre);
        let g = spec.diffusion * spec.period;
        Field {
            keep: 0.5f64.powf(spec.evaporation * spec.period) - 4.0 * g,
            spread: g,
            values: vec![0.0; nx * ny],
            before: vec![0.0; nx * ny],
            span: vec![(usize::MAX, 0); ny],
            before_span: vec![(usize::MAX, 0); ny],
            spec,
            nx,
            ny,
        }
    }

    /// The cell under point (x, y), clamped to the grid.
    pub fn cell_of(&self, x: f64, y: f64) -> (usize, usize) {
        let c = self.spec.cells_per_metre;
        let clamp = |v: f64, n: usize| (v * c).floor().clamp(0.0, (n - 1) as f64) as usize;
        (clamp(x, self.nx), clamp(y, self.ny))
    }

    /// The centre of cell (i, j), m.
    pub fn centre_of(&self, i: usize, j: usize) -> (f64, f64) {
        let h = 1.0 / self.spec.cells_per_metre;
        ((i as f64 + 0.5) * h, (j as f64 + 0.5) * h)
    }

    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.values[j * self.nx + i]
    }

    /// Add `amount` to cell (i, j) (then cap it).
    pub fn add(&mut self, i: usize, j: usize, amount: f64) {
        let v = &mut self.values[j * self.nx + i];
        *v += amount;
        if let Some(cap) = self.spec.cap {
            *v = v.min(cap);
        }
        let s = &mut self.span[j];
        *s = (s.0.min(i), s.1.max(i + 1));
    }

    /// Add `amount` to the cell under point (x, y).
    pub fn deposit(&mut self, x: f64, y: f64, amount: f64) {
        let (i, j) = self.cell_of(x, y);
        self.add(i, j, amount);
    }

    /// The field now on its tracked grid ([`FieldSpec::tracked_grid`]): each coarse cell
    /// the largest value of its block, as a level of the largest value of all.
    pub fn snapshot(&self, time: f64, field: u32) -> FieldFrame {
        let b = block(self.nx, self.ny);
        let columns = self.nx.div_ceil(b);
        let mut coarse = vec![0.0f64; columns * self.ny.div_ceil(b)];
        for (j, span) in self.span.iter().enumerate() {
            let row = &self.values[j * self.nx..(j + 1) * self.nx];
            for i in span.0..span.1.min(self.nx) {
                let c = &mut coarse[(j / b) * columns + i / b];
                *c = c.max(row[i]);
            }
        }
        let max = coarse.iter().fold(0.0f64, |m, v| m.max(*v));
        let level = |v: f64| {
            if v > 0.0 {
                (v / max * 255.0).ceil().clamp(1.0, 255.0) as u8
            } else {
                0
            }
        };
        FieldFrame {
            time,
            field,
            max,
            levels: coarse.into_iter().map(level).collect(),
        }
    }

    /// The sum of every cell.
    pub fn mass(&self) -> f64 {
        self.values.iter().sum()
    }

    /// Row `j`'s columns [lo, hi) outside which every cell is 0 (lo >= hi: all 0).
    pub fn row_span(&self, j: usize) -> (usize, usize) {
        self.span[j]
    }

    /// Whether a cell of columns `i` and rows `j` may be non-zero (from the row spans).
    pub fn any_in(&self, i: std::ops::Range<usize>, j: std::ops::Range<usize>) -> bool {
        self.span[j]
            .iter()
            .any(|&(lo, hi)| lo < hi && lo < i.end && i.start < hi)
    }

    /// Whether every cell is 0.
    pub fn is_empty(&self) -> bool {
        self.span.iter().all(|s| s.0 >= s.1)
    }

    /// One update of eq 6.1.
    pub fn update(&mut self) {
        // `values` now holds the stale buffer (with its span), `before` the current one.
        std::mem::swap(&mut self.values, &mut self.before);
        std::mem::swap(&mut self.span, &mut self.before_span);
        let (first, last) = match self.spec.border {
            Border::Frozen => (1, self.ny.saturating_sub(1)),
            Border::Closed => (0, self.ny),
        };
        for j in 0..self.ny {
            self.clear_stale(j);
            if (first..last).contains(&j) {
                self.update_row(j);
            } else {
                // A frozen row keeps its values.
                let row = j * self.nx..(j + 1) * self.nx;
                self.values[row.clone()].copy_from_slice(&self.before[row]);
                self.span[j] = self.before_span[j];
            }
        }
    }

    /// Zero what row j of the stale buffer held, so that only spans need computing.
    fn clear_stale(&mut self, j: usize) {
        let (lo, hi) = self.span[j];
        if lo < hi {
            let row = j * self.nx;
            self.values[row + lo..row + hi].fill(0.0);
        }
        self.span[j] = (usize::MAX, 0);
    }

    /// Row j from the previous values: only the columns the neighbourhood's spans reach.
    fn update_row(&mut self, j: usize) {
        let nx = self.nx;
        let near = self.before_span[j.saturating_sub(1)..(j + 2).min(self.ny)].iter();
        let (lo, hi) = near.fold((usize::MAX, 0), |a, s| (a.0.min(s.0), a.1.max(s.1)));
        let row = j * nx;
        let mut span = (usize::MAX, 0);
        let (first, last) = match self.spec.border {
            Border::Frozen => (1, nx.saturating_sub(1)),
            Border::Closed => (0, nx),
        };
        if self.spec.border == Border::Frozen {
            // The frozen end columns keep their values.
            for i in [0, nx - 1] {
                let v = self.before[row + i];
                self.values[row + i] = v;
                if v != 0.0 {
                    span = (span.0.min(i), span.1.max(i + 1));
                }
            }
        }
        if lo < hi {
            for i in lo.saturating_sub(1).max(first)..(hi + 1).min(last) {
                let v = self.next_value(i, j);
                self.values[row + i] = v;
                if v != 0.0 {
                    span = (span.0.min(i), span.1.max(i + 1));
                }
            }
        }
        self.span[j] = span;
    }

    /// Eq 6.1 at cell (i, j) over the previous values, thresholded and capped.
    fn next_value(&self, i: usize, j: usize) -> f64 {
        let (nx, ny) = (self.nx, self.ny);
        let b = &self.before;
        let at = |i: usize, j: usize| b[j * nx + i];
        let me = at(i, j);
        // Outside the grid (closed border only) a neighbour reads as the cell itself.
        let west = if i > 0 { at(i - 1, j) } else { me };
        let east = if i + 1 < nx { at(i + 1, j) } else { me };
        let south = if j > 0 { at(i, j - 1) } else { me };
        let north = if j + 1 < ny { at(i, j + 1) } else { me };
        let mut v = me * self.keep + (west + east + south + north) * self.spread;
        if v < self.spec.threshold {
            v = 0.0;
        }
        match self.spec.cap {
            Some(cap) => v.min(cap),
            None => v,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The thesis's field (eq 6.1) with update period `dt`, on a 2 m
    /// arena (300 x 300 cells).
    fn thesis(dt: f64, threshold: f64) -> Field {
        let spec = FieldSpec {
            name: "pheromone".into(),
            cells_per_metre: 150.0,
            period: dt,
            evaporation: 0.1,
            diffusion: 0.02,
            threshold,
            cap: None,
            border: Border::Frozen,
        };
        Field::new(spec, 2.0, 2.0)
    }

    /// The time (s) at which an isolated drop of 250 at the arena's centre has fallen below
    /// the threshold everywhere.
    fn lifetime_of_a_drop(dt: f64) -> f64 {
        let mut f = thesis(dt, 0.5);
        f.deposit(1.0, 1.0, 250.0);
        let mut updates = 0;
        while !f.is_empty() {
            f.update();
            updates += 1;
            assert!(updates < 10_000, "the drop never vanishes");
        }
        updates as f64 * dt
    }

    #[test]
    fn the_grid_has_150_cells_per_metre() {
        let f = thesis(0.5, 0.5);
        assert_eq!((f.nx, f.ny), (300, 300));
        assert_eq!(f.cell_of(1.0, 1.0), (150, 150));
        assert_eq!(f.cell_of(-1.0, 5.0), (0, 299), "clamped");
    }

    /// Without threshold or border effects the total decays exactly by 0.5^(eps dt) per
    /// update: 250 becomes 125 after 10 s, with either period.
    #[test]
    fn mass_halves_every_ten_seconds_without_threshold() {
        for dt in [0.5, 1.0] {
            let mut f = thesis(dt, 0.0);
            f.deposit(1.0, 1.0, 250.0);
            let factor = 0.5f64.powf(0.1 * dt);
            let mut expected = 250.0;
            for _ in 0..(10.0 / dt) as usize {
                f.update();
                expected *= factor;
                assert!(
                    (f.mass() - expected).abs() < 1e-9,
                    "{} {expected}",
                    f.mass()
                );
            }
            assert!((f.mass() - 125.0).abs() < 1e-9, "dt {dt}: {}", f.mass());
        }
    }

    /// Derived from eq 6.1: an isolated 250 drop falls below 0.5 everywhere at 48.5 s
    /// (dt 0.5 s) and 50 s (dt 1 s).
    #[test]
    fn an_isolated_drop_vanishes_at_the_derived_times() {
        assert_eq!(lifetime_of_a_drop(0.5), 48.5);
        assert_eq!(lifetime_of_a_drop(1.0), 50.0);
    }

    /// The sparse update equals a dense one (every interior cell computed) bit for bit.
    #[test]
    fn the_sparse_update_equals_the_dense_one() {
        let mut f = thesis(0.5, 0.5);
        for (x, y) in [
            (0.3, 0.4),
            (0.31, 0.4),
            (1.5, 1.9),
            (0.001, 1.0),
            (1.999, 0.002),
        ] {
            f.deposit(x, y, 250.0);
        }
        let mut dense = f.values.clone();
        for _ in 0..40 {
            f.update();
            dense = dense_update(&f, &dense);
            assert_eq!(f.values, dense);
        }
    }

    fn dense_update(f: &Field, old: &[f64]) -> Vec<f64> {
        let mut g = f.clone();
        g.values = old.to_vec();
        g.before = old.to_vec();
        let mut out = old.to_vec();
        for j in 1..f.ny - 1 {
            for i in 1..f.nx - 1 {
                out[j * f.nx + i] = g.next_value(i, j);
            }
        }
        out
    }

    /// A closed border conserves mass under diffusion: with no evaporation a drop in a
    /// corner keeps its mass.
    #[test]
    fn a_closed_border_lets_nothing_out() {
        let mut f = thesis(1.0, 0.0);
        f.spec.border = Border::Closed;
        f.spec.evaporation = 0.0;
        f = Field::new(f.spec.clone(), 0.2, 0.1);
        f.deposit(0.0, 0.0, 100.0);
        for _ in 0..500 {
            f.update();
        }
        assert!((f.mass() - 100.0).abs() < 1e-9, "{}", f.mass());
        assert!(
            f.get(f.nx - 1, f.ny - 1) > 0.0,
            "it spread to the far corner"
        );
    }

    /// A frozen border keeps its cells; a cap holds cells down at deposit and update.
    #[test]
    fn frozen_borders_stay_and_caps_hold() {
        let mut f = thesis(0.5, 0.5);
        f.deposit(0.0, 0.0, 10.0);
        f.update();
        assert_eq!(f.get(0, 0), 10.0);
        let mut spec = f.spec.clone();
        spec.cap = Some(100.0);
        let mut c = Field::new(spec, 2.0, 2.0);
        c.deposit(1.0, 1.0, 250.0);
        assert_eq!(c.get(150, 150), 100.0);
        c.add(150, 150, 250.0);
        c.update();
        assert!(c.get(150, 150) <= 100.0);
    }

    /// The thesis's 300 x 300 field is tracked on 60 x 60 blocks of 5 cells: a deposit
    /// shows in its block at the top level, a smaller one at its share of it.
    #[test]
    fn a_snapshot_keeps_each_blocks_largest_value_as_a_level() {
        let mut f = thesis(0.5, 0.5);
        let grid = f.spec.tracked_grid(2.0, 2.0);
        assert_eq!((grid.columns, grid.rows), (60, 60));
        assert!((grid.cell_width - 5.0 / 150.0).abs() < 1e-12);
        f.add(151, 152, 100.0);
        f.add(150, 150, 20.0);
        f.add(7, 299, 1e-3);
        let s = f.snapshot(3.0, 0);
        assert_eq!((s.time, s.field, s.max), (3.0, 0, 100.0));
        assert_eq!(s.levels.len(), 3600);
        assert_eq!(s.levels[30 * 60 + 30], 255, "block (30, 30) holds 100");
        assert_eq!(s.levels[59 * 60 + 1], 1, "a faint cell still shows");
        assert_eq!(s.levels.iter().filter(|l| **l > 0).count(), 2);
        assert!(
            thesis(0.5, 0.5)
                .snapshot(0.0, 0)
                .levels
                .iter()
                .all(|l| *l == 0)
        );
    }

    #[test]
    fn the_thesis_scheme_is_stable() {
        assert!(thesis(0.5, 0.5).spec.stability() <= 1.0);
        assert!((thesis(1.0, 0.5).spec.stability() - 0.08).abs() < 1e-12);
    }

    /// A robot crossing the arena along a row at 1 cm/s and dropping 250 every 0.2 s (the
    /// thesis's simulated ARK): the time from when a cell was first laid until it reads 0
    /// again, over the cells of the trail.
    fn trail_lifetimes(dt: f64) -> Vec<f64> {
        let mut f = thesis(dt, 0.5);
        let per_update = (dt / 0.1).round() as u64;
        let (mut laid, mut gone) = (vec![None; f.nx], vec![None; f.nx]);
        for step in 1..=4000u64 {
            let t = step as f64 * 0.1;
            if step % per_update == 0 {
                f.update();
            }
            for i in 0..f.nx {
                if laid[i].is_some() && gone[i].is_none() && f.get(i, 150) == 0.0 {
                    gone[i] = Some(t);
                }
            }
            let x = 0.2 + 0.01 * t;
            if step % 2 == 0 && x < 1.8 {
                f.deposit(x, 1.0, 250.0);
                let (i, _) = f.cell_of(x, 1.0);
                laid[i].get_or_insert(t);
            }
        }
        let mut out: Vec<f64> = (0..f.nx)
            .filter_map(|i| Some(gone[i]? - laid[i]?))
            .collect();
        out.sort_by(f64::total_cmp);
        out
    }

    /// A reference model of eq 6.1 derives a median trail lifetime of 84.6 s with either period
    /// from a NumPy model whose order of deposit and update it does not state; this
    /// kernel, depositing after the update of a step, gives 84.1 s (dt 0.5) and 84.0 s
    /// (dt 1): within 1 s, and the same for both periods as the derivation says.
    #[test]
    fn a_trail_laid_at_one_cm_per_second_lives_about_85_seconds() {
        for dt in [0.5, 1.0] {
            let life = trail_lifetimes(dt);
            assert_eq!(
                life.len(),
                240,
                "every cell of the 1.6 m trail was laid and vanished"
            );
            let median = life[life.len() / 2];
            assert!((median - 84.6).abs() < 1.0, "dt {dt}: median {median}");
        }
    }
}
