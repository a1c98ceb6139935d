//! The lowered, span-free description of one condition that a back-end runs: the reaction
//! set, the stop rule, outcomes and observables (the plan core, built by `lower`), and the
//! back-end's own world behind the [`BackendPlan`] seam (built by `backend/<name>/lower.rs`).

use super::Ex;
use super::program::Program;
use crate::span::Span;
use std::any::Any;
use std::sync::Arc;

#[derive(Clone, Debug, PartialEq)]
pub enum Law {
    /// Mass action with this rate constant (may depend on `t`, not on the state).
    MassAction(Ex),
    /// An explicit propensity.
    Propensity(Ex),
}

impl Law {
    /// The rate constant or propensity expression.
    pub fn expr(&self) -> &Ex {
        match self {
            Law::MassAction(e) | Law::Propensity(e) => e,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct LoweredReaction {
    pub name: String,
    /// (species, multiplicity), species unique.
    pub reactants: Vec<(u32, u32)>,
    /// Net change per firing, species unique, zero changes dropped.
    pub delta: Vec<(u32, i64)>,
    pub law: Law,
    /// The source reaction (kept for run-time error messages).
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct TimedChange {
    pub time: f64,
    pub sets: Vec<(u32, Ex)>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ReactionSet {
    pub species: Vec<String>,
    pub initial: Vec<i64>,
    /// The system size S of the mass-action convention (1 when the file sets none).
    pub size: f64,
    pub reactions: Vec<LoweredReaction>,
    /// Sorted by time.
    pub changes: Vec<TimedChange>,
}

#[derive(Clone, Debug)]
pub struct Plan {
    pub net: ReactionSet,
    pub stop: Ex,
    /// The run ends at this time at the latest (from `or t >= T` in the stop condition).
    pub horizon: f64,
    pub outcomes: Vec<(String, Option<Ex>)>,
    pub observables: Vec<(String, Ex)>,
    pub sample_every: Option<f64>,
    /// Outcome times are reported from here (`times from T`; 0 by default).
    pub times_from: f64,
    /// The back-end's own world (arena, robots, compiled network...), lowered by the
    /// back-end the experiment runs on; `None` until then.
    pub backend: Option<Arc<dyn BackendPlan>>,
    /// The experiment's expectations whose `when` holds in this condition.
    pub expectations: Vec<super::expect::Expectation>,
    /// Trailing averages `average(x, W)` that stop, outcomes and observables read (agent
    /// back-ends): x over the last W seconds, read as the species after the real ones.
    pub averages: Vec<(Ex, f64)>,
    /// The parameters (indices) whose values the plan was lowered from, ascending: what
    /// keys the condition's random streams, so an unused parameter changes no draw.
    pub params_read: Vec<usize>,
}

impl Plan {
    /// The robot memory's names (agent back-ends), in the program's order.
    pub fn memory_names(&self) -> Vec<&str> {
        self.program().map_or_else(Vec::new, |p| {
            p.memory.iter().map(|m| m.0.as_str()).collect()
        })
    }

    /// The agent program the back-end runs, if it runs one.
    pub fn program(&self) -> Option<&Program> {
        self.backend.as_ref().and_then(|b| b.program())
    }

    /// The back-end's world as its concrete type (`None` for another back-end's world).
    pub fn world<T: BackendPlan>(&self) -> Option<&T> {
        self.backend.as_ref()?.as_any().downcast_ref::<T>()
    }
}

/// What a back-end keeps of one condition beside the plan core: its lowered world. The
/// seam that lets a back-end live in its own folder: the plan core never names it.
pub trait BackendPlan: std::fmt::Debug + Send + Sync + Any {
    /// The compiled agent behaviour, for back-ends that run one (lints read it).
    fn program(&self) -> Option<&Program> {
        None
    }
    /// The most events one run may take, for back-ends that cap them: a run that finished
    /// with more events than this would have failed under it.
    fn event_cap(&self) -> Option<u64> {
        None
    }
    /// How many robot poses a run ending by `horizon` keeps at most (`track every`
    /// points x robots), for the estimate of what results take (0: it tracks nothing).
    fn tracked_per_run(&self, horizon: f64) -> f64 {
        let _ = horizon;
        0.0
    }
    /// How many tracked field cells (bytes) a run ending by `horizon` keeps at most.
    fn tracked_field_cells(&self, horizon: f64) -> f64 {
        let _ = horizon;
        0.0
    }
    /// The arena, walls and sites as a picture of a run shows them (agent back-ends).
    fn scene(&self) -> Option<super::scene::Scene> {
        None
    }
    /// For [`Plan::world`]'s downcast.
    fn as_any(&self) -> &dyn Any;
}
