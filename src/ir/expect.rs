//! An experiment's expectations as lowered for one condition: what a run's result is
//! compared with, in base units. `experiment::expect` tests them over the runs.
//! May import: foundation.

use crate::span::Span;

/// The outcome time of a run (from `times from`), what `mean(decision_time)` reads.
pub const DECISION_TIME: &str = "decision_time";

#[derive(Clone, Debug, PartialEq)]
pub enum Quantity {
    /// The share of runs with this outcome (index into the plan's outcome classes).
    Share(usize),
    /// The mean outcome time.
    DecisionTime,
    /// The mean of observable k at the stop.
    Final(usize),
    /// The mean of observable k at the sampling time with this index.
    Sampled { observable: usize, sample: usize },
    /// The mean of each run's first value minus its second (neither a share).
    Difference(Box<Quantity>, Box<Quantity>),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// `> value` (strict) or `>= value`.
    Above { value: f64, strict: bool },
    /// `< value` (strict) or `<= value`.
    Below { value: f64, strict: bool },
    /// `within centre +- tolerance`: [lo, hi].
    Within { lo: f64, hi: f64 },
}

impl Bound {
    /// Whether a value meets the claim.
    pub fn holds(self, v: f64) -> bool {
        match self {
            Bound::Above { value, strict } => v > value || (!strict && v == value),
            Bound::Below { value, strict } => v < value || (!strict && v == value),
            Bound::Within { lo, hi } => (lo..=hi).contains(&v),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expectation {
    /// Which `expect` entry of the experiment (in file order) this is.
    pub entry: usize,
    /// The claim as the summary shows it, e.g. `share(correct) >= 0.95`.
    pub text: String,
    pub quantity: Quantity,
    pub bound: Bound,
    pub span: Span,
}
