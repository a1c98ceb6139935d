//! The linter: a registry of rules with stable codes, each in its own file with its doc.
//! Rules see the checked model and, when the file lowers cleanly, every sweep condition's
//! lowered plan, so value-dependent problems ("negative for kappa = 0.5") can be found.
//! May import: everything below it (foundation to `experiment`).

mod negative_rate;
mod never_fires;
mod production;
mod robot_probability;
mod stop_time;
mod unused;
mod world_inputs;

use crate::check::Checked;
use crate::diagnostic::{self, Diagnostic};
use crate::experiment::{self, Experiment};

/// One lint rule: its code (name, default severity and summary are its row in
/// [`crate::codes`]) and its check. The long description is the doc comment of the rule's
/// module.
pub struct Rule {
    pub code: &'static str,
    check: fn(&Context) -> Vec<Diagnostic>,
}

/// What rules look at.
pub struct Context<'a> {
    pub checked: &'a Checked,
    /// The lowered sweep, when the file has no errors.
    pub experiment: Option<&'a Experiment>,
}

pub const REGISTRY: &[Rule] = &[
    Rule {
        code: "SW101",
        check: unused::parameters,
    },
    Rule {
        code: "SW102",
        check: unused::species,
    },
    Rule {
        code: "SW103",
        check: negative_rate::check,
    },
    Rule {
        code: "SW104",
        check: never_fires::check,
    },
    Rule {
        code: "SW105",
        check: production::never_produced,
    },
    Rule {
        code: "SW106",
        check: production::never_consumed,
    },
    Rule {
        code: "SW107",
        check: unused::definitions,
    },
    Rule {
        code: "SW108",
        check: stop_time::check,
    },
    Rule {
        code: "SW109",
        check: robot_probability::check,
    },
    Rule {
        code: "SW110",
        check: world_inputs::check,
    },
];

/// Checker errors plus every lint rule's findings, sorted. A scenario that chooses imports
/// by a parameter is linted variant by variant, each against its own conditions.
pub fn lint(checked: &Checked) -> Vec<Diagnostic> {
    let Some(alt) = checked
        .model
        .alternatives
        .as_ref()
        .filter(|_| !checked.has_errors())
    else {
        return lint_one(checked, None);
    };
    let mut out = checked.diagnostics.clone();
    for v in &alt.variants {
        let one = Checked {
            model: v.model.clone(),
            diagnostics: vec![],
            used: checked.used.clone(),
            inputs_read: v.inputs_read.clone(),
        };
        let prepared = experiment::prepare_variant(&checked.model, alt, v);
        out.extend(lint_one(&one, Some(prepared)));
    }
    dedup(&mut out);
    diagnostic::normalise(&mut out);
    out
}

/// The same finding from several variants, once.
fn dedup(out: &mut Vec<Diagnostic>) {
    let mut seen = std::collections::BTreeSet::new();
    out.retain(|d| seen.insert((d.code, d.message.clone(), d.primary_span())));
}

/// [`lint`] of one model, against `prepared` when the caller prepared its conditions.
fn lint_one(
    checked: &Checked,
    prepared: Option<Result<experiment::Experiment, Vec<Diagnostic>>>,
) -> Vec<Diagnostic> {
    let mut out = checked.diagnostics.clone();
    // A module (no experiment block) is linted on its own definitions only.
    let is_module = checked.model.experiment.span.is_none();
    let prepared = if checked.has_errors() {
        out.extend(crate::experiment::lowering_errors_despite(checked));
        None
    } else if is_module {
        None
    } else {
        prepared
            .unwrap_or_else(|| experiment::prepare(&checked.model, &Default::default()))
            .map_err(|e| out.extend(e))
            .ok()
    };
    let linted = Context {
        checked,
        experiment: prepared.as_ref(),
    };
    for rule in REGISTRY {
        let allowed = checked.model.allowed.iter().any(|a| a.node == rule.code);
        if !allowed {
            out.extend((rule.check)(&linted));
        }
    }
    diagnostic::normalise(&mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::REGISTRY;
    use crate::codes::CODES;

    /// Every lint code in the table has exactly one rule, and every rule a lint code.
    #[test]
    fn the_registry_and_the_code_table_agree() {
        let lint_codes: Vec<&str> = CODES
            .iter()
            .filter(|c| c.is_lint())
            .map(|c| c.code)
            .collect();
        let rules: Vec<&str> = REGISTRY.iter().map(|r| r.code).collect();
        assert_eq!(lint_codes, rules);
    }

    #[test]
    fn codes_are_unique_and_sorted() {
        let codes: Vec<&str> = CODES.iter().map(|c| c.code).collect();
        let mut sorted = codes.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(codes, sorted);
    }
}
