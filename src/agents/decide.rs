//! The decision update of a compiled behaviour, shared by every agent back-end: given what
//! an agent found and heard since its last update, which rule (if any) it takes.
//!
//! Rules of the agent's state are grouped by trigger: *individual* (on discovery of the
//! site found), *social* (on a message from the state of the message heard) and
//! *spontaneous* (with the `on arrival` rules, enabled only at the first update after the
//! agent reached its navigation goal). Each group draws once (not at all when none of its
//! rules can fire): rule k of the group fires when the uniform draw falls in its slice of
//! the cumulative probabilities min(1, scale * rate).
//!
//! - Default order (the thesis's CDCI code): the spontaneous and individual rules share
//!   the first draw; if none fires, the social rules draw.
//! - `combine by coin` (the weighted voter model, thesis ch. 5): the individual
//!   rules draw; a message heard is a social candidate; when there are both, a fair coin
//!   picks which one the agent considers (the social one may leave it unchanged, when the
//!   sender shares its opinion). Only if nothing changed do the spontaneous rules draw
//!   (Forget applies to an agent that did not just change its mind).

use crate::ir::Ex;
use crate::ir::program::{CONTEXT, INPUT_SLOTS_FROM, MAX_MEMORY, Program, Rule, RuleTrigger};
use crate::rng::Stream;

/// A message between agents: the sender's state and its quality estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Message {
    pub sender_state: u32,
    pub estimate: f64,
}

/// A site an agent found: which, and its (noisy) quality estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Found {
    pub site: usize,
    pub estimate: f64,
}

/// What an agent knows at an update.
#[derive(Clone, Copy, Debug)]
pub struct View<'a> {
    pub state: u32,
    pub estimate: f64,
    /// Its memory (`memory x = ...`), in the program's order.
    pub memory: &'a [f64],
    /// Its inputs (`Program::inputs`), as the back-end wrote them.
    pub inputs: &'a [f64],
    pub found: Option<Found>,
    pub heard: Option<Message>,
    /// The agent has reached its navigation goal since its last update.
    pub arrived: bool,
    pub t: f64,
    /// Probability grid of the thesis's C code (0 = exact); see [`probability`].
    pub quantum: f64,
}

impl View<'_> {
    /// A rule's chance at this consideration: `probability p` clipped to [0, 1], or
    /// min(1, scale r) for a rate; then on the behaviour's grid (`quantise percent`) or
    /// the back-end's (`probability_quantum`).
    fn chance(&self, p: &Program, r: &Rule, value: f64) -> f64 {
        let scale = if r.probability { 1.0 } else { p.scale };
        if p.percent {
            percent(probability(scale, value, 0.0))
        } else {
            probability(scale, value, self.quantum)
        }
    }
}

/// The rule an agent takes and the estimate it takes with it (of the site found, or the
/// sender's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Choice {
    pub rule: usize,
    pub estimate: f64,
    /// The estimates the rule's rate read (context slots 0 and 1); its memory changes
    /// read them too.
    pub estimates: [f64; 2],
}

pub fn decide(p: &Program, v: &View, rng: &mut Stream) -> Option<Choice> {
    if p.combine_by_coin {
        decide_by_coin(p, v, rng)
    } else {
        decide_in_order(p, v, rng)
    }
}

/// An agent on its way to resample (`listen while resampling`) considers only the message
/// it heard: message rules, one draw.
pub fn decide_social(p: &Program, v: &View, rng: &mut Stream) -> Option<Choice> {
    v.heard?;
    social(p, v, rng)
}

/// The message rules' draw.
fn social(p: &Program, v: &View, rng: &mut Stream) -> Option<Choice> {
    let rules = &p.by_trigger[v.state as usize].message;
    draw(p, v, rng, rules, |t| matches!(t, RuleTrigger::Message(_)))
}

fn decide_in_order(p: &Program, v: &View, rng: &mut Stream) -> Option<Choice> {
    let first = draw(p, v, rng, &p.rules_from[v.state as usize], |t| {
        matches!(t, RuleTrigger::Spontaneous | RuleTrigger::Arrival)
            || matches!((t, v.found), (RuleTrigger::Discovery(s), Some(f)) if s == f.site)
    });
    first.or_else(|| {
        v.heard?;
        social(p, v, rng)
    })
}

