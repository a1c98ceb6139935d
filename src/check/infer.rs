//! Type and unit inference. Every expression is checked in the context it appears in (a
//! rate must be per-time or plain, an initial count constant and plain, a stop condition a
//! truth value, ...). User functions are checked at each call with the argument types.

mod expect;
pub use expect::subtracted as subtracted_expectation;
mod plot;
mod world_parts;

use super::model::*;
use super::suggest;
use crate::ast::{BinaryOp, Binders, Expr, ExprKind, RateLaw, SweepValues, UnaryOp};
use crate::diagnostic::Diagnostic;
use crate::ir::builtin::{self as builtins, Builtin, UnitRule};
use crate::span::Span;
use crate::units::Dim;
use std::collections::BTreeSet;

/// What is known of an expression: its type, whether it reads the state or the clock, and
/// whether it is a bare `0` (which fits any unit).
#[derive(Clone, Copy, Debug)]
pub struct Info {
    pub ty: Ty,
    pub species: bool,
    pub time: bool,
    /// Reads a robot's memory (`memory x = ...`).
    pub memory: bool,
    /// Reads a robot's input (a back-end's per-robot value, e.g. `site`).
    pub input: bool,
    zero: bool,
}

impl Info {
    fn num(dim: Dim) -> Info {
        Info {
            ty: Ty::Num(dim),
            species: false,
            time: false,
            memory: false,
            input: false,
            zero: false,
        }
    }
    fn join(self, other: Info, ty: Ty) -> Info {
        Info {
            ty,
            species: self.species || other.species,
            time: self.time || other.time,
            memory: self.memory || other.memory,
            input: self.input || other.input,
            zero: false,
        }
    }
}

/// What a context requires.
#[derive(Clone, Copy)]
enum Want {
    Bool,
    Num(Dim),
    /// A rate: per time, or a plain number meaning per unit of model time.
    Rate,
    AnyNum,
}

/// What inference found besides its diagnostics.
pub struct Inferred {
    /// The global names used (for the unused-definition lints).
    pub used: BTreeSet<String>,
    /// Each back-end input read, with the first place it is read (for the lints on inputs
    /// whose world part is missing).
    pub inputs_read: Vec<(String, Span)>,
    /// Each parameter's dimension.
    pub dims: Vec<Dim>,
}

/// What inference found, and its diagnostics.
pub fn infer_model(m: &Model) -> (Inferred, Vec<Diagnostic>) {
    let mut inferer = Inferer::new(m);
    inferer.run();
    let dims = (0..m.params.len()).map(|i| inferer.param_dim(i)).collect();
    let found = Inferred {
        used: inferer.used,
        inputs_read: inferer.inputs_read,
        dims,
    };
    (found, inferer.errors)
}

struct Inferer<'a> {
    m: &'a Model,
    errors: Vec<Diagnostic>,
    used: BTreeSet<String>,
    inputs_read: Vec<(String, Span)>,
    params: Vec<Option<Option<Info>>>,
    lets: Vec<Option<Option<Info>>>,
    observables: Vec<Option<Option<Info>>>,
    memory: Vec<Option<Option<Info>>>,
    in_progress: Vec<String>,
    locals: Vec<(String, Info)>,
}

impl<'a> Inferer<'a> {
    fn new(m: &'a Model) -> Self {
        Inferer {
            m,
            errors: vec![],
            used: BTreeSet::new(),
            inputs_read: Vec::new(),
            params: vec![None; m.params.len()],
            lets: vec![None; m.lets.len()],
            observables: vec![None; m.experiment.observables.len()],
            memory: vec![None; m.memory.len()],
            in_progress: vec![],
            locals: vec![],
        }
    }

    fn run(&mut self) {
        let m = self.m;
        for i in 0..m.params.len() {
            let dim = self.param_dim(i);
            if let Some(o) = &m.params[i].import_override {
                self.constant(o, Want::Num(dim), "a parameter value");
            }
        }
        for i in 0..m.lets.len() {
            self.let_info(i);
        }
        if let Some(s) = &m.size {
            self.constant(s, Want::Num(Dim::NONE), "the system size");
        }
        for s in &m.species {
            self.with_binders(&s.binders, |inferer| {
                inferer.constant(&s.initial, Want::Num(Dim::NONE), "an initial count")
            });
        }
        for r in &m.reactions {
            self.reaction(r);
        }
        for b in &m.behaviours {
            for t in b.transitions.iter().filter(|t| t.is_robot_only()) {
                self.robot_transition(t);
            }
        }
        for ev in &m.events {
            self.constant(&ev.time, Want::Num(Dim::TIME), "the time of a timed change");
            for (target, value) in &ev.assignments {
                if let Some(Symbol::Param(i)) = self.m.symbols.get(&target.name.node).copied()
                    && target.indices.is_empty()
                {
                    // A parameter changes: the new value is a constant of the same unit.
                    self.used.insert(target.name.node.clone());
                    let want = match self.param(i).map(|p| p.ty) {
                        Some(Ty::Num(d)) => Want::Num(d),
                        _ => Want::AnyNum,
                    };
                    let what = format!("the new value of `{}`", target.name.node);
                    self.constant(value, want, &what);
                    continue;
                }
                self.species_target(target);
                self.expect(value, Want::Num(Dim::NONE), "a species count");
            }
        }
        self.experiment();
    }

    fn reaction(&mut self, r: &crate::ast::Reaction) {
        self.with_binders(&r.binders, |inferer| {
            for term in r.reactants.iter().chain(&r.products) {
                inferer.species_target(&term.species);
                if let Some(c) = &term.coefficient {
                    inferer.constant(c, Want::Num(Dim::NONE), "a stoichiometric coefficient");
                }
            }
            match &r.law {
                RateLaw::MassAction(e) => inferer.expect(e, Want::Rate, "a rate constant"),
                RateLaw::Propensity(e) => inferer.expect(e, Want::Rate, "a propensity"),
            };
        });
    }

