//! The exact SSA kernel: Gillespie's direct method over bound propensities, with thinning
//! for rates that vary in time.
//!
//! Time is cut into windows. A window never crosses a breakpoint (a rate jump, a timed
//! change, a sampling time, the horizon). At a window start every time-varying reaction gets
//! an upper bound of its propensity over the window by interval evaluation; reactions whose
//! bound is a single value over the whole window are exact there (steps between their
//! jumps). Candidate events are drawn from the bounding process and a candidate of an
//! inexact reaction is accepted with probability a(t)/bound (Lewis-Shedler thinning), which
//! is exact; a rejected candidate leaves the bounds valid, so nothing is recomputed.

use super::network::{Network, Rate};
use super::rng::Stream;
use crate::lower::interval::bounds;
use crate::lower::{Ex, Plan};

/// What one replicate produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// Index into the plan's outcomes (or 0 when it declares none).
    pub outcome: usize,
    /// When the stop condition held.
    pub stop_time: f64,
    pub events: u64,
    /// Observables at the stop time.
    pub final_values: Vec<f64>,
    /// Observables at each sampling time up to the stop (post-event convention).
    pub samples: Vec<(f64, Vec<f64>)>,
    pub final_state: Vec<i64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RunError {
    pub message: String,
    pub reaction: Option<usize>,
}

/// Recompute the running total from scratch this often, so rounding cannot accumulate.
const RESUM_EVERY: u64 = 512;
/// Target number of bounding events per thinning window.
const EVENTS_PER_WINDOW: f64 = 16.0;

pub struct Engine<'a> {
    plan: &'a Plan,
    net: &'a Network,
    x: Vec<i64>,
    t: f64,
    /// Bound of each propensity over the current window.
    a: Vec<f64>,
    /// Window bound of the time-varying rate constant (or propensity), per reaction.
    coef: Vec<f64>,
    exact: Vec<bool>,
    total: f64,
    window_end: f64,
    window_len: f64,
    events: u64,
    next_sample: u64,
    samples: Vec<(f64, Vec<f64>)>,
}

impl<'a> Engine<'a> {
    pub fn new(plan: &'a Plan, net: &'a Network) -> Self {
        let n = net.reactions.len();
        Engine {
            plan,
            net,
            x: plan.net.initial.clone(),
            t: 0.0,
            a: vec![0.0; n],
            coef: vec![1.0; n],
            exact: vec![true; n],
            total: 0.0,
            window_end: 0.0,
            window_len: plan.horizon.max(f64::MIN_POSITIVE),
            events: 0,
            next_sample: 0,
            samples: vec![],
        }
    }

    /// Run one replicate to its stop condition.
    pub fn run(mut self, rng: &mut Stream) -> Result<RunResult, RunError> {
        self.at_boundary()?;
        if !self.stopped() {
            self.advance(rng)?;
        }
        Ok(self.finish())
    }

    fn stopped(&self) -> bool {
        self.t >= self.plan.horizon || self.plan.stop.eval(&self.x, self.t) != 0.0
    }

    fn advance(&mut self, rng: &mut Stream) -> Result<(), RunError> {
        loop {
            self.open_window()?;
            if self.window(rng)? {
                return Ok(());
            }
            self.t = self.window_end;
            self.at_boundary()?;
            if self.stopped() {
                return Ok(());
            }
        }
    }

    /// Events inside the current window. Returns true when the stop condition held.
    fn window(&mut self, rng: &mut Stream) -> Result<bool, RunError> {
        loop {
            if self.total <= 0.0 {
                return Ok(false);
            }
            let t_next = self.t + rng.exponential() / self.total;
            if t_next >= self.window_end {
                return Ok(false);
            }
            self.t = t_next;
            let j = self.select(rng.uniform() * self.total);
            if !self.exact[j] && !self.accept(j, rng)? {
                continue;
            }
            self.fire(j)?;
            if self.plan.stop.eval(&self.x, self.t) != 0.0 {
                return Ok(true);
            }
        }
    }

