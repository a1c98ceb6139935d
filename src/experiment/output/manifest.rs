//! `manifest.json`: everything needed to reproduce the results: tool version, scenario
//! hash, back-end, seed, every condition's parameters. How the run was invoked (command
//! line, threads) is in `invocation.json`: it does not change the results.

use super::Inputs;
use super::Provenance;
use crate::experiment::Experiment;

/// The file's text.
pub fn write(o: &Inputs) -> String {
    manifest(o.x, o.provenance)
}

fn manifest(x: &Experiment, prov: &Provenance) -> String {
    use serde_json::json;
    let conditions: Vec<_> = x
        .conditions
        .iter()
        .map(|c| {
            let params: serde_json::Map<String, serde_json::Value> = c.param_names.iter().cloned().zip(c.params.iter().map(|v| json!(v))).collect();
            json!({ "condition": c.index + 1, "swept": c.swept.iter().map(|(n, v)| json!({"name": n, "value": v})).collect::<Vec<_>>(), "parameters": params })
        })
        .collect();
    let m = json!({
        "tool": "swarmlang",
        "version": env!("CARGO_PKG_VERSION"),
        "scenario": prov.scenario,
        "scenario_sha256": prov.scenario_hash,
        "sources": prov.sources.iter().map(|(path, sha)| json!({"path": path, "sha256": sha})).collect::<Vec<_>>(),
        "backend": x.settings.backend.name,
        "seed": x.settings.seed,
        "replicates": x.settings.replicates,
        "rng": "Xoshiro256++ per replicate, seeded by SplitMix64(seed, hash of the values of the parameters the condition reads or sweeps, replicate)",
        "units": "time in seconds, length in metres",
        "conditions": conditions,
        // The declared figures, which `swarm plot DIR` draws from this folder.
        "plots": x.settings.plots.iter().map(|p| p.to_json()).collect::<Vec<_>>(),
    });
    serde_json::to_string_pretty(&m).expect("JSON values serialise") + "\n"
}