    /// A transition only robots run (not a reaction): its trigger, condition and
    /// probability (or rate) over the robot's values.
    fn robot_transition(&mut self, t: &crate::ast::Transition) {
        use crate::ast::Trigger;
        let sender = match &t.trigger {
            Some(Trigger::Message(s)) => Some(s),
            _ => None,
        };
        for end in [&t.from, &t.to].into_iter().chain(sender) {
            if matches!(self.m.symbols.get(&end.name.node), Some(Symbol::Species(_))) {
                self.used.insert(end.name.node.clone());
            }
        }
        self.with_binders(&t.binders, |inferer| {
            for end in [&t.from, &t.to] {
                for ix in &end.indices {
                    inferer.index_expr(ix);
                }
            }
            match &t.trigger {
                Some(Trigger::Discovery(e)) => {
                    inferer.constant(e, Want::Num(Dim::NONE), "a discovered option's index");
                }
                Some(Trigger::Message(sender)) => {
                    sender.indices.iter().for_each(|ix| inferer.index_expr(ix));
                }
                _ => {}
            }
            if let Some(w) = &t.robot.when {
                inferer.expect(w, Want::Bool, "a transition's condition");
            }
            match (&t.robot.probability, &t.law) {
                (Some(p), _) => {
                    inferer.expect(p, Want::Num(Dim::NONE), "a transition's probability");
                }
                (None, RateLaw::MassAction(e)) => {
                    inferer.expect(e, Want::Rate, "a rate constant");
                }
                (None, RateLaw::Propensity(e)) => {
                    inferer.expect(e, Want::Rate, "a propensity");
                }
            }
        });
    }

    /// `entry S: ...` / `while S: ...`: the state, and each action's values over the
    /// robot's context (durations are times, conditions truth values, angles plain).
    fn state_actions(&mut self, sa: &crate::ast::StateActions) {
        use crate::ast::{Action, ActionEnd, Duration, Move};
        self.with_binders(&sa.binders, |inferer| {
            inferer.species_target(&sa.state);
            for a in &sa.actions {
                match a {
                    // An action's channels may read the robot's context (`led rgb(led_red,
                    // led_green, led_blue)` keeps the colour the ARK saw).
                    Action::Led(crate::ast::LedColour::Rgb(ch), _) => {
                        for c in ch.iter() {
                            inferer.expect(c, Want::Num(Dim::NONE), "an LED channel");
                        }
                    }
                    Action::Led(..) => {}
                    Action::Set(name, value) => inferer.memory_set(name, value),
                    Action::Go(state) => inferer.species_target(state),
                    Action::Motion(m) => {
                        if let Move::Toward(angle) = &m.motion {
                            inferer.expect(angle, Want::Num(Dim::NONE), "an angle (radians)");
                        }
                        match &m.end {
                            ActionEnd::Open => {}
                            ActionEnd::Until(c) => {
                                inferer.expect(c, Want::Bool, "an action's end condition");
                            }
                            ActionEnd::For(Duration::Fixed(d)) => {
                                inferer.expect(d, Want::Num(Dim::TIME), "an action's duration");
                            }
                            ActionEnd::For(Duration::Uniform(lo, hi)) => {
                                inferer.constant(
                                    lo,
                                    Want::Num(Dim::TIME),
                                    "an action's shortest duration",
                                );
                                inferer.constant(
                                    hi,
                                    Want::Num(Dim::TIME),
                                    "an action's longest duration",
                                );
                            }
                        }
                    }
                }
            }
        });
    }

    fn experiment(&mut self) {
        let x = &self.m.experiment;
        if let Some(e) = &x.replicates {
            self.constant(e, Want::Num(Dim::NONE), "the number of replicates");
        }
        if let Some(e) = &x.seed {
            self.constant(e, Want::Num(Dim::NONE), "the seed");
        }
        if let Some(e) = &x.sample_every {
            self.constant(e, Want::Num(Dim::TIME), "the sampling interval");
        }
        if let Some(e) = &x.times_from {
            self.constant(e, Want::Num(Dim::TIME), "the origin of reported times");
        }
        if let Some(b) = &x.backend
            && let Some(d) = crate::ir::catalogue::lookup(&b.node, b.span).err()
        {
            self.errors.push(d);
        }
        self.world(&x.world);
        for b in &self.m.behaviours {
            if let Some(r) = &b.robot {
                self.robot_block(b, r);
            }
        }
        self.stop_has_time_limit();
        if let Some(e) = &x.stop {
            self.expect(e, Want::Bool, "a stop condition");
        }
        for k in 0..x.observables.len() {
            self.observable(k);
        }
        for o in &x.outcomes {
            if let Some(w) = &o.when {
                self.expect(w, Want::Bool, "an outcome condition");
            }
        }
        for e in &x.expectations {
            self.expectation(e);
        }
        for r in &x.test_runs {
            self.test_run(r);
        }
        for p in &x.plots {
            self.plot(p);
        }
        for (k, s) in x.sweeps.iter().enumerate() {
            if let Some(first) = x.sweeps[..k].iter().find(|f| f.name.node == s.name.node) {
                self.errors.push(
                    Diagnostic::error("SW002", format!("`{}` is swept twice", s.name.node))
                        .at(s.name.span, "second sweep")
                        .at(first.name.span, "first sweep here")
                        .help("give all its values in one sweep"),
                );
            }
            self.sweep(s);
        }
    }

    /// The robot world's entries: all constants, with the units their meaning needs.
    fn world(&mut self, w: &crate::ast::World) {
        use crate::ast::{MotionSpec, Placement};
        let length = Want::Num(Dim::LENGTH);
        let time = Want::Num(Dim::TIME);
        if let Some((width, height, _)) = &w.arena {
            self.constant(width, length, "the arena width");
            self.constant(height, length, "the arena height");
        }
        if let Some(n) = &w.robots {
            self.constant(n, Want::Num(Dim::NONE), "the number of robots");
        }
        if let Some(e) = &w.track {
            self.constant(e, time, "the tracking interval");
        }
        if let Some((centre_x, centre_y, k)) = &w.rotate {
            self.constant(centre_x, length, "the rotation centre's x");
            self.constant(centre_y, length, "the rotation centre's y");
            self.constant(k, Want::Num(Dim::NONE), "the number of rotation steps");
        }
        for wall in &w.walls {
            for (x, y) in [&wall.from, &wall.to] {
                self.constant(x, length, "a wall end's x");
                self.constant(y, length, "a wall end's y");
            }
        }
        match &w.place {
            Some(Placement::Uniform {
                margin: Some(m), ..
            }) => {
                self.constant(m, length, "the placement margin");
            }
            Some(Placement::Within { from, to, .. }) => {
                for (x, y) in [&**from, &**to] {
                    self.constant(x, length, "a placement corner's x");
                    self.constant(y, length, "a placement corner's y");
                }
            }
            Some(Placement::Rings { counts, radius, .. }) => {
                for c in counts {
                    self.constant(c, Want::Num(Dim::NONE), "the robots on a ring");
                }
                self.constant(radius, length, "the inner ring radius");
            }
            _ => {}
        }
        if let Some(MotionSpec::RandomWalk(walk)) = &w.motion {
            let crate::ast::RandomWalkSpec {
                straight,
                turn_min,
                turn_max,
                ..
            } = walk.as_ref();
            self.constant(straight, time, "the straight-walk duration");
            self.constant(turn_min, time, "the shortest turn");
            self.constant(turn_max, time, "the longest turn");
        }
        if let Some(MotionSpec::Machine(m)) = &w.motion {
            for st in &m.states {
                match &st.then {
                    Some((crate::ast::Duration::Fixed(d), _)) => {
                        self.constant(d, time, "a motion state's duration");
                    }
                    Some((crate::ast::Duration::Uniform(lo, hi), _)) => {
                        self.constant(lo, time, "a motion state's shortest duration");
                        self.constant(hi, time, "a motion state's longest duration");
                    }
                    None => {}
                }
            }
            for wh in &m.whens {
                self.with_binders(&wh.binders, |inferer| inferer.species_target(&wh.state));
            }
        }
        for site in &w.sites {
            self.with_binders(&site.binders, |inferer| {
                match (&site.at, &site.about) {
                    (Some((d, a)), Some(_)) => {
                        inferer.constant(d, length, "a site's distance from another");
                        inferer.constant(a, Want::Num(Dim::NONE), "a site's angle (`45 deg`)");
                    }
                    (Some((x, y)), None) => {
                        inferer.constant(x, length, "a site's x position");
                        inferer.constant(y, length, "a site's y position");
                    }
                    (None, _) => {}
                }
                match &site.shape {
                    crate::ast::SiteShape::Radius(r) => {
                        inferer.constant(r, length, "a site's radius");
                    }
                    crate::ast::SiteShape::Size(w, h) => {
                        inferer.constant(w, length, "a site's width");
                        inferer.constant(h, length, "a site's height");
                    }
                }
                inferer.constant(&site.quality, Want::AnyNum, "a site's quality");
            });
        }
        for c in &w.changes {
            self.site_change(w, c);
        }
        for block in &w.settings {
            self.settings_block(block);
        }
        self.world_parts(w);
    }

