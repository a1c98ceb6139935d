//! `world.json`: per condition, the arena, walls, sites and body size the run's robots
//! moved in (when the experiment tracks them), so that `swarm replay` can draw
//! `positions.csv` without the scenario.

use super::Inputs;

/// The file's text.
pub fn write(o: &Inputs) -> String {
    use serde_json::json;
    let conditions: Vec<_> = o
        .x
        .conditions
        .iter()
        .map(|c| {
            let swept: Vec<_> = c
                .swept
                .iter()
                .map(|(n, v)| json!({"name": n, "value": v}))
                .collect();
            let states = &c.plan.net.species;
            let scene = c
                .plan
                .backend
                .as_ref()
                .and_then(|b| b.scene())
                .map(|s| s.to_json());
            json!({ "condition": c.index + 1, "swept": swept, "states": states, "scene": scene })
        })
        .collect();
    let m = json!({ "tool": "swarmlang", "conditions": conditions });
    serde_json::to_string_pretty(&m).expect("JSON values serialise") + "\n"
}
