//! `swarm plot DIR`: figures from a run's output folder into `DIR/plots/` (the scenario's
//! declared plots, or the default set).

use super::{EXIT_FAILURE, EXIT_OK, report};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// A folder written by `swarm run FILE --out DIR`
    pub dir: PathBuf,
}

pub fn execute(a: PlotArgs) -> i32 {
    plot_into(&a.dir)
}

/// Draw a folder's plots and list what was written; the exit code.
pub fn plot_into(dir: &Path) -> i32 {
    match crate::plot::plot_folder(dir) {
        Ok(files) => {
            let svgs = files
                .iter()
                .filter(|f| f.extension().is_some_and(|e| e == "svg"))
                .count();
            println!(
                "wrote {svgs} figures (SVG and PNG) to {}",
                dir.join("plots").display()
            );
            EXIT_OK
        }
        Err(errors) => {
            report(&crate::source::SourceMap::default(), &errors);
            EXIT_FAILURE
        }
    }
}
