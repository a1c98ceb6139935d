//! `swarm run FILE`: runs the declared experiment (its sweep and replicates), prints the
//! summary, and with `--out DIR` writes CSV files and a manifest, keeping each run on disk
//! as it finishes (`experiment::keep`) so a failed or interrupted sweep continues with
//! `--resume`; with `--shard I/N` runs one shard of the sweep into `--out` for `swarm merge`.

use super::{EXIT_FAILURE, EXIT_OK, EXIT_USAGE, fail, kept};
use crate::ast::{ExprKind, UnaryOp};
use crate::check::Model;
use crate::experiment::{self, Overrides, keep, output, shard, summary};
use crate::ir::catalogue;
use std::path::PathBuf;

/// What names a sweep: the scenario and what the command line changes in it (shared by
/// `swarm run` and `swarm slurm`).
#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// The scenario file
    pub file: PathBuf,
    /// Pin a parameter, e.g. `--set kappa=0.9` or `--set tau0=5s` (removes it from the sweep)
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Replicates per condition (overrides the file)
    #[arg(long, allow_hyphen_values = true, value_parser = whole("replicates"))]
    pub replicates: Option<u64>,
    /// Master seed (overrides the file)
    #[arg(long, allow_hyphen_values = true, value_parser = whole("seed"))]
    pub seed: Option<u64>,
    /// Back-end (overrides the file): `ssa`, `kilobot` or `points`
    #[arg(long)]
    pub backend: Option<String>,
}

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Worker threads (0 = one per core); results do not depend on it
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Write replicates.csv, conditions.csv, trajectories.csv and manifest.json here (each
    /// run is kept in the hidden `.DIR.runs/` beside it as it finishes, until then)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace a non-empty --out directory
    #[arg(long)]
    pub force: bool,
    /// Run only shard I of N of the sweep's (condition, replicate) jobs, e.g. `--shard 3/8`,
    /// and write its runs to --out for `swarm merge`
    #[arg(long, value_name = "I/N", requires = "out")]
    pub shard: Option<String>,
    /// Continue a sweep that stopped (a failed replicate, an interruption): run only the
    /// replicates whose runs it did not keep, then write --out. With --shard: skip the run
    /// when --out already holds this shard complete (verified against its manifest);
    /// replace an unfinished or failed attempt
    #[arg(long, requires = "out")]
    pub resume: bool,
    /// The ssa back-end's event cap for this run (its `max_events` setting, replacing the
    /// file's): it decides only whether a run may finish, never what a finished run drew,
    /// so runs kept under another cap are resumed with it
    #[arg(long, value_name = "N")]
    pub max_events: Option<String>,
    /// After the run, draw the scenario's plots into DIR/plots/ (needs --out)
    #[arg(long, requires = "out")]
    pub plot: bool,
    /// Track every robot's pose (and the fields) on this grid, e.g. `--track 1s`, as a
    /// `track every` in the experiment would (agent back-ends; replaces the file's)
    #[arg(long, value_name = "INTERVAL", conflicts_with = "shard")]
    pub track: Option<String>,
}

/// A checked scenario with the command line's overrides, and its sources; or the exit
/// code after reporting why not.
pub(super) fn load_sweep(
    a: &SweepArgs,
) -> Result<(crate::source::SourceMap, Model, Overrides), i32> {
    let (sources, checked) = crate::check::load_and_check(&a.file);
    let checked = match checked {
        Ok(c) if !c.has_errors() => c,
        Ok(c) => return Err(fail(&sources, &c.diagnostics)),
        Err(e) => return Err(fail(&sources, &e)),
    };
    let usage = |msg: String| {
        eprintln!("error: {msg}");
        EXIT_USAGE
    };
    let backend = match a.backend.as_deref().map(|b| (b, catalogue::find(b))) {
        None => None,
        Some((_, Some(info))) => Some(info),
        Some((b, None)) => {
            return Err(usage(format!(
                "unknown or unavailable back-end `{b}` (available: {})",
                catalogue::names()
            )));
        }
    };
    if a.replicates == Some(0) {
        return Err(usage("--replicates must be at least 1".into()));
    }
    let model = chosen_by_set(checked.model, &a.set);
    let params = parse_sets(&model, &a.set).map_err(usage)?;
    let overrides = Overrides {
        params,
        replicates: a.replicates,
        seed: a.seed,
        backend,
    };
    Ok((sources, model, overrides))
}

