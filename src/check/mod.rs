//! The checker: merges the loaded units into one namespace (`collect`), then infers the type
//! and unit of every expression in its context (`infer`). All problems are reported at once.
//! May import: foundation, front end, `ir` (builtins, the back-end catalogue).

mod behaviour;
mod collect;
mod infer;
pub mod model;

pub use infer::subtracted_expectation;
pub use model::{Model, Symbol, Ty};

use crate::diagnostic::{self, Diagnostic};
use crate::loader::Loaded;
use std::collections::BTreeSet;

/// The result of checking: the model (when there is one to lint or lower), every diagnostic,
/// and which global names were used (for the unused-definition lints).
pub struct Checked {
    pub model: Model,
    pub diagnostics: Vec<Diagnostic>,
    pub used: BTreeSet<String>,
    /// Each back-end input the model reads (`pheromone_sectors`, `carrying`, ...), where it
    /// is first read.
    pub inputs_read: Vec<(String, crate::span::Span)>,
}

impl Checked {
    pub fn has_errors(&self) -> bool {
        diagnostic::has_errors(&self.diagnostics)
    }
}

pub fn check(loaded: &Loaded) -> Checked {
    let (mut model, mut diagnostics) = collect::collect(loaded);
    let (found, mut more) = infer::infer_model(&model);
    for (p, d) in model.params.iter_mut().zip(found.dims) {
        p.dim = d;
    }
    diagnostics.append(&mut more);
    diagnostic::normalise(&mut diagnostics);
    Checked {
        model,
        diagnostics,
        used: found.used,
        inputs_read: found.inputs_read,
    }
}

pub use crate::diagnostic::suggest;

/// Load and check a scenario file: the sources (for rendering) and the checked model, or the
/// diagnostics that stopped loading.
pub fn load_and_check(
    path: &std::path::Path,
) -> (
    crate::source::SourceMap,
    Result<Checked, Vec<crate::diagnostic::Diagnostic>>,
) {
    match crate::loader::load(path) {
        Ok(loaded) => {
            let checked = check(&loaded);
            (loaded.sources, Ok(checked))
        }
        Err((loaded, errors)) => (loaded.sources, Err(errors)),
    }
}
