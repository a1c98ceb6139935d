//! Completion: after `import`, the stdlib modules; after a number, units; elsewhere the
//! names in scope (definitions of the document and its imports, enclosing indices), the
//! builtins, and the keywords that start an entry of the enclosing block ([`BLOCKS`]).

use super::analysis::Analysis;
use super::docs;
use super::symbols;
use lsp_types::{CompletionItem, CompletionItemKind};

/// The words that start an entry, per enclosing block (the file itself at the top).
pub const BLOCKS: &[(&str, &[&str])] = &[
    // The file itself: the words an item starts with, as syntax recovery knows them.
    ("file", crate::syntax::ITEM_WORDS),
    ("behaviour", &["states", "transition", "robot"]),
    (
        "robot_block",
        &[
            "update",
            "broadcast",
            "probability",
            "estimate",
            "memory",
            "after",
            "share",
            "combine",
            "reestimate",
            "listen",
            "led",
        ],
    ),
    (
        "experiment",
        &[
            "backend",
            "replicates",
            "seed",
            "sweep",
            "stop",
            "outcome",
            "observe",
            "sample",
            "arena",
            "robots",
            "place",
            "motion",
            "site",
            "track",
            "wall",
            "rotate",
            "at",
            "times",
            "expect",
        ],
    ),
    ("motion_machine", &["when"]),
];

/// Completion items at `offset` of the root document; names come from `names_from` (the
/// last version of the document that parsed, while the current one does not).
pub fn complete(a: &Analysis, names_from: &Analysis, offset: usize) -> Vec<CompletionItem> {
    let text = a.text(0);
    let line_start = text[..offset.min(text.len())]
        .rfind('\n')
        .map_or(0, |i| i + 1);
    let before = text.get(line_start..offset).unwrap_or("");
    let word_start = before.trim_end_matches(|c: char| c.is_alphanumeric() || "_/.".contains(c));
    if word_start.trim_end().ends_with("import") {
        return modules();
    }
    if word_start.ends_with(|c: char| c.is_ascii_digit() || c == ' ')
        && word_start
            .trim_end()
            .ends_with(|c: char| c.is_ascii_digit())
    {
        return units();
    }
    let mut items = names(names_from, offset);
    items.extend(keywords(a, offset));
    items.extend(
        docs::BUILTINS
            .iter()
            .map(|(name, doc)| item(name, CompletionItemKind::FUNCTION, doc)),
    );
    items
}

fn item(label: &str, kind: CompletionItemKind, detail: &str) -> CompletionItem {
    CompletionItem {
        label: label.to_string(),
        kind: Some(kind),
        detail: Some(detail.to_string()),
        ..CompletionItem::default()
    }
}

fn modules() -> Vec<CompletionItem> {
    crate::stdlib::FILES
        .iter()
        .map(|(path, _)| {
            let module = format!("stdlib/{}", path.trim_end_matches(".swarm"));
            item(&module, CompletionItemKind::MODULE, "library module")
        })
        .collect()
}

fn units() -> Vec<CompletionItem> {
    let words = [
        "s", "ms", "min", "h", "ticks", "steps", "m", "cm", "mm", "/s", "/min", "/h",
    ];
    words
        .iter()
        .map(|u| item(u, CompletionItemKind::UNIT, "unit"))
        .collect()
}

/// Global definitions (once per name) and the indices of the enclosing constructs.
fn names(a: &Analysis, offset: usize) -> Vec<CompletionItem> {
    let mut seen = std::collections::BTreeSet::new();
    let mut items = vec![];
    for d in symbols::definitions(a) {
        if seen.insert(d.name.clone()) {
            items.push(item(&d.name, kind(d.kind), d.kind));
        }
    }
    let Some(tree) = a.trees.first().and_then(|t| t.as_ref()) else {
        return items;
    };
    for n in tree.path_at(offset) {
        for binder in n.descendants().into_iter().filter(|b| b.rule == "binder") {
            if let Some(id) = binder.nodes().find(|c| c.rule == "ident") {
                let name = id.text(a.text(0));
                if seen.insert(name.to_string()) {
                    items.push(item(name, CompletionItemKind::VARIABLE, "index"));
                }
            }
        }
    }
    items
}

fn kind(k: &str) -> CompletionItemKind {
    match k {
        "parameter" => CompletionItemKind::CONSTANT,
        "function" => CompletionItemKind::FUNCTION,
        "behaviour" => CompletionItemKind::CLASS,
        "state" | "outcome" | "motion state" => CompletionItemKind::ENUM_MEMBER,
        "reaction" | "transition" => CompletionItemKind::EVENT,
        _ => CompletionItemKind::VARIABLE,
    }
}

/// The keywords that start an entry of the innermost enclosing block.
fn keywords(a: &Analysis, offset: usize) -> Vec<CompletionItem> {
    let words = match enclosing_block(a.text(0), offset) {
        Some(block) => BLOCKS
            .iter()
            .find(|(b, _)| *b == block)
            .map_or(&[][..], |(_, w)| *w),
        None => &[][..],
    };
    words
        .iter()
        .map(|w| {
            item(
                w,
                CompletionItemKind::KEYWORD,
                docs::keyword(w).unwrap_or("keyword"),
            )
        })
        .collect()
}

/// The block the cursor is in, read from the text (which is often malformed while it is
/// typed): the first word of the line of the innermost unclosed `{`. None inside a list
/// (`with { ... }`, a settings block), which starts no keyword.
pub fn enclosing_block(text: &str, offset: usize) -> Option<&'static str> {
    let before = &text[..offset.min(text.len())];
    let open = crate::syntax::open_braces(before);
    let Some(&brace) = open.last() else {
        return Some("file");
    };
    let line_start = before[..brace].rfind('\n').map_or(0, |i| i + 1);
    let first = before[line_start..brace]
        .split_whitespace()
        .next()
        .unwrap_or("");
    match first {
        "behaviour" => Some("behaviour"),
        "robot" => Some("robot_block"),
        "experiment" => Some("experiment"),
        "motion" => Some("motion_machine"),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::BLOCKS;
    use crate::syntax::cst::grammar;

    #[test]
    fn block_keywords_are_words_of_the_grammar() {
        for (block, words) in BLOCKS {
            for w in *words {
                assert!(
                    grammar().words.contains(*w),
                    "`{w}` ({block}) is not in the grammar"
                );
            }
        }
    }
}

#[cfg(test)]
mod block_tests {
    use super::enclosing_block;

    #[test]
    fn the_block_is_read_from_unbalanced_text() {
        let text = "behaviour b {\n  robot {\n    upd\n  }\n  tr";
        assert_eq!(
            enclosing_block(text, text.find("upd").unwrap()),
            Some("robot_block")
        );
        assert_eq!(enclosing_block(text, text.len()), Some("behaviour"));
        assert_eq!(enclosing_block("import m with { a", 16), None);
        assert_eq!(enclosing_block("param a = 1 # {\n", 17), Some("file"));
    }
}
