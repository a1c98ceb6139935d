//! The experiment runner: expands the sweep into conditions, lowers each, runs every
//! replicate (in parallel, each on its own seeded stream) and gathers the results in a fixed
//! order, so results are identical for any number of threads. With `--out`, runs are kept
//! on disk as they finish (`keep`) instead of in memory.
//! May import: everything below it (foundation to `backend`); runs through the back-end
//! registry, never a back-end by name.

mod diagnose;
mod variants;
pub use variants::{model_of, prepare_variant};
pub mod expect;
pub mod interrupt;
pub mod keep;
pub mod merge;
pub mod output;
pub mod shard;
pub mod slurm;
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
    /// The names of `params`, in order: the model's (a scenario that chooses imports by a
    /// parameter has other parameters in other conditions).
    pub param_names: std::sync::Arc<[String]>,
    pub plan: Plan,
    /// Identifies the condition's random streams: a hash of the values of the parameters
    /// the model reads (and those the file sweeps), so a condition pinned with `--set`
    /// draws exactly what it drew in the sweep, and an unused parameter changes no draw.
    pub key: u64,
}

/// SplitMix64-fold of the bit patterns of the values the plan was lowered from (its
/// `params_read`) and of the swept parameters, in declaration order. A swept parameter
/// counts even when nothing reads it, so its conditions stay independent samples; the
/// file's sweep list, not the one `--set` shortened, decides, so pinning a swept value
/// keeps its key. When every parameter is read this is the fold over all of them.
fn condition_key(model: &Model, plan: &Plan, params: &[f64]) -> u64 {
    let swept = |i: usize| {
        let name = &model.params[i].name.node;
        model.experiment.sweeps.iter().any(|s| s.name.node == *name)
    };
    (0..params.len())
        .filter(|i| plan.params_read.binary_search(i).is_ok() || swept(*i))
        .fold(0x5157_4152_4D4C_414E, |h, i| {
            crate::rng::mix(h ^ params[i].to_bits())
        })
}

