//! One open document analysed as `swarm lint` would: loaded with its imports, checked and
//! linted, plus the parse tree of every loaded file (for names, hovers and completion).
//! Linting prepares every condition of the sweep, which can take most of a second for a
//! thesis-sized sweep, so it is a second step ([`Analysis::lint`]): the server publishes
//! the checker's diagnostics at once and the full list when no newer edit is waiting.

use crate::check::Checked;
use crate::diagnostic::Diagnostic;
use crate::source::SourceMap;
use crate::span::FileId;
use crate::syntax::cst;
use std::path::Path;

pub struct Analysis {
    pub sources: SourceMap,
    /// The parse tree of each loaded file (None where it does not parse).
    pub trees: Vec<Option<cst::Node>>,
    /// For each file, the import span (in its importer) that brought it in.
    pub imported_at: Vec<Option<crate::span::Span>>,
    pub checked: Option<Checked>,
    pub diagnostics: Vec<Diagnostic>,
    /// Whether `diagnostics` are the linter's (else the loader's or the checker's).
    pub linted: bool,
}

/// Analyse a document's text; its imports resolve from `path`. Never panics: a failure
/// inside the checker becomes one diagnostic, so the server keeps answering.
pub fn analyse(path: &Path, text: &str) -> Analysis {
    let run = std::panic::catch_unwind(|| analyse_unguarded(path, text));
    run.unwrap_or_else(|_| {
        let mut sources = SourceMap::default();
        sources.add(
            path.display().to_string(),
            path.to_path_buf(),
            text.to_string(),
        );
        Analysis {
            trees: vec![cst::parse_tree(0, text).ok()],
            imported_at: vec![None],
            sources,
            checked: None,
            diagnostics: vec![internal_error()],
            linted: true,
        }
    })
}

fn analyse_unguarded(path: &Path, text: &str) -> Analysis {
    let (loaded, load_errors) = match crate::loader::load_source(path, text.to_string()) {
        Ok(l) => (l, vec![]),
        Err((l, e)) => (l, e),
    };
    let (checked, diagnostics) = if load_errors.is_empty() {
        let checked = crate::check::check(&loaded);
        let diagnostics = checked.diagnostics.clone();
        (Some(checked), diagnostics)
    } else {
        (None, load_errors)
    };
    let linted = checked.is_none();
    let files = loaded.sources.files();
    let trees = files
        .iter()
        .enumerate()
        .map(|(id, f)| cst::parse_tree(id, &f.text).ok())
        .collect();
    let mut imported_at = vec![None; files.len()];
    for u in &loaded.units {
        imported_at[u.file] = u.imported_at;
    }
    Analysis {
        sources: loaded.sources,
        trees,
        imported_at,
        checked,
        diagnostics,
        linted,
    }
}

fn internal_error() -> Diagnostic {
    Diagnostic::error(
        "SW000",
        "internal error while checking this file (please report it)",
    )
}

impl Analysis {
    /// Replace the checker's diagnostics by the linter's (which include them).
    pub fn lint(&mut self) {
        if let Some(checked) = &self.checked {
            let linted = std::panic::catch_unwind(|| crate::lint::lint(checked));
            self.diagnostics = linted.unwrap_or_else(|_| vec![internal_error()]);
        }
        self.linted = true;
    }

    pub fn text(&self, file: FileId) -> &str {
        &self.sources.file(file).text
    }

    /// The span in the root file through which `file` was (transitively) imported.
    pub fn import_in_root(&self, mut file: FileId) -> Option<crate::span::Span> {
        for _ in 0..self.imported_at.len() {
            let span = self.imported_at.get(file).copied().flatten()?;
            if span.file == 0 {
                return Some(span);
            }
            file = span.file;
        }
        None
    }
}
