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

/// The VS Code extension holds together: its JSON files parse, the manifest's entry point,
/// grammar and language configuration exist, the grammar's scope is the manifest's, and the
/// client starts `swarm lsp` for the language the manifest declares.
#[test]
fn the_vscode_extension_files_agree() {
    let dir = common::root().join("editors/vscode");
    let json = |name: &str| -> Value {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let package = json("package.json");
    let language = &package["contributes"]["languages"][0];
    let grammar = &package["contributes"]["grammars"][0];
    assert_eq!(language["extensions"], serde_json::json!([".swarm"]));
    assert_eq!(grammar["language"], language["id"]);
    let config = json(language["configuration"].as_str().unwrap());
    assert_eq!(config["comments"]["lineComment"], "#");
    let tm = json(grammar["path"].as_str().unwrap());
    assert_eq!(tm["scopeName"], grammar["scopeName"]);
    let main = std::fs::read_to_string(dir.join(package["main"].as_str().unwrap())).unwrap();
    assert!(
        main.contains(r#"args: ["lsp"]"#),
        "the client starts `swarm lsp`"
    );
    let id = language["id"].as_str().unwrap();
    assert!(main.contains(&format!(r#"language: "{id}""#)), "{main}");
    assert!(package["dependencies"]["vscode-languageclient"].is_string());
}
