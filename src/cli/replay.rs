//! `swarm replay DIR [--condition C] [--replicate K] -o replay.html`: an animated page of
//! one tracked run.

use super::{EXIT_FAILURE, EXIT_OK, report};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ReplayArgs {
    /// A folder written by `swarm run FILE --out DIR` of a tracked experiment
    pub dir: PathBuf,
    /// The condition (1-based, as in conditions.csv)
    #[arg(long, default_value_t = 1)]
    pub condition: usize,
    /// The replicate (0-based, as in replicates.csv)
    #[arg(long, default_value_t = 0)]
    pub replicate: usize,
    /// The page to write
    #[arg(short = 'o', long = "output", default_value = "replay.html")]
    pub output: PathBuf,
}

pub fn execute(a: ReplayArgs) -> i32 {
    match crate::replay::replay(&a.dir, a.condition, a.replicate, &a.output) {
        Ok(w) => {
            println!(
                "wrote {} ({} robots, {} frames, {} KB; the track packs {} KB into it)",
                a.output.display(),
                w.robots,
                w.frames,
                w.bytes / 1024,
                w.raw / 1024
            );
            EXIT_OK
        }
        Err(d) => {
            report(&crate::source::SourceMap::default(), &[d]);
            EXIT_FAILURE
        }
    }
}
