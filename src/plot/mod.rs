//! `swarm plot DIR`: figures from a run's output folder, written to `DIR/plots/` as SVG and
//! PNG. The plots the scenario declares (`plot ...`, kept in `manifest.json`), or without
//! any, the default set: every outcome's share over the swept parameters, every
//! sampled series over time with its 95 % band, and with `items` each source's
//! collection rate (items per minute) with its band.
//! Top layer: reads the run's files, never a back-end; may import every layer below `cli`
//! (here: foundation, `ir`).

mod draw;
mod figure;
mod figures;
mod folder;
mod rates;

pub use figure::{Figure, Line, Spread};
pub use folder::Folder;

use crate::diagnostic::Diagnostic;
use crate::ir::plot::{Axis, Plot, PlotY};
use std::path::{Path, PathBuf};

/// Draw every plot of the folder into `DIR/plots/`; the files written, in order, or every
/// plot's problem (a missing file names the scenario entry that writes it).
pub fn plot_folder(dir: &Path) -> Result<Vec<PathBuf>, Vec<Diagnostic>> {
    let folder = Folder::read(dir).map_err(|d| vec![d])?;
    let plots = if folder.plots.is_empty() {
        default_plots(&folder)
    } else {
        folder.plots.clone()
    };
    let mut figures = vec![];
    let mut errors = vec![];
    for p in &plots {
        match figures::figures(p, &folder) {
            Ok(f) => figures.extend(f),
            Err(d) => errors.push(d),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    write_figures(&dir.join("plots"), &figures).map_err(|e| {
        vec![Diagnostic::error(
            "SW022",
            format!("cannot write the figures: {e}"),
        )]
    })
}

/// The figures of every plot of a folder, without writing them (for tests and callers
/// that render elsewhere).
pub fn figures_of(folder: &Folder, plots: &[Plot]) -> Result<Vec<Figure>, Diagnostic> {
    let mut out = vec![];
    for p in plots {
        out.extend(figures::figures(p, folder)?);
    }
    Ok(out)
}

/// The figure as SVG text.
pub fn svg(f: &Figure) -> Result<String, String> {
    draw::svg(f)
}

fn write_figures(dir: &Path, figures: &[Figure]) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create `{}`: {e}", dir.display()))?;
    let mut written = vec![];
    for f in figures {
        let svg_path = dir.join(format!("{}.svg", f.stem));
        let text = draw::svg(f)?;
        std::fs::write(&svg_path, text)
            .map_err(|e| format!("cannot write `{}`: {e}", svg_path.display()))?;
        let png_path = dir.join(format!("{}.png", f.stem));
        draw::png(f, &png_path)?;
        written.push(svg_path);
        written.push(png_path);
    }
    Ok(written)
}

/// Without declared plots: each outcome's share over the first swept parameter (a line
/// per value of the second), and each sampled series (family) over time with its band
/// (the collection rates among them).
pub fn default_plots(folder: &Folder) -> Vec<Plot> {
    let axis = |name: &str, unit: &str| Axis {
        name: name.to_string(),
        unit: unit.to_string(),
    };
    let mut plots = vec![];
    if let Some(first) = folder.swept.first() {
        let mut outcomes: Vec<&str> = vec![];
        for r in &folder.outcomes {
            if !outcomes.contains(&r.outcome.as_str()) {
                outcomes.push(&r.outcome);
            }
        }
        for o in outcomes {
            plots.push(Plot {
                y: PlotY::Share(o.to_string()),
                over: axis(first, ""),
                across: None,
                by: folder.swept.get(1).map(|b| axis(b, "")),
                band: false,
            });
        }
    }
    let mut families: Vec<&str> = vec![];
    for r in folder.series.iter().flatten() {
        let base = r.name.split('[').next().unwrap_or(&r.name);
        if !families.contains(&base) {
            families.push(base);
        }
    }
    for name in families {
        plots.push(Plot {
            y: PlotY::Series {
                name: name.to_string(),
                family: false,
                unit: match name {
                    "msd" => "m^2".into(),
                    "collection_rate" => "items/min".into(),
                    _ => String::new(),
                },
            },
            over: axis("t", "s"),
            across: None,
            by: None,
            band: true,
        });
    }
    plots
}