#[derive(Clone, Debug)]
pub struct Experiment {
    pub settings: Settings,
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
/// A scenario that chooses imports by a parameter is prepared variant by variant
/// (module `variants`).
pub fn prepare(model: &Model, overrides: &Overrides) -> Result<Experiment, Vec<Diagnostic>> {
    match &model.alternatives {
        Some(alt) => variants::prepare(model, alt, overrides),
        None => prepare_one(model, overrides),
    }
}

/// [`prepare`] for one model (a variant, or a scenario that chooses nothing).
fn prepare_one(model: &Model, overrides: &Overrides) -> Result<Experiment, Vec<Diagnostic>> {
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
    let mut elements = 0;
    let param_names: std::sync::Arc<[String]> =
        model.params.iter().map(|p| p.name.node.clone()).collect();
    for (index, swept) in grid(&settings).into_iter().enumerate() {
        let mut fixed = overrides.params.clone();
        for (axis, v) in settings.sweeps.iter().zip(&swept) {
            fixed.insert(axis.param, *v);
        }
        let result = lower::resolve_params(model, &fixed)
            .and_then(|params| Ok((backend::lower(model, &params, settings.backend)?, params)));
        match result {
            Ok((plan, params)) => {
                elements += plan.net.species.len() + plan.net.reactions.len();
                if elements > MAX_PREPARED_ELEMENTS {
                    return Err(vec![too_many_elements(model, index + 1, elements)]);
                }
                let swept = settings
                    .sweeps
                    .iter()
                    .map(|a| a.name.clone())
                    .zip(swept)
                    .collect();
                let key = condition_key(model, &plan, &params);
                conditions.push(Condition {
                    index,
                    swept,
                    params,
                    param_names: param_names.clone(),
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
    check_results(model, &settings, &conditions)?;
    let pinned = overrides
        .params
        .iter()
        .map(|(i, v)| (model.params[*i].name.node.clone(), *v))
        .collect();
    Ok(Experiment {
        settings,
        conditions,
        pinned,
    })
}

/// Runs are kept in memory until they are summarised: refuse sizes that cannot fit.
pub const MAX_RUNS: u64 = 50_000_000;

/// The conditions a sweep may have. Each is lowered to its own plan (a few KB for the
/// smallest scenario) before any runs, all of them held: the largest shipped sweep has 77;
/// 3.2 x 10^7 conditions exhausted memory while the grid was listed.
pub const MAX_CONDITIONS: u64 = 100_000;

/// The species and reactions the plans of all conditions may hold together: about 700
/// bytes each once compiled (2 x 10^6 took 1.5 GB), so this is about 3 GB, where a sweep
/// of `n` up to 10^5 over `species C[i in 1..n]` would hold 5 x 10^9. It admits one
/// condition at the limit of its families (`lower::MAX_INDEX_TUPLES`) and a little more.
/// Shipped sweeps hold at most 6,237.
pub const MAX_PREPARED_ELEMENTS: usize = 4_000_000;

/// The memory the results of all runs may take (the samples and tracks every run keeps
/// until the summary, and the runs themselves), estimated before running. Past a few GB
/// the system kills the process (an abort, not a diagnostic) on ordinary machines; the
/// largest shipped experiment keeps about 0.04 GB.
pub const MAX_RESULT_BYTES: f64 = 4e9;

fn check_size(model: &Model, settings: &Settings) -> Result<(), Vec<Diagnostic>> {
    let conditions = settings
        .sweeps
        .iter()
        .fold(1u64, |n, a| n.saturating_mul(a.values.len() as u64));
    if conditions > MAX_CONDITIONS {
        let sizes: Vec<String> = settings
            .sweeps
            .iter()
            .map(|a| format!("{} values of `{}`", a.values.len(), a.name))
            .collect();
        let mut d = Diagnostic::error(
            "SW008",
            format!(
                "the sweep has {conditions} conditions ({}); the limit is {MAX_CONDITIONS}",
                sizes.join(" x ")
            ),
        );
        for s in &model.experiment.sweeps {
            d = d.at(s.span, "swept here");
        }
        if d.labels.is_empty()
            && let Some(span) = model.experiment.span
        {
            d = d.at(span, "too many conditions");
        }
        return Err(vec![d.help(
            "sweep fewer values, pin some parameters with `--set`, or split the sweep over several files",
        )]);
    }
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

fn too_many_elements(model: &Model, done: usize, elements: usize) -> Diagnostic {
    let mut d = Diagnostic::error(
        "SW008",
        format!(
            "the plans of the sweep's first {done} conditions already hold {elements} species and reactions; the limit for all conditions together is {MAX_PREPARED_ELEMENTS}"
        ),
    );
    for s in &model.experiment.sweeps {
        d = d.at(s.span, "swept here");
    }
    if d.labels.is_empty()
        && let Some(span) = model.experiment.span
    {
        d = d.at(span, "too large");
    }
    d.help("sweep fewer values or smaller families, or split the sweep over several files")
}

/// What the runs of one condition keep, estimated in bytes: each run's result, its
/// samples (a time and every observable) and its tracked poses.
fn result_bytes(plan: &Plan, replicates: u64) -> f64 {
    use crate::ir::TrackedRobot;
    use std::mem::size_of;
    let samples = crate::ir::time_grid::most_points(plan.sample_every, plan.horizon);
    let observables = plan.observables.len() as f64;
    let per_sample = (size_of::<(f64, Vec<f64>)>() + 16) as f64 + 8.0 * observables;
    let poses = plan
        .backend
        .as_ref()
        .map_or(0.0, |b| b.tracked_per_run(plan.horizon));
    let cells = plan
        .backend
        .as_ref()
        .map_or(0.0, |b| b.tracked_field_cells(plan.horizon));
    let tracks = poses * size_of::<TrackedRobot>() as f64 + cells;
    let run = (size_of::<RunResult>() + size_of::<(usize, u64)>()) as f64
        + 8.0 * (observables + plan.net.species.len() as f64);
    replicates as f64 * (run + samples * per_sample + tracks)
}

/// Refuse an experiment whose results could not be held (see [`MAX_RESULT_BYTES`]).
fn check_results(
    model: &Model,
    settings: &Settings,
    conditions: &[Condition],
) -> Result<(), Vec<Diagnostic>> {
    let bytes: f64 = conditions
        .iter()
        .map(|c| result_bytes(&c.plan, settings.replicates))
        .sum();
    if bytes <= MAX_RESULT_BYTES {
        return Ok(());
    }
    let x = &model.experiment;
    let at = x
        .replicates
        .as_ref()
        .map(|e| (e.span, "replicates"))
        .or_else(|| x.sample_every.as_ref().map(|e| (e.span, "sampling")))
        .or_else(|| x.span.map(|s| (s, "this experiment")));
    let mut d = Diagnostic::error(
        "SW008",
        format!(
            "the results of {} runs ({} x {} replicates) would take about {:.1} GB of memory; the limit is {:.0} GB",
            conditions.len() as u64 * settings.replicates,
            match conditions.len() {
                1 => "1 condition".to_string(),
                n => format!("{n} conditions"),
            },
            settings.replicates,
            bytes / 1e9,
            MAX_RESULT_BYTES / 1e9
        ),
    );
    if let Some((span, what)) = at {
        d = d.at(
            span,
            format!("{what}: every run's samples and tracks are kept"),
        );
    }
    Err(vec![d.help(
        "use fewer replicates or conditions (`--replicates`, `--set`), sample or track less often, or stop earlier",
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
    let reps = x.settings.replicates;
    let jobs: Vec<(usize, u64)> = (0..x.conditions.len())
        .flat_map(|c| (0..reps).map(move |k| (c, k)))
        .collect();
    let mut flat = run_jobs(x, &jobs, threads, progress)?.into_iter();
    let runs = x
        .conditions
        .iter()
        .map(|_| flat.by_ref().take(reps as usize).collect())
        .collect();
    Ok(Results { runs })
}

/// Run the given (condition, replicate) jobs on `threads` threads (0 = all cores); the
/// results in the jobs' order. Each job draws only from its own stream, so any subset
/// (a shard) gives exactly the runs the whole sweep gives for it.
pub fn run_jobs(
    x: &Experiment,
    jobs: &[(usize, u64)],
    threads: usize,
    progress: bool,
) -> Result<Vec<RunResult>, RunFailure> {
    let backend = backend::get(x.settings.backend);
    let bar = progress_bar(jobs.len() as u64, progress);
    let flat = thread_pool(threads).install(|| {
        jobs.par_iter()
            .map(|&(c, k)| {
                let r = run_job(x, backend, c, k);
                bar.inc(1);
                r
            })
            .collect()
    });
    bar.finish_and_clear();
    flat
}

/// Why a sweep whose runs are kept as they finish stopped before its last job.
#[derive(Debug)]
pub enum Stopped {
    /// A replicate failed (the jobs running beside it finished and were kept).
    Failed(RunFailure),
    /// A signal asked to stop ([`interrupt`]): no job was started after it.
    Interrupted(i32),
    /// A finished run could not be kept.
    Keep(String),
}

/// Run the jobs as [`run_jobs`] does, handing each run to `keep` as it finishes (in any
/// order) instead of collecting them, so no finished run waits in memory for the rest.
/// Stops at the first failure, failure to keep, or request to stop ([`interrupt`]); the
/// jobs running then still finish and are kept.
pub fn run_jobs_kept(
    x: &Experiment,
    jobs: &[(usize, u64)],
    threads: usize,
    progress: bool,
    keep: &(dyn Fn(usize, u64, &RunResult) -> Result<(), String> + Sync),
) -> Result<(), Stopped> {
    let backend = backend::get(x.settings.backend);
    let bar = progress_bar(jobs.len() as u64, progress);
    let done = thread_pool(threads).install(|| {
        jobs.par_iter().try_for_each(|&(c, k)| {
            if let Some(signal) = interrupt::requested() {
                return Err(Stopped::Interrupted(signal));
            }
            let run = run_job(x, backend, c, k).map_err(Stopped::Failed)?;
            bar.inc(1);
            keep(c, k, &run).map_err(Stopped::Keep)
        })
    });
    bar.finish_and_clear();
    done
}

/// Replicate `k` of condition `c`, on its own stream.
fn run_job(
    x: &Experiment,
    backend: &backend::Backend,
    c: usize,
    k: u64,
) -> Result<RunResult, RunFailure> {
    let mut rng = Stream::new(x.settings.seed, x.conditions[c].key, k);
    (backend.run)(&x.conditions[c].plan, &mut rng).map_err(|error| RunFailure {
        condition: c,
        replicate: k,
        error,
    })
}

fn thread_pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool can be built")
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
