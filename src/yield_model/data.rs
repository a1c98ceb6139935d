//! The fit's input: (robots on trail, items per minute) pairs per source, read from one of
//! two CSV layouts (docs/yield.md):
//! - **pairs**: columns `source`, `robots_on_trail`, `items_per_minute`, one pair a row;
//! - **series**: a run's samples as `swarm run --out` writes them in `trajectories.csv`:
//!   columns `replicate`, `time` (s), optionally `condition`, and per source j the
//!   cumulative `collected[j]` and the count `on_trail[j]` (the names are settings). Each
//!   run gives one pair per source: the mean of `on_trail[j]` over [T1, T2] and
//!   (collected(T2) - collected(T1)) / (T2 - T1) in items per minute (eq 6.5).
//!
//! Other columns are ignored. Problems are reported at the cell or header that causes them.

use super::table::{Cell, Table, number};
use super::{INVALID, MALFORMED};
use crate::diagnostic::{Diagnostic, format_number};
use crate::span::Span;
use std::collections::BTreeMap;

/// One observation: robots on a source's trail and the items per minute it yielded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    pub robots: f64,
    pub items_per_minute: f64,
}

/// Every pair of one source, and where the source first appears (for its diagnostics).
#[derive(Clone, Debug)]
pub struct SourceData {
    pub id: u32,
    pub pairs: Vec<Pair>,
    pub first: Span,
}

/// How a run's series becomes pairs: the steady-state window and the column families.
#[derive(Clone, Debug)]
pub struct SeriesLayout {
    /// T1 and T2 of eq 6.5, in s.
    pub window: (f64, f64),
    /// The family of cumulative collected items (`collected` reads `collected[j]`).
    pub items: String,
    /// The family of robots on each trail (`on_trail` reads `on_trail[j]`).
    pub robots: String,
}

impl Default for SeriesLayout {
    fn default() -> Self {
        SeriesLayout {
            window: (30.0 * 60.0, 60.0 * 60.0),
            items: "collected".into(),
            robots: "on_trail".into(),
        }
    }
}

const PAIR_COLUMNS: [&str; 3] = ["source", "robots_on_trail", "items_per_minute"];

/// The pairs of every source in the table, by source id, in either layout.
pub fn read_pairs(t: &Table, layout: &SeriesLayout) -> Result<Vec<SourceData>, Vec<Diagnostic>> {
    let pairs = t.column("items_per_minute").is_some();
    let series = t.column("time").is_some();
    match (pairs, series) {
        (true, _) => from_pairs(t),
        (false, true) => from_series(t, layout),
        (false, false) => Err(vec![
            Diagnostic::error(MALFORMED, "neither a table of pairs nor a run's series")
                .at(t.header_span(), "this header")
                .help(format!(
                    "pairs need the columns {}; a series (a run's trajectories.csv) needs `replicate`, `time`, `{}[j]` and `{}[j]`",
                    PAIR_COLUMNS.map(|c| format!("`{c}`")).join(", "),
                    layout.items,
                    layout.robots
                )),
        ]),
    }
}

/// The pairs layout: one (source, robots, items/min) a row.
fn from_pairs(t: &Table) -> Result<Vec<SourceData>, Vec<Diagnostic>> {
    let cols = t.require(
        &PAIR_COLUMNS,
        "a table of pairs has the columns source, robots_on_trail, items_per_minute",
    )?;
    let mut by_source: BTreeMap<u32, SourceData> = BTreeMap::new();
    let mut errors = vec![];
    for row in &t.rows {
        let id = source_id(&row.cells[cols[0]]);
        let robots = count(&row.cells[cols[1]], PAIR_COLUMNS[1]);
        let items = count(&row.cells[cols[2]], PAIR_COLUMNS[2]);
        match (id, robots, items) {
            (Ok(id), Ok(robots), Ok(items_per_minute)) => by_source
                .entry(id)
                .or_insert_with(|| SourceData {
                    id,
                    pairs: vec![],
                    first: row.span,
                })
                .pairs
                .push(Pair {
                    robots,
                    items_per_minute,
                }),
            (a, b, c) => errors.extend([a.err(), b.err(), c.err()].into_iter().flatten()),
        }
    }
    finish(t, by_source, errors)
}

fn finish(
    t: &Table,
    by_source: BTreeMap<u32, SourceData>,
    errors: Vec<Diagnostic>,
) -> Result<Vec<SourceData>, Vec<Diagnostic>> {
    if !errors.is_empty() {
        return Err(errors);
    }
    if by_source.is_empty() {
        return Err(vec![
            Diagnostic::error(MALFORMED, "the file has no data rows")
                .at(t.header_span(), "only a header"),
        ]);
    }
    Ok(by_source.into_values().collect())
}

