//! `swarm yield fit` and `swarm yield map`: the yield model of chapter 6 (eqs 6.4-6.6) on
//! CSV files, without a simulation. This file turns flags into the model's inputs and
//! reports; the model is `crate::yield_model`.

use super::{EXIT_FAILURE, EXIT_OK, EXIT_USAGE, fail};
use crate::source::SourceMap;
use crate::units::Dim;
use crate::yield_model::data::SeriesLayout;
use crate::yield_model::map::{self, Grid};
use crate::yield_model::params::{Fill, PerSource};
use crate::yield_model::report;
use crate::yield_model::source::Congestion;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct YieldArgs {
    #[command(subcommand)]
    pub command: YieldCommand,
}

#[derive(clap::Subcommand, Debug)]
pub enum YieldCommand {
    /// Fit eq 6.5 (beta, T_0, kappa per source) to (robots on trail, items per minute) pairs
    Fit(FitArgs),
    /// Evaluate the yield R (eq 6.4) over (share of workers on A_1, workers) as CSV
    Map(MapArgs),
}

#[derive(clap::Args, Debug)]
pub struct FitArgs {
    /// Pairs (`source,robots_on_trail,items_per_minute`) or a run's trajectories.csv
    pub data: PathBuf,
    /// Each source's distance to the depot, e.g. `1=1m,2=0.5m`
    #[arg(
        long = "source-distance",
        value_name = "J=DISTANCE",
        value_delimiter = ',',
        required = true
    )]
    pub distances: Vec<String>,
    /// N_crit of eq 6.6 (not in the thesis): one value for all sources, or `J=VALUE` each
    #[arg(
        long = "ncrit",
        value_name = "N|J=N",
        value_delimiter = ',',
        required = true
    )]
    pub n_crit: Vec<String>,
    /// The steady-state window [T1, T2] over which a run's series gives a pair
    #[arg(long, value_name = "T1,T2", value_delimiter = ',', default_values = ["30min", "60min"])]
    pub window: Vec<String>,
    /// A run's family of cumulative collected items per source (`collected[j]`)
    #[arg(long, default_value = "collected")]
    pub items: String,
    /// A run's family of robots on each source's trail (`on_trail[j]`)
    #[arg(long, default_value = "on_trail")]
    pub robots: String,
    /// Write the fitted parameters as CSV here (the table `swarm yield map --params` reads)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace an existing --out file
    #[arg(long)]
    pub force: bool,
}

#[derive(clap::Args, Debug)]
pub struct MapArgs {
    /// The two sources' parameters: `source,distance_m,beta,t0_s,kappa[,n_crit][,quality]`
    #[arg(long)]
    pub params: PathBuf,
    /// The largest number of workers (rho_w S) on the map's y axis
    #[arg(long = "swarm-size-max", value_name = "S")]
    pub swarm_size_max: u32,
    /// Set the congestion delay T_C to zero (the collision-free model of Fig 6.9)
    #[arg(long = "no-congestion")]
    pub no_congestion: bool,
    /// N_crit where the table has no `n_crit` column: one value, or `J=VALUE` each
    #[arg(long = "ncrit", value_name = "N|J=N", value_delimiter = ',')]
    pub n_crit: Vec<String>,
    /// Normalised quality q_j where the table has no `quality` column: `J=Q` each, or one value
    #[arg(long, value_name = "Q|J=Q", value_delimiter = ',')]
    pub quality: Vec<String>,
    /// Shares of the workers on A_1 from 0 to 1 (both included)
    #[arg(long, default_value_t = 101)]
    pub shares: usize,
    /// Step of the worker counts 0, step, 2 step, ...
    #[arg(long = "workers-step", default_value_t = 1)]
    pub workers_step: u32,
    /// Write the map as CSV here (`share_1,workers,robots_1,robots_2,yield`)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace an existing --out file
    #[arg(long)]
    pub force: bool,
}

pub fn execute(a: YieldArgs) -> i32 {
    let code = match a.command {
        YieldCommand::Fit(f) => fit(f),
        YieldCommand::Map(m) => map(m),
    };
    code.unwrap_or_else(|msg| {
        eprintln!("error: {msg}");
        EXIT_USAGE
    })
}

/// The fit, or a usage error.
fn fit(a: FitArgs) -> Result<i32, String> {
    let distances = by_source(&a.distances, "--source-distance", Some(Dim::LENGTH))?;
    let n_crit = per_source(&a.n_crit, "--ncrit")?;
    positive(&distances, n_crit.all, "--source-distance")?;
    positive(&n_crit.by_id, n_crit.all, "--ncrit")?;
    let window = window(&a.window)?;
    let layout = SeriesLayout {
        window,
        items: a.items,
        robots: a.robots,
    };
    check_out(a.out.as_deref(), a.force)?;
    let mut sources = SourceMap::default();
    let fits =
        match crate::yield_model::fit_file(&mut sources, &a.data, &layout, &distances, &n_crit) {
            Ok(f) => f,
            Err(mut e) => return Ok(failed(&sources, &mut e)),
        };
    print!("{}", report::fit_text(&fits));
    Ok(write_out(a.out.as_deref(), &report::fit_csv(&fits)))
}

