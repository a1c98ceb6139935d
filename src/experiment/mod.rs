//! The experiment runner: expands the sweep into conditions, lowers each, runs every
//! replicate (in parallel, each on its own seeded stream) and gathers the results in a fixed
//! order, so results are identical for any number of threads.
//! May import: everything below it (foundation to `backend`); runs through the back-end
//! registry, never a back-end by name.

mod diagnose;
pub mod expect;
pub mod output;
pub mod snapshot;
pub mod stats;
pub mod summary;

use crate::backend;
use crate::check::Model;
use crate::diagnostic::Diagnostic;
use crate::ir::catalogue::{self, BackendInfo};
use crate::ir::{Plan, RunError, RunResult};
use crate::lower::{self, ParamValues, Settings};
use crate::rng::Stream;
pub use diagnose::{check_errors, lowering_errors_despite};
use rayon::prelude::*;
use std::collections::BTreeMap;

/// One point of the sweep.
#[derive(Clone, Debug)]
pub struct Condition {
    pub index: usize,
    /// The swept parameters and their values here (base units).
    pub swept: Vec<(String, f64)>,
    pub params: ParamValues,
    pub plan: Plan,
    /// Identifies the condition's random streams: a hash of every resolved parameter
    /// value, so a condition pinned with `--set` draws exactly what it drew in the sweep.
    pub key: u64,
}

/// SplitMix64-fold of the parameter values' bit patterns.
fn condition_key(params: &[f64]) -> u64 {
    params.iter().fold(0x5157_4152_4D4C_414E, |h, v| {
        crate::rng::mix(h ^ v.to_bits())
    })
}

#[derive(Clone, Debug)]
pub struct Experiment {
    pub settings: Settings,
    pub param_names: Vec<String>,
    pub conditions: Vec<Condition>,
    /// Parameters pinned with `--set` (name, value), shown in summaries.
    pub pinned: Vec<(String, f64)>,
}

/// What the command line may change.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// `--set name=value`, already resolved to parameter indices.
    pub params: BTreeMap<usize, f64>,
    pub replicates: Option<u64>,
    pub seed: Option<u64>,
    /// `--backend`: run on this back-end instead of the experiment's.
    pub backend: Option<&'static BackendInfo>,
}

/// Resolve settings and every condition's plan. All lowering errors are returned together.
pub fn prepare(model: &Model, overrides: &Overrides) -> Result<Experiment, Vec<Diagnostic>> {
    if model.experiment.span.is_none() {
        let d = Diagnostic::error("SW009", "the scenario declares no experiment, so there is nothing to run")
            .help("add an `experiment { ... stop when t >= T }` block, or import this file as a module from a scenario");
        return Err(vec![d]);
    }
    let mut settings = match lower::settings(model) {
        Ok(s) => s,
        Err(mut errors) => {
            // Report the default condition's problems too: users see every error at once.
            if let Err(more) = lower::resolve_params(model, &overrides.params)
                .and_then(|p| backend::lower(model, &p, &catalogue::SSA))
            {
                errors.extend(more);
            }
            crate::diagnostic::normalise(&mut errors);
            return Err(errors);
        }
    };
    settings
        .sweeps
        .retain(|axis| !overrides.params.contains_key(&axis.param));
    if let Some(b) = overrides.backend {
        settings.backend = b;
    }
    settings.replicates = overrides.replicates.unwrap_or(settings.replicates);
    settings.seed = overrides.seed.unwrap_or(settings.seed);
    check_size(model, &settings)?;
    let mut conditions = Vec::new();
    let mut errors = Vec::new();
    for (index, swept) in grid(&settings).into_iter().enumerate() {
        let mut fixed = overrides.params.clone();
        for (axis, v) in settings.sweeps.iter().zip(&swept) {
            fixed.insert(axis.param, *v);
        }
        let result = lower::resolve_params(model, &fixed)
            .and_then(|params| Ok((backend::lower(model, &params, settings.backend)?, params)));
        match result {
            Ok((plan, params)) => {
                let swept = settings
                    .sweeps
                    .iter()
                    .map(|a| a.name.clone())
                    .zip(swept)
                    .collect();
                let key = condition_key(&params);
                conditions.push(Condition {
                    index,
                    swept,
                    params,
                    plan,
                    key,
                });
            }
            Err(mut e) => errors.append(&mut e),
        }
        if errors.len() > 50 {
            break;
        }
    }
    crate::diagnostic::normalise(&mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }
    let param_names = model.params.iter().map(|p| p.name.node.clone()).collect();
    let pinned = overrides
        .params
        .iter()
        .map(|(i, v)| (model.params[*i].name.node.clone(), *v))
        .collect();
    Ok(Experiment {
        settings,
        param_names,
        conditions,
        pinned,
    })
}