/// Prepare the loaded sweep, reporting lowering errors against `sources`.
pub(super) fn prepare(
    sources: &crate::source::SourceMap,
    model: &Model,
    overrides: &Overrides,
) -> Result<experiment::Experiment, i32> {
    experiment::prepare(model, overrides).map_err(|e| fail(sources, &e))
}

pub fn execute(a: RunArgs) -> i32 {
    let (mut sources, mut model, overrides) = match load_sweep(&a.sweep) {
        Ok(l) => l,
        Err(code) => return code,
    };
    if let Some(every) = &a.track
        && let Err(code) = track_override(&mut sources, &mut model, &overrides, every)
    {
        return code;
    }
    if let Some(cap) = &a.max_events
        && let Err(code) = max_events_override(&mut sources, &mut model, &overrides, cap)
    {
        return code;
    }
    if a.threads > 1024 {
        eprintln!("error: --threads {} is more than 1024", a.threads);
        return EXIT_USAGE;
    }
    let shard = match a.shard.as_deref().map(shard::Shard::parse).transpose() {
        Ok(s) => s,
        Err(msg) => {
            eprintln!("error: {msg}");
            return EXIT_USAGE;
        }
    };
    // Held until the results are written: a second run to the same directory is refused
    // now, not after computing everything.
    let mut out = None;
    let _lock = match (&shard, &a.out) {
        (None, Some(dir)) => match output::claim_destination(dir, a.force) {
            Ok((abs, lock)) => {
                out = Some(abs);
                Some(lock)
            }
            Err(msg) => {
                eprintln!("error: {msg}");
                return EXIT_USAGE;
            }
        },
        (Some(_), Some(dir)) => match output::lock_destination(dir) {
            Ok(lock) => Some(lock),
            Err(msg) => {
                eprintln!("error: {msg}");
                return EXIT_USAGE;
            }
        },
        _ => None,
    };
    let x = match prepare(&sources, &model, &overrides) {
        Ok(x) => x,
        Err(code) => return code,
    };
    for w in empty_families(&model, &x)
        .into_iter()
        .chain(still_robots(&model, &x))
    {
        eprintln!("warning: {w}");
    }
    let threads = if a.threads == 0 {
        rayon::current_num_threads()
    } else {
        a.threads
    };
    let prov = output::Provenance::new(
        &a.sweep.file.display().to_string(),
        &sources,
        std::env::args().collect(),
        threads,
    );
    match (shard, &a.out, out) {
        (Some(s), Some(dir), _) => run_shard(&a, &x, s, &prov, dir),
        (None, Some(dir), Some(abs)) => run_kept(&a, &x, &prov, dir, &abs),
        _ => run_in_memory(&a, &x),
    }
}

fn show_progress() -> bool {
    use std::io::IsTerminal;
    std::io::stderr().is_terminal()
}

/// The whole sweep without --out: the summary on stdout.
fn run_in_memory(a: &RunArgs, x: &experiment::Experiment) -> i32 {
    match experiment::run(x, a.threads, show_progress()) {
        Ok(results) => {
            print_summary(a, x, &results);
            EXIT_OK
        }
        Err(f) => {
            eprintln!("error: {}", shard::failure_text(&f));
            EXIT_FAILURE
        }
    }
}

