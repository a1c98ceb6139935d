//! A behaviour's state machine as a cluster: a node per state (per family, or per element
//! when expanded) filled with its LED colours, an edge per transition labelled with its
//! trigger and rate.

use super::Cx;
use super::diagram::{Cluster, Edge, Node, Shape, node_id};
use super::names;
use crate::ast::{Behaviour, LedColour, StateDecl, Transition, Trigger};
use crate::ir::program::COLOURS;

pub fn cluster(cx: &mut Cx, b: &Behaviour) -> Cluster {
    let id = node_id(&[&b.name.node]);
    let mut c = Cluster::new(&id, format!("behaviour {}", b.name.node));
    for s in &b.states {
        for node in states(cx, b, &id, s) {
            c.node(node);
        }
    }
    for t in &b.transitions {
        c.edges.extend(transitions(cx, &id, t));
    }
    c
}

/// The node id of state `name` (with `tuple` when expanded) in cluster `cluster`.
pub fn state_id(cluster: &str, name: &str, tuple: Option<&[i64]>) -> String {
    let indices: Vec<String> = tuple.unwrap_or(&[]).iter().map(i64::to_string).collect();
    let mut parts = vec![cluster, name];
    parts.extend(indices.iter().map(String::as_str));
    node_id(&parts)
}

fn states(cx: &mut Cx, b: &Behaviour, cluster: &str, s: &StateDecl) -> Vec<Node> {
    let name = &s.name.node;
    if !cx.expand {
        let mut label = vec![names::generic(name, &s.binders)];
        if !s.binders.vars.is_empty() {
            label.push(names::ranges(cx.src, &s.binders));
        }
        let fills = family_fills(cx, b, name);
        return vec![Node {
            id: state_id(cluster, name, None),
            label,
            shape: Shape::State,
            fills,
        }];
    }
    let tuples = cx.ex.tuples(&s.binders);
    tuples
        .iter()
        .map(|tuple| Node {
            id: state_id(cluster, name, Some(tuple)),
            label: vec![names::element(name, tuple)],
            shape: Shape::State,
            fills: element_fill(cx, b, name, tuple).into_iter().collect(),
        })
        .collect()
}

/// The colours of a family's `led` entries that have elements, in file order, distinct.
fn family_fills(cx: &mut Cx, b: &Behaviour, state: &str) -> Vec<String> {
    let mut fills: Vec<String> = vec![];
    for led in b.robot.iter().flat_map(|r| &r.leds) {
        if led.state.name.node != state {
            continue;
        }
        let tuples = cx.ex.tuples(&led.binders);
        let Some(first) = tuples.first() else {
            continue;
        };
        if let Some(fill) = colour(cx, &led.binders, first, &led.colour)
            && !fills.contains(&fill)
        {
            fills.push(fill);
        }
    }
    fills
}

/// The colour of the `led` entry that covers one element of a state family, if any.
fn element_fill(cx: &mut Cx, b: &Behaviour, state: &str, element: &[i64]) -> Option<String> {
    for led in b.robot.iter().flat_map(|r| &r.leds) {
        if led.state.name.node != state {
            continue;
        }
        for tuple in cx.ex.tuples(&led.binders) {
            let names = cx.ex.indices(&led.binders, &tuple, &led.state.indices);
            if names.as_deref() == Some(element) {
                return colour(cx, &led.binders, &tuple, &led.colour);
            }
        }
    }
    None
}

/// An LED colour as `#rrggbb` (channels 0..3 scaled to 0..255; an unlit LED dark grey).
fn colour(cx: &mut Cx, b: &crate::ast::Binders, tuple: &[i64], c: &LedColour) -> Option<String> {
    let rgb = match c {
        LedColour::Named(n) => COLOURS.iter().find(|(name, _)| *name == n.node)?.1,
        LedColour::Rgb(ch) => {
            let mut rgb = [0u8; 3];
            for (k, e) in ch.iter().enumerate() {
                rgb[k] = cx.ex.value(b, tuple, e)?.clamp(0.0, 3.0) as u8;
            }
            rgb
        }
    };
    if rgb == [0, 0, 0] {
        return Some("#404040".to_string());
    }
    Some(format!(
        "#{:02x}{:02x}{:02x}",
        rgb[0] * 85,
        rgb[1] * 85,
        rgb[2] * 85
    ))
}

