//! What the server shows on hover: a name's definition (for a parameter its unit, default,
//! import override and sweep), a builtin's or keyword's one-line doc, a lint code's
//! summary, a unit's meaning, an imported module's header.

use super::analysis::Analysis;
use super::docs;
use super::symbols::{self, Def, Target};
use crate::span::FileId;
use crate::syntax::cst::{Child, Node, TokenKind};

/// Markdown for the thing at `offset` in `file`, with the byte range it describes.
pub fn hover(a: &Analysis, file: FileId, offset: usize) -> Option<(String, usize, usize)> {
    if let Some(path) = symbols::ident_at(a, file, offset) {
        let id = path.last()?;
        return name_hover(a, file, &path).map(|md| (md, id.start, id.end));
    }
    let tree = a.trees.get(file)?.as_ref()?;
    let path = tree.path_at(offset);
    let node = *path.last()?;
    let text = a.text(file);
    match node.rule.as_str() {
        "lint_code" => lint_code(node.text(text)).map(|md| (md, node.start, node.end)),
        "unit" => unit(node.text(text)).map(|md| (md, node.start, node.end)),
        "module_path" => module(a, node).map(|md| (md, node.start, node.end)),
        _ => keyword_at(node, text, offset),
    }
}

fn name_hover(a: &Analysis, file: FileId, path: &[&Node]) -> Option<String> {
    let name = path.last()?.text(a.text(file));
    let defs = symbols::definitions(a);
    match symbols::resolve(a, &defs, file, path) {
        Some(Target::Global(d)) => Some(definition(a, &d)),
        Some(Target::Local(..)) => Some(format!("`{name}`: an index or function argument")),
        None => docs::builtin(name).map(|d| format!("```swarm\n{name}(...)\n```\nbuiltin: {d}")),
    }
}

/// The definition's first line, its kind and file, and what the checker knows of it.
fn definition(a: &Analysis, d: &Def) -> String {
    let text = &a.text(d.file)[d.node_start..d.node_end];
    let first = text.lines().next().unwrap_or("");
    let mut md = format!("```swarm\n{first}\n```\n{}", d.kind);
    if d.file != 0 {
        md.push_str(&format!(" in `{}`", a.sources.file(d.file).name));
    }
    if d.kind == "parameter" {
        md.push_str(&parameter(a, &d.name));
    }
    md
}

fn parameter(a: &Analysis, name: &str) -> String {
    let Some(checked) = &a.checked else {
        return String::new();
    };
    let model = &checked.model;
    let Some(p) = model.params.iter().find(|p| p.name.node == name) else {
        return String::new();
    };
    let mut md = format!("\n\nunit: {}", p.dim);
    md.push_str(&format!(
        "\n\ndefault: `{}`",
        a.sources.slice(p.default.span)
    ));
    if let Some(o) = &p.import_override {
        md.push_str(&format!(
            "\n\nset by its import: `{}`",
            a.sources.slice(o.span)
        ));
    }
    for sweep in model
        .experiment
        .sweeps
        .iter()
        .filter(|s| s.name.node == name)
    {
        md.push_str(&format!("\n\nswept: `{}`", a.sources.slice(sweep.span)));
    }
    md
}

pub fn lint_code(code: &str) -> Option<String> {
    let c = crate::codes::find(code)?;
    let name = c.name.map(|n| format!(" ({n})")).unwrap_or_default();
    Some(format!("**{}**{name}: {}", c.code, c.summary))
}

fn unit(word: &str) -> Option<String> {
    let (factor, dim) = crate::units::unit(word)?;
    let mut base = String::new();
    match dim.length {
        0 => {}
        1 => base.push_str(" m"),
        e => base.push_str(&format!(" m^{e}")),
    }
    match dim.time {
        0 => {}
        1 => base.push_str(" s"),
        -1 => base.push_str(" /s"),
        e => base.push_str(&format!(" s^{e}")),
    }
    Some(format!(
        "unit `{word}` ({dim}) = {}{base}",
        crate::diagnostic::format_number(factor)
    ))
}

/// An imported module: its name and the comment at its top.
fn module(a: &Analysis, node: &Node) -> Option<String> {
    let file = (0..a.imported_at.len())
        .find(|&f| a.imported_at[f].is_some_and(|s| s.start == node.start))?;
    let header: Vec<&str> = a
        .text(file)
        .lines()
        .take_while(|l| l.starts_with('#'))
        .map(|l| l.trim_start_matches('#').trim())
        .collect();
    Some(format!(
        "module `{}`\n\n{}",
        a.sources.file(file).name,
        header.join(" ")
    ))
}

fn keyword_at(node: &Node, text: &str, offset: usize) -> Option<(String, usize, usize)> {
    node.children.iter().find_map(|c| match c {
        Child::Token(t) if t.kind == TokenKind::Word && t.start <= offset && offset <= t.end => {
            let word = &text[t.start..t.end];
            docs::keyword(word).map(|d| (format!("`{word}`: {d}"), t.start, t.end))
        }
        _ => None,
    })
}