    /// `at T: option[1] appears, ...`: a time, sites that exist, constant qualities.
    fn site_change(&mut self, w: &crate::ast::World, c: &crate::ast::SiteChange) {
        use crate::ast::SiteChangeKind as K;
        self.constant(&c.time, Want::Num(Dim::TIME), "the time of a change");
        let refs: Vec<&crate::ast::SpeciesRef> = match &c.kind {
            K::Appears(r) | K::Disappears(r) => vec![r],
            K::Quality(r, q) => {
                self.constant(q, Want::AnyNum, "a site's new quality");
                vec![r]
            }
            K::Swap(a, b) => vec![a, b],
        };
        for r in refs {
            if !w.sites.iter().any(|s| s.name.node == r.name.node) {
                let names = w.sites.iter().map(|s| s.name.node.as_str());
                let mut d = Diagnostic::error(
                    "SW017",
                    format!("`{}` is not a site of this experiment", r.name.node),
                )
                .at(r.name.span, "unknown site");
                d = match suggest(&r.name.node, names) {
                    Some(s) => d.help(format!("did you mean `{s}`?")),
                    None => d.help(
                        "declare it with `site name[i in 1..n] at (x, y) radius r quality q`",
                    ),
                };
                self.errors.push(d);
            }
            for e in &r.indices {
                self.constant(e, Want::Num(Dim::NONE), "a site index");
            }
        }
    }

    /// `NAME { ... }`: a back-end of the catalogue, and known keys, each with its unit. A
    /// block for another back-end than the one that runs is checked the same way and
    /// ignored by the run, so one file carries the settings of several back-ends.
    fn settings_block(&mut self, block: &crate::ast::SettingsBlock) {
        use crate::ir::catalogue;
        let Some(backend) = catalogue::find(&block.name.node) else {
            let names = catalogue::CATALOGUE
                .iter()
                .filter(|b| !b.settings.is_empty());
            let mut d = Diagnostic::error(
                "SW017",
                format!(
                    "`{} {{ ... }}` is not a back-end's settings block",
                    block.name.node
                ),
            )
            .at(block.name.span, "not a back-end");
            let listed = names.clone().map(|b| format!("`{} {{ ... }}`", b.name));
            d = match suggest(&block.name.node, names.map(|b| b.name)) {
                Some(s) => d.help(format!("did you mean `{s} {{ ... }}`?")),
                None => d.help(format!(
                    "settings blocks: {}",
                    listed.collect::<Vec<_>>().join(", ")
                )),
            };
            self.errors.push(d);
            return;
        };
        for a in &block.entries {
            match backend.setting(&a.name.node) {
                Some(s) => {
                    self.constant(&a.value, Want::Num(s.dim), s.what);
                }
                None => self.errors.push(unknown_setting(backend, a)),
            }
        }
    }

    fn robot_block(&mut self, b: &crate::ast::Behaviour, r: &crate::ast::RobotBlock) {
        let time = Want::Num(Dim::TIME);
        if let Some(e) = &r.update {
            self.constant(e, time, "the update period");
        }
        if let Some(e) = &r.broadcast {
            self.constant(e, time, "the broadcast period");
        }
        if let Some(e) = &r.scale {
            self.constant(e, Want::AnyNum, "the probability scale");
        }
        if let Some(e) = &r.quantise_when {
            self.constant(e, Want::Bool, "the condition of `quantise percent`");
        }
        if let Some(est) = &r.estimate {
            self.used.insert(est.name.node.clone());
            match self.m.symbols.get(&est.name.node) {
                Some(Symbol::Let(_)) => {}
                _ => self.errors.push(
                    Diagnostic::error(
                        "SW016",
                        format!(
                            "`{}` is not a `let` family, so robots cannot estimate it",
                            est.name.node
                        ),
                    )
                    .at(est.name.span, "not a let")
                    .help("name the quality family the rates read, e.g. `let v[i in 1..n] = ...`"),
                ),
            }
            self.constant(&est.noise, Want::AnyNum, "the estimate's noise");
            self.constant(&est.low, Want::AnyNum, "the estimate's lower bound");
            self.constant(&est.high, Want::AnyNum, "the estimate's upper bound");
            if let Some(s) = &est.step {
                self.constant(s, Want::AnyNum, "the estimate's step");
            }
        }
        for mem in &r.memory {
            if let Some(Symbol::Memory(k)) = self.m.symbols.get(&mem.name.node).copied() {
                self.memory_info(k);
            }
        }
        for a in &r.after {
            match &a.action {
                Some(crate::ast::AfterAction::GoAway(d)) => {
                    self.constant(d, Want::Num(Dim::LENGTH), "the go-away distance");
                }
                Some(crate::ast::AfterAction::GoTo(x, y)) => {
                    self.constant(x, Want::Num(Dim::LENGTH), "the goal's x");
                    self.constant(y, Want::Num(Dim::LENGTH), "the goal's y");
                }
                Some(crate::ast::AfterAction::Resample) | None => {}
            }
            // The transition's index variables are in scope (`set chosen = i`).
            let binders = b
                .transitions
                .iter()
                .find(|t| t.name.node == a.transition.node)
                .map(|t| t.binders.clone())
                .unwrap_or_default();
            self.with_binders(&binders, |inferer| {
                for (name, value) in &a.sets {
                    inferer.memory_set(name, value);
                }
            });
        }
        for sh in &r.share {
            self.with_binders(&sh.binders, |inferer| {
                inferer.species_target(&sh.state);
                inferer.expect(&sh.probability, Want::Num(Dim::NONE), "a share probability");
            });
        }
        for sa in &r.actions {
            self.state_actions(sa);
        }
        for led in &r.leds {
            self.with_binders(&led.binders, |inferer| {
                inferer.species_target(&led.state);
                if let crate::ast::LedColour::Rgb(ch) = &led.colour {
                    for c in ch.iter() {
                        inferer.constant(c, Want::Num(Dim::NONE), "an LED channel");
                    }
                }
            });
        }
    }

