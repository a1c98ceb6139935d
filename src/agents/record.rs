//! What an agent back-end records of a run, step by step: the trailing averages
//! (`average(x, W)`), the sampled observables, the stop condition and the outcome. Both
//! agent back-ends (kilobot, points) call it after every step with the state counts.
//!
//! A trailing average is the mean of x over the steps in the last W of the run (times in
//! (t - W, t]); before W has passed, over the steps so far, starting with t = 0.

use crate::ir::Plan;
use crate::ir::ex::WithAverages;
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
    pub samples: Vec<(f64, Vec<f64>)>,
    next_sample: u64,
}

impl<'a> Recorder<'a> {
    pub fn new(plan: &'a Plan) -> Recorder<'a> {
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
            samples: vec![],
            next_sample: 0,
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
        let Some(dt) = self.plan.sample_every else {
            return;
        };
        while (self.next_sample as f64) * dt <= t + 1e-9 * dt {
            let time = (self.next_sample as f64 * dt).min(self.plan.horizon);
            let values = self.observe(counts, t, &extra);
            self.samples.push((time, values));
            self.next_sample += 1;
        }
    }

    fn view<'c>(&'c self, counts: &'c [i64]) -> WithAverages<'c> {
        WithAverages {
            counts,
            averages: &self.averages,
        }
    }

    /// Every observable now.
    pub fn observe(
        &self,
        counts: &[i64],
        t: f64,
        extra: impl Fn(usize) -> Option<f64>,
    ) -> Vec<f64> {
        let x = self.view(counts);
        self.plan
            .observables
            .iter()
            .enumerate()
            .map(|(k, (_, e))| extra(k).unwrap_or_else(|| e.eval_averaged(&x, t)))
            .collect()
    }

    pub fn stopped(&self, counts: &[i64], t: f64) -> bool {
        t >= self.plan.horizon - 1e-9 || self.plan.stop.eval_averaged(&self.view(counts), t) != 0.0
    }

    /// The first outcome whose condition holds (the count of outcomes if none does).
    pub fn outcome(&self, counts: &[i64], t: f64) -> usize {
        let x = self.view(counts);
        let outcomes = &self.plan.outcomes;
        outcomes
            .iter()
            .position(|(_, when)| when.as_ref().is_none_or(|w| w.eval_averaged(&x, t) != 0.0))
            .unwrap_or(outcomes.len())
    }
}
