//! The runtime the agent back-ends (kilobot and points) share: the decision update of the
//! compiled behaviour ([`decide`]), the option sites as agents perceive them with their
//! timed changes ([`sites`]), and the time-grid recorder of samples and tracks ([`record`]).
//! May import: foundation, `ir`.

pub mod decide;
pub mod record;
pub mod sites;
