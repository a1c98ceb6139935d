//! # swarmlang
//!
//! A declarative scenario language for swarm robotics and its interpreter.
//!
//! # Steps
//! 1. [`syntax`]: text -> spanned [`ast`] (the only code touching pest; grammar in `grammar/`).
//! 2. [`loader`]: the scenario and its `import`s, each parsed once, into a [`source::SourceMap`].
//! 3. [`check`]: names, arity, types and units -> a checked [`check::Model`].
//! 4. [`lint`]: a registry of rules with stable codes over the checked model and its sweep.
//! 5. [`lower`]: model + one condition's parameters -> a span-free [`lower::Plan`].
//! 6. [`ssa`]: the exact stochastic simulator runs a plan, one seeded stream per replicate;
//!    [`kilobot`] runs a plan's robot world (rapier2d physics, infrared messages, the ARK,
//!    behaviours compiled to robot controllers), also one stream per replicate.
//! 7. [`experiment`]: sweeps, replicates in parallel, summaries and output files.
//!
//! Diagnostics from every stage are [`diagnostic::Diagnostic`]s, rendered by miette at the edge.
//!
//! # Determinism contract
//! For a given scenario text, parameter overrides and seed, every result (outcomes, times,
//! counts, trajectories) is bit-for-bit identical whatever the number of threads: replicate
//! k of a condition draws only from its own stream `Stream::new(seed, key, k)`, where the
//! key hashes the condition's resolved parameter values (so pinning one condition of a
//! sweep with `--set` reproduces it exactly); conditions and reactions are iterated in
//! source order, and results are gathered in (condition, replicate) order.

pub mod agents;
pub mod ast;
pub mod check;
pub mod cli;
pub mod diagnostic;
pub mod experiment;
pub mod kilobot;
pub mod lint;
pub mod loader;
pub mod lower;
pub mod points;
pub mod source;
pub mod span;
pub mod ssa;
pub mod stdlib;
pub mod syntax;
pub mod units;

/// Load and check a scenario file: the sources (for rendering) and the checked model, or the
/// diagnostics that stopped loading.
pub fn load_and_check(
    path: &std::path::Path,
) -> (
    source::SourceMap,
    Result<check::Checked, Vec<diagnostic::Diagnostic>>,
) {
    match loader::load(path) {
        Ok(loaded) => {
            let checked = check::check(&loaded);
            (loaded.sources, Ok(checked))
        }
        Err((loaded, errors)) => (loaded.sources, Err(errors)),
    }
}

/// What `swarm check` reports: the checker's errors and, when there are none, those found
/// by lowering every condition of the sweep (indices out of range, invalid counts,
/// negative constant rates).
pub fn check_errors(c: &check::Checked) -> Vec<diagnostic::Diagnostic> {
    let mut errors: Vec<_> = c
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .cloned()
        .collect();
    if !errors.is_empty() {
        errors.extend(lowering_errors_despite(c));
    } else if c.model.experiment.span.is_some()
        && let Err(mut e) = experiment::prepare(&c.model, &Default::default())
    {
        errors.append(&mut e);
    }
    diagnostic::normalise(&mut errors);
    errors
}

/// When the checker found errors, lowering still runs so that value errors (an index out
/// of range, a count of 2.5, a negative rate) are reported with them; only those kinds are
/// kept, and none where the checker already flagged something, so one mistake is told once.
pub fn lowering_errors_despite(c: &check::Checked) -> Vec<diagnostic::Diagnostic> {
    const VALUE_ERRORS: &[&str] = &["SW007", "SW008", "SW020"];
    if c.model.experiment.span.is_none() {
        return vec![];
    }
    let flagged: Vec<span::Span> = c
        .diagnostics
        .iter()
        .filter_map(|d| d.primary_span())
        .collect();
    let same_place = |a: span::Span| {
        flagged
            .iter()
            .any(|b| a.file == b.file && a.start < b.end && b.start < a.end)
    };
    match experiment::prepare(&c.model, &Default::default()) {
        Ok(_) => vec![],
        Err(errors) => errors
            .into_iter()
            .filter(|d| {
                VALUE_ERRORS.contains(&d.code) && d.primary_span().is_some_and(|s| !same_place(s))
            })
            .collect(),
    }
}
