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

mod lane_loop;

use super::network::{Hot, Network, Rate, Step};
use super::program::EventStop;
use crate::ir::bounds::bounds;
use crate::ir::time_grid::{Rounding, Series};
use crate::ir::{Plan, RunEnd, RunError, RunResult};
use crate::rng::Stream;

/// Counts stay exact as floats up to 2^53; a run that goes past it is stopped with an error.
const MAX_COUNT: i64 = 1 << 53;
/// Recompute the running total from scratch this often, so rounding cannot accumulate.
const RESUM_EVERY: u64 = 512;
/// A running total that falls below this share of its last value is summed afresh
/// (see `Engine::add_to_total`).
const CANCELLATION: f64 = 1.0 / 1024.0;
/// Target number of bounding events per thinning window: longer windows bound less often,
/// shorter ones reject fewer candidates.
const EVENTS_PER_WINDOW: f64 = 256.0;

pub struct Engine<'a> {
    plan: &'a Plan,
    net: &'a Network,
    x: Vec<i64>,
    t: f64,
    /// Bound of each propensity over the current window, then a NaN sentinel that stops
    /// the selection scan (see [`Engine::select`]); only `a[..n]` are propensities.
    a: Vec<f64>,
    coef_exact: Vec<bool>,
    /// `[1.0, window bound of each distinct time-varying rate constant...]`: the
    /// rate-constant slots of the network's hot entries.
    slots: Vec<f64>,
    /// The counts as floats, plus a trailing 1.0 (see the network's hot entries).
    xf: Vec<f64>,
    /// Whether reaction j's bound equals its propensity throughout the window.
    exact: Vec<bool>,
    total: f64,
    window_end: f64,
    events: u64,
    /// The observables on the sampling grid; its points are window boundaries.
    samples: Series<Vec<f64>>,
}

/// Which of the members `members[start..end]` of a channel fires, given `u` uniform in
/// [0, 1) (computed only when there is more than one): members split the channel in
/// proportion to their scales, `cumulative` giving a member's cumulative share. The
/// scalar loop and the lane loop each call it over their own member table.
///
/// Safety: `start < end <= members.len()`.
#[inline(always)]
pub(super) unsafe fn pick_member<M>(
    members: &[M],
    (start, end): (usize, usize),
    cumulative: impl Fn(&M) -> f64,
    u: impl FnOnce() -> f64,
) -> usize {
    if end - start == 1 {
        return start;
    }
    let members = unsafe { members.get_unchecked(start..end) };
    let u = u();
    start
        + members
            .iter()
            .position(|m| u < cumulative(m))
            .unwrap_or(end - start - 1)
}

/// `0 < v < infinity` (false for NaN), in one subtraction and one compare: the positive
/// finite floats are exactly the bit patterns 1 ..= the largest finite float's. Written
/// out because the compiler turned `v > 0.0 && v < f64::INFINITY` into a 19-instruction
/// classification of the bits in the event loop.
#[inline(always)]
fn positive_and_finite(v: f64) -> bool {
    v.to_bits().wrapping_sub(1) < f64::MAX.to_bits()
}

