//! Merging units into one [`Model`]: every definition gets a symbol; duplicates, misplaced
//! experiment blocks and overrides of unknown parameters are reported.

use super::model::*;
use super::suggest;
use crate::ast::{self, Item};
use crate::diagnostic::Diagnostic;
use crate::loader::Unit;
use crate::span::Span;
use crate::units::Dim;

pub fn collect(units: &[Unit]) -> (Model, Vec<Diagnostic>) {
    let mut m = Model::default();
    let mut errors = Vec::new();
    let mut defined_at: std::collections::BTreeMap<String, Span> = Default::default();
    // Modules before the files importing them (reverse load order), so that a scenario
    // redefining a module's name is the one told "second definition".
    let mut worlds = Vec::new();
    for (unit_index, unit) in units.iter().enumerate().rev() {
        for item in &unit.ast.items {
            match item {
                Item::World(w) => worlds.push(&w.world),
                _ => add_item(&mut m, item, unit_index == 0, &mut defined_at, &mut errors),
            }
        }
    }
    for w in worlds {
        merge_world(&mut m.experiment.world, w);
    }
    for unit in units {
        apply_overrides(&mut m, &unit.overrides, &mut errors);
    }
    (m, errors)
}

fn define(
    m: &mut Model,
    name: &ast::Ident,
    sym: Symbol,
    defined_at: &mut std::collections::BTreeMap<String, Span>,
    errors: &mut Vec<Diagnostic>,
) -> bool {
    if let Some(first) = defined_at.get(&name.node) {
        errors.push(
            Diagnostic::defined_twice(
                "SW002",
                format!("`{}` is defined twice", name.node),
                name.span,
                *first,
            )
            .help("every parameter, species, function, observable and robot memory needs its own name"),
        );
        return false;
    }
    if crate::ir::builtin::lookup(&name.node).is_some() {
        errors.push(
            Diagnostic::error(
                "SW002",
                format!(
                    "`{}` is a built-in function and cannot be redefined",
                    name.node
                ),
            )
            .at(name.span, "shadows a built-in"),
        );
        return false;
    }
    defined_at.insert(name.node.clone(), name.span);
    m.symbols.insert(name.node.clone(), sym);
    true
}

fn add_item(
    m: &mut Model,
    item: &Item,
    is_root: bool,
    at: &mut std::collections::BTreeMap<String, Span>,
    errors: &mut Vec<Diagnostic>,
) {
    match item {
        Item::Import(_) => {}
        Item::Param(a) => {
            if define(m, &a.name, Symbol::Param(m.params.len()), at, errors) {
                m.params.push(ParamDef {
                    name: a.name.clone(),
                    default: a.value.clone(),
                    import_override: None,
                    dim: Dim::NONE,
                });
            }
        }
        Item::Let {
            name,
            binders,
            value,
        } => {
            if define(m, name, Symbol::Let(m.lets.len()), at, errors) {
                m.lets.push(LetDef {
                    name: name.clone(),
                    binders: binders.clone(),
                    value: value.clone(),
                });
            }
        }
        Item::Fn { name, params, body } => {
            if define(m, name, Symbol::Fn(m.fns.len()), at, errors) {
                m.fns.push(FnDef {
                    name: name.clone(),
                    params: params.clone(),
                    body: body.clone(),
                });
            }
        }
        Item::Species {
            name,
            binders,
            initial,
        } => {
            if define(m, name, Symbol::Species(m.species.len()), at, errors) {
                m.species.push(SpeciesDef {
                    name: name.clone(),
                    binders: binders.clone(),
                    initial: initial.clone(),
                });
            }
        }
        Item::Size(e) => {
            if let Some(first) = &m.size {
                errors.push(
                    Diagnostic::error("SW002", "the system size is set twice")
                        .at(e.span, "second size")
                        .at(first.span, "first size here"),
                );
            } else {
                m.size = Some(e.clone());
            }
        }
        Item::Reaction(r) => add_reaction(m, r, errors),
        Item::At(ev) => m.events.push(ev.clone()),
        Item::Allow(codes) => {
            for c in codes {
                let known = crate::codes::find(&c.node);
                if known.is_some_and(|k| k.is_lint()) {
                    m.allowed.push(c.clone());
                } else {
                    let checker = known.is_some();
                    errors.push(
                        Diagnostic::error("SW001", format!("`{}` is not a lint rule", c.node))
                            .at(
                                c.span,
                                if checker {
                                    "an error code: errors cannot be allowed"
                                } else {
                                    "unknown code"
                                },
                            )
                            .help("`swarm lint --rules` lists the lint rules"),
                    );
                }
            }
        }
        Item::Behaviour(b) => add_behaviour(m, b, at, errors),
        Item::Experiment(x) => add_experiment(m, x, is_root, at, errors),
        Item::World(_) => {} // merged after every unit is collected
    }
}

