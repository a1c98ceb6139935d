//! Lowering of the kilobot world's ch. 6 entries into an [`EnvSpec`]: `field` blocks (the
//! catalogue's defaults and ranges, a whole number of control steps per update, the
//! stability bound 4 gamma dt <= 1, a bounded cell count), `deposit`s, `box`es, `items`
//! and the ARK settings of `kilobot { ... }` (`ark_period`, the wall raster and the sensor
//! windows).
//! May import: foundation, front end, `ir`, `check`, `lower`, this back-end.

use super::env::{DepositSpec, DepositWhen, EnvSpec, ItemsSpec, RasterSpec};
use super::field::{Border, FieldSpec, MAX_FIELD_CELLS, cells_along};
use super::raster::{MAX_RASTER_CELLS, WallBox, arena_boxes};
use super::sense::Window;
use super::world::{CONTROL_STEP, Wall};
use crate::ast::{self, DepositTrigger};
use crate::diagnostic::Diagnostic;
use crate::ir::catalogue::field::{BORDER_KEY, SETTINGS};
use crate::ir::program::Program;
use crate::ir::sites::SiteSpec;
use crate::lower::Lowerer;
use crate::lower::agents::{at_least, table_values};
use crate::span::Span;

/// What the environment lowering reads besides the model.
pub struct Inputs<'a> {
    pub width: f64,
    pub height: f64,
    pub sites: &'a [SiteSpec],
    pub program: Option<&'a Program>,
    pub walls: &'a [Wall],
    /// A `kilobot { ... }` value by name.
    pub setting: &'a dyn Fn(&str) -> f64,
}

pub fn build(lw: &mut Lowerer, cx: &Inputs) -> Option<EnvSpec> {
    let w = lw.model.experiment.world.clone();
    let fields: Vec<Option<FieldSpec>> = w.fields.iter().map(|f| field(lw, f, cx)).collect();
    let boxes: Vec<Option<Option<WallBox>>> = w.boxes.iter().map(|b| wall_box(lw, b)).collect();
    let items = match &w.items {
        Some(i) => items(lw, i, cx.sites).map(Some),
        None => Some(None),
    };
    let names: Vec<&str> = w.fields.iter().map(|f| f.name.node.as_str()).collect();
    let deposits = deposits(lw, &w.deposits, &names, cx.program);
    let fields: Vec<FieldSpec> = fields.into_iter().collect::<Option<_>>()?;
    let boxes: Vec<Option<WallBox>> = boxes.into_iter().collect::<Option<_>>()?;
    let boxes: Vec<WallBox> = boxes.into_iter().flatten().collect();
    let (deposits, items) = (deposits?, items?);
    let ark_steps = whole_steps(
        lw,
        (cx.setting)("ark_period"),
        "`ark_period`",
        settings_span(lw, "ark_period"),
    )?;
    let field_steps = fields
        .iter()
        .map(|f| (f.period / CONTROL_STEP).round() as u64)
        .collect();
    let reads_ark = lw.inputs.iter().any(|(n, _)| {
        matches!(
            super::sensors::Sensor::named(n),
            Some(super::sensors::Sensor::Ark(_))
        )
    });
    let active = !fields.is_empty() || !boxes.is_empty() || items.is_some() || reads_ark;
    let mut raster_boxes: Vec<WallBox> = arena_boxes(cx.width, cx.height).to_vec();
    raster_boxes.extend(cx.walls.iter().map(WallBox::of_wall));
    raster_boxes.extend(boxes.iter().copied());
    let raster = active.then(|| RasterSpec {
        cells_per_metre: (cx.setting)("wall_cells"),
        inflation: (cx.setting)("wall_inflation"),
    });
    if let Some(r) = raster {
        raster_fits(lw, cx, r)?;
    }
    let k = (cx.setting)("wall_window") as i64;
    Some(EnvSpec {
        fields,
        deposits,
        boxes,
        raster_boxes,
        raster,
        items,
        ark_steps,
        field_steps,
        antenna: Some(Window {
            from: (cx.setting)("antenna_from") as i64,
            to: (cx.setting)("antenna_to") as i64,
        }),
        wall_window: Some(Window { from: -k, to: k }),
        active,
    })
}

/// The span of a `kilobot { key = ... }` entry, or the experiment's.
fn settings_span(lw: &Lowerer, key: &str) -> Span {
    let x = &lw.model.experiment;
    x.world
        .settings_of("kilobot")
        .iter()
        .rev()
        .find(|a| a.name.node == key)
        .map_or(x.span.unwrap_or_default(), |a| a.value.span)
}

