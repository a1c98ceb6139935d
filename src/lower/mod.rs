//! Lowering: a checked [`Model`] plus one condition's parameter values become a span-free,
//! index-resolved [`Plan`]: the reaction set, the stop rule, outcomes, observables and timed
//! changes, with every expression as an [`Ex`]. Values that are only known now (an index out
//! of range, a negative count) are diagnosed here, pointing at the generic source line.
//! May import: foundation, front end, `ir`, `check`. Never a back-end's world: each
//! back-end lowers its own (`backend/<name>/lower.rs`) with this module's [`Lowerer`].

mod actions;
pub mod agents;
mod expand;
mod expect;
mod plan;
mod plot;
mod settings;

pub use expand::Expander;
pub use settings::{Settings, SweepAxis, settings};

use crate::ast::{Binders, Expr, ExprKind, UnaryOp};
use crate::check::{Model, Symbol};
use crate::diagnostic::{Diagnostic, Merger};
use crate::ir::builtin::{self, Builtin};
use crate::ir::catalogue::BackendInfo;
use crate::ir::{BackendPlan, Ex, Plan};
use crate::span::Span;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Parameter values (base units) for one condition, indexed like `model.params`.
pub type ParamValues = Vec<f64>;

/// Resolve every parameter: an explicit override (sweep, `--set`) first, then the value an
/// importing file gave, then the default, which may refer to other parameters.
pub fn resolve_params(
    model: &Model,
    overrides: &BTreeMap<usize, f64>,
) -> Result<ParamValues, Vec<Diagnostic>> {
    let mut lw = Lowerer::new(model, vec![None; model.params.len()]);
    for (i, v) in overrides {
        lw.params[*i] = Some(*v);
    }
    let values: Vec<f64> = (0..model.params.len())
        .map(|i| lw.param(i).unwrap_or(f64::NAN))
        .collect();
    if lw.errors.is_empty() {
        Ok(values)
    } else {
        Err(lw.errors)
    }
}

/// Lower one condition for `backend`: the plan core here, then the back-end's world by
/// `world` (its registry hook, `backend::lower`), with the same lowerer so every error
/// of the condition is reported together.
pub fn lower(
    model: &Model,
    params: &ParamValues,
    backend: &'static BackendInfo,
    world: impl FnOnce(&mut Lowerer, &mut Plan) -> Option<Arc<dyn BackendPlan>>,
) -> Result<Plan, Vec<Diagnostic>> {
    let mut lw = Lowerer::new(model, params.iter().map(|v| Some(*v)).collect());
    lw.layout_species();
    unsupported_world_parts(&mut lw, backend);
    let mut plan = plan::build(&mut lw, backend.agents);
    plan.averages = std::mem::take(&mut lw.averages);
    if let Some(span) = average_without_agents(model, backend, &plan) {
        lw.error(
            Diagnostic::error("SW017", "`average(x, W)` needs an agent back-end")
                .at(span, "trailing average")
                .help("use `backend points` or `backend kilobot`, or stop on the state itself"),
        );
    }
    if !backend.agents
        && let Some(span) = arrival_transition(model)
    {
        lw.error(
            Diagnostic::error("SW016", "`on arrival` needs a robot back-end")
                .at(span, "transition on arriving at a goal")
                .help("arrival is an event of a navigating robot: use `backend kilobot` or `backend points`"),
        );
    }
    if !backend.agents
        && let Some((t, what)) = robot_only_transition(model)
    {
        lw.error(
            Diagnostic::error("SW016", format!("{what} needs a robot back-end"))
                .at(t.span, "runs only on robots")
                .help("it has no reaction-network meaning: use `backend kilobot`"),
        );
    }
    plan.backend = world(&mut lw, &mut plan);
    // Before the expectations, whose `when` reads parameters without changing the runs.
    plan.params_read = (0..lw.read.len()).filter(|i| lw.read[*i]).collect();
    // After the world: a back-end adds the columns it always records (kilobot: `msd`).
    plan.expectations = expect::expectations(&mut lw, &plan);
    if lw.errors.is_empty() {
        Ok(plan)
    } else {
        Err(lw.errors)
    }
}

