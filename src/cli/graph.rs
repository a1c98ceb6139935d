//! `swarm graph FILE [--format dot|mermaid] [--expand] [-o OUT]`: the behaviours' state
//! machines, the motion machine and the reaction network as a diagram.

use super::{EXIT_FAILURE, EXIT_OK, fail};
use crate::graph::{self, Format};
use std::path::PathBuf;

#[derive(clap::ValueEnum, Clone, Copy, Debug, Default)]
pub enum FormatArg {
    /// Graphviz DOT (`dot -Tsvg`)
    #[default]
    Dot,
    /// A Mermaid flowchart (renders in Markdown on GitHub)
    Mermaid,
}

#[derive(clap::Args, Debug)]
pub struct GraphArgs {
    /// The scenario or module file
    pub file: PathBuf,
    /// Output format
    #[arg(long, value_enum, default_value_t = FormatArg::Dot)]
    pub format: FormatArg,
    /// Draw every element of an index family (at the parameters' defaults), not the family once
    #[arg(long)]
    pub expand: bool,
    /// Write the diagram here instead of stdout
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

pub fn execute(a: GraphArgs) -> i32 {
    let (sources, checked) = crate::check::load_and_check(&a.file);
    let checked = match checked {
        Ok(c) if !c.has_errors() => c,
        Ok(c) => return fail(&sources, &c.diagnostics),
        Err(e) => return fail(&sources, &e),
    };
    let title = a
        .file
        .file_stem()
        .map_or_else(|| "swarm".to_string(), |s| s.to_string_lossy().into_owned());
    let d = match graph::diagram(&checked.model, &sources, &title, a.expand) {
        Ok(d) => d,
        Err(e) => return fail(&sources, &e),
    };
    let format = match a.format {
        FormatArg::Dot => Format::Dot,
        FormatArg::Mermaid => Format::Mermaid,
    };
    let text = graph::render(&d, format);
    match &a.output {
        None => {
            print!("{text}");
            EXIT_OK
        }
        Some(path) => match std::fs::write(path, text) {
            Ok(()) => EXIT_OK,
            Err(e) => {
                eprintln!("error: cannot write {}: {e}", path.display());
                EXIT_FAILURE
            }
        },
    }
}
