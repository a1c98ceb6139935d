//! Scenarios that choose imports by a parameter (`import M with {...} when p == v`): which
//! values the parameter takes (the `when`s, its default, its sweep), and one checked model
//! per value, each of the scenario with the imports chosen for it. Every variant is checked;
//! a problem found in some variants only says where (`in the conditions where p = v`).
//! May import: what `check` may (the loader's units).

use super::model::{Alternatives, Variant};
use super::{Checked, check_units};
use crate::ast::{self, ExprKind, Item, SweepValues, UnaryOp};
use crate::diagnostic::{Diagnostic, format_number};
use crate::loader::{Loaded, Unit};
use std::collections::BTreeMap;

/// The parameter that chooses imports and the values it is checked at, its default first.
pub struct Choice {
    pub param: String,
    pub values: Vec<f64>,
}

/// The choice the scenario file makes, if any; errors when it cannot be made.
pub fn choice(loaded: &Loaded) -> Result<Option<Choice>, Vec<Diagnostic>> {
    let Some(root) = loaded.units.first() else {
        return Ok(None);
    };
    let whens: Vec<&ast::ImportWhen> = root
        .ast
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Import(imp) => imp.when.as_ref(),
            _ => None,
        })
        .collect();
    let Some(first) = whens.first() else {
        return Ok(None);
    };
    let param = &first.param.node;
    let mut errors: Vec<Diagnostic> = whens
        .iter()
        .filter(|w| w.param.node != *param)
        .map(|w| {
            Diagnostic::error(
                "SW024",
                format!(
                    "imports are chosen by one parameter: `{param}` above, `{}` here",
                    w.param.node
                ),
            )
            .at(w.param.span, "a second choosing parameter")
            .at(first.param.span, "the first")
            .help(format!(
                "choose every import by `{param}` (one value per combination of behaviours)"
            ))
        })
        .collect();
    let mut values: Vec<f64> = vec![];
    for w in whens.iter().filter(|w| w.param.node == *param) {
        if !values.contains(&w.value) {
            values.push(w.value);
        }
    }
    let chosen = |v: f64| values.contains(&v);
    let listed = || {
        values
            .iter()
            .map(|v| format_number(*v))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let Some(def) = root.ast.items.iter().find_map(|i| match i {
        Item::Param(a) if a.name.node == *param => Some(a),
        _ => None,
    }) else {
        errors.push(
            Diagnostic::error(
                "SW024",
                format!("`{param}` chooses imports but is not a parameter of this file"),
            )
            .at(first.param.span, "not declared here")
            .help(format!(
                "declare it in the scenario file, e.g. `param {param} = {}`",
                format_number(values[0])
            )),
        );
        return Err(errors);
    };
    let default = match plain_number(&def.value) {
        Some(v) if chosen(v) => Some(v),
        Some(v) => {
            errors.push(no_import(param, v, def.value.span, &listed()));
            None
        }
        None => {
            errors.push(
                Diagnostic::error(
                    "SW024",
                    format!("`{param}` chooses imports, so its value must be one plain number"),
                )
                .at(def.value.span, "not a plain number")
                .help(format!("write one of the chosen values: {}", listed())),
            );
            None
        }
    };
    for sweep in swept(root, param) {
        match &sweep.values {
            SweepValues::List(list) => {
                for e in list {
                    match plain_number(e) {
                        Some(v) if chosen(v) => {}
                        Some(v) => errors.push(no_import(param, v, e.span, &listed())),
                        None => errors.push(
                            Diagnostic::error(
                                "SW024",
                                format!(
                                    "`{param}` chooses imports, so it is swept over plain numbers"
                                ),
                            )
                            .at(e.span, "not a plain number")
                            .help(format!("list the chosen values: {}", listed())),
                        ),
                    }
                }
            }
            SweepValues::Range { .. } => errors.push(
                Diagnostic::error(
                    "SW024",
                    format!("`{param}` chooses imports, so it is swept over a list"),
                )
                .at(sweep.span, "a range")
                .help(format!("write `sweep {param} in [{}]`", listed())),
            ),
        }
    }
    match default {
        Some(d) if errors.is_empty() => {
            values.retain(|v| *v != d);
            values.insert(0, d);
            Ok(Some(Choice {
                param: param.clone(),
                values,
            }))
        }
        _ => Err(errors),
    }
}

fn no_import(param: &str, v: f64, at: crate::span::Span, listed: &str) -> Diagnostic {
    Diagnostic::error(
        "SW024",
        format!("no import is chosen where `{param}` = {}", format_number(v)),
    )
    .at(at, "no `import ... when` names this value")
    .help(format!("the imports are chosen for {param} = {listed}"))
}

/// The sweeps of `param` in the scenario file's experiment.
fn swept<'a>(root: &'a Unit, param: &'a str) -> impl Iterator<Item = &'a ast::Sweep> {
    root.ast
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Experiment(x) => Some(&x.sweeps),
            _ => None,
        })
        .flatten()
        .filter(move |s| s.name.node == param)
}

/// A literal without a unit, maybe negated.
fn plain_number(e: &ast::Expr) -> Option<f64> {
    match &e.node {
        ExprKind::Number(v, d) if d.is_none() => Some(*v),
        ExprKind::Unary(UnaryOp::Neg, inner) => plain_number(inner).map(|v| -v),
        _ => None,
    }
}

/// Check every variant; the result is the default's model, carrying all of them, with the
/// diagnostics of all (once each; those of some variants only say which).
pub fn check_each(loaded: &Loaded, choice: Choice) -> Checked {
    let checked: Vec<(f64, Checked)> = choice
        .values
        .iter()
        .map(|v| {
            let units: Vec<Unit> = loaded
                .units
                .iter()
                .filter(|u| u.chosen_when.as_ref().is_none_or(|w| w.value == *v))
                .cloned()
                .collect();
            (*v, check_units(&units))
        })
        .collect();
    let diagnostics = tagged_diagnostics(&choice.param, &checked);
    // The chooser is read by the imports' `when`s.
    let used = checked
        .iter()
        .flat_map(|(_, c)| c.used.clone())
        .chain([choice.param.clone()])
        .collect();
    let variants: Vec<Variant> = checked
        .into_iter()
        .map(|(value, c)| Variant {
            value,
            model: c.model,
            inputs_read: c.inputs_read,
        })
        .collect();
    let mut model = variants[0].model.clone();
    let inputs_read = variants[0].inputs_read.clone();
    model.alternatives = Some(Alternatives {
        param: choice.param,
        variants,
    });
    Checked {
        model,
        diagnostics,
        used,
        inputs_read,
    }
}

/// Each variant's diagnostics once; one that not every variant has names the value.
fn tagged_diagnostics(param: &str, checked: &[(f64, Checked)]) -> Vec<Diagnostic> {
    let key = |d: &Diagnostic| (d.code, d.message.clone(), d.primary_span());
    let mut seen: BTreeMap<_, usize> = BTreeMap::new();
    for (_, c) in checked {
        for d in &c.diagnostics {
            *seen.entry(key(d)).or_default() += 1;
        }
    }
    let mut out: Vec<Diagnostic> = vec![];
    let mut told = std::collections::BTreeSet::new();
    for (v, c) in checked {
        for d in &c.diagnostics {
            let k = key(d);
            if seen[&k] == checked.len() {
                if told.insert(k) {
                    out.push(d.clone());
                }
            } else {
                let mut d = d.clone();
                d.message = format!(
                    "{} (in the conditions where {param} = {})",
                    d.message,
                    format_number(*v)
                );
                out.push(d);
            }
        }
    }
    crate::diagnostic::normalise(&mut out);
    out
}