/// The ch. 6 world entries (`field`, `deposit`, `box`, `items`) a back-end's catalogue row
/// does not list are errors naming the entry and the back-end.
fn unsupported_world_parts(lw: &mut Lowerer, backend: &BackendInfo) {
    let w = &lw.model.experiment.world;
    let mut found: Vec<(&str, Span)> = vec![];
    found.extend(w.fields.iter().map(|f| ("field", f.span)));
    found.extend(w.deposits.iter().map(|d| ("deposit", d.span)));
    found.extend(w.boxes.iter().map(|b| ("box", b.span)));
    found.extend(w.items.iter().map(|i| ("items", i.span)));
    let able: Vec<&str> = crate::ir::catalogue::CATALOGUE
        .iter()
        .filter(|b| !b.world_parts.is_empty())
        .map(|b| b.name)
        .collect();
    for (part, span) in found {
        if backend.world_parts.contains(&part) {
            continue;
        }
        lw.error(
            Diagnostic::error(
                "SW023",
                format!(
                    "the {} back-end cannot run `{part}` entries (only {} can)",
                    backend.name,
                    able.join(", ")
                ),
            )
            .at(span, format!("`{part}` entry"))
            .help(format!(
                "run it with `backend {}` (or `--backend {}`), or remove the entry",
                able.join(" | "),
                able.first().copied().unwrap_or("kilobot")
            )),
        );
    }
}

/// The first transition only robots can run, and what makes it so.
fn robot_only_transition(model: &Model) -> Option<(&crate::ast::Transition, &'static str)> {
    let t = model
        .behaviours
        .iter()
        .flat_map(|b| &b.transitions)
        .find(|t| t.is_robot_only())?;
    let f = &t.robot;
    let what = if f.from_any.is_some() {
        "a transition from `any` state"
    } else if f.to_return.is_some() {
        "a transition to `return`"
    } else if f.when.is_some() {
        "a `when` transition"
    } else if f.probability.is_some() {
        "a transition with a `probability`"
    } else if matches!(t.trigger, Some(crate::ast::Trigger::Ark(_))) {
        "an `on ark message` transition"
    } else {
        "a transition without a rate"
    };
    Some((t, what))
}

/// The first transition triggered `on arrival`, if any.
fn arrival_transition(model: &Model) -> Option<Span> {
    model
        .behaviours
        .iter()
        .flat_map(|b| &b.transitions)
        .find_map(|t| match t.trigger {
            Some(crate::ast::Trigger::Arrival(span)) => Some(span),
            _ => None,
        })
}

/// Only agent back-ends keep trailing averages: where the experiment uses one, if it does.
fn average_without_agents(model: &Model, backend: &BackendInfo, plan: &Plan) -> Option<Span> {
    if backend.agents || plan.averages.is_empty() {
        return None;
    }
    let x = &model.experiment;
    x.stop
        .iter()
        .chain(x.outcomes.iter().filter_map(|o| o.when.as_ref()))
        .chain(x.observables.iter().map(|o| &o.value))
        .find_map(average_call)
}

/// The first `average(...)` call in an expression.
fn average_call(e: &Expr) -> Option<Span> {
    match &e.node {
        ExprKind::Call(f, _) if f.node == "average" => Some(e.span),
        ExprKind::Call(_, args) | ExprKind::Index(_, args) => args.iter().find_map(average_call),
        ExprKind::Unary(_, a) => average_call(a),
        ExprKind::Binary(_, a, b) => average_call(a).or_else(|| average_call(b)),
        ExprKind::If(c, a, b) => average_call(c)
            .or_else(|| average_call(a))
            .or_else(|| average_call(b)),
        _ => None,
    }
}

/// One species family laid out: each index tuple's flat species number.
#[derive(Clone, Debug, Default)]
pub struct Layout {
    pub flat: BTreeMap<Vec<i64>, u32>,
    pub ids: Vec<u32>,
    /// Its index tuples could not be listed (reported): reading an element of it is not
    /// reported again.
    pub failed: bool,
}

