//! The TextMate grammar in `editors/` highlights exactly the keywords of
//! `grammar/swarm.pest` (read from the pest file itself, so a keyword added to the grammar
//! fails here until the editor grammar has it), its units and the builtins.

use crate::common;
use serde_json::Value;
use std::collections::BTreeSet;
use swarmlang::syntax::cst::grammar;

fn textmate() -> Value {
    let path = common::root().join("editors/vscode/syntaxes/swarm.tmLanguage.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The words of a `\b(a|b|c)\b`-style pattern.
fn words_of(pattern: &str) -> BTreeSet<String> {
    let open = pattern.find('(').map_or(0, |i| i + 1);
    let close = pattern[open..]
        .find(')')
        .map_or(pattern.len(), |i| open + i);
    pattern[open..close]
        .split('|')
        .map(|w| w.trim_start_matches("?:").to_string())
        .collect()
}

fn rule_words(tm: &Value, name: &str) -> BTreeSet<String> {
    let rule = &tm["repository"][name];
    let patterns = match rule["patterns"].as_array() {
        Some(list) => list.clone(),
        None => vec![rule.clone()],
    };
    patterns
        .iter()
        .flat_map(|p| words_of(p["match"].as_str().unwrap()))
        .collect()
}

#[test]
fn the_textmate_grammar_has_every_keyword_of_the_pest_grammar() {
    let tm = textmate();
    let units: BTreeSet<String> = grammar().literals["unit_word"].iter().cloned().collect();
    let keywords: BTreeSet<String> = grammar().words.difference(&units).cloned().collect();
    let mut highlighted = rule_words(&tm, "keyword");
    highlighted.extend(rule_words(&tm, "constant"));
    highlighted.insert("import".into()); // its own rule, with the module path
    let missing: Vec<_> = keywords.difference(&highlighted).collect();
    let stale: Vec<_> = highlighted.difference(&keywords).collect();
    assert!(
        missing.is_empty(),
        "keywords missing from the TextMate grammar: {missing:?}"
    );
    assert!(
        stale.is_empty(),
        "TextMate keywords the grammar no longer has: {stale:?}"
    );
}

#[test]
fn the_textmate_grammar_has_every_unit_and_builtin() {
    let tm = textmate();
    let quantity = tm["repository"]["quantity"]["match"].as_str().unwrap();
    for unit in &grammar().literals["unit_word"] {
        assert!(
            quantity.contains(&format!("|{unit}|"))
                || quantity.contains(&format!("(?:{unit}|"))
                || quantity.contains(&format!("|{unit})")),
            "unit {unit}"
        );
    }
    let builtins = rule_words(&tm, "builtin");
    for (name, _) in swarmlang::ir::builtin::NAMES {
        assert!(
            builtins.contains(*name),
            "builtin {name} is not highlighted"
        );
    }
}
