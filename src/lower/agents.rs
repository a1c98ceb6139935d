//! Lowering shared by the agent back-ends (kilobot, points): the scenario's behaviour
//! becomes an agent [`Program`], rule by rule from the same transitions the ssa back-end
//! runs as reactions (the micro-macro link); option sites and their timed changes, the
//! swarm size, per-state LED colours, and a back-end's `NAME { ... }` settings table.
//! Each back-end's `lower.rs` builds its world from these.
//!
//! Robot semantics of a transition with rate r (docs/language.md, "Behaviours on robots"):
//! - spontaneous or on `discovery(i)`: at each decision update a robot in the source state
//!   takes it with probability min(1, scale * r); a discovery rule needs the robot to have
//!   found site i since its last update; these rules of a state share one draw;
//! - on `message from X`: every robot broadcasts its state and estimate; if none of the
//!   above fired, a robot whose last message came from a robot in X takes the rule with
//!   probability min(1, scale * r), the message rules of a state sharing a second draw.
//!   (The thesis's sender decides to share with that probability; only the last message
//!   counts, so the chance that an update acts is the same.)
//!
//! Rates are evaluated by each robot with its own view: `t` is the time since the start,
//! the family named by `estimate` reads the robot's own estimate (of its option, or of the
//! site it has just found) and the sender's estimate of the sender's option.

use super::{Lowerer, display_name, plan::species_ref};
use crate::ast::{self, AfterAction, LedColour, RateLaw, Trigger};
use crate::diagnostic::Diagnostic;
use crate::ir::catalogue::BackendInfo;
use crate::ir::program::*;
use crate::ir::sites::{SiteEvent, SiteSpec};
use crate::ir::{Ex, Plan};
use crate::span::Span;
use crate::units::TICK_RATE;

pub fn positive(lw: &mut Lowerer, e: &ast::Expr, what: &str) -> Option<f64> {
    let v = lw.constant(e, what)?;
    if v > 0.0 {
        return Some(v);
    }
    lw.error(
        Diagnostic::error("SW008", format!("{what} must be positive, but it is {v}"))
            .at(e.span, "not positive"),
    );
    None
}

/// The robot poses one run may track (`track every` points x robots). A run keeps every
/// pose (about 100 bytes) until it ends: ten million is 1 GB. Shipped scenarios track
/// at most 9,100 (182 points of 50 robots).
pub const MAX_TRACKED_PER_RUN: u64 = 10_000_000;

/// The tracking interval `e`, checked to be positive and to track at most
/// [`MAX_TRACKED_PER_RUN`] poses of `robots` robots in a run ending by `horizon`.
pub fn track_every(lw: &mut Lowerer, e: &ast::Expr, horizon: f64, robots: usize) -> Option<f64> {
    let every = positive(lw, e, "the tracking interval")?;
    let points = crate::ir::time_grid::most_points(Some(every), horizon);
    let poses = points * robots as f64;
    if poses > MAX_TRACKED_PER_RUN as f64 {
        lw.error(
            Diagnostic::error(
                "SW008",
                format!(
                    "tracking {robots} robots every {every} s up to t = {horizon} s keeps {} poses per run; the limit is {MAX_TRACKED_PER_RUN}",
                    crate::diagnostic::format_count(poses)
                ),
            )
            .at(e.span, "too many poses")
            .help("track less often (a larger `track every`), fewer robots, or stop earlier"),
        );
        return None;
    }
    Some(every)
}

/// The longest arena side the agent back-ends accept, in metres. Robots move millimetres
/// per step; far from the origin the coordinates' rounding eats such steps (at 10^17 m a
/// step of a double is 16 m), and the neighbour grids are sized by the arena. A thousand
/// kilometres is absurd for Kilobots and still moves them exactly to a nanometre. Shipped
/// scenarios use at most 80 m.
pub const MAX_ARENA_SIDE: f64 = 1e6;

/// The arena's width and height: positive and at most [`MAX_ARENA_SIDE`].
pub fn arena_side(lw: &mut Lowerer, e: &ast::Expr, what: &str) -> Option<f64> {
    let v = positive(lw, e, what)?;
    if v > MAX_ARENA_SIDE {
        lw.error(
            Diagnostic::error(
                "SW008",
                format!("{what} is {v} m; the limit is {MAX_ARENA_SIDE} m"),
            )
            .at(e.span, "too large an arena")
            .help("robots move millimetres per step: an arena of more than 1000 km loses their steps to rounding"),
        );
        return None;
    }
    Some(v)
}