fn decide_by_coin(p: &Program, v: &View, rng: &mut Stream) -> Option<Choice> {
    let rules = &p.by_trigger[v.state as usize];
    let individual = match v.found {
        Some(f) => draw(p, v, rng, &rules.discovery, |t| {
            t == RuleTrigger::Discovery(f.site)
        }),
        None => None,
    };
    let consider_social = match (individual, v.heard) {
        (_, None) => false,
        (None, Some(_)) => true,
        (Some(_), Some(_)) => rng.uniform() >= 0.5,
    };
    let changed = if consider_social {
        social(p, v, rng)
    } else {
        individual
    };
    changed.or_else(|| {
        draw(p, v, rng, &rules.spontaneous, |t| {
            matches!(t, RuleTrigger::Spontaneous | RuleTrigger::Arrival)
        })
    })
}

/// The first rule of the agent's state accepted by `select` whose cumulative probability
/// passes a uniform draw. A message rule must match the sender's state. When no rule of
/// the state that `select` takes can fire ([`applies`]), nothing is drawn. `rules`: the
/// state's rules (`Program::rules_from`) or a part of them in the same order that holds
/// every rule `select` takes (a group of `Program::by_trigger`), which draws the same.
fn draw(
    p: &Program,
    v: &View,
    rng: &mut Stream,
    rules: &[u32],
    select: impl Fn(RuleTrigger) -> bool,
) -> Option<Choice> {
    let candidate = |&k: &u32| {
        let t = p.rules[k as usize].trigger;
        select(t) && applies(t, v)
    };
    if !rules.iter().any(candidate) {
        return None;
    }
    draw_at(p, v, rng.uniform(), rules, select)
}

/// Can a rule with this trigger fire at this update at all?
fn applies(t: RuleTrigger, v: &View) -> bool {
    match t {
        RuleTrigger::Spontaneous => true,
        RuleTrigger::Arrival => v.arrived,
        RuleTrigger::Discovery(s) => v.found.is_some_and(|f| f.site == s),
        RuleTrigger::Message(s) => v.heard.is_some_and(|m| m.sender_state == s),
        // Considered at control steps ([`decide_step`]), never at updates.
        RuleTrigger::Step | RuleTrigger::Ark => false,
    }
}

/// The rule a robot takes at a control step from its `when` rules (and, when an ARK
/// message arrived, its `on ark message` rules): those of its state whose condition holds
/// share one draw, in rule order; no draw when none can fire or the first is certain.
pub fn decide_step(p: &Program, v: &View, ark: bool, rng: &mut Stream) -> Option<Choice> {
    let mut context = [0.0; CONTEXT];
    let len = fill(&mut context, v.memory, v.inputs);
    context[0] = v.estimate;
    let (context, estimates) = (&context[..len], [v.estimate, 0.0]);
    let mut candidates = p.rules_from[v.state as usize].iter().filter_map(|&k| {
        let r = &p.rules[k as usize];
        let considered = r.trigger == RuleTrigger::Step || (ark && r.trigger == RuleTrigger::Ark);
        // An `on ark message` rule without a message is not considered: its condition is
        // not evaluated (conditions draw nothing, so this only saves the work).
        let holds = considered
            && r.condition
                .as_ref()
                .is_none_or(|c| c.eval_f(context, v.t) != 0.0);
        let chance = holds.then(|| v.chance(p, r, r.rate.eval_f(context, v.t)));
        chance.filter(|c| *c > 0.0).map(|c| (k as usize, c))
    });
    let choice = |rule| Choice {
        rule,
        estimate: v.estimate,
        estimates,
    };
    let (first, c0) = candidates.next()?;
    if c0 >= 1.0 {
        return Some(choice(first));
    }
    let u = rng.uniform();
    let mut cumulative = c0;
    if u < cumulative {
        return Some(choice(first));
    }
    for (k, c) in candidates {
        cumulative += c;
        if u < cumulative {
            return Some(choice(k));
        }
    }
    None
}

