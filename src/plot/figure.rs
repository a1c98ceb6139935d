//! The drawing-neutral figure: titled axes and lines, each point with its 95 % interval
//! drawn as an error bar or as a band. `figures` builds them from a folder's rows; `draw`
//! renders them.

/// How a line shows its points' intervals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spread {
    /// A marker and an error bar at every point (a share or a mean per condition).
    Bars,
    /// A shaded band between the interval's ends (a series over time).
    Band,
    None,
}

/// (x, y, its 95 % interval if there is one).
pub type Point = (f64, f64, Option<(f64, f64)>);

#[derive(Clone, Debug)]
pub struct Line {
    pub label: String,
    /// (x, y, interval) sorted by x; the interval may be missing (a single run).
    pub points: Vec<Point>,
}

#[derive(Clone, Debug)]
pub struct Figure {
    /// The file name without extension.
    pub stem: String,
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub spread: Spread,
    /// Shares are drawn on [0, 1] whatever the data.
    pub unit_interval: bool,
    pub lines: Vec<Line>,
    /// A heat map instead of lines (`over x, y`).
    pub heat: Option<Heat>,
}

/// A heat map: a cell per (x, y) value pair, coloured by its value.
#[derive(Clone, Debug, Default)]
pub struct Heat {
    /// The x and y values, sorted; cells are evenly spaced whatever the values' spacing.
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// `values[j][i]` at (xs[i], ys[j]); `None` where no condition ran.
    pub values: Vec<Vec<Option<f64>>>,
}

impl Heat {
    pub fn set(&mut self, x: f64, y: f64, v: f64) {
        let (i, j) = (insert(&mut self.xs, x), insert(&mut self.ys, y));
        self.reshape(i, j);
        self.values[j][i] = Some(v);
    }

    /// Make room for a new x column or y row, keeping the cells where they were.
    fn reshape(&mut self, i: usize, j: usize) {
        let width = self.xs.len();
        if self.values.len() < self.ys.len() {
            self.values.insert(j, vec![None; width]);
        }
        for row in &mut self.values {
            if row.len() < width {
                row.insert(i, None);
            }
        }
    }
}

/// The position of `v` in the sorted `values`, inserted if new.
fn insert(values: &mut Vec<f64>, v: f64) -> usize {
    match values.iter().position(|x| *x >= v) {
        Some(k) if values[k] == v => k,
        Some(k) => {
            values.insert(k, v);
            k
        }
        None => {
            values.push(v);
            values.len() - 1
        }
    }
}

impl Figure {
    /// The x and y ranges that hold every point and interval, padded; never empty.
    pub fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let xs = self.lines.iter().flat_map(|l| l.points.iter().map(|p| p.0));
        let ys = self.lines.iter().flat_map(|l| {
            l.points.iter().flat_map(|(_, y, ci)| {
                let (lo, hi) = ci.unwrap_or((*y, *y));
                [*y, lo, hi]
            })
        });
        let x = padded(span(xs), 0.04);
        let y = if self.unit_interval {
            (0.0, 1.0)
        } else {
            padded(span(ys), 0.06)
        };
        (x, y)
    }
}

fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

fn padded((lo, hi): (f64, f64), by: f64) -> (f64, f64) {
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let width = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
    (lo - by * width, hi + by * width)
}
