//! `swarm slurm FILE --shards N --out DIR`: checks the sweep now, on the login node, then
//! writes the SLURM job-array script, the merge script and a submit script
//! (`experiment::slurm`) and prints how to submit them.

use super::run::{SweepArgs, load_sweep, prepare};
use super::{EXIT_FAILURE, EXIT_OK, EXIT_USAGE};
use crate::experiment::shard::{MAX_SHARDS, total_jobs};
use crate::experiment::slurm::{Resources, SlurmSweep, job_name};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct SlurmArgs {
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Shards, one per array task
    #[arg(long)]
    pub shards: u64,
    /// Directory for the scripts, the logs, the shards and the merged results
    #[arg(long)]
    pub out: PathBuf,
    /// SLURM partition (`#SBATCH --partition`)
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per array task (`#SBATCH --time`, e.g. 2:00:00)
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs per array task; each shard runs on that many threads
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: u32,
    /// Memory per array task (`#SBATCH --mem`, e.g. 4G)
    #[arg(long)]
    pub mem: Option<String>,
}

pub fn execute(a: SlurmArgs) -> i32 {
    let (sources, model, overrides) = match load_sweep(&a.sweep) {
        Ok(l) => l,
        Err(code) => return code,
    };
    let resources = Resources {
        partition: a.partition.clone(),
        time: a.time.clone(),
        cpus_per_task: a.cpus_per_task,
        mem: a.mem.clone(),
    };
    if let Err(msg) = check_options(&a, &resources) {
        eprintln!("error: {msg}");
        return EXIT_USAGE;
    }
    let x = match prepare(&sources, &model, &overrides) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let sweep = match describe(&a, resources) {
        Ok(s) => s,
        Err(msg) => {
            eprintln!("error: {msg}");
            return EXIT_FAILURE;
        }
    };
    if let Err(msg) = sweep.write() {
        eprintln!("error: {msg}");
        return EXIT_FAILURE;
    }
    print_instructions(&sweep, total_jobs(&x));
    EXIT_OK
}

fn check_options(a: &SlurmArgs, r: &Resources) -> Result<(), String> {
    if a.shards == 0 || a.shards > MAX_SHARDS {
        return Err(format!("--shards {}: expected 1 to {MAX_SHARDS}", a.shards));
    }
    r.validate()
}

/// The sweep as the scripts run it: this binary, this directory, the arguments as given.
fn describe(a: &SlurmArgs, resources: Resources) -> Result<SlurmSweep, String> {
    let swarm =
        std::env::current_exe().map_err(|e| format!("cannot find the swarm binary: {e}"))?;
    let cwd =
        std::env::current_dir().map_err(|e| format!("cannot read the current directory: {e}"))?;
    let out = std::path::absolute(&a.out)
        .map_err(|e| format!("cannot resolve `{}`: {e}", a.out.display()))?;
    let s = &a.sweep;
    let mut run_args = vec![s.file.display().to_string()];
    for set in &s.set {
        run_args.extend(["--set".to_string(), set.clone()]);
    }
    let pairs = [
        ("--replicates", s.replicates.map(|r| r.to_string())),
        ("--seed", s.seed.map(|r| r.to_string())),
        ("--backend", s.backend.clone()),
    ];
    for (flag, value) in pairs {
        if let Some(v) = value {
            run_args.extend([flag.to_string(), v]);
        }
    }
    Ok(SlurmSweep {
        swarm,
        cwd,
        run_args,
        shards: a.shards,
        out,
        name: job_name(&s.file),
        resources,
    })
}

fn print_instructions(s: &SlurmSweep, jobs: u64) {
    let d = s.out.display();
    let n = s.shards;
    let per = jobs.div_ceil(n);
    println!(
        "wrote {d}/shards.sbatch ({n} array tasks, up to {per} of {jobs} runs each), {d}/merge.sbatch and {d}/submit.sh"
    );
    if n > jobs {
        println!(
            "note: {} of the {n} shards have no runs (more shards than runs)",
            n - jobs
        );
    }
    println!(
        "\nsubmit from a login node:\n  bash {d}/submit.sh\nor by hand:\n  jobid=$(sbatch --parsable {d}/shards.sbatch)\n  sbatch --dependency=afterok:${{jobid%%;*}} {d}/merge.sbatch"
    );
    println!(
        "\nresults: {d}/results (logs in {d}/logs). If a shard fails, the merge waits forever;"
    );
    println!(
        "`swarm merge {d}/results {d}/shards/*` names it, and resubmitting shards.sbatch reruns only shards that are not complete."
    );
}
