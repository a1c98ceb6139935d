//! Loads a scenario and, transitively, the modules it imports (`stdlib/...` or paths relative to
//! the importing file), parsing each once. Import cycles and missing files are diagnostics.
//! Front end: may import the foundation, `ast`, `syntax`, `stdlib`.

use crate::ast::{self, Item};
use crate::diagnostic::Diagnostic;
use crate::source::SourceMap;
use crate::span::{FileId, Span};
use crate::syntax;
use std::path::{Path, PathBuf};

/// A parsed file and the overrides its importer gave it (empty for the root).
#[derive(Clone, Debug)]
pub struct Unit {
    pub file: FileId,
    pub ast: ast::File,
    pub overrides: Vec<ast::Assign>,
    /// The import statement that brought this unit in (None for the root).
    pub imported_at: Option<Span>,
    /// `import ... when p == v` in the scenario file: this unit (and what it imports)
    /// belongs to the scenario only where parameter `p` is `v`. None: in every condition.
    pub chosen_when: Option<ast::ImportWhen>,
}

#[derive(Debug, Default)]
pub struct Loaded {
    pub sources: SourceMap,
    /// Root first, then imports in the order they were first reached.
    pub units: Vec<Unit>,
    /// The folders imports may read from (canonical): the project root and a library
    /// named by `$SWARMLANG_STDLIB`. Empty while the root file is loaded from text with
    /// no folder of its own.
    roots: Vec<PathBuf>,
}

/// The project root of a scenario at `path`: `$SWARMLANG_PROJECT` when the user sets it,
/// else the folder holding the scenario. Imports (other than the built-in library) must
/// resolve, symlinks followed, to a `.swarm` file inside it, so a scenario cannot read, or
/// have a diagnostic show, a file elsewhere on disk unless the user widens the root.
fn project_roots(path: &Path) -> Vec<PathBuf> {
    let project = std::env::var_os("SWARMLANG_PROJECT")
        .map(PathBuf::from)
        .unwrap_or_else(|| match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        });
    let mut roots = vec![canonical(&project)];
    roots.extend(stdlib_roots().iter().map(|r| canonical(r)));
    roots
}

/// Where `stdlib/...` imports are looked up on disk: only in `$SWARMLANG_STDLIB`, when the
/// user sets it. Otherwise the copy embedded in the binary ([`crate::stdlib`]) is used, so a
/// library module means the same wherever the scenario or the working directory is (a
/// `stdlib/` folder that happens to lie above them is not consulted).
fn stdlib_roots() -> Vec<PathBuf> {
    std::env::var_os("SWARMLANG_STDLIB")
        .map(PathBuf::from)
        .into_iter()
        .collect()
}

fn resolve(importer: &Path, module: &str) -> Vec<PathBuf> {
    let with_ext = if module.ends_with(".swarm") {
        module.to_string()
    } else {
        format!("{module}.swarm")
    };
    if let Some(rest) = with_ext.strip_prefix("stdlib/") {
        stdlib_roots().into_iter().map(|r| r.join(rest)).collect()
    } else {
        vec![importer.parent().unwrap_or(Path::new(".")).join(with_ext)]
    }
}

/// Load `path` from disk. An unreadable root file is reported as a diagnostic with no span.
pub fn load(path: &Path) -> Result<Loaded, (Loaded, Vec<Diagnostic>)> {
    let text = match read_scenario(path) {
        Ok(t) => t,
        Err(e) => {
            let d = Diagnostic::error(
                "SW010",
                format!("cannot read scenario `{}`: {e}", path.display()),
            );
            let loaded = Loaded {
                roots: project_roots(path),
                ..Loaded::default()
            };
            return Err((loaded, vec![d]));
        }
    };
    let name = if path.as_os_str() == "-" {
        "<stdin>".to_string()
    } else {
        path.display().to_string()
    };
    load_root(path, name, text)
}

/// A scenario's text: `-` is standard input; a UTF-8 byte-order mark (which some editors
/// write) is dropped.
fn read_scenario(path: &Path) -> std::io::Result<String> {
    let text = if path.as_os_str() == "-" {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut text)?;
        text
    } else {
        std::fs::read_to_string(path)?
    };
    Ok(without_bom(text))
}