pub fn at_least(lw: &mut Lowerer, e: &ast::Expr, what: &str, min: f64) -> Option<f64> {
    let v = lw.constant(e, what)?;
    if v >= min {
        return Some(v);
    }
    lw.error(
        Diagnostic::error(
            "SW008",
            format!("{what} must be at least {min}, but it is {v}"),
        )
        .at(e.span, "out of range"),
    );
    None
}

/// A settings block's values (defaults for those not given), range-checked.
pub fn settings_table(lw: &mut Lowerer, backend: &BackendInfo) -> Option<Vec<f64>> {
    let given = lw.model.experiment.world.settings_of(backend.name);
    table_values(lw, backend.settings, &given, backend.name)
}

/// Every value of a settings `table` (defaults, or the `given` entries, range-checked);
/// keys the table does not have are skipped (the checker reports them). `kind` names the
/// table in messages.
pub fn table_values(
    lw: &mut Lowerer,
    table: &[crate::ir::catalogue::Setting],
    given: &[ast::Assign],
    kind: &str,
) -> Option<Vec<f64>> {
    let mut values: Vec<f64> = table.iter().map(|s| s.default).collect();
    let mut ok = true;
    for (k, a) in given.iter().enumerate() {
        let Some(i) = table.iter().position(|s| s.name == a.name.node) else {
            continue; // reported by the checker
        };
        if let Some(first) = given[..k].iter().find(|f| f.name.node == a.name.node) {
            lw.error(Diagnostic::defined_twice(
                "SW002",
                format!("{kind} setting `{}` is given twice", a.name.node),
                a.name.span,
                first.name.span,
            ));
            ok = false;
            continue;
        }
        let s = &table[i];
        let Some(v) = lw.constant(&a.value, s.what) else {
            ok = false;
            continue;
        };
        if !(s.min..=s.max).contains(&v) || (s.integer && v.fract() != 0.0) {
            let kind = if s.integer {
                "a whole number"
            } else {
                "a value"
            };
            lw.error(
                Diagnostic::error(
                    "SW008",
                    format!(
                        "`{}` is {v}; it must be {kind} in [{}, {}] (base units)",
                        s.name, s.min, s.max
                    ),
                )
                .at(a.value.span, "out of range")
                .help(s.what),
            );
            ok = false;
            continue;
        }
        values[i] = v;
    }
    ok.then_some(values)
}

pub fn sites(lw: &mut Lowerer) -> Vec<SiteSpec> {
    let decls = lw.model.experiment.world.sites.clone();
    let mut out = Vec::new();
    for s in &decls {
        let Some(tuples) = lw.enumerate(&s.binders) else {
            continue;
        };
        for tuple in tuples {
            let site = lw.with_indices(&s.binders, &tuple, |lw| {
                let (x, y) = match (&s.at, &s.about) {
                    (Some((d, a)), Some(about)) => polar_about(lw, &out, d, a, about)?,
                    (Some((x, y)), None) => (
                        lw.constant(x, "a site's x position")?,
                        lw.constant(y, "a site's y position")?,
                    ),
                    (None, _) => (f64::NAN, f64::NAN),
                };
                let (radius, half) = match &s.shape {
                    ast::SiteShape::Radius(r) => (positive(lw, r, "a site's radius")?, None),
                    ast::SiteShape::Size(w, h) => {
                        let (w, h) = (
                            positive(lw, w, "a site's width")?,
                            positive(lw, h, "a site's height")?,
                        );
                        if s.at.is_none() {
                            lw.error(
                                Diagnostic::error(
                                    "SW017",
                                    "only disc sites can be placed at random",
                                )
                                .at(s.span, "a rectangular area `at random`")
                                .help("give the area's centre, `at (x, y)`, or use `radius r`"),
                            );
                            return None;
                        }
                        (0.5 * w.hypot(h), Some((0.5 * w, 0.5 * h)))
                    }
                };
                Some(SiteSpec {
                    name: display_name(&s.name.node, &tuple),
                    index: tuple.clone(),
                    x,
                    y,
                    random: s.at.is_none(),
                    radius,
                    half,
                    quality: lw.constant(&s.quality, "a site's quality")?,
                })
            });
            out.extend(site);
        }
    }
    out
}

