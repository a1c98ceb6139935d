//! Checking `plot` entries: `share(o)` names an outcome and `mean(...)` the decision time,
//! both over a swept parameter (and `by` another one); a series names something the run
//! records (an observable, a species without `observe`, a back-end's column such as
//! `msd`, with `items` the per-source `collected[j]` and `collection_rate[j]`) over `t`,
//! on a sampling grid. Every name gets a did-you-mean.

use super::Inferer;
use crate::ast::{ExpectStat, Ident, PlotEntry, PlotY, SpeciesRef};
use crate::check::model::Symbol;
use crate::diagnostic::{Diagnostic, suggest};
use crate::ir::expect::DECISION_TIME;

impl Inferer<'_> {
    pub(super) fn plot(&mut self, p: &PlotEntry) {
        match &p.y {
            PlotY::Stat(stat, target) => {
                self.plot_stat(*stat, target);
                self.swept_axis(&p.over, "a plot of a share or a mean per condition");
                if let Some(by) = &p.by {
                    self.plot_by(by, &p.over);
                }
                if let Some(across) = &p.across {
                    self.plot_across(p, across);
                }
            }
            PlotY::Series(r) => {
                self.plot_series(r);
                self.time_axis(p);
            }
        }
    }

    fn plot_stat(&mut self, stat: ExpectStat, target: &Ident) {
        let x = &self.m.experiment;
        let ok = match stat {
            ExpectStat::Share => x.outcomes.iter().any(|o| o.name.node == target.node),
            ExpectStat::Mean => target.node == DECISION_TIME,
        };
        if ok {
            return;
        }
        let names: Vec<&str> = match stat {
            ExpectStat::Share => x.outcomes.iter().map(|o| o.name.node.as_str()).collect(),
            ExpectStat::Mean => vec![DECISION_TIME],
        };
        let (what, help) = match stat {
            ExpectStat::Share => (
                "an outcome",
                "declare outcomes with `outcome NAME when ...`",
            ),
            ExpectStat::Mean => (
                "a per-run value",
                "`mean(decision_time)` plots the mean outcome time; plot an observable with `plot NAME over t`",
            ),
        };
        let mut d = Diagnostic::error("SW021", format!("`{}` is not {what}", target.node))
            .at(target.span, format!("not {what} of this experiment"));
        d = match suggest(&target.node, names.iter().copied()) {
            Some(s) => d.help(format!("did you mean `{s}`?")),
            None if names.is_empty() => d.help(help),
            None => d.help(format!("it can be: {}", names.join(", "))),
        };
        self.errors.push(d);
    }

    /// `over NAME` / `by NAME` must be a swept parameter.
    fn swept_axis(&mut self, axis: &Ident, what: &str) {
        let sweeps = &self.m.experiment.sweeps;
        if sweeps.iter().any(|s| s.name.node == axis.node) {
            return;
        }
        let names: Vec<&str> = sweeps.iter().map(|s| s.name.node.as_str()).collect();
        let mut d = Diagnostic::error("SW021", format!("`{}` is not a swept parameter", axis.node))
            .at(axis.span, format!("{what} needs a swept parameter here"));
        d = match suggest(&axis.node, names.iter().copied()) {
            Some(s) => d.help(format!("did you mean `{s}`?")),
            None if names.is_empty() => d.help("add `sweep NAME in [...]` to the experiment"),
            None => d.help(format!("the swept parameters are: {}", names.join(", "))),
        };
        self.errors.push(d);
    }

    fn plot_by(&mut self, by: &Ident, over: &Ident) {
        if by.node == over.node {
            let d = Diagnostic::error(
                "SW021",
                format!("`{}` is both the axis and the lines", by.node),
            )
            .at(by.span, "the same parameter as `over`")
            .help("`by` takes another swept parameter: one line per its value");
            self.errors.push(d);
            return;
        }
        self.swept_axis(by, "one line per value");
    }

    /// `over x, y`: a heat map over two swept parameters, drawn without `by` lines.
    fn plot_across(&mut self, p: &PlotEntry, across: &Ident) {
        if let Some(by) = &p.by {
            let d = Diagnostic::error("SW021", "a heat map has no lines")
                .at(by.span, "`by` draws lines")
                .help("write `over x, y` for a heat map or `over x by y` for lines");
            self.errors.push(d);
        }
        self.plot_by(across, &p.over);
    }

    fn time_axis(&mut self, p: &PlotEntry) {
        if p.over.node != "t" {
            let d = Diagnostic::error("SW021", "a series is plotted over time")
                .at(p.over.span, "not `t`")
                .help("write `over t`; a share or a mean is plotted over a swept parameter");
            self.errors.push(d);
        }
        if let Some(across) = &p.across {
            let d = Diagnostic::error("SW021", "a series over time has one axis")
                .at(across.span, "a second axis")
                .help("a heat map (`over x, y`) is for shares and means per condition");
            self.errors.push(d);
        }
        if let Some(by) = &p.by {
            let d = Diagnostic::error("SW021", "a series over time draws one line per element")
                .at(by.span, "`by` is for shares and means per condition")
                .help("remove `by ...`; every condition of a sweep gets its own figure");
            self.errors.push(d);
        }
        if self.m.experiment.sample_every.is_none() {
            let d = Diagnostic::error("SW021", "a plot over time needs the experiment's samples")
                .at(p.span, "nothing is sampled")
                .help("add `sample every 1 s` (or another interval) to the experiment");
            self.errors.push(d);
        }
    }

    /// The per-source series of an experiment with `items` (kilobot).
    fn item_series(&self) -> impl Iterator<Item = &'static str> + use<> {
        let kilobot = self.backend().is_some_and(|b| b.name == "kilobot");
        let items = kilobot && self.m.experiment.world.items.is_some();
        let series = crate::ir::catalogue::kilobot::ITEM_SERIES;
        series.iter().filter(move |_| items).map(|s| s.0)
    }

    /// A series must be recorded: an observable, a species (without `observe`), or a
    /// column the back-end always records.
    fn plot_series(&mut self, r: &SpeciesRef) {
        let x = &self.m.experiment;
        let name = &r.name.node;
        let observable = x.observables.iter().any(|o| o.name.node == *name);
        let species = matches!(self.m.symbols.get(name), Some(Symbol::Species(_)))
            && x.observables.is_empty();
        let column =
            r.indices.is_empty() && self.backend().and_then(|b| b.recorded(name)).is_some();
        let items = self.item_series().any(|s| s == name);
        if observable || species || column || items {
            if species {
                self.used.insert(name.clone());
            }
            return;
        }
        let mut names: Vec<&str> = x.observables.iter().map(|o| o.name.node.as_str()).collect();
        if x.observables.is_empty() {
            names.extend(self.m.species.iter().map(|s| s.name.node.as_str()));
        }
        names.extend(
            self.backend()
                .into_iter()
                .flat_map(|b| b.records.iter().map(|c| c.0)),
        );
        for s in self.item_series() {
            names.push(s);
        }
        let mut d = Diagnostic::error("SW021", format!("`{name}` is not recorded by the run"))
            .at(r.name.span, "nothing to plot");
        d = match suggest(name, names.iter().copied()) {
            Some(s) => d.help(format!("did you mean `{s}`?")),
            None => d.help(format!("recorded: {}", names.join(", "))),
        };
        self.errors.push(d);
    }
}
