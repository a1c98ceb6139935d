//! The yield model of chapter 6 (eqs 6.4-6.6), independent of the simulator: the swarm's
//! yield R over allocations of workers to sources, the congestion delay T_C, and the fit of
//! eq 6.5 to (robots on trail, items per minute) pairs that gives each source's beta, T_0
//! and kappa. docs/yield.md states the equations and the input layouts.
//!
//! - [`source`]: one source's parameters and what eqs 6.4-6.6 predict for it;
//! - [`table`]: CSV files with every cell's span, for diagnostics at file, line, column;
//! - [`data`]: the fit's input layouts (pairs, or a run's series) -> pairs per source;
//! - [`fit`]: Levenberg-Marquardt, standard errors, R^2_GoF;
//! - [`params`]: the parameter table the map reads (and the fit writes);
//! - [`map`]: R over the (rho/rho_w, rho_w S) grid, and the best share per worker count;
//! - [`report`]: the fit's and the map's text and CSV.
//!
//! May import: the foundation only (`span`, `source`, `diagnostic`, `units`).

pub mod data;
pub mod fit;
pub mod map;
pub mod params;
pub mod report;
pub mod source;
pub mod table;

/// A data or parameter file that cannot be read as the layout it should have.
pub const MALFORMED: &str = "SW201";
/// A value out of range in such a file (a negative count, an unknown source).
pub const INVALID: &str = "SW202";
/// Data too few or too flat to fit a source.
pub const DEGENERATE: &str = "SW203";
/// A fit that failed: parameters not identifiable, or no convergence.
pub const FIT_FAILED: &str = "SW204";