/// `at distance d angle a from other`: the point at distance d and angle a (radians,
/// counter-clockwise from +x) from a site declared before this one.
fn polar_about(
    lw: &mut Lowerer,
    before: &[SiteSpec],
    d: &ast::Expr,
    a: &ast::Expr,
    about: &ast::SpeciesRef,
) -> Option<(f64, f64)> {
    let d = lw.constant(d, "a site's distance from another")?;
    let a = lw.constant(a, "a site's angle")?;
    let mut index = Vec::new();
    for e in &about.indices {
        index.push(lw.index(e)?);
    }
    let name = display_name(&about.name.node, &index);
    let Some(centre) = before.iter().find(|s| s.name == name && !s.random) else {
        lw.error(
            Diagnostic::error(
                "SW017",
                format!("`{name}` is not a site declared above at a fixed position"),
            )
            .at(about.span, "placed about this")
            .help("declare the site it is placed about first, at a fixed position"),
        );
        return None;
    };
    Some((centre.x + d * a.cos(), centre.y + d * a.sin()))
}

/// A site placed `at random` in a walled arena must fit inside it.
pub fn random_sites_fit(
    lw: &mut Lowerer,
    sites: &[SiteSpec],
    (width, height): (f64, f64),
    torus: bool,
    span: Span,
) -> Option<()> {
    let bad = sites
        .iter()
        .find(|s| s.random && !torus && 2.0 * s.radius > width.min(height))?;
    lw.error(
        Diagnostic::error(
            "SW017",
            format!(
                "site `{}` (radius {} m) does not fit in the arena",
                bad.name, bad.radius
            ),
        )
        .at(span, "placed at random")
        .help("use a smaller radius or a larger arena"),
    );
    Some(())
}

/// The experiment's timed site changes, resolved to site numbers, sorted by time.
pub fn site_events(lw: &mut Lowerer, sites: &[SiteSpec]) -> Option<Vec<SiteEvent>> {
    use crate::ir::sites::SiteEventKind as E;
    use ast::SiteChangeKind as K;
    let changes = lw.model.experiment.world.changes.clone();
    let mut out = Vec::new();
    let mut ok = true;
    for c in &changes {
        let time = at_least(lw, &c.time, "the time of a change", 0.0);
        let event = (|| {
            let (site, kind) = match &c.kind {
                K::Appears(r) => (site_number(lw, r, sites)?, E::Appear),
                K::Disappears(r) => (site_number(lw, r, sites)?, E::Disappear),
                K::Quality(r, q) => (
                    site_number(lw, r, sites)?,
                    E::Quality(lw.constant(q, "a site's new quality")?),
                ),
                K::Swap(a, b) => {
                    let a = site_number(lw, a, sites)?;
                    (a, E::Swap(site_number(lw, b, sites)?))
                }
            };
            Some((site, kind))
        })();
        match (time, event) {
            (Some(time), Some((site, kind))) => out.push(SiteEvent { time, site, kind }),
            _ => ok = false,
        }
    }
    out.sort_by(|a, b| a.time.total_cmp(&b.time));
    ok.then_some(out)
}

fn site_number(lw: &mut Lowerer, r: &ast::SpeciesRef, sites: &[SiteSpec]) -> Option<usize> {
    let tuple: Option<Vec<i64>> = r.indices.iter().map(|e| lw.index(e)).collect();
    let name = display_name(&r.name.node, &tuple?);
    let found = sites.iter().position(|s| s.name == name);
    if found.is_none() {
        lw.error(
            Diagnostic::error("SW017", format!("there is no site `{name}`"))
                .at(r.span, "no such site")
                .help("the sites are declared with `site name[i in 1..n] at ...`"),
        );
    }
    found
}

