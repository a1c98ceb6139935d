//! The checker: merges the loaded units into one namespace (`collect`), then infers the type
//! and unit of every expression in its context (`infer`). All problems are reported at once.
//! May import: foundation, front end, `ir` (builtins, the back-end catalogue).

mod behaviour;
mod collect;
mod infer;
pub mod model;
mod variants;

pub use infer::subtracted_expectation;
pub use model::{Model, Symbol, Ty};

use crate::diagnostic::{self, Diagnostic};
use crate::loader::{Loaded, Unit};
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

/// Check a loaded scenario; one that chooses imports by a parameter is checked once per
/// value (module `variants`), its model the default's, carrying every variant.
pub fn check(loaded: &Loaded) -> Checked {
    match variants::choice(loaded) {
        Ok(None) => check_units(&loaded.units),
        Ok(Some(choice)) => variants::check_each(loaded, choice),
        Err(mut errors) => {
            // Checked with the imports chosen first, so the rest of the file still resolves.
            let first = loaded.units.iter().find_map(|u| u.chosen_when.as_ref());
            let units: Vec<Unit> = loaded
                .units
                .iter()
                .filter(|u| {
                    u.chosen_when
                        .as_ref()
                        .is_none_or(|w| first.is_some_and(|f| f.value == w.value))
                })
                .cloned()
                .collect();
            let mut checked = check_units(&units);
            // The choosing parameters are read by the `when`s.
            let choosers = loaded.units.iter().filter_map(|u| u.chosen_when.as_ref());
            checked.used.extend(choosers.map(|w| w.param.node.clone()));
            checked.diagnostics.append(&mut errors);
            diagnostic::normalise(&mut checked.diagnostics);
            checked
        }
    }
}

fn check_units(units: &[Unit]) -> Checked {
    let (mut model, mut diagnostics) = collect::collect(units);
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
