//! The yield model of chapter 6 (eqs 6.4-6.6), independent of the simulator: the swarm's
//! yield R over allocations of workers to sources, the congestion delay T_C, and the fit of
//! eq 6.5 to (robots on trail, items per minute) pairs that gives each source's beta, T_0
//! and kappa. docs/yield.md states the equations and the input layouts.
//!
//! - [`source`]: one source's parameters and what eqs 6.4-6.6 predict for it;
//! - [`table`]: CSV files with every cell's span, for diagnostics at file, line, column;
//! - [`data`]: the fit's input layouts (pairs, or a run's series) -> pairs per source;
//! - [`fit`]: Levenberg-Marquardt, standard errors, R^2_GoF;
//! - [`params`]: the parameter table the map reads (and the fit writes);
//! - [`map`]: R over the (rho/rho_w, rho_w S) grid, and the best share per worker count;
//! - [`report`]: the fit's and the map's text and CSV.
//!
//! May import: the foundation only (it uses `span`, `source` and `diagnostic`);
//! `tests/all/layering.rs` holds it to that.

pub mod data;
pub mod fit;
pub mod map;
pub mod params;
pub mod report;
pub mod source;
pub mod table;

/// A data or parameter file that cannot be read as the layout it should have.
pub const MALFORMED: &str = "SW201";
/// A value out of range in such a file (a negative count, an unknown source).
pub const INVALID: &str = "SW202";
/// Data too few or too flat to fit a source.
pub const DEGENERATE: &str = "SW203";
/// A fit that failed: parameters not identifiable, or no convergence.
pub const FIT_FAILED: &str = "SW204";

use crate::diagnostic::Diagnostic;
use crate::source::SourceMap;
use data::{SeriesLayout, SourceData};
use params::{Fill, PerSource};
use report::SourceFit;
use std::collections::BTreeMap;
use std::path::Path;

/// Read a data file (either layout of [`data`]) and fit every source in it, each at its
/// distance (m, by source id) and N_crit.
pub fn fit_file(
    sources: &mut SourceMap,
    path: &Path,
    layout: &SeriesLayout,
    distances: &BTreeMap<u32, f64>,
    n_crit: &PerSource,
) -> Result<Vec<SourceFit>, Vec<Diagnostic>> {
    let table = table::Table::read(sources, path)?;
    let data = data::read_pairs(&table, layout)?;
    fit_sources(&data, distances, n_crit)
}

/// Fit every source; a source's problems point at its first row.
pub fn fit_sources(
    data: &[SourceData],
    distances: &BTreeMap<u32, f64>,
    n_crit: &PerSource,
) -> Result<Vec<SourceFit>, Vec<Diagnostic>> {
    let mut errors = unknown_distances(data, distances);
    let mut fits = vec![];
    for s in data {
        match fit_one(s, distances.get(&s.id).copied(), n_crit.get(s.id)) {
            Ok(f) => fits.push(f),
            Err(e) => errors.push(e),
        }
    }
    if errors.is_empty() {
        Ok(fits)
    } else {
        Err(errors)
    }
}

fn fit_one(
    s: &SourceData,
    distance: Option<f64>,
    n_crit: Option<f64>,
) -> Result<SourceFit, Diagnostic> {
    let here = |d: Diagnostic| d.at(s.first, format!("source {}'s first row", s.id));
    let (Some(distance), Some(n_crit)) = (distance, n_crit) else {
        let what = if distance.is_none() {
            "distance"
        } else {
            "N_crit"
        };
        let flag = if distance.is_none() {
            format!("--source-distance {}=0.6m", s.id)
        } else {
            format!("--ncrit {}=100", s.id)
        };
        return Err(here(Diagnostic::error(
            INVALID,
            format!("source {} has no {what}", s.id),
        ))
        .help(format!("give it on the command line, e.g. {flag}")));
    };
    let fit = fit::fit(&s.pairs, distance, n_crit).map_err(|e| {
        let code = match e {
            fit::FitError::TooFewPoints { .. } | fit::FitError::NoSpread => DEGENERATE,
            _ => FIT_FAILED,
        };
        here(Diagnostic::error(
            code,
            format!("source {}: {}", s.id, e.message()),
        ))
        .help(e.help())
    })?;
    Ok(SourceFit {
        id: s.id,
        distance,
        fit,
    })
}

/// A distance given for a source the data do not have is a mistake (a misread id).
fn unknown_distances(data: &[SourceData], distances: &BTreeMap<u32, f64>) -> Vec<Diagnostic> {
    let ids: Vec<String> = data.iter().map(|s| s.id.to_string()).collect();
    distances
        .keys()
        .filter(|id| !data.iter().any(|s| s.id == **id))
        .map(|id| {
            Diagnostic::error(
                INVALID,
                format!("--source-distance names source {id}, which the data do not have"),
            )
            .help(format!("the data have sources {}", ids.join(", ")))
        })
        .collect()
}

/// Read a parameter table with exactly the two sources the map's share axis needs.
pub fn map_sources(
    sources: &mut SourceMap,
    path: &Path,
    fill: &Fill,
) -> Result<[source::Source; 2], Vec<Diagnostic>> {
    let table = table::Table::read(sources, path)?;
    let read = params::read_sources(&table, fill)?;
    let n = read.len();
    <[source::Source; 2]>::try_from(read).map_err(|_| {
        vec![
            Diagnostic::error(
                INVALID,
                format!("the map needs exactly two sources; the table has {n}"),
            )
            .at(table.span(), "this table")
            .help("the map's x axis is the share of the workers on source A_1, the rest on A_2"),
        ]
    })
}