impl<'a> Engine<'a> {
    /// An engine for `plan` on the network compiled from it. Panics if the network was
    /// compiled for a plan with another species count: the hot loop's unchecked reads
    /// rest on the two agreeing.
    pub fn new(plan: &'a Plan, net: &'a Network) -> Self {
        assert_eq!(
            plan.net.initial.len(),
            net.species,
            "the network was compiled for a plan with another number of species"
        );
        let n = net.reactions.len();
        Engine {
            plan,
            net,
            x: plan.net.initial.clone(),
            t: 0.0,
            a: (0..n).map(|_| 0.0).chain([f64::NAN]).collect(),
            coef_exact: vec![true; net.coefficients.len()],
            slots: vec![1.0; net.coefficients.len() + 1],
            xf: plan
                .net
                .initial
                .iter()
                .map(|v| *v as f64)
                .chain([1.0])
                .collect(),
            exact: vec![true; n],
            total: 0.0,
            window_end: 0.0,
            events: 0,
            samples: Series::new(plan.sample_every, plan.horizon, Rounding::Exact),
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
        // A local copy of the generator's state stays in registers through the event loop
        // instead of being stored back after every draw; the draws are the same.
        let mut local = rng.clone();
        let net = self.net;
        let out = if let Some(tables) = &net.lanes {
            self.window_lanes(tables, &mut local)
        } else if net.all_constant_packed {
            self.window_events::<true>(&mut local)
        } else {
            self.window_events::<false>(&mut local)
        };
        *rng = local;
        out
    }

    /// The event loop. `CONSTANT` is the network's `all_constant_packed`: then every
    /// channel is exact (no thinning) and every refresh a constant packed entry, so the
    /// loop compiles without those branches; the draws and values are the same either way.
    #[inline(always)]
    fn window_events<const CONSTANT: bool>(&mut self, rng: &mut Stream) -> Result<bool, RunError> {
        let checks_stop = !matches!(self.net.stop, EventStop::Never);
        loop {
            // Not positive and finite: nothing can fire, or an overflow, or NaN (which a
            // finite sum of checked propensities cannot be; refused rather than drawn from).
            if !positive_and_finite(self.total) {
                if self.total.is_nan() || self.total == f64::INFINITY {
                    return Err(self.overflowed());
                }
                return Ok(false);
            }
            let t_next = self.t + rng.exponential() / self.total;
            if t_next >= self.window_end {
                return Ok(false);
            }
            self.t = t_next;
            let (j, rest) = self.select(rng.uniform() * self.total);
            // `rest / a[j]` is uniform in [0, 1) given j. It decides acceptance (thinning)
            // and, rescaled, which member fires: given acceptance, u / p is again uniform.
            // SAFETY: `select` returns a channel index, below `a.len() - 1 == exact.len()`.
            let (a_j, exact) = unsafe { (*self.a.get_unchecked(j), *self.exact.get_unchecked(j)) };
            let m = if CONSTANT || exact {
                // Most channels have one member, and then u is not needed: no division.
                self.member(j, || rest / a_j)
            } else {
                let u = rest / a_j;
                let p = self.acceptance(j)?;
                if u >= p {
                    continue;
                }
                self.member(j, || u / p)
            };
            self.fire::<CONSTANT>(m)?;
            if checks_stop && self.net.stop.holds(&self.x, self.t) {
                return Ok(true);
            }
        }
    }

    /// The channel whose cumulative bound first exceeds `target` (in [0, total)), and what
    /// is left of `target` within it. Rounding can leave `target` just past the end; the
    /// last channel with a positive bound is then chosen.
    ///
    /// The scan adds up the bounds and compares the running sum with `target`, rather than
    /// subtracting each bound from `target`: the sums do not depend on `target`, so the
    /// processor computes them while the running total (and with it `target`) is still
    /// being refreshed, and only the compares wait for it. Subtracting put the whole scan
    /// after the refresh on the event's critical path.
    ///
    /// The scan has no index check: `a` ends in a NaN, and `!(target >= sum + NaN)` holds
    /// for every `target` (NaN and infinities included), so it stops there at the latest.
    /// For the propensities, which are never NaN, `!(target >= next)` is `target < next`.
    #[inline]
    #[expect(
        clippy::neg_cmp_op_on_partial_ord,
        reason = "the scan stops on NaN, which `!(target >= next)` says and `target < next` does not"
    )]
    fn select(&self, target: f64) -> (usize, f64) {
        let mut j = 0;
        let mut below = 0.0;
        loop {
            // SAFETY: j only grows past an entry that is not the sentinel, so j <= n.
            let next = below + unsafe { *self.a.get_unchecked(j) };
            if !(target >= next) {
                break;
            }
            below = next;
            j += 1;
        }
        let n = self.a.len() - 1;
        if j < n {
            return (j, target - below);
        }
        let j = self.a[..n].iter().rposition(|a| *a > 0.0).unwrap_or(0);
        (j, 0.0)
    }

    /// Which member of channel j fires, given `u` uniform in [0, 1) (computed only when
    /// the channel has more than one): members split the channel in proportion to their
    /// scales.
    #[inline]
    fn member(&self, j: usize, u: impl FnOnce() -> f64) -> usize {
        // SAFETY: j < n (from `select`), and `Network::new` checked there is one member
        // range per channel, each non-empty and within `members`.
        unsafe {
            let range = *self.net.member_range.get_unchecked(j);
            pick_member(&self.net.members, range, |m| m.cumulative, u)
        }
    }

    fn resum(&mut self) {
        let n = self.a.len() - 1;
        self.total = self.a[..n].iter().sum();
    }

    #[inline]
    fn set_bound(&mut self, k: usize, new: f64) {
        let change = new - self.a[k];
        self.a[k] = new;
        self.add_to_total(change);
    }

    /// Update the running total by `change`. A running sum cancels when a large propensity
    /// leaves it (1e16 + 1 - 1e16 is 0 in floats, and the run would stop firing): when
    /// the total falls below 1/1024 of what it was, more than 10 bits may be lost, so it is
    /// summed afresh. This is rare (a propensity dominating the sum drops), and a
    /// compare per update elsewhere.
    #[inline]
    fn add_to_total(&mut self, change: f64) {
        let before = self.total;
        self.total += change;
        // Written so that NaN (every comparison false) and infinity resum too.
        if !(self.total >= before * CANCELLATION && self.total < f64::INFINITY) {
            self.resum();
        }
    }

    /// Thinning: the ratio of channel j's propensity now to its window bound. For a
    /// time-varying rate constant the state factor cancels, leaving the constant's ratio.
    fn acceptance(&self, j: usize) -> Result<f64, RunError> {
        let r = &self.net.reactions[j];
        match &r.rate {
            Rate::Constant => Ok(1.0),
            Rate::TimeCoefficient(c) => {
                let now =
                    self.check_value(j, self.net.coefficient_code[*c].eval(&self.x, self.t))?;
                Ok(now / self.slots[*c + 1])
            }
            Rate::Propensity { expr, .. } => {
                Ok(self.check_value(j, expr.eval(&self.x, self.t))? / self.a[j])
            }
        }
    }

    #[inline]
    fn check_value(&self, j: usize, v: f64) -> Result<f64, RunError> {
        if v >= 0.0 && v.is_finite() {
            return Ok(v);
        }
        Err(self.bad_value(j, v))
    }

    #[cold]
    #[inline(never)]
    fn overflowed(&self) -> RunError {
        let message = format!(
            "the propensities sum past the largest number a float holds (about 1.8e308) at t = {}; a rate constant or count is too large to simulate",
            self.t
        );
        RunError::new(message)
    }

    #[cold]
    #[inline(never)]
    fn bad_count(&self, m: usize, s: u32) -> RunError {
        let source = self.net.members[m].source;
        let name = &self.plan.net.reactions[source].name;
        let species = &self.plan.net.species[s as usize];
        let message = if self.x[s as usize] < 0 {
            format!(
                "reaction `{name}` fired with too few {species} and made its count negative at t = {}; its propensity must be 0 when a reactant is missing",
                self.t
            )
        } else {
            format!(
                "the count of {species} passed {MAX_COUNT} at t = {} (reaction `{name}`); is it growing without bound?",
                self.t
            )
        };
        RunError::new(message)
    }

    #[cold]
    #[inline(never)]
    fn bad_value(&self, j: usize, v: f64) -> RunError {
        let name = &self.plan.net.reactions[self.net.channel_source(j)].name;
        let what = if v.is_nan() {
            "not a number".to_string()
        } else {
            format!("{v}")
        };
        RunError::new(format!(
            "the propensity of reaction `{name}` is {what} at t = {}",
            self.t
        ))
    }

    /// Apply member m's change of state and refresh the channels that read it. `CONSTANT`:
    /// see [`Engine::window_events`].
    #[inline(always)]
    fn fire<const CONSTANT: bool>(&mut self, m: usize) -> Result<(), RunError> {
        let net = self.net;
        let step = self.change_counts::<true>(m)?;
        // SAFETY (the reads below): see `change_counts`.
        let hot = unsafe {
            net.hot
                .get_unchecked(step.hot.0 as usize..step.hot.1 as usize)
        };
        let change = if CONSTANT || step.constant {
            self.refresh_constant(hot)
        } else {
            self.refresh_hot(hot)
        };
        if !CONSTANT {
            let general = unsafe {
                net.general
                    .get_unchecked(step.general.0 as usize..step.general.1 as usize)
            };
            for &k in general {
                self.refresh(k as usize)?;
            }
        }
        self.add_to_total(change);
        if self.events.is_multiple_of(RESUM_EVERY) {
            self.resum();
        }
        Ok(())
    }

    /// Apply member m's change to the counts (and, if `FLOATS`, to their float copies),
    /// count the event and return the member's step. Errors if a count leaves
    /// `0..=MAX_COUNT` or the run reaches its event cap.
    #[inline(always)]
    fn change_counts<const FLOATS: bool>(&mut self, m: usize) -> Result<Step, RunError> {
        let net = self.net;
        // SAFETY: m is a member index (from `member`), and `Network::new` made one step
        // per member.
        let step = unsafe { *net.steps.get_unchecked(m) };
        // SAFETY (this and the reads below): `Network::new` checked every step range
        // against its table and every index in the tables against the network's sizes
        // (species < species count, k < reactions, a and b <= species, coef <=
        // coefficients); `Engine::new` checked the plan has that many species and sized
        // `x` (species), `a` (reactions + 1), `xf` (species + 1) and `slots`
        // (coefficients + 1) from them; nothing resizes them. The refresh loop runs ~13
        // times per event and bounds checks were a fifth of the kernel's instructions.
        let deltas = unsafe {
            net.deltas
                .get_unchecked(step.delta.0 as usize..step.delta.1 as usize)
        };
        unsafe { self.apply_counts::<FLOATS>(m, deltas.iter().copied())? };
        Ok(step)
    }

    /// Add member m's `changes` (species, change) to the counts (and, if `FLOATS`, to
    /// their float copies) and count the event. Errors if a count leaves `0..=MAX_COUNT`
    /// (naming the member and the species) or the run reaches its event cap (checked
    /// before the event counts). The scalar and the lane loop each call it with the
    /// changes from their own tables.
    ///
    /// Safety: every species in `changes` is below the network's species count.
    #[inline(always)]
    pub(super) unsafe fn apply_counts<const FLOATS: bool>(
        &mut self,
        m: usize,
        changes: impl IntoIterator<Item = (u32, i64)>,
    ) -> Result<(), RunError> {
        for (s, d) in changes {
            let v = unsafe { self.x.get_unchecked_mut(s as usize) };
            *v += d;
            let v = *v;
            if FLOATS {
                unsafe { *self.xf.get_unchecked_mut(s as usize) = v as f64 };
            }
            // One unsigned compare for both ends: a negative count is a huge u64.
            if v as u64 > MAX_COUNT as u64 {
                return Err(self.bad_count(m, s));
            }
        }
        if self.events >= self.net.max_events {
            return Err(self.event_cap());
        }
        self.events += 1;
        Ok(())
    }

    /// Refresh packed entries; returns the sum of their changes, added in entry order.
    #[inline(always)]
    fn refresh_hot(&mut self, hot: &[Hot]) -> f64 {
        let mut change = 0.0;
        for h in hot {
            // SAFETY: see `fire`.
            let new = unsafe {
                h.scale
                    * *self.slots.get_unchecked(h.coef as usize)
                    * (*self.xf.get_unchecked(h.a as usize) * *self.xf.get_unchecked(h.b as usize))
            };
            change += self.replace(h.k, new);
        }
        change
    }

    /// Store channel k's new bound; returns new - old.
    #[inline(always)]
    fn replace(&mut self, k: u32, new: f64) -> f64 {
        // SAFETY: see `fire`.
        let slot = unsafe { self.a.get_unchecked_mut(k as usize) };
        let change = new - *slot;
        *slot = new;
        change
    }

    /// [`Engine::refresh_hot`] for entries whose rate-constant slot is 1.0: the same
    /// values bit for bit (`scale * 1.0 == scale`), without loading the slot.
    #[inline(always)]
    fn refresh_constant(&mut self, hot: &[Hot]) -> f64 {
        // SAFETY: see `fire`.
        let value = |xf: &[f64], h: &Hot| unsafe {
            h.scale * (*xf.get_unchecked(h.a as usize) * *xf.get_unchecked(h.b as usize))
        };
        let mut change = 0.0;
        // Two entries per turn (less loop overhead); the changes are still added one by
        // one in entry order, so the sum is the same bits.
        let mut pairs = hot.chunks_exact(2);
        for pair in &mut pairs {
            let (h0, h1) = (&pair[0], &pair[1]);
            let (v0, v1) = (value(&self.xf, h0), value(&self.xf, h1));
            change += self.replace(h0.k, v0);
            change += self.replace(h1.k, v1);
        }
        if let [h] = pairs.remainder() {
            change += self.replace(h.k, value(&self.xf, h));
        }
        change
    }

    #[cold]
    #[inline(never)]
    fn event_cap(&self) -> RunError {
        let cap = self.net.max_events;
        let message = format!(
            "the run reached {cap} events at t = {} s, the cap set by the ssa setting `max_events`; if it is meant to take that many (a long run near a steady state), raise it (`ssa {{ max_events = 1e10 }}` in the experiment, or `--max-events 1e10` on the command line); if a species grows without bound, the run would never end",
            self.t
        );
        RunError::event_cap(message, cap)
    }

    /// Recompute reaction k's bound after a state change, within the current window.
    #[inline]
    fn refresh(&mut self, k: usize) -> Result<(), RunError> {
        let r = &self.net.reactions[k];
        let new = match &r.rate {
            // scale >= 0 was checked when lowering and counts are never negative, so a
            // constant mass-action propensity needs no check here.
            Rate::Constant => r.scale * r.kernel.combinations(&self.x),
            Rate::TimeCoefficient(c) => {
                self.slots[*c + 1] * r.scale * r.kernel.combinations(&self.x)
            }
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
                if b.is_point() {
                    self.check_value(k, b.hi)?
                } else {
                    self.bound_value(Some(k), b.hi)?
                }
            }
        };
        self.set_bound(k, new);
        Ok(())
    }

    /// A thinning bound from an interval's upper end. `k` names the reaction for errors
    /// (None for a shared rate constant, checked later per reaction).
    fn bound_value(&self, k: Option<usize>, hi: f64) -> Result<f64, RunError> {
        if hi.is_nan() || hi == f64::INFINITY {
            let name = k
                .map(|k| {
                    format!(
                        "reaction `{}`",
                        self.plan.net.reactions[self.net.channel_source(k)].name
                    )
                })
                .unwrap_or_else(|| "a time-varying rate".into());
            let message = format!("cannot bound the propensity of {name} near t = {}", self.t);
            return Err(RunError::new(message));
        }
        if hi < 0.0 {
            // Negative over the whole window: reported when the reaction is checked.
            return Ok(hi);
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
        match self.samples.next_time() {
            Some(sample) => bp.min(sample),
            None => bp,
        }
    }

    /// Open the window that starts now. If every time-varying rate is constant up to the
    /// next boundary, the window reaches it; otherwise its length aims at
    /// [`EVENTS_PER_WINDOW`] events at the current rates, so the bounds stay tight.
    fn open_window(&mut self) -> Result<(), RunError> {
        let boundary = self.next_boundary();
        self.window_end = boundary;
        if !self.bound_time_varying(boundary)? {
            self.bound_time_varying(self.t)?;
            self.resum();
            let len = EVENTS_PER_WINDOW / self.total.max(f64::MIN_POSITIVE);
            self.window_end = boundary.min(self.t + len.max(self.plan.horizon * 1e-9));
            self.bound_time_varying(self.window_end)?;
        }
        self.resum();
        Ok(())
    }

    /// Bound every time-varying reaction over [t, end); true when all bounds are exact.
    /// The window is half-open: the value at `end` itself belongs to the next window, which
    /// keeps a step that jumps exactly at a breakpoint exact on both sides.
    fn bound_time_varying(&mut self, end: f64) -> Result<bool, RunError> {
        let net = self.net;
        let end = end.next_down().max(self.t);
        let mut all_exact = true;
        for (c, e) in net.coefficients.iter().enumerate() {
            let b = net.coefficient_code[c]
                .bounds(self.t, end)
                .unwrap_or_else(|| bounds(e, &self.x, self.t, end));
            self.coef_exact[c] = b.is_point();
            all_exact &= b.is_point();
            // A rate constant negative throughout the window is an error whatever the
            // counts are (a zero count would otherwise hide it).
            if b.hi < 0.0 || (b.is_point() && !(b.hi >= 0.0 && b.hi.is_finite())) {
                return Err(self.bad_value(net.coefficient_owner[c], b.hi));
            }
            self.slots[c + 1] = if b.is_point() {
                b.hi
            } else {
                self.bound_value(None, b.hi)?
            };
        }
        for &k in &net.time_varying {
            let k = k as usize;
            let r = &net.reactions[k];
            let (hi, exact) = match &r.rate {
                Rate::TimeCoefficient(c) => (
                    self.slots[*c + 1] * r.scale * r.kernel.combinations(&self.x),
                    self.coef_exact[*c],
                ),
                Rate::Propensity { expr, .. } => {
                    let b = bounds(expr, &self.x, self.t, end);
                    (
                        if b.is_point() {
                            b.hi
                        } else {
                            self.bound_value(Some(k), b.hi)?
                        },
                        b.is_point(),
                    )
                }
                Rate::Constant => continue,
            };
            self.exact[k] = exact;
            all_exact &= exact;
            self.a[k] = self.check_value(k, hi)?;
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
                    return Err(RunError::new(message));
                }
                self.x[*s as usize] = v as i64;
                self.xf[*s as usize] = v;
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
        let (plan, x, t) = (self.plan, &self.x, self.t);
        self.samples.record(t, || observe(plan, x, t));
    }

    fn finish(self) -> RunResult {
        let end = RunEnd {
            time: self.t,
            events: self.events,
            values: observe(self.plan, &self.x, self.t),
            state: self.x,
            averages: &[],
        };
        RunResult::new(self.plan, end, self.samples.into_points(), Vec::new())
    }
}

