//! A reaction set compiled for the SSA kernel: mass-action kernels specialised by shape,
//! constant rate constants folded into a scale, a dependency graph built from everything a
//! propensity reads (reactants, species inside the rate expression, and `t`), and the
//! sorted breakpoints where a time-varying rate may jump.

use crate::ir::{Ex, Law, Plan};

#[derive(Clone, Debug)]
pub(crate) enum Kernel {
    Zero,
    One(u32),
    Two(u32, u32),
    /// 2A: A (A - 1)
    Square(u32),
    General(Vec<(u32, u32)>),
}

impl Kernel {
    fn new(reactants: &[(u32, u32)]) -> Kernel {
        match reactants {
            [] => Kernel::Zero,
            [(a, 1)] => Kernel::One(*a),
            [(a, 2)] => Kernel::Square(*a),
            [(a, 1), (b, 1)] => Kernel::Two(*a, *b),
            other => Kernel::General(other.to_vec()),
        }
    }

    /// The combinatorial factor without the 1/m! terms (those live in the scale).
    #[inline(always)]
    pub(crate) fn combinations(&self, x: &[i64]) -> f64 {
        match self {
            Kernel::Zero => 1.0,
            Kernel::One(a) => x[*a as usize] as f64,
            // In floats: counts up to 2^53 must not overflow a product.
            Kernel::Two(a, b) => x[*a as usize] as f64 * x[*b as usize] as f64,
            Kernel::Square(a) => {
                let n = x[*a as usize] as f64;
                n * (n - 1.0)
            }
            Kernel::General(list) => list
                .iter()
                .map(|&(s, m)| {
                    let n = x[s as usize];
                    (0..m as i64).map(|k| (n - k) as f64).product::<f64>()
                })
                .product(),
        }
    }
}

#[derive(Clone, Debug)]
pub(crate) enum Rate {
    /// Mass action, constant rate constant folded into `scale`.
    Constant,
    /// Mass action with a rate constant that varies in time (never with the state): an
    /// index into [`Network::coefficients`], shared by reactions with the same constant.
    TimeCoefficient(usize),
    /// Explicit propensity; `reads_time` tells whether it needs window bounds.
    Propensity { expr: Ex, reads_time: bool },
}

/// The hot-loop view of a mass-action reaction of order <= 2 (other than 2A): its
/// propensity is `scale * slot[coef] * xf[a] * xf[b]`, where `xf` holds the counts as
/// floats plus a trailing 1.0 (so `a` or `b` may point at "one") and `slot[0]` is 1.0 for
/// a constant rate. No branch, a handful of loads and multiplies.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hot {
    /// The reaction this entry refreshes.
    pub k: u32,
    pub a: u32,
    pub b: u32,
    pub coef: u32,
    pub scale: f64,
}

impl Hot {
    /// `None` for shapes that need the general path (2A, higher order, explicit propensities).
    fn of(k: usize, r: &CompiledReaction, one: u32) -> Option<Hot> {
        let coef = match r.rate {
            Rate::Constant => 0,
            Rate::TimeCoefficient(c) => c as u32 + 1,
            Rate::Propensity { .. } => return None,
        };
        let (a, b) = match r.kernel {
            Kernel::Zero => (one, one),
            Kernel::One(a) => (a, one),
            Kernel::Two(a, b) => (a, b),
            Kernel::Square(_) | Kernel::General(_) => return None,
        };
        Some(Hot {
            k: k as u32,
            a,
            b,
            coef,
            scale: r.scale,
        })
    }
}

/// What firing one member does, as index ranges `start..end` into the network's flat
/// tables; [`Network::new`] checks every range and every index in them once, so the
/// engine reads them unchecked.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Step {
    /// Into [`Network::deltas`].
    pub delta: (u32, u32),
    /// Into [`Network::hot`], in increasing channel order.
    pub hot: (u32, u32),
    /// Every hot entry has a constant rate (`coef == 0`): its propensity is
    /// `scale * (xf[a] * xf[b])`, bit for bit the general form, since `scale * 1.0` is
    /// `scale`.
    pub constant: bool,
    /// Into [`Network::general`], in increasing channel order.
    pub general: (u32, u32),
}

