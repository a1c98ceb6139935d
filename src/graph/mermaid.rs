//! A [`Diagram`] as a Mermaid flowchart (renders in GitHub Markdown): one `subgraph` per
//! cluster, states as rounded nodes with their LED colour, reactions as boxes, links
//! between clusters dotted.

use super::diagram::{Diagram, Edge, Node, Shape, text_on};
use std::fmt::Write;

pub fn write(d: &Diagram) -> String {
    let mut out = String::from("flowchart LR\n");
    let mut styles = String::new();
    for c in &d.clusters {
        let _ = writeln!(out, "  subgraph {}[{}]", c.id, quote(&c.label));
        for n in &c.nodes {
            node(&mut out, &mut styles, n);
        }
        for e in &c.edges {
            edge(&mut out, "    ", e);
        }
        out.push_str("  end\n");
    }
    for e in &d.links {
        edge(&mut out, "  ", e);
    }
    out.push_str(&styles);
    out
}

fn node(out: &mut String, styles: &mut String, n: &Node) {
    let label = quote(&n.label.join("\n"));
    let _ = match n.shape {
        Shape::State => writeln!(out, "    {}({label})", n.id),
        Shape::Reaction => writeln!(out, "    {}[{label}]", n.id),
    };
    // Mermaid fills with one colour: a family of several shows its first.
    if let Some(fill) = n.fills.first() {
        let _ = writeln!(
            styles,
            "  style {} fill:{fill},color:{}",
            n.id,
            text_on(fill)
        );
    }
}

fn edge(out: &mut String, indent: &str, e: &Edge) {
    let arrow = if e.dashed { "-.->" } else { "-->" };
    if e.label.is_empty() {
        let _ = writeln!(out, "{indent}{} {arrow} {}", e.from, e.to);
    } else {
        let label = quote(&e.label.join("\n"));
        let _ = writeln!(out, "{indent}{} {arrow}|{label}| {}", e.from, e.to);
    }
}

/// A Mermaid quoted label: quotes as `#quot;`, line breaks as `<br/>`.
fn quote(s: &str) -> String {
    let escaped = s
        .replace('"', "#quot;")
        .replace('<', "#lt;")
        .replace('>', "#gt;")
        .replace('\n', "<br/>");
    format!("\"{escaped}\"")
}
