//! Lowering for the kilobot back-end: the experiment's world entries become a
//! [`Setup`], and the scenario's behaviour becomes a robot [`Program`], rule by rule from
//! the same transitions the ssa back-end runs as reactions (the micro-macro link).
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

use super::{Ex, Lowerer, Plan, display_name, plan::species_ref};
use crate::ast::{self, AfterAction, MotionSpec, Placement as AstPlacement, RateLaw, Trigger};
use crate::diagnostic::Diagnostic;
use crate::kilobot::settings::SETTINGS;
use crate::kilobot::setup::*;
use crate::kilobot::world::Physics;
use crate::span::Span;

/// Where a robot's context is read while lowering its expressions: estimate slot k is
/// `ESTIMATE_SLOT - k`, memory k is `MEMORY_SLOT - k`; both are remapped to
/// `Ex::Species(slot)` of the context afterwards (see [`Program`]'s `memory`).
pub(super) const ESTIMATE_SLOT: u32 = u32::MAX;
pub(super) const MEMORY_SLOT: u32 = ESTIMATE_SLOT - 2;
/// The lowest id that stands for a context slot (lower ids are state counts).
const LOWEST_SLOT: u32 = ESTIMATE_SLOT - (CONTEXT as u32 - 1);
/// Kilobot clock, ticks per second.
const TICKS: f64 = 31.0;

pub(super) fn build(lw: &mut Lowerer, plan: &Plan) -> Option<Setup> {
    let x = &lw.model.experiment;
    let w = &x.world;
    let exp_span = x.span.unwrap_or_default();
    let Some((width, height, _)) = &w.arena else {
        lw.error(
            Diagnostic::error("SW017", "the kilobot back-end needs an arena")
                .at(exp_span, "no `arena` entry")
                .help("add e.g. `arena 2 m by 2 m` to the experiment"),
        );
        return None;
    };
    if let Some(a) = w.points_settings.first() {
        lw.error(
            Diagnostic::error(
                "SW017",
                "`points { ... }` settings only apply to the points back-end",
            )
            .at(a.name.span, "a points setting")
            .help("use `kilobot { ... }` for the robot world, or run `--backend points`"),
        );
    }
    let width = positive(lw, width, "the arena width");
    let height = positive(lw, height, "the arena height");
    let settings = settings(lw);
    let sites = sites(lw);
    let site_events = site_events(lw, &sites);
    let program = program(lw, plan, &sites);
    let from_states =
        (!lw.model.behaviours.is_empty()).then(|| plan.net.initial.iter().sum::<i64>() as f64);
    let robots = robot_count(lw, from_states);
    let placement = placement(lw);
    let motion = motion(lw);
    let walls = walls(lw);
    let rotate_sites = match w.rotate.clone() {
        None => Some(None),
        Some((x, y, k)) => (|| {
            let (x, y) = (
                lw.constant(&x, "the rotation centre")?,
                lw.constant(&y, "the rotation centre")?,
            );
            let k = at_least(lw, &k, "the number of rotation steps", 1.0)?;
            Some(Some((x, y, k as u32)))
        })(),
    };
    let track_every = w
        .track
        .clone()
        .map(|e| positive(lw, &e, "the tracking interval"));
    let site_events = site_events?;
    if let (Some(w), Some(h)) = (width, height)
        && random_sites_fit(lw, &sites, (w, h), false, exp_span).is_some()
    {
        return None;
    }
    if sites.iter().any(|s| s.random) && rotate_sites.is_some_and(|r| r.is_some()) {
        lw.error(
            Diagnostic::error("SW017", "sites placed at random cannot also be rotated")
                .at(exp_span, "`at random` sites and `rotate sites`")
                .help("rotate sites declared at fixed positions, or drop `rotate sites`"),
        );
        return None;
    }
    let (width, height, robots, placement, motion, settings, walls, rotate_sites) = (
        width?,
        height?,
        robots?,
        placement?,
        motion?,
        settings?,
        walls?,
        rotate_sites?,
    );
    if let Placement::Rings(rings) = &placement {
        rings_fit(lw, rings, robots, width, height)?;
    }
    let track_every = match track_every {
        Some(t) => Some(t?),
        None => None,
    };
    let get = |name: &str| settings[SETTINGS.iter().position(|s| s.name == name).unwrap()];
    let mut motion = motion;
    if get("rand_soft") == 1.0 {
        let at = w
            .settings
            .iter()
            .rev()
            .find(|a| a.name.node == "rand_soft")
            .map_or(exp_span, |a| a.name.span.to(a.value.span));
        rand_soft_durations(lw, &mut motion, at)?;
    }
    if let Placement::Uniform { margin } = placement {
        let usable = (width - 2.0 * margin) * (height - 2.0 * margin);
        // Random sequential packing of discs jams near 55 % of the area: ask for less.
        let needed = robots as f64 * std::f64::consts::PI * 0.0175f64.powi(2);
        if usable <= 0.0 || needed > 0.4 * usable {
            let d = Diagnostic::error(
                "SW017",
                format!("{robots} robots do not fit in a {width} m x {height} m arena with a {margin} m margin"),
            )
            .at(exp_span, "too crowded to place")
            .help("use fewer robots, a larger arena or a smaller margin");
            lw.error(d);
            return None;
        }
    }
    Some(Setup {
        width,
        height,
        robots,
        placement,
        motion,
        physics: Physics {
            robot_friction: get("friction"),
            wall_friction: get("wall_friction"),
            substeps: get("substeps") as u32,
            solver_iterations: get("solver_iterations") as u32,
        },
        noise: Noise {
            bias_mean: get("bias_mean"),
            bias_sd: get("bias_sd"),
            factor_sd: get("factor_sd"),
        },
        ir_range: get("ir_range"),
        ir_drop: get("ir_drop"),
        ark_message_time: get("ark_message_time"),
        gps_cells: get("gps_cells") as u32,
        probability_quantum: get("probability_quantum"),
        sites,
        site_events,
        program,
        track_every,
        walls,
        rotate_sites,
    })
}

