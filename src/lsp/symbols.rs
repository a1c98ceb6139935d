//! Names in the parse trees: which constructs define a name ([`DEFINERS`]), where each name
//! is defined and used, across the document and everything it imports. A name resolves as
//! the checker's scopes do: first to the index or function parameter of an enclosing
//! construct, then to a state of the enclosing motion machine (a motion state is seen only
//! inside its machine, so it may share a name with a behaviour's state), then to the global
//! definition of that name (one namespace over the document and its imports: the checker
//! rejects a second definition); a key of `import ... with { k = ... }` names the imported
//! module's own `k`.

use super::analysis::Analysis;
use crate::span::FileId;
use crate::syntax::cst::Node;

/// The rules whose first name defines something, and what to call it.
pub const DEFINERS: &[(&str, &str)] = &[
    ("param", "parameter"),
    ("let_def", "let"),
    ("fn_def", "function"),
    ("species", "species"),
    ("state_decl", "state"),
    ("behaviour", "behaviour"),
    ("reaction", "reaction"),
    ("transition", "transition"),
    ("observe", "observable"),
    ("outcome", "outcome"),
    ("site", "site"),
    ("r_memory", "memory"),
    ("motion_state", "motion state"),
];

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Def {
    pub name: String,
    pub kind: &'static str,
    pub file: FileId,
    /// The defining name.
    pub start: usize,
    pub end: usize,
    /// The whole definition.
    pub node_start: usize,
    pub node_end: usize,
    /// The rule that defines it.
    pub rule: String,
    /// Where it can be seen when not everywhere: the byte range of its motion machine.
    pub scope: Option<(usize, usize)>,
}

/// The rule whose definitions are seen only inside it, with the rule they define.
const SCOPES: &[(&str, &str)] = &[("motion_machine", "motion_state")];

/// What a name refers to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    Global(Def),
    /// An index (`i in 1..n`) or a function's parameter: (file, start, end) of its binding.
    Local(FileId, usize, usize),
}

pub fn kind_of(rule: &str) -> Option<&'static str> {
    DEFINERS.iter().find(|(r, _)| *r == rule).map(|(_, k)| *k)
}

fn first_ident(n: &Node) -> Option<&Node> {
    n.nodes().find(|c| c.rule == "ident")
}

/// Every global definition, the root file first.
pub fn definitions(a: &Analysis) -> Vec<Def> {
    let mut out = vec![];
    for (file, tree) in a.trees.iter().enumerate() {
        let Some(tree) = tree else { continue };
        let nodes = tree.descendants();
        let scopes: Vec<(&str, usize, usize)> = nodes
            .iter()
            .filter_map(|n| {
                let (_, inner) = SCOPES.iter().find(|(outer, _)| *outer == n.rule)?;
                Some((*inner, n.start, n.end))
            })
            .collect();
        for n in nodes {
            let (Some(kind), Some(id)) = (kind_of(&n.rule), first_ident(n)) else {
                continue;
            };
            let scope = scopes
                .iter()
                .find(|(inner, s, e)| *inner == n.rule && *s <= n.start && n.end <= *e)
                .map(|(_, s, e)| (*s, *e));
            out.push(Def {
                name: id.text(a.text(file)).to_string(),
                kind,
                file,
                start: id.start,
                end: id.end,
                node_start: n.start,
                node_end: n.end,
                rule: n.rule.clone(),
                scope,
            });
        }
    }
    out
}

/// The name (an `ident` node) at `offset` in `file`, with its enclosing nodes.
pub fn ident_at(a: &Analysis, file: FileId, offset: usize) -> Option<Vec<&Node>> {
    let tree = a.trees.get(file)?.as_ref()?;
    let hit = |o: usize| {
        let path = tree.path_at(o);
        (path.last()?.rule == "ident").then_some(path)
    };
    // The cursor may sit just after the name's last character.
    hit(offset).or_else(|| offset.checked_sub(1).and_then(hit))
}

pub fn resolve(a: &Analysis, defs: &[Def], file: FileId, path: &[&Node]) -> Option<Target> {
    let ident = path.last()?;
    let name = ident.text(a.text(file));
    if let Some((s, e)) = local_binding(a.text(file), path, name) {
        return Some(Target::Local(file, s, e));
    }
    if let Some(module) = override_key(a, file, path) {
        return defs
            .iter()
            .find(|d| d.name == name && d.file == module && d.scope.is_none())
            .cloned()
            .map(Target::Global);
    }
    let here = ident.start;
    let inside = |d: &&Def| {
        d.scope
            .is_some_and(|(s, e)| d.file == file && s <= here && here < e)
    };
    let named = || defs.iter().filter(|d| d.name == name);
    named()
        .find(inside)
        .or_else(|| named().find(|d| d.scope.is_none()))
        .cloned()
        .map(Target::Global)
}

/// The module imported by the `import` whose `with { ... }` key is the name at the end of
/// `path` (the key's own name, not its value).
fn override_key(a: &Analysis, file: FileId, path: &[&Node]) -> Option<FileId> {
    let [.., import, overrides, assign, ident] = path else {
        return None;
    };
    let key = first_ident(assign)?;
    if import.rule != "import" || overrides.rule != "overrides" || key.start != ident.start {
        return None;
    }
    let module_path = import.nodes().find(|c| c.rule == "module_path")?;
    (0..a.imported_at.len())
        .find(|&f| a.imported_at[f].is_some_and(|s| s.file == file && s.start == module_path.start))
}

/// The enclosing index binder or function parameter named `name`.
fn local_binding(text: &str, path: &[&Node], name: &str) -> Option<(usize, usize)> {
    for n in path.iter().rev() {
        if n.rule == "fn_def" {
            let params = n.nodes().filter(|c| c.rule == "ident").skip(1);
            if let Some(p) = params.into_iter().find(|p| p.text(text) == name) {
                return Some((p.start, p.end));
            }
        }
        for binders in n.nodes().filter(|c| c.rule == "binders") {
            for binder in binders.nodes().filter(|c| c.rule == "binder") {
                if let Some(id) = first_ident(binder).filter(|id| id.text(text) == name) {
                    return Some((id.start, id.end));
                }
            }
        }
    }
    None
}

/// Every use (and the definition) of what `target` names: (file, start, end).
pub fn references(a: &Analysis, target: &Target) -> Vec<(FileId, usize, usize)> {
    let defs = definitions(a);
    let mut out = vec![];
    for (file, tree) in a.trees.iter().enumerate() {
        let Some(tree) = tree else { continue };
        if let Target::Local(f, _, _) = target
            && *f != file
        {
            continue;
        }
        for id in tree.descendants().into_iter().filter(|n| n.rule == "ident") {
            let path = tree.path_at(id.start);
            if resolve(a, &defs, file, &path).as_ref() == Some(target) {
                out.push((file, id.start, id.end));
            }
        }
    }
    out
}
