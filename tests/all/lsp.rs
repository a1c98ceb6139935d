//! `swarm lsp` as an editor starts it: a process speaking JSON-RPC over stdio (initialize,
//! a document with an error, its diagnostics, hover, definition into a stdlib module,
//! completion, shutdown and exit), definitions and references through the checker's scopes,
//! and the mutation corpus through an in-process server,
//! which must answer every request after every edit.

use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

struct Client {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
    next_id: i64,
    notifications: Vec<Value>,
}

impl Client {
    fn start(cache: &std::path::Path) -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_swarm"))
            .arg("lsp")
            .env("XDG_CACHE_HOME", cache)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        Client {
            stdin: child.stdin.take().unwrap(),
            stdout: BufReader::new(child.stdout.take().unwrap()),
            child,
            next_id: 0,
            notifications: vec![],
        }
    }

    fn send(&mut self, message: Value) {
        let body = message.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.stdin.flush().unwrap();
    }

    fn receive(&mut self) -> Value {
        let mut length = 0;
        loop {
            let mut line = String::new();
            assert!(
                self.stdout.read_line(&mut line).unwrap() > 0,
                "the server closed"
            );
            let line = line.trim_end();
            if line.is_empty() {
                break;
            }
            if let Some(n) = line.strip_prefix("Content-Length: ") {
                length = n.parse().unwrap();
            }
        }
        let mut body = vec![0; length];
        self.stdout.read_exact(&mut body).unwrap();
        serde_json::from_slice(&body).unwrap()
    }

    fn request(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        self.send(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        loop {
            let m = self.receive();
            if m.get("id") == Some(&json!(id)) {
                assert!(m.get("error").is_none(), "{m}");
                return m["result"].clone();
            }
            self.notifications.push(m);
        }
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    fn notification(&mut self, method: &str) -> Value {
        if let Some(i) = self
            .notifications
            .iter()
            .position(|n| n["method"] == method)
        {
            return self.notifications.remove(i);
        }
        loop {
            let m = self.receive();
            if m["method"] == method {
                return m;
            }
            self.notifications.push(m);
        }
    }
}

const SCENARIO: &str = "import stdlib/decision/cdci with { n = 3 }

param quorum = 0.8

experiment {
  backend ssa
  stop when max(C) >= quorm * S or t >= 10 s
  outcome correct when argmax(C) == 1
  outcome other otherwise
  sweep quorum in [0.7, 0.8]
  replicates 10
}
";

fn position_of(text: &str, needle: &str) -> Value {
    let offset = text.find(needle).unwrap();
    let line = text[..offset].matches('\n').count();
    let col = offset - text[..offset].rfind('\n').map_or(0, |i| i + 1);
    json!({"line": line, "character": col})
}

fn snapshot(name: &str, value: &Value, dir: &std::path::Path) {
    let text = serde_json::to_string_pretty(value)
        .unwrap()
        .replace(&dir.display().to_string(), "<tmp>");
    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!(name, text);
    });
}