/// The swarm size: `robots N`, or the robots the behaviour's states start with.
pub fn robot_count(lw: &mut Lowerer, from_states: Option<f64>) -> Option<usize> {
    let w = &lw.model.experiment.world;
    let given = match w.robots.clone() {
        Some(e) => Some((at_least(lw, &e, "the number of robots", 1.0)?, e.span)),
        None => None,
    };
    let n = match (given, from_states) {
        (Some((n, span)), Some(s)) if n != s => {
            lw.error(
                Diagnostic::error(
                    "SW017",
                    format!("`robots {n}` disagrees with the behaviour's initial states, which hold {s} robots"),
                )
                .at(span, "robot count")
                .help("drop `robots`: the swarm is the robots the states start with"),
            );
            return None;
        }
        (Some((n, _)), _) => n,
        (None, Some(s)) => s,
        (None, None) => {
            let span = lw.model.experiment.span.unwrap_or_default();
            lw.error(
                Diagnostic::error(
                    "SW017",
                    "the kilobot back-end needs to know how many robots to run",
                )
                .at(span, "no `robots` entry and no behaviour")
                .help("add e.g. `robots 50` to the experiment"),
            );
            return None;
        }
    };
    if n.fract() != 0.0 || !(1.0..=100_000.0).contains(&n) {
        let span = lw.model.experiment.span.unwrap_or_default();
        lw.error(
            Diagnostic::error(
                "SW008",
                format!("the swarm has {n} robots; it must be a whole number in 1..100000"),
            )
            .at(span, "bad swarm size"),
        );
        return None;
    }
    Some(n as usize)
}

/// The scenario's behaviour compiled for robots, if it has one.
pub fn program(lw: &mut Lowerer, plan: &Plan, sites: &[SiteSpec]) -> Option<Program> {
    let behaviours = lw.model.behaviours.clone();
    let b = match behaviours.as_slice() {
        [] => return None,
        [b] => b,
        [first, second, ..] => {
            lw.error(
                Diagnostic::error(
                    "SW016",
                    "the kilobot back-end runs one behaviour per scenario",
                )
                .at(second.name.span, "second behaviour")
                .at(first.name.span, "first behaviour")
                .help("merge the machines into one behaviour"),
            );
            return None;
        }
    };
    if let Some(r) = lw.model.reactions.iter().find(|r| r.transition.is_none()) {
        lw.error(
            Diagnostic::error(
                "SW016",
                format!(
                    "reaction `{}` is not a behaviour transition, so robots cannot run it",
                    r.name.node
                ),
            )
            .at(r.name.span, "plain reaction")
            .help("robots run behaviours; write it as a `transition` or use `backend ssa`"),
        );
        return None;
    }
    let robot = b.robot.clone().unwrap_or_default();
    let estimate_let =
        robot
            .estimate
            .as_ref()
            .and_then(|e| match lw.model.symbols.get(&e.name.node) {
                Some(crate::check::Symbol::Let(i)) => Some(*i),
                _ => None,
            });
    let estimate = match &robot.estimate {
        Some(e) => Some(EstimateSpec {
            noise: at_least(lw, &e.noise, "the estimate's noise", 0.0)?,
            low: lw.constant(&e.low, "the estimate's lower bound")?,
            high: lw.constant(&e.high, "the estimate's upper bound")?,
            step: match &e.step {
                Some(s) => positive(lw, s, "the estimate's step")?,
                None => 0.0,
            },
        }),
        None => None,
    };
    let ticks = |lw: &mut Lowerer, e: &Option<ast::Expr>, what: &str, default: f64| match e {
        Some(e) => positive(lw, e, what).map(|v| v * TICK_RATE),
        None => Some(default),
    };
    let update_ticks = ticks(lw, &robot.update, "the update period", 50.0)?;
    let broadcast_ticks = ticks(lw, &robot.broadcast, "the broadcast period", 32.0)?;
    let scale = match &robot.scale {
        Some(e) => at_least(lw, e, "the probability scale", 0.0)?,
        None => 1.0,
    };
    let memory = memory(lw, &robot);
    let states = plan.net.species.clone();
    let (rules, state_site) = rules(lw, b, &robot, sites, estimate_let, states.len())?;
    let memory = memory?;
    let share = share(lw, &robot, &state_site, sites, estimate_let)?;
    let leds = leds(lw, &robot, states.len())?;
    let (entry, during) = super::actions::state_actions(lw, &robot, states.len())?;
    let mut rules_from = vec![Vec::new(); states.len()];
    for (k, r) in rules.iter().enumerate() {
        // A rule whose rate is a constant <= 0 never fires: leaving it out changes no
        // draw (its slice of the cumulative probabilities is empty) and saves the work.
        if !matches!(r.rate, Ex::Const(c) if c <= 0.0) {
            rules_from[r.from as usize].push(k as u32);
        }
    }
    let inputs = lw.inputs.iter().map(|(n, _)| n.clone()).collect();
    // `quantise percent when C`: a profile switch over the parameters.
    let percent = robot.quantise_percent
        && match &robot.quantise_when {
            Some(c) => lw.constant(c, "the condition of `quantise percent`")? != 0.0,
            None => true,
        };
    Some(Program {
        by_trigger: StateRules::of(&rules, &rules_from),
        rules_from,
        initial: plan.net.initial.clone(),
        states,
        update_ticks,
        broadcast_ticks,
        scale,
        estimate,
        rules,
        state_site,
        share,
        combine_by_coin: robot.combine_by_coin,
        reestimate: robot.reestimate,
        listen_while_resampling: robot.listen_while_resampling,
        leds,
        memory,
        inputs,
        percent,
        entry,
        during,
    })
}

