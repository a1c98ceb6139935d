//! The layer table of `docs/architecture.md`, enforced: every `crate::` path in `src/`
//! (outside comments and `#[cfg(test)]` modules, which may drive the whole pipeline) must
//! name a module of a lower layer or of its own module; a back-end never names a sibling.

use crate::common;
use std::path::Path;

/// Layers, lowest first. A module may import the modules of earlier rows, and inside its
/// own row only those listed before it (the foundation is ordered so).
const LAYERS: &[&[&str]] = &[
    &["span", "units", "rng", "codes", "source", "diagnostic"],
    // The yield model stands on the foundation alone: placing it here makes this test
    // refuse any other import of it.
    &["yield_model"],
    &["ast", "syntax", "stdlib", "loader", "fmt"],
    &["ir"],
    &["check"],
    &["lower"],
    &["agents"],
    &["backend"],
    &["experiment"],
    &["lint"],
    &["graph", "plot", "replay"],
    &["lsp"],
    &["cli"],
];

/// The rank of a module: (layer, position in the layer).
fn rank(module: &str) -> Option<(usize, usize)> {
    LAYERS
        .iter()
        .enumerate()
        .find_map(|(l, row)| row.iter().position(|m| *m == module).map(|p| (l, p)))
}

/// The top-level module a file belongs to (`src/lower/plan.rs` -> `lower`), and for a
/// back-end's files the back-end (`src/backend/ssa/engine.rs` -> `ssa`).
fn owner(rel: &str) -> (String, Option<String>) {
    let parts: Vec<&str> = rel.trim_end_matches(".rs").split('/').collect();
    let top = parts[0].to_string();
    let backend = (top == "backend" && parts.len() > 2).then(|| parts[1].to_string());
    (top, backend)
}

/// Every `crate::a::b` path on a line of code: (a, b).
fn crate_paths(line: &str) -> Vec<(String, String)> {
    let code = line.split("//").next().unwrap_or("");
    let mut out = vec![];
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let after = &rest[i + "crate::".len()..];
        let ident = |s: &str| {
            s.chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect::<String>()
        };
        let first = ident(after);
        let second = after[first.len()..]
            .strip_prefix("::")
            .map(ident)
            .unwrap_or_default();
        out.push((first, second));
        rest = after;
    }
    out
}

/// Why `(file's module, its back-end)` may not import `crate::target::next`, if it may not.
fn violation(top: &str, backend: Option<&str>, target: &str, next: &str) -> Option<String> {
    if target == top {
        return match (backend, top) {
            (Some(b), "backend") if !next.is_empty() && next != b && is_backend(next) => {
                Some(format!("back-end `{b}` imports its sibling `{next}`"))
            }
            _ => None,
        };
    }
    let (Some(from), Some(to)) = (rank(top), rank(target)) else {
        return Some(format!(
            "`{top}` or `{target}` is missing from the layer table"
        ));
    };
    (to >= from).then(|| format!("`{top}` imports `{target}`, which is not below it"))
}

fn is_backend(name: &str) -> bool {
    common::root().join("src/backend").join(name).is_dir()
}

/// Every violation in one file's text, as `file:line: why`.
fn violations_in(rel: &str, text: &str) -> Vec<String> {
    let (top, backend) = owner(rel);
    let mut out = vec![];
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("#[cfg(test)]") {
            break;
        }
        for (target, next) in crate_paths(line) {
            if let Some(why) = violation(&top, backend.as_deref(), &target, &next) {
                out.push(format!("src/{rel}:{}: {why}: {}", n + 1, line.trim()));
            }
        }
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_import_goes_downwards() {
    let src = common::root().join("src");
    let mut files = vec![];
    rust_files(&src, &mut files);
    files.sort();
    let mut found = vec![];
    for path in files {
        let rel = path
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if rel == "lib.rs" || rel == "main.rs" {
            continue;
        }
        found.extend(violations_in(
            &rel,
            &std::fs::read_to_string(&path).unwrap(),
        ));
    }
    assert!(
        found.is_empty(),
        "imports against the layer table:\n{}",
        found.join("\n")
    );
}

#[test]
fn every_top_level_module_is_in_the_table() {
    let lib = std::fs::read_to_string(common::root().join("src/lib.rs")).unwrap();
    for line in lib.lines() {
        if let Some(m) = line.strip_prefix("pub mod ") {
            let m = m.trim_end_matches(';');
            assert!(rank(m).is_some(), "module `{m}` is not in the layer table");
        }
    }
}

#[test]
fn an_upward_import_is_caught_with_its_file_and_line() {
    let text = "//! A kilobot file.\nuse crate::ir::Plan;\nuse crate::experiment::prepare;\n";
    let found = violations_in("agents/decide.rs", text);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].starts_with("src/agents/decide.rs:3: `agents` imports `experiment`"),
        "{}",
        found[0]
    );
    let sibling = violations_in(
        "backend/points/sim.rs",
        "use crate::backend::kilobot::sim;\n",
    );
    assert_eq!(sibling.len(), 1, "{sibling:?}");
    assert!(sibling[0].contains("back-end `points` imports its sibling `kilobot`"));
    let own = violations_in(
        "backend/points/sim.rs",
        "use crate::backend::points::grid;\n",
    );
    assert!(own.is_empty(), "{own:?}");
    let registry = violations_in(
        "backend/mod.rs",
        "pub static R: &[B] = &[crate::backend::ssa::X];\n",
    );
    assert!(registry.is_empty(), "{registry:?}");
    let comment = violations_in("span.rs", "/// see [`crate::source::SourceMap`]\n");
    assert!(comment.is_empty(), "doc links are not imports: {comment:?}");
    let within = violations_in("span.rs", "use crate::source::SourceMap;\n");
    assert_eq!(within.len(), 1, "the foundation is ordered: {within:?}");
}