/// The whole sweep into `dir` (`abs` once resolved): every run kept in `.DIR.runs/` as it
/// finishes, the summary and the output files written from the kept runs at the end and
/// the kept folder removed then. A failure or an interruption leaves the folder for
/// `--resume` and says so.
fn run_kept(
    a: &RunArgs,
    x: &experiment::Experiment,
    prov: &output::Provenance,
    dir: &std::path::Path,
    abs: &std::path::Path,
) -> i32 {
    let opts = keep::KeepOptions {
        resume: a.resume,
        force: a.force,
    };
    let mut kept = match kept::open(abs, x, prov, opts) {
        Ok(k) => k,
        Err(code) => return code,
    };
    let total = shard::total_jobs(x);
    if a.resume {
        kept::note_resumed(&kept, total);
    }
    experiment::interrupt::catch();
    let missing = kept.missing(x);
    let keep_run = |c: usize, k: u64, run: &crate::ir::RunResult| kept.keep(c, k, run);
    if let Err(stop) = experiment::run_jobs_kept(x, &missing, a.threads, show_progress(), &keep_run)
    {
        return kept::report_stop(&mut kept, total, dir, &stop);
    }
    let results = match kept.results(x) {
        Ok(r) => r,
        Err(msg) => {
            eprintln!("error: {msg}; pass --force to discard the kept runs and run again");
            return EXIT_FAILURE;
        }
    };
    let summaries = print_summary(a, x, &results);
    if let Err(msg) = output::write_all(dir, a.force, x, &results, &summaries, prov) {
        eprintln!(
            "error: {msg}\nnote: the runs stay kept in `{}`: the same command with --resume writes them",
            kept.folder().display()
        );
        return EXIT_FAILURE;
    }
    if let Err(msg) = kept.remove() {
        eprintln!("warning: {msg}");
    }
    println!("\nwrote {}", dir.display());
    if a.plot {
        return super::plot::plot_into(dir);
    }
    EXIT_OK
}

/// Print the warnings and the summary of the runs; the summaries.
fn print_summary(
    a: &RunArgs,
    x: &experiment::Experiment,
    results: &experiment::Results,
) -> Vec<summary::ConditionSummary> {
    let summaries = summary::summarise_all(x, results);
    for w in summary::warnings(x, results) {
        eprintln!("warning: {w}");
    }
    print!(
        "{}",
        summary::render(&a.sweep.file.display().to_string(), x, &summaries)
    );
    summaries
}

/// One shard: its runs into `dir`, a line saying what it did (no summary: a shard holds
/// only part of each condition). Its runs are kept in `.DIR.runs/` as they finish, as a
/// whole sweep's are, so a failed or interrupted shard keeps them for `--resume`.
fn run_shard(
    a: &RunArgs,
    x: &experiment::Experiment,
    s: shard::Shard,
    prov: &output::Provenance,
    dir: &std::path::Path,
) -> i32 {
    let opts = shard::ShardOptions {
        threads: a.threads,
        progress: show_progress(),
        resume: a.resume,
        force: a.force,
    };
    let total = shard::total_jobs(x);
    let file = a.sweep.file.display();
    let abs = match std::path::absolute(dir) {
        Ok(p) => output::normalise(&p),
        Err(e) => {
            eprintln!("error: cannot resolve `{}`: {e}", dir.display());
            return EXIT_USAGE;
        }
    };
    let keep_opts = keep::KeepOptions {
        resume: a.resume,
        force: a.force,
    };
    let kept = match kept::open(&abs, x, prov, keep_opts) {
        Ok(k) => k,
        Err(code) => return code,
    };
    experiment::interrupt::catch();
    let run = |jobs: &[u64]| {
        let missing: Vec<(usize, u64)> = jobs
            .iter()
            .filter(|&&j| !kept.has(j))
            .map(|&j| shard::job(x, j))
            .collect();
        if a.resume {
            eprintln!(
                "note: resuming: {} of this shard's {} runs are kept in `{}`; running the other {}",
                jobs.len() - missing.len(),
                jobs.len(),
                kept.folder().display(),
                missing.len()
            );
        }
        let keep_run = |c: usize, k: u64, run: &crate::ir::RunResult| kept.keep(c, k, run);
        experiment::run_jobs_kept(x, &missing, a.threads, opts.progress, &keep_run)?;
        kept.runs_of(x, jobs).map_err(experiment::Stopped::Keep)
    };
    match shard::run_shard(x, s, prov, dir, &opts, run) {
        Ok(done) => {
            if let Err(msg) = kept.remove() {
                eprintln!("warning: {msg}");
            }
            let what = match done {
                shard::ShardDone::Ran(n) => format!("ran {n} of the sweep's {total} runs; wrote"),
                shard::ShardDone::AlreadyComplete(n) => {
                    format!("({n} of {total} runs) is already complete in")
                }
            };
            let skipped = matches!(done, shard::ShardDone::AlreadyComplete(_));
            println!(
                "{file}: shard {s} {what} {}{}",
                dir.display(),
                if skipped { "; skipped" } else { "" }
            );
            EXIT_OK
        }
        Err(shard::ShardError::Stopped(stop)) => {
            eprintln!(
                "error: {file}: shard {s}: {} (recorded in {})",
                shard::stop_text(&stop),
                dir.display()
            );
            kept::report_shard_stop(&kept, &stop)
        }
        Err(shard::ShardError::Output(msg)) => {
            eprintln!("error: {file}: shard {s}: {msg}");
            // Refused before running: an empty kept folder is not left behind.
            if kept.count() == 0
                && let Err(e) = kept.remove()
            {
                eprintln!("warning: {e}");
            }
            EXIT_FAILURE
        }
    }
}

