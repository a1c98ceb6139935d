//! What one condition of a points experiment runs: the lowered, span-free world and the
//! compiled behaviour.

pub use crate::ir::program::Program;
pub use crate::ir::sites::{SiteEvent, SiteSpec};

#[derive(Clone, Debug, PartialEq)]
pub struct PointsSetup {
    pub width: f64,
    pub height: f64,
    /// Periodic boundaries; otherwise agents reflect off the arena's walls.
    pub torus: bool,
    pub agents: usize,
    /// Distance moved per step, m.
    pub step_length: f64,
    /// Steps between two random headings.
    pub straight_steps: u32,
    /// Agents hear neighbours within this distance, m.
    pub comm_radius: f64,
    /// DeMaMAS's quirk: an agent on its way to resample hears only neighbours of higher
    /// index (see [`super::sim`]).
    pub latent_hears_higher_index: bool,
    pub sites: Vec<SiteSpec>,
    /// Timed changes of the sites, sorted by time (in steps).
    pub site_events: Vec<SiteEvent>,
    pub program: Program,
    /// Record every agent's position on this time grid (`track every`), steps.
    pub track_every: Option<f64>,
}
