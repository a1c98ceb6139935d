//! A [`Diagram`] as Graphviz DOT: one `subgraph cluster_*` per cluster, states as rounded
//! boxes filled with their LED colours (striped for a family of several), reactions as
//! small boxes, links between clusters dashed.

use super::diagram::{Cluster, Diagram, Edge, Node, Shape, text_on};
use std::fmt::Write;

pub fn write(d: &Diagram) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "digraph {} {{", quote(&d.title));
    out.push_str("  rankdir=LR;\n  compound=true;\n");
    out.push_str("  node [fontname=\"Helvetica\", fontsize=11];\n");
    out.push_str("  edge [fontname=\"Helvetica\", fontsize=9];\n");
    for c in &d.clusters {
        cluster(&mut out, c);
    }
    for e in &d.links {
        edge(&mut out, "  ", e);
    }
    out.push_str("}\n");
    out
}

fn cluster(out: &mut String, c: &Cluster) {
    let _ = writeln!(out, "  subgraph cluster_{} {{", c.id);
    let _ = writeln!(out, "    label={};", quote(&c.label));
    for n in &c.nodes {
        node(out, n);
    }
    for e in &c.edges {
        edge(out, "    ", e);
    }
    out.push_str("  }\n");
}

fn node(out: &mut String, n: &Node) {
    let label = if n.fills.len() > 1 {
        swatches(n)
    } else {
        quote(&n.label.join("\n"))
    };
    let mut attrs = vec![format!("label={label}")];
    attrs.push(match n.shape {
        Shape::State => "shape=box".to_string(),
        Shape::Reaction => "shape=box, height=0.2, fontsize=9".to_string(),
    });
    let mut style = match n.shape {
        Shape::State => vec!["rounded"],
        Shape::Reaction => vec![],
    };
    match n.fills.as_slice() {
        [] => {}
        [one] => {
            style.push("filled");
            attrs.push(format!(
                "fillcolor=\"{one}\", fontcolor=\"{}\"",
                text_on(one)
            ));
        }
        _ => {} // drawn as swatches under the label
    }
    if !style.is_empty() {
        attrs.push(format!("style=\"{}\"", style.join(",")));
    }
    let _ = writeln!(out, "    {} [{}];", n.id, attrs.join(", "));
}

fn edge(out: &mut String, indent: &str, e: &Edge) {
    let mut attrs = vec![];
    if !e.label.is_empty() {
        attrs.push(format!("label={}", quote(&e.label.join("\n"))));
    }
    if e.dashed {
        attrs.push("style=dashed".to_string());
    }
    let attrs = if attrs.is_empty() {
        String::new()
    } else {
        format!(" [{}]", attrs.join(", "))
    };
    let _ = writeln!(out, "{indent}{} -> {}{attrs};", e.from, e.to);
}

/// A family whose elements show different colours: its label over a row of swatches, one
/// per colour (an HTML-like label).
fn swatches(n: &Node) -> String {
    let cols = n.fills.len();
    let mut rows: Vec<String> = n
        .label
        .iter()
        .map(|l| format!("<TR><TD COLSPAN=\"{cols}\">{}</TD></TR>", html(l)))
        .collect();
    let cells: Vec<String> = n
        .fills
        .iter()
        .map(|f| format!("<TD BGCOLOR=\"{f}\" WIDTH=\"10\" HEIGHT=\"8\"></TD>"))
        .collect();
    rows.push(format!("<TR>{}</TR>", cells.concat()));
    format!(
        "<<TABLE BORDER=\"0\" CELLBORDER=\"0\" CELLSPACING=\"1\">{}</TABLE>>",
        rows.concat()
    )
}

fn html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A DOT string literal; a newline becomes `\n` (a centred line break).
fn quote(s: &str) -> String {
    let escaped = s
        .replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n");
    format!("\"{escaped}\"")
}