#[derive(Clone, Debug)]
pub(crate) struct CompiledReaction {
    pub kernel: Kernel,
    /// S^(1 - order) / prod(m!) (times the rate constant when it is constant).
    pub scale: f64,
    pub rate: Rate,
    pub delta: Vec<(u32, i64)>,
}

impl CompiledReaction {
    pub fn varies_in_time(&self) -> bool {
        matches!(
            self.rate,
            Rate::TimeCoefficient(_)
                | Rate::Propensity {
                    reads_time: true,
                    ..
                }
        )
    }
}

#[derive(Clone, Debug)]
pub struct Network {
    /// The number of species it was compiled for: the hot entries index the state and
    /// propensity vectors up to it, which [`super::Engine::new`] checks once.
    pub(crate) species: usize,
    /// The engine's unit is the channel (see [`channel_key`]), kept in selection-search
    /// order (see [`search_order`]); each channel's members are
    /// `members[member_range[j].0..member_range[j].1]`.
    pub(crate) reactions: Vec<CompiledReaction>,
    pub(crate) members: Vec<Member>,
    pub(crate) member_range: Vec<(usize, usize)>,
    /// For member m, `steps[m]`: what firing it does, as ranges into the flat tables
    /// below (one table each, so the hot loop follows no per-member pointer).
    pub(crate) steps: Vec<Step>,
    /// Changes of state `(species, change)`.
    pub(crate) deltas: Vec<(u32, i64)>,
    /// Channels to refresh, packed for the hot loop...
    pub(crate) hot: Vec<Hot>,
    /// ... and those that take the general path.
    pub(crate) general: Vec<u32>,
    /// Distinct time-varying rate constants (bounded once per window, not once per reaction).
    pub(crate) coefficients: Vec<Ex>,
    /// A channel using each rate constant (named in errors about it).
    pub(crate) coefficient_owner: Vec<usize>,
    /// The same, compiled for point evaluation at each thinning candidate.
    pub(crate) coefficient_code: Vec<super::program::Coefficient>,
    pub(crate) time_varying: Vec<u32>,
    /// Every channel has a constant mass-action rate of order <= 2 other than 2A: every
    /// refresh is a constant packed entry, no general refresh and no thinning exist, and
    /// the engine runs its leanest event loop (see `Engine::window_events`).
    pub(crate) all_constant_packed: bool,
    /// The tables of the lane event loop, for a constant network of at most
    /// [`super::lanes::MAX_CHANNELS`] channels (see [`super::lanes`]).
    pub(crate) lanes: Option<super::lanes::LaneTables>,
    /// Sorted, unique times in (0, horizon] where the run pauses: rate breakpoints, timed
    /// changes, stop thresholds and the horizon itself.
    pub(crate) breakpoints: Vec<f64>,
    /// The stop condition, compiled for evaluation after every event.
    pub(crate) stop: super::program::EventStop,
    /// A run taking more events than this stops with an error (the `max_events` setting;
    /// its default unless the back-end's lowering sets it).
    pub(crate) max_events: u64,
}

fn factorial(m: u32) -> f64 {
    (1..=m).map(f64::from).product()
}

