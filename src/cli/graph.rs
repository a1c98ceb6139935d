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
    /// For a scenario that chooses imports by a parameter (`import ... when p == v`): draw
    /// the variant where the parameter is VALUE (default: its default value)
    #[arg(long, value_name = "VALUE")]
    pub variant: Option<f64>,
}

/// The model to draw: the variant `--variant` names, else the default's (said on stderr
/// when the scenario has others).
fn chosen_variant(
    model: &crate::check::Model,
    value: Option<f64>,
) -> Result<&crate::check::Model, String> {
    let Some(alt) = &model.alternatives else {
        return match value {
            None => Ok(model),
            Some(_) => Err("--variant: the scenario chooses no imports by a parameter".into()),
        };
    };
    let show = crate::diagnostic::format_number;
    let values = || {
        alt.variants
            .iter()
            .map(|v| show(v.value))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match value {
        None => {
            eprintln!(
                "note: drawing the variant where `{}` = {} (the default); --variant VALUE draws another of {}",
                alt.param,
                show(alt.variants[0].value),
                values()
            );
            Ok(model)
        }
        Some(v) => alt.variant(v).map(|v| &v.model).ok_or_else(|| {
            format!(
                "--variant: no import is chosen where `{}` = {}; the variants are {}",
                alt.param,
                show(v),
                values()
            )
        }),
    }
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
    let model = match chosen_variant(&checked.model, a.variant) {
        Ok(m) => m,
        Err(msg) => {
            eprintln!("error: {msg}");
            return super::EXIT_USAGE;
        }
    };
    let d = match graph::diagram(model, &sources, &title, a.expand) {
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
