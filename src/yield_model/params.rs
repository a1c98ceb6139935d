//! The per-source parameter table `swarm yield map` reads (docs/yield.md): columns
//! `source`, `distance_m`, `beta`, `t0_s`, `kappa`, and optionally `n_crit` and `quality`
//! (given on the command line otherwise). `swarm yield fit --out` writes this layout.

use super::data::source_id;
use super::source::Source;
use super::table::{Cell, Row, Table, number};
use super::{INVALID, MALFORMED};
use crate::diagnostic::Diagnostic;
use std::collections::BTreeMap;

const REQUIRED: [&str; 5] = ["source", "distance_m", "beta", "t0_s", "kappa"];

/// Values the command line gives for every source (or per source id), used where the
/// table has no such column.
#[derive(Clone, Debug, Default)]
pub struct Fill {
    pub n_crit: PerSource,
    pub quality: PerSource,
}

/// A value for all sources, or one per source id.
#[derive(Clone, Debug, Default)]
pub struct PerSource {
    pub all: Option<f64>,
    pub by_id: BTreeMap<u32, f64>,
}

impl PerSource {
    pub fn get(&self, id: u32) -> Option<f64> {
        self.by_id.get(&id).copied().or(self.all)
    }
}

/// Every source of the table, in id order.
pub fn read_sources(t: &Table, fill: &Fill) -> Result<Vec<Source>, Vec<Diagnostic>> {
    let what = "a parameter table has the columns source, distance_m, beta, t0_s, kappa (and n_crit, quality, or --ncrit, --quality)";
    let cols = t.require(&REQUIRED, what)?;
    let mut out: BTreeMap<u32, (Source, &Row)> = BTreeMap::new();
    let mut errors = vec![];
    for row in &t.rows {
        match source_row(t, row, &cols, fill) {
            Ok(s) => match out.get(&s.id) {
                Some((_, first)) => errors.push(Diagnostic::defined_twice(
                    INVALID,
                    format!("source {} is given twice", s.id),
                    row.span,
                    first.span,
                )),
                None => {
                    out.insert(s.id, (s, row));
                }
            },
            Err(e) => errors.extend(e),
        }
    }
    if errors.is_empty() && out.is_empty() {
        errors.push(
            Diagnostic::error(MALFORMED, "the table has no sources")
                .at(t.header_span(), "only a header"),
        );
    }
    if errors.is_empty() {
        Ok(out.into_values().map(|(s, _)| s).collect())
    } else {
        Err(errors)
    }
}

fn source_row(
    t: &Table,
    row: &Row,
    cols: &[usize],
    fill: &Fill,
) -> Result<Source, Vec<Diagnostic>> {
    let mut errors = vec![];
    let cell = |i: usize| &row.cells[cols[i]];
    let id = source_id(cell(0)).unwrap_or_else(|e| {
        errors.push(e);
        0
    });
    let mut value = |cell: Option<&Cell>, name: &str, given: Option<f64>, positive: bool| -> f64 {
        let v = match (cell, given) {
            (Some(c), _) => in_range(c, name, positive),
            (None, Some(v)) => Ok(v),
            (None, None) => Err(t.missing(
                name,
                &format!(
                    "give `{name}` per source in the table or for all sources on the command line"
                ),
            )),
        };
        v.unwrap_or_else(|e| {
            errors.push(e);
            f64::NAN
        })
    };
    let optional = |name: &str| t.column(name).map(|c| &row.cells[c]);
    let s = Source {
        id,
        distance: value(Some(cell(1)), "distance_m", None, true),
        beta: value(Some(cell(2)), "beta", None, false),
        t0: value(Some(cell(3)), "t0_s", None, false),
        kappa: value(Some(cell(4)), "kappa", None, false),
        n_crit: value(optional("n_crit"), "n_crit", fill.n_crit.get(id), true),
        quality: value(optional("quality"), "quality", fill.quality.get(id), false),
    };
    if errors.is_empty() {
        Ok(s)
    } else {
        Err(errors)
    }
}

/// A parameter: a number at least zero (above zero when `positive`).
fn in_range(cell: &Cell, name: &str, positive: bool) -> Result<f64, Diagnostic> {
    let v = number(cell, name)?;
    if v < 0.0 || (positive && v == 0.0) {
        let bound = if positive {
            "above zero"
        } else {
            "at least zero"
        };
        return Err(Diagnostic::error(
            INVALID,
            format!("`{name}` must be {bound}, not {}", cell.text),
        )
        .at(cell.span, format!("column `{name}`")));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str, fill: &Fill) -> Result<Vec<Source>, Vec<Diagnostic>> {
        read_sources(&Table::parse(0, text).unwrap(), fill)
    }

    #[test]
    fn missing_columns_come_from_the_command_line() {
        let fill = Fill {
            n_crit: PerSource {
                all: Some(100.0),
                by_id: BTreeMap::from([(2, 80.0)]),
            },
            quality: PerSource {
                all: Some(1.0),
                ..PerSource::default()
            },
        };
        let s = read(
            "source,distance_m,beta,t0_s,kappa\n2,0.5,1.091,0.805,0.991\n1,1,0.951,0.0004,3.692\n",
            &fill,
        )
        .unwrap();
        assert_eq!(
            (s[0].id, s[0].n_crit, s[1].n_crit, s[1].quality),
            (1, 100.0, 80.0, 1.0)
        );
    }

    #[test]
    fn a_missing_value_is_one_error_and_bad_values_each_one() {
        let e = read(
            "source,distance_m,beta,t0_s,kappa,quality\n1,0,1,-1,1,1\n1,1,1,1,1,1\n",
            &Fill::default(),
        )
        .unwrap_err();
        let msgs: Vec<_> = e.iter().map(|d| d.message.as_str()).collect();
        assert_eq!(
            msgs,
            [
                "`distance_m` must be above zero, not 0",
                "`t0_s` must be at least zero, not -1",
                "no column `n_crit`",
                "no column `n_crit`"
            ]
        );
    }

    #[test]
    fn a_source_given_twice_is_an_error() {
        let fill = Fill {
            n_crit: PerSource {
                all: Some(1.0),
                ..PerSource::default()
            },
            quality: PerSource {
                all: Some(1.0),
                ..PerSource::default()
            },
        };
        let e = read(
            "source,distance_m,beta,t0_s,kappa\n1,1,1,1,1\n1,1,1,1,1\n",
            &fill,
        )
        .unwrap_err();
        assert_eq!(e[0].message, "source 1 is given twice");
    }
}
