//! `swarm merge OUT SHARD_DIR...`: checks that the shards belong to one sweep and cover it
//! exactly once, then prints the summary and writes the output files a single `swarm run`
//! of the sweep writes (the checks and the assembly are `experiment::merge`'s).

use super::{EXIT_FAILURE, EXIT_OK, EXIT_USAGE, fail};
use crate::experiment::{Overrides, merge, output, summary};
use crate::ir::catalogue;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Where to write the merged output (the files of `swarm run --out`)
    pub out: PathBuf,
    /// The shard directories (`swarm run --shard I/N --out DIR`), in any order
    #[arg(required = true, value_name = "SHARD_DIR")]
    pub shards: Vec<PathBuf>,
    /// Replace a non-empty OUT directory holding an earlier output
    #[arg(long)]
    pub force: bool,
}

pub fn execute(a: MergeArgs) -> i32 {
    let (out, _lock) = match output::claim_destination(&a.out, a.force) {
        Ok(claimed) => claimed,
        Err(msg) => {
            eprintln!("error: {msg}");
            return EXIT_USAGE;
        }
    };
    let dirs: Vec<PathBuf> = a
        .shards
        .iter()
        .map(|d| std::path::absolute(d).unwrap_or_else(|_| d.clone()))
        .collect();
    let set = match merge::read(&dirs) {
        Ok(set) => set,
        Err(p) => return refuse(&p),
    };
    // The scenario path and its imports resolve as they did for the shards.
    let m = set.first();
    if let Err(e) = std::env::set_current_dir(&m.cwd) {
        // Shards merged on another machine: the scenario's hash still has to match.
        eprintln!(
            "note: cannot enter `{}`, where the shards ran ({e}); reading `{}` from here",
            m.cwd, m.scenario
        );
    }
    let file = PathBuf::from(&m.scenario);
    let (sources, checked) = crate::check::load_and_check(&file);
    let model = match checked {
        Ok(c) if !c.has_errors() => c.model,
        Ok(c) => return fail(&sources, &c.diagnostics),
        Err(e) => return fail(&sources, &e),
    };
    let overrides = match overrides_of(&model, set.sweep()) {
        Ok(o) => o,
        Err(msg) => {
            eprintln!("error: {}: {msg}", m.scenario);
            return EXIT_FAILURE;
        }
    };
    let x = match super::run::prepare(&sources, &model, &overrides) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let prov = set.provenance(std::env::args().collect());
    let results = match set.assemble(&x, &output::hash_sources(&sources)) {
        Ok(r) => r,
        Err(msg) => {
            eprintln!("error: {}: {msg}", prov.scenario);
            return EXIT_FAILURE;
        }
    };
    let summaries = summary::summarise_all(&x, &results);
    for w in summary::warnings(&x, &results) {
        eprintln!("warning: {w}");
    }
    print!("{}", summary::render(&prov.scenario, &x, &summaries));
    if let Err(msg) = output::write_all(&out, a.force, &x, &results, &summaries, &prov) {
        eprintln!("error: {msg}");
        return EXIT_FAILURE;
    }
    println!("\nwrote {}", a.out.display());
    EXIT_OK
}

/// Report every problem with the shards and which to run again.
fn refuse(p: &merge::MergeProblems) -> i32 {
    for problem in &p.problems {
        eprintln!("error: {problem}");
    }
    if !p.rerun.is_empty() {
        let tasks: Vec<u64> = p.rerun.iter().map(|s| s.index).collect();
        eprintln!(
            "help: run shard(s) {} of {} again: the same `swarm run` with `--shard I/N --resume`, or on SLURM `sbatch --array={} shards.sbatch`",
            merge::ranges(&tasks),
            p.rerun[0].count,
            merge::ranges(&tasks)
        );
    }
    EXIT_FAILURE
}

/// The shards' `--set`, `--replicates`, `--seed` and `--backend`, for preparing the
/// scenario again.
fn overrides_of(
    model: &crate::check::Model,
    sweep: &crate::experiment::shard::SweepIdentity,
) -> Result<Overrides, String> {
    let mut params = std::collections::BTreeMap::new();
    for p in &sweep.overrides {
        let i = model.param_index(&p.name).ok_or_else(|| {
            format!(
                "the shards pin `{}`, which the scenario no longer has",
                p.name
            )
        })?;
        params.insert(i, p.exact());
    }
    let backend = catalogue::find(&sweep.backend).ok_or_else(|| {
        format!(
            "the shards ran on back-end `{}`, which this swarm lacks",
            sweep.backend
        )
    })?;
    Ok(Overrides {
        params,
        replicates: Some(sweep.replicates),
        seed: Some(sweep.seed),
        backend: Some(backend),
    })
}