/// `--track INTERVAL`: the experiment's `track every`, as if the file said it. The value
/// becomes a source of its own (`--track`), so the limits lowering applies to a tracking
/// interval point at it.
fn track_override(
    sources: &mut crate::source::SourceMap,
    model: &mut Model,
    overrides: &Overrides,
    every: &str,
) -> Result<(), i32> {
    let usage = |msg: String| {
        eprintln!("error: {msg}");
        EXIT_USAGE
    };
    let backend = backend_of(model, overrides);
    if !backend.agents {
        return Err(usage(format!(
            "--track: back-end `{}` has no robots to track (tracking needs `backend kilobot` or `backend points`)",
            backend.name
        )));
    }
    match parse_value(every) {
        Some((v, dim))
            if dim == crate::units::Dim::TIME || (v == 0.0 && dim == crate::units::Dim::NONE) => {}
        _ => {
            return Err(usage(format!(
                "--track: `{every}` is not a time (e.g. 1s, 500 ms, 2 min)"
            )));
        }
    }
    let file = sources.add(
        "--track".into(),
        std::path::PathBuf::from("--track"),
        every.to_string(),
    );
    let e = crate::syntax::parse_expr(file, every).map_err(|e| fail(sources, &e))?;
    model.change_every_variant(|m| m.experiment.world.track = Some(e.clone()));
    Ok(())
}

/// The back-end the run uses: `--backend`, else the experiment's, else ssa.
fn backend_of(model: &Model, overrides: &Overrides) -> &'static catalogue::BackendInfo {
    overrides
        .backend
        .or_else(|| catalogue::find(model.experiment.backend.as_ref()?.node.as_str()))
        .unwrap_or(&catalogue::SSA)
}