/// A transition's rule shapes: one per index tuple and source state (`any` has one per
/// state), with the `after` action.
type Shape<'t> = (
    &'t ast::Transition,
    Vec<i64>,
    (u32, u32, RuleTrigger),
    Option<AfterSpec>,
);

/// Every transition as robot rules, in declaration order (a state's rules keep that order,
/// which fixes their slices of a shared draw), and the site each state stands for.
fn rules(
    lw: &mut Lowerer,
    b: &ast::Behaviour,
    robot: &ast::RobotBlock,
    sites: &[SiteSpec],
    estimate_let: Option<usize>,
    states: usize,
) -> Option<(Vec<Rule>, Vec<Option<usize>>)> {
    let mut shapes: Vec<Shape> = Vec::new();
    let mut ok = true;
    for t in &b.transitions {
        // Keep going after a failure: every problem is reported at once.
        let (Some(after), Some(tuples)) = (after_action(lw, robot, t), lw.enumerate(&t.binders))
        else {
            ok = false;
            continue;
        };
        for tuple in tuples {
            match lw.with_indices(&t.binders, &tuple, |lw| shape(lw, t, sites)) {
                Some(s) => shapes.extend(
                    sources(t, s.0, states).map(|from| (t, tuple.clone(), (from, s.1, s.2), after)),
                ),
                None => {
                    ok = false;
                    break;
                }
            }
        }
    }
    if !ok {
        return None;
    }
    let mut state_site = vec![None; states];
    for (_, _, (_, to, trigger), _) in &shapes {
        if let RuleTrigger::Discovery(s) = trigger {
            state_site[*to as usize] = Some(*s);
        }
    }
    let mut rules = Vec::new();
    for (t, tuple, (from, to, trigger), after) in shapes {
        let slots = estimate_slots(from, trigger, &state_site, sites);
        let view = estimate_let.map(|f| (f, slots));
        let rule = lw.with_indices(&t.binders, &tuple, |lw| {
            let rate = robot_rate(lw, t, view.clone());
            let condition = match &t.robot.when {
                Some(c) => Some(robot_ex(lw, c, view.clone())?),
                None => None,
            };
            let sets = memory_sets(lw, robot, t, view);
            Some(Rule {
                name: display_name(&t.name.node, &tuple),
                from,
                to,
                trigger,
                rate: rate?,
                after,
                sets: sets?,
                span: t.span,
                condition,
                probability: t.robot.probability.is_some() || t.robot.no_law.is_some(),
                interrupt: t.robot.from_any.is_some(),
            })
        });
        match rule {
            Some(r) => rules.push(r),
            None => ok = false,
        }
    }
    ok.then_some((rules, state_site))
}

/// The states a rule leaves: its own, or every state for `any -> S`.
fn sources(t: &ast::Transition, from: u32, states: usize) -> impl Iterator<Item = u32> {
    let all = t.robot.from_any.is_some();
    (0..states as u32).filter(move |&s| if all { true } else { s == from })
}

