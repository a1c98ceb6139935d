//! `swarm fmt` on every `.swarm` file of the repository (found by walking it, so files and
//! constructs added later are covered): formatting is idempotent, keeps the syntax tree
//! (spans aside) and every comment, and the shipped scenarios and stdlib are formatted.

use crate::common;
use std::path::{Path, PathBuf};
use swarmlang::syntax::cst;

fn swarm_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().to_string();
        if p.is_dir() && !name.starts_with('.') && name != "target" {
            swarm_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "swarm") {
            out.push(p);
        }
    }
}

pub(crate) fn every_swarm_file() -> Vec<PathBuf> {
    let mut files = vec![];
    swarm_files(&common::root(), &mut files);
    files.sort();
    assert!(files.len() > 40, "the walk found the corpus");
    files
}

/// The AST's debug text with every span removed.
fn ast_without_spans(text: &str) -> Option<String> {
    let ast = swarmlang::syntax::parse_file(0, text).ok()?;
    let debug = format!("{ast:?}");
    let mut out = String::with_capacity(debug.len());
    let mut rest = debug.as_str();
    while let Some(i) = rest.find("Span {") {
        out.push_str(&rest[..i]);
        let close = rest[i..].find('}').expect("a span closes");
        rest = &rest[i + close + 1..];
    }
    out.push_str(rest);
    Some(out)
}

#[test]
fn formatting_is_idempotent_and_keeps_the_tree_and_comments() {
    let mut formatted = 0;
    for path in every_swarm_file() {
        let text = std::fs::read_to_string(&path).unwrap();
        let Some(before) = ast_without_spans(&text) else {
            continue; // a fixture of syntax errors
        };
        let once =
            swarmlang::fmt::format(&text).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
        let twice = swarmlang::fmt::format(&once).unwrap();
        assert_eq!(once, twice, "{}: not idempotent", path.display());
        assert_eq!(
            ast_without_spans(&once).as_ref(),
            Some(&before),
            "{}",
            path.display()
        );
        let comments = |t: &str| cst::parse_tree(0, t).unwrap().comments(t).join("\n");
        assert_eq!(comments(&once), comments(&text), "{}", path.display());
        assert_eq!(once.matches('#').count(), text.matches('#').count());
        formatted += 1;
    }
    assert!(formatted > 40);
}

#[test]
fn shipped_scenarios_and_stdlib_are_formatted() {
    for path in every_swarm_file() {
        let rel = path.strip_prefix(common::root()).unwrap();
        if !(rel.starts_with("scenarios") || rel.starts_with("stdlib")) {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let out = swarmlang::fmt::format(&text).unwrap();
        assert!(
            out == text,
            "{} is not formatted: run `swarm fmt` on it",
            rel.display()
        );
    }
}

#[test]
fn a_long_fn_definition_wraps_outside_its_parameter_list() {
    let text = "fn pick(m, d, l) = if is_top(m, 3, d, l) then 3 else if is_top(m, 2, d, l) then 2 else low(m, d, l, 0)\nfn dodge(m) = 1 deg * (if m == 2 or m == 3 then 45 else if m == 4 or m == 12 then -45 else wide(m, 0))\n";
    let out = swarmlang::fmt::format(text).unwrap();
    assert_eq!(
        out,
        "fn pick(m, d, l) =\n    if is_top(m, 3, d, l) then 3 else if is_top(m, 2, d, l) then 2 else low(m, d, l, 0)\n\
         fn dodge(m) =\n    1 deg * (if m == 2 or m == 3 then 45 else if m == 4 or m == 12 then -45 else wide(m, 0))\n"
    );
    assert_eq!(swarmlang::fmt::format(&out).unwrap(), out);
}

#[test]
fn mutated_files_are_formatted_or_refused_never_mangled() {
    let mut g = crate::robustness::Gen(18);
    for path in crate::robustness::corpus() {
        let text = std::fs::read_to_string(&path).unwrap();
        for _ in 0..20 {
            let mutated = crate::robustness::mutate(&text, &mut g);
            match swarmlang::fmt::format(&mutated) {
                Ok(out) => assert_eq!(swarmlang::fmt::format(&out).unwrap(), out),
                Err(swarmlang::fmt::FmtError::Syntax(_)) => {}
                Err(e) => panic!("{}: {e:?} on\n{mutated}", path.display()),
            }
        }
    }
}

fn swarm_fmt(args: &[&str], stdin: &str) -> (i32, String, String) {
    common::swarm_stdin(&[&["fmt"][..], args].concat(), stdin)
}

#[test]
fn the_command_formats_stdin_checks_and_rewrites_files() {
    let (code, out, _) = swarm_fmt(&["-"], "param  a=1   # one\n");
    assert_eq!((code, out.as_str()), (0, "param a = 1  # one\n"));
    let (code, _, err) = swarm_fmt(&["-"], "param = 1\n");
    assert_eq!(code, 1);
    assert!(err.contains("SW000") && err.contains("<stdin>"), "{err}");

    let dir = std::env::temp_dir().join(format!("swarm-fmt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a.swarm");
    std::fs::write(&file, "param  a=1\n").unwrap();
    let f = file.to_str().unwrap();
    let (code, out, _) = swarm_fmt(&["--check", f], "");
    assert_eq!(code, 1);
    assert!(out.contains("a.swarm"));
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        "param  a=1\n",
        "--check changes nothing"
    );
    assert_eq!(swarm_fmt(&[f], "").0, 0);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "param a = 1\n");
    assert_eq!(swarm_fmt(&["--check", f], "").0, 0);
    std::fs::remove_dir_all(&dir).unwrap();
}