/// `--max-events N`: the ssa setting `max_events`, replacing the file's. The value becomes
/// a source of its own (`--max-events`), so lowering's range check points at it; the
/// provenance leaves it out (`output::NOT_RESULTS`): it changes no finished run.
fn max_events_override(
    sources: &mut crate::source::SourceMap,
    model: &mut Model,
    overrides: &Overrides,
    cap: &str,
) -> Result<(), i32> {
    let usage = |msg: String| {
        eprintln!("error: {msg}");
        EXIT_USAGE
    };
    let backend = backend_of(model, overrides);
    if backend.name != catalogue::SSA.name {
        return Err(usage(format!(
            "--max-events: only the ssa back-end caps a run's events; this run is on `{}`",
            backend.name
        )));
    }
    if !matches!(parse_value(cap), Some((_, dim)) if dim == crate::units::Dim::NONE) {
        return Err(usage(format!(
            "--max-events: `{cap}` is not a number of events (e.g. 1e10)"
        )));
    }
    let file = sources.add(
        "--max-events".into(),
        PathBuf::from("--max-events"),
        cap.to_string(),
    );
    let value = crate::syntax::parse_expr(file, cap).map_err(|e| fail(sources, &e))?;
    let at = |text: &str| crate::span::Spanned::new(text.to_string(), value.span);
    model.change_every_variant(|m| {
        let settings = &mut m.experiment.world.settings;
        for block in settings.iter_mut().filter(|b| b.name.node == "ssa") {
            block.entries.retain(|e| e.name.node != "max_events");
        }
        settings.push(crate::ast::SettingsBlock {
            name: at("ssa"),
            entries: vec![crate::ast::Assign {
                name: at("max_events"),
                value: value.clone(),
            }],
        });
    });
    Ok(())
}

/// A parser for a whole-number option that says what it takes (`--seed -1` otherwise gets
/// clap's tip to write `-- -1`, which does not work either).
fn whole(what: &'static str) -> impl Fn(&str) -> Result<u64, String> + Clone {
    move |s: &str| {
        s.trim().parse::<u64>().map_err(|_| {
            format!(
                "the {what} is a whole number from 0 to {}, not `{s}`",
                u64::MAX
            )
        })
    }
}

/// A kilobot experiment without `motion` whose behaviour has no motor action: its robots
/// stand still but for navigation after a transition (which, without exploring, often
/// never comes: msd 0), which a user who forgot the entry would not guess from the results.
fn still_robots(model: &Model, x: &experiment::Experiment) -> Option<String> {
    use crate::ir::program::Action;
    if x.settings.backend.name != "kilobot" || model.experiment.world.motion.is_some() {
        return None;
    }
    let program = x.conditions.first()?.plan.program()?;
    let drives = program
        .entry
        .iter()
        .chain(&program.during)
        .flatten()
        .any(|a| matches!(a, Action::Move { .. }));
    (!drives).then(|| "the kilobot experiment has no `motion` entry and its behaviour no motor action: robots stand still except while a transition's navigation (`after ... resample`, `go to`) drives them; add `motion random_walk(...)` (exploring, as in the thesis) or `motion straight`".to_string())
}

/// Species families with no element in some condition (`C[i in 1..n]` at n = 0 or -1):
/// legal, but almost always a mistaken value, so said once per family.
pub(super) fn empty_families(model: &Model, x: &experiment::Experiment) -> Vec<String> {
    let mut out = vec![];
    for s in model.species.iter().filter(|s| !s.binders.vars.is_empty()) {
        let name = &s.name.node;
        let empty: Vec<&experiment::Condition> = x
            .conditions
            .iter()
            .filter(|c| experiment::model_of(model, c).symbols.contains_key(name))
            .filter(|c| {
                !c.plan.net.species.iter().any(|sp| {
                    sp.strip_prefix(name.as_str())
                        .is_some_and(|r| r.starts_with('['))
                })
            })
            .collect();
        if let Some(c) = empty.first() {
            let values: Vec<String> = x
                .pinned
                .iter()
                .chain(c.swept.iter())
                .map(|(n, v)| format!("{n} = {}", crate::diagnostic::format_number(*v)))
                .collect();
            let at = if values.is_empty() {
                String::new()
            } else {
                format!(" (at {})", values.join(", "))
            };
            out.push(format!(
                "the species family `{name}` has no elements in {} of {} condition(s){at}: its index range is empty",
                empty.len(),
                x.conditions.len()
            ));
        }
    }
    out
}

