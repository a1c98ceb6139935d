//! The abstract syntax tree of a scenario file, exactly as written (names unresolved, units
//! as literals). Produced by [`crate::syntax`], consumed by [`crate::check`].

use crate::span::{Span, Spanned};
use crate::units::Dim;

pub type Ident = Spanned<String>;
pub type Expr = Spanned<ExprKind>;

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A number in base units (seconds, metres) with its dimension.
    Number(f64, Dim),
    Bool(bool),
    Time,
    Name(String),
    /// `C[i, j]`: an element of a species or `let` family.
    Index(Ident, Vec<Expr>),
    Call(Ident, Vec<Expr>),
    Unary(UnaryOp, Box<Expr>),
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    If(Box<Expr>, Box<Expr>, Box<Expr>),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnaryOp {
    Neg,
    Not,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    And,
    Or,
}

impl BinaryOp {
    pub fn is_comparison(self) -> bool {
        matches!(
            self,
            Self::Eq | Self::Ne | Self::Lt | Self::Le | Self::Gt | Self::Ge
        )
    }
    pub fn is_logical(self) -> bool {
        matches!(self, Self::And | Self::Or)
    }
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Add => "+",
            Self::Sub => "-",
            Self::Mul => "*",
            Self::Div => "/",
            Self::Pow => "^",
            Self::Eq => "==",
            Self::Ne => "!=",
            Self::Lt => "<",
            Self::Le => "<=",
            Self::Gt => ">",
            Self::Ge => ">=",
            Self::And => "and",
            Self::Or => "or",
        }
    }
}

/// `i in 1..n`
#[derive(Clone, Debug, PartialEq)]
pub struct Binder {
    pub name: Ident,
    pub lo: Expr,
    pub hi: Expr,
}

/// `[i in 1..n, j in 1..n where j != i]`
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Binders {
    pub vars: Vec<Binder>,
    pub guard: Option<Expr>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SpeciesRef {
    pub name: Ident,
    pub indices: Vec<Expr>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    pub coefficient: Option<Expr>,
    pub species: SpeciesRef,
}

#[derive(Clone, Debug, PartialEq)]
pub enum RateLaw {
    /// `rate c`: mass action with constant c (see the language reference for the convention).
    MassAction(Expr),
    /// `propensity a`: the propensity itself.
    Propensity(Expr),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Reaction {
    pub name: Ident,
    pub binders: Binders,
    pub reactants: Vec<Term>,
    pub products: Vec<Term>,
    pub law: RateLaw,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Assign {
    pub name: Ident,
    pub value: Expr,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Import {
    pub path: Spanned<String>,
    pub overrides: Vec<Assign>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SweepValues {
    List(Vec<Expr>),
    Range {
        from: Box<Expr>,
        to: Box<Expr>,
        step: Box<Expr>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub name: Ident,
    pub values: SweepValues,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub name: Ident,
    /// `None` for `otherwise`.
    pub when: Option<Expr>,
}

#[derive(Clone, Debug, PartialEq, Default)]
pub struct Experiment {
    pub backend: Option<Ident>,
    pub replicates: Option<Expr>,
    pub seed: Option<Expr>,
    pub sweeps: Vec<Sweep>,
    pub stop: Option<Expr>,
    pub outcomes: Vec<Outcome>,
    pub observables: Vec<Assign>,
    pub sample_every: Option<Expr>,
    pub span: Option<Span>,
}

/// `at 25 s: X = 50`
#[derive(Clone, Debug, PartialEq)]
pub struct TimedEvent {
    pub time: Expr,
    pub assignments: Vec<(SpeciesRef, Expr)>,
    pub span: Span,
}

/// `states U = S, C[i in 1..n]`: a state and how many robots start in it (default 0).
#[derive(Clone, Debug, PartialEq)]
pub struct StateDecl {
    pub name: Ident,
    pub binders: Binders,
    pub initial: Option<Expr>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Trigger {
    /// `on message from C[i]`: a robot in this state hears one in `C[i]`.
    Message(SpeciesRef),
    /// `on discovery(i)`: the robot finds option i.
    Discovery(Expr),
}

/// `transition name[binders]: A -> B on ... rate r`
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    pub name: Ident,
    pub binders: Binders,
    pub from: SpeciesRef,
    pub to: SpeciesRef,
    pub trigger: Option<Trigger>,
    pub law: RateLaw,
    pub span: Span,
}

/// A probabilistic finite state machine.
#[derive(Clone, Debug, PartialEq)]
pub struct Behaviour {
    pub name: Ident,
    pub states: Vec<StateDecl>,
    pub transitions: Vec<Transition>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Import(Import),
    Param(Assign),
    Let {
        name: Ident,
        binders: Binders,
        value: Expr,
    },
    Fn {
        name: Ident,
        params: Vec<Ident>,
        body: Expr,
    },
    Size(Expr),
    Species {
        name: Ident,
        binders: Binders,
        initial: Expr,
    },
    Reaction(Reaction),
    At(TimedEvent),
    Behaviour(Box<Behaviour>),
    Experiment(Box<Experiment>),
}

/// One parsed file.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct File {
    pub items: Vec<Item>,
}