    /// Every run needs a time limit: a top-level `or t >= T` term of the stop condition.
    fn stop_has_time_limit(&mut self) {
        let x = &self.m.experiment;
        let Some(span) = x.span else { return };
        let Some(stop) = &x.stop else {
            self.errors.push(
                Diagnostic::error("SW009", "the experiment has no stop condition")
                    .at(span, "add `stop when ... or t >= T` here")
                    .help("every run needs a time limit, e.g. `stop when t >= 50 s`"),
            );
            return;
        };
        if !has_time_limit(stop) {
            self.errors.push(
                Diagnostic::error("SW009", "the stop condition sets no time limit")
                    .at(stop.span, "runs might never end")
                    .help("add a limit to the condition, e.g. `... or t >= 10 s`"),
            );
        }
    }

    /// `test replicates N with p = v, ...`: a whole number of runs and constant pins of
    /// parameters, each pinned once, in the parameter's unit.
    fn test_run(&mut self, r: &crate::ast::TestRun) {
        self.constant(
            &r.replicates,
            Want::Num(Dim::NONE),
            "the number of test replicates",
        );
        for (k, pin) in r.pins.iter().enumerate() {
            if let Some(first) = r.pins[..k].iter().find(|p| p.name.node == pin.name.node) {
                self.errors.push(Diagnostic::defined_twice(
                    "SW002",
                    format!("`{}` is pinned twice in one test run", pin.name.node),
                    pin.name.span,
                    first.name.span,
                ));
            }
            let Some(i) = self.m.param_index(&pin.name.node) else {
                let names = self.m.params.iter().map(|p| p.name.node.as_str());
                let mut d = Diagnostic::error(
                    "SW001",
                    format!(
                        "cannot pin `{}` in a test run: it is not a parameter",
                        pin.name.node
                    ),
                )
                .at(pin.name.span, "not a parameter");
                if let Some(sug) = suggest(&pin.name.node, names) {
                    d = d.help(format!("did you mean `{sug}`?"));
                }
                self.errors.push(d);
                continue;
            };
            let dim = self.param_dim(i);
            self.constant(&pin.value, Want::Num(dim), "a pinned value");
        }
    }

    fn sweep(&mut self, s: &crate::ast::Sweep) {
        let Some(i) = self.m.param_index(&s.name.node) else {
            let names = self.m.params.iter().map(|p| p.name.node.as_str());
            let mut d = Diagnostic::error(
                "SW001",
                format!("cannot sweep `{}`: it is not a parameter", s.name.node),
            )
            .at(s.name.span, "not a parameter");
            if let Some(sug) = suggest(&s.name.node, names) {
                d = d.help(format!("did you mean `{sug}`?"));
            }
            self.errors.push(d);
            return;
        };
        let dim = self.param_dim(i);
        let what = "a swept value";
        match &s.values {
            SweepValues::List(vs) => vs.iter().for_each(|v| {
                self.constant(v, Want::Num(dim), what);
            }),
            SweepValues::Range { from, to, step } => {
                for v in [from, to, step] {
                    self.constant(v, Want::Num(dim), what);
                }
            }
        }
    }

    // ---- globals, memoised ----------------------------------------------------------------

    fn enter(&mut self, name: &str, span: Span) -> bool {
        if self.in_progress.iter().any(|n| n == name) {
            let chain = self.in_progress.join(" -> ");
            self.errors.push(
                Diagnostic::error("SW014", format!("`{name}` is defined in terms of itself"))
                    .at(span, "used here")
                    .help(format!("definition chain: {chain} -> {name}")),
            );
            return false;
        }
        self.in_progress.push(name.to_string());
        true
    }

    fn param(&mut self, i: usize) -> Option<Info> {
        if let Some(done) = self.params[i] {
            return done;
        }
        let p = &self.m.params[i];
        if !self.enter(&p.name.node, p.name.span) {
            return None;
        }
        let info = self.scoped(vec![], |inferer| {
            inferer.constant(&p.default, Want::AnyNum, "a parameter default")
        });
        self.in_progress.pop();
        let info = info.map(|i| Info { zero: false, ..i });
        self.params[i] = Some(info);
        info
    }

    fn param_dim(&mut self, i: usize) -> Dim {
        match self.param(i) {
            Some(Info { ty: Ty::Num(d), .. }) => d,
            _ => Dim::NONE,
        }
    }

    /// Run `f` with exactly `locals` in scope (a definition sees its own arguments, not
    /// the caller's index variables), then restore the caller's.
    fn scoped<T>(&mut self, locals: Vec<(String, Info)>, f: impl FnOnce(&mut Self) -> T) -> T {
        let saved = std::mem::replace(&mut self.locals, locals);
        let out = f(self);
        self.locals = saved;
        out
    }

    fn let_info(&mut self, i: usize) -> Option<Info> {
        if let Some(done) = self.lets[i] {
            return done;
        }
        let l = &self.m.lets[i];
        if !self.enter(&l.name.node, l.name.span) {
            return None;
        }
        let info = self.scoped(vec![], |inferer| {
            inferer.with_binders(&l.binders, |inferer| inferer.infer(&l.value))
        });
        self.in_progress.pop();
        self.lets[i] = Some(info);
        info
    }

    fn observable(&mut self, k: usize) -> Option<Info> {
        if let Some(done) = self.observables[k] {
            return done;
        }
        let o = &self.m.experiment.observables[k];
        if !self.enter(&o.name.node, o.name.span) {
            return None;
        }
        let info = self.expect(&o.value, Want::AnyNum, "an observable");
        self.in_progress.pop();
        self.observables[k] = Some(info);
        info
    }