fn transitions(cx: &mut Cx, cluster: &str, t: &Transition) -> Vec<Edge> {
    if !cx.expand {
        return vec![generic_transition(cx, cluster, t)];
    }
    let tuples = cx.ex.tuples(&t.binders);
    tuples
        .iter()
        .filter_map(|tuple| element_transition(cx, cluster, t, tuple))
        .collect()
}

/// A robot controller's `when` condition and direct `probability`, as written.
fn robot_parts(src: &crate::source::SourceMap, t: &Transition) -> Vec<String> {
    let r = &t.robot;
    let when = r
        .when
        .as_ref()
        .map(|e| format!("when {}", src.slice(e.span)));
    let p = r
        .probability
        .as_ref()
        .map(|e| format!("probability {}", src.slice(e.span)));
    when.into_iter().chain(p).collect()
}

fn generic_transition(cx: &mut Cx, cluster: &str, t: &Transition) -> Edge {
    let mut label = vec![format!(
        "{}: {} -> {}",
        names::generic(&t.name.node, &t.binders),
        names::reference(cx.src, &t.from),
        names::reference(cx.src, &t.to)
    )];
    label.extend(match &t.trigger {
        Some(Trigger::Message(r)) => {
            Some(format!("on message from {}", names::reference(cx.src, r)))
        }
        Some(Trigger::Discovery(e)) => Some(format!("on discovery({})", cx.src.slice(e.span))),
        Some(Trigger::Arrival(_)) => Some("on arrival".to_string()),
        Some(Trigger::Ark(_)) => Some("on ark message".to_string()),
        None => None,
    });
    label.extend(robot_parts(cx.src, t));
    label.push(names::law(cx.src, &t.law, None));
    label.extend(names::guard(cx.src, &t.binders));
    Edge {
        from: state_id(cluster, &t.from.name.node, None),
        to: state_id(cluster, &t.to.name.node, None),
        label,
        dashed: false,
    }
}

/// One element of a transition family; `None` for one whose rate is a constant zero (it
/// never fires) or whose indices do not evaluate (kept as an error).
fn element_transition(cx: &mut Cx, cluster: &str, t: &Transition, tuple: &[i64]) -> Option<Edge> {
    let b = &t.binders;
    let rate = cx.ex.value(b, tuple, rate_expr(t));
    if rate == Some(0.0) {
        return None;
    }
    let from = cx.ex.indices(b, tuple, &t.from.indices)?;
    let to = cx.ex.indices(b, tuple, &t.to.indices)?;
    let (fname, tname) = (&t.from.name.node, &t.to.name.node);
    let mut label = vec![format!(
        "{}: {} -> {}",
        names::element(&t.name.node, tuple),
        names::element(fname, &from),
        names::element(tname, &to)
    )];
    label.extend(match &t.trigger {
        Some(Trigger::Message(r)) => {
            let sender = cx.ex.indices(b, tuple, &r.indices)?;
            Some(format!(
                "on message from {}",
                names::element(&r.name.node, &sender)
            ))
        }
        Some(Trigger::Discovery(e)) => {
            let site = cx.ex.indices(b, tuple, std::slice::from_ref(e))?;
            Some(format!("on discovery({})", site[0]))
        }
        Some(Trigger::Arrival(_)) => Some("on arrival".to_string()),
        Some(Trigger::Ark(_)) => Some("on ark message".to_string()),
        None => None,
    });
    label.push(names::law(cx.src, &t.law, rate));
    Some(Edge {
        from: state_id(cluster, fname, Some(&from)),
        to: state_id(cluster, tname, Some(&to)),
        label,
        dashed: false,
    })
}

fn rate_expr(t: &Transition) -> &crate::ast::Expr {
    match &t.law {
        crate::ast::RateLaw::MassAction(e) | crate::ast::RateLaw::Propensity(e) => e,
    }
}
