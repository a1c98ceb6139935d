//! Index families expanded at the parameters' default values, for tools that show a
//! model's elements one by one rather than run them (`swarm graph --expand`): the tuples
//! of a binder list, the indices a reference names for one tuple, and the value of an
//! expression where it folds to a constant.

use super::Lowerer;
use crate::ast::{Binders, Expr};
use crate::check::Model;
use crate::diagnostic::Diagnostic;
use crate::ir::Ex;

/// A lowerer over the default parameter values (import overrides included).
pub struct Expander<'a> {
    lw: Lowerer<'a>,
}

impl<'a> Expander<'a> {
    pub fn new(model: &'a Model) -> Self {
        Expander {
            lw: Lowerer::new(model, vec![None; model.params.len()]),
        }
    }

    /// Every index tuple of `b` that passes its guard (empty, with an error kept, when
    /// the bounds do not evaluate or are too many).
    pub fn tuples(&mut self, b: &Binders) -> Vec<Vec<i64>> {
        self.lw.enumerate(b).unwrap_or_default()
    }

    /// The indices `indices` name with `b`'s variables bound to `tuple`.
    pub fn indices(&mut self, b: &Binders, tuple: &[i64], indices: &[Expr]) -> Option<Vec<i64>> {
        self.lw
            .with_indices(b, tuple, |lw| indices.iter().map(|e| lw.index(e)).collect())
    }

    /// The value of `e` with `b`'s variables bound to `tuple`, if it is a constant (a rate
    /// that depends on time is not).
    pub fn value(&mut self, b: &Binders, tuple: &[i64], e: &Expr) -> Option<f64> {
        match self.lw.with_indices(b, tuple, |lw| lw.ex(e))? {
            Ex::Const(v) => Some(v),
            _ => None,
        }
    }

    /// The problems met while expanding (bounds that do not evaluate, indices that are
    /// not whole numbers).
    pub fn into_errors(self) -> Vec<Diagnostic> {
        self.lw.errors
    }
}