/// [`draw`] with the uniform draw `u`.
fn draw_at(
    p: &Program,
    v: &View,
    u: f64,
    rules: &[u32],
    select: impl Fn(RuleTrigger) -> bool,
) -> Option<Choice> {
    let mut cumulative = 0.0;
    for &k in rules {
        let (k, r) = (k as usize, &p.rules[k as usize]);
        if !select(r.trigger) {
            continue;
        }
        // The estimates each trigger gives the rate (see `Rule::rate`).
        let (estimates, estimate) = match (r.trigger, v.found, v.heard) {
            (RuleTrigger::Spontaneous, _, _) => ([v.estimate, 0.0], v.estimate),
            // An arrival rule is a spontaneous one enabled by the arrival.
            (RuleTrigger::Arrival, _, _) if v.arrived => ([v.estimate, 0.0], v.estimate),
            (RuleTrigger::Discovery(_), Some(f), _) => ([f.estimate, v.estimate], f.estimate),
            (RuleTrigger::Message(s), _, Some(m)) if s == m.sender_state => {
                ([v.estimate, m.estimate], m.estimate)
            }
            _ => continue,
        };
        let rate = match &r.rate {
            Ex::Const(c) => *c,
            e => rate_in_context(e, v, estimates),
        };
        cumulative += v.chance(p, r, rate);
        if u < cumulative {
            return Some(Choice {
                rule: k,
                estimate,
                estimates,
            });
        }
    }
    None
}

/// A rate that reads the context: evaluated over the estimates, the memory and the
/// inputs. Out of line, so that a draw among constant rates (the usual case) sets up
/// no context.
#[inline(never)]
fn rate_in_context(e: &Ex, v: &View, estimates: [f64; 2]) -> f64 {
    let mut context = [0.0; CONTEXT];
    let len = fill(&mut context, v.memory, v.inputs);
    context[..2].copy_from_slice(&estimates);
    e.eval_f(&context[..len], v.t)
}

/// Copies the memory and the inputs into their context slots; returns the context's
/// length (without inputs, just past the memory, as before inputs existed).
pub fn fill(context: &mut [f64; CONTEXT], memory: &[f64], inputs: &[f64]) -> usize {
    // (Without memory, no call to copy nothing.)
    if !memory.is_empty() {
        context[2..2 + memory.len()].copy_from_slice(memory);
    }
    if inputs.is_empty() {
        return 2 + memory.len();
    }
    let from = INPUT_SLOTS_FROM as usize;
    context[from..from + inputs.len()].copy_from_slice(inputs);
    from + inputs.len()
}

/// Does an agent in `state` send its message at this broadcast? (`share` entries; without
/// them every agent always sends.)
pub fn shares(
    p: &Program,
    state: u32,
    estimate: f64,
    (memory, inputs): (&[f64], &[f64]),
    t: f64,
    rng: &mut Stream,
) -> bool {
    match &p.share[state as usize] {
        None => false,
        Some(Ex::Const(q)) if *q >= 1.0 => true,
        Some(e) => {
            // A constant or the own estimate (`share: C probability v`) without the
            // context: the value the evaluation over it gives.
            let q = match e {
                Ex::Const(q) => *q,
                Ex::Context(0) => estimate,
                e => {
                    let mut context = [0.0; CONTEXT];
                    context[0] = estimate;
                    let len = fill(&mut context, memory, inputs);
                    e.eval_f(&context[..len], t)
                }
            }
            .clamp(0.0, 1.0);
            q >= 1.0 || (q > 0.0 && rng.uniform() < q)
        }
    }
}

/// The memory changes of the rule chosen (`after ... set`): every new value is computed
/// over the rule's context (its estimates, the memory as it was), then all are stored.
pub fn remember(p: &Program, c: &Choice, memory: &mut [f64], inputs: &[f64], t: f64) {
    let sets = &p.rules[c.rule].sets;
    if sets.is_empty() {
        return;
    }
    let mut context = [0.0; CONTEXT];
    context[..2].copy_from_slice(&c.estimates);
    let len = fill(&mut context, memory, inputs);
    let mut new = [0.0; MAX_MEMORY];
    for (slot, (_, value)) in new.iter_mut().zip(sets) {
        *slot = value.eval_f(&context[..len], t);
    }
    for ((m, _), v) in sets.iter().zip(new) {
        memory[*m as usize] = v;
    }
}

/// The estimate an agent holds after taking a rule into `to`: the one it took with it if
/// the state stands for a site, 0 otherwise.
pub fn estimate_after(p: &Program, to: u32, estimate: f64) -> f64 {
    if p.state_site[to as usize].is_some() {
        estimate
    } else {
        0.0
    }
}

