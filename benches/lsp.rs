//! How soon `swarm lsp` publishes diagnostics for the largest shipped scenarios: the
//! server (`swarmlang::lsp::serve`, the loop `swarm lsp` runs) on an in-memory connection,
//! timed from sending `didOpen` (then a `didChange` that edits a number) to receiving the
//! first `publishDiagnostics` (the loader's and checker's) and the second (the linter's
//! full list, which prepares every condition of the sweep). The JSON encoding of stdio is
//! left out: a few microseconds for these messages.
//!
//! Run with `cargo bench --bench lsp`. Environment: `LSP_BENCH_ROUNDS` rounds per file
//! (default 7; median and slowest shown).

// Only `env_or` of the shared helpers is used here.
#[allow(dead_code)]
mod common;

use common::env_or;
use lsp_server::{Connection, Message, Notification, Request};
use serde_json::json;
use std::path::Path;
use std::time::{Duration, Instant};

/// The scenarios timed: the largest files and the largest sweeps.
const FILES: &[&str] = &[
    "scenarios/ch5/fig5_9_10.swarm",
    "scenarios/ch5/fig5_12.swarm",
    "scenarios/ch4/fig4_8.swarm",
    "scenarios/ch4/fig4_2.swarm",
    "scenarios/ch4/fig4_9.swarm",
];

fn notify(c: &Connection, method: &str, params: serde_json::Value) {
    let n = Notification::new(method.into(), params);
    c.sender.send(Message::Notification(n)).unwrap();
}

/// The time until each of the next two `publishDiagnostics`.
fn two_publishes(c: &Connection, start: Instant) -> (Duration, Duration) {
    let mut got = vec![];
    while got.len() < 2 {
        if let Message::Notification(n) = c.receiver.recv().unwrap()
            && n.method == "textDocument/publishDiagnostics"
        {
            got.push(start.elapsed());
        }
    }
    (got[0], got[1])
}

/// One round: (open: checker, lint), (change: checker, lint).
type Round = [(Duration, Duration); 2];

/// One round on `path`.
fn round(path: &Path, text: &str) -> Round {
    let (server, client) = Connection::memory();
    let serving = std::thread::spawn(move || swarmlang::lsp::serve(&server).unwrap());
    let init = Request::new(1.into(), "initialize".into(), json!({ "capabilities": {} }));
    client.sender.send(Message::Request(init)).unwrap();
    let _ = client.receiver.recv().unwrap();
    notify(&client, "initialized", json!({}));
    let uri = format!("file://{}", path.display());
    let start = Instant::now();
    let item = json!({ "uri": uri, "languageId": "swarm", "version": 1, "text": text });
    notify(
        &client,
        "textDocument/didOpen",
        json!({ "textDocument": item }),
    );
    let open = two_publishes(&client, start);
    // An edit as typed: one digit of the first number changed.
    let at = text.find(|c: char| c.is_ascii_digit()).unwrap_or(0);
    let edited = format!("{}7{}", &text[..at], &text[at + 1..]);
    let start = Instant::now();
    let change = json!({ "textDocument": { "uri": uri, "version": 2 }, "contentChanges": [{ "text": edited }] });
    notify(&client, "textDocument/didChange", change);
    let change = two_publishes(&client, start);
    let shutdown = Request::new(2.into(), "shutdown".into(), json!(null));
    client.sender.send(Message::Request(shutdown)).unwrap();
    let _ = client.receiver.recv();
    notify(&client, "exit", json!(null));
    serving.join().unwrap();
    [open, change]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1000.0
}

/// Median and slowest, ms.
fn spread(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[v.len() - 1])
}

fn main() {
    let rounds = env_or("LSP_BENCH_ROUNDS", 7.0) as usize;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    println!("{rounds} rounds per file; ms as median / slowest");
    println!(
        "{:<32} {:>6} {:>16} {:>16} {:>16} {:>16}",
        "file", "bytes", "open: checker", "open: lint", "change: checker", "change: lint"
    );
    for file in FILES {
        let path = root.join(file);
        let text = std::fs::read_to_string(&path).unwrap();
        let runs: Vec<Round> = (0..rounds).map(|_| round(&path, &text)).collect();
        let column = |f: &dyn Fn(&Round) -> Duration| {
            let (m, s) = spread(runs.iter().map(|r| ms(f(r))).collect());
            format!("{m:.1} / {s:.1}")
        };
        println!(
            "{:<32} {:>6} {:>16} {:>16} {:>16} {:>16}",
            file,
            text.len(),
            column(&|r| r[0].0),
            column(&|r| r[0].1),
            column(&|r| r[1].0),
            column(&|r| r[1].1)
        );
    }
}
