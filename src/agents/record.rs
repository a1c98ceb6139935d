//! What an agent back-end records of a run, step by step: the trailing averages
//! (`average(x, W)`), the sampled observables and tracked poses (on the step-tolerant
//! time grids of [`crate::ir::time_grid`]), the stop condition, and at the end the
//! [`RunResult`]. Both agent back-ends (kilobot, points) call it after every step with the
//! state counts.
//!
//! A trailing average is the mean of x over the steps in the last W of the run (times in
//! (t - W, t]); before W has passed, over the steps so far, starting with t = 0.

use crate::ir::ex::WithAverages;
use crate::ir::time_grid::{Rounding, Series};
use crate::ir::{Plan, RunEnd, RunResult, TrackedRobot};
use std::collections::VecDeque;

struct Window {
    width: f64,
    values: VecDeque<(f64, f64)>,
    sum: f64,
}

pub struct Recorder<'a> {
    plan: &'a Plan,
    windows: Vec<Window>,
    averages: Vec<f64>,
    samples: Series<Vec<f64>>,
    tracks: Series<Vec<TrackedRobot>>,
}

impl<'a> Recorder<'a> {
    /// `track_every`: the back-end's `track every` (no tracks when `None`).
    pub fn new(plan: &'a Plan, track_every: Option<f64>) -> Recorder<'a> {
        Recorder {
            plan,
            windows: plan
                .averages
                .iter()
                .map(|(_, width)| Window {
                    width: *width,
                    values: VecDeque::new(),
                    sum: 0.0,
                })
                .collect(),
            averages: vec![0.0; plan.averages.len()],
            samples: Series::new(plan.sample_every, plan.horizon, Rounding::StepTolerant),
            tracks: Series::new(track_every, plan.horizon, Rounding::StepTolerant),
        }
    }

    /// The state at time t (call once per step, in time order): averages, then samples on
    /// the sampling grid. `extra(k)` may supply observable k itself (the msd column).
    pub fn step(&mut self, counts: &[i64], t: f64, extra: impl Fn(usize) -> Option<f64>) {
        for (k, w) in self.windows.iter_mut().enumerate() {
            let v = self.plan.averages[k].0.eval(counts, t);
            w.values.push_back((t, v));
            w.sum += v;
            while let Some(&(t0, v0)) = w.values.front() {
                if t0 > t - w.width + 1e-9 {
                    break;
                }
                w.values.pop_front();
                w.sum -= v0;
            }
            self.averages[k] = w.sum / w.values.len() as f64;
        }
        let (plan, averages) = (self.plan, &self.averages);
        let x = WithAverages { counts, averages };
        self.samples.record(t, || observe(plan, &x, t, &extra));
    }

    /// When the next sample is due (`None` without a sampling grid).
    pub fn next_sample(&self) -> Option<f64> {
        self.samples.next_time()
    }

    /// The robots' poses at time t (call once per step, in time order), on the tracking
    /// grid; `robots()` builds them and runs only when a point is due.
    pub fn track(&mut self, t: f64, robots: impl FnMut() -> Vec<TrackedRobot>) {
        self.tracks.record(t, robots);
    }

    fn view<'c>(&'c self, counts: &'c [i64]) -> WithAverages<'c> {
        WithAverages {
            counts,
            averages: &self.averages,
        }
    }

    pub fn stopped(&self, counts: &[i64], t: f64) -> bool {
        t >= self.plan.horizon - 1e-9 || self.plan.stop.eval_averaged(&self.view(counts), t) != 0.0
    }

    /// The run's result, ended at time t with these counts after `events` agent-steps;
    /// `extra` as for [`Recorder::step`].
    pub fn finish(
        self,
        counts: Vec<i64>,
        t: f64,
        events: u64,
        extra: impl Fn(usize) -> Option<f64>,
    ) -> RunResult {
        let values = observe(self.plan, &self.view(&counts), t, extra);
        let end = RunEnd {
            time: t,
            events,
            state: counts,
            averages: &self.averages,
            values,
        };
        RunResult::new(
            self.plan,
            end,
            self.samples.into_points(),
            self.tracks.into_points(),
        )
    }
}

/// Every observable now; `extra(k)` may supply observable k itself.
fn observe(
    plan: &Plan,
    x: &WithAverages,
    t: f64,
    extra: impl Fn(usize) -> Option<f64>,
) -> Vec<f64> {
    plan.observables
        .iter()
        .enumerate()
        .map(|(k, (_, e))| extra(k).unwrap_or_else(|| e.eval_averaged(x, t)))
        .collect()
}