fn compile(
    r: &crate::ir::LoweredReaction,
    size: f64,
    coefficients: &mut Vec<Ex>,
) -> CompiledReaction {
    let order: u32 = r.reactants.iter().map(|(_, m)| m).sum();
    let combinatorial: f64 = r.reactants.iter().map(|(_, m)| factorial(*m)).product();
    let mass_scale = size.powi(1 - order as i32) / combinatorial;
    let (kernel, scale, rate) = match &r.law {
        Law::MassAction(Ex::Const(c)) => {
            (Kernel::new(&r.reactants), mass_scale * c, Rate::Constant)
        }
        Law::MassAction(e) if e.species().is_empty() => {
            let index = coefficients.iter().position(|c| c == e).unwrap_or_else(|| {
                coefficients.push(e.clone());
                coefficients.len() - 1
            });
            (
                Kernel::new(&r.reactants),
                mass_scale,
                Rate::TimeCoefficient(index),
            )
        }
        // A mass-action constant that reads the state is an explicit propensity in disguise.
        Law::MassAction(e) => {
            let expr = Ex::Bin(
                crate::ast::BinaryOp::Mul,
                Box::new(e.clone()),
                Box::new(mass_action_ex(&r.reactants, mass_scale)),
            );
            (
                Kernel::Zero,
                1.0,
                Rate::Propensity {
                    reads_time: expr.reads_time(),
                    expr,
                },
            )
        }
        Law::Propensity(e) => (
            Kernel::Zero,
            1.0,
            Rate::Propensity {
                expr: e.clone(),
                reads_time: e.reads_time(),
            },
        ),
    };
    CompiledReaction {
        kernel,
        scale,
        rate,
        delta: r.delta.clone(),
    }
}

/// scale * prod falling factorials, as an expression.
fn mass_action_ex(reactants: &[(u32, u32)], scale: f64) -> Ex {
    use crate::ast::BinaryOp::{Mul, Sub};
    let mut e = Ex::Const(scale);
    for &(s, m) in reactants {
        for k in 0..m {
            let term = Ex::Bin(Sub, Box::new(Ex::Species(s)), Box::new(Ex::Const(k as f64)));
            e = Ex::Bin(Mul, Box::new(e), Box::new(term));
        }
    }
    e
}

/// One way a channel can fire: a source reaction with its own change of state.
#[derive(Clone, Debug)]
pub(crate) struct Member {
    /// Index of the reaction in the lowered plan (for names in errors).
    pub source: usize,
    pub delta: Vec<(u32, i64)>,
    /// Cumulative share of the channel's scale up to and including this member.
    pub cumulative: f64,
}

/// Reactions whose propensities are the same function of the state up to a constant
/// factor (same reactants, same time-varying rate constant or none) share one channel:
/// one propensity to refresh and to scan, split among members only when it fires. In
/// CDCI the six discoveries (all `U -> C[i]`) become one channel and `C[i] + C[j]` and
/// `C[j] + C[i]` inhibitions another, so an event refreshes about half as many values.
fn channel_key(r: &CompiledReaction) -> Option<(u8, u32, u32, u32)> {
    let coef = match r.rate {
        Rate::Constant => 0,
        Rate::TimeCoefficient(c) => c as u32 + 1,
        Rate::Propensity { .. } => return None,
    };
    match r.kernel {
        Kernel::Zero => Some((0, 0, 0, coef)),
        Kernel::One(a) => Some((1, a, 0, coef)),
        Kernel::Two(a, b) => Some((2, a.min(b), a.max(b), coef)),
        Kernel::Square(a) => Some((3, a, 0, coef)),
        Kernel::General(_) => None,
    }
}

/// Merge compiled reactions (in source order) into channels; returns the channels and
/// each channel's members.
fn channels(
    compiled: Vec<CompiledReaction>,
) -> (Vec<CompiledReaction>, Vec<Vec<(usize, CompiledReaction)>>) {
    // Each key's channel, looked up in a map: a scan of the channels so far would make a
    // family of 10^5 reactions take 10^10 steps.
    let mut channel_of: std::collections::HashMap<(u8, u32, u32, u32), usize> = Default::default();
    let mut groups: Vec<Vec<(usize, CompiledReaction)>> = Vec::new();
    for (i, r) in compiled.into_iter().enumerate() {
        let key = channel_key(&r);
        match key.and_then(|k| channel_of.get(&k).copied()) {
            Some(g) => groups[g].push((i, r)),
            None => {
                if let Some(k) = key {
                    channel_of.insert(k, groups.len());
                }
                groups.push(vec![(i, r)]);
            }
        }
    }
    let heads = groups
        .iter()
        .map(|g| {
            let mut head = g[0].1.clone();
            head.scale = g.iter().map(|(_, r)| r.scale).sum();
            head
        })
        .collect();
    (heads, groups)
}

