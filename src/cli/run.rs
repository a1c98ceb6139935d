//! `swarm run FILE`: runs the declared experiment (its sweep and replicates), prints the
//! summary, and with `--out DIR` writes CSV files and a manifest.

use super::{EXIT_FAILURE, EXIT_OK, EXIT_USAGE, fail};
use crate::ast::{ExprKind, UnaryOp};
use crate::check::Model;
use crate::experiment::{self, Overrides, output, summary};
use crate::ir::catalogue;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The scenario file
    pub file: PathBuf,
    /// Pin a parameter, e.g. `--set kappa=0.9` or `--set tau0=5s` (removes it from the sweep)
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Replicates per condition (overrides the file)
    #[arg(long)]
    pub replicates: Option<u64>,
    /// Master seed (overrides the file)
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (0 = one per core); results do not depend on it
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Back-end (overrides the file): `ssa`, `kilobot` or `points`
    #[arg(long)]
    pub backend: Option<String>,
    /// Write replicates.csv, conditions.csv, trajectories.csv and manifest.json here
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace a non-empty --out directory
    #[arg(long)]
    pub force: bool,
}

pub fn execute(a: RunArgs) -> i32 {
    let (sources, checked) = crate::check::load_and_check(&a.file);
    let checked = match checked {
        Ok(c) if !c.has_errors() => c,
        Ok(c) => return fail(&sources, &c.diagnostics),
        Err(e) => return fail(&sources, &e),
    };
    let backend = match a.backend.as_deref().map(|b| (b, catalogue::find(b))) {
        None => None,
        Some((_, Some(info))) => Some(info),
        Some((b, None)) => {
            eprintln!(
                "error: unknown or unavailable back-end `{b}` (available: {})",
                catalogue::names()
            );
            return EXIT_USAGE;
        }
    };
    if a.threads > 1024 {
        eprintln!("error: --threads {} is more than 1024", a.threads);
        return EXIT_USAGE;
    }
    if a.replicates == Some(0) {
        eprintln!("error: --replicates must be at least 1");
        return EXIT_USAGE;
    }
    let params = match parse_sets(&checked.model, &a.set) {
        Ok(p) => p,
        Err(msg) => {
            eprintln!("error: {msg}");
            return EXIT_USAGE;
        }
    };
    if let Some(dir) = &a.out
        && let Err(msg) = output::check_destination(dir, a.force)
    {
        eprintln!("error: {msg}");
        return EXIT_USAGE;
    }
    let overrides = Overrides {
        params,
        replicates: a.replicates,
        seed: a.seed,
        backend,
    };
    let x = match experiment::prepare(&checked.model, &overrides) {
        Ok(x) => x,
        Err(e) => return fail(&sources, &e),
    };
    let show_progress = {
        use std::io::IsTerminal;
        std::io::stderr().is_terminal()
    };
    let results = match experiment::run(&x, a.threads, show_progress) {
        Ok(r) => r,
        Err(f) => {
            eprintln!(
                "error: run failed in condition {} replicate {}: {}",
                f.condition + 1,
                f.replicate,
                f.error.message
            );
            return EXIT_FAILURE;
        }
    };
    let summaries = summary::summarise_all(&x, &results);
    print!(
        "{}",
        summary::render(&a.file.display().to_string(), &x, &summaries)
    );
    if let Some(dir) = &a.out {
        let prov = output::Provenance {
            scenario: a.file.display().to_string(),
            scenario_hash: hash_sources(&sources),
            sources: sources
                .files()
                .iter()
                .map(|f| (f.path.display().to_string(), sha256(&f.text)))
                .collect(),
            command: std::env::args().collect(),
            threads: if a.threads == 0 {
                rayon::current_num_threads()
            } else {
                a.threads
            },
        };
        if let Err(msg) = output::write_all(dir, a.force, &x, &results, &summaries, &prov) {
            eprintln!("error: {msg}");
            return EXIT_FAILURE;
        }
        println!("\nwrote {}", dir.display());
    }
    EXIT_OK
}

/// The SHA-256 of a file's text, in hex (what `sha256sum` prints for it).
fn sha256(text: &str) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn hash_sources(sources: &crate::source::SourceMap) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    for f in sources.files() {
        h.update(f.name.as_bytes());
        h.update([0]);
        h.update(f.text.as_bytes());
        h.update([0]);
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// `name=value` pairs -> parameter overrides in base units, with clear errors.
pub fn parse_sets(
    model: &Model,
    sets: &[String],
) -> Result<std::collections::BTreeMap<usize, f64>, String> {
    let mut out = std::collections::BTreeMap::new();
    for s in sets {
        let Some((name, value)) = s.split_once('=') else {
            return Err(format!("--set `{s}`: expected NAME=VALUE"));
        };
        let name = name.trim();
        let Some(i) = model.param_index(name) else {
            let hint =
                crate::diagnostic::suggest(name, model.params.iter().map(|p| p.name.node.as_str()))
                    .map(|s| format!("; did you mean `{s}`?"))
                    .unwrap_or_default();
            return Err(format!(
                "--set: the scenario has no parameter `{name}`{hint}"
            ));
        };
        let (v, dim) = parse_value(value).ok_or_else(|| format!("--set {name}: `{value}` is not a number with an optional unit (e.g. 0.9, 5 s, 2min)"))?;
        let want = model.params[i].dim;
        if dim != want && v != 0.0 {
            return Err(format!(
                "--set {name}: `{value}` is {}, but `{name}` is {}",
                crate::check::Ty::Num(dim),
                crate::check::Ty::Num(want)
            ));
        }
        out.insert(i, v);
    }
    Ok(out)
}

pub(super) fn parse_value(text: &str) -> Option<(f64, crate::units::Dim)> {
    let e = crate::syntax::parse_expr(0, text.trim()).ok()?;
    match e.node {
        ExprKind::Number(v, d) => Some((v, d)),
        ExprKind::Unary(UnaryOp::Neg, inner) => match inner.node {
            ExprKind::Number(v, d) => Some((-v, d)),
            _ => None,
        },
        ExprKind::Bool(b) => Some((if b { 1.0 } else { 0.0 }, crate::units::Dim::NONE)),
        _ => None,
    }
}
