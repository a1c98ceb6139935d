//! Preparing a scenario that chooses imports by a parameter (`import M when p == v`): each
//! value of `p` the run takes (its sweep, a `--set`, else its default) is prepared on the
//! variant checked for it, with `p` pinned there, and the conditions are put back in the
//! order of the whole sweep, as if one model had them all. A condition's random streams
//! are keyed as in any sweep (by the values its own variant reads, `p` among the swept), so
//! `--set p=v` reproduces the conditions of that value exactly.
//! May import: what `experiment` may.

use super::{Condition, Experiment, Overrides, prepare_one};
use crate::check::Model;
use crate::check::model::Alternatives;
use crate::diagnostic::{Diagnostic, format_number};
use crate::lower;

pub fn prepare(
    model: &Model,
    alt: &Alternatives,
    overrides: &Overrides,
) -> Result<Experiment, Vec<Diagnostic>> {
    let Some(chooser) = model.param_index(&alt.param) else {
        return prepare_one(model, overrides);
    };
    // The settings of the default variant hold the file's sweep, the chooser's axis among it.
    let full = match lower::settings(model) {
        Ok(s) => s,
        Err(_) => return prepare_one(model, overrides),
    };
    let axis = full.sweeps.iter().position(|a| a.param == chooser);
    let values: Vec<f64> = match (overrides.params.get(&chooser), axis) {
        (Some(v), _) => vec![*v],
        (None, Some(a)) => full.sweeps[a].values.clone(),
        (None, None) => return prepare_one(model, overrides),
    };
    let mut parts = Vec::new();
    let mut errors = Vec::new();
    for v in &values {
        let Some(variant) = alt.variant(*v) else {
            errors.push(unchosen(&alt.param, *v));
            continue;
        };
        match prepare_one(
            &variant.model,
            &pinned(model, &variant.model, overrides, &alt.param, *v),
        ) {
            Ok(x) => parts.push((*v, x)),
            Err(mut e) => errors.append(&mut e),
        }
    }
    crate::diagnostic::normalise(&mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }
    let mut axes = full.sweeps;
    axes.retain(|a| !overrides.params.contains_key(&a.param));
    let mut x = merge(parts, axes, &alt.param);
    x.pinned = overrides
        .params
        .iter()
        .map(|(i, v)| (model.params[*i].name.node.clone(), *v))
        .collect();
    Ok(x)
}

/// The conditions of one variant alone, with the chooser pinned to its value (what the
/// linter checks a variant against).
pub fn prepare_variant(
    model: &Model,
    alt: &Alternatives,
    variant: &crate::check::model::Variant,
) -> Result<Experiment, Vec<Diagnostic>> {
    prepare_one(
        &variant.model,
        &pinned(
            model,
            &variant.model,
            &Overrides::default(),
            &alt.param,
            variant.value,
        ),
    )
}

/// The model a condition was prepared from: the variant chosen by its value of the
/// choosing parameter, or `model` itself when the scenario chooses nothing.
pub fn model_of<'a>(model: &'a Model, c: &Condition) -> &'a Model {
    let Some(alt) = &model.alternatives else {
        return model;
    };
    c.param_names
        .iter()
        .position(|n| *n == alt.param)
        .and_then(|i| alt.variant(c.params[i]))
        .map_or(model, |v| &v.model)
}

/// `--set p=v` for a value no import is chosen for.
fn unchosen(param: &str, v: f64) -> Diagnostic {
    Diagnostic::error(
        "SW024",
        format!("no import is chosen where `{param}` = {}", format_number(v)),
    )
    .help(format!(
        "`{param}` chooses the scenario's imports: give it a value an `import ... when {param} == ...` names"
    ))
}

/// The command line's overrides for `variant`, by parameter name (the variants number
/// their parameters differently; one the variant lacks has nothing to set there), with the
/// chooser pinned to `value`.
fn pinned(
    model: &Model,
    variant: &Model,
    overrides: &Overrides,
    param: &str,
    value: f64,
) -> Overrides {
    let mut params: std::collections::BTreeMap<usize, f64> = overrides
        .params
        .iter()
        .filter_map(|(i, v)| Some((variant.param_index(&model.params[*i].name.node)?, *v)))
        .collect();
    if let Some(i) = variant.param_index(param) {
        params.insert(i, value);
    }
    Overrides {
        params,
        ..overrides.clone()
    }
}

/// One experiment of the variants' conditions, in the order of the whole sweep `axes`
/// (first axis slowest, the chooser's among them unless `--set` pinned it), numbered anew.
fn merge(parts: Vec<(f64, Experiment)>, axes: Vec<lower::SweepAxis>, param: &str) -> Experiment {
    let at = axes.iter().position(|a| a.name == param);
    let mut parts = parts.into_iter();
    let (v0, mut x) = parts.next().expect("at least one variant was prepared");
    let mut conditions: Vec<(f64, Condition)> = x.conditions.drain(..).map(|c| (v0, c)).collect();
    for (v, part) in parts {
        conditions.extend(part.conditions.into_iter().map(|c| (v, c)));
    }
    let mut conditions: Vec<Condition> = conditions
        .into_iter()
        .map(|(v, mut c)| {
            if let Some(a) = at {
                c.swept.insert(a.min(c.swept.len()), (param.to_string(), v));
            }
            c
        })
        .collect();
    // Each variant lists its conditions in grid order; sorting by the position of every
    // swept value (stable) restores the order of the one grid.
    let rank = |c: &Condition| -> Vec<usize> {
        c.swept
            .iter()
            .zip(&axes)
            .map(|((_, v), a)| a.values.iter().position(|w| w == v).unwrap_or(usize::MAX))
            .collect()
    };
    conditions.sort_by_cached_key(rank);
    for (i, c) in conditions.iter_mut().enumerate() {
        c.index = i;
    }
    x.conditions = conditions;
    x.settings.sweeps = axes;
    x
}