/// An expression a robot evaluates: over its estimates (`view`), memory and inputs.
pub fn robot_ex(lw: &mut Lowerer, e: &ast::Expr, view: Option<super::EstimateView>) -> Option<Ex> {
    lw.estimate = view;
    lw.memory = true;
    let ex = lw.ex(e);
    lw.estimate = None;
    lw.memory = false;
    finish_rate(lw, ex?, e.span)
}

/// The robot's memory: names and starting values, at most [`MAX_MEMORY`] of them.
fn memory(lw: &mut Lowerer, robot: &ast::RobotBlock) -> Option<Vec<(String, f64)>> {
    if let Some(extra) = robot.memory.get(MAX_MEMORY) {
        lw.error(
            Diagnostic::error(
                "SW016",
                format!("a robot keeps at most {MAX_MEMORY} numbers in memory"),
            )
            .at(extra.name.span, "one too many")
            .help("a Kilobot has 2 KB of RAM; combine values, or use states for what is discrete"),
        );
        return None;
    }
    let mut out = Vec::with_capacity(robot.memory.len());
    for m in &robot.memory {
        let v = lw.constant(&m.initial, "a memory's initial value")?;
        out.push((m.name.node.clone(), v));
    }
    Some(out)
}

/// The memory changes after a transition (`after T set x = value`), lowered over the
/// rule's context (the estimates its rate reads, the memory).
fn memory_sets(
    lw: &mut Lowerer,
    robot: &ast::RobotBlock,
    t: &ast::Transition,
    estimate: Option<super::EstimateView>,
) -> Option<Vec<(u32, Ex)>> {
    let Some(a) = robot
        .after
        .iter()
        .find(|a| a.transition.node == t.name.node)
    else {
        return Some(Vec::new());
    };
    let mut out = Vec::with_capacity(a.sets.len());
    for (name, value) in &a.sets {
        let Some(crate::check::Symbol::Memory(k)) = lw.model.symbols.get(&name.node).copied()
        else {
            return None;
        };
        lw.estimate = estimate.clone();
        lw.memory = true;
        let ex = lw.ex(value);
        lw.estimate = None;
        lw.memory = false;
        out.push((k as u32, finish_rate(lw, ex?, value.span)?));
    }
    Some(out)
}

/// For every state an entry names (`entry[i in 1..n]: C[i] ...`), the state and the
/// entry's value for it; `None` if any instance fails (every failure is reported).
pub fn per_state<T>(
    lw: &mut Lowerer,
    binders: &ast::Binders,
    state: &ast::SpeciesRef,
    mut value: impl FnMut(&mut Lowerer, u32) -> Option<T>,
) -> Option<Vec<(u32, T)>> {
    let tuples = lw.enumerate(binders)?;
    let mut out = Vec::with_capacity(tuples.len());
    let mut ok = true;
    for tuple in tuples {
        let got = lw.with_indices(binders, &tuple, |lw| {
            let s = species_ref(lw, state)?;
            Some((s, value(lw, s)?))
        });
        match got {
            Some(v) => out.push(v),
            None => ok = false,
        }
    }
    ok.then_some(out)
}

/// Per state, the probability that a robot in it sends its message: `share` entries (over
/// the robot's own estimate), or always when there are none.
fn share(
    lw: &mut Lowerer,
    robot: &ast::RobotBlock,
    state_site: &[Option<usize>],
    sites: &[SiteSpec],
    estimate_let: Option<usize>,
) -> Option<Vec<Option<Ex>>> {
    if robot.share.is_empty() {
        return Some(vec![Some(Ex::Const(1.0)); state_site.len()]);
    }
    let mut out = vec![None; state_site.len()];
    let mut ok = true;
    for sh in &robot.share {
        let probabilities = per_state(lw, &sh.binders, &sh.state, |lw, state| {
            let own = state_site[state as usize]
                .map(|s| vec![(sites[s].index.clone(), 0)])
                .unwrap_or_default();
            lw.estimate = estimate_let.map(|f| (f, own));
            lw.memory = true;
            let ex = lw.ex(&sh.probability);
            lw.estimate = None;
            lw.memory = false;
            finish_rate(lw, ex?, sh.probability.span)
        });
        match probabilities {
            Some(ps) => ps
                .into_iter()
                .for_each(|(s, ex)| out[s as usize] = Some(ex)),
            None => ok = false,
        }
    }
    ok.then_some(out)
}

