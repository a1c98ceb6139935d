//! The standard library shipped inside the binary, so `import stdlib/...` works for an
//! installed `swarm` with no source tree, and means the same from any folder. Only
//! `$SWARMLANG_STDLIB`, when set, takes precedence; `tests/all/stdlib.rs` checks this table
//! lists every file of `stdlib/` with its current text.
//! Front end: may import the foundation.

/// (path under `stdlib/`, text)
pub const FILES: &[(&str, &str)] = &[
    (
        "decision/cdci.swarm",
        include_str!("../stdlib/decision/cdci.swarm"),
    ),
    (
        "decision/cdci_behaviour.swarm",
        include_str!("../stdlib/decision/cdci_behaviour.swarm"),
    ),
    (
        "decision/cdci_model.swarm",
        include_str!("../stdlib/decision/cdci_model.swarm"),
    ),
    (
        "decision/dc_behaviour.swarm",
        include_str!("../stdlib/decision/dc_behaviour.swarm"),
    ),
    (
        "adaptation/weighted_voter.swarm",
        include_str!("../stdlib/adaptation/weighted_voter.swarm"),
    ),
    (
        "foraging/forager.swarm",
        include_str!("../stdlib/foraging/forager.swarm"),
    ),
    (
        "foraging/double_bridge.swarm",
        include_str!("../stdlib/foraging/double_bridge.swarm"),
    ),
    (
        "foraging/two_sources.swarm",
        include_str!("../stdlib/foraging/two_sources.swarm"),
    ),
];

/// The embedded text of `stdlib/<path>`.
pub fn embedded(path: &str) -> Option<&'static str> {
    FILES
        .iter()
        .find(|(p, _)| *p == path)
        .map(|(_, text)| *text)
}
