//! A run's output folder as `swarm plot` reads it: `manifest.json` (the swept parameters'
//! declared plots), `conditions.csv` (outcome shares and times per condition) and
//! `series.csv` (each sampled series' mean and 95 % interval, with the per-source
//! collection rates `super::rates` derives from `trajectories.csv`). A missing file is reported
//! with the scenario entry that makes a run write it.

use crate::diagnostic::Diagnostic;
use crate::ir::plot::Plot;
use std::path::{Path, PathBuf};

/// One row of `conditions.csv`.
#[derive(Clone, Debug)]
pub struct OutcomeRow {
    pub condition: usize,
    /// The swept parameters' values, in `Folder::swept` order.
    pub swept: Vec<f64>,
    pub outcome: String,
    pub count: f64,
    pub fraction: f64,
    pub ci: (f64, f64),
    /// Mean and standard deviation of the outcome time (runs with this outcome).
    pub time: Option<(f64, f64)>,
}

/// One row of `series.csv`.
#[derive(Clone, Debug)]
pub struct SeriesRow {
    pub condition: usize,
    pub swept: Vec<f64>,
    pub time: f64,
    pub name: String,
    pub mean: f64,
    pub ci: Option<(f64, f64)>,
}

#[derive(Clone, Debug)]
pub struct Folder {
    pub dir: PathBuf,
    /// The swept parameters, in column order.
    pub swept: Vec<String>,
    /// The plots the scenario declares.
    pub plots: Vec<Plot>,
    pub outcomes: Vec<OutcomeRow>,
    /// `None` when the run sampled nothing (no `series.csv`).
    pub series: Option<Vec<SeriesRow>>,
}

impl Folder {
    pub fn read(dir: &Path) -> Result<Folder, Diagnostic> {
        let manifest = read_text(dir, "manifest.json", "any `swarm run FILE --out DIR`")?;
        let manifest: serde_json::Value = serde_json::from_str(&manifest)
            .map_err(|e| unreadable(dir, "manifest.json", &e.to_string()))?;
        let plots = manifest["plots"]
            .as_array()
            .map(|ps| ps.iter().filter_map(Plot::from_json).collect())
            .unwrap_or_default();
        let text = read_text(dir, "conditions.csv", "any `swarm run FILE --out DIR`")?;
        let (swept, outcomes) = outcomes(dir, &text)?;
        let mut series = match std::fs::read_to_string(dir.join("series.csv")) {
            Ok(text) => Some(series(dir, &text)?),
            Err(_) => None,
        };
        if let Some(rows) = &mut series
            && let Ok(text) = std::fs::read_to_string(dir.join("trajectories.csv"))
        {
            let rates = super::rates::rates(&text)
                .map_err(|why| unreadable(dir, "trajectories.csv", &why))?;
            rows.extend(rates);
        }
        Ok(Folder {
            dir: dir.to_path_buf(),
            swept,
            plots,
            outcomes,
            series,
        })
    }

    /// The series rows, or the diagnostic that says which file and entry are missing.
    pub fn series_for(&self, plot: &Plot) -> Result<&[SeriesRow], Diagnostic> {
        self.series.as_deref().ok_or_else(|| {
            missing(
                &self.dir,
                "series.csv",
                &format!("`{}` plots sampled series", plot.entry()),
                "`sample every 1 s` (or another interval) in the scenario's experiment",
            )
        })
    }
}

fn read_text(dir: &Path, name: &str, writer: &str) -> Result<String, Diagnostic> {
    std::fs::read_to_string(dir.join(name))
        .map_err(|_| missing(dir, name, "every plot reads it", writer))
}

/// `name` is missing from `dir`: who needs it and which entry would write it.
pub fn missing(dir: &Path, name: &str, needed: &str, entry: &str) -> Diagnostic {
    Diagnostic::error(
        "SW022",
        format!("`{}` has no `{name}`: {needed}", dir.display()),
    )
    .help(format!("a run writes `{name}` with {entry}"))
}

fn unreadable(dir: &Path, name: &str, why: &str) -> Diagnostic {
    Diagnostic::error(
        "SW022",
        format!("cannot read `{}`: {why}", dir.join(name).display()),
    )
    .help("the folder should hold the files of one `swarm run --out DIR`, unchanged")
}

/// A CSV reader over `text` and its header.
fn reader(text: &str) -> (csv::Reader<&[u8]>, Vec<String>) {
    let mut r = csv::ReaderBuilder::new().from_reader(text.as_bytes());
    let header = r
        .headers()
        .map(|h| h.iter().map(str::to_string).collect())
        .unwrap_or_default();
    (r, header)
}

/// The swept parameters: the columns between `condition` and `first_fixed`.
fn swept_columns(header: &[String], first_fixed: &str) -> Vec<String> {
    let end = header.iter().position(|h| h == first_fixed).unwrap_or(1);
    header.get(1..end).unwrap_or_default().to_vec()
}

fn outcomes(dir: &Path, text: &str) -> Result<(Vec<String>, Vec<OutcomeRow>), Diagnostic> {
    let (mut r, header) = reader(text);
    let swept = swept_columns(&header, "replicates");
    let k = swept.len();
    let bad = |why: &str| unreadable(dir, "conditions.csv", why);
    let mut rows = vec![];
    for rec in r.records() {
        let rec = rec.map_err(|e| bad(&e.to_string()))?;
        let num = |i: usize| rec.get(i).and_then(|v| v.parse::<f64>().ok());
        let need = |i: usize| {
            num(i).ok_or_else(|| {
                bad(&format!(
                    "row {} has no number in column {}",
                    rows.len() + 2,
                    i + 1
                ))
            })
        };
        rows.push(OutcomeRow {
            condition: need(0)? as usize,
            swept: (1..=k).map(need).collect::<Result<_, _>>()?,
            outcome: rec.get(k + 2).unwrap_or_default().to_string(),
            count: need(k + 3)?,
            fraction: need(k + 4)?,
            ci: (need(k + 5)?, need(k + 6)?),
            time: num(k + 7).zip(num(k + 8)),
        });
    }
    Ok((swept, rows))
}

fn series(dir: &Path, text: &str) -> Result<Vec<SeriesRow>, Diagnostic> {
    let (mut r, header) = reader(text);
    let k = swept_columns(&header, "time").len();
    let bad = |why: &str| unreadable(dir, "series.csv", why);
    let mut rows = vec![];
    for rec in r.records() {
        let rec = rec.map_err(|e| bad(&e.to_string()))?;
        let num = |i: usize| rec.get(i).and_then(|v| v.parse::<f64>().ok());
        let need = |i: usize| {
            num(i).ok_or_else(|| {
                bad(&format!(
                    "row {} has no number in column {}",
                    rows.len() + 2,
                    i + 1
                ))
            })
        };
        rows.push(SeriesRow {
            condition: need(0)? as usize,
            swept: (1..=k).map(need).collect::<Result<_, _>>()?,
            time: need(k + 1)?,
            name: rec.get(k + 2).unwrap_or_default().to_string(),
            mean: need(k + 4)?,
            ci: num(k + 6).zip(num(k + 7)),
        });
    }
    Ok(rows)
}