/// A noisy estimate of a quality, clipped to the estimate's range and, with a `step`,
/// rounded down to its grid (still within the range; exact without an `estimate` entry).
pub fn sense(p: Option<&Program>, quality: f64, rng: &mut Stream) -> f64 {
    match p.and_then(|p| p.estimate) {
        Some(e) => clip(&e, quality + e.noise * rng.normal()),
        None => quality,
    }
}

/// A raw estimate clipped to the range and rounded down to the step's grid.
fn clip(e: &crate::ir::program::EstimateSpec, v: f64) -> f64 {
    let v = v.clamp(e.low, e.high);
    if e.step > 0.0 {
        // The small tolerance keeps 0.3 / 0.1 = 2.9999... on 0.3.
        ((v / e.step + 1e-9).floor() * e.step).clamp(e.low, e.high)
    } else {
        v
    }
}

/// A rule's per-update probability: scale times its rate, capped at 1. With a quantum q
/// (the thesis's code draws `rand() % 10000 + 1 <= floor(10^4 P) + 1`), a positive P
/// becomes min(1, (floor(P / q) + 1) q), slightly above P.
pub fn probability(scale: f64, rate: f64, quantum: f64) -> f64 {
    let p = (scale * rate).clamp(0.0, 1.0);
    if quantum > 0.0 && p > 0.0 {
        (((p / quantum).floor() + 1.0) * quantum).min(1.0)
    } else {
        p
    }
}

/// The chance the thesis's Kilobot code gives P when it draws `P * 100 > rand() % 100`
/// (`quantise percent`): min(1, ceil(100 P) / 100), so any P > 0 fires at least 1 % of
/// the time.
pub fn percent(p: f64) -> f64 {
    if p > 0.0 {
        ((100.0 * p).ceil() / 100.0).min(1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    /// `P * 100 > U` with U uniform in 0..=99 fires for ceil(100 P) of the 100 values.
    #[test]
    fn percent_quantisation_counts_the_draws_the_thesis_code_accepts() {
        for k in 0..=1000 {
            let p = k as f64 / 1000.0 * 1.2 - 0.1;
            let accepted = (0..100).filter(|&u| p * 100.0 > f64::from(u)).count();
            assert!(
                (super::percent(p) - accepted as f64 / 100.0).abs() < 1e-12,
                "P = {p}"
            );
        }
        assert_eq!(super::percent(3.06e-7), 0.01);
        assert_eq!(super::percent(0.0), 0.0);
    }

    /// `estimate v noise s within 0.1 to 10 step 0.1`: the thesis's (uint8)(10 v), clipped
    /// first (so a negative draw gives the lower bound, not undefined behaviour).
    #[test]
    fn estimates_are_clipped_then_rounded_down_to_the_step() {
        use super::clip;
        let e = crate::ir::program::EstimateSpec {
            noise: 1.0,
            low: 0.1,
            high: 10.0,
            step: 0.1,
        };
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(clip(&e, 9.87), 9.8));
        assert!(close(clip(&e, 0.3), 0.3));
        assert!(close(clip(&e, -2.0), 0.1));
        assert!(close(clip(&e, 12.0), 10.0));
        assert!(close(clip(&e, 0.05), 0.1));
        let exact = crate::ir::program::EstimateSpec { step: 0.0, ..e };
        assert_eq!(clip(&exact, 9.87), 9.87);
    }
    #[test]
    fn quantised_probabilities_follow_the_thesis_code() {
        use super::probability;
        assert_eq!(probability(1.0, 0.5, 0.0), 0.5);
        assert_eq!(probability(1.0, 2.0, 0.0), 1.0);
        assert_eq!(probability(1.0, -1.0, 0.0), 0.0);
        // 9.9e-5 (CDCI abandonment at v = 10) draws as 1e-4; 0 stays 0; 1 stays 1.
        assert!((probability(9.9e-4, 0.1, 1e-4) - 1e-4).abs() < 1e-15);
        assert!((probability(1.0, 0.00995, 1e-4) - 0.01).abs() < 1e-15);
        assert_eq!(probability(1.0, 0.0, 1e-4), 0.0);
        assert_eq!(probability(1.0, 1.0, 1e-4), 1.0);
    }
}
