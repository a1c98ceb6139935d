//! How the model's elements are named in a diagram: source text as written (rates, index
//! ranges), or, expanded, each element's indices.

use crate::ast::{Binders, RateLaw, SpeciesRef};
use crate::diagnostic::format_number;
use crate::source::SourceMap;

/// `i in 1..n, j in 1..n` as written.
pub fn ranges(src: &SourceMap, b: &Binders) -> String {
    let vars: Vec<String> = b
        .vars
        .iter()
        .map(|v| {
            format!(
                "{} in {}..{}",
                v.name.node,
                src.slice(v.lo.span),
                src.slice(v.hi.span)
            )
        })
        .collect();
    vars.join(", ")
}

/// `name[i, j]` (the binder variables), or `name` without binders.
pub fn generic(name: &str, b: &Binders) -> String {
    if b.vars.is_empty() {
        return name.to_string();
    }
    let vars: Vec<&str> = b.vars.iter().map(|v| v.name.node.as_str()).collect();
    format!("{name}[{}]", vars.join(", "))
}

/// `name[1, 2]` for one index tuple (`name` for none).
pub fn element(name: &str, tuple: &[i64]) -> String {
    if tuple.is_empty() {
        return name.to_string();
    }
    let parts: Vec<String> = tuple.iter().map(i64::to_string).collect();
    format!("{name}[{}]", parts.join(", "))
}

/// A reference as written (`C[j]`).
pub fn reference(src: &SourceMap, r: &SpeciesRef) -> String {
    src.slice(r.span).to_string()
}

/// `rate k * v[i]` as written, or with its value when expanded and constant.
pub fn law(src: &SourceMap, law: &RateLaw, value: Option<f64>) -> String {
    let (word, e) = match law {
        RateLaw::MassAction(e) => ("rate", e),
        RateLaw::Propensity(e) => ("propensity", e),
    };
    match value {
        Some(v) => format!("{word} {}", format_number(v)),
        None => format!("{word} {}", src.slice(e.span)),
    }
}

/// `where j != i` as written, if the binders have a guard.
pub fn guard(src: &SourceMap, b: &Binders) -> Option<String> {
    b.guard
        .as_ref()
        .map(|g| format!("where {}", src.slice(g.span)))
}