/// Which estimate each option's index reads in a rule's rate: slot 0 is the robot's own
/// (for a discovery, the fresh estimate of the site found, and slot 1 its own), slot 1
/// the sender's.
fn estimate_slots(
    from: u32,
    trigger: RuleTrigger,
    state_site: &[Option<usize>],
    sites: &[SiteSpec],
) -> Vec<(Vec<i64>, u32)> {
    let mut slots = Vec::new();
    let own_slot = if matches!(trigger, RuleTrigger::Discovery(_)) {
        1
    } else {
        0
    };
    match trigger {
        RuleTrigger::Discovery(site) => slots.push((sites[site].index.clone(), 0)),
        RuleTrigger::Message(sender) => {
            if let Some(site) = state_site[sender as usize] {
                slots.push((sites[site].index.clone(), 1));
            }
        }
        RuleTrigger::Spontaneous | RuleTrigger::Arrival | RuleTrigger::Step | RuleTrigger::Ark => {}
    }
    if let Some(site) = state_site[from as usize]
        && !slots.iter().any(|(t, _)| *t == sites[site].index)
    {
        slots.push((sites[site].index.clone(), own_slot));
    }
    slots
}

/// The diagnostic for an estimate a robot does not have.
pub fn unknown_estimate(name: &str, tuple: &[i64], span: Span) -> Diagnostic {
    Diagnostic::error(
        "SW016",
        format!("a robot cannot know `{}` here", display_name(name, tuple)),
    )
    .at(span, "not the robot's own option nor the sender's")
    .help("on robots an estimated quality is known only for the robot's own option, a site it has just found, or the option of the robot it hears")
}

fn after_action(
    lw: &mut Lowerer,
    robot: &ast::RobotBlock,
    t: &ast::Transition,
) -> Option<Option<AfterSpec>> {
    let Some(a) = robot
        .after
        .iter()
        .find(|a| a.transition.node == t.name.node)
    else {
        return Some(None);
    };
    let Some(action) = &a.action else {
        return Some(None);
    };
    Some(Some(match action {
        AfterAction::GoAway(d) => AfterSpec::GoAway(at_least(lw, d, "the go-away distance", 0.0)?),
        AfterAction::GoTo(x, y) => AfterSpec::GoTo(
            lw.constant(x, "the goal's x")?,
            lw.constant(y, "the goal's y")?,
        ),
        AfterAction::Resample => {
            if !matches!(t.trigger, Some(Trigger::Message(_))) {
                lw.error(
                    Diagnostic::error(
                        "SW016",
                        format!("`after {} resample` needs a transition on a message", t.name.node),
                    )
                    .at(a.transition.span, "not triggered by a message")
                    .help("a robot resamples an option it heard about; one it found itself it has already sampled"),
                );
                return None;
            }
            AfterSpec::Resample
        }
    }))
}

/// A rule's source and target states and its trigger.
fn shape(
    lw: &mut Lowerer,
    t: &ast::Transition,
    sites: &[SiteSpec],
) -> Option<(u32, u32, RuleTrigger)> {
    let from = match t.robot.from_any {
        Some(_) => 0,
        None => species_ref(lw, &t.from)?,
    };
    let to = match t.robot.to_return {
        Some(_) => RETURN,
        None => species_ref(lw, &t.to)?,
    };
    let trigger = match &t.trigger {
        None if t.robot.when.is_some() => RuleTrigger::Step,
        None => RuleTrigger::Spontaneous,
        Some(Trigger::Ark(_)) => RuleTrigger::Ark,
        Some(Trigger::Message(sender)) => RuleTrigger::Message(species_ref(lw, sender)?),
        Some(Trigger::Arrival(_)) => RuleTrigger::Arrival,
        Some(Trigger::Discovery(e)) => {
            let i = lw.index(e)?;
            match sites.iter().position(|s| s.index == [i]) {
                Some(k) => RuleTrigger::Discovery(k),
                None => {
                    lw.error(
                        Diagnostic::error("SW017", format!("no site has index {i}, so robots cannot discover it"))
                            .at(e.span, "discovery of a missing site")
                            .help("declare the sites in the experiment, e.g. `site option[i in 1..n] at (x, y) radius r quality v[i]`"),
                    );
                    return None;
                }
            }
        }
    };
    Some((from, to, trigger))
}

