//! The integration tests, one binary (one link on a 2-core machine instead of one per file).
//! Each module is one area: run `cargo test --test all <module>::` for one of them.

mod common;

mod cli;
mod controller;
mod determinism;
mod diagnostics;
mod expect;
mod golden;
mod invariants;
mod kilobot;
mod kilobot_motion;
mod layering;
mod memory;
mod micro_macro;
mod motion_machines;
mod output;
mod points;
mod robustness;
mod snapshot;
mod stdlib;
mod thesis;
mod validation;
mod worlds;