/// `text` without a leading byte-order mark.
pub fn without_bom(text: String) -> String {
    match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    }
}

/// Load a scenario given as text (tests, `--set` checks); imports resolve from `path`.
pub fn load_source(path: &Path, text: String) -> Result<Loaded, (Loaded, Vec<Diagnostic>)> {
    load_root(path, path.display().to_string(), text)
}

/// Load the root file `path`, shown as `name`, whose text is `text`, and its imports.
fn load_root(path: &Path, name: String, text: String) -> Result<Loaded, (Loaded, Vec<Diagnostic>)> {
    let mut loaded = Loaded {
        roots: project_roots(path),
        ..Loaded::default()
    };
    let mut errors = Vec::new();
    load_text(
        &mut loaded,
        path.to_path_buf(),
        name,
        text,
        vec![],
        None,
        None,
        &mut errors,
        &mut vec![],
    );
    if errors.is_empty() {
        Ok(loaded)
    } else {
        Err((loaded, errors))
    }
}

#[allow(clippy::too_many_arguments)]
fn load_text(
    loaded: &mut Loaded,
    path: PathBuf,
    name: String,
    text: String,
    overrides: Vec<ast::Assign>,
    imported_at: Option<Span>,
    chosen_when: Option<ast::ImportWhen>,
    errors: &mut Vec<Diagnostic>,
    stack: &mut Vec<(PathBuf, String)>,
) {
    let shown = name.clone();
    let file = loaded.sources.add(name, path.clone(), text);
    let ast = match syntax::parse_file(file, &loaded.sources.file(file).text) {
        Ok(ast) => ast,
        Err(mut e) => {
            errors.append(&mut e);
            return;
        }
    };
    let imports: Vec<ast::Import> = ast
        .items
        .iter()
        .filter_map(|i| {
            if let Item::Import(imp) = i {
                Some(imp.clone())
            } else {
                None
            }
        })
        .collect();
    let is_root = loaded.units.is_empty();
    loaded.units.push(Unit {
        file,
        ast,
        overrides,
        imported_at,
        chosen_when: chosen_when.clone(),
    });
    stack.push((canonical(&path), shown));
    for imp in imports {
        if let Some(w) = imp.when.as_ref().filter(|_| !is_root) {
            errors.push(nested_choice(w));
            continue;
        }
        let when = imp.when.clone().or_else(|| chosen_when.clone());
        load_import(loaded, &path, imp, when, errors, stack);
    }
    stack.pop();
}

/// Embedded stdlib modules get this virtual location (it names no real file).
const EMBEDDED: &str = "<swarmlang>/stdlib";

fn embedded_path(module: &str) -> Option<PathBuf> {
    let rest = module.strip_prefix("stdlib/")?;
    let rest = if rest.ends_with(".swarm") {
        rest.to_string()
    } else {
        format!("{rest}.swarm")
    };
    crate::stdlib::embedded(&rest).map(|_| Path::new(EMBEDDED).join(rest))
}

fn embedded_text(path: &Path) -> Option<&'static str> {
    let rest = path.strip_prefix(EMBEDDED).ok()?;
    crate::stdlib::embedded(&rest.to_string_lossy())
}

fn canonical(p: &Path) -> PathBuf {
    p.canonicalize().unwrap_or_else(|_| p.to_path_buf())
}

/// An import that resolves (symlinks followed) outside every allowed root, or to a file
/// that is not a scenario, is refused before it is read.
fn inside_project(
    roots: &[PathBuf],
    found: &Path,
    key: &Path,
    imp: &ast::Import,
) -> Result<(), Diagnostic> {
    if key.extension().is_none_or(|e| e != "swarm") {
        return Err(Diagnostic::error(
            "SW011",
            format!("module `{}` is not a scenario file", imp.path.node),
        )
        .at(imp.path.span, "not a .swarm file")
        .help(format!(
            "`{}` leads to `{}`; an import reads only `.swarm` files",
            found.display(),
            key.display()
        )));
    }
    if roots.is_empty() || roots.iter().any(|r| key.starts_with(r)) {
        return Ok(());
    }
    Err(Diagnostic::error(
        "SW011",
        format!(
            "module `{}` is outside the project `{}`",
            imp.path.node,
            roots[0].display()
        ),
    )
    .at(imp.path.span, "outside the project")
    .help(format!(
        "it resolves to `{}`; imports stay inside the folder of the scenario (the project root). Set SWARMLANG_PROJECT=DIR to name a wider root that holds both",
        key.display()
    )))
}

