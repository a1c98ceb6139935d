//! The reactions written as reactions (not desugared from a behaviour's transitions) as a
//! bipartite cluster: species nodes, a box per reaction with its rate, edges from
//! reactants into the box and from the box to products, labelled with coefficients.

use super::Cx;
use super::diagram::{Cluster, Edge, Node, Shape, node_id};
use super::names;
use crate::ast::{Reaction, Term};

const ID: &str = "network";

/// The cluster, if the file writes any reaction.
pub fn cluster(cx: &mut Cx) -> Option<Cluster> {
    let reactions: Vec<Reaction> = cx
        .model
        .reactions
        .iter()
        .filter(|r| r.transition.is_none())
        .cloned()
        .collect();
    if reactions.is_empty() {
        return None;
    }
    let mut c = Cluster::new(ID, "reaction network".to_string());
    for r in &reactions {
        if cx.expand {
            for tuple in cx.ex.tuples(&r.binders) {
                element(cx, &mut c, r, &tuple);
            }
        } else {
            generic(cx, &mut c, r);
        }
    }
    Some(c)
}

fn generic(cx: &mut Cx, c: &mut Cluster, r: &Reaction) {
    let mut label = vec![names::generic(&r.name.node, &r.binders)];
    label.push(names::law(cx.src, &r.law, None));
    label.extend(names::guard(cx.src, &r.binders));
    let box_id = c.node(Node {
        id: node_id(&[ID, "r", &r.name.node]),
        label,
        shape: Shape::Reaction,
        fills: vec![],
    });
    for (terms, into) in [(&r.reactants, true), (&r.products, false)] {
        for term in terms {
            let species = c.node(family_node(cx, &term.species.name.node));
            let label = term
                .coefficient
                .as_ref()
                .map(|k| cx.src.slice(k.span).to_string())
                .into_iter()
                .collect();
            c.edges.push(arrow(&species, &box_id, into, label));
        }
    }
}

/// A species family's node: `C[i]` and its range, as declared.
fn family_node(cx: &Cx, name: &str) -> Node {
    let def = cx.model.species.iter().find(|s| s.name.node == name);
    let mut label = vec![match def {
        Some(d) => names::generic(name, &d.binders),
        None => name.to_string(),
    }];
    if let Some(d) = def.filter(|d| !d.binders.vars.is_empty()) {
        label.push(names::ranges(cx.src, &d.binders));
    }
    Node {
        id: node_id(&[ID, name]),
        label,
        shape: Shape::State,
        fills: vec![],
    }
}

fn element(cx: &mut Cx, c: &mut Cluster, r: &Reaction, tuple: &[i64]) {
    let rate = match &r.law {
        crate::ast::RateLaw::MassAction(e) | crate::ast::RateLaw::Propensity(e) => {
            cx.ex.value(&r.binders, tuple, e)
        }
    };
    let name = names::element(&r.name.node, tuple);
    let box_id = c.node(Node {
        id: node_id(&[ID, "r", &name]),
        label: vec![name.clone(), names::law(cx.src, &r.law, rate)],
        shape: Shape::Reaction,
        fills: vec![],
    });
    for (terms, into) in [(&r.reactants, true), (&r.products, false)] {
        for term in terms {
            let Some((species, k)) = element_term(cx, r, tuple, term) else {
                continue;
            };
            let id = c.node(Node {
                id: node_id(&[ID, &species]),
                label: vec![species],
                shape: Shape::State,
                fills: vec![],
            });
            let label = k
                .filter(|k| *k != 1.0)
                .map(crate::diagnostic::format_number);
            c.edges
                .push(arrow(&id, &box_id, into, label.into_iter().collect()));
        }
    }
}

/// One term of a reaction element: the species element's name and its coefficient.
fn element_term(
    cx: &mut Cx,
    r: &Reaction,
    tuple: &[i64],
    term: &Term,
) -> Option<(String, Option<f64>)> {
    let indices = cx.ex.indices(&r.binders, tuple, &term.species.indices)?;
    let k = match &term.coefficient {
        Some(e) => Some(cx.ex.value(&r.binders, tuple, e)?),
        None => None,
    };
    Some((names::element(&term.species.name.node, &indices), k))
}

/// An edge species -> reaction (`into`) or reaction -> species.
fn arrow(species: &str, reaction: &str, into: bool, label: Vec<String>) -> Edge {
    let (from, to) = if into {
        (species, reaction)
    } else {
        (reaction, species)
    };
    Edge {
        from: from.to_string(),
        to: to.to_string(),
        label,
        dashed: false,
    }
}
