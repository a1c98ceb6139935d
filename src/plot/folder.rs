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

/// One data row of a CSV file being read: its fields, and how to report a bad one.
struct Row<'a> {
    rec: csv::StringRecord,
    /// The row's line in the file (the header is line 1).
    line: usize,
    bad: &'a dyn Fn(&str) -> Diagnostic,
}

impl Row<'_> {
    fn num(&self, i: usize) -> Option<f64> {
        self.rec.get(i).and_then(|v| v.parse::<f64>().ok())
    }

    /// The number in column `i`, or a diagnostic naming the row and the column.
    fn need(&self, i: usize) -> Result<f64, Diagnostic> {
        self.num(i).ok_or_else(|| {
            (self.bad)(&format!(
                "row {} has no number in column {}",
                self.line,
                i + 1
            ))
        })
    }

    fn text(&self, i: usize) -> String {
        self.rec.get(i).unwrap_or_default().to_string()
    }

    /// The values of the `k` swept parameters (the columns after `condition`).
    fn swept(&self, k: usize) -> Result<Vec<f64>, Diagnostic> {
        (1..=k).map(|i| self.need(i)).collect()
    }
}

/// The rows of `name` (in `dir`, text `text`), each read by `read` with the number of
/// swept parameters; also returns those parameters: the columns between `condition` and
/// `first_fixed`.
fn rows<T>(
    dir: &Path,
    name: &str,
    text: &str,
    first_fixed: &str,
    read: impl Fn(&Row, usize) -> Result<T, Diagnostic>,
) -> Result<(Vec<String>, Vec<T>), Diagnostic> {
    let mut r = csv::ReaderBuilder::new().from_reader(text.as_bytes());
    let header: Vec<String> = r
        .headers()
        .map(|h| h.iter().map(str::to_string).collect())
        .unwrap_or_default();
    let end = header.iter().position(|h| h == first_fixed).unwrap_or(1);
    let swept = header.get(1..end).unwrap_or_default().to_vec();
    let bad = |why: &str| unreadable(dir, name, why);
    let mut out = vec![];
    for (i, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| bad(&e.to_string()))?;
        let row = Row {
            rec,
            line: i + 2,
            bad: &bad,
        };
        out.push(read(&row, swept.len())?);
    }
    Ok((swept, out))
}

fn outcomes(dir: &Path, text: &str) -> Result<(Vec<String>, Vec<OutcomeRow>), Diagnostic> {
    rows(dir, "conditions.csv", text, "replicates", |row, k| {
        Ok(OutcomeRow {
            condition: row.need(0)? as usize,
            swept: row.swept(k)?,
            outcome: row.text(k + 2),
            count: row.need(k + 3)?,
            fraction: row.need(k + 4)?,
            ci: (row.need(k + 5)?, row.need(k + 6)?),
            time: row.num(k + 7).zip(row.num(k + 8)),
        })
    })
}

fn series(dir: &Path, text: &str) -> Result<Vec<SeriesRow>, Diagnostic> {
    let (_, rows) = rows(dir, "series.csv", text, "time", |row, k| {
        Ok(SeriesRow {
            condition: row.need(0)? as usize,
            swept: row.swept(k)?,
            time: row.need(k + 1)?,
            name: row.text(k + 2),
            mean: row.need(k + 4)?,
            ci: row.num(k + 6).zip(row.num(k + 7)),
        })
    })?;
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    const CONDITIONS: &str = "condition,n,k,replicates,outcome,count,fraction,lo,hi,t,sd\n\
        1,3,0.5,10,correct,7,0.7,0.4,0.9,12.5,2\n\
        2,6,0.5,10,correct,4,0.4,0.1,0.7,,\n";
    const SERIES: &str = "condition,n,time,name,runs,mean,sd,lo,hi\n\
        1,3,0,C[1],2,4.5,1,3,6\n\
        1,3,1,C[1],1,5,,,\n";

    #[test]
    fn both_files_give_their_swept_columns_and_rows() {
        let (swept, rows) = outcomes(Path::new("d"), CONDITIONS).unwrap();
        assert_eq!(swept, ["n", "k"]);
        assert_eq!(rows.len(), 2);
        assert_eq!(
            (rows[0].condition, &rows[0].swept[..]),
            (1, &[3.0, 0.5][..])
        );
        assert_eq!((rows[0].outcome.as_str(), rows[0].count), ("correct", 7.0));
        assert_eq!((rows[0].ci, rows[0].time), ((0.4, 0.9), Some((12.5, 2.0))));
        assert_eq!(rows[1].time, None);
        let rows = series(Path::new("d"), SERIES).unwrap();
        assert_eq!((rows[0].swept.clone(), rows[0].time), (vec![3.0], 0.0));
        assert_eq!((rows[0].name.as_str(), rows[0].mean), ("C[1]", 4.5));
        assert_eq!((rows[0].ci, rows[1].ci), (Some((3.0, 6.0)), None));
    }

    #[test]
    fn a_row_without_a_number_names_the_file_the_row_and_the_column() {
        let bad = CONDITIONS.replace("2,6,0.5,10,correct,4,", "2,6,0.5,10,correct,four,");
        let e = outcomes(Path::new("d"), &bad).unwrap_err();
        assert!(e.message.contains("conditions.csv"), "{}", e.message);
        assert!(
            e.message.contains("row 3 has no number in column 6"),
            "{}",
            e.message
        );
        let bad = SERIES.replace("1,3,1,C[1],1,5,", "1,3,x,C[1],1,5,");
        let e = series(Path::new("d"), &bad).unwrap_err();
        assert!(e.message.contains("series.csv"), "{}", e.message);
        assert!(
            e.message.contains("row 3 has no number in column 3"),
            "{}",
            e.message
        );
    }
}
