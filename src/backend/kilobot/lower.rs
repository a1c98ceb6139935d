//! Lowering for the kilobot back-end: the experiment's world entries and its
//! `kilobot { ... }` settings become a [`Setup`]; the behaviour becomes the agent program
//! shared with the points back-end ([`crate::lower::agents`]).
//! May import: foundation, front end, `ir`, `check`, `lower`, this back-end.

use super::motion::Drive;
use super::setup::*;
use super::world::{PACKING_RADIUS, Physics, Wall};
use crate::ast::{self, MotionSpec, Placement as AstPlacement};
use crate::diagnostic::Diagnostic;
use crate::ir::Plan;
use crate::ir::catalogue::{self, kilobot::SETTINGS};
use crate::lower::Lowerer;
use crate::lower::agents::{
    arena_side, at_least, positive, program, random_sites_fit, robot_count, settings_table,
    site_events, sites, track_every,
};
use crate::span::Span;
use crate::units::TICK_RATE;

pub fn build(lw: &mut Lowerer, plan: &Plan) -> Option<Setup> {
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
    let width = arena_side(lw, width, "the arena width");
    let height = arena_side(lw, height, "the arena height");
    let settings = settings(lw);
    let sites = sites(lw);
    let site_events = site_events(lw, &sites);
    let mut program = program(lw, plan, &sites);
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
    let track_every = match w.track.clone() {
        Some(e) => Some(track_every(lw, &e, plan.horizon, robots)?),
        None => None,
    };
    let get = |name: &str| settings[SETTINGS.iter().position(|s| s.name == name).unwrap()];
    let env = super::lower_env::build(
        lw,
        &super::lower_env::Inputs {
            width,
            height,
            sites: &sites,
            program: program.as_ref(),
            walls: &walls,
            setting: &get,
        },
    )?;
    if let (Some(every), Some(e)) = (track_every, &w.track) {
        tracked_fields_fit(lw, &env, (width, height), (every, plan.horizon), e)?;
    }
    // The world's conditions (`deposit ... while`, `paths by`) read inputs over the same
    // slots as the program, the ones only they read after the program's.
    let sensors = sensors(lw)?;
    if let Some(p) = program.as_mut() {
        p.inputs = lw.inputs.iter().map(|(n, _)| n.clone()).collect();
    }
    let mut motion = motion;
    if get("rand_soft") == 1.0 {
        let given = w.settings_of("kilobot");
        let at = given
            .iter()
            .rev()
            .find(|a| a.name.node == "rand_soft")
            .map_or(exp_span, |a| a.name.span.to(a.value.span));
        rand_soft_durations(lw, &mut motion, at)?;
    }
    let box_area = match &placement {
        Placement::Uniform { margin } => Some((
            (width - 2.0 * margin) * (height - 2.0 * margin),
            format!("a {width} m x {height} m arena with a {margin} m margin"),
        )),
        Placement::Within { x, y } => Some((
            (x.1.min(width) - x.0.max(0.0)).max(0.0) * (y.1.min(height) - y.0.max(0.0)).max(0.0),
            format!("the box ({}, {}) to ({}, {}) m", x.0, y.0, x.1, y.1),
        )),
        Placement::Rings(_) => None,
    };
    if let Some((usable, place)) = box_area {
        // Random sequential packing of discs jams near 55 % of the area: ask for less.
        let needed = robots as f64 * std::f64::consts::PI * PACKING_RADIUS.powi(2);
        if usable <= 0.0 || needed > 0.4 * usable {
            let d = Diagnostic::error("SW017", format!("{robots} robots do not fit in {place}"))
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
        physics: Physics::from_settings(get),
        drive: Drive::from_settings(get),
        noise: Noise::from_settings(get),
        ir_range: get("ir_range"),
        ir_drop: get("ir_drop"),
        ark_message_time: get("ark_message_time"),
        gps_cells: get("gps_cells") as u32,
        probability_quantum: get("probability_quantum"),
        sites,
        site_events,
        program,
        sensors,
        track_every,
        walls,
        rotate_sites,
        env,
    })
}

/// The most coarse field cells (one byte each) a tracked run may keep: 64 MB, two hours
/// of a thesis-sized field tracked every second (26 MB) with room to spare.
pub const MAX_TRACKED_FIELD_CELLS: f64 = 64_000_000.0;