/// The state of lowering one condition: the model, the parameter values, the species
/// layout, the scoped locals and the errors found so far. Back-ends lower their worlds
/// through it (`backend/<name>/lower.rs`).
pub struct Lowerer<'a> {
    pub model: &'a Model,
    params: Vec<Option<f64>>,
    pub layouts: Vec<Layout>,
    pub species_names: Vec<String>,
    pub locals: Vec<(String, Ex)>,
    pub errors: Vec<Diagnostic>,
    /// Merges the errors met at one place (a family's elements), so a million bad elements
    /// keep one diagnostic, not a million.
    merger: Merger,
    /// Index tuples visited so far (see [`MAX_INDEX_TUPLES`]).
    tuples: usize,
    depth: usize,
    /// While lowering a robot's rate: the `let` family that reads estimates, and which
    /// index tuple reads which slot of the robot's context (its own estimate, the
    /// sender's).
    pub estimate: Option<EstimateView>,
    /// While lowering what a robot evaluates (rates, share probabilities, memory changes):
    /// its memory `k` reads as `Ex::Context(MEMORY_SLOTS_FROM + k)`. Elsewhere reading a
    /// memory is an error.
    pub memory: bool,
    /// The trailing averages `average(x, W)` met so far: (x, W in s). The k-th reads as
    /// `Ex::Average(k)`.
    pub averages: Vec<(Ex, f64)>,
    /// The back-end inputs robots read (`site`, ...), in order of first use, with where:
    /// input k reads as `Ex::Context(INPUT_SLOTS_FROM + k)` (only while `memory` is set).
    /// A back-end's world conditions lowered after the program (kilobot's `deposit ...
    /// while`, `paths by`) continue the list.
    pub inputs: Vec<(String, Span)>,
    /// Which parameters this lowering read (directly, or through a `let`, an observable, a
    /// setting): what the plan depends on, which keys its random streams.
    read: Vec<bool>,
}

/// While lowering a robot's rate: the estimated `let` family, and the context slot each of
/// its index tuples reads.
pub(crate) type EstimateView = (usize, Vec<(Vec<i64>, u32)>);

/// Function and `let` substitution deeper than this is reported rather than overflowing.
const MAX_DEPTH: usize = 64;

/// The index tuples all the families of one condition may have together (species,
/// reactions, states, transitions; guarded-out tuples count, as they are visited). Each
/// becomes a species, reaction or state of a few hundred bytes, and the sweep keeps every
/// condition's: two million is a species family and a reaction family of 10^6 elements
/// (about a second to lower), where `[i in 1..1e6, j in 1..1e6]` would exhaust memory.
/// Shipped scenarios use fewer than a hundred.
pub const MAX_INDEX_TUPLES: usize = 2_000_000;

impl<'a> Lowerer<'a> {
    fn new(model: &'a Model, params: Vec<Option<f64>>) -> Self {
        Lowerer {
            model,
            params,
            layouts: vec![],
            species_names: vec![],
            locals: vec![],
            errors: vec![],
            merger: Merger::default(),
            tuples: 0,
            depth: 0,
            estimate: None,
            memory: false,
            averages: vec![],
            inputs: vec![],
            read: vec![false; model.params.len()],
        }
    }

    pub fn error(&mut self, d: Diagnostic) {
        self.merger.push(&mut self.errors, d);
    }

    fn param(&mut self, i: usize) -> Option<f64> {
        if let Some(r) = self.read.get_mut(i) {
            *r = true;
        }
        if let Some(v) = self.params[i] {
            return Some(v);
        }
        let p = &self.model.params[i];
        let e = p.import_override.as_ref().unwrap_or(&p.default);
        let span = p.name.span;
        // The checker rejects circular parameters, but lowering also runs beside checker
        // errors; nesting depth keeps a cycle from recursing forever.
        let v = self.scoped(vec![], |lw| {
            lw.nested(span, |lw| lw.constant(e, "a parameter value"))
        });
        self.params[i] = v;
        v
    }