/// A period as a whole number of 0.1 s control steps.
fn whole_steps(lw: &mut Lowerer, period: f64, what: &str, at: Span) -> Option<u64> {
    let steps = period / CONTROL_STEP;
    if (steps - steps.round()).abs() < 1e-9 && steps.round() >= 1.0 {
        return Some(steps.round() as u64);
    }
    lw.error(
        Diagnostic::error(
            "SW023",
            format!("{what} is {period} s, not a whole number of 0.1 s control steps"),
        )
        .at(at, "period")
        .help("the kilobot world runs in 0.1 s steps: use e.g. 0.2 s, 0.5 s or 1 s"),
    );
    None
}

fn field(lw: &mut Lowerer, f: &ast::FieldDecl, cx: &Inputs) -> Option<FieldSpec> {
    let what = format!("field `{}`", f.name.node);
    let v = table_values(lw, SETTINGS, &f.entries, &what)?;
    let get = |key: &str| v[SETTINGS.iter().position(|s| s.name == key).unwrap()];
    let border = match f.entries.iter().rev().find(|a| a.name.node == BORDER_KEY) {
        Some(a) => match &a.value.node {
            ast::ExprKind::Name(n) if n == "closed" => Border::Closed,
            ast::ExprKind::Name(n) if n == "frozen" => Border::Frozen,
            _ => return None, // reported by the checker
        },
        None => Border::Frozen,
    };
    let spec = FieldSpec {
        name: f.name.node.clone(),
        cells_per_metre: get("cells"),
        period: get("period"),
        evaporation: get("evaporation"),
        diffusion: get("diffusion"),
        threshold: get("threshold"),
        cap: Some(get("cap")).filter(|c| *c > 0.0),
        border,
    };
    let at = entry_span(f, "period");
    whole_steps(lw, spec.period, &format!("the update period of {what}"), at)?;
    if spec.stability() > 1.0 {
        lw.error(
            Diagnostic::error(
                "SW023",
                format!(
                    "{what} is unstable: 4 gamma dt = {} > 1 (gamma {} /s, dt {} s)",
                    crate::diagnostic::format_number(spec.stability()),
                    spec.diffusion,
                    spec.period
                ),
            )
            .at(entry_span(f, "diffusion"), "diffusion")
            .help("the explicit 5-point scheme turns cells negative when 4 gamma dt > 1: lower `diffusion` or `period`"),
        );
        return None;
    }
    let cells = cells_along(cx.width, spec.cells_per_metre) as f64
        * cells_along(cx.height, spec.cells_per_metre) as f64;
    if cells > MAX_FIELD_CELLS {
        lw.error(
            Diagnostic::error(
                "SW008",
                format!("{what} has {cells} cells, more than the limit of {MAX_FIELD_CELLS}"),
            )
            .at(entry_span(f, "cells"), "cells per metre")
            .help("use fewer cells per metre or a smaller arena"),
        );
        return None;
    }
    Some(spec)
}

/// The span of a field's entry `key` (its value), or of the field.
fn entry_span(f: &ast::FieldDecl, key: &str) -> Span {
    f.entries
        .iter()
        .rev()
        .find(|a| a.name.node == key)
        .map_or(f.span, |a| a.value.span)
}

fn raster_fits(lw: &mut Lowerer, cx: &Inputs, r: RasterSpec) -> Option<()> {
    let cells = cells_along(cx.width, r.cells_per_metre) as f64
        * cells_along(cx.height, r.cells_per_metre) as f64;
    if cells <= MAX_RASTER_CELLS {
        return Some(());
    }
    let at = settings_span(lw, "wall_cells");
    lw.error(
        Diagnostic::error(
            "SW008",
            format!("the wall raster has {cells} cells, more than the limit of {MAX_RASTER_CELLS}"),
        )
        .at(at, "wall raster")
        .help("lower `kilobot { wall_cells = ... }` or use a smaller arena"),
    );
    None
}

/// A box; one with a side of zero is left out (`None` inside), so a parameter can switch
/// a box off.
fn wall_box(lw: &mut Lowerer, b: &ast::BoxSpec) -> Option<Option<WallBox>> {
    let x = lw.constant(&b.centre.0, "a box's centre x");
    let y = lw.constant(&b.centre.1, "a box's centre y");
    let w = at_least(lw, &b.size.0, "a box's size", 0.0);
    let h = at_least(lw, &b.size.1, "a box's size", 0.0);
    let yaw = match &b.yaw {
        Some(e) => lw.constant(e, "a box's yaw"),
        None => Some(0.0),
    };
    let (w, h) = (w?, h?);
    Some((w > 0.0 && h > 0.0).then_some(WallBox {
        centre: (x?, y?),
        half: (w / 2.0, h / 2.0),
        yaw: yaw?,
    }))
}