/// Tracking `every` s up to `horizon` keeps each field's coarse grid at every point: at
/// most [`MAX_TRACKED_FIELD_CELLS`] in all, or a diagnostic at the tracking interval.
fn tracked_fields_fit(
    lw: &mut Lowerer,
    env: &super::env::EnvSpec,
    (width, height): (f64, f64),
    (every, horizon): (f64, f64),
    at: &crate::ast::Expr,
) -> Option<()> {
    let grids: Vec<_> = env
        .fields
        .iter()
        .map(|f| f.tracked_grid(width, height))
        .collect();
    let per_point: usize = grids.iter().map(|g| g.columns * g.rows).sum();
    let cells = crate::ir::time_grid::most_points(Some(every), horizon) * per_point as f64;
    if cells <= MAX_TRACKED_FIELD_CELLS {
        return Some(());
    }
    let sizes: Vec<String> = grids
        .iter()
        .map(|g| format!("`{}` ({} x {})", g.name, g.columns, g.rows))
        .collect();
    lw.error(
        Diagnostic::error(
            "SW008",
            format!(
                "tracking the fields {} every {every} s up to t = {horizon} s keeps {} cells per run; the limit is {}",
                sizes.join(", "),
                crate::diagnostic::format_count(cells),
                crate::diagnostic::format_count(MAX_TRACKED_FIELD_CELLS)
            ),
        )
        .at(at.span, "too many field cells")
        .help("track less often (a larger `track every`) or stop earlier"),
    );
    None
}

fn walls(lw: &mut Lowerer) -> Option<Vec<Wall>> {
    let specs = lw.model.experiment.world.walls.clone();
    let mut out = Vec::new();
    let mut ok = true;
    for w in &specs {
        let ends = [&w.from.0, &w.from.1, &w.to.0, &w.to.1].map(|e| lw.constant(e, "a wall end"));
        match ends {
            [Some(x0), Some(y0), Some(x1), Some(y1)] if (x1 - x0).hypot(y1 - y0) > 0.0 => {
                out.push(Wall {
                    from: (x0, y0),
                    to: (x1, y1),
                })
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
    } else if outer + PACKING_RADIUS >= width.min(height) / 2.0 {
        // The disc centres lie on the radii, so the discs reach outer + 16.5 mm.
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

/// Every setting's value: the default, or what `kilobot { ... }` gives (range-checked).
fn settings(lw: &mut Lowerer) -> Option<Vec<f64>> {
    settings_table(lw, &catalogue::KILOBOT)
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
        Some(AstPlacement::Within { from, to, span }) => {
            let mut corner = |e: &ast::Expr, what| lw.constant(e, what);
            let (x0, y0) = (
                corner(&from.0, "a placement corner's x")?,
                corner(&from.1, "a placement corner's y")?,
            );
            let (x1, y1) = (
                corner(&to.0, "a placement corner's x")?,
                corner(&to.1, "a placement corner's y")?,
            );
            if x1 <= x0 || y1 <= y0 {
                lw.error(
                    Diagnostic::error(
                        "SW017",
                        format!("the placement box ({x0}, {y0}) to ({x1}, {y1}) m is empty"),
                    )
                    .at(span, "no room to place")
                    .help("write the lower-left corner first: `place uniform in (x0, y0) to (x1, y1)` with x0 < x1, y0 < y1"),
                );
                return None;
            }
            Some(Placement::Within {
                x: (x0, x1),
                y: (y0, y1),
            })
        }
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
                straight: s * TICK_RATE,
                turn_min: lo * TICK_RATE,
                turn_max: hi * TICK_RATE,
                draw: DurationDraw::Uniform,
            })
        }
        Some(MotionSpec::Machine(m)) => super::lower_motion::machine(lw, &m).map(Motion::Machine),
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

/// The sensor behind each input the program reads (every one the checker accepted is a
/// kilobot input today; one another back-end's table added would be reported here).
fn sensors(lw: &mut Lowerer) -> Option<Vec<super::sensors::Sensor>> {
    let mut out = Vec::new();
    for (name, span) in lw.inputs.clone() {
        match super::sensors::Sensor::named(&name) {
            Some(s) => out.push(s),
            None => {
                let names = catalogue::KILOBOT.inputs.iter().map(|i| i.name);
                lw.error(
                    Diagnostic::error(
                        "SW016",
                        format!("the kilobot back-end has no input `{name}`"),
                    )
                    .at(span, "not a kilobot input")
                    .help(format!(
                        "its inputs: {}",
                        names.collect::<Vec<_>>().join(", ")
                    )),
                );
                return None;
            }
        }
    }
    Some(out)
}