/// A source id: a whole number from 1.
pub(super) fn source_id(cell: &Cell) -> Result<u32, Diagnostic> {
    match cell.text.parse::<u32>() {
        Ok(id) if id >= 1 => Ok(id),
        _ => Err(
            Diagnostic::error(INVALID, format!("`{}` is not a source id", cell.text))
                .at(cell.span, "column `source`")
                .help("sources are numbered 1, 2, ... as in the scenario (A_1, A_2)"),
        ),
    }
}

/// A count or rate: a finite number, at least zero.
fn count(cell: &Cell, column: &str) -> Result<f64, Diagnostic> {
    let v = number(cell, column)?;
    if v < 0.0 {
        return Err(
            Diagnostic::error(INVALID, format!("`{}` is negative", cell.text))
                .at(cell.span, format!("column `{column}`"))
                .help("robots and items are counted: they are never below zero"),
        );
    }
    Ok(v)
}

/// One source's two columns in a series.
struct Family {
    id: u32,
    items: usize,
    robots: usize,
}

/// The series layout: one pair per run and source.
fn from_series(t: &Table, layout: &SeriesLayout) -> Result<Vec<SourceData>, Vec<Diagnostic>> {
    let what = "a run's series has the columns `replicate` and `time` (s), and `condition` when the run swept parameters";
    let cols = t.require(&["replicate", "time"], what)?;
    let families = families(t, layout)?;
    let condition = t.column("condition");
    let mut runs: BTreeMap<(String, String), Vec<usize>> = BTreeMap::new();
    for (i, row) in t.rows.iter().enumerate() {
        let cond = condition
            .map(|c| row.cells[c].text.clone())
            .unwrap_or_default();
        runs.entry((cond, row.cells[cols[0]].text.clone()))
            .or_default()
            .push(i);
    }
    let mut by_source: BTreeMap<u32, SourceData> = BTreeMap::new();
    let mut errors = vec![];
    for rows in runs.values() {
        for f in &families {
            match run_pair(t, rows, cols[1], f, layout) {
                Ok(pair) => by_source
                    .entry(f.id)
                    .or_insert_with(|| SourceData {
                        id: f.id,
                        pairs: vec![],
                        first: t.header[f.items].span,
                    })
                    .pairs
                    .push(pair),
                Err(e) => errors.push(e),
            }
        }
    }
    finish(t, by_source, errors)
}