/// A rate as a robot evaluates it: the estimated family reads the robot's estimates; the
/// swarm's state counts are not something a robot knows.
fn robot_rate(
    lw: &mut Lowerer,
    t: &ast::Transition,
    estimate: Option<super::EstimateView>,
) -> Option<Ex> {
    if let Some(p) = &t.robot.probability {
        return robot_ex(lw, p, estimate);
    }
    let e = match &t.law {
        RateLaw::MassAction(e) => e,
        RateLaw::Propensity(e) => {
            lw.error(
                Diagnostic::error(
                    "SW016",
                    "robots cannot run a transition with an explicit propensity",
                )
                .at(e.span, "propensity")
                .help("a robot decides with its own rate: write `rate r`"),
            );
            return None;
        }
    };
    robot_ex(lw, e, estimate)
}

fn finish_rate(lw: &mut Lowerer, ex: Ex, span: Span) -> Option<Ex> {
    if reads_state(&ex) {
        lw.error(
            Diagnostic::error(
                "SW016",
                "a robot cannot read the swarm's state counts",
            )
            .at(span, "reads a state count")
            .help("on robots a rate may use parameters, `t`, the robot's estimates and its memory"),
        );
        return None;
    }
    Some(ex)
}

fn reads_state(e: &Ex) -> bool {
    match e {
        Ex::Species(_) | Ex::Average(_) | Ex::Agg(..) => true,
        Ex::Const(_) | Ex::Context(_) | Ex::Time => false,
        Ex::Neg(a) | Ex::Not(a) => reads_state(a),
        Ex::Bin(_, a, b) => reads_state(a) || reads_state(b),
        Ex::Call(_, args) => args.iter().any(reads_state),
        Ex::If(a, b, c) => reads_state(a) || reads_state(b) || reads_state(c),
    }
}

/// Per decision state, its LED colour from the robot block's `led` entries.
fn leds(lw: &mut Lowerer, robot: &ast::RobotBlock, states: usize) -> Option<Vec<Option<Rgb>>> {
    let mut out = vec![None; states];
    let mut ok = true;
    for led in &robot.leds {
        match per_state(lw, &led.binders, &led.state, |lw, _| {
            colour(lw, &led.colour)
        }) {
            Some(cs) => cs.into_iter().for_each(|(s, c)| out[s as usize] = Some(c)),
            None => ok = false,
        }
    }
    ok.then_some(out)
}

pub(super) fn colour(lw: &mut Lowerer, c: &LedColour) -> Option<Rgb> {
    match c {
        LedColour::Named(name) => {
            if let Some((_, rgb)) = COLOURS.iter().find(|(n, _)| *n == name.node) {
                return Some(*rgb);
            }
            let names = COLOURS.iter().map(|(n, _)| *n);
            let mut d = Diagnostic::error("SW017", format!("unknown LED colour `{}`", name.node))
                .at(name.span, "not a colour");
            d = match crate::diagnostic::suggest(&name.node, names.clone()) {
                Some(s) => d.help(format!("did you mean `{s}`?")),
                None => d.help(format!(
                    "colours: {}, or rgb(r, g, b) with channels 0..3",
                    names.collect::<Vec<_>>().join(", ")
                )),
            };
            lw.error(d);
            None
        }
        LedColour::Rgb(ch) => {
            let mut rgb = [0u8; 3];
            for (slot, e) in rgb.iter_mut().zip(ch.iter()) {
                let v = lw.constant(e, "an LED channel")?;
                if !(0.0..=3.0).contains(&v) || v.fract() != 0.0 {
                    lw.error(
                        Diagnostic::error(
                            "SW008",
                            format!("an LED channel must be 0, 1, 2 or 3, but it is {v}"),
                        )
                        .at(e.span, "out of range")
                        .help("a Kilobot LED has 2 bits per channel"),
                    );
                    return None;
                }
                *slot = v as u8;
            }
            Some(rgb)
        }
    }
}
