//! Malformed input never panics: thousands of deterministic mutations of the scenario
//! corpus (deleted, inserted and replaced characters, truncations, swapped lines) go through
//! loading, checking, linting and lowering; each must end in diagnostics or a plan.

use crate::common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// A small deterministic generator (SplitMix64) so failures reproduce.
struct Gen(u64);

impl Gen {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const PIECES: &[&str] = &[
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    ":",
    "=",
    "->",
    "+",
    "-",
    "*",
    "/",
    "^",
    "..",
    "0",
    "1e999",
    "-1",
    "0.5",
    " s",
    " min",
    "/s",
    "t",
    "n",
    "C",
    "C[1]",
    "if",
    "then",
    "else",
    "where",
    "sum(",
    "max(",
    "step(",
    "x",
    "é",
    "\n",
    "#",
    "reaction",
    "species",
    "param",
    "import stdlib/decision/cdci",
    "experiment {",
    "stop when",
    "sweep n in [",
    "at 1 s:",
    "999999999999",
    "0 ->",
];

fn mutate(text: &str, g: &mut Gen) -> String {
    let chars: Vec<char> = text.chars().collect();
    let p = g.below(chars.len() + 1);
    let head: String = chars[..p].iter().collect();
    let tail: String = chars[p..].iter().collect();
    match g.below(5) {
        0 => head,
        1 => format!(
            "{head}{}",
            chars
                .get(p + 1..)
                .map(|c| c.iter().collect::<String>())
                .unwrap_or_default()
        ),
        2 => format!("{head}{}{tail}", PIECES[g.below(PIECES.len())]),
        3 => {
            let q = (p + 1 + g.below(8)).min(chars.len());
            format!(
                "{head}{}{}",
                PIECES[g.below(PIECES.len())],
                chars[q..].iter().collect::<String>()
            )
        }
        _ => {
            let mut lines: Vec<&str> = text.lines().collect();
            if lines.len() > 1 {
                let (a, b) = (g.below(lines.len()), g.below(lines.len()));
                lines.swap(a, b);
            }
            lines.join("\n")
        }
    }
}

fn exercise(path: &Path, text: String) {
    let loaded = match swarmlang::loader::load_source(path, text) {
        Ok(l) => l,
        Err(_) => return,
    };
    let checked = swarmlang::check::check(&loaded);
    let linted = swarmlang::lint::lint(&checked);
    let _ = swarmlang::experiment::check_errors(&checked);
    let _ = swarmlang::diagnostic::render(&loaded.sources, &linted, false);
}

fn corpus() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in [
        "scenarios/ch4",
        "stdlib/decision",
        "tests/validation",
        "tests/fixtures/invalid",
        "tests/fixtures/lint",
    ] {
        for e in std::fs::read_dir(common::root().join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "swarm") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn mutated_scenarios_never_panic() {
    let mut g = Gen(2026);
    let mut cases = 0;
    for path in corpus() {
        let original = std::fs::read_to_string(&path).unwrap();
        for _ in 0..150 {
            let mut text = original.clone();
            for _ in 0..=g.below(3) {
                text = mutate(&text, &mut g);
            }
            let shown = text.clone();
            let result = catch_unwind(AssertUnwindSafe(|| exercise(&path, text)));
            assert!(
                result.is_ok(),
                "panic on a mutation of {}:\n{shown}",
                path.display()
            );
            cases += 1;
        }
    }
    assert!(cases > 2000);
}
