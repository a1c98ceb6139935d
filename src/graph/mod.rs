//! `swarm graph`: a scenario's behaviours as state-machine diagrams (states with their LED
//! colours, transitions labelled with trigger and rate, the motion machine as a second
//! cluster) and its reaction network as a bipartite diagram, in Graphviz DOT or Mermaid.
//! Index families are drawn once (`C[i]`, `i in 1..n`) or, expanded, element by element
//! at the parameters' default values.
//! Top layer: reads the checked model and its sources; may import every layer below `cli`
//! (here: foundation, front end, `ir`, `check`, `lower`).

mod diagram;
mod dot;
mod machine;
mod mermaid;
mod motion;
mod names;
mod network;

pub use diagram::{Cluster, Diagram, Edge, Node, Shape};

use crate::check::Model;
use crate::diagnostic::Diagnostic;
use crate::lower::Expander;
use crate::source::SourceMap;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Format {
    #[default]
    Dot,
    Mermaid,
}

/// What the builders share: the model, its sources (labels are written as in the file),
/// and the expander of index families.
pub(crate) struct Cx<'a> {
    model: &'a Model,
    src: &'a SourceMap,
    ex: Expander<'a>,
    expand: bool,
}

/// The diagram of a checked model, or why there is none (nothing to draw, families that
/// do not expand).
pub fn diagram(
    model: &Model,
    src: &SourceMap,
    title: &str,
    expand: bool,
) -> Result<Diagram, Vec<Diagnostic>> {
    let mut cx = Cx {
        model,
        src,
        ex: Expander::new(model),
        expand,
    };
    let mut d = Diagram {
        title: title.to_string(),
        ..Diagram::default()
    };
    for b in &model.behaviours {
        d.clusters.push(machine::cluster(&mut cx, b));
    }
    if let Some((c, links)) = motion::cluster(&mut cx) {
        d.clusters.push(c);
        d.links = links;
    }
    d.clusters.extend(network::cluster(&mut cx));
    let errors = cx.ex.into_errors();
    if !errors.is_empty() {
        return Err(errors);
    }
    if d.clusters.is_empty() {
        let e = Diagnostic::error(
            "SW022",
            "the file declares no behaviour, motion or reaction to draw",
        )
        .help("`swarm graph` draws `behaviour` blocks, the experiment's `motion` and `reaction`s");
        return Err(vec![e]);
    }
    Ok(d)
}

/// The diagram as text in `format`.
pub fn render(d: &Diagram, format: Format) -> String {
    match format {
        Format::Dot => dot::write(d),
        Format::Mermaid => mermaid::write(d),
    }
}