impl Network {
    pub fn new(plan: &Plan) -> Network {
        let net = &plan.net;
        let mut coefficients = Vec::new();
        let compiled: Vec<CompiledReaction> = net
            .reactions
            .iter()
            .map(|r| compile(r, net.size, &mut coefficients))
            .collect();
        let (heads, groups) = channels(compiled);
        let order = search_order(&heads, &groups, &net.reactions);
        let reactions: Vec<CompiledReaction> = order.iter().map(|&g| heads[g].clone()).collect();
        let mut members = Vec::new();
        let mut member_range = Vec::new();
        for &g in &order {
            let start = members.len();
            let total = heads[g].scale;
            let mut running = 0.0;
            for (source, r) in &groups[g] {
                running += r.scale;
                members.push(Member {
                    source: *source,
                    delta: r.delta.clone(),
                    cumulative: running / total,
                });
            }
            member_range.push((start, members.len()));
        }
        let reads: Vec<Vec<u32>> = order
            .iter()
            .map(|&g| reads_of(&net.reactions[groups[g][0].0], &heads[g]))
            .collect();
        // The channels reading each species, so that a member's dependents (the channels
        // reading a species it changes, in increasing order) cost its own reads, not a scan
        // of every channel.
        let mut readers: Vec<Vec<u32>> = vec![Vec::new(); net.species.len()];
        for (k, r) in reads.iter().enumerate() {
            for s in r {
                if let Some(list) = readers.get_mut(*s as usize) {
                    list.push(k as u32);
                }
            }
        }
        let dependents: Vec<Vec<u32>> = members
            .iter()
            .map(|m| {
                let mut ks: Vec<u32> = m
                    .delta
                    .iter()
                    .flat_map(|(s, _)| readers.get(*s as usize).into_iter().flatten())
                    .copied()
                    .collect();
                ks.sort_unstable();
                ks.dedup();
                ks
            })
            .collect();
        let time_varying = (0..reactions.len() as u32)
            .filter(|j| reactions[*j as usize].varies_in_time())
            .collect();
        let breakpoints = breakpoints(plan, &reactions, &coefficients);
        let one = net.species.len() as u32;
        let hot: Vec<Option<Hot>> = reactions
            .iter()
            .enumerate()
            .map(|(k, r)| Hot::of(k, r, one))
            .collect();
        // The engine picks a member of channel j without bounds checks on this.
        assert!(
            member_range.len() == reactions.len()
                && member_range
                    .iter()
                    .all(|&(start, end)| start < end && end <= members.len()),
            "member ranges out of range"
        );
        let tables = StepTables::new(&members, &dependents, &hot);
        tables.check(net.species.len(), reactions.len(), coefficients.len());
        // Constant rates make every packed entry constant (`coef == 0`) and nothing vary in
        // time; no general refresh leaves only packed entries.
        let all_constant_packed =
            tables.general.is_empty() && reactions.iter().all(|r| matches!(r.rate, Rate::Constant));
        let lanes = if all_constant_packed {
            super::lanes::LaneTables::new(&hot, &members, &member_range, net.species.len())
        } else {
            None
        };
        // The first channel using each rate constant.
        let mut coefficient_owner = vec![None; coefficients.len()];
        for (k, r) in reactions.iter().enumerate() {
            if let Rate::TimeCoefficient(c) = r.rate
                && let Some(owner) = coefficient_owner.get_mut(c)
            {
                owner.get_or_insert(k);
            }
        }
        let coefficient_owner = coefficient_owner
            .into_iter()
            .map(|k| k.unwrap_or(0))
            .collect();
        Network {
            species: net.species.len(),
            coefficient_owner,
            members,
            member_range,
            stop: super::program::EventStop::new(&plan.stop, plan.horizon),
            coefficient_code: coefficients
                .iter()
                .map(super::program::Coefficient::new)
                .collect(),
            reactions,
            steps: tables.steps,
            deltas: tables.deltas,
            hot: tables.hot,
            general: tables.general,
            coefficients,
            time_varying,
            all_constant_packed,
            lanes,
            breakpoints,
            max_events: crate::ir::catalogue::ssa::DEFAULT_MAX_EVENTS as u64,
        }
    }

