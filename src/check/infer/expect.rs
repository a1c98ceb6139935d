//! Checking `expect` entries: the target exists (an outcome for `share`; `decision_time`,
//! an observable or, without `observe`, a species for `mean`), the claimed values have the
//! target's unit, `at T` is a time on the sampling grid the experiment declares, and
//! `when` is a truth value of the parameters.

use super::{Inferer, Want};
use crate::ast::{Claim, ExpectStat, Expectation};
use crate::check::model::Symbol;
use crate::diagnostic::{Diagnostic, suggest};
use crate::ir::catalogue::kilobot::item_record;
use crate::ir::expect::DECISION_TIME;
use crate::units::Dim;

impl Inferer<'_> {
    pub(super) fn expectation(&mut self, e: &Expectation) {
        let mut dim = match e.stat {
            ExpectStat::Share => self.share_target(e).map(|_| Dim::NONE),
            ExpectStat::Mean => self.mean_target(e),
        };
        if let Some(at) = &e.at {
            self.sampled_at(at);
        }
        if let Some(minus) = subtracted(e) {
            dim = self.difference(e, &minus, dim);
        }
        if let Some(when) = &e.when {
            self.constant(when, Want::Bool, "the condition of an expectation");
        }
        let Some(dim) = dim else { return };
        match &e.claim {
            Claim::Compare { value, .. } => {
                self.constant(value, Want::Num(dim), "the claimed value");
            }
            Claim::Within { centre, tolerance } => {
                self.constant(centre, Want::Num(dim), "the claimed value");
                self.constant(tolerance, Want::Num(dim), "the claimed tolerance");
            }
        }
    }

    /// `mean(a - b)`: b is checked as a target of its own and must have a's unit.
    fn difference(
        &mut self,
        e: &Expectation,
        minus: &Expectation,
        dim: Option<Dim>,
    ) -> Option<Dim> {
        if e.stat == ExpectStat::Share {
            let d = Diagnostic::error("SW009", "a share of an outcome has no difference")
                .at(minus.target.span, "subtracted from a share")
                .help("differences are of means: `mean(a at T - b at T)`");
            self.errors.push(d);
            return None;
        }
        let other = self.mean_target(minus);
        if let Some(at) = &minus.at {
            self.sampled_at(at);
        }
        match (dim, other) {
            (Some(a), Some(b)) if a != b => {
                let d = Diagnostic::error(
                    "SW005",
                    format!(
                        "`{}` and `{}` have different units",
                        e.target.name.node, minus.target.name.node
                    ),
                )
                .at(e.target.span, "this unit")
                .at(minus.target.span, "subtracted from it")
                .help("a difference needs two values of the same unit");
                self.errors.push(d);
                None
            }
            (Some(a), Some(_)) => Some(a),
            _ => None,
        }
    }

    fn share_target(&mut self, e: &Expectation) -> Option<()> {
        let x = &self.m.experiment;
        let name = &e.target.name;
        if x.outcomes.iter().any(|o| o.name.node == name.node) && e.target.indices.is_empty() {
            return e.at.is_none().then_some(()).or_else(|| {
                let d = Diagnostic::error("SW009", "a share of an outcome has no time")
                    .at(e.target.span, "outcomes are decided at the stop")
                    .help("write `share(outcome)`; `at T` is for `mean(observable at T)`");
                self.errors.push(d);
                None
            });
        }
        let names = x.outcomes.iter().map(|o| o.name.node.as_str());
        let mut d = Diagnostic::error("SW001", format!("`{}` is not an outcome", name.node))
            .at(name.span, "not an outcome of this experiment");
        d = match suggest(&name.node, names.clone()) {
            Some(s) => d.help(format!("did you mean `{s}`?")),
            None if x.outcomes.is_empty() => {
                d.help("declare outcomes with `outcome NAME when ...`, or use `mean(...)`")
            }
            None => d.help(format!(
                "the outcomes are: {}",
                names.collect::<Vec<_>>().join(", ")
            )),
        };
        self.errors.push(d);
        None
    }

    /// The unit of what `mean(...)` reads, or `None` after reporting why it cannot.
    fn mean_target(&mut self, e: &Expectation) -> Option<Dim> {
        let name = &e.target.name.node;
        if name == DECISION_TIME {
            if e.at.is_some() {
                let d = Diagnostic::error("SW009", "the decision time has no time of its own")
                    .at(e.target.span, "one value per run")
                    .help("write `mean(decision_time)`");
                self.errors.push(d);
                return None;
            }
            return Some(Dim::TIME);
        }
        let x = &self.m.experiment;
        if let Some(k) = x.observables.iter().position(|o| o.name.node == *name) {
            return match self.observable(k)?.ty {
                crate::check::model::Ty::Num(d) => Some(d),
                _ => None,
            };
        }
        let species = matches!(self.m.symbols.get(name), Some(Symbol::Species(_)));
        if species && x.observables.is_empty() {
            self.used.insert(name.clone());
            return Some(Dim::NONE);
        }
        if let Some(d) = self.backend().and_then(|b| b.recorded(name))
            && e.target.indices.is_empty()
        {
            return Some(d);
        }
        // The item counters (their indices are checked against the sources and paths
        // when the world is lowered).
        if x.world.items.is_some() && item_record(name, !e.target.indices.is_empty()) {
            return Some(Dim::NONE);
        }
        self.errors.push(self.not_recorded(e));
        None
    }

    /// The back-end the experiment declares (the default without `backend`); `None` if
    /// the name is unknown (reported elsewhere).
    pub(super) fn backend(&self) -> Option<&'static crate::ir::catalogue::BackendInfo> {
        match &self.m.experiment.backend {
            Some(b) => crate::ir::catalogue::find(&b.node),
            None => crate::ir::catalogue::CATALOGUE.first().copied(),
        }
    }

    fn not_recorded(&self, e: &Expectation) -> Diagnostic {
        let x = &self.m.experiment;
        let name = &e.target.name;
        let mut names: Vec<&str> = x.observables.iter().map(|o| o.name.node.as_str()).collect();
        names.push(DECISION_TIME);
        names.extend(
            self.backend()
                .into_iter()
                .flat_map(|b| b.records.iter().map(|r| r.0)),
        );
        let d = Diagnostic::error(
            "SW001",
            format!("`{}` is not recorded by the run", name.node),
        )
        .at(name.span, "not an observable");
        match suggest(&name.node, names.iter().copied()) {
            Some(s) => d.help(format!("did you mean `{s}`?")),
            None if x.observables.is_empty() => d.help(format!(
                "without `observe`, every species is recorded; `{DECISION_TIME}` is each run's outcome time"
            )),
            None => d.help(format!("recorded: {}", names.join(", "))),
        }
    }

    /// `at T` needs a time and a sampling grid.
    fn sampled_at(&mut self, at: &crate::ast::Expr) {
        self.constant(at, Want::Num(Dim::TIME), "the time of an expectation");
        if self.m.experiment.sample_every.is_none() {
            let d = Diagnostic::error(
                "SW009",
                "`at T` reads the sampling grid, and the experiment samples nothing",
            )
            .at(at.span, "no samples to read")
            .help("add `sample every 1 s` (or another interval dividing T) to the experiment");
            self.errors.push(d);
        }
    }
}

/// The subtracted part of `mean(a - b)` as an expectation of its own (for checking and
/// lowering it like a target).
pub fn subtracted(e: &Expectation) -> Option<Expectation> {
    let (target, at) = e.minus.clone()?;
    Some(Expectation {
        target,
        at,
        minus: None,
        ..e.clone()
    })
}