    fn layout_species(&mut self) {
        for s in &self.model.species {
            let tuples = self.enumerate(&s.binders);
            let mut layout = Layout {
                failed: tuples.is_none(),
                ..Layout::default()
            };
            let tuples = tuples.unwrap_or_default();
            for tuple in tuples {
                let id = self.species_names.len() as u32;
                self.species_names.push(display_name(&s.name.node, &tuple));
                layout.flat.insert(tuple, id);
                layout.ids.push(id);
            }
            self.layouts.push(layout);
        }
    }

    /// Every index tuple of a binder list that passes its guard, in lexicographic order.
    /// Later bounds may use earlier variables (`j in i+1..n`). The tuples of every family
    /// of a condition count against [`MAX_INDEX_TUPLES`], checked before they are listed.
    pub fn enumerate(&mut self, b: &Binders) -> Option<Vec<Vec<i64>>> {
        let left = MAX_INDEX_TUPLES.saturating_sub(self.tuples);
        // The ranges' product, each with the earlier variables at their first value: the
        // exact count when the bounds do not depend on each other, as in `[i in 1..n, j in
        // 1..n]`. Bounds that do are caught while listing.
        // (Listing starts with the same evaluations, so a failing one fails it too.)
        let mut sizes = Vec::new();
        let mut prefix = Vec::new();
        for k in 0..b.vars.len() {
            let (lo, hi) = self.range(b, k, &prefix)?;
            if hi < lo {
                break;
            }
            sizes.push((hi - lo + 1) as u64);
            prefix.push(lo);
        }
        let product = sizes.iter().fold(1u64, |n, s| n.saturating_mul(*s));
        if sizes.len() == b.vars.len() && product > left as u64 {
            let shape = if sizes.len() > 1 {
                let factors: Vec<String> = sizes.iter().map(u64::to_string).collect();
                format!(" ({})", factors.join(" x "))
            } else {
                String::new()
            };
            self.too_many_tuples(b, format!("{product}{shape}"));
            return None;
        }
        let mut out = Vec::new();
        let mut visited = 0;
        self.enumerate_from(b, 0, &mut vec![], &mut out, (&mut visited, left))?;
        self.tuples += visited;
        Some(out)
    }

    fn too_many_tuples(&mut self, b: &Binders, count: String) {
        let span = match (b.vars.first(), b.vars.last()) {
            (Some(first), Some(last)) => first.name.span.to(last.hi.span),
            _ => return,
        };
        let before = if self.tuples > 0 {
            format!(" ({} taken by the families before it)", self.tuples)
        } else {
            String::new()
        };
        self.error(
            Diagnostic::error(
                "SW008",
                format!(
                    "this index family has {count} index tuples; the limit is {MAX_INDEX_TUPLES} for all the families of a condition together{before}"
                ),
            )
            .at(span, "too many index tuples")
            .help("use smaller ranges: every tuple becomes a species, reaction or state to lower and run"),
        );
    }

    /// `visit`: the tuples visited so far (guard or not) and how many may be.
    fn enumerate_from(
        &mut self,
        b: &Binders,
        k: usize,
        prefix: &mut Vec<i64>,
        out: &mut Vec<Vec<i64>>,
        visit: (&mut usize, usize),
    ) -> Option<()> {
        let (visited, left) = visit;
        if k == b.vars.len() {
            *visited += 1;
            if *visited > left {
                self.too_many_tuples(b, format!("more than {left}"));
                return None;
            }
            let keep = match &b.guard {
                Some(g) => {
                    self.with_indices(b, prefix, |lw| lw.constant(g, "an index guard"))? != 0.0
                }
                None => true,
            };
            if keep {
                out.push(prefix.clone());
            }
            return Some(());
        }
        let (lo, hi) = self.range(b, k, prefix)?;
        for i in lo..=hi {
            prefix.push(i);
            self.enumerate_from(b, k + 1, prefix, out, (&mut *visited, left))?;
            prefix.pop();
        }
        Some(())
    }