    fn select(&self, mut target: f64) -> usize {
        let mut last = 0;
        for (j, &a) in self.a.iter().enumerate() {
            if a > 0.0 {
                last = j;
                target -= a;
                if target < 0.0 {
                    return j;
                }
            }
        }
        last
    }

    fn accept(&mut self, j: usize, rng: &mut Stream) -> Result<bool, RunError> {
        let actual = self.exact_propensity(j, self.t)?;
        Ok(rng.uniform() * self.a[j] < actual)
    }

    fn exact_propensity(&self, j: usize, t: f64) -> Result<f64, RunError> {
        let r = &self.net.reactions[j];
        let v = match &r.rate {
            Rate::Constant => r.scale * r.kernel.combinations(&self.x),
            Rate::TimeCoefficient(e) => {
                e.eval(&self.x, t) * r.scale * r.kernel.combinations(&self.x)
            }
            Rate::Propensity { expr, .. } => expr.eval(&self.x, t),
        };
        self.check_value(j, v)
    }

    fn check_value(&self, j: usize, v: f64) -> Result<f64, RunError> {
        if v >= 0.0 && v.is_finite() {
            return Ok(v);
        }
        let name = &self.plan.net.reactions[j].name;
        let what = if v.is_nan() {
            "not a number".to_string()
        } else {
            format!("{v}")
        };
        Err(RunError {
            message: format!(
                "the propensity of reaction `{name}` is {what} at t = {}",
                self.t
            ),
            reaction: Some(j),
        })
    }

    fn fire(&mut self, j: usize) -> Result<(), RunError> {
        let net = self.net;
        for &(s, d) in &net.reactions[j].delta {
            let v = &mut self.x[s as usize];
            *v += d;
            if *v < 0 {
                let (name, sp) = (
                    &self.plan.net.reactions[j].name,
                    &self.plan.net.species[s as usize],
                );
                let message = format!(
                    "reaction `{name}` fired with too few {sp} and made its count negative at t = {}; its propensity must be 0 when a reactant is missing",
                    self.t
                );
                return Err(RunError {
                    message,
                    reaction: Some(j),
                });
            }
        }
        self.events += 1;
        for &k in &net.dependents[j] {
            self.refresh(k as usize)?;
        }
        if self.events % RESUM_EVERY == 0 {
            self.total = self.a.iter().sum();
        }
        Ok(())
    }

    /// Recompute reaction k's bound after a state change, within the current window.
    fn refresh(&mut self, k: usize) -> Result<(), RunError> {
        let r = &self.net.reactions[k];
        let new = match &r.rate {
            Rate::Constant => self.check_value(k, r.scale * r.kernel.combinations(&self.x))?,
            Rate::TimeCoefficient(_) => self.coef[k] * r.scale * r.kernel.combinations(&self.x),
            Rate::Propensity {
                expr,
                reads_time: false,
            } => self.check_value(k, expr.eval(&self.x, self.t))?,
            Rate::Propensity {
                expr,
                reads_time: true,
            } => {
                let b = bounds(
                    expr,
                    &self.x,
                    self.t,
                    self.window_end.next_down().max(self.t),
                );
                self.exact[k] = b.is_point();
                self.bound_value(k, b.hi)?
            }
        };
        self.total += new - self.a[k];
        self.a[k] = new;
        Ok(())
    }

    fn bound_value(&self, k: usize, hi: f64) -> Result<f64, RunError> {
        if hi.is_nan() || hi == f64::INFINITY {
            let name = &self.plan.net.reactions[k].name;
            return Err(RunError {
                message: format!(
                    "cannot bound the propensity of reaction `{name}` near t = {}",
                    self.t
                ),
                reaction: Some(k),
            });
        }
        if hi < 0.0 {
            return self.check_value(k, hi);
        }
        // Bounds are widened by a few ulps so rounding in the point evaluation cannot exceed them.
        Ok(hi * (1.0 + 4.0 * f64::EPSILON))
    }

    /// The next time the run must pause at: a breakpoint or a sampling time.
    fn next_boundary(&self) -> f64 {
        let i = self.net.breakpoints.partition_point(|b| *b <= self.t);
        let bp = self
            .net
            .breakpoints
            .get(i)
            .copied()
            .unwrap_or(self.plan.horizon);
        match self.plan.sample_every {
            Some(dt) => bp.min(self.next_sample as f64 * dt),
            None => bp,
        }
    }

