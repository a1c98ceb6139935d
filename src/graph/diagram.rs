//! The drawing-neutral shape of a diagram: clusters of nodes and labelled edges, and edges
//! between clusters. The builders fill it from the model; `dot` and `mermaid` print it.

/// A whole diagram: one cluster per state machine or reaction network, and the edges that
/// join clusters (a decision state that sets a motion state).
#[derive(Clone, Debug, Default)]
pub struct Diagram {
    pub title: String,
    pub clusters: Vec<Cluster>,
    pub links: Vec<Edge>,
}

#[derive(Clone, Debug)]
pub struct Cluster {
    /// Unique among the diagram's clusters; a prefix of its nodes' ids.
    pub id: String,
    pub label: String,
    pub nodes: Vec<Node>,
    pub edges: Vec<Edge>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A state of a machine or a species: a rounded node.
    State,
    /// A reaction of a network: a box between its reactants and products.
    Reaction,
}

#[derive(Clone, Debug)]
pub struct Node {
    /// Letters, digits and `_` only, so both formats take it unquoted.
    pub id: String,
    /// Lines of text.
    pub label: Vec<String>,
    pub shape: Shape,
    /// Fill colours as `#rrggbb` (LED colours; several for a folded family whose elements
    /// show different ones).
    pub fills: Vec<String>,
}

#[derive(Clone, Debug)]
pub struct Edge {
    pub from: String,
    pub to: String,
    pub label: Vec<String>,
    /// Drawn dashed: an edge that is not a transition (a motion set by a decision state).
    pub dashed: bool,
}

impl Cluster {
    pub fn new(id: &str, label: String) -> Self {
        Cluster {
            id: id.to_string(),
            label,
            nodes: vec![],
            edges: vec![],
        }
    }

    /// Add a node unless one with its id is there; returns its id.
    pub fn node(&mut self, node: Node) -> String {
        let id = node.id.clone();
        if !self.nodes.iter().any(|n| n.id == id) {
            self.nodes.push(node);
        }
        id
    }
}

/// A node id from parts: every character outside `[A-Za-z0-9]` becomes `_`.
pub fn node_id(parts: &[&str]) -> String {
    let joined = parts.join("__");
    joined
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// The text colour readable on a fill (white on dark fills).
pub fn text_on(fill: &str) -> &'static str {
    let channel =
        |k: usize| u8::from_str_radix(fill.get(k..k + 2).unwrap_or("ff"), 16).unwrap_or(255);
    let luma = 0.299 * channel(1) as f64 + 0.587 * channel(3) as f64 + 0.114 * channel(5) as f64;
    if luma < 110.0 { "#ffffff" } else { "#000000" }
}