/// Merge a `world { ... }` into the experiment's world: the experiment's own single
/// entries win, its lists follow the world's, and a settings block of the same back-end
/// takes the world's keys the experiment does not set. Worlds arrive in reverse load
/// order and each is put before the last, so their lists end up in import order.
fn merge_world(x: &mut ast::World, w: &ast::World) {
    fn first<T: Clone>(own: &mut Option<T>, world: &Option<T>) {
        if own.is_none() {
            own.clone_from(world);
        }
    }
    fn before<T: Clone>(own: &mut Vec<T>, world: &[T]) {
        let mine = std::mem::take(own);
        own.extend(world.iter().cloned());
        own.extend(mine);
    }
    first(&mut x.arena, &w.arena);
    first(&mut x.robots, &w.robots);
    first(&mut x.place, &w.place);
    first(&mut x.motion, &w.motion);
    first(&mut x.track, &w.track);
    first(&mut x.rotate, &w.rotate);
    first(&mut x.items, &w.items);
    before(&mut x.sites, &w.sites);
    before(&mut x.walls, &w.walls);
    before(&mut x.changes, &w.changes);
    before(&mut x.fields, &w.fields);
    before(&mut x.deposits, &w.deposits);
    before(&mut x.boxes, &w.boxes);
    for block in &w.settings {
        match x
            .settings
            .iter_mut()
            .find(|b| b.name.node == block.name.node)
        {
            Some(own) => {
                let set: Vec<String> = own.entries.iter().map(|a| a.name.node.clone()).collect();
                let inherited = block.entries.iter().filter(|a| !set.contains(&a.name.node));
                let mine = std::mem::take(&mut own.entries);
                own.entries = inherited.cloned().chain(mine).collect();
            }
            None => x.settings.push(block.clone()),
        }
    }
}

fn add_behaviour(
    m: &mut Model,
    b: &ast::Behaviour,
    at: &mut std::collections::BTreeMap<String, Span>,
    errors: &mut Vec<Diagnostic>,
) {
    for s in &b.states {
        if define(m, &s.name, Symbol::Species(m.species.len()), at, errors) {
            let zero = ast::Expr::new(ast::ExprKind::Number(0.0, Dim::NONE), s.name.span);
            m.species.push(SpeciesDef {
                name: s.name.clone(),
                binders: s.binders.clone(),
                initial: s.initial.clone().unwrap_or(zero),
            });
        }
    }
    for r in super::behaviour::reactions(b, errors) {
        add_reaction(m, &r, errors);
    }
    if let Some(robot) = &b.robot {
        super::behaviour::check_robot_block(b, robot, errors);
        for mem in &robot.memory {
            if define(m, &mem.name, Symbol::Memory(m.memory.len()), at, errors) {
                m.memory.push(MemoryDef {
                    name: mem.name.clone(),
                    initial: mem.initial.clone(),
                });
            }
        }
    }
    m.behaviours.push(b.clone());
}

fn add_reaction(m: &mut Model, r: &ast::Reaction, errors: &mut Vec<Diagnostic>) {
    if let Some(first) = m.reactions.iter().find(|q| q.name.node == r.name.node) {
        errors.push(Diagnostic::defined_twice(
            "SW002",
            format!("reaction `{}` is defined twice", r.name.node),
            r.name.span,
            first.name.span,
        ));
        return;
    }
    m.reactions.push(r.clone());
}

fn add_experiment(
    m: &mut Model,
    x: &ast::Experiment,
    is_root: bool,
    at: &mut std::collections::BTreeMap<String, Span>,
    errors: &mut Vec<Diagnostic>,
) {
    let span = x.span.expect("parsed experiments have a span");
    if !is_root {
        errors.push(
            Diagnostic::error(
                "SW009",
                "a module imported by another file cannot declare an experiment",
            )
            .at(span, "experiment in a module")
            .help("move the experiment into the scenario that imports this module"),
        );
        return;
    }
    if let Some(first) = m.experiment.span {
        errors.push(
            Diagnostic::error("SW002", "the experiment is declared twice")
                .at(span, "second experiment")
                .at(first, "first experiment here"),
        );
        return;
    }
    for (k, o) in x.observables.iter().enumerate() {
        define(m, &o.name, Symbol::Observable(k), at, errors);
    }
    m.experiment = x.clone();
}

fn apply_overrides(m: &mut Model, overrides: &[ast::Assign], errors: &mut Vec<Diagnostic>) {
    for o in overrides {
        match m.param_index(&o.name.node) {
            Some(i) => m.params[i].import_override = Some(o.value.clone()),
            None => {
                let names = m.params.iter().map(|p| p.name.node.as_str());
                let mut d = Diagnostic::error(
                    "SW001",
                    format!("the imported module has no parameter `{}`", o.name.node),
                )
                .at(o.name.span, "unknown parameter");
                if let Some(s) = suggest(&o.name.node, names) {
                    d = d.help(format!("did you mean `{s}`?"));
                }
                errors.push(d);
            }
        }
    }
}
