//! The integration tests, one binary (one link on a 2-core machine instead of one per file).
//! Each module is one area: run `cargo test --test all <module>::` for one of them.

mod common;

mod cli;
mod controller;
mod determinism;
mod diagnostics;
mod editors;
mod expect;
mod fmt;
mod foraging;
mod golden;
mod graph;
mod hostile;
mod invariants;
mod kilobot;
mod kilobot_motion;
mod layering;
mod lsp;
mod memory;
mod micro_macro;
mod motion_machines;
mod output;
mod plot;
mod points;
mod replay;
mod resume;
mod robustness;
mod shards;
mod snapshot;
mod stdlib;
mod thesis;
mod tools;
mod validation;
mod variants;
mod worlds;
mod yield_model;
