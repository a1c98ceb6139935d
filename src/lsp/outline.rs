//! Document symbols: the document's definitions (parameters, species, behaviours with their
//! states and transitions, reactions, ...) and its experiment, nested as written.

use super::analysis::Analysis;
use super::convert::LineIndex;
use super::symbols;
use lsp_types::{DocumentSymbol, SymbolKind};

struct Entry {
    name: String,
    detail: &'static str,
    kind: SymbolKind,
    range: (usize, usize),
    selection: (usize, usize),
}

pub fn outline(a: &Analysis) -> Vec<DocumentSymbol> {
    let mut entries: Vec<Entry> = symbols::definitions(a)
        .into_iter()
        .filter(|d| d.file == 0)
        .map(|d| Entry {
            name: d.name,
            detail: d.kind,
            kind: kind(d.kind),
            range: (d.node_start, d.node_end),
            selection: (d.start, d.end),
        })
        .collect();
    if let Some(tree) = a.trees.first().and_then(|t| t.as_ref()) {
        for x in tree.nodes().filter(|n| n.rule == "experiment") {
            entries.push(Entry {
                name: "experiment".into(),
                detail: "experiment",
                kind: SymbolKind::NAMESPACE,
                range: (x.start, x.end),
                selection: (x.start, x.start + "experiment".len()),
            });
        }
    }
    entries.sort_by_key(|e| (e.range.0, std::cmp::Reverse(e.range.1)));
    let index = LineIndex::new(a.text(0));
    nest(&mut entries.into_iter().peekable(), usize::MAX, &index)
}

/// The entries that start before `end`, each with the entries inside it as children.
fn nest(
    entries: &mut std::iter::Peekable<impl Iterator<Item = Entry>>,
    end: usize,
    index: &LineIndex,
) -> Vec<DocumentSymbol> {
    let mut out = vec![];
    while let Some(e) = entries.next_if(|e| e.range.0 < end) {
        let children = nest(entries, e.range.1, index);
        #[allow(deprecated)]
        out.push(DocumentSymbol {
            name: e.name,
            detail: Some(e.detail.to_string()),
            kind: e.kind,
            tags: None,
            deprecated: None,
            range: index.range(e.range.0, e.range.1),
            selection_range: index.range(e.selection.0, e.selection.1),
            children: (!children.is_empty()).then_some(children),
        });
    }
    out
}

fn kind(k: &str) -> SymbolKind {
    match k {
        "parameter" => SymbolKind::CONSTANT,
        "let" => SymbolKind::VARIABLE,
        "function" => SymbolKind::FUNCTION,
        "species" => SymbolKind::FIELD,
        "state" | "outcome" | "motion state" => SymbolKind::ENUM_MEMBER,
        "behaviour" => SymbolKind::CLASS,
        "reaction" | "transition" => SymbolKind::EVENT,
        "site" => SymbolKind::OBJECT,
        _ => SymbolKind::PROPERTY,
    }
}