    /// A memory reads as its initial value's type (a constant).
    fn memory_info(&mut self, k: usize) -> Option<Info> {
        if let Some(done) = self.memory[k] {
            return done;
        }
        let mem = &self.m.memory[k];
        if !self.enter(&mem.name.node, mem.name.span) {
            return None;
        }
        let info = self.scoped(vec![], |inferer| {
            inferer.constant(&mem.initial, Want::AnyNum, "a memory's initial value")
        });
        self.in_progress.pop();
        let info = info.map(|i| Info {
            memory: true,
            zero: false,
            ..i
        });
        self.memory[k] = Some(info);
        info
    }

    /// `after T set x = value`: `x` must be a robot memory, the value of its unit.
    fn memory_set(&mut self, name: &crate::ast::Ident, value: &Expr) {
        let Some(Symbol::Memory(k)) = self.m.symbols.get(&name.node).copied() else {
            let mut d =
                Diagnostic::error("SW016", format!("`{}` is not a robot memory", name.node))
                    .at(name.span, "not declared with `memory`");
            let names = self.m.memory.iter().map(|m| m.name.node.as_str());
            d = match suggest(&name.node, names) {
                Some(s) => d.help(format!("did you mean `{s}`?")),
                None => d.help(format!(
                    "declare it in the robot block, e.g. `memory {} = 0`",
                    name.node
                )),
            };
            self.errors.push(d);
            self.infer(value);
            return;
        };
        self.used.insert(name.node.clone());
        let Some(Info {
            ty: Ty::Num(dim), ..
        }) = self.memory_info(k)
        else {
            return;
        };
        let what = format!("the new value of `{}`", name.node);
        self.expect(value, Want::Num(dim), &what);
    }

    // ---- contexts -------------------------------------------------------------------------

    fn with_binders<T>(&mut self, b: &Binders, f: impl FnOnce(&mut Self) -> T) -> T {
        let depth = self.locals.len();
        for v in &b.vars {
            self.constant(&v.lo, Want::Num(Dim::NONE), "an index bound");
            self.constant(&v.hi, Want::Num(Dim::NONE), "an index bound");
            self.locals
                .push((v.name.node.clone(), Info::num(Dim::NONE)));
        }
        if let Some(g) = &b.guard {
            self.constant(g, Want::Bool, "an index guard");
        }
        let out = f(self);
        self.locals.truncate(depth);
        out
    }

    /// Check `e` against `want`, in a context that may read the state and the clock.
    fn expect(&mut self, e: &Expr, want: Want, what: &str) -> Option<Info> {
        let info = self.infer(e)?;
        self.fits(e, info, want, what).then_some(info)
    }

    /// As [`Self::expect`], for contexts evaluated once per condition (no species, no `t`).
    fn constant(&mut self, e: &Expr, want: Want, what: &str) -> Option<Info> {
        let info = self.expect(e, want, what)?;
        if info.species || info.time || info.memory || info.input {
            let reads = if info.species {
                "species counts"
            } else if info.memory {
                "a robot's memory"
            } else if info.input {
                "a robot's input"
            } else {
                "the time `t`"
            };
            self.errors.push(
                Diagnostic::error(
                    "SW006",
                    format!("{what} must be a constant, but this reads {reads}"),
                )
                .at(e.span, "not constant")
                .help("constants may use parameters, `let` values and index variables only"),
            );
            return None;
        }
        Some(info)
    }

    fn fits(&mut self, e: &Expr, info: Info, want: Want, what: &str) -> bool {
        let ok = match (want, info.ty) {
            (Want::Bool, Ty::Bool) => true,
            (Want::AnyNum, Ty::Num(_)) => true,
            (Want::Num(d), Ty::Num(have)) => have == d || info.zero,
            (Want::Rate, Ty::Num(have)) => have == Dim::RATE || have.is_none(),
            _ => false,
        };
        if !ok {
            let expected = match want {
                Want::Bool => "a truth value".to_string(),
                Want::Num(d) => Ty::Num(d).to_string(),
                Want::Rate => "a rate (per time, e.g. `0.5 /s`, or a plain number)".to_string(),
                Want::AnyNum => "a number".to_string(),
            };
            let code = if matches!((want, info.ty), (Want::Num(_) | Want::Rate, Ty::Num(_))) {
                "SW005"
            } else {
                "SW004"
            };
            self.errors.push(
                Diagnostic::error(
                    code,
                    format!("{what} must be {expected}, but this is {}", info.ty),
                )
                .at(e.span, format!("this is {}", info.ty)),
            );
        }
        ok
    }

    fn species_target(&mut self, r: &crate::ast::SpeciesRef) {
        match self.m.symbols.get(&r.name.node) {
            Some(Symbol::Species(i)) => {
                self.used.insert(r.name.node.clone());
                let arity = self.m.species[*i].binders.vars.len();
                self.check_arity(&r.name.node, arity, r.indices.len(), r.span, "indices");
                for ix in &r.indices {
                    self.index_expr(ix);
                }
            }
            Some(_) => self.errors.push(
                Diagnostic::error("SW004", format!("`{}` is not a species", r.name.node)).at(
                    r.name.span,
                    "reactions act on species; timed changes on species and parameters",
                ),
            ),
            None => self.undefined(&r.name.node, r.name.span, true),
        }
    }

    fn check_arity(&mut self, name: &str, want: usize, got: usize, span: Span, what: &str) -> bool {
        if want != got {
            // `what` is a plural ("arguments", "indices"); one of them reads singular.
            let what = match (want, what) {
                (1, "arguments") => "argument",
                (1, "indices") => "index",
                _ => what,
            };
            let were = if got == 1 { "was" } else { "were" };
            self.errors.push(
                Diagnostic::error(
                    "SW003",
                    format!("`{name}` takes {want} {what}, but {got} {were} given"),
                )
                .at(span, format!("expected {want} {what}")),
            );
        }
        want == got
    }

    fn index_expr(&mut self, ix: &Expr) {
        self.constant(ix, Want::Num(Dim::NONE), "an index");
    }

    fn undefined(&mut self, name: &str, span: Span, species_only: bool) {
        let globals: Vec<&str> = self
            .m
            .symbols
            .iter()
            .filter(|(_, s)| !species_only || matches!(s, Symbol::Species(_)))
            .map(|(n, _)| n.as_str())
            .chain(self.locals.iter().map(|(n, _)| n.as_str()))
            .collect();
        let mut globals = globals;
        if !species_only {
            for n in crate::ir::catalogue::input_names() {
                globals.push(n);
            }
        }
        let mut d =
            Diagnostic::error("SW001", format!("`{name}` is not defined")).at(span, "unknown name");
        if crate::units::unit(name).is_some() {
            // `rate v[i] / s`: a unit written after an expression, not after a number.
            d = d.help(format!(
                "`{name}` is a unit, and units follow a number: write `1 {name}` (`v[i] / 1 {name}`, `v[i] * 1 {name}`)"
            ));
        } else if let Some(s) = suggest(name, globals.into_iter()) {
            d = d.help(format!("did you mean `{s}`?"));
        }
        self.errors.push(d);
    }