fn walls(lw: &mut Lowerer) -> Option<Vec<(f64, f64, f64, f64)>> {
    let specs = lw.model.experiment.world.walls.clone();
    let mut out = Vec::new();
    let mut ok = true;
    for w in &specs {
        let ends = [&w.from.0, &w.from.1, &w.to.0, &w.to.1].map(|e| lw.constant(e, "a wall end"));
        match ends {
            [Some(x0), Some(y0), Some(x1), Some(y1)] if (x1 - x0).hypot(y1 - y0) > 0.0 => {
                out.push((x0, y0, x1, y1))
            }
            [Some(_), Some(_), Some(_), Some(_)] => {
                lw.error(
                    Diagnostic::error("SW017", "a wall from a point to itself has no length")
                        .at(w.span, "zero-length wall"),
                );
                ok = false;
            }
            _ => ok = false,
        }
    }
    ok.then_some(out)
}

/// Rings must hold the swarm and lie inside the arena.
fn rings_fit(
    lw: &mut Lowerer,
    rings: &[(usize, f64)],
    robots: usize,
    width: f64,
    height: f64,
) -> Option<()> {
    let span = match &lw.model.experiment.world.place {
        Some(AstPlacement::Rings { span, .. }) => *span,
        _ => lw.model.experiment.span.unwrap_or_default(),
    };
    let total: usize = rings.iter().map(|r| r.0).sum();
    let outer = rings.iter().map(|r| r.1).fold(0.0, f64::max);
    let problem = if total != robots {
        Some(format!(
            "the rings hold {total} robots but the swarm has {robots}"
        ))
    } else if outer + 0.0175 >= width.min(height) / 2.0 {
        Some(format!(
            "the outer ring (radius {outer} m) does not fit in the arena"
        ))
    } else {
        None
    };
    let Some(message) = problem else {
        return Some(());
    };
    lw.error(
        Diagnostic::error("SW017", message)
            .at(span, "ring placement")
            .help("the rings' counts must add up to the swarm, and their radii (doubling) stay inside the arena"),
    );
    None
}

