//! Experiment settings that hold for every condition: back-end, replicates, seed and the
//! sweep axes (each a parameter and its list of values, in base units).

use super::Lowerer;
use crate::ast::SweepValues;
use crate::check::Model;
use crate::diagnostic::Diagnostic;
use crate::ir::catalogue::{self, BackendInfo, CATALOGUE};

#[derive(Clone, Debug, PartialEq)]
pub struct SweepAxis {
    pub param: usize,
    pub name: String,
    pub values: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    pub backend: &'static BackendInfo,
    pub replicates: u64,
    pub seed: u64,
    pub sweeps: Vec<SweepAxis>,
    /// The `test` entries: the runs `swarm test` makes instead of the full experiment.
    pub test_runs: Vec<TestRunSettings>,
}

/// `test replicates 12 with sigma2 = 0`, resolved: the replicates and the pinned
/// parameters (index to value in base units), as `--replicates` and `--set` would give.
#[derive(Clone, Debug, PartialEq)]
pub struct TestRunSettings {
    pub replicates: u64,
    pub params: std::collections::BTreeMap<usize, f64>,
    /// As written, for the `swarm test` header (`replicates 12, sigma2 = 0`).
    pub text: String,
}

pub const DEFAULT_REPLICATES: u64 = 100;
pub const DEFAULT_SEED: u64 = 1;
const MAX_SWEEP_POINTS: usize = 100_000;

pub fn settings(model: &Model) -> Result<Settings, Vec<Diagnostic>> {
    let mut lw = Lowerer::new(model, vec![None; model.params.len()]);
    let x = &model.experiment;
    let backend = match &x.backend {
        None => CATALOGUE[0],
        Some(b) => catalogue::lookup(&b.node, b.span).unwrap_or_else(|d| {
            lw.error(d);
            CATALOGUE[0]
        }),
    };
    let replicates = x
        .replicates
        .as_ref()
        .map(|e| whole(&mut lw, e, "the number of replicates", 1))
        .unwrap_or(DEFAULT_REPLICATES);
    let seed = x
        .seed
        .as_ref()
        .map(|e| whole(&mut lw, e, "the seed", 0))
        .unwrap_or(DEFAULT_SEED);
    let sweeps = x
        .sweeps
        .iter()
        .filter_map(|s| axis(&mut lw, model, s))
        .collect();
    let test_runs = x
        .test_runs
        .iter()
        .filter_map(|r| test_run(&mut lw, model, r))
        .collect();
    if lw.errors.is_empty() {
        Ok(Settings {
            backend,
            replicates,
            seed,
            sweeps,
            test_runs,
        })
    } else {
        Err(lw.errors)
    }
}

fn test_run(lw: &mut Lowerer, model: &Model, r: &crate::ast::TestRun) -> Option<TestRunSettings> {
    let replicates = whole(lw, &r.replicates, "the number of test replicates", 1);
    let mut params = std::collections::BTreeMap::new();
    let mut text = format!("replicates {replicates}");
    for pin in &r.pins {
        let param = model.param_index(&pin.name.node)?;
        let value = lw.constant(&pin.value, "a pinned value")?;
        params.insert(param, value);
        let shown = crate::diagnostic::format_number(value);
        let shown = crate::units::with_symbol(shown, model.params[param].dim);
        text += &format!(", {} = {shown}", pin.name.node);
    }
    (replicates > 0).then_some(TestRunSettings {
        replicates,
        params,
        text,
    })
}

fn whole(lw: &mut Lowerer, e: &crate::ast::Expr, what: &str, min: i64) -> u64 {
    match lw.index(e) {
        Some(v) if v >= min => v as u64,
        Some(v) => {
            lw.error(
                Diagnostic::error("SW008", format!("{what} must be at least {min}, not {v}"))
                    .at(e.span, "out of range"),
            );
            0
        }
        None => 0,
    }
}

fn axis(lw: &mut Lowerer, model: &Model, s: &crate::ast::Sweep) -> Option<SweepAxis> {
    let param = model.param_index(&s.name.node)?;
    let values = match &s.values {
        SweepValues::List(vs) => vs
            .iter()
            .map(|v| lw.constant(v, "a swept value"))
            .collect::<Option<Vec<_>>>()?,
        SweepValues::Range { from, to, step } => {
            let (a, b, h) = (
                lw.constant(from, "a range start")?,
                lw.constant(to, "a range end")?,
                lw.constant(step, "a range step")?,
            );
            if h <= 0.0 || b < a || (b - a) / h > MAX_SWEEP_POINTS as f64 {
                lw.error(
                    Diagnostic::error(
                        "SW008",
                        format!("the range {a} to {b} step {h} is empty or too long"),
                    )
                    .at(s.span, "bad range")
                    .help("use `from to upto step h` with h > 0 and from <= upto"),
                );
                return None;
            }
            range(a, b, h)
        }
    };
    Some(SweepAxis {
        param,
        name: s.name.node.clone(),
        values,
    })
}

/// `a, a + h, ...` up to `b` inclusive, rounded to 12 significant digits so that
/// 0.1 steps print as 0.3 and not 0.30000000000000004.
pub fn range(a: f64, b: f64, h: f64) -> Vec<f64> {
    let n = ((b - a) / h + 1e-9).floor() as usize;
    (0..=n).map(|k| round12(a + k as f64 * h)).collect()
}

fn round12(v: f64) -> f64 {
    if v == 0.0 {
        return 0.0;
    }
    let digits = 12 - v.abs().log10().ceil() as i32;
    let scale = 10f64.powi(digits);
    let rounded = (v * scale).round() / scale;
    // Far from 1 the scale over- or underflows; keep the value as computed then.
    if rounded.is_finite() && rounded != 0.0 {
        rounded
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn ranges_are_inclusive_and_rounded() {
        assert_eq!(
            super::range(0.5, 1.0, 0.1),
            vec![0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
        );
        assert_eq!(super::range(1.0, 1.0, 5.0), vec![1.0]);
        assert_eq!(super::range(1e-300, 3e-300, 1e-300).len(), 3);
        assert!(
            super::range(1e-300, 3e-300, 1e-300)
                .iter()
                .all(|v| v.is_finite() && *v > 0.0)
        );
    }
}
