//! # swarmlang
//!
//! A declarative scenario language for swarm robotics and its interpreter.
//!
//! # Steps
//! 1. [`syntax`]: text -> spanned [`ast`] (the only code touching pest; grammar in `grammar/`).
//! 2. [`loader`]: the scenario and its `import`s (files or the embedded [`stdlib`]), each
//!    parsed once, into a [`source::SourceMap`].
//! 3. [`check`]: names, arity, types and units -> a checked [`check::Model`].
//! 4. [`lower`]: model + one condition's parameters -> the span-free plan core
//!    ([`ir::Plan`]) and, for agent back-ends, the agent program ([`lower::agents`]).
//! 5. [`backend`]: the registry; each back-end lowers its own world onto the plan and runs
//!    replicates, one seeded stream each: [`backend::ssa`] (exact Gillespie),
//!    [`backend::kilobot`] (rapier2d physics, infrared messages, the ARK),
//!    [`backend::points`] (point agents, as DeMaMAS), the last two over the shared agent
//!    runtime [`agents`].
//! 6. [`experiment`]: sweeps, preparing every condition, replicates in parallel through the
//!    registry, summaries and output files; shards of a sweep, their merge, and the SLURM
//!    scripts that run them.
//! 7. [`lint`]: a registry of rules with stable codes ([`codes`]) over the checked model and
//!    the prepared sweep.
//! 8. Results people look at, read from the checked model or a run's files: [`graph`]
//!    (state machines and reaction networks as DOT or Mermaid), [`plot`] (figures of an
//!    output folder), [`replay`] (an HTML page animating a tracked run).
//! 9. [`cli`]: the `swarm` commands, which only call the stages above.
//!
//! Beside the pipeline, [`yield_model`] holds the yield model of chapter 6 (eqs 6.4-6.6):
//! the fit of eq 6.5 to (robots on trail, items per minute) data and the yield over
//! allocations of workers (`swarm yield`), on the foundation alone.
//!
//! Beside the pipeline, for editors: [`fmt`] (`swarm fmt`, the canonical layout over the
//! concrete tree [`syntax::cst`]) and [`lsp`] (`swarm lsp`, the language server over the
//! checker and the linter).
//!
//! Layers import only downwards (foundation, the yield model, front end, [`ir`], check,
//! lower, agents, backend, experiment, lint, results, lsp, cli); `tests/all/layering.rs` enforces it and
//! `docs/architecture.md` is the map.
//!
//! Diagnostics from every stage are [`diagnostic::Diagnostic`]s, rendered by miette at the edge.
//!
//! # Determinism contract
//! For a given scenario text, parameter overrides and seed, every result (outcomes, times,
//! counts, trajectories) is bit-for-bit identical whatever the number of threads: replicate
//! k of a condition draws only from its own stream `Stream::new(seed, key, k)`, where the
//! key hashes the condition's resolved parameter values (so pinning one condition of a
//! sweep with `--set` reproduces it exactly); conditions and reactions are iterated in
//! source order, and results are gathered in (condition, replicate) order. The same holds
//! for a sweep that stopped and was resumed (`swarm run --out DIR --resume`: each finished
//! run is kept on disk bit for bit, `experiment::keep`) and for merged shards; the ssa
//! event cap decides only whether a run may finish, never what a finished run drew.

// Foundation: std and crates only (and each other, in this order).
pub mod codes;
pub mod diagnostic;
pub mod rng;
pub mod source;
pub mod span;
pub mod units;
// The yield model of chapter 6 (eqs 6.4-6.6): on the foundation alone.
pub mod yield_model;
// Front end.
pub mod ast;
pub mod fmt;
pub mod loader;
pub mod stdlib;
pub mod syntax;
// Span-free data shared by lowering and the back-ends.
pub mod ir;
// Stages.
pub mod agents;
pub mod backend;
pub mod check;
pub mod lower;
// Top: drivers.
pub mod cli;
pub mod experiment;
pub mod graph;
pub mod lint;
pub mod lsp;
pub mod plot;
pub mod replay;