/// `a` imports `b`, which imports `a`: the chain from the first file of the cycle.
fn cycle(chain: &[(PathBuf, String)], imp: &ast::Import) -> Diagnostic {
    if chain.len() == 1 {
        return Diagnostic::error(
            "SW012",
            format!("module `{}` imports itself", imp.path.node),
        )
        .at(imp.path.span, "import cycle");
    }
    let mut text = format!("import cycle: `{}`", chain[0].1);
    for (_, name) in &chain[1..] {
        text += &format!(" imports `{name}`, which");
    }
    text += &format!(" imports `{}`", imp.path.node);
    Diagnostic::error("SW012", text)
    .at(imp.path.span, "closes the cycle")
    .help("modules may not import each other in a circle: move what both need into a third module")
}

/// Only the scenario file chooses modules by a parameter: a module that did so would hide
/// a second, nested choice that `swarm check` could not show in one list of variants.
fn nested_choice(w: &ast::ImportWhen) -> Diagnostic {
    Diagnostic::error(
        "SW024",
        "a module cannot choose its imports by a parameter; only the scenario file can",
    )
    .at(w.span, "chosen import inside a module")
    .help("import this module unconditionally here, and write the `when` on the scenario's own import of the module that brings it in")
}

/// Two units of the same module clash unless they are never part of one condition: both
/// chosen by the same parameter, for different values.
fn exclusive(a: &Option<ast::ImportWhen>, b: &Option<ast::ImportWhen>) -> bool {
    matches!((a, b), (Some(a), Some(b)) if a.param.node == b.param.node && a.value != b.value)
}

fn load_import(
    loaded: &mut Loaded,
    importer: &Path,
    imp: ast::Import,
    when: Option<ast::ImportWhen>,
    errors: &mut Vec<Diagnostic>,
    stack: &mut Vec<(PathBuf, String)>,
) {
    let candidates = resolve(importer, &imp.path.node);
    let Some(found) = candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .or_else(|| embedded_path(&imp.path.node))
    else {
        let tried: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
        errors.push(
            Diagnostic::error("SW011", format!("cannot find module `{}`", imp.path.node))
                .at(imp.path.span, "no such module")
                .help(format!("looked in: {}", tried.join(", "))),
        );
        return;
    };
    let found = &found;
    let key = canonical(found);
    if embedded_text(found).is_none()
        && let Err(d) = inside_project(&loaded.roots, found, &key, &imp)
    {
        errors.push(d);
        return;
    }
    if let Some(at) = stack.iter().position(|(p, _)| *p == key) {
        errors.push(cycle(&stack[at..], &imp));
        return;
    }
    if loaded.units.iter().any(|u| {
        canonical(&loaded.sources.file(u.file).path) == key && !exclusive(&u.chosen_when, &when)
    }) {
        errors.push(
            Diagnostic::error(
                "SW013",
                format!("module `{}` is imported twice", imp.path.node),
            )
            .at(imp.path.span, "second import")
            .help("import each module once; its definitions are shared by every file"),
        );
        return;
    }
    let text = match embedded_text(found) {
        Some(text) => Ok(text.to_string()),
        None => std::fs::read_to_string(found).map(without_bom),
    };
    match text {
        Ok(text) => load_text(
            loaded,
            found.clone(),
            imp.path.node.clone(),
            text,
            imp.overrides,
            Some(imp.path.span),
            when,
            errors,
            stack,
        ),
        Err(e) => errors.push(
            Diagnostic::error(
                "SW011",
                format!("cannot read module `{}`: {e}", imp.path.node),
            )
            .at(imp.path.span, "unreadable"),
        ),
    }
}