/// The map, or a usage error.
fn map(a: MapArgs) -> Result<i32, String> {
    let fill = Fill {
        n_crit: per_source(&a.n_crit, "--ncrit")?,
        quality: per_source(&a.quality, "--quality")?,
    };
    positive(&fill.n_crit.by_id, fill.n_crit.all, "--ncrit")?;
    let grid = grid(&a)?;
    check_out(a.out.as_deref(), a.force)?;
    let mut sources = SourceMap::default();
    let pair = match crate::yield_model::map_sources(&mut sources, &a.params, &fill) {
        Ok(p) => p,
        Err(mut e) => return Ok(failed(&sources, &mut e)),
    };
    let congestion = if a.no_congestion {
        Congestion::Off
    } else {
        Congestion::On
    };
    let sizes = shown_sizes(a.swarm_size_max);
    print!("{}", report::best_text(&pair, grid, &sizes, congestion));
    Ok(write_out(
        a.out.as_deref(),
        &map::csv(&pair, grid, congestion),
    ))
}

/// The map's grid, bounded.
fn grid(a: &MapArgs) -> Result<Grid, String> {
    if a.shares < 2 || a.workers_step == 0 {
        return Err("--shares must be at least 2 and --workers-step at least 1".into());
    }
    let grid = Grid {
        shares: a.shares,
        max_workers: a.swarm_size_max,
        step: a.workers_step,
    };
    if grid.points() > map::MAX_POINTS {
        return Err(format!(
            "the map would have {} points, more than {}: raise --workers-step or lower --shares",
            grid.points(),
            map::MAX_POINTS
        ));
    }
    Ok(grid)
}

/// The thesis's swarm sizes up to the largest, and the largest.
fn shown_sizes(largest: u32) -> Vec<u32> {
    let mut sizes: Vec<u32> = [50, 100, 200, 500]
        .into_iter()
        .filter(|s| *s < largest)
        .collect();
    sizes.push(largest);
    sizes
}

fn failed(sources: &SourceMap, e: &mut Vec<crate::diagnostic::Diagnostic>) -> i32 {
    crate::diagnostic::normalise(e);
    fail(sources, e)
}

/// `J=VALUE` entries by source id; with a dimension, each value needs a unit of it.
fn by_source(
    entries: &[String],
    flag: &str,
    dim: Option<Dim>,
) -> Result<BTreeMap<u32, f64>, String> {
    let mut out = BTreeMap::new();
    for e in entries {
        let Some((id, value)) = e.split_once('=') else {
            return Err(format!("{flag} `{e}`: expected SOURCE=VALUE, e.g. 1=0.6m"));
        };
        let id = source_id(id, flag)?;
        if out.insert(id, quantity(value, flag, dim)?).is_some() {
            return Err(format!("{flag}: source {id} is given twice"));
        }
    }
    Ok(out)
}

/// One plain value for all sources, or `J=VALUE` entries (or both: the entries win).
fn per_source(entries: &[String], flag: &str) -> Result<PerSource, String> {
    let mut out = PerSource::default();
    for e in entries {
        match e.split_once('=') {
            Some(_) => out
                .by_id
                .extend(by_source(std::slice::from_ref(e), flag, None)?),
            None if out.all.is_none() => out.all = Some(quantity(e, flag, None)?),
            None => {
                return Err(format!(
                    "{flag}: give one value for all sources, or SOURCE=VALUE each"
                ));
            }
        }
    }
    Ok(out)
}

fn source_id(text: &str, flag: &str) -> Result<u32, String> {
    match text.trim().parse::<u32>() {
        Ok(id) if id >= 1 => Ok(id),
        _ => Err(format!("{flag}: `{text}` is not a source id (1, 2, ...)")),
    }
}

/// A number with a unit of `dim`, or a plain number when `dim` is `None`.
fn quantity(text: &str, flag: &str, dim: Option<Dim>) -> Result<f64, String> {
    let (v, d) =
        super::run::parse_value(text).ok_or_else(|| format!("{flag}: `{text}` is not a number"))?;
    match dim {
        Some(want) if d != want => Err(format!(
            "{flag}: `{text}` needs a unit of {want} (e.g. 0.6m, 50cm)"
        )),
        None if !d.is_none() => Err(format!(
            "{flag}: `{text}` is a plain number, without a unit"
        )),
        _ if !v.is_finite() => Err(format!("{flag}: `{text}` is not a finite number")),
        _ => Ok(v),
    }
}

fn positive(values: &BTreeMap<u32, f64>, all: Option<f64>, flag: &str) -> Result<(), String> {
    match values.values().copied().chain(all).find(|v| *v <= 0.0) {
        Some(v) => Err(format!("{flag}: {v} is not above zero")),
        None => Ok(()),
    }
}

/// [T1, T2] in s, from two times with units.
fn window(values: &[String]) -> Result<(f64, f64), String> {
    let t: Vec<f64> = values
        .iter()
        .map(|v| quantity(v, "--window", Some(Dim::TIME)))
        .collect::<Result<_, _>>()?;
    match t[..] {
        [t1, t2] if 0.0 <= t1 && t1 < t2 => Ok((t1, t2)),
        _ => Err("--window T1,T2: needs 0 <= T1 < T2, e.g. 30min,60min".into()),
    }
}

/// Refuse to replace a file without --force, before any work.
fn check_out(out: Option<&Path>, force: bool) -> Result<(), String> {
    match out {
        Some(p) if p.is_dir() => Err(format!(
            "--out `{}` is a directory, not a file",
            p.display()
        )),
        Some(p) if p.exists() && !force => Err(format!(
            "`{}` exists; pass --force to replace it",
            p.display()
        )),
        _ => Ok(()),
    }
}

fn write_out(out: Option<&Path>, text: &str) -> i32 {
    let Some(path) = out else { return EXIT_OK };
    match std::fs::write(path, text) {
        Ok(()) => {
            println!("wrote {}", path.display());
            EXIT_OK
        }
        Err(e) => {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            EXIT_FAILURE
        }
    }
}
