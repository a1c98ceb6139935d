//! The checked model: every definition of the scenario and its imports, merged into one
//! namespace, with names known to resolve, arities, types and units known to agree.
//! Still symbolic (index families unexpanded, parameters unevaluated) and still spanned, so
//! that lowering can point at the generic source line when a value is out of range.

use crate::ast::{self, Binders, Expr, Ident};
use crate::units::Dim;
use std::collections::BTreeMap;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ty {
    Num(Dim),
    Bool,
}

impl std::fmt::Display for Ty {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Ty::Num(d) if d.is_none() => write!(f, "a plain number"),
            Ty::Num(d) => write!(f, "a quantity of {d}"),
            Ty::Bool => write!(f, "a truth value"),
        }
    }
}

#[derive(Clone, Debug)]
pub struct ParamDef {
    pub name: Ident,
    pub default: Expr,
    /// The value an importing file set with `import ... with { name = value }`.
    pub import_override: Option<Expr>,
    pub dim: Dim,
}

#[derive(Clone, Debug)]
pub struct LetDef {
    pub name: Ident,
    pub binders: Binders,
    pub value: Expr,
}

#[derive(Clone, Debug)]
pub struct FnDef {
    pub name: Ident,
    pub params: Vec<Ident>,
    pub body: Expr,
}

#[derive(Clone, Debug)]
pub struct SpeciesDef {
    pub name: Ident,
    pub binders: Binders,
    pub initial: Expr,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Symbol {
    Param(usize),
    Let(usize),
    Fn(usize),
    Species(usize),
    Observable(usize),
    /// A robot's memory (`memory visits = 0` in a behaviour's robot block).
    Memory(usize),
}

/// `memory visits = 0` in a behaviour's `robot` block.
#[derive(Clone, Debug)]
pub struct MemoryDef {
    pub name: Ident,
    pub initial: Expr,
}

#[derive(Clone, Debug, Default)]
pub struct Model {
    pub params: Vec<ParamDef>,
    pub lets: Vec<LetDef>,
    pub fns: Vec<FnDef>,
    pub size: Option<Expr>,
    pub species: Vec<SpeciesDef>,
    /// Robot memory, over every behaviour (robot back-ends run one behaviour).
    pub memory: Vec<MemoryDef>,
    pub reactions: Vec<ast::Reaction>,
    /// Every behaviour as written (its transitions are also in `reactions`).
    pub behaviours: Vec<ast::Behaviour>,
    pub events: Vec<ast::TimedEvent>,
    /// Lint codes the scenario accepts (`allow SW104`), with where they are written.
    pub allowed: Vec<crate::span::Spanned<String>>,
    pub experiment: ast::Experiment,
    pub symbols: BTreeMap<String, Symbol>,
    /// A scenario that chooses imports by a parameter (`import M when p == v`): this model
    /// is its variant at the parameter's default, and here is every variant (this one too).
    pub alternatives: Option<Alternatives>,
}

/// The variants of a scenario whose imports are chosen by the parameter `param`: one
/// checked model per value some `import ... when param == value` names.
#[derive(Clone, Debug)]
pub struct Alternatives {
    pub param: String,
    pub variants: Vec<Variant>,
}

/// The scenario with the imports chosen where `param` is `value`.
#[derive(Clone, Debug)]
pub struct Variant {
    pub value: f64,
    pub model: Model,
    /// The back-end inputs this variant reads, where first read (as `Checked::inputs_read`).
    pub inputs_read: Vec<(String, crate::span::Span)>,
}

impl Alternatives {
    pub fn variant(&self, value: f64) -> Option<&Variant> {
        self.variants.iter().find(|v| v.value == value)
    }
}

impl Model {
    /// Apply `change` to this model and to every variant of it, as a command-line setting
    /// (`--track`, `--max-events`) must hold in every condition.
    pub fn change_every_variant(&mut self, mut change: impl FnMut(&mut Model)) {
        if let Some(alt) = &mut self.alternatives {
            for v in &mut alt.variants {
                change(&mut v.model);
            }
        }
        change(self);
    }

    pub fn param_index(&self, name: &str) -> Option<usize> {
        match self.symbols.get(name) {
            Some(Symbol::Param(i)) => Some(*i),
            _ => None,
        }
    }
}
