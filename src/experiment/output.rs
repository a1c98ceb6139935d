//! Files written by `swarm run --out DIR`: `replicates.csv` (one row per run),
//! `conditions.csv` (one row per condition and outcome), `trajectories.csv` and
//! `series.csv` (per-run samples and their mean with a 95 % interval, when the
//! experiment samples), `positions.csv` (every robot's pose and state, when a kilobot
//! experiment tracks them), and `manifest.json` (everything needed to reproduce the
//! results).
//! Files are written into a temporary sibling directory that is renamed into place only
//! when everything succeeded, so a failure never leaves partial output.

use super::summary::{ConditionSummary, num, outcome_names};
use super::{Experiment, Results};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub struct Provenance {
    pub scenario: String,
    /// SHA-256 of every source file (root and imports), in load order.
    pub scenario_hash: String,
    pub command: Vec<String>,
    pub threads: usize,
}

/// Check before running that `dir` can receive the results: it must not be (or contain)
/// the current directory, must not be a file, and must be empty unless `force`.
pub fn check_destination(dir: &Path, force: bool) -> Result<PathBuf, String> {
    let abs =
        std::path::absolute(dir).map_err(|e| format!("cannot resolve `{}`: {e}", dir.display()))?;
    let abs = normalise(&abs);
    let cwd = std::env::current_dir()
        .map(|c| normalise(&c))
        .unwrap_or_default();
    if abs.parent().is_none() || cwd.starts_with(&abs) {
        return Err(format!(
            "refusing to write results to `{}`: it is or contains the current directory",
            dir.display()
        ));
    }
    if abs.is_file() {
        return Err(format!("`{}` is a file, not a directory", dir.display()));
    }
    let non_empty = abs.is_dir()
        && std::fs::read_dir(&abs)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true);
    if non_empty && !force {
        return Err(format!(
            "output directory `{}` exists and is not empty; pass --force to replace it",
            dir.display()
        ));
    }
    Ok(abs)
}

/// `a/./b/../c` -> `a/c`, without touching the file system.
fn normalise(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

pub fn write_all(
    dir: &Path,
    force: bool,
    x: &Experiment,
    r: &Results,
    summaries: &[ConditionSummary],
    prov: &Provenance,
) -> Result<(), String> {
    let dir = check_destination(dir, force)?;
    let tmp = temp_sibling(&dir);
    let result = write_into(&tmp, x, r, summaries, prov).and_then(|_| replace(&tmp, &dir));
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    result
}

/// A hidden sibling of the (absolute, normalised) destination.
fn temp_sibling(dir: &Path) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "out".into());
    dir.with_file_name(format!(".{name}.partial-{}", std::process::id()))
}

fn replace(tmp: &Path, dir: &Path) -> Result<(), String> {
    if dir.exists() {
        std::fs::remove_dir_all(dir)
            .map_err(|e| format!("cannot replace `{}`: {e}", dir.display()))?;
    }
    std::fs::rename(tmp, dir).map_err(|e| format!("cannot create `{}`: {e}", dir.display()))
}

fn write_into(
    tmp: &Path,
    x: &Experiment,
    r: &Results,
    summaries: &[ConditionSummary],
    prov: &Provenance,
) -> Result<(), String> {
    std::fs::create_dir_all(tmp).map_err(|e| format!("cannot create `{}`: {e}", tmp.display()))?;
    let write = |name: &str, text: String| {
        std::fs::write(tmp.join(name), text).map_err(|e| format!("cannot write {name}: {e}"))
    };
    write("replicates.csv", replicates_csv(x, r))?;
    write("conditions.csv", conditions_csv(x, summaries))?;
    if x.conditions.iter().any(|c| c.plan.sample_every.is_some()) {
        write("trajectories.csv", trajectories_csv(x, r))?;
        write("series.csv", series_csv(x, r))?;
    }
    if r.runs.iter().flatten().any(|run| !run.tracks.is_empty()) {
        write("positions.csv", positions_csv(x, r))?;
    }
    write("manifest.json", manifest(x, prov))
}

/// A CSV header field, quoted when it holds a comma (`C[1, 2]`) or a quote.
fn field(name: &str) -> String {
    if name.contains([',', '"']) {
        format!("\"{}\"", name.replace('"', "\"\""))
    } else {
        name.to_string()
    }
}

fn swept_header(x: &Experiment) -> String {
    x.settings
        .sweeps
        .iter()
        .map(|a| format!(",{}", a.name))
        .collect()
}

fn swept_values(c: &super::Condition) -> String {
    c.swept
        .iter()
        .map(|(_, v)| format!(",{}", num(*v)))
        .collect()
}

/// The observables' names (every condition has the same).
fn observable_names(x: &Experiment) -> Vec<&str> {
    x.conditions
        .first()
        .map(|c| c.plan.observables.iter().map(|(n, _)| n.as_str()).collect())
        .unwrap_or_default()
}

fn replicates_csv(x: &Experiment, r: &Results) -> String {
    let obs = observable_names(x);
    let mut out = format!(
        "condition{},replicate,outcome,stop_time,events{}\n",
        swept_header(x),
        obs.iter()
            .map(|o| format!(",{}", field(o)))
            .collect::<String>()
    );
    for (c, runs) in x.conditions.iter().zip(&r.runs) {
        let names = outcome_names(c);
        for (k, run) in runs.iter().enumerate() {
            let vals: String = run.final_values.iter().map(|v| format!(",{v}")).collect();
            let _ = writeln!(
                out,
                "{}{},{k},{},{},{}{vals}",
                c.index + 1,
                swept_values(c),
                names[run.outcome],
                run.stop_time,
                run.events
            );
        }
    }
    out
}