    // ---- expressions ----------------------------------------------------------------------

    fn infer(&mut self, e: &Expr) -> Option<Info> {
        match &e.node {
            ExprKind::Number(v, d) => Some(Info {
                zero: *v == 0.0 && d.is_none(),
                ..Info::num(*d)
            }),
            ExprKind::Bool(_) => Some(Info {
                ty: Ty::Bool,
                ..Info::num(Dim::NONE)
            }),
            ExprKind::Time => Some(Info {
                time: true,
                ..Info::num(Dim::TIME)
            }),
            ExprKind::Name(n) => self.name(n, e.span),
            ExprKind::Index(name, ix) => self.indexed(name, ix, e.span),
            ExprKind::Call(name, args) => self.call(name, args, e.span),
            ExprKind::Unary(op, a) => self.unary(*op, a),
            ExprKind::Binary(op, a, b) => self.binary(*op, a, b),
            ExprKind::If(c, a, b) => self.if_expr(c, a, b),
        }
    }

    fn name(&mut self, n: &str, span: Span) -> Option<Info> {
        if let Some((_, info)) = self.locals.iter().rev().find(|(l, _)| l == n) {
            return Some(*info);
        }
        let Some(sym) = self.m.symbols.get(n).copied() else {
            // The scenario's own names win; then a back-end's per-robot input.
            if let Some(input) = crate::ir::catalogue::any_input(n) {
                if !self.inputs_read.iter().any(|(name, _)| name == n) {
                    self.inputs_read.push((n.to_string(), span));
                }
                return Some(Info {
                    input: true,
                    ..Info::num(input.dim)
                });
            }
            self.undefined(n, span, false);
            return None;
        };
        self.used.insert(n.to_string());
        match sym {
            Symbol::Param(i) => self.param(i),
            Symbol::Observable(k) => self.observable(k),
            Symbol::Memory(k) => self.memory_info(k),
            Symbol::Let(i) if self.m.lets[i].binders.vars.is_empty() => self.let_info(i),
            Symbol::Species(i) if self.m.species[i].binders.vars.is_empty() => Some(Info {
                species: true,
                ..Info::num(Dim::NONE)
            }),
            Symbol::Let(_) | Symbol::Species(_) => {
                let kind = if matches!(sym, Symbol::Let(_)) {
                    "values"
                } else {
                    "species"
                };
                self.errors.push(
                    Diagnostic::error("SW004", format!("`{n}` is a family of {kind}; pick one with an index, e.g. `{n}[i]`"))
                        .at(span, "needs an index")
                        .help("a whole species family can be used in sum(..), max(..), min(..), argmax(..) and argmin(..)"),
                );
                None
            }
            Symbol::Fn(_) => {
                self.errors.push(
                    Diagnostic::error(
                        "SW004",
                        format!("`{n}` is a function; call it with arguments, e.g. `{n}(i)`"),
                    )
                    .at(span, "function used as a value"),
                );
                None
            }
        }
    }

    fn indexed(&mut self, name: &crate::ast::Ident, ix: &[Expr], span: Span) -> Option<Info> {
        for i in ix {
            self.index_expr(i);
        }
        let Some(sym) = self.m.symbols.get(&name.node).copied() else {
            self.undefined(&name.node, name.span, false);
            return None;
        };
        self.used.insert(name.node.clone());
        match sym {
            Symbol::Let(i) => {
                let arity = self.m.lets[i].binders.vars.len();
                self.check_arity(&name.node, arity, ix.len(), span, "indices")
                    .then_some(())?;
                self.let_info(i)
            }
            Symbol::Species(i) => {
                let arity = self.m.species[i].binders.vars.len();
                self.check_arity(&name.node, arity, ix.len(), span, "indices")
                    .then_some(())?;
                Some(Info {
                    species: true,
                    ..Info::num(Dim::NONE)
                })
            }
            _ => {
                self.errors.push(
                    Diagnostic::error("SW004", format!("`{}` cannot be indexed", name.node))
                        .at(name.span, "only species and `let` families take indices"),
                );
                None
            }
        }
    }

    fn call(&mut self, name: &crate::ast::Ident, args: &[Expr], span: Span) -> Option<Info> {
        if let Some(b) = builtins::lookup(&name.node) {
            return self.builtin(b, name, args, span);
        }
        match self.m.symbols.get(&name.node).copied() {
            Some(Symbol::Fn(i)) => {
                self.used.insert(name.node.clone());
                self.user_call(i, args, span)
            }
            Some(_) => {
                let d = Diagnostic::error("SW004", format!("`{}` is not a function", name.node))
                    .at(name.span, "called here");
                self.errors
                    .push(d.help("use square brackets to index a family: `v[i]`"));
                None
            }
            None => {
                let names = builtins::NAMES
                    .iter()
                    .map(|(n, _)| *n)
                    .chain(self.m.fns.iter().map(|f| f.name.node.as_str()));
                let mut d =
                    Diagnostic::error("SW001", format!("`{}` is not a function", name.node))
                        .at(name.span, "unknown function");
                if let Some(s) = suggest(&name.node, names) {
                    d = d.help(format!("did you mean `{s}`?"));
                }
                self.errors.push(d);
                None
            }
        }
    }

    fn user_call(&mut self, i: usize, args: &[Expr], span: Span) -> Option<Info> {
        let f = &self.m.fns[i];
        let infos: Vec<Option<Info>> = args.iter().map(|a| self.infer(a)).collect();
        if !self.check_arity(&f.name.node, f.params.len(), args.len(), span, "arguments") {
            return None;
        }
        let infos: Option<Vec<Info>> = infos.into_iter().collect();
        let infos = infos?;
        if !self.enter(&f.name.node, span) {
            return None;
        }
        let args = f.params.iter().map(|p| p.node.clone()).zip(infos).collect();
        let out = self.scoped(args, |inferer| inferer.infer(&f.body));
        self.in_progress.pop();
        out
    }

    /// `average(x, W)`: x over the last W, a constant time; the result has x's unit.
    fn average(&mut self, name: &crate::ast::Ident, args: &[Expr], span: Span) -> Option<Info> {
        if args.len() != 2 {
            self.errors.push(
                Diagnostic::error(
                    "SW003",
                    format!("`{}` takes two arguments: average(x, W)", name.node),
                )
                .at(span, format!("{} given", args.len())),
            );
            return None;
        }
        self.constant(&args[1], Want::Num(Dim::TIME), "the averaging window");
        let info = self.infer(&args[0])?;
        self.numeric(&args[0], info).then_some(info)
    }

