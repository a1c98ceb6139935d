//! `invocation.json`: how this output was made (the command line and the worker threads),
//! apart from `manifest.json`, which holds only what determines the results. Results do not
//! depend on either, so a sweep merged from shards (`swarm merge`) writes every other file
//! byte for byte as one `swarm run` would, and only this one tells the two apart.

use super::Inputs;

/// The file's text.
pub fn write(o: &Inputs) -> String {
    let m = serde_json::json!({
        "command": o.provenance.command,
        "threads": o.provenance.threads,
    });
    serde_json::to_string_pretty(&m).expect("JSON values serialise") + "\n"
}