#[test]
fn an_editor_session_over_stdio() {
    let dir = std::env::temp_dir().join(format!("swarm-lsp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("scenario.swarm");
    std::fs::write(&file, SCENARIO).unwrap();
    let uri = format!("file://{}", file.display());
    let mut c = Client::start(&dir.join("cache"));

    let init = c.request(
        "initialize",
        json!({"processId": null, "rootUri": null, "capabilities": {}}),
    );
    c.notify("initialized", json!({}));
    snapshot("lsp_initialize", &init["capabilities"], &dir);

    let doc = json!({"uri": uri, "languageId": "swarm", "version": 1, "text": SCENARIO});
    c.notify("textDocument/didOpen", json!({"textDocument": doc}));
    // The checker's diagnostics at once, then the linter's (the same list as `swarm lint`).
    let checked = c.notification("textDocument/publishDiagnostics");
    let linted = c.notification("textDocument/publishDiagnostics");
    let start = position_of(SCENARIO, "quorm");
    for published in [&checked, &linted] {
        let list = published["params"]["diagnostics"].as_array().unwrap();
        let first = list.iter().find(|d| d["code"] == "SW001").unwrap();
        assert_eq!(first["range"]["start"], start);
        let end = start["character"].as_u64().unwrap() + 5;
        assert_eq!(first["range"]["end"]["character"], end);
    }
    let diagnostics = &linted["params"]["diagnostics"];
    let codes: Vec<&Value> = diagnostics
        .as_array()
        .unwrap()
        .iter()
        .map(|d| &d["code"])
        .collect();
    assert_eq!(
        codes,
        [&json!("SW101"), &json!("SW001")],
        "as `swarm lint` reports them"
    );
    snapshot("lsp_diagnostics", diagnostics, &dir);

    let at = |needle: &str| json!({"textDocument": {"uri": uri}, "position": position_of(SCENARIO, needle)});
    let hover = c.request("textDocument/hover", at("quorum in"));
    snapshot("lsp_hover_parameter", &hover, &dir);
    let hover = c.request("textDocument/hover", at("argmax"));
    assert!(
        hover["contents"]["value"]
            .as_str()
            .unwrap()
            .contains("largest element")
    );

    // `C` is a species of the imported module: the definition opens the cached copy.
    let def = c.request("textDocument/definition", at("C) >= quorm"));
    let target = def["uri"]
        .as_str()
        .unwrap()
        .strip_prefix("file://")
        .unwrap()
        .to_string();
    assert!(
        target.ends_with("swarmlang/stdlib/decision/cdci.swarm"),
        "{def}"
    );
    let module = std::fs::read_to_string(&target).unwrap();
    assert_eq!(
        module,
        swarmlang::stdlib::embedded("decision/cdci.swarm").unwrap()
    );
    let line = module
        .lines()
        .nth(def["range"]["start"]["line"].as_u64().unwrap() as usize)
        .unwrap();
    assert!(line.starts_with("species C["), "{line}");
    snapshot("lsp_definition", &def, &dir);

    let completion = c.request("textDocument/completion", at("replicates"));
    let mut labels: Vec<String> = completion
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["label"].as_str().unwrap().to_string())
        .collect();
    labels.sort();
    for expected in ["quorum", "kappa", "sweep", "seed", "argmax", "discover"] {
        assert!(
            labels.iter().any(|l| l == expected),
            "{expected} missing from {labels:?}"
        );
    }
    assert!(
        !labels.iter().any(|l| l == "transition"),
        "a behaviour keyword in an experiment"
    );
    snapshot("lsp_completion", &json!(labels), &dir);

    // Mid-edit the text does not parse: completion still offers the names it had.
    let typing = SCENARIO.replace(
        "  replicates 10\n",
        "  replicates 10\n  stop when 2 * ka +\n",
    );
    let change =
        json!({"textDocument": {"uri": uri, "version": 2}, "contentChanges": [{"text": typing}]});
    c.notify("textDocument/didChange", change);
    let pos = json!({"textDocument": {"uri": uri}, "position": position_of(&typing, "a +\n")});
    let completion = c.request("textDocument/completion", pos);
    let labels: Vec<&str> = completion
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["label"].as_str().unwrap())
        .collect();
    assert!(
        labels.contains(&"kappa") && labels.contains(&"stop"),
        "{labels:?}"
    );

    assert_eq!(c.request("shutdown", json!(null)), json!(null));
    c.notify("exit", json!(null));
    assert!(c.child.wait().unwrap().success());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Requests the robustness test sends after each edit.
fn requests_at(uri: &str, line: u32, character: u32) -> Vec<(&'static str, Value)> {
    let pos =
        json!({"textDocument": {"uri": uri}, "position": {"line": line, "character": character}});
    let doc = json!({"textDocument": {"uri": uri}});
    vec![
        ("textDocument/hover", pos.clone()),
        ("textDocument/definition", pos.clone()),
        (
            "textDocument/references",
            json!({"textDocument": {"uri": uri}, "position": pos["position"], "context": {"includeDeclaration": true}}),
        ),
        ("textDocument/completion", pos),
        ("textDocument/documentSymbol", doc.clone()),
        (
            "textDocument/formatting",
            json!({"textDocument": {"uri": uri}, "options": {"tabSize": 2, "insertSpaces": true}}),
        ),
    ]
}

#[test]
fn malformed_edits_never_stop_the_server() {
    use lsp_server::{Connection, Message, Notification, Request, RequestId};
    let (server, client) = Connection::memory();
    let thread =
        std::thread::spawn(move || swarmlang::lsp::serve(&server).map_err(|e| e.to_string()));
    let send = |m: Message| client.sender.send(m).unwrap();
    // Diagnostics published so far: each edit's come before the answer to the next request.
    let published = std::cell::Cell::new(0);
    let mut id = 0;
    let mut ask = |method: &str, params: Value| -> lsp_server::Response {
        id += 1;
        send(Message::Request(Request::new(
            RequestId::from(id),
            method.into(),
            params,
        )));
        loop {
            match client.receiver.recv().unwrap() {
                Message::Response(r) => return r,
                Message::Notification(n) if n.method == "textDocument/publishDiagnostics" => {
                    published.set(published.get() + 1);
                }
                _ => continue,
            }
        }
    };
    let init = ask("initialize", json!({"capabilities": {}}));
    assert!(init.response_result.is_ok());
    send(Message::Notification(Notification::new(
        "initialized".into(),
        json!({}),
    )));
    let mut g = crate::robustness::Gen(2026);
    let (mut answered, mut opened) = (0, 0);
    for path in crate::robustness::corpus().into_iter().step_by(3) {
        let uri = format!("file://{}", path.display());
        let text = std::fs::read_to_string(&path).unwrap();
        for version in 0..6 {
            let mutated = crate::robustness::mutate(&text, &mut g);
            let doc =
                json!({"uri": uri, "languageId": "swarm", "version": version, "text": mutated});
            send(Message::Notification(Notification::new(
                "textDocument/didOpen".into(),
                json!({"textDocument": doc}),
            )));
            opened += 1;
            let lines = mutated.lines().count().max(1) as u64;
            let line = (g.next() % lines) as u32;
            let character = (g.next() % 60) as u32;
            for (method, params) in requests_at(&uri, line, character) {
                let r = ask(method, params);
                assert!(
                    r.response_result.is_ok(),
                    "{method} on {}: {:?}",
                    path.display(),
                    r.response_result
                );
                answered += 1;
            }
        }
    }
    assert!(answered > 100);
    assert!(
        published.get() >= opened,
        "{} publishes for {opened} edits: every edit gets its diagnostics",
        published.get()
    );
    assert!(ask("shutdown", json!(null)).response_result.is_ok());
    send(Message::Notification(Notification::new(
        "exit".into(),
        json!(null),
    )));
    drop(client);
    thread.join().unwrap().unwrap();
}

/// Names the checker's scopes separate: a function's parameter and an index shadow the
/// parameter `m`; a motion state `walk` is seen only inside its machine, beside the let
/// `walk`; a key of `with { ... }` names the imported module's parameter.
const SCOPED: &str = "import stdlib/adaptation/weighted_voter with { n = 4, S = 20 }

param m = 2
fn twice(m) = 2 * m
let walk = 3
let w[m in 1..3] = m * walk

experiment {
  backend kilobot
  arena 1 m by 1 m
  motion {
    walk: forward for 10 s then spin
    spin: turn either for uniform(0 s, 4 s) then walk
  }
  observe doubled = twice(m) + w[1]
  site option[i in 1..4] at (if i <= 2 then 25 cm else 75 cm, 50 cm) radius 10 cm quality v[i]
  stop when t >= 1 s
}
";

/// Go to definition (and find references) at each probe: where it lands, as
/// `line:character` in the document or `module line` in a library module.
#[test]
fn definitions_follow_the_checkers_scopes() {
    let dir = std::env::temp_dir().join(format!("swarm-lsp-scopes-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("scoped.swarm");
    std::fs::write(&file, SCOPED).unwrap();
    let check = Command::new(env!("CARGO_BIN_EXE_swarm"))
        .args(["check", file.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&check.stderr);
    assert!(check.status.success(), "the probe file checks clean: {err}");
    let mut c = Client::start(&dir.join("cache"));
    c.request("initialize", json!({"capabilities": {}}));
    c.notify("initialized", json!({}));
    let uri = format!("file://{}", file.display());
    let doc = json!({"uri": uri, "languageId": "swarm", "version": 1, "text": SCOPED});
    c.notify("textDocument/didOpen", json!({"textDocument": doc}));
    let probes: [&str; 8] = [
        "m = 2\n",            // the parameter's own name
        "m) = 2",             // the function's parameter
        "m\nlet walk",        // its use in the body
        "m * walk",           // the index
        "walk\n\nexperiment", // the let `walk`, not the motion state
        "spin\n",             // a motion state, from `then spin`
        "walk\n  }",          // `then walk`: the motion state, not the let
        "n = 4",              // the module's own `n`
    ];
    let mut landed = serde_json::Map::new();
    for needle in probes {
        let pos = json!({"textDocument": {"uri": uri}, "position": position_of(SCOPED, needle)});
        let def = c.request("textDocument/definition", pos.clone());
        let line = def["range"]["start"]["line"].as_u64().unwrap() as usize;
        let character = def["range"]["start"]["character"].as_u64().unwrap();
        let target = def["uri"].as_str().unwrap();
        let place = if target == uri {
            format!(
                "{}:{character}: {}",
                line + 1,
                SCOPED.lines().nth(line).unwrap().trim()
            )
        } else {
            let module = target.rsplit("stdlib/").next().unwrap().to_string();
            let text = std::fs::read_to_string(target.strip_prefix("file://").unwrap()).unwrap();
            format!(
                "{module} {}: {}",
                line + 1,
                text.lines().nth(line).unwrap().trim()
            )
        };
        let mut refs_params = pos.clone();
        refs_params["context"] = json!({"includeDeclaration": true});
        let refs = c.request("textDocument/references", refs_params);
        let mut lines: Vec<String> = refs
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| r["uri"] == json!(uri))
            .map(|r| {
                let s = &r["range"]["start"];
                format!("{}:{}", s["line"].as_u64().unwrap() + 1, s["character"])
            })
            .collect();
        lines.sort();
        landed.insert(
            needle.replace('\n', "\\n"),
            json!({"definition": place, "references in the document": lines}),
        );
    }
    snapshot("lsp_scopes", &Value::Object(landed.clone()), &dir);
    // The shadowing the snapshot shows, stated: the function's `m` is its parameter...
    assert!(
        landed["m) = 2"]["definition"]
            .as_str()
            .unwrap()
            .starts_with("4:")
    );
    assert!(
        landed["m\\nlet walk"]["definition"]
            .as_str()
            .unwrap()
            .starts_with("4:9")
    );
    // ... `then walk` is the motion state on line 12, the let's use is the let on line 5 ...
    assert!(
        landed["walk\\n  }"]["definition"]
            .as_str()
            .unwrap()
            .starts_with("12:")
    );
    assert!(
        landed["walk\\n\\nexperiment"]["definition"]
            .as_str()
            .unwrap()
            .starts_with("5:")
    );
    // ... and `n` in `with` is the module's.
    assert!(
        landed["n = 4"]["definition"]
            .as_str()
            .unwrap()
            .starts_with("adaptation/weighted_voter.swarm")
    );
    assert_eq!(c.request("shutdown", json!(null)), json!(null));
    c.notify("exit", json!(null));
    assert!(c.child.wait().unwrap().success());
    std::fs::remove_dir_all(&dir).unwrap();
}