    /// The range of binder variable k, with the earlier ones at `prefix`.
    fn range(&mut self, b: &Binders, k: usize, prefix: &[i64]) -> Option<(i64, i64)> {
        let v = &b.vars[k];
        let (lo, hi) =
            self.with_indices(b, prefix, |lw| Some((lw.index(&v.lo)?, lw.index(&v.hi)?)))?;
        if hi - lo > 1_000_000 {
            self.error(
                Diagnostic::error("SW008", format!("the range {lo}..{hi} is too large"))
                    .at(v.hi.span, "more than a million indices"),
            );
            return None;
        }
        Some((lo, hi))
    }

    /// Whether `tuple` is one of the index tuples of `b` (as [`Lowerer::enumerate`] would
    /// list it), found without listing them: a family element read from a family costs
    /// its own bounds, not the family's size.
    fn is_tuple_of(&mut self, b: &Binders, tuple: &[i64]) -> Option<bool> {
        if tuple.len() != b.vars.len() {
            return Some(false);
        }
        for k in 0..b.vars.len() {
            let (lo, hi) = self.range(b, k, &tuple[..k])?;
            if !(lo..=hi).contains(&tuple[k]) {
                return Some(false);
            }
        }
        match &b.guard {
            Some(g) => {
                Some(self.with_indices(b, tuple, |lw| lw.constant(g, "an index guard"))? != 0.0)
            }
            None => Some(true),
        }
    }

    /// Run `f` with the first `values.len()` binder variables bound.
    /// Run `f` with exactly `locals` in scope (a definition sees its own arguments, not
    /// the caller's index variables), then restore the caller's.
    pub fn scoped<T>(&mut self, locals: Vec<(String, Ex)>, f: impl FnOnce(&mut Self) -> T) -> T {
        let saved = std::mem::replace(&mut self.locals, locals);
        let out = f(self);
        self.locals = saved;
        out
    }

    pub fn with_indices<T>(
        &mut self,
        b: &Binders,
        values: &[i64],
        f: impl FnOnce(&mut Self) -> T,
    ) -> T {
        let depth = self.locals.len();
        for (v, x) in b.vars.iter().zip(values) {
            self.locals
                .push((v.name.node.clone(), Ex::Const(*x as f64)));
        }
        let out = f(self);
        self.locals.truncate(depth);
        out
    }

    /// Lower an expression that must fold to a constant.
    pub fn constant(&mut self, e: &Expr, what: &str) -> Option<f64> {
        match self.ex(e)? {
            Ex::Const(v) if v.is_finite() => Some(v),
            Ex::Const(v) => {
                self.error(
                    Diagnostic::error("SW008", format!("{what} is {v}, not a finite number"))
                        .at(e.span, "evaluates to a non-finite value"),
                );
                None
            }
            _ => {
                self.error(
                    Diagnostic::error("SW006", format!("{what} must be a constant"))
                        .at(e.span, "depends on the state or the time"),
                );
                None
            }
        }
    }

    /// A constant that must be a whole number (indices, counts).
    pub fn index(&mut self, e: &Expr) -> Option<i64> {
        let v = self.constant(e, "an index")?;
        if v.fract() != 0.0 || v.abs() > 1e15 {
            self.error(
                Diagnostic::error(
                    "SW008",
                    if v.fract() == 0.0 {
                        format!(
                            "expected a whole number of at most 10^15, found {}",
                            crate::diagnostic::format_number(v)
                        )
                    } else {
                        format!(
                            "expected a whole number, found {}",
                            crate::diagnostic::format_number(v)
                        )
                    },
                )
                .at(e.span, "not a whole number"),
            );
            return None;
        }
        Some(v as i64)
    }

