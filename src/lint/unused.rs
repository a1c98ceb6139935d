//! SW101 unused-parameter, SW102 unused-species, SW107 unused-definition.
//!
//! **What it does.** Reports parameters, species, `let` values and functions that nothing
//! refers to.
//!
//! **Why is this bad.** An unused parameter is usually a typo elsewhere (`kapa` for
//! `kappa`), and sweeping it silently changes nothing. An unused species is dead state.
//!
//! **Example.** `param tau0 = 5 s` in a file whose rates never mention `tau0`.
//!
//! Only the scenario's own definitions are checked, and only in a scenario (a file with an
//! experiment): a module's definitions are its interface, used by the files importing it.

use super::Context;
use crate::diagnostic::Diagnostic;

/// Whether a definition at `span` is the scenario's own and unused.
fn unused_here(linted: &Context, name: &crate::ast::Ident) -> bool {
    let is_scenario = linted.checked.model.experiment.span.is_some();
    is_scenario && name.span.file == 0 && !linted.checked.used.contains(&name.node)
}

pub fn parameters(linted: &Context) -> Vec<Diagnostic> {
    let m = &linted.checked.model;
    m.params
        .iter()
        .filter(|p| unused_here(linted, &p.name))
        .map(|p| {
            Diagnostic::warning(
                "SW101",
                format!("parameter `{}` is never used", p.name.node),
            )
            .at(p.name.span, "unused parameter")
            .help("remove it, or check for a misspelt use")
        })
        .collect()
}

pub fn species(linted: &Context) -> Vec<Diagnostic> {
    let m = &linted.checked.model;
    m.species
        .iter()
        .filter(|s| !linted.checked.used.contains(&s.name.node))
        .map(|s| {
            Diagnostic::warning(
                "SW102",
                format!(
                    "species `{}` takes part in no reaction and is never observed",
                    s.name.node
                ),
            )
            .at(s.name.span, "unused species")
        })
        .collect()
}

pub fn definitions(linted: &Context) -> Vec<Diagnostic> {
    let m = &linted.checked.model;
    let lets = m.lets.iter().map(|l| (&l.name, "value"));
    let fns = m.fns.iter().map(|f| (&f.name, "function"));
    lets.chain(fns)
        .filter(|(n, _)| unused_here(linted, n))
        .map(|(n, kind)| {
            Diagnostic::warning("SW107", format!("{kind} `{}` is never used", n.node))
                .at(n.span, format!("unused {kind}"))
        })
        .collect()
}