/// A scenario that chooses imports by a parameter, with `--set` pinning that parameter to a
/// chosen value: that variant alone, so `--set` may name the parameters of its imports.
fn chosen_by_set(model: Model, sets: &[String]) -> Model {
    let Some(alt) = &model.alternatives else {
        return model;
    };
    let value = sets.iter().find_map(|s| {
        let (name, value) = s.split_once('=')?;
        (name.trim() == alt.param).then(|| parse_value(value))?
    });
    match value.and_then(|(v, _)| alt.variant(v)) {
        Some(v) => v.model.clone(),
        None => model,
    }
}

/// `--set name=...` for a parameter that only some chosen imports declare.
fn parameter_of_a_variant(model: &Model, name: &str) -> Option<String> {
    let alt = model.alternatives.as_ref()?;
    let values: Vec<String> = alt
        .variants
        .iter()
        .filter(|v| v.model.param_index(name).is_some())
        .map(|v| crate::diagnostic::format_number(v.value))
        .collect();
    let first = values.first()?;
    Some(format!(
        "--set: `{name}` is a parameter only where `{p}` = {}, the imports chosen there; pin one of them too, e.g. --set {p}={first}",
        values.join(" or "),
        p = alt.param
    ))
}

/// `name=value` pairs -> parameter overrides in base units, with clear errors.
pub fn parse_sets(
    model: &Model,
    sets: &[String],
) -> Result<std::collections::BTreeMap<usize, f64>, String> {
    let mut out = std::collections::BTreeMap::new();
    for s in sets {
        let Some((name, value)) = s.split_once('=') else {
            return Err(format!("--set `{s}`: expected NAME=VALUE"));
        };
        let name = name.trim();
        let Some(i) = model.param_index(name) else {
            if let Some(msg) = parameter_of_a_variant(model, name) {
                return Err(msg);
            }
            let hint =
                crate::diagnostic::suggest(name, model.params.iter().map(|p| p.name.node.as_str()))
                    .map(|s| format!("; did you mean `{s}`?"))
                    .unwrap_or_default();
            return Err(format!(
                "--set: the scenario has no parameter `{name}`{hint}"
            ));
        };
        if out.contains_key(&i) {
            return Err(format!(
                "--set: `{name}` is given twice; pin each parameter once"
            ));
        }
        if matches!(value.trim(), "true" | "false") {
            return Err(format!(
                "--set {name}: `{}` is a truth value, but `{name}` is {}",
                value.trim(),
                crate::check::Ty::Num(model.params[i].dim)
            ));
        }
        let (v, dim) = parse_value(value).ok_or_else(|| format!("--set {name}: `{value}` is not a number with an optional unit (e.g. 0.9, 5 s, 2min)"))?;
        let want = model.params[i].dim;
        if dim != want && v != 0.0 {
            // A bare number for a quantity: show it in the base unit (`--set dist=40` ->
            // `dist=40m`, which may not be what was meant, so the unit words are listed).
            let hint = match (dim.is_none(), crate::units::base_symbol(want)) {
                (true, unit) if !unit.is_empty() => format!(
                    "; give it a unit, e.g. `--set {name}={}{unit}` (units: s, ms, min, h, steps, ticks, m, cm, mm, /s)",
                    value.trim()
                ),
                _ => String::new(),
            };
            return Err(format!(
                "--set {name}: `{value}` is {}, but `{name}` is {}{hint}",
                crate::check::Ty::Num(dim),
                crate::check::Ty::Num(want)
            ));
        }
        out.insert(i, v);
    }
    Ok(out)
}

pub(super) fn parse_value(text: &str) -> Option<(f64, crate::units::Dim)> {
    let e = crate::syntax::parse_expr(0, text.trim()).ok()?;
    match e.node {
        ExprKind::Number(v, d) => Some((v, d)),
        ExprKind::Unary(UnaryOp::Neg, inner) => match inner.node {
            ExprKind::Number(v, d) => Some((-v, d)),
            _ => None,
        },
        ExprKind::Bool(b) => Some((if b { 1.0 } else { 0.0 }, crate::units::Dim::NONE)),
        _ => None,
    }
}