    fn family_arg(&mut self, arg: &Expr) -> Option<Info> {
        if let ExprKind::Name(n) = &arg.node
            && self.locals.iter().all(|(l, _)| l != n)
            && let Some(Symbol::Species(i)) = self.m.symbols.get(n).copied()
            && !self.m.species[i].binders.vars.is_empty()
        {
            self.used.insert(n.clone());
            return Some(Info {
                species: true,
                ..Info::num(Dim::NONE)
            });
        }
        None
    }

    fn builtin(
        &mut self,
        b: Builtin,
        name: &crate::ast::Ident,
        args: &[Expr],
        span: Span,
    ) -> Option<Info> {
        if b.can_aggregate() && args.len() == 1 {
            if let Some(info) = self.family_arg(&args[0]) {
                return Some(info);
            }
            if matches!(b, Builtin::Sum | Builtin::ArgMax | Builtin::ArgMin) {
                self.errors.push(
                    Diagnostic::error(
                        "SW004",
                        format!(
                            "`{}` takes a species family, e.g. `{}(C)`",
                            name.node, name.node
                        ),
                    )
                    .at(args[0].span, "not a species family"),
                );
                return None;
            }
        }
        if b == Builtin::Average {
            return self.average(name, args, span);
        }
        let infos: Vec<Info> = args
            .iter()
            .map(|a| self.infer(a))
            .collect::<Option<Vec<_>>>()?;
        if !b.accepts(args.len()) {
            let want = b.arity_text();
            self.errors.push(
                Diagnostic::error("SW003", format!("`{}` takes {want}", name.node))
                    .at(span, format!("{} given", args.len())),
            );
            return None;
        }
        let mut acc = infos[0];
        for (k, i) in infos.iter().enumerate() {
            if !self.numeric(&args[k], *i) {
                return None;
            }
            acc = acc.join(*i, acc.ty);
        }
        let dim = |i: &Info| if let Ty::Num(d) = i.ty { d } else { Dim::NONE };
        let out_dim = match b.unit_rule() {
            UnitRule::Plain => {
                self.fits(
                    &args[0],
                    infos[0],
                    Want::Num(Dim::NONE),
                    &format!("the argument of `{}`", name.node),
                )
                .then_some(())?;
                Dim::NONE
            }
            UnitRule::PlainResult => Dim::NONE,
            UnitRule::Same => dim(&infos[0]),
            UnitRule::Root => self.sqrt_dim(&args[0], dim(&infos[0]))?,
            UnitRule::AllSame => self.same_dims(args, &infos)?,
            UnitRule::Special => unreachable!("checked above"),
        };
        Some(Info {
            ty: Ty::Num(out_dim),
            zero: false,
            ..acc
        })
    }

    fn sqrt_dim(&mut self, arg: &Expr, d: Dim) -> Option<Dim> {
        if d.time % 2 != 0 || d.length % 2 != 0 {
            self.errors.push(
                Diagnostic::error("SW005", format!("the square root of {d} has no unit"))
                    .at(arg.span, format!("this is {d}")),
            );
            return None;
        }
        Some(Dim {
            time: d.time / 2,
            length: d.length / 2,
        })
    }

    fn same_dims(&mut self, args: &[Expr], infos: &[Info]) -> Option<Dim> {
        let first = infos
            .iter()
            .find(|i| !i.zero)
            .map(|i| i.ty)
            .unwrap_or(Ty::Num(Dim::NONE));
        let Ty::Num(d) = first else { return None };
        for (a, i) in args.iter().zip(infos) {
            if !i.zero && i.ty != first {
                self.errors.push(
                    Diagnostic::error("SW005", format!("cannot compare {} with {}", i.ty, first))
                        .at(a.span, format!("this is {}", i.ty)),
                );
                return None;
            }
        }
        Some(d)
    }

    fn numeric(&mut self, e: &Expr, i: Info) -> bool {
        if i.ty == Ty::Bool {
            self.errors.push(
                Diagnostic::error("SW004", "expected a number, found a truth value")
                    .at(e.span, "a truth value"),
            );
            return false;
        }
        true
    }

    fn unary(&mut self, op: UnaryOp, a: &Expr) -> Option<Info> {
        let i = self.infer(a)?;
        match op {
            UnaryOp::Neg => self.numeric(a, i).then_some(Info { zero: i.zero, ..i }),
            UnaryOp::Not => self
                .fits(a, i, Want::Bool, "the operand of `not`")
                .then_some(i),
        }
    }

    fn binary(&mut self, op: BinaryOp, a: &Expr, b: &Expr) -> Option<Info> {
        let (ia, ib) = (self.infer(a), self.infer(b));
        let (ia, ib) = (ia?, ib?);
        if op.is_logical() {
            let ok = self.fits(
                a,
                ia,
                Want::Bool,
                &format!("the operand of `{}`", op.symbol()),
            ) & self.fits(
                b,
                ib,
                Want::Bool,
                &format!("the operand of `{}`", op.symbol()),
            );
            return ok.then_some(ia.join(ib, Ty::Bool));
        }
        if !(self.numeric(a, ia) & self.numeric(b, ib)) {
            return None;
        }
        let (Ty::Num(da), Ty::Num(db)) = (ia.ty, ib.ty) else {
            return None;
        };
        let dim = match op {
            BinaryOp::Mul => da.times(db),
            BinaryOp::Div => da.per(db),
            BinaryOp::Pow => self.pow_dim(b, da, db)?,
            _ => {
                if da != db && !ia.zero && !ib.zero {
                    let verb = if op.is_comparison() {
                        "compare"
                    } else {
                        "combine"
                    };
                    let d = Diagnostic::error(
                        "SW005",
                        format!(
                            "cannot {verb} {} with {} using `{}`",
                            ia.ty,
                            ib.ty,
                            op.symbol()
                        ),
                    )
                    .at(a.span, format!("{}", ia.ty))
                    .at(b.span, format!("{}", ib.ty));
                    let d = match self.plain_declaration(a, da, b, db) {
                        Some(decl) => decl.explain(d),
                        None => d.help(unit_help(a, da, b, db)),
                    };
                    self.errors.push(d);
                    return None;
                }
                if ia.zero { db } else { da }
            }
        };
        let ty = if op.is_comparison() {
            Ty::Bool
        } else {
            Ty::Num(dim)
        };
        Some(ia.join(ib, ty))
    }