    pub fn ex(&mut self, e: &Expr) -> Option<Ex> {
        match &e.node {
            ExprKind::Number(v, _) => Some(Ex::Const(*v)),
            ExprKind::Bool(b) => Some(Ex::Const(if *b { 1.0 } else { 0.0 })),
            ExprKind::Time => Some(Ex::Time),
            ExprKind::Name(n) => self.name(n, e.span),
            ExprKind::Index(name, ix) => self.indexed(&name.node, ix, e.span),
            ExprKind::Call(name, args) => self.call(&name.node, args, e.span),
            ExprKind::Unary(op, a) => {
                let a = self.ex(a)?;
                Some(match (op, a) {
                    (UnaryOp::Neg, Ex::Const(v)) => Ex::Const(-v),
                    (UnaryOp::Not, Ex::Const(v)) => Ex::Const(if v == 0.0 { 1.0 } else { 0.0 }),
                    (UnaryOp::Neg, a) => Ex::Neg(Box::new(a)),
                    (UnaryOp::Not, a) => Ex::Not(Box::new(a)),
                })
            }
            ExprKind::Binary(op, a, b) => {
                let (a, b) = (self.ex(a), self.ex(b));
                Some(match (a?, b?) {
                    (Ex::Const(x), Ex::Const(y)) => {
                        Ex::Const(crate::ir::ex::apply_binary(*op, x, y))
                    }
                    (a, b) => Ex::Bin(*op, Box::new(a), Box::new(b)),
                })
            }
            ExprKind::If(c, a, b) => match self.ex(c)? {
                Ex::Const(v) if v != 0.0 => self.ex(a),
                Ex::Const(_) => self.ex(b),
                c => Some(Ex::If(
                    Box::new(c),
                    Box::new(self.ex(a)?),
                    Box::new(self.ex(b)?),
                )),
            },
        }
    }

    fn nested<T>(&mut self, span: Span, f: impl FnOnce(&mut Self) -> Option<T>) -> Option<T> {
        if self.depth >= MAX_DEPTH {
            self.error(
                Diagnostic::error("SW014", "definitions nest too deeply")
                    .at(span, "expanding this goes 64 levels deep"),
            );
            return None;
        }
        self.depth += 1;
        let out = f(self);
        self.depth -= 1;
        out
    }

    fn name(&mut self, n: &str, span: Span) -> Option<Ex> {
        if let Some((_, v)) = self.locals.iter().rev().find(|(l, _)| l == n) {
            return Some(v.clone());
        }
        let Some(symbol) = self.model.symbols.get(n).copied() else {
            return self.input(n, span);
        };
        match symbol {
            Symbol::Param(i) => self.param_over_time(i),
            Symbol::Let(i) => {
                let value = &self.model.lets[i].value;
                self.nested(span, |lw| lw.scoped(vec![], |lw| lw.ex(value)))
            }
            Symbol::Species(i) => self.layouts.get(i)?.ids.first().map(|id| Ex::Species(*id)),
            Symbol::Observable(k) => {
                let value = &self.model.experiment.observables[k].value;
                self.nested(span, |lw| lw.ex(value))
            }
            Symbol::Memory(k) if self.memory => Some(Ex::Context(
                crate::ir::program::MEMORY_SLOTS_FROM + k as u32,
            )),
            Symbol::Memory(_) => {
                self.error(
                    Diagnostic::error("SW016", format!("`{n}` is a robot's memory, which only a robot can read"))
                        .at(span, "robot memory")
                        .help("memory is read by a robot's rates, share probabilities and memory changes, on `backend kilobot` or `backend points`; track it with `track every` (positions.csv)"),
                );
                None
            }
            Symbol::Fn(_) => None,
        }
    }

    /// A back-end input (`site`): a context slot of what a robot evaluates, an error
    /// elsewhere. `None` without a diagnostic for a name that is not an input (the
    /// checker reported it).
    fn input(&mut self, n: &str, span: Span) -> Option<Ex> {
        use crate::ir::program::{INPUT_SLOTS_FROM, MAX_INPUTS};
        crate::ir::catalogue::any_input(n)?;
        if !self.memory {
            self.error(
                Diagnostic::error("SW016", format!("`{n}` is a robot's input, which only a robot back-end provides"))
                    .at(span, "robot input")
                    .help("inputs are read by what a robot evaluates (conditions, probabilities, rates, memory changes, actions) on `backend kilobot`"),
            );
            return None;
        }
        let k = match self.inputs.iter().position(|(i, _)| i == n) {
            Some(k) => k,
            None if self.inputs.len() < MAX_INPUTS => {
                self.inputs.push((n.to_string(), span));
                self.inputs.len() - 1
            }
            None => {
                self.error(
                    Diagnostic::error(
                        "SW008",
                        format!("a behaviour reads at most {MAX_INPUTS} inputs"),
                    )
                    .at(span, "one too many")
                    .help("the inputs sit in a fixed-size context every robot evaluates over"),
                );
                return None;
            }
        };
        Some(Ex::Context(INPUT_SLOTS_FROM + k as u32))
    }

