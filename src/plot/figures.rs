//! Figures from a plot and a folder's rows: a share or the decision time over a swept
//! parameter, one line per value of `by`, one figure per combination of the other swept
//! parameters; a series over time, one figure per condition for a family (a line per
//! element), or one figure with a line per condition for a single series.

use super::figure::{Figure, Line, Spread};
use super::folder::{Folder, OutcomeRow, SeriesRow};
use crate::diagnostic::{Diagnostic, format_number};
use crate::ir::plot::{Axis, Plot, PlotY};

pub fn figures(plot: &Plot, folder: &Folder) -> Result<Vec<Figure>, Diagnostic> {
    match &plot.y {
        PlotY::Share(_) | PlotY::DecisionTime => per_condition(plot, folder),
        PlotY::Series { name, family, unit } => {
            let rows = folder.series_for(plot)?;
            over_time(plot, rows, &folder.swept, (name, *family, unit))
        }
    }
}

fn axis_label(a: &Axis) -> String {
    if a.unit.is_empty() {
        a.name.clone()
    } else {
        format!("{} ({})", a.name, a.unit)
    }
}

/// `name = value` for each swept parameter at `positions`.
fn describe(swept: &[String], positions: &[usize], values: &[f64]) -> String {
    let parts: Vec<String> = positions
        .iter()
        .map(|&i| format!("{} = {}", swept[i], format_number(values[i])))
        .collect();
    parts.join(", ")
}

/// A file-name-safe stem.
fn stem(text: &str) -> String {
    let s: String = text
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    s.split('_')
        .filter(|p| !p.is_empty())
        .collect::<Vec<_>>()
        .join("_")
}

fn position(folder: &Folder, plot: &Plot, a: &Axis) -> Result<usize, Diagnostic> {
    folder
        .swept
        .iter()
        .position(|s| *s == a.name)
        .ok_or_else(|| {
            Diagnostic::error(
            "SW022",
            format!(
                "`{}` was not swept in the run in `{}`: `{}` needs it",
                a.name,
                folder.dir.display(),
                plot.entry()
            ),
        )
        .help(format!(
            "run the scenario without `--set {}=...` so that its sweep over `{}` is in the results",
            a.name, a.name
        ))
        })
}

/// One condition's y value and 95 % interval for the plot's statistic, from its rows.
fn statistic(plot: &Plot, rows: &[&OutcomeRow]) -> Option<(f64, Option<(f64, f64)>)> {
    match &plot.y {
        PlotY::Share(o) => rows
            .iter()
            .find(|r| r.outcome == *o)
            .map(|r| (r.fraction, Some(r.ci))),
        _ => pooled_time(rows),
    }
}

/// The mean outcome time over all of a condition's runs, pooled from the per-outcome
/// means and standard deviations, with a normal 95 % interval.
fn pooled_time(rows: &[&OutcomeRow]) -> Option<(f64, Option<(f64, f64)>)> {
    let parts: Vec<(f64, f64, f64)> = rows
        .iter()
        .filter_map(|r| r.time.map(|(m, sd)| (r.count, m, sd)))
        .filter(|(n, _, _)| *n > 0.0)
        .collect();
    let n: f64 = parts.iter().map(|p| p.0).sum();
    if n == 0.0 {
        return None;
    }
    let mean = parts.iter().map(|(k, m, _)| k * m).sum::<f64>() / n;
    if n < 2.0 {
        return Some((mean, None));
    }
    let ss: f64 = parts
        .iter()
        .map(|(k, m, sd)| (k - 1.0) * sd * sd + k * (m - mean) * (m - mean))
        .sum();
    let half = 1.96 * (ss / (n - 1.0)).sqrt() / n.sqrt();
    Some((mean, Some((mean - half, mean + half))))
}

