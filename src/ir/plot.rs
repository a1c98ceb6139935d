//! Lowered `plot` entries: what a figure shows (an outcome's share or the decision time
//! per condition, or a recorded series over time), its axes with their base units, and its
//! JSON form in `manifest.json`, from which `swarm plot DIR` draws without the scenario.

use serde_json::{Value, json};

#[derive(Clone, Debug, PartialEq)]
pub enum PlotY {
    /// The share of runs with this outcome, with its 95 % interval.
    Share(String),
    /// The mean outcome time, with its 95 % interval.
    DecisionTime,
    /// A recorded series (`family`: every element `name[...]`), its unit.
    Series {
        name: String,
        family: bool,
        unit: String,
    },
}

/// An axis: `t` or a swept parameter, and the base unit its values are in (`""` for none).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub name: String,
    pub unit: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    pub y: PlotY,
    pub over: Axis,
    /// `over x, y`: the heat map's second axis.
    pub across: Option<Axis>,
    pub by: Option<Axis>,
    pub band: bool,
}

impl Plot {
    /// The scenario entry that declares this plot, as a user would write it.
    pub fn entry(&self) -> String {
        let y = match &self.y {
            PlotY::Share(o) => format!("share({o})"),
            PlotY::DecisionTime => "mean(decision_time)".to_string(),
            PlotY::Series {
                name, family: true, ..
            } => format!("{name}[i]"),
            PlotY::Series { name, .. } => name.clone(),
        };
        let by = self
            .by
            .as_ref()
            .map(|b| format!(" by {}", b.name))
            .unwrap_or_default();
        let across = self
            .across
            .as_ref()
            .map(|a| format!(", {}", a.name))
            .unwrap_or_default();
        let band = if self.band { " with band" } else { "" };
        format!("plot {y} over {}{across}{by}{band}", self.over.name)
    }

    pub fn to_json(&self) -> Value {
        let (kind, target, family, unit) = match &self.y {
            PlotY::Share(o) => ("share", o.as_str(), false, ""),
            PlotY::DecisionTime => ("decision_time", "decision_time", false, "s"),
            PlotY::Series { name, family, unit } => {
                ("series", name.as_str(), *family, unit.as_str())
            }
        };
        let axis = |a: &Axis| json!({ "name": a.name, "unit": a.unit });
        json!({
            "y": kind, "target": target, "family": family, "unit": unit,
            "over": axis(&self.over), "across": self.across.as_ref().map(axis),
            "by": self.by.as_ref().map(axis), "band": self.band,
        })
    }

    /// The plot a `to_json` value describes, or `None` if it is not one.
    pub fn from_json(v: &Value) -> Option<Plot> {
        let target = v["target"].as_str()?.to_string();
        let y = match v["y"].as_str()? {
            "share" => PlotY::Share(target),
            "decision_time" => PlotY::DecisionTime,
            "series" => PlotY::Series {
                name: target,
                family: v["family"].as_bool()?,
                unit: v["unit"].as_str()?.to_string(),
            },
            _ => return None,
        };
        let axis = |a: &Value| {
            Some(Axis {
                name: a["name"].as_str()?.to_string(),
                unit: a["unit"].as_str()?.to_string(),
            })
        };
        Some(Plot {
            y,
            over: axis(&v["over"])?,
            across: if v["across"].is_null() {
                None
            } else {
                Some(axis(&v["across"])?)
            },
            by: if v["by"].is_null() {
                None
            } else {
                Some(axis(&v["by"])?)
            },
            band: v["band"].as_bool()?,
        })
    }
}

/// A dimension's base unit as text: `s`, `m`, `m^2`, `m/s`, `1/s`, `""` for none.
pub fn unit_text(d: crate::units::Dim) -> String {
    let power = |u: &str, e: i8| match e {
        1 => u.to_string(),
        e => format!("{u}^{e}"),
    };
    let mut num = vec![];
    let mut den = vec![];
    for (u, e) in [("m", d.length), ("s", d.time)] {
        match e.cmp(&0) {
            std::cmp::Ordering::Greater => num.push(power(u, e)),
            std::cmp::Ordering::Less => den.push(power(u, -e)),
            std::cmp::Ordering::Equal => {}
        }
    }
    match (num.is_empty(), den.is_empty()) {
        (true, true) => String::new(),
        (_, true) => num.join(" "),
        (true, _) => format!("1/{}", den.join(" ")),
        _ => format!("{}/{}", num.join(" "), den.join(" ")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plot_survives_its_json_form_and_prints_its_entry() {
        let p = Plot {
            y: PlotY::Share("correct".into()),
            over: Axis {
                name: "n".into(),
                unit: String::new(),
            },
            across: None,
            by: Some(Axis {
                name: "strategy".into(),
                unit: String::new(),
            }),
            band: false,
        };
        assert_eq!(Plot::from_json(&p.to_json()), Some(p.clone()));
        assert_eq!(p.entry(), "plot share(correct) over n by strategy");
    }

    #[test]
    fn base_units_read_as_written() {
        use crate::units::Dim;
        assert_eq!(unit_text(Dim::TIME), "s");
        assert_eq!(unit_text(Dim::NONE), "");
        assert_eq!(unit_text(Dim::LENGTH.powi(2)), "m^2");
        assert_eq!(unit_text(Dim::LENGTH.per(Dim::TIME)), "m/s");
        assert_eq!(unit_text(Dim::NONE.per(Dim::TIME)), "1/s");
    }
}
