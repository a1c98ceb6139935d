//! The time grids a run records on (`sample every`, `track every`): point k at time
//! k * every, recorded once the run reaches it, with the rounding rule of the back-end
//! family ([`Rounding`]). Every back-end records its samples and tracks through one
//! [`Series`], so the grid arithmetic lives only here.
//! May import: std only (pure arithmetic on times).

/// Tolerance, relative to the grid spacing, under which two times count as the same.
const TOLERANCE: f64 = 1e-9;

/// How grid times meet the run's own times. The two rules differ in output (a run on a
/// fixed step can pass the horizon, the SSA never records past it), so each back-end
/// family keeps its own; both exist to keep a point that rounding would lose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rounding {
    /// For the back-ends that advance in fixed steps (kilobot, points) and see the grid
    /// only at step times, which rounding can put a hair before a point (3 * 0.1 <
    /// 0.30000000000000004): a point is due once a step is within 1e-9 * every of it, and
    /// is stamped with its grid time clamped to the horizon (a last step past the horizon
    /// stamps every point it makes due with the horizon).
    StepTolerant,
    /// For the SSA, which pauses exactly at every point's time ([`Series::next_time`] is a
    /// window boundary): a point is due once the time reaches it, and never past the
    /// horizon; a point that rounding puts a hair past the horizon (3 * 0.1 > 0.3) is
    /// stamped with the horizon, so the last sample is not lost.
    Exact,
}

/// At most how many points a run ending by `horizon` records on the grid of spacing
/// `every` (point 0 and one a step-tolerant run stamps at the horizon included; none
/// without a grid). A float: for hostile input it is astronomically large.
pub fn most_points(every: Option<f64>, horizon: f64) -> f64 {
    every.map_or(0.0, |every| (horizon / every).floor() + 2.0)
}

/// One time grid and the index of its next point.
#[derive(Clone, Debug)]
struct TimeGrid {
    every: f64,
    horizon: f64,
    rounding: Rounding,
    next: u64,
}

impl TimeGrid {
    /// k * every, the unrounded time of point k.
    fn raw(&self, k: u64) -> f64 {
        k as f64 * self.every
    }

    /// The time point k is recorded at.
    fn time(&self, k: u64) -> f64 {
        let (raw, h) = (self.raw(k), self.horizon);
        match self.rounding {
            Rounding::StepTolerant => raw.min(h),
            Rounding::Exact if raw > h && raw - h <= TOLERANCE * self.every => h,
            Rounding::Exact => raw,
        }
    }

    /// Has the run, now at time t, reached the next point?
    fn next_due(&self, t: f64) -> bool {
        match self.rounding {
            Rounding::StepTolerant => self.raw(self.next) <= t + TOLERANCE * self.every,
            Rounding::Exact => self.time(self.next) <= t.min(self.horizon),
        }
    }
}

/// Values recorded on a time grid (observables, robot poses...), in time order. Without a
/// grid (no `sample every` / `track every`) nothing is recorded.
#[derive(Clone, Debug)]
pub struct Series<T> {
    grid: Option<TimeGrid>,
    points: Vec<(f64, T)>,
}

impl<T> Series<T> {
    /// A series on the grid of spacing `every` (none when `None`) of a run that ends at
    /// `horizon` at the latest.
    pub fn new(every: Option<f64>, horizon: f64, rounding: Rounding) -> Series<T> {
        Series {
            grid: every.map(|every| TimeGrid {
                every,
                horizon,
                rounding,
                next: 0,
            }),
            points: Vec::new(),
        }
    }

    /// The run is at time t (call in time order): record `value()`, the state now, at
    /// every grid point reached since the last call.
    pub fn record(&mut self, t: f64, mut value: impl FnMut() -> T) {
        let Some(grid) = &mut self.grid else {
            return;
        };
        while grid.next_due(t) {
            self.points.push((grid.time(grid.next), value()));
            grid.next += 1;
        }
    }

    /// When the next point is due (`None` without a grid).
    pub fn next_time(&self) -> Option<f64> {
        self.grid.as_ref().map(|g| g.time(g.next))
    }

    /// The recorded (time, value) points.
    pub fn into_points(self) -> Vec<(f64, T)> {
        self.points
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn times(series: Series<()>) -> Vec<f64> {
        series.into_points().into_iter().map(|(t, _)| t).collect()
    }

    /// A step a hair before a point records it (step-tolerant), and a last step past the
    /// horizon stamps its points with the horizon.
    #[test]
    fn step_tolerant_points_are_due_a_hair_early_and_clamped_to_the_horizon() {
        let mut s = Series::new(Some(1.0), 2.5, Rounding::StepTolerant);
        for t in [0.0, 1.0 - 1e-12, 2.0, 3.0] {
            s.record(t, || ());
        }
        assert_eq!(times(s), [0.0, 1.0, 2.0, 2.5]);
    }

    /// The SSA records nothing past the horizon, but a point a hair past it is the horizon.
    #[test]
    fn exact_points_wait_for_their_time_and_stop_at_the_horizon() {
        let mut s = Series::new(Some(0.1), 0.3, Rounding::Exact);
        s.record(0.1 - 1e-12, || ());
        assert_eq!(s.next_time(), Some(0.1));
        s.record(0.2, || ());
        assert_eq!(s.next_time(), Some(0.3));
        s.record(0.5, || ());
        assert_eq!(s.next_time(), Some(0.4));
        assert_eq!(times(s), [0.0, 0.1, 0.2, 0.3]);
    }

    #[test]
    fn without_a_grid_nothing_is_recorded() {
        let mut s = Series::new(None, 1.0, Rounding::Exact);
        s.record(1.0, || ());
        assert_eq!((s.next_time(), times(s).len()), (None, 0));
    }
}