    /// The source reaction named in errors about channel j (its first member).
    pub(crate) fn channel_source(&self, j: usize) -> usize {
        self.members[self.member_range[j].0].source
    }
}

/// The per-member steps and the flat tables they point into.
struct StepTables {
    steps: Vec<Step>,
    deltas: Vec<(u32, i64)>,
    hot: Vec<Hot>,
    general: Vec<u32>,
}

impl StepTables {
    /// `dependents[m]`: the channels member m's changes reach, in increasing order (the
    /// order their refreshes add to the running total); `hot[k]`: channel k's packed
    /// entry, if it has one.
    fn new(members: &[Member], dependents: &[Vec<u32>], hot: &[Option<Hot>]) -> StepTables {
        let mut t = StepTables {
            steps: Vec::with_capacity(members.len()),
            deltas: Vec::new(),
            hot: Vec::new(),
            general: Vec::new(),
        };
        // Ranges are u32 to keep steps small; a network with 2^32 entries would not fit in
        // memory anyway.
        let len = |v: usize| u32::try_from(v).expect("fewer than 2^32 table entries");
        for (m, ks) in members.iter().zip(dependents) {
            let d0 = len(t.deltas.len());
            t.deltas.extend_from_slice(&m.delta);
            let h0 = len(t.hot.len());
            t.hot.extend(ks.iter().filter_map(|k| hot[*k as usize]));
            let g0 = len(t.general.len());
            let general = ks.iter().copied().filter(|k| hot[*k as usize].is_none());
            t.general.extend(general);
            let hot_range = h0 as usize..t.hot.len();
            t.steps.push(Step {
                delta: (d0, len(t.deltas.len())),
                hot: (h0, len(t.hot.len())),
                constant: t.hot[hot_range].iter().all(|h| h.coef == 0),
                general: (g0, len(t.general.len())),
            });
        }
        t
    }

    /// The engine's hot loop indexes without bounds checks on the strength of this.
    fn check(&self, species: usize, reactions: usize, coefficients: usize) {
        let one = species as u32;
        let within = |(a, b): (u32, u32), n: usize| a <= b && b as usize <= n;
        for s in &self.steps {
            assert!(
                within(s.delta, self.deltas.len())
                    && within(s.hot, self.hot.len())
                    && within(s.general, self.general.len()),
                "step range out of range"
            );
        }
        for h in &self.hot {
            assert!(
                (h.k as usize) < reactions
                    && h.a <= one
                    && h.b <= one
                    && (h.coef as usize) <= coefficients,
                "hot entry out of range"
            );
        }
        assert!(
            self.deltas.iter().all(|(s, _)| (*s as usize) < species),
            "change of state out of range"
        );
        assert!(
            self.general.iter().all(|k| (*k as usize) < reactions),
            "general refresh out of range"
        );
    }
}

/// The order in which selection scans channels: higher-order (bimolecular) ones first, then
/// source order. In swarm models interactions carry most of the propensity, so the linear
/// search stops earlier. The order is fixed per network, so results stay deterministic; it
/// only decides which uniform draw maps to which reaction.
fn search_order(
    heads: &[CompiledReaction],
    groups: &[Vec<(usize, CompiledReaction)>],
    lowered: &[crate::ir::LoweredReaction],
) -> Vec<usize> {
    let mut order: Vec<usize> = (0..heads.len()).collect();
    let degree = |g: &usize| {
        lowered[groups[*g][0].0]
            .reactants
            .iter()
            .map(|(_, m)| *m)
            .sum::<u32>()
    };
    order.sort_by_key(|g| std::cmp::Reverse(degree(g)));
    order
}