pub(super) fn positive(lw: &mut Lowerer, e: &ast::Expr, what: &str) -> Option<f64> {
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

pub(super) fn at_least(lw: &mut Lowerer, e: &ast::Expr, what: &str, min: f64) -> Option<f64> {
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

/// Every setting's value: the default, or what `kilobot { ... }` gives (range-checked).
fn settings(lw: &mut Lowerer) -> Option<Vec<f64>> {
    let given = lw.model.experiment.world.settings.clone();
    settings_table(lw, SETTINGS, &given, "kilobot")
}

/// A settings block's values (defaults for those not given), range-checked.
pub(super) fn settings_table(
    lw: &mut Lowerer,
    table: &[crate::kilobot::settings::Setting],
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

pub(super) fn sites(lw: &mut Lowerer) -> Vec<SiteSpec> {
    let decls = lw.model.experiment.world.sites.clone();
    let mut out = Vec::new();
    for s in &decls {
        let Some(tuples) = lw.enumerate(&s.binders) else {
            continue;
        };
        for tuple in tuples {
            let site = lw.with_indices(&s.binders, &tuple, |lw| {
                let (x, y) = match &s.at {
                    Some((x, y)) => (
                        lw.constant(x, "a site's x position")?,
                        lw.constant(y, "a site's y position")?,
                    ),
                    None => (f64::NAN, f64::NAN),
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

/// A site placed `at random` in a walled arena must fit inside it.
pub(super) fn random_sites_fit(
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
pub(super) fn site_events(lw: &mut Lowerer, sites: &[SiteSpec]) -> Option<Vec<SiteEvent>> {
    use crate::agents::sites::SiteEventKind as E;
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
pub(super) fn robot_count(lw: &mut Lowerer, from_states: Option<f64>) -> Option<usize> {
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

fn placement(lw: &mut Lowerer) -> Option<Placement> {
    match lw.model.experiment.world.place.clone() {
        None => Some(Placement::Uniform { margin: 0.0 }),
        Some(AstPlacement::Uniform { margin, .. }) => Some(Placement::Uniform {
            margin: match margin {
                Some(m) => at_least(lw, &m, "the placement margin", 0.0)?,
                None => 0.0,
            },
        }),
        Some(AstPlacement::Rings { counts, radius, .. }) => {
            let r0 = positive(lw, &radius, "the inner ring radius")?;
            let mut rings = Vec::new();
            for (k, c) in counts.iter().enumerate() {
                let n = at_least(lw, c, "the robots on a ring", 1.0)?;
                rings.push((n as usize, r0 * 2f64.powi(k as i32)));
            }
            Some(Placement::Rings(rings))
        }
    }
}

fn motion(lw: &mut Lowerer) -> Option<Motion> {
    match lw.model.experiment.world.motion.clone() {
        None => Some(Motion::Stop),
        Some(MotionSpec::Straight(_)) => Some(Motion::Straight),
        Some(MotionSpec::RandomWalk(walk)) => {
            let ast::RandomWalkSpec {
                straight,
                turn_min,
                turn_max,
                ..
            } = *walk;
            let s = positive(lw, &straight, "the straight-walk duration")?;
            let lo = at_least(lw, &turn_min, "the shortest turn", 0.0)?;
            let hi = at_least(lw, &turn_max, "the longest turn", lo)?;
            Some(Motion::RandomWalk {
                straight: s * TICKS,
                turn_min: lo * TICKS,
                turn_max: hi * TICKS,
                draw: DurationDraw::Uniform,
            })
        }
        Some(MotionSpec::Machine(m)) => super::motion::machine(lw, &m).map(Motion::Machine),
    }
}

/// `kilobot { rand_soft = 1 }`: random durations drawn as the Kilobot code does, which
/// cannot span more than the 256 values of an 8-bit draw.
fn rand_soft_durations(lw: &mut Lowerer, motion: &mut Motion, at: Span) -> Option<()> {
    let spans: Vec<f64> = match motion {
        Motion::RandomWalk {
            turn_min,
            turn_max,
            draw,
            ..
        } => {
            *draw = DurationDraw::RandSoft;
            vec![*turn_max - *turn_min]
        }
        Motion::Machine(m) => {
            m.draw = DurationDraw::RandSoft;
            m.states
                .iter()
                .filter_map(|s| s.then.map(|(lo, hi, _)| hi - lo))
                .collect()
        }
        Motion::Stop | Motion::Straight => vec![],
    };
    match spans.into_iter().find(|s| s.round() > 255.0) {
        Some(span) => {
            lw.error(
                Diagnostic::error(
                    "SW017",
                    format!("`rand_soft = 1` draws durations from 256 values, but a random duration here takes {} whole-tick values", span.round() + 1.0),
                )
                .at(at, "8-bit duration draws")
                .help("shorten the range to at most 256 ticks (8.3 s), or draw uniformly (`rand_soft = 0`)"),
            );
            None
        }
        None => Some(()),
    }
}

/// The scenario's behaviour compiled for robots, if it has one.
pub(super) fn program(lw: &mut Lowerer, plan: &Plan, sites: &[SiteSpec]) -> Option<Program> {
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
        Some(e) => positive(lw, e, what).map(|v| v * TICKS),
        None => Some(default),
    };
    let update_ticks = ticks(lw, &robot.update, "the update period", 50.0)?;
    let broadcast_ticks = ticks(lw, &robot.broadcast, "the broadcast period", 32.0)?;
    let scale = match &robot.scale {
        Some(e) => at_least(lw, e, "the probability scale", 0.0)?,
        None => 1.0,
    };
    let memory = memory(lw, &robot);
    let mut shapes = Vec::new();
    let mut ok = true;
    let reactions = lw.model.reactions.clone();
    for r in &reactions {
        let t = r.transition.as_deref().expect("checked above");
        // Keep going after a failure: every problem is reported at once.
        let (Some(after), Some(tuples)) = (after_action(lw, &robot, t), lw.enumerate(&t.binders))
        else {
            ok = false;
            continue;
        };
        for tuple in tuples {
            match lw.with_indices(&t.binders, &tuple, |lw| shape(lw, t, sites)) {
                Some(s) => shapes.push((t, tuple, s, after)),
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
    let states = plan.net.species.clone();
    let mut state_site = vec![None; states.len()];
    for (_, _, (_, to, trigger), _) in &shapes {
        if let RuleTrigger::Discovery(s) = trigger {
            state_site[*to as usize] = Some(*s);
        }
    }
    let mut rules = Vec::new();
    for (t, tuple, (from, to, trigger), after) in shapes {
        let slots = estimate_slots(from, trigger, &state_site, sites);
        let view = estimate_let.map(|f| (f, slots));
        let rate = lw.with_indices(&t.binders, &tuple, |lw| robot_rate(lw, t, view.clone()));
        let sets = lw.with_indices(&t.binders, &tuple, |lw| memory_sets(lw, &robot, t, view));
        match (rate, sets) {
            (Some(rate), Some(sets)) => rules.push(Rule {
                name: display_name(&t.name.node, &tuple),
                from,
                to,
                trigger,
                rate,
                after,
                sets,
                span: t.span,
            }),
            _ => ok = false,
        }
    }
    if !ok {
        return None;
    }
    let memory = memory?;
    let share = share(lw, &robot, &state_site, sites, estimate_let)?;
    let leds = super::motion::leds(lw, &robot, states.len())?;
    let mut rules_from = vec![Vec::new(); states.len()];
    for (k, r) in rules.iter().enumerate() {
        // A rule whose rate is a constant <= 0 never fires: leaving it out changes no
        // draw (its slice of the cumulative probabilities is empty) and saves the work.
        if !matches!(r.rate, Ex::Const(c) if c <= 0.0) {
            rules_from[r.from as usize].push(k as u32);
        }
    }
    Some(Program {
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
    })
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
pub(super) fn per_state<T>(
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
        RuleTrigger::Spontaneous | RuleTrigger::Arrival => {}
    }
    if let Some(site) = state_site[from as usize]
        && !slots.iter().any(|(t, _)| *t == sites[site].index)
    {
        slots.push((sites[site].index.clone(), own_slot));
    }
    slots
}

/// The diagnostic for an estimate a robot does not have.
pub(super) fn unknown_estimate(name: &str, tuple: &[i64], span: Span) -> Diagnostic {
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
    let from = species_ref(lw, &t.from)?;
    let to = species_ref(lw, &t.to)?;
    let trigger = match &t.trigger {
        None => RuleTrigger::Spontaneous,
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
    lw.estimate = estimate;
    lw.memory = true;
    let ex = lw.ex(e);
    lw.estimate = None;
    lw.memory = false;
    finish_rate(lw, ex?, e.span)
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
    Some(remap_estimate(ex))
}

fn reads_state(e: &Ex) -> bool {
    match e {
        Ex::Species(k) => *k < LOWEST_SLOT,
        Ex::Agg(..) => true,
        Ex::Const(_) | Ex::Time => false,
        Ex::Neg(a) | Ex::Not(a) => reads_state(a),
        Ex::Bin(_, a, b) => reads_state(a) || reads_state(b),
        Ex::Call(_, args) => args.iter().any(reads_state),
        Ex::If(a, b, c) => reads_state(a) || reads_state(b) || reads_state(c),
    }
}

fn remap_estimate(e: Ex) -> Ex {
    let b = |x: Box<Ex>| Box::new(remap_estimate(*x));
    match e {
        Ex::Species(k) if k >= LOWEST_SLOT => Ex::Species(ESTIMATE_SLOT - k),
        Ex::Neg(a) => Ex::Neg(b(a)),
        Ex::Not(a) => Ex::Not(b(a)),
        Ex::Bin(op, x, y) => Ex::Bin(op, b(x), b(y)),
        Ex::Call(f, args) => Ex::Call(f, args.into_iter().map(remap_estimate).collect()),
        Ex::If(x, y, z) => Ex::If(b(x), b(y), b(z)),
        other => other,
    }
}