/// Every observable in state x at time t.
fn observe(plan: &Plan, x: &[i64], t: f64) -> Vec<f64> {
    plan.observables.iter().map(|(_, e)| e.eval(x, t)).collect()
}

#[cfg(test)]
mod tests {
    use super::Engine;
    use crate::backend::ssa::Network;
    use crate::backend::ssa::network::tests::plan_of;
    use crate::rng::Stream;

    /// Three species and constant mass-action reactions of orders 0-2 (no 2A): every
    /// refresh is a constant packed entry.
    const CONSTANT_REACTIONS: &str = "species X = 60\nspecies Y = 4\nspecies Z = 0\n\
        reaction a: X + Y -> 2 Y rate 1\nreaction b: Y + X -> Y + Z rate 0.5\n\
        reaction c: Y -> Z rate 0.5\nreaction d: Z -> X rate 0.2\n\
        reaction g: 0 -> X rate 0.7\n";
    const STOP_AT_20: &str = "experiment {\n stop when t >= 20 s\n}\n";

    /// The event loop's bit test says what `0 < v < infinity` says, for the edge values and
    /// for random bit patterns (every sign, exponent and NaN payload).
    #[test]
    fn the_bit_test_is_positive_and_finite() {
        let edges = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 4.0,
            f64::from_bits(1),
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            -1.0,
            1.0,
            -f64::from_bits(1),
        ];
        use rand::Rng;
        let mut rng = Stream::new(3, 0, 0);
        let random = (0..100_000).map(|_| f64::from_bits(rng.next_u64()));
        for v in edges.into_iter().chain(random) {
            assert_eq!(
                super::positive_and_finite(v),
                v > 0.0 && v < f64::INFINITY,
                "{v:e} ({:#x})",
                v.to_bits()
            );
        }
    }

    /// The event loop compiled for constant networks and the general one give the same
    /// run, event for event: the constant one only leaves out branches it cannot take.
    #[test]
    fn the_constant_network_loop_runs_as_the_general_one() {
        let plan = plan_of(&format!("{CONSTANT_REACTIONS}{STOP_AT_20}"));
        let mut net = Network::new(&plan);
        assert!(
            net.all_constant_packed,
            "a constant network of packed entries"
        );
        // The scalar loops (the lane loop is compared with them in distribution below).
        net.lanes = None;
        let mut general = net.clone();
        general.all_constant_packed = false;
        for seed in 0..5 {
            let lean = Engine::new(&plan, &net).run(&mut Stream::new(seed, 0, 0));
            let full = Engine::new(&plan, &general).run(&mut Stream::new(seed, 0, 0));
            let (lean, full) = (lean.unwrap(), full.unwrap());
            assert!(lean.events > 100, "only {} events", lean.events);
            assert_eq!(lean.events, full.events, "seed {seed}");
            assert_eq!(lean.final_state, full.final_state, "seed {seed}");
            assert_eq!(
                lean.stop_time.to_bits(),
                full.stop_time.to_bits(),
                "seed {seed}"
            );
        }
        // A network with a general refresh (2A) takes the general loop.
        let squared = plan_of(
            "species X = 10\nreaction a: 2 X -> X rate 1\nexperiment {\n stop when t >= 1 s\n}\n",
        );
        assert!(!Network::new(&squared).all_constant_packed);
        assert!(Network::new(&squared).lanes.is_none());
    }

    /// The lane loop runs the same model as the scalar one: over 4,000 replicates each, the
    /// mean event count and the mean final count of every species agree within 4.5
    /// standard errors of their difference (a false alarm about once in 150,000 per
    /// quantity). The draws differ (another summation order), so the runs do not.
    #[test]
    fn the_lane_loop_runs_the_scalar_loops_model() {
        let plan = plan_of(&format!("{CONSTANT_REACTIONS}{STOP_AT_20}"));
        let (lanes, scalar) = lane_and_scalar(&plan);
        let n = 4000;
        let sample = |net: &Network, stream: u64| -> Vec<Vec<f64>> {
            (0..n)
                .map(|k| {
                    let r = Engine::new(&plan, net)
                        .run(&mut Stream::new(7, stream, k))
                        .unwrap();
                    let mut v: Vec<f64> = r.final_state.iter().map(|x| *x as f64).collect();
                    v.push(r.events as f64);
                    v
                })
                .collect()
        };
        let (a, b) = (sample(&lanes, 1), sample(&scalar, 2));
        let moments = |s: &[Vec<f64>], q: usize| {
            let mean = s.iter().map(|v| v[q]).sum::<f64>() / n as f64;
            let var = s.iter().map(|v| (v[q] - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            (mean, var)
        };
        for q in 0..a[0].len() {
            let ((ma, va), (mb, vb)) = (moments(&a, q), moments(&b, q));
            let z = (ma - mb) / ((va + vb) / n as f64).sqrt();
            assert!(
                z.abs() < 4.5,
                "quantity {q}: {ma} against {mb} (z = {z:.2})"
            );
        }
    }

    /// The plan's network as compiled (which must take the lane loop) and the same network
    /// made to run the scalar loop.
    fn lane_and_scalar(plan: &crate::ir::Plan) -> (Network, Network) {
        let lanes = Network::new(plan);
        assert!(
            lanes.lanes.is_some(),
            "a small constant network takes the lane loop"
        );
        let mut scalar = lanes.clone();
        scalar.lanes = None;
        (lanes, scalar)
    }

    /// A count past `MAX_COUNT` stops the run with the error that names the species and
    /// the reaction, in the lane loop as in the scalar loop, at the same event. (Initial
    /// counts and coefficients are bounded far below it, so the count is set in the
    /// engine.)
    #[test]
    fn both_loops_stop_a_count_past_the_largest_exact_count_naming_it() {
        let plan = plan_of(&format!(
            "species X = 0\nspecies Y = 1\nreaction birth: Y -> Y + X rate 1\n{STOP_AT_20}"
        ));
        let (lanes, scalar) = lane_and_scalar(&plan);
        for net in [&lanes, &scalar] {
            let mut engine = Engine::new(&plan, net);
            engine.at_boundary().unwrap();
            engine.x[0] = super::MAX_COUNT - 2;
            engine.xf[0] = engine.x[0] as f64;
            engine.open_window().unwrap();
            let message = engine
                .window(&mut Stream::new(1, 0, 0))
                .unwrap_err()
                .message;
            assert!(
                message.contains("the count of X passed") && message.contains("`birth`"),
                "{message}"
            );
            assert_eq!(
                engine.x[0],
                super::MAX_COUNT + 1,
                "stopped at the event past it"
            );
            assert_eq!(engine.events, 2, "the two events before it counted");
        }
    }

    /// The lane loop gives the same run, bit for bit, with its AVX2 vectors and with its
    /// portable ones; and after a window its propensities are a fresh evaluation's.
    #[test]
    fn the_lane_loop_is_the_same_on_every_processor_and_hands_back_fresh_propensities() {
        let plan = plan_of(&format!("{CONSTANT_REACTIONS}{STOP_AT_20}"));
        let net = Network::new(&plan);
        let mut portable = net.clone();
        portable.lanes.as_mut().unwrap().avx2 = false;
        for seed in 0..5 {
            let a = Engine::new(&plan, &net)
                .run(&mut Stream::new(seed, 0, 0))
                .unwrap();
            let b = Engine::new(&plan, &portable)
                .run(&mut Stream::new(seed, 0, 0))
                .unwrap();
            assert!(a.events > 100, "only {} events", a.events);
            assert_eq!(a.events, b.events, "seed {seed}");
            assert_eq!(a.final_state, b.final_state, "seed {seed}");
            assert_eq!(a.stop_time.to_bits(), b.stop_time.to_bits(), "seed {seed}");

            let mut engine = Engine::new(&plan, &net);
            let mut rng = Stream::new(seed, 0, 0);
            engine.at_boundary().unwrap();
            engine.open_window().unwrap();
            engine.window(&mut rng).unwrap();
            assert!(engine.events > 100, "only {} events", engine.events);
            let kept: Vec<u64> = engine.a.iter().map(|a| a.to_bits()).collect();
            let floats: Vec<f64> = engine.x.iter().map(|x| *x as f64).chain([1.0]).collect();
            assert_eq!(engine.xf, floats, "seed {seed}");
            for k in 0..net.reactions.len() {
                engine.refresh(k).unwrap();
            }
            let fresh: Vec<u64> = engine.a.iter().map(|a| a.to_bits()).collect();
            assert_eq!(kept, fresh, "seed {seed}");
        }
    }

    /// After many events, the propensities kept up to date by the packed refresh loops
    /// (constant-rate and general, one and two entries per turn) equal a fresh evaluation
    /// of every channel, bit for bit: no dependency is missed and the packed forms round
    /// as the general one does.
    #[test]
    fn refreshed_propensities_equal_fresh_ones_bit_for_bit() {
        // The constant reactions plus a time-free 2A, an explicit propensity and another
        // first-order one: packed entries of both kinds and general refreshes.
        let plan = plan_of(&format!(
            "{CONSTANT_REACTIONS}reaction e: X -> Z rate 0.1\nreaction f: 2 Z -> X rate 0.3\n\
             reaction h: Z -> 0 propensity 0.05 * Z\n{STOP_AT_20}"
        ));
        let net = Network::new(&plan);
        for seed in 0..5 {
            let mut engine = Engine::new(&plan, &net);
            let mut rng = Stream::new(seed, 0, 0);
            engine.at_boundary().unwrap();
            engine.open_window().unwrap();
            engine.window(&mut rng).unwrap();
            assert!(engine.events > 200, "only {} events", engine.events);
            let kept: Vec<u64> = engine.a.iter().map(|a| a.to_bits()).collect();
            for k in 0..net.reactions.len() {
                engine.refresh(k).unwrap();
            }
            let fresh: Vec<u64> = engine.a.iter().map(|a| a.to_bits()).collect();
            assert_eq!(kept, fresh, "seed {seed}");
        }
    }
}