fn conditions_csv(x: &Experiment, summaries: &[ConditionSummary]) -> String {
    let mut out = format!(
        "condition{},replicates,outcome,count,fraction,ci_low,ci_high,time_mean,time_sd,time_median\n",
        swept_header(x)
    );
    for (c, s) in x.conditions.iter().zip(summaries) {
        for row in &s.rows {
            let t = row
                .time
                .map(|m| format!("{},{},{}", m.mean, m.sd, m.median))
                .unwrap_or_else(|| ",,".into());
            let _ = writeln!(
                out,
                "{}{},{},{},{},{},{},{},{t}",
                c.index + 1,
                swept_values(c),
                s.replicates,
                row.outcome,
                row.count,
                row.fraction,
                row.ci.0,
                row.ci.1
            );
        }
    }
    out
}

fn trajectories_csv(x: &Experiment, r: &Results) -> String {
    let obs = observable_names(x);
    let mut out = format!(
        "condition{},replicate,time{}\n",
        swept_header(x),
        obs.iter()
            .map(|o| format!(",{}", field(o)))
            .collect::<String>()
    );
    for (c, runs) in x.conditions.iter().zip(&r.runs) {
        for (k, run) in runs.iter().enumerate() {
            for (t, vals) in &run.samples {
                let vals: String = vals.iter().map(|v| format!(",{v}")).collect();
                let _ = writeln!(out, "{}{},{k},{t}{vals}", c.index + 1, swept_values(c));
            }
        }
    }
    out
}

/// Per condition, sampling time and observable: the mean over the runs still going, its
/// standard deviation and a 95 % interval for the mean (normal approximation; the
/// thesis's bands), and the number of runs.
fn series_csv(x: &Experiment, r: &Results) -> String {
    let obs = observable_names(x);
    let mut out = format!(
        "condition{},time,observable,runs,mean,sd,ci_low,ci_high\n",
        swept_header(x)
    );
    for (c, runs) in x.conditions.iter().zip(&r.runs) {
        let longest = runs.iter().map(|run| run.samples.len()).max().unwrap_or(0);
        for k in 0..longest {
            let rows: Vec<&(f64, Vec<f64>)> =
                runs.iter().filter_map(|run| run.samples.get(k)).collect();
            let time = rows[0].0;
            for (j, name) in obs.iter().enumerate() {
                let values: Vec<f64> = rows.iter().map(|(_, v)| v[j]).collect();
                let Some(m) = super::stats::moments(&values) else {
                    continue;
                };
                let half = 1.96 * m.sd / (values.len() as f64).sqrt();
                let _ = writeln!(
                    out,
                    "{}{},{time},{},{},{},{},{},{}",
                    c.index + 1,
                    swept_values(c),
                    field(name),
                    values.len(),
                    m.mean,
                    m.sd,
                    m.mean - half,
                    m.mean + half
                );
            }
        }
    }
    out
}

/// Every robot's tracked origin (m), heading (rad), state and LED colour, on the
/// `track every` grid.
fn positions_csv(x: &Experiment, r: &Results) -> String {
    // Memory columns are named after the first condition's program (every condition
    // lowers the same behaviour).
    let memory = x
        .conditions
        .first()
        .map(|c| c.plan.memory_names())
        .unwrap_or_default();
    let mut out = format!(
        "condition{},replicate,time,robot,x,y,heading,state,led{}\n",
        swept_header(x),
        memory.iter().map(|m| format!(",{m}")).collect::<String>()
    );
    for (c, runs) in x.conditions.iter().zip(&r.runs) {
        let states = &c.plan.net.species;
        for (k, run) in runs.iter().enumerate() {
            for (t, robots) in &run.tracks {
                for (i, p) in robots.iter().enumerate() {
                    let state = states.get(p.state as usize).map_or("", |s| s.as_str());
                    let _ = write!(
                        out,
                        "{}{},{k},{t},{i},{},{},{},{},{}",
                        c.index + 1,
                        swept_values(c),
                        p.x,
                        p.y,
                        p.theta,
                        field(state),
                        crate::ir::program::colour_name(p.led)
                    );
                    for v in &p.memory[..memory.len()] {
                        let _ = write!(out, ",{v}");
                    }
                    out.push('\n');
                }
            }
        }
    }
    out
}

fn manifest(x: &Experiment, prov: &Provenance) -> String {
    use serde_json::json;
    let conditions: Vec<_> = x
        .conditions
        .iter()
        .map(|c| {
            let params: serde_json::Map<String, serde_json::Value> = x.param_names.iter().cloned().zip(c.params.iter().map(|v| json!(v))).collect();
            json!({ "condition": c.index + 1, "swept": c.swept.iter().map(|(n, v)| json!({"name": n, "value": v})).collect::<Vec<_>>(), "parameters": params })
        })
        .collect();
    let m = json!({
        "tool": "swarmlang",
        "version": env!("CARGO_PKG_VERSION"),
        "scenario": prov.scenario,
        "scenario_sha256": prov.scenario_hash,
        "command": prov.command,
        "backend": x.settings.backend.name,
        "seed": x.settings.seed,
        "replicates": x.settings.replicates,
        "threads": prov.threads,
        "rng": "Xoshiro256++ per replicate, seeded by SplitMix64(seed, hash of the condition's parameter values, replicate)",
        "units": "time in seconds, length in metres",
        "conditions": conditions,
    });
    serde_json::to_string_pretty(&m).expect("JSON values serialise") + "\n"
}