/// Runs are kept in memory until they are summarised: refuse sizes that cannot fit.
pub const MAX_RUNS: u64 = 50_000_000;

fn check_size(model: &Model, settings: &Settings) -> Result<(), Vec<Diagnostic>> {
    let conditions = settings
        .sweeps
        .iter()
        .fold(1u64, |n, a| n.saturating_mul(a.values.len() as u64));
    let runs = conditions.saturating_mul(settings.replicates);
    if runs <= MAX_RUNS {
        return Ok(());
    }
    let mut d = Diagnostic::error(
        "SW008",
        format!(
            "the experiment asks for {runs} runs ({conditions} conditions x {} replicates); the limit is {MAX_RUNS}",
            settings.replicates
        ),
    );
    if let Some(span) = model.experiment.span {
        d = d.at(span, "too many runs");
    }
    Err(vec![d.help(
        "reduce the replicates or the sweep, or split the sweep over several files",
    )])
}

/// The cartesian product of the sweep axes, first axis slowest.
fn grid(settings: &Settings) -> Vec<Vec<f64>> {
    let mut points = vec![vec![]];
    for axis in &settings.sweeps {
        points = points
            .into_iter()
            .flat_map(|p| {
                axis.values
                    .iter()
                    .map(move |v| [p.clone(), vec![*v]].concat())
            })
            .collect();
    }
    points
}

/// A replicate that failed at run time (e.g. a propensity went negative).
#[derive(Clone, Debug)]
pub struct RunFailure {
    pub condition: usize,
    pub replicate: u64,
    pub error: RunError,
}

pub struct Results {
    /// `runs[c][k]`: condition c, replicate k.
    pub runs: Vec<Vec<RunResult>>,
}

/// Run every replicate of every condition on `threads` threads (0 = all cores).
pub fn run(x: &Experiment, threads: usize, progress: bool) -> Result<Results, RunFailure> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool can be built");
    let backend = backend::get(x.settings.backend);
    let reps = x.settings.replicates;
    let jobs: Vec<(usize, u64)> = (0..x.conditions.len())
        .flat_map(|c| (0..reps).map(move |k| (c, k)))
        .collect();
    let bar = progress_bar(jobs.len() as u64, progress);
    let flat: Result<Vec<RunResult>, RunFailure> = pool.install(|| {
        jobs.par_iter()
            .map(|&(c, k)| {
                let mut rng = Stream::new(x.settings.seed, x.conditions[c].key, k);
                let plan = &x.conditions[c].plan;
                let r = (backend.run)(plan, &mut rng);
                bar.inc(1);
                r.map_err(|error| RunFailure {
                    condition: c,
                    replicate: k,
                    error,
                })
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut flat = flat?.into_iter();
    let runs = x
        .conditions
        .iter()
        .map(|_| flat.by_ref().take(reps as usize).collect())
        .collect();
    Ok(Results { runs })
}

fn progress_bar(len: u64, show: bool) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    let style =
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} replicates ({eta} left)")
            .expect("a valid template");
    bar.set_style(style);
    bar
}
