//! What the agent back-ends (kilobot and points) share: the compiled behaviour
//! ([`program`]), its decision update ([`decide`]) and the option sites with their timed
//! changes ([`sites`]).

pub mod decide;
pub mod program;
pub mod record;
pub mod sites;
