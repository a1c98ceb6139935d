//! The linter: a registry of rules with stable codes, each in its own file with its doc.
//! Rules see the checked model and, when the file lowers cleanly, every sweep condition's
//! lowered plan, so value-dependent problems ("negative for kappa = 0.5") can be found.

mod negative_rate;
mod never_fires;
mod production;
mod robot_probability;
mod stop_time;
mod unused;

use crate::check::Checked;
use crate::diagnostic::{self, Diagnostic, Severity};
use crate::experiment::{self, Experiment};

/// One lint rule: its code, name, default severity and the one-line summary `swarm lint
/// --rules` prints. The long description is the doc comment of the rule's module.
pub struct Rule {
    pub code: &'static str,
    pub name: &'static str,
    pub severity: Severity,
    pub summary: &'static str,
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
        name: "unused-parameter",
        severity: Severity::Warning,
        summary: "a parameter is never used",
        check: unused::parameters,
    },
    Rule {
        code: "SW102",
        name: "unused-species",
        severity: Severity::Warning,
        summary: "a species takes part in no reaction and is never observed",
        check: unused::species,
    },
    Rule {
        code: "SW103",
        name: "negative-rate",
        severity: Severity::Error,
        summary: "a rate or propensity is negative for some value in the sweep",
        check: negative_rate::check,
    },
    Rule {
        code: "SW104",
        name: "reaction-never-fires",
        severity: Severity::Warning,
        summary: "a reaction's rate is always zero or it needs a species that is never present",
        check: never_fires::check,
    },
    Rule {
        code: "SW105",
        name: "species-never-produced",
        severity: Severity::Warning,
        summary: "no reaction or timed change ever increases a species",
        check: production::never_produced,
    },
    Rule {
        code: "SW106",
        name: "species-never-consumed",
        severity: Severity::Warning,
        summary: "no reaction ever decreases a species",
        check: production::never_consumed,
    },
    Rule {
        code: "SW107",
        name: "unused-definition",
        severity: Severity::Warning,
        summary: "a `let` value or function is never used",
        check: unused::definitions,
    },
    Rule {
        code: "SW108",
        name: "stop-reads-time",
        severity: Severity::Warning,
        summary: "the stop condition reads t other than through affine comparisons",
        check: stop_time::check,
    },
    Rule {
        code: "SW109",
        name: "robot-probability-out-of-range",
        severity: Severity::Warning,
        summary: "on robots, scale x rate can leave [0, 1] for some value in the sweep",
        check: robot_probability::check,
    },
];

/// The checker's codes, listed for `swarm lint --rules` (they are always errors).
pub const CHECKER_CODES: &[(&str, &str)] = &[
    ("SW000", "syntax error"),
    ("SW001", "undefined name (with a suggestion)"),
    ("SW002", "duplicate definition"),
    ("SW003", "wrong number of arguments or indices"),
    (
        "SW004",
        "wrong kind of value (truth value vs number, family vs element)",
    ),
    ("SW005", "unit mismatch"),
    ("SW006", "a constant context reads species or time"),
    ("SW007", "index out of range"),
    ("SW008", "invalid value (count, size, range, replicates)"),
    ("SW009", "experiment problem (back-end, stop condition)"),
    ("SW010", "cannot read the scenario file"),
    ("SW011", "cannot find or read an imported module"),
    ("SW012", "import cycle"),
    ("SW013", "module imported twice"),
    ("SW014", "definition in terms of itself"),
    (
        "SW015",
        "a transition names a state its behaviour does not have",
    ),
    (
        "SW016",
        "robot behaviour problem (unknown transition, a rate a robot cannot evaluate)",
    ),
    (
        "SW017",
        "robot world problem (no arena, bad placement, unknown kilobot setting)",
    ),
    ("SW020", "a constant rate is negative or not finite"),
];

/// Checker errors plus every lint rule's findings, sorted.
pub fn lint(checked: &Checked) -> Vec<Diagnostic> {
    let mut out = checked.diagnostics.clone();
    // A module (no experiment block) is linted on its own definitions only.
    let is_module = checked.model.experiment.span.is_none();
    let prepared = if checked.has_errors() {
        out.extend(crate::lowering_errors_despite(checked));
        None
    } else if is_module {
        None
    } else {
        experiment::prepare(&checked.model, &Default::default())
            .map_err(|e| out.extend(e))
            .ok()
    };
    let cx = Context {
        checked,
        experiment: prepared.as_ref(),
    };
    for rule in REGISTRY {
        let allowed = checked.model.allowed.iter().any(|a| a.node == rule.code);
        if !allowed {
            out.extend((rule.check)(&cx));
        }
    }
    diagnostic::normalise(&mut out);
    out
}