fn items(lw: &mut Lowerer, i: &ast::Items, sites: &[SiteSpec]) -> Option<ItemsSpec> {
    let base = |s: &SiteSpec| s.name.split('[').next().unwrap_or("").to_string();
    let depot = sites.iter().position(|s| base(s) == i.depot.node);
    let sources: Vec<(usize, i64)> = sites
        .iter()
        .enumerate()
        .filter(|(_, s)| base(s) == i.source.node)
        .map(|(k, s)| (k, s.index.first().copied().unwrap_or(1)))
        .collect();
    let depots = sites.iter().filter(|s| base(s) == i.depot.node).count();
    if depot.is_some() && (depots > 1 || !sites[depot?].index.is_empty()) {
        lw.error(depot_family(i, depots, sources.len()));
        return None;
    }
    let problem = if depot.is_none() || sources.is_empty() {
        None // the checker reported an unknown site
    } else if sources.iter().any(|(_, id)| *id < 1) || has_duplicates(&sources) {
        Some(
            "the sources' first indices must be distinct and at least 1 (they are the area ids; the depot is 0)",
        )
    } else if sites[depot?].random || sources.iter().any(|(k, _)| sites[*k].random) {
        Some("the depot and the sources must have fixed positions")
    } else {
        let paths = i.paths.as_ref().map(|(rule, _)| *rule);
        (paths == Some(ast::PathRule::Side) && sources.len() != 1)
            .then_some("`paths by side` needs exactly one source")
    };
    if let Some(message) = problem {
        lw.error(
            Diagnostic::error("SW023", message)
                .at(i.span, "items")
                .help("e.g. `site depot at (1 m, 1 m) radius 10 cm quality 0`, `site source[j in 1..2] at ... quality q[j]`, `items from source to depot`"),
        );
        return None;
    }
    let paths = match &i.paths {
        Some((rule, cond)) => Some((*rule, robot_expr(lw, cond)?)),
        None => None,
    };
    Some(ItemsSpec {
        depot: depot?,
        sources,
        paths,
    })
}

/// `items from A to B` where B is a site family: the depot must be one site (its area id
/// is 0); the likely mistake is the order, sources first.
fn depot_family(i: &ast::Items, depots: usize, sources: usize) -> Diagnostic {
    let d = Diagnostic::error(
        "SW023",
        format!(
            "the depot `{}` is a family of {depots} site(s); items go from a source site or family to one depot site",
            i.depot.node
        ),
    )
    .at(i.depot.span, "a site family");
    if sources == 1 {
        d.help(format!(
            "the sources come first: `items from {} to {}`",
            i.depot.node, i.source.node
        ))
    } else {
        d.help(
            "declare the depot as one site, e.g. `site depot at (1 m, 1 m) radius 10 cm quality 0`",
        )
    }
}

fn has_duplicates(sources: &[(usize, i64)]) -> bool {
    sources
        .iter()
        .enumerate()
        .any(|(k, (_, id))| sources[..k].iter().any(|(_, o)| o == id))
}

/// An expression a robot's world evaluates over its context (memory and inputs).
fn robot_expr(lw: &mut Lowerer, e: &ast::Expr) -> Option<crate::ir::Ex> {
    lw.memory = true;
    let ex = lw.ex(e);
    lw.memory = false;
    let ex = ex?;
    if !ex.species().is_empty() {
        lw.error(
            Diagnostic::error(
                "SW016",
                "a robot's condition cannot read the swarm's counts",
            )
            .at(e.span, "reads species counts")
            .help("read the robot's inputs and memory, e.g. `led_blue == 3 and area != 1`"),
        );
        return None;
    }
    Some(ex)
}

fn deposits(
    lw: &mut Lowerer,
    specs: &[ast::Deposit],
    fields: &[&str],
    program: Option<&Program>,
) -> Option<Vec<DepositSpec>> {
    let mut out = Vec::new();
    let mut ok = true;
    for d in specs {
        let field = fields.iter().position(|f| *f == d.field.node);
        let amount = lw.constant(&d.amount, "the amount deposited");
        let when = match &d.trigger {
            DepositTrigger::While(c) => robot_expr(lw, c).map(DepositWhen::While),
            DepositTrigger::On(t) => Some(DepositWhen::On(rules_of(program, &t.node))),
        };
        match (field, amount, when) {
            (Some(field), Some(amount), Some(when)) => out.push(DepositSpec {
                field,
                amount,
                when,
            }),
            _ => ok = false,
        }
    }
    ok.then_some(out)
}

/// The rules lowered from transition `name` (every element of a family).
fn rules_of(program: Option<&Program>, name: &str) -> Vec<u32> {
    let Some(p) = program else {
        return vec![];
    };
    (0..p.rules.len() as u32)
        .filter(|&k| p.rules[k as usize].name.split('[').next() == Some(name))
        .collect()
}