    fn open_window(&mut self) -> Result<(), RunError> {
        let boundary = self.next_boundary();
        self.window_end = boundary;
        if !self.bound_time_varying(boundary)? {
            self.window_end = boundary.min(self.t + self.window_len);
            if self.window_end < boundary {
                self.bound_time_varying(self.window_end)?;
            }
        }
        self.total = self.a.iter().sum();
        let len = EVENTS_PER_WINDOW / self.total.max(f64::MIN_POSITIVE);
        self.window_len = len.max(self.plan.horizon * 1e-9);
        Ok(())
    }

    /// Bound every time-varying reaction over [t, end); true when all bounds are exact.
    /// The window is half-open: the value at `end` itself belongs to the next window, which
    /// keeps a step that jumps exactly at a breakpoint exact on both sides.
    fn bound_time_varying(&mut self, end: f64) -> Result<bool, RunError> {
        let net = self.net;
        let end = end.next_down().max(self.t);
        let mut all_exact = true;
        for &k in &net.time_varying {
            let k = k as usize;
            let r = &net.reactions[k];
            let (b, factor) = match &r.rate {
                Rate::TimeCoefficient(e) => (
                    bounds(e, &self.x, self.t, end),
                    r.scale * r.kernel.combinations(&self.x),
                ),
                Rate::Propensity { expr, .. } => (bounds(expr, &self.x, self.t, end), 1.0),
                Rate::Constant => continue,
            };
            self.exact[k] = b.is_point();
            all_exact &= self.exact[k];
            let hi = if self.exact[k] {
                self.check_value(k, b.hi)?
            } else {
                self.bound_value(k, b.hi)?
            };
            self.coef[k] = hi;
            self.a[k] = hi * factor;
        }
        Ok(all_exact)
    }

    /// At a breakpoint: apply timed changes due now, refresh everything, record samples.
    fn at_boundary(&mut self) -> Result<(), RunError> {
        let t = self.t;
        for change in self.plan.net.changes.iter().filter(|c| c.time == t) {
            let values: Vec<f64> = change
                .sets
                .iter()
                .map(|(_, e)| e.eval(&self.x, t))
                .collect();
            for ((s, _), v) in change.sets.iter().zip(values) {
                if !(v >= 0.0 && v.fract() == 0.0) {
                    let message = format!(
                        "a timed change at t = {t} sets {} to {v}, which is not a count",
                        self.plan.net.species[*s as usize]
                    );
                    return Err(RunError {
                        message,
                        reaction: None,
                    });
                }
                self.x[*s as usize] = v as i64;
            }
        }
        for k in 0..self.net.reactions.len() {
            if !self.net.reactions[k].varies_in_time() {
                self.refresh(k)?;
            }
        }
        self.record_samples();
        Ok(())
    }

    fn record_samples(&mut self) {
        let Some(dt) = self.plan.sample_every else {
            return;
        };
        while self.next_sample as f64 * dt <= self.t
            && self.next_sample as f64 * dt <= self.plan.horizon
        {
            let time = self.next_sample as f64 * dt;
            let values = self.observe();
            self.samples.push((time, values));
            self.next_sample += 1;
        }
    }

    fn observe(&self) -> Vec<f64> {
        self.plan
            .observables
            .iter()
            .map(|(_, e)| e.eval(&self.x, self.t))
            .collect()
    }

    fn finish(self) -> RunResult {
        let outcome = classify(&self.plan.outcomes, &self.x, self.t);
        RunResult {
            outcome,
            stop_time: self.t,
            events: self.events,
            final_values: self.observe(),
            samples: self.samples,
            final_state: self.x,
        }
    }
}

/// The first outcome whose condition holds; `otherwise` (None) always holds.
pub fn classify(outcomes: &[(String, Option<Ex>)], x: &[i64], t: f64) -> usize {
    outcomes
        .iter()
        .position(|(_, when)| when.as_ref().is_none_or(|w| w.eval(x, t) != 0.0))
        .unwrap_or(outcomes.len())
}