fn per_condition(plot: &Plot, folder: &Folder) -> Result<Vec<Figure>, Diagnostic> {
    if let Some(across) = &plot.across {
        return heat_maps(plot, folder, across);
    }
    let over = position(folder, plot, &plot.over)?;
    let by = plot
        .by
        .as_ref()
        .map(|b| position(folder, plot, b))
        .transpose()?;
    let rest: Vec<usize> = (0..folder.swept.len())
        .filter(|i| *i != over && Some(*i) != by)
        .collect();
    let mut figures: Vec<Figure> = vec![];
    for rows in by_condition(folder) {
        let values = &rows[0].swept;
        let Some((y, ci)) = statistic(plot, &rows) else {
            continue;
        };
        let facet = describe(&folder.swept, &rest, values);
        let figure = facet_figure(&mut figures, plot, &facet);
        let label = by.map_or_else(|| plot.y_name(), |b| describe(&folder.swept, &[b], values));
        let line = line_for(figure, label);
        line.points.push((values[over], y, ci));
    }
    for f in &mut figures {
        for l in &mut f.lines {
            l.points.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
    }
    Ok(figures)
}

/// `over x, y`: a heat map of the statistic per facet of the other swept parameters.
fn heat_maps(plot: &Plot, folder: &Folder, across: &Axis) -> Result<Vec<Figure>, Diagnostic> {
    let over = position(folder, plot, &plot.over)?;
    let up = position(folder, plot, across)?;
    let rest: Vec<usize> = (0..folder.swept.len())
        .filter(|i| *i != over && *i != up)
        .collect();
    let mut figures: Vec<Figure> = vec![];
    for rows in by_condition(folder) {
        let values = &rows[0].swept;
        let Some((v, _)) = statistic(plot, &rows) else {
            continue;
        };
        let facet = describe(&folder.swept, &rest, values);
        let figure = facet_figure(&mut figures, plot, &facet);
        figure.y_label = axis_label(across);
        figure
            .heat
            .get_or_insert_with(Default::default)
            .set(values[over], values[up], v);
    }
    Ok(figures)
}

/// The outcome rows of each condition, in the file's order.
fn by_condition(folder: &Folder) -> Vec<Vec<&OutcomeRow>> {
    let mut conditions: Vec<usize> = folder.outcomes.iter().map(|r| r.condition).collect();
    conditions.dedup();
    conditions
        .into_iter()
        .map(|c| {
            folder
                .outcomes
                .iter()
                .filter(|r| r.condition == c)
                .collect()
        })
        .collect()
}

/// The line labelled `label` of `figure`, made on first use.
fn line_for(figure: &mut Figure, label: String) -> &mut Line {
    match figure.lines.iter().position(|l| l.label == label) {
        Some(k) => &mut figure.lines[k],
        None => {
            figure.lines.push(Line {
                label,
                points: vec![],
            });
            figure.lines.last_mut().expect("just pushed")
        }
    }
}

/// The figure of one facet (a combination of the other swept parameters, or for a family's
/// series one condition), made on first use.
fn facet_figure<'a>(figures: &'a mut Vec<Figure>, plot: &Plot, facet: &str) -> &'a mut Figure {
    let title = match facet {
        "" => plot.title(),
        f => format!("{} ({f})", plot.title()),
    };
    if let Some(k) = figures.iter().position(|f| f.title == title) {
        return &mut figures[k];
    }
    figures.push(Figure {
        stem: stem(&format!(
            "{} {facet}",
            plot.entry().trim_start_matches("plot ")
        )),
        title,
        x_label: axis_label(&plot.over),
        y_label: plot.y_label(),
        spread: match plot.y {
            PlotY::Series { .. } if plot.band => Spread::Band,
            PlotY::Series { .. } => Spread::None,
            _ => Spread::Bars,
        },
        unit_interval: matches!(plot.y, PlotY::Share(_)),
        lines: vec![],
        heat: None,
    });
    figures.last_mut().expect("just pushed")
}

fn matches(row: &str, name: &str, family: bool) -> bool {
    let element = row
        .strip_prefix(name)
        .is_some_and(|rest| rest.starts_with('['));
    row == name && !family || element
}

fn over_time(
    plot: &Plot,
    rows: &[SeriesRow],
    swept: &[String],
    (name, family, _unit): (&str, bool, &str),
) -> Result<Vec<Figure>, Diagnostic> {
    let chosen: Vec<&SeriesRow> = rows
        .iter()
        .filter(|r| matches(&r.name, name, family))
        .collect();
    if chosen.is_empty() {
        let names: Vec<&str> = {
            let mut n: Vec<&str> = rows.iter().map(|r| r.name.as_str()).collect();
            n.dedup();
            n
        };
        return Err(Diagnostic::error(
            "SW022",
            format!(
                "`series.csv` records no `{name}`: `{}` has nothing to draw",
                plot.entry()
            ),
        )
        .help(format!("it records: {}", names.join(", "))));
    }
    let elements = {
        let mut e: Vec<&str> = vec![];
        for r in &chosen {
            if !e.contains(&r.name.as_str()) {
                e.push(&r.name);
            }
        }
        e
    };
    let all: Vec<usize> = (0..swept.len()).collect();
    let mut figures: Vec<Figure> = vec![];
    let per_condition = elements.len() > 1;
    for r in chosen {
        let where_ = describe(swept, &all, &r.swept);
        let (facet, label) = if per_condition {
            (where_, r.name.clone())
        } else if where_.is_empty() {
            (String::new(), r.name.clone())
        } else {
            (String::new(), where_)
        };
        let figure = facet_figure(&mut figures, plot, &facet);
        let line = line_for(figure, label);
        line.points
            .push((r.time, r.mean, if plot.band { r.ci } else { None }));
    }
    Ok(figures)
}

/// Titles and labels from the names in the file.
trait Words {
    fn y_name(&self) -> String;
    fn title(&self) -> String;
    fn y_label(&self) -> String;
}

impl Words for Plot {
    fn y_name(&self) -> String {
        match &self.y {
            PlotY::Share(o) => format!("share {o}"),
            PlotY::DecisionTime => "decision time".to_string(),
            PlotY::Series { name, .. } => name.clone(),
        }
    }

    fn title(&self) -> String {
        let by = match (&self.by, &self.across) {
            (Some(b), _) => format!(" by {}", b.name),
            (_, Some(a)) => format!(" and {}", a.name),
            _ => String::new(),
        };
        match &self.y {
            PlotY::Share(o) => format!("Share of runs ending {o}, over {}{by}", self.over.name),
            PlotY::DecisionTime => format!("Mean decision time over {}{by}", self.over.name),
            PlotY::Series { name, .. } => format!("{name} over time"),
        }
    }

    fn y_label(&self) -> String {
        match &self.y {
            PlotY::Share(o) => format!("share {o} (95 % CI)"),
            PlotY::DecisionTime => "decision time (s, 95 % CI)".to_string(),
            PlotY::Series { name, unit, .. } if unit.is_empty() => {
                let band = if self.band {
                    " (mean, 95 % band)"
                } else {
                    " (mean)"
                };
                format!("{name}{band}")
            }
            PlotY::Series { name, unit, .. } => {
                let band = if self.band {
                    ", mean, 95 % band"
                } else {
                    ", mean"
                };
                format!("{name} ({unit}{band})")
            }
        }
    }
}