    fn indices(&mut self, ix: &[Expr]) -> Option<Vec<i64>> {
        let vals: Vec<Option<i64>> = ix.iter().map(|e| self.index(e)).collect();
        vals.into_iter().collect()
    }

    fn indexed(&mut self, n: &str, ix: &[Expr], span: Span) -> Option<Ex> {
        let tuple = self.indices(ix)?;
        match self.model.symbols.get(n).copied()? {
            Symbol::Species(i) => self.species_at(i, &tuple, span).map(Ex::Species),
            Symbol::Let(i) => {
                let def = &self.model.lets[i];
                if !self.is_tuple_of(&def.binders, &tuple)? {
                    let d = Diagnostic::error(
                        "SW007",
                        format!("index {} is outside the range of `{n}`", show_tuple(&tuple)),
                    );
                    self.error(
                        d.at(span, "out of range")
                            .at(def.name.span, format!("`{n}` is defined here")),
                    );
                    return None;
                }
                if let Some((family, slots)) = &self.estimate
                    && *family == i
                {
                    return match slots.iter().find(|(t, _)| *t == tuple) {
                        Some((_, slot)) => Some(Ex::Context(*slot)),
                        None => {
                            self.error(agents::unknown_estimate(n, &tuple, span));
                            None
                        }
                    };
                }
                self.nested(span, |lw| {
                    lw.scoped(vec![], |lw| {
                        lw.with_indices(&def.binders, &tuple, |lw| lw.ex(&def.value))
                    })
                })
            }
            _ => None,
        }
    }

    pub fn species_at(&mut self, i: usize, tuple: &[i64], span: Span) -> Option<u32> {
        let layout = self.layouts.get(i);
        let found = layout.and_then(|l| l.flat.get(tuple).copied());
        if found.is_none() && !layout.is_some_and(|l| l.failed) {
            let def = &self.model.species[i];
            let (name, def_span) = (def.name.node.clone(), def.name.span);
            let context = self
                .locals
                .iter()
                .map(|(n, v)| {
                    format!(
                        "{n} = {}",
                        v.constant().map(|c| c.to_string()).unwrap_or_default()
                    )
                })
                .collect::<Vec<_>>();
            let mut d = Diagnostic::error(
                "SW007",
                format!("species {}{} does not exist", name, show_tuple(tuple)),
            )
            .at(span, "index out of range")
            .at(def_span, format!("`{name}` is defined here"));
            if !context.is_empty() {
                d = d.help(format!("when {}", context.join(", ")));
            }
            self.error(d);
        }
        found
    }

    fn call(&mut self, n: &str, args: &[Expr], span: Span) -> Option<Ex> {
        if let Some(b) = builtin::lookup(n) {
            if b == Builtin::Average {
                return self.average(args);
            }
            if b.can_aggregate()
                && args.len() == 1
                && let ExprKind::Name(family) = &args[0].node
                && let Some(Symbol::Species(i)) = self.model.symbols.get(family).copied()
                && !self.model.species[i].binders.vars.is_empty()
            {
                let ids = self
                    .layouts
                    .get(i)
                    .map(|l| l.ids.clone())
                    .unwrap_or_default();
                return Some(Ex::Agg(b, ids));
            }
            if !b.accepts(args.len()) {
                // The checker has reported it (lowering runs on for value errors).
                return None;
            }
            let vals: Vec<Option<Ex>> = args.iter().map(|a| self.ex(a)).collect();
            let vals: Vec<Ex> = vals.into_iter().collect::<Option<_>>()?;
            return Some(fold_call(b, vals));
        }
        let Some(Symbol::Fn(i)) = self.model.symbols.get(n).copied() else {
            return None;
        };
        let f = &self.model.fns[i];
        let vals: Vec<Option<Ex>> = args.iter().map(|a| self.ex(a)).collect();
        let vals: Vec<Ex> = vals.into_iter().collect::<Option<_>>()?;
        let args = f.params.iter().map(|p| p.node.clone()).zip(vals).collect();
        self.nested(span, |lw| lw.scoped(args, |lw| lw.ex(&f.body)))
    }
}

