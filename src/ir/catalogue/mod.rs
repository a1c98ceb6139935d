//! The back-end catalogue: every back-end's name, what it is, and its settings table
//! (`NAME { key = value, ... }` in an experiment). The front end reads it to check names,
//! units and blocks; lowering reads defaults and ranges. What a back-end *does* (its lower
//! and run hooks) is registered in `backend::REGISTRY`, one row per catalogue row.
//! May import: foundation (units, diagnostic).

pub mod field;
pub mod kilobot;
pub mod points;
pub mod ssa;

use crate::diagnostic::{Diagnostic, suggest};
use crate::span::Span;
use crate::units::Dim;

/// One `NAME { key = value }` setting of a back-end.
#[derive(Debug)]
pub struct Setting {
    pub name: &'static str,
    pub dim: Dim,
    /// Default, in base units.
    pub default: f64,
    pub min: f64,
    pub max: f64,
    pub integer: bool,
    pub what: &'static str,
}

/// A named per-robot value a back-end writes into every robot's expression context (a
/// sensor reading, a clock): behaviours read it by name in conditions, probabilities,
/// rates, memory changes and actions (`when site == 1`, `set q = site_quality`).
#[derive(Debug)]
pub struct Input {
    pub name: &'static str,
    pub dim: Dim,
    pub what: &'static str,
}

/// What the front end knows of a back-end.
#[derive(Debug)]
pub struct BackendInfo {
    /// `backend NAME` and the name of its settings block.
    pub name: &'static str,
    pub summary: &'static str,
    /// Runs an agent program (robot memory, arrival, trailing averages), not reactions.
    pub agents: bool,
    /// The keys of its `NAME { ... }` block (empty: the back-end has no block).
    pub settings: &'static [Setting],
    /// Columns it always records beside the observables, with their units (kilobot:
    /// `msd`); `mean(...)` in an `expect` may read them.
    pub records: &'static [(&'static str, Dim)],
    /// The per-robot inputs it provides (empty: its robots read none).
    pub inputs: &'static [Input],
    /// The world entries of thesis ch. 6 it can run (`field`, `deposit`, `box`, `items`);
    /// lowering rejects the others, naming the entry and the back-end.
    pub world_parts: &'static [&'static str],
}

impl PartialEq for BackendInfo {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl BackendInfo {
    /// The setting called `name`, if the back-end has one.
    pub fn setting(&self, name: &str) -> Option<&'static Setting> {
        self.settings.iter().find(|s| s.name == name)
    }

    /// The input called `name`, if its robots have one.
    pub fn input(&self, name: &str) -> Option<&'static Input> {
        self.inputs.iter().find(|i| i.name == name)
    }

    /// The unit of the column `name` it always records, if it records one.
    pub fn recorded(&self, name: &str) -> Option<Dim> {
        self.records
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, d)| *d)
    }
}

pub const SSA: BackendInfo = BackendInfo {
    name: "ssa",
    summary: "exact stochastic simulation (Gillespie) of the reaction network",
    agents: false,
    settings: ssa::SETTINGS,
    records: &[],
    inputs: &[],
    world_parts: &[],
};

pub const KILOBOT: BackendInfo = BackendInfo {
    name: "kilobot",
    summary: "simulated Kilobots: rigid-body physics, infrared messages and the ARK",
    agents: true,
    settings: kilobot::SETTINGS,
    records: kilobot::RECORDS,
    inputs: kilobot::INPUTS,
    world_parts: &["field", "deposit", "box", "items"],
};

pub const POINTS: BackendInfo = BackendInfo {
    name: "points",
    summary: "fast point agents on a periodic or walled arena, as DeMaMAS",
    agents: true,
    settings: points::SETTINGS,
    records: &[],
    inputs: &[],
    world_parts: &[],
};

/// Every back-end, in the order `swarm` lists them; the first is the default.
pub static CATALOGUE: &[&BackendInfo] = &[&SSA, &KILOBOT, &POINTS];

/// The back-end called `name`.
pub fn find(name: &str) -> Option<&'static BackendInfo> {
    CATALOGUE.iter().copied().find(|b| b.name == name)
}

/// The input called `name` of any back-end (the checker resolves input names against every
/// back-end's table; lowering rejects one the chosen back-end does not provide).
pub fn any_input(name: &str) -> Option<&'static Input> {
    CATALOGUE.iter().find_map(|b| b.input(name))
}

/// Every back-end's input names, for "did you mean".
pub fn input_names() -> impl Iterator<Item = &'static str> {
    CATALOGUE
        .iter()
        .flat_map(|b| b.inputs.iter().map(|i| i.name))
}

/// The back-end names, for messages.
pub fn names() -> String {
    CATALOGUE
        .iter()
        .map(|b| b.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The back-end called `name`, or the diagnostic for a name no back-end has.
pub fn lookup(name: &str, span: Span) -> Result<&'static BackendInfo, Diagnostic> {
    find(name).ok_or_else(|| {
        let hint = match suggest(name, CATALOGUE.iter().map(|b| b.name)) {
            Some(s) => format!("did you mean `{s}`? "),
            None => String::new(),
        };
        Diagnostic::error("SW009", format!("unknown back-end `{name}`"))
            .at(span, "not a back-end")
            .help(format!("{hint}available back-ends: {}", names()))
    })
}

#[cfg(test)]
mod tests {
    use super::CATALOGUE;

    /// A default outside its own range, or a fractional default of a whole-number setting,
    /// would make the back-end run a value no scenario could ask for.
    #[test]
    fn every_default_is_a_value_a_scenario_could_give() {
        for b in CATALOGUE {
            for (k, s) in b.settings.iter().enumerate() {
                let at = format!("{} {}", b.name, s.name);
                assert!((s.min..=s.max).contains(&s.default), "{at}");
                assert!(!s.integer || s.default.fract() == 0.0, "{at}");
                assert!(
                    b.settings[..k].iter().all(|o| o.name != s.name),
                    "{at} twice"
                );
            }
        }
    }

    /// Input names are unique over the catalogue: the checker resolves a name to one.
    #[test]
    fn input_names_are_unique() {
        let names: Vec<&str> = super::input_names().collect();
        for (k, n) in names.iter().enumerate() {
            assert!(!names[..k].contains(n), "{n} twice");
        }
    }
}
