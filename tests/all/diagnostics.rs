//! Diagnostics for invalid fixtures, checked both ways: every `#~ CODE` marker in a fixture
//! must be reported on its line, and nothing else may be reported. The rendered report of
//! each fixture is an insta snapshot in `snapshots/`.

use crate::common;

use std::collections::BTreeSet;
use std::path::Path;

fn expected(text: &str) -> BTreeSet<(usize, String)> {
    let mut out = BTreeSet::new();
    for (k, line) in text.lines().enumerate() {
        if let Some((_, codes)) = line.split_once("#~") {
            for code in codes.split_whitespace() {
                out.insert((k + 1, code.to_string()));
            }
        }
    }
    out
}

/// (line, code) of every diagnostic `swarm lint` reports, and the rendered report. Every
/// diagnostic must point into the fixture itself.
fn diagnose(path: &Path) -> (BTreeSet<(usize, String)>, String) {
    let (sources, checked) = swarmlang::check::load_and_check(path);
    let diagnostics = match checked {
        Ok(c) => swarmlang::lint::lint(&c),
        Err(e) => e,
    };
    let rendered = swarmlang::diagnostic::render(&sources, &diagnostics, false);
    let placed: Vec<_> = diagnostics
        .iter()
        .filter_map(|d| {
            d.primary_span()
                .filter(|s| s.file == 0)
                .map(|s| (sources.line_of(s), d.code.to_string()))
        })
        .collect();
    assert_eq!(
        placed.len(),
        diagnostics.len(),
        "{}: diagnostics outside the fixture\n{rendered}",
        path.display()
    );
    (placed.into_iter().collect(), rendered)
}

/// (line, code) of what `swarm check` reports: checker and lowering errors, no lints.
fn check_command(path: &Path) -> BTreeSet<(usize, String)> {
    let (sources, checked) = swarmlang::check::load_and_check(path);
    let errors = match checked {
        Ok(c) => swarmlang::experiment::check_errors(&c),
        Err(e) => e,
    };
    errors
        .iter()
        .filter_map(|d| {
            d.primary_span()
                .map(|s| (sources.line_of(s), d.code.to_string()))
        })
        .collect()
}

fn is_checker_code(code: &str) -> bool {
    swarmlang::codes::find(code).is_some_and(|c| !c.is_lint())
}

fn check_fixtures(dir: &str) {
    let dir = common::root().join("tests/fixtures").join(dir);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "swarm"))
        .collect();
    files.sort();
    assert!(!files.is_empty());
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let (found, rendered) = diagnose(&path);
        let want = expected(&text);
        assert_eq!(
            found,
            want,
            "{}: reported (line, code) vs markers\n{rendered}",
            path.display()
        );
        let errors: BTreeSet<_> = want
            .iter()
            .filter(|(_, code)| is_checker_code(code))
            .cloned()
            .collect();
        assert_eq!(
            check_command(&path),
            errors,
            "{}: `swarm check` vs the checker's markers",
            path.display()
        );
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        let relative = path
            .strip_prefix(common::root())
            .unwrap()
            .display()
            .to_string();
        let rendered = rendered.replace(&path.display().to_string(), &relative);
        insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!(format!("diagnostics_{name}"), rendered);
        });
    }
}

#[test]
fn invalid_fixtures_report_exactly_their_markers() {
    check_fixtures("invalid");
}

#[test]
fn lint_fixtures_report_exactly_their_markers() {
    check_fixtures("lint");
}

#[test]
fn every_library_and_thesis_scenario_is_clean() {
    let mut files = Vec::new();
    for top in ["scenarios", "stdlib"] {
        collect(&common::root().join(top), &mut files);
    }
    assert!(files.len() >= 4, "{files:?}");
    for path in files {
        let (found, rendered) = diagnose(&path);
        assert!(
            found.is_empty(),
            "{} is not lint-clean:\n{rendered}",
            path.display()
        );
        assert!(rendered.is_empty(), "{}:\n{rendered}", path.display());
    }
}

fn collect(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            collect(&p, out);
        } else if p.extension().is_some_and(|e| e == "swarm") {
            out.push(p);
        }
    }
}