/// The `items[j]` / `robots[j]` column pairs of the header, by j.
fn families(t: &Table, layout: &SeriesLayout) -> Result<Vec<Family>, Vec<Diagnostic>> {
    let index = |family: &str, name: &str| {
        name.strip_prefix(family)?
            .strip_prefix('[')?
            .strip_suffix(']')?
            .parse::<u32>()
            .ok()
    };
    let mut out = vec![];
    let mut errors = vec![];
    for (i, cell) in t.header.iter().enumerate() {
        let Some(id) = index(&layout.items, &cell.text) else {
            continue;
        };
        let name = format!("{}[{id}]", layout.robots);
        match t.column(&name) {
            Some(robots) => out.push(Family { id, items: i, robots }),
            None => errors.push(
                Diagnostic::error(MALFORMED, format!("no column `{name}`"))
                    .at(cell.span, format!("source {id}'s items, without its robots"))
                    .help(format!("the fit needs both `{}` and `{name}` for source {id} (set the families' names with --items and --robots)", cell.text)),
            ),
        }
    }
    if out.is_empty() && errors.is_empty() {
        errors.push(t.missing(&format!("{}[1]", layout.items), &format!("a run's series names each source's columns `{}[j]` and `{}[j]` (set other names with --items and --robots)", layout.items, layout.robots)));
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// One run's pair for one source: the mean robots on the trail over the samples in
/// [T1, T2] and the items collected between the samples at T1 and T2, per minute.
fn run_pair(
    t: &Table,
    rows: &[usize],
    time: usize,
    f: &Family,
    layout: &SeriesLayout,
) -> Result<Pair, Diagnostic> {
    let (t1, t2) = layout.window;
    let scan = scan_window(t, rows, time, f, layout.window)?;
    let first = t.rows[rows[0]].span;
    match (scan.at_t1, scan.at_t2) {
        (Some(a), Some(b)) if b >= a => Ok(Pair {
            robots: scan.robots / scan.samples as f64,
            items_per_minute: (b - a) / ((t2 - t1) / 60.0),
        }),
        (Some(_), Some(_)) => Err(decreasing(&t.header[f.items].text, first)),
        (None, _) => Err(no_sample("T1", t1, first)),
        (Some(_), None) => Err(no_sample("T2", t2, first)),
    }
}

/// What one run's samples in [T1, T2] hold for one source.
#[derive(Default)]
struct Scan {
    at_t1: Option<f64>,
    at_t2: Option<f64>,
    robots: f64,
    samples: usize,
}

/// Times match the window's ends within a microsecond (written times are decimals).
const SAME_TIME: f64 = 1e-6;

fn scan_window(
    t: &Table,
    rows: &[usize],
    time: usize,
    f: &Family,
    (t1, t2): (f64, f64),
) -> Result<Scan, Diagnostic> {
    let mut scan = Scan::default();
    for &i in rows {
        let cells = &t.rows[i].cells;
        let s = number(&cells[time], "time")?;
        if s < t1 - SAME_TIME || s > t2 + SAME_TIME {
            continue;
        }
        scan.robots += count(&cells[f.robots], &t.header[f.robots].text)?;
        scan.samples += 1;
        let items = || count(&cells[f.items], &t.header[f.items].text);
        if (s - t1).abs() <= SAME_TIME {
            scan.at_t1 = Some(items()?);
        }
        if (s - t2).abs() <= SAME_TIME {
            scan.at_t2 = Some(items()?);
        }
    }
    Ok(scan)
}

fn decreasing(column: &str, first: Span) -> Diagnostic {
    Diagnostic::error(
        INVALID,
        format!("`{column}` falls between T1 and T2 in this run"),
    )
    .at(first, "the run's first row")
    .help("collected items are cumulative counts: they never decrease")
}

fn no_sample(which: &str, at: f64, first: Span) -> Diagnostic {
    let at = format_number(at);
    Diagnostic::error(
        INVALID,
        format!("this run has no sample at {which} = {at} s"),
    )
    .at(first, "the run's first row")
    .help(
        "sample the run every minute (or at least at both times), or set the window with --window",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<Vec<SourceData>, Vec<Diagnostic>> {
        let t = Table::parse(0, text)?;
        read_pairs(
            &t,
            &SeriesLayout {
                window: (60.0, 180.0),
                ..SeriesLayout::default()
            },
        )
    }

    #[test]
    fn pairs_are_grouped_by_source_in_id_order() {
        let d = read("source,robots_on_trail,items_per_minute,run\n2,10,3,a\n1,5,2,a\n2,20,4,b\n")
            .unwrap();
        assert_eq!(
            d.iter().map(|s| (s.id, s.pairs.len())).collect::<Vec<_>>(),
            [(1, 1), (2, 2)]
        );
        assert_eq!(
            d[1].pairs[1],
            Pair {
                robots: 20.0,
                items_per_minute: 4.0
            }
        );
    }

    #[test]
    fn every_bad_cell_is_reported() {
        let e = read("source,robots_on_trail,items_per_minute\n0,-1,x\n1,2,3\n").unwrap_err();
        let msgs: Vec<_> = e.iter().map(|d| d.message.as_str()).collect();
        assert_eq!(
            msgs,
            [
                "`0` is not a source id",
                "`-1` is negative",
                "`x` is not a number"
            ]
        );
    }

    /// A run's pair: mean on_trail over the samples at 60, 120, 180 s and the items
    /// between 60 s and 180 s per minute.
    #[test]
    fn a_series_gives_one_pair_per_run_and_source() {
        let text = "condition,replicate,time,collected[1],on_trail[1]\n\
                    1,0,0,0,0\n1,0,60,2,3\n1,0,120,5,6\n1,0,180,8,9\n\
                    1,1,60,0,1\n1,1,180,4,1\n";
        let d = read(text).unwrap();
        assert_eq!(d.len(), 1);
        assert_eq!(
            d[0].pairs,
            [
                Pair {
                    robots: 6.0,
                    items_per_minute: 3.0
                },
                Pair {
                    robots: 1.0,
                    items_per_minute: 2.0
                }
            ]
        );
    }

    #[test]
    fn a_series_needs_both_columns_and_both_times() {
        let e = read("replicate,time,collected[1]\n0,60,1\n").unwrap_err();
        assert_eq!(e[0].message, "no column `on_trail[1]`");
        let e = read("replicate,time,collected[1],on_trail[1]\n0,60,1,2\n0,120,3,4\n").unwrap_err();
        assert_eq!(e[0].message, "this run has no sample at T2 = 180 s");
    }

    #[test]
    fn a_file_of_neither_layout_says_what_each_needs() {
        let e = read("a,b\n1,2\n").unwrap_err();
        assert_eq!(e[0].message, "neither a table of pairs nor a run's series");
    }
}
