//! `plot` entries lowered to [`Plot`]s: names resolved to what the run's files call them,
//! axes with the base units their values are written in. The checker has made sure each
//! names something the run records.

use crate::ast::{self, ExpectStat, ExprKind, PlotEntry};
use crate::check::Model;
use crate::ir::catalogue::BackendInfo;
use crate::ir::plot::{Axis, Plot, PlotY, unit_text};
use crate::units::Dim;

pub(super) fn plots(model: &Model, backend: &BackendInfo) -> Vec<Plot> {
    model
        .experiment
        .plots
        .iter()
        .map(|p| plot(model, backend, p))
        .collect()
}

fn plot(model: &Model, backend: &BackendInfo, p: &PlotEntry) -> Plot {
    let y = match &p.y {
        ast::PlotY::Stat(ExpectStat::Share, o) => PlotY::Share(o.node.clone()),
        ast::PlotY::Stat(ExpectStat::Mean, _) => PlotY::DecisionTime,
        ast::PlotY::Series(r) => series(backend, r),
    };
    Plot {
        y,
        over: axis(model, &p.over.node),
        across: p.across.as_ref().map(|a| axis(model, &a.node)),
        by: p.by.as_ref().map(|b| axis(model, &b.node)),
        band: p.band,
    }
}

fn axis(model: &Model, name: &str) -> Axis {
    let dim = match model.param_index(name) {
        Some(i) => model.params[i].dim,
        None if name == "t" => Dim::TIME,
        None => Dim::NONE,
    };
    Axis {
        name: name.to_string(),
        unit: unit_text(dim),
    }
}

/// `C[i]` (indices that are not all whole-number literals) is the whole family; `C[1]`
/// one element, named as the files name it; `msd` a back-end's column, with its unit.
fn series(backend: &BackendInfo, r: &ast::SpeciesRef) -> PlotY {
    let name = &r.name.node;
    let literal: Option<Vec<String>> = r
        .indices
        .iter()
        .map(|e| match e.node {
            ExprKind::Number(v, _) if v.fract() == 0.0 => Some(format!("{}", v as i64)),
            _ => None,
        })
        .collect();
    let items = crate::ir::catalogue::kilobot::ITEM_SERIES.iter();
    let unit = match items.clone().find(|s| s.0 == name) {
        Some((_, unit)) if backend.name == "kilobot" => unit.to_string(),
        _ => backend.recorded(name).map(unit_text).unwrap_or_default(),
    };
    match literal {
        Some(ix) if !ix.is_empty() => PlotY::Series {
            name: format!("{name}[{}]", ix.join(", ")),
            family: false,
            unit,
        },
        Some(_) => PlotY::Series {
            name: name.clone(),
            family: false,
            unit,
        },
        None => PlotY::Series {
            name: name.clone(),
            family: true,
            unit,
        },
    }
}
