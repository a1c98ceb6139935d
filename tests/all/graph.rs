//! `swarm graph`: the DOT and Mermaid text of the thesis's behaviours (snapshots), DOT that
//! Graphviz accepts, expanded families element by element, and a file with nothing to draw.

use crate::{common, tools};
use std::process::Command;

fn graph(file: &str, args: &[&str]) -> (bool, String, String) {
    let (code, out, err) = common::swarm(&[&["graph", file][..], args].concat());
    (code == 0, out, err)
}

fn snapshot(name: &str, text: &str) {
    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!(format!("graph_{name}"), text);
    });
}

#[test]
fn cdci_dc_and_weighted_voter_diagrams() {
    for (file, name) in [
        ("stdlib/decision/cdci_behaviour.swarm", "cdci_behaviour"),
        ("stdlib/decision/dc_behaviour.swarm", "dc_behaviour"),
        ("stdlib/adaptation/weighted_voter.swarm", "weighted_voter"),
    ] {
        let (ok, dot, err) = graph(file, &[]);
        assert!(ok, "{err}");
        snapshot(name, &dot);
    }
    let (ok, mermaid, err) = graph("stdlib/decision/cdci.swarm", &["--format", "mermaid"]);
    assert!(ok, "{err}");
    snapshot("cdci", &mermaid);
}

/// Graphviz parses and lays out every diagram: folded, expanded, with a motion cluster.
#[test]
fn dot_renders_with_graphviz() {
    let dot = tools::require("dot", "graphviz");
    for (file, args) in [
        ("stdlib/decision/cdci_behaviour.swarm", &[][..]),
        ("stdlib/decision/cdci_behaviour.swarm", &["--expand"][..]),
        ("stdlib/decision/cdci.swarm", &[][..]),
        ("scenarios/ch5/fig5_15.swarm", &[][..]),
        ("scenarios/ch4/fig4_7.swarm", &["--expand"][..]),
    ] {
        let (ok, text, err) = graph(file, args);
        assert!(ok, "{file}: {err}");
        let (code, svg, stderr) = common::piped(Command::new(&dot).arg("-Tsvg"), &text);
        assert!(code == 0 && stderr.is_empty(), "{file} {args:?}: {stderr}");
        assert!(svg.contains("<svg"));
    }
}

/// `--expand` draws one node per element at the defaults (cdci_model: n = 6 options) and
/// one edge per element of each transition family: 6 + 6 + 6 + 30 for CDCI.
#[test]
fn expanded_families_have_one_node_per_element() {
    let (ok, dot, err) = graph("stdlib/decision/cdci_behaviour.swarm", &["--expand"]);
    assert!(ok, "{err}");
    let nodes = dot
        .lines()
        .filter(|l| l.contains("[label=") && !l.contains("->"))
        .count();
    let edges = dot.lines().filter(|l| l.contains(" -> decision__")).count();
    assert_eq!(nodes, 7, "{dot}");
    assert_eq!(edges, 48, "{dot}");
    assert!(
        dot.contains("decision__C__1 [label=\"C[1]\", shape=box, fillcolor=\"#ffff00\""),
        "{dot}"
    );
    assert!(
        dot.contains("inhibit[1, 2]: C[2] -> U\\non message from C[1]"),
        "{dot}"
    );
}

#[test]
fn a_file_without_behaviour_or_reaction_says_so() {
    let dir = std::env::temp_dir().join(format!("swarm-graph-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("params.swarm");
    std::fs::write(&file, "param n = 3\n").unwrap();
    let (code, _, err) = common::swarm(&["graph", file.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(
        err.contains("SW022") && err.contains("no behaviour, motion or reaction"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