    fn pow_dim(&mut self, exponent: &Expr, base: Dim, exp_dim: Dim) -> Option<Dim> {
        if !exp_dim.is_none() {
            self.errors.push(
                Diagnostic::error("SW005", "an exponent must be a plain number")
                    .at(exponent.span, format!("this is {exp_dim}")),
            );
            return None;
        }
        if base.is_none() {
            return Some(Dim::NONE);
        }
        match exponent.node {
            ExprKind::Number(k, _) if k.fract() == 0.0 && k.abs() < 8.0 => Some(base.powi(k as i8)),
            _ => {
                self.errors.push(
                    Diagnostic::error(
                        "SW005",
                        format!(
                            "a quantity of {base} can only be raised to a whole-number literal"
                        ),
                    )
                    .at(exponent.span, "not a whole-number literal"),
                );
                None
            }
        }
    }

    fn if_expr(&mut self, c: &Expr, a: &Expr, b: &Expr) -> Option<Info> {
        let ic = self.expect(c, Want::Bool, "the condition of `if`");
        let (ia, ib) = (self.infer(a)?, self.infer(b)?);
        let ic = ic?;
        let ty = if ia.zero { ib.ty } else { ia.ty };
        if ia.ty != ib.ty && !ia.zero && !ib.zero {
            self.errors.push(
                Diagnostic::error(
                    "SW005",
                    format!("the branches of `if` differ: {} and {}", ia.ty, ib.ty),
                )
                .at(a.span, format!("{}", ia.ty))
                .at(b.span, format!("{}", ib.ty)),
            );
            return None;
        }
        Some(ic.join(ia, ty).join(ib, ty))
    }
}

/// A name, declared as a plain number, used beside a quantity with a unit: the fix is at
/// the declaration (`param T_max = 10` compared with `t`), so the report points there too.
struct PlainDeclaration {
    /// `param`, `let` or `memory`.
    keyword: &'static str,
    name: String,
    value: f64,
    span: Span,
    /// The unit the name most likely lacks.
    wanted: Dim,
}

impl PlainDeclaration {
    fn explain(&self, d: Diagnostic) -> Diagnostic {
        let PlainDeclaration {
            keyword,
            name,
            value,
            span,
            wanted,
        } = self;
        let fix = match example_unit(*wanted) {
            Some(u) => format!(", e.g. `{keyword} {name} = {value} {u}`"),
            None => String::new(),
        };
        d.at(
            *span,
            format!("`{name}` is declared here as a plain number"),
        )
        .help(format!(
            "give `{name}` a unit of {wanted} where it is declared{fix}"
        ))
    }
}

/// A unit word of dimension `d`, for examples in helps.
fn example_unit(d: Dim) -> Option<&'static str> {
    [
        ("s", Dim::TIME),
        ("m", Dim::LENGTH),
        ("/s", Dim::NONE.per(Dim::TIME)),
        ("m/s", Dim::LENGTH.per(Dim::TIME)),
    ]
    .into_iter()
    .find(|(_, dim)| *dim == d)
    .map(|(u, _)| u)
}

impl Inferer<'_> {
    /// The declaration to mend when one side of a unit mismatch is a bare name whose
    /// declaration is a plain literal (and the other side has a unit).
    fn plain_declaration(&self, a: &Expr, da: Dim, b: &Expr, db: Dim) -> Option<PlainDeclaration> {
        let (plain, wanted) = match (da.is_none(), db.is_none()) {
            (true, false) => (a, db),
            (false, true) => (b, da),
            _ => return None,
        };
        let ExprKind::Name(n) = &plain.node else {
            return None;
        };
        if self.locals.iter().any(|(l, _)| l == n) {
            return None;
        }
        let (keyword, value) = match self.m.symbols.get(n.as_str())? {
            // A value set by `with { ... }` is reported where it is set.
            Symbol::Param(i) if self.m.params[*i].import_override.is_none() => {
                ("param", &self.m.params[*i].default)
            }
            Symbol::Let(i) if self.m.lets[*i].binders.vars.is_empty() => {
                ("let", &self.m.lets[*i].value)
            }
            Symbol::Memory(k) => ("memory", &self.m.memory[*k].initial),
            _ => return None,
        };
        let ExprKind::Number(v, unit) = value.node else {
            return None;
        };
        unit.is_none().then(|| PlainDeclaration {
            keyword,
            name: n.clone(),
            value: v,
            span: value.span,
            wanted,
        })
    }
}

/// Whether a top-level `or` term of `e` is `t >= T`, `t > T`, `T <= t` or `T < t`.
fn has_time_limit(e: &Expr) -> bool {
    match &e.node {
        ExprKind::Binary(BinaryOp::Or, a, b) => has_time_limit(a) || has_time_limit(b),
        ExprKind::Binary(BinaryOp::Ge | BinaryOp::Gt, a, _) => a.node == ExprKind::Time,
        ExprKind::Binary(BinaryOp::Le | BinaryOp::Lt, _, b) => b.node == ExprKind::Time,
        _ => false,
    }
}

/// What to change when `a` (of unit `da`) and `b` (of `db`) differ: a literal written with
/// a unit beside a plain quantity (`C >= 10 s`) most likely should lose it; a plain
/// number beside a time most likely needs one.
fn unit_help(a: &Expr, da: Dim, b: &Expr, db: Dim) -> String {
    let literal_with_unit =
        |e: &Expr, d: Dim| matches!(e.node, ExprKind::Number(_, u) if !u.is_none() && u == d);
    let (unit_side, plain_side) = match (da.is_none(), db.is_none()) {
        (false, true) => (a, b),
        (true, false) => (b, a),
        _ => return "both sides need the same unit".to_string(),
    };
    let unit = if da.is_none() { db } else { da };
    if literal_with_unit(unit_side, unit) && !matches!(plain_side.node, ExprKind::Number(..)) {
        return "the other side is a plain number (a count or a ratio): write this literal without its unit".to_string();
    }
    if unit == Dim::TIME {
        "give the plain number a time unit, e.g. `10 s`, `5 min` or `2 h`".to_string()
    } else {
        format!("give the plain number a unit of {unit}, or remove the unit from the other side")
    }
}

/// A key that `backend`'s settings table does not have.
fn unknown_setting(
    backend: &crate::ir::catalogue::BackendInfo,
    a: &crate::ast::Assign,
) -> Diagnostic {
    let names = backend.settings.iter().map(|s| s.name);
    let d = Diagnostic::error(
        "SW017",
        format!("`{}` is not a {} setting", a.name.node, backend.name),
    )
    .at(a.name.span, "unknown setting");
    match suggest(&a.name.node, names.clone()) {
        Some(s) => d.help(format!("did you mean `{s}`?")),
        None if backend.settings.is_empty() => {
            d.help(format!("the {} back-end has no settings", backend.name))
        }
        None => d.help(format!(
            "the settings are: {}",
            names.collect::<Vec<_>>().join(", ")
        )),
    }
}
