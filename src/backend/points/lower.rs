//! Lowering for the points back-end: the experiment's world entries and `points { ... }`
//! settings become a [`PointsSetup`]; the behaviour becomes the same agent program the
//! kilobot back-end runs (see [`crate::lower::agents`]). Time on this back-end counts steps, one
//! step being 1 s of model time (`10000 steps` = `10000 s`).

use super::setup::PointsSetup;
use crate::diagnostic::Diagnostic;
use crate::ir::Plan;
use crate::ir::catalogue::{self, points::SETTINGS};
use crate::lower::Lowerer;
use crate::lower::agents::{
    arena_side, program, random_sites_fit, robot_count, settings_table, site_events, sites,
    track_every,
};

pub fn build(lw: &mut Lowerer, plan: &Plan) -> Option<PointsSetup> {
    let x = &lw.model.experiment;
    let w = x.world.clone();
    let exp_span = x.span.unwrap_or_default();
    kilobot_only_entries(lw, &w);
    let (width, height) = match &w.arena {
        Some((wd, ht, _)) => (
            arena_side(lw, wd, "the arena width"),
            arena_side(lw, ht, "the arena height"),
        ),
        // DeMaMAS's unit square.
        None => (Some(1.0), Some(1.0)),
    };
    let settings = settings_table(lw, &catalogue::POINTS);
    let sites = sites(lw);
    let site_events = site_events(lw, &sites);
    let program = program(lw, plan, &sites).and_then(|p| without_controller(lw, p, exp_span));
    if program.is_none() && lw.model.behaviours.is_empty() {
        lw.error(
            Diagnostic::error(
                "SW016",
                "the points back-end runs a behaviour, and there is none",
            )
            .at(exp_span, "`backend points` without a behaviour")
            .help("declare a `behaviour { states ...; transition ... }` or use `backend ssa`"),
        );
    }
    let from_states =
        (!lw.model.behaviours.is_empty()).then(|| plan.net.initial.iter().sum::<i64>() as f64);
    let agents = robot_count(lw, from_states);
    let (width, height, settings, site_events, program, agents) =
        (width?, height?, settings?, site_events?, program?, agents?);
    let track_every = match &w.track {
        Some(e) => Some(track_every(lw, e, plan.horizon, agents)?),
        None => None,
    };
    let get = |name: &str| settings[SETTINGS.iter().position(|s| s.name == name).unwrap()];
    let torus = get("torus") == 1.0;
    if random_sites_fit(lw, &sites, (width, height), torus, exp_span).is_some() {
        return None;
    }
    let step_length = get("step_length");
    if step_length >= 0.5 * width.min(height) {
        let given = w.settings_of("points");
        let at = given.iter().find(|a| a.name.node == "step_length");
        lw.error(
            Diagnostic::error(
                "SW008",
                format!(
                    "`step_length` is {step_length} m, too long for a {width} m x {height} m arena"
                ),
            )
            .at(
                at.map_or(exp_span, |a| a.value.span),
                "at least half the arena",
            )
            .help("agents move a small fraction of the arena per step (DeMaMAS: 0.005 of 1)"),
        );
        return None;
    }
    for s in &sites {
        let inside = (0.0..=width).contains(&s.x) && (0.0..=height).contains(&s.y);
        if !s.random && !inside {
            lw.error(
                Diagnostic::error("SW017", format!("site `{}` lies outside the arena", s.name))
                    .at(
                        exp_span,
                        format!("({}, {}) is not in {width} x {height}", s.x, s.y),
                    )
                    .help("place sites inside `arena W by H`"),
            );
            return None;
        }
    }
    Some(PointsSetup {
        width,
        height,
        torus,
        agents,
        step_length,
        straight_steps: get("straight_steps") as u32,
        comm_radius: get("comm_radius"),
        latent_hears_higher_index: get("latent_hears_higher_index") == 1.0,
        sites,
        site_events,
        program,
        track_every,
    })
}

/// Entries that only the kilobot back-end reads are errors here, not silently ignored.
fn kilobot_only_entries(lw: &mut Lowerer, w: &crate::ast::World) {
    let mut found: Vec<(&str, crate::span::Span)> = vec![];
    found.extend(w.place.as_ref().map(|p| ("`place`", p.span())));
    found.extend(w.motion.as_ref().map(|m| ("`motion`", m.span())));
    found.extend(w.walls.first().map(|wall| ("`wall`", wall.span)));
    found.extend(w.rotate.as_ref().map(|r| ("`rotate sites`", r.0.span)));
    if found.is_empty() {
        return;
    }
    let names: Vec<&str> = found.iter().map(|(n, _)| *n).collect();
    let mut d = Diagnostic::error(
        "SW017",
        format!(
            "{} {} only to the kilobot back-end",
            names.join(", "),
            if found.len() == 1 { "applies" } else { "apply" }
        ),
    );
    for (name, span) in &found {
        d = d.at(
            *span,
            format!("{name} is a kilobot entry; this experiment runs on `points`"),
        );
    }
    lw.error(
        d.help("points move by `points { step_length = ..., straight_steps = ... }` and start uniformly placed; remove the kilobot entries or run `--backend kilobot`"),
    );
}

/// Point agents have no motors, no inputs and no control step apart from their decision
/// step: a program that needs them is an error here (`backend kilobot` runs it).
fn without_controller(
    lw: &mut Lowerer,
    p: crate::ir::program::Program,
    experiment: crate::span::Span,
) -> Option<crate::ir::program::Program> {
    let Some((what, span)) = p.controller_feature() else {
        return Some(p);
    };
    // An input is blamed where it is first read: the program keeps only its name.
    let span = span.or_else(|| {
        let first = lw.inputs.first().filter(|_| !p.inputs.is_empty());
        first.map(|(_, at)| *at)
    });
    lw.error(
        Diagnostic::error("SW016", format!("the points back-end cannot run {what}"))
            .at(span.unwrap_or(experiment), "needs a robot controller")
            .help("point agents have no motors, sensors or control step: use `backend kilobot`"),
    );
    None
}