fn reads_of(lr: &crate::ir::LoweredReaction, cr: &CompiledReaction) -> Vec<u32> {
    let mut s: Vec<u32> = lr.reactants.iter().map(|(s, _)| *s).collect();
    if let Rate::Propensity { expr, .. } = &cr.rate {
        s.extend(expr.species());
    }
    s.sort_unstable();
    s.dedup();
    s
}

fn breakpoints(plan: &Plan, reactions: &[CompiledReaction], coefficients: &[Ex]) -> Vec<f64> {
    let mut b = vec![plan.horizon];
    for r in reactions {
        if let Rate::Propensity { expr: e, .. } = &r.rate {
            e.breakpoints(&mut b);
        }
    }
    for c in coefficients {
        c.breakpoints(&mut b);
    }
    plan.stop.breakpoints(&mut b);
    b.extend(plan.net.changes.iter().map(|c| c.time));
    b.retain(|t| *t > 0.0 && *t <= plan.horizon && t.is_finite());
    b.sort_by(f64::total_cmp);
    b.dedup();
    b
}

#[cfg(test)]
pub(super) mod tests {
    use super::Network;

    #[test]
    fn same_shaped_reactions_share_a_channel() {
        let text = "species X = 5\nspecies Y = 0\nspecies Z = 0\n\
            reaction a: X -> Y rate 1\nreaction b: X -> Z rate 2\n\
            reaction c: Y + Z -> 0 rate 1\nreaction d: Z + Y -> X rate 1\n\
            reaction e: X -> 0 propensity 0.5 * X\n\
            experiment {\n stop when t >= 1 s\n}\n";
        let loaded =
            crate::loader::load_source(std::path::Path::new("t.swarm"), text.into()).unwrap();
        let checked = crate::check::check(&loaded);
        let x = crate::experiment::prepare(&checked.model, &Default::default()).unwrap();
        let net = Network::new(&x.conditions[0].plan);
        // {a, b} share X; {c, d} share Y Z; the explicit propensity stands alone.
        assert_eq!(net.reactions.len(), 3);
        assert_eq!(net.members.len(), 5);
        let (start, end) = net.member_range[net
            .member_range
            .iter()
            .position(|(s, e)| e - s == 2 && net.members[*s].source == 0)
            .unwrap()];
        assert_eq!(end - start, 2);
        assert!(
            (net.members[start].cumulative - 1.0 / 3.0).abs() < 1e-12,
            "a has a third of the channel"
        );
        assert_eq!(net.members[start + 1].cumulative, 1.0);
    }

    /// The plan of the first condition of a scenario given as text (also the engine's tests').
    pub(in crate::backend::ssa) fn plan_of(text: &str) -> crate::ir::Plan {
        let loaded =
            crate::loader::load_source(std::path::Path::new("t.swarm"), text.into()).unwrap();
        let checked = crate::check::check(&loaded);
        let x = crate::experiment::prepare(&checked.model, &Default::default()).unwrap();
        x.conditions[0].plan.clone()
    }

    /// The engine's unchecked reads rest on the network having the plan's species count:
    /// pairing a network with another plan is refused when the engine is built.
    #[test]
    #[should_panic(expected = "compiled for a plan with another number of species")]
    fn an_engine_refuses_a_network_of_another_plan() {
        let small = plan_of(
            "species X = 5\nreaction a: X -> 0 rate 1\nexperiment {\n stop when t >= 1 s\n}\n",
        );
        let large = plan_of(
            "species X = 5\nspecies Y = 5\nreaction a: X + Y -> 0 rate 1\nexperiment {\n stop when t >= 1 s\n}\n",
        );
        let net = Network::new(&small);
        let _ = crate::backend::ssa::Engine::new(&large, &net);
    }
}
