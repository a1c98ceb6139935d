//! Shared by the benchmarks: a plan from scenario text, and numeric settings from the
//! environment.

use std::path::Path;

use swarmlang::experiment::{Overrides, prepare};
use swarmlang::ir::Plan;

/// The first condition's plan of a scenario given as text (named `benches/NAME`).
pub fn plan_from_text(name: &str, text: String) -> Plan {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("benches")
        .join(name);
    let loaded =
        swarmlang::loader::load_source(&path, text).unwrap_or_else(|(_, e)| panic!("{e:?}"));
    let checked = swarmlang::check::check(&loaded);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    let x = prepare(&checked.model, &Overrides::default()).unwrap_or_else(|e| panic!("{e:?}"));
    x.conditions.into_iter().next().unwrap().plan
}

pub fn env_or(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}
