//! What `swarm check` and `swarm lint` report beyond the checker: the errors found by
//! preparing every condition of the sweep (lowering each for its back-end).
//! May import: everything below `experiment`.

use super::prepare;
use crate::check::Checked;
use crate::diagnostic::Diagnostic;

/// What `swarm check` reports: the checker's errors and, when there are none, those found
/// by lowering every condition of the sweep (indices out of range, invalid counts,
/// negative constant rates).
pub fn check_errors(c: &Checked) -> Vec<Diagnostic> {
    let mut errors: Vec<_> = c
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .cloned()
        .collect();
    if !errors.is_empty() {
        errors.extend(lowering_errors_despite(c));
    } else if c.model.experiment.span.is_some()
        && let Err(mut e) = prepare(&c.model, &Default::default())
    {
        errors.append(&mut e);
    }
    crate::diagnostic::normalise(&mut errors);
    errors
}

/// When the checker found errors, lowering still runs so that value errors (an index out
/// of range, a count of 2.5, a negative rate) are reported with them; only those kinds are
/// kept, and none where the checker already flagged something, so one mistake is told once.
pub fn lowering_errors_despite(c: &Checked) -> Vec<Diagnostic> {
    const VALUE_ERRORS: &[&str] = &["SW007", "SW008", "SW020"];
    if c.model.experiment.span.is_none() {
        return vec![];
    }
    let flagged: Vec<crate::span::Span> = c
        .diagnostics
        .iter()
        .filter_map(|d| d.primary_span())
        .collect();
    let same_place = |a: crate::span::Span| {
        flagged
            .iter()
            .any(|b| a.file == b.file && a.start < b.end && b.start < a.end)
    };
    match prepare(&c.model, &Default::default()) {
        Ok(_) => vec![],
        Err(errors) => errors
            .into_iter()
            .filter(|d| {
                VALUE_ERRORS.contains(&d.code) && d.primary_span().is_some_and(|s| !same_place(s))
            })
            .collect(),
    }
}