impl Lowerer<'_> {
    /// A parameter's value, or for one with timed changes (`at T: k = 2`) the piecewise
    /// constant `if t < T1 then k0 else if t < T2 then k1 else ...`, whose jumps the ssa
    /// engine takes as exact breakpoints.
    fn param_over_time(&mut self, i: usize) -> Option<Ex> {
        let v0 = self.param(i)?;
        let name = self.model.params[i].name.node.clone();
        let span = self.model.params[i].name.span;
        let mut changes: Vec<(f64, &Expr)> = Vec::new();
        let model = self.model;
        for ev in &model.events {
            for (target, value) in &ev.assignments {
                if target.name.node != name || !target.indices.is_empty() {
                    continue;
                }
                let t = self.scoped(vec![], |lw| {
                    lw.constant(&ev.time, "the time of a timed change")
                });
                changes.push((t?, value));
            }
        }
        if changes.is_empty() {
            return Some(Ex::Const(v0));
        }
        changes.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Each new value reads the parameter as it was just before (`k = k * 2` doubles
        // it); a change that reads another changing parameter nests, and the depth limit
        // stops a circle of them (`a = b`, `b = a`) with a diagnostic, not a stack overflow.
        let mut steps: Vec<(f64, f64)> = Vec::new();
        let mut before = v0;
        for (t, value) in changes {
            let local = vec![(name.clone(), Ex::Const(before))];
            let v = self.nested(span, |lw| {
                lw.scoped(local, |lw| {
                    lw.constant(value, "the new value of a parameter")
                })
            })?;
            steps.push((t, v));
            before = v;
        }
        let mut e = Ex::Const(steps.last().expect("not empty").1);
        for k in (0..steps.len()).rev() {
            let before = if k == 0 { v0 } else { steps[k - 1].1 };
            let jump = Ex::Bin(
                crate::ast::BinaryOp::Lt,
                Box::new(Ex::Time),
                Box::new(Ex::Const(steps[k].0)),
            );
            e = Ex::If(Box::new(jump), Box::new(Ex::Const(before)), Box::new(e));
        }
        Some(e)
    }

    /// `average(x, W)` becomes a slot the back-end fills with x's mean over the last W.
    fn average(&mut self, args: &[Expr]) -> Option<Ex> {
        let x = self.ex(&args[0]);
        let w = self.constant(&args[1], "the averaging window");
        let (x, w) = (x?, w?);
        if x.reads_average() {
            self.error(
                Diagnostic::error("SW004", "`average` of an `average` is not supported")
                    .at(args[0].span, "reads a trailing average")
                    .help("average the state itself, e.g. `average(C[1], 5000 steps)`"),
            );
            return None;
        }
        if w <= 0.0 {
            self.error(
                Diagnostic::error(
                    "SW008",
                    format!("the averaging window is {w}; it must be positive"),
                )
                .at(args[1].span, "not positive"),
            );
            return None;
        }
        let k = match self.averages.iter().position(|(e, v)| *e == x && *v == w) {
            Some(k) => k,
            None => {
                self.averages.push((x, w));
                self.averages.len() - 1
            }
        };
        Some(Ex::Average(k as u32))
    }
}

fn fold_call(b: Builtin, args: Vec<Ex>) -> Ex {
    match args.iter().map(Ex::constant).collect::<Option<Vec<f64>>>() {
        Some(vals) => Ex::Const(crate::ir::ex::apply_builtin(b, &vals)),
        None => Ex::Call(b, args),
    }
}

fn show_tuple(t: &[i64]) -> String {
    if t.is_empty() {
        String::new()
    } else {
        format!(
            "[{}]",
            t.iter()
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )
    }
}

pub(crate) fn display_name(name: &str, tuple: &[i64]) -> String {
    format!("{name}{}", show_tuple(tuple))
}
