//! `swarm slurm`: the scripts that run a sweep as a SLURM job array. `shards.sbatch` runs
//! shard `$SLURM_ARRAY_TASK_ID` of N per array task (`swarm run --shard ... --resume`, on
//! the task's `SLURM_CPUS_PER_TASK` threads), `merge.sbatch` merges them, and `submit.sh`
//! submits both, the merge with `--dependency=afterok` on the array. Resubmitting the
//! array skips the shards already complete.
//! May import: everything below `experiment` (it writes text only, runs nothing).

use std::path::{Path, PathBuf};

/// The scheduler options `swarm slurm` passes on, each checked before it goes into a script.
#[derive(Clone, Debug, Default)]
pub struct Resources {
    pub partition: Option<String>,
    pub time: Option<String>,
    pub cpus_per_task: u32,
    pub mem: Option<String>,
}

/// One sweep to run on SLURM.
pub struct SlurmSweep {
    /// The `swarm` binary the tasks run (it must be reachable from the compute nodes).
    pub swarm: PathBuf,
    /// The directory the jobs run in (the scenario path and `--set` values as given
    /// resolve from here, as they did for `swarm slurm`).
    pub cwd: PathBuf,
    /// The scenario file as given, then the `--set`, `--replicates`, `--seed` and
    /// `--backend` arguments as given.
    pub run_args: Vec<String>,
    pub shards: u64,
    /// Absolute: scripts, `logs/`, `shards/I/` and `results/` go here.
    pub out: PathBuf,
    pub name: String,
    pub resources: Resources,
}

/// The files `swarm slurm` writes into its directory, and the directories it makes.
pub const SCRIPTS: &[&str] = &["shards.sbatch", "merge.sbatch", "submit.sh"];
pub const DIRS: &[&str] = &["logs", "shards", "results"];

/// A word for a shell command line, quoted where needed.
fn sh(word: &str) -> Result<String, String> {
    shlex::try_quote(word).map(|q| q.into_owned()).map_err(|_| {
        format!(
            "`{}` cannot be passed to a shell (it holds a NUL byte)",
            word.escape_default()
        )
    })
}

/// A path for an `#SBATCH` line: sbatch reads these without shell quoting.
fn directive_path(p: &Path) -> Result<String, String> {
    let s = p.display().to_string();
    if s.chars()
        .any(|c| c.is_whitespace() || "\"'\\$`".contains(c))
    {
        return Err(format!(
            "`{s}` holds a space, quote or `$`, which an #SBATCH line cannot carry; use a directory without them"
        ));
    }
    Ok(s)
}

impl Resources {
    /// Check every option: each becomes one `#SBATCH` line, so none may hold spaces or
    /// line breaks, and each must look like what SLURM accepts.
    pub fn validate(&self) -> Result<(), String> {
        let word = |flag: &str, v: &str, ok: fn(char) -> bool, what: &str| {
            if v.is_empty() || !v.chars().all(ok) {
                Err(format!("{flag} `{v}`: expected {what}"))
            } else {
                Ok(())
            }
        };
        if let Some(p) = &self.partition {
            word(
                "--partition",
                p,
                |c| c.is_ascii_alphanumeric() || "_-.,".contains(c),
                "a partition name (letters, digits, `_-.`; several separated by commas)",
            )?;
        }
        if let Some(t) = &self.time {
            word(
                "--time",
                t,
                |c| c.is_ascii_digit() || c == ':' || c == '-',
                "a time limit such as 30, 2:00:00 or 1-12:00:00",
            )?;
        }
        if let Some(m) = &self.mem {
            let digits = m.trim_end_matches(['K', 'M', 'G', 'T']);
            word(
                "--mem",
                digits,
                |c| c.is_ascii_digit(),
                "a memory size such as 4G or 500M",
            )?;
            if m.len() - digits.len() > 1 {
                return Err(format!(
                    "--mem `{m}`: expected a memory size such as 4G or 500M"
                ));
            }
        }
        if self.cpus_per_task == 0 || self.cpus_per_task > 1024 {
            return Err(format!(
                "--cpus-per-task {}: expected 1 to 1024",
                self.cpus_per_task
            ));
        }
        Ok(())
    }

    fn directives(&self, cpus: u32) -> String {
        let mut out = format!("#SBATCH --cpus-per-task={cpus}\n");
        for (flag, v) in [
            ("partition", &self.partition),
            ("time", &self.time),
            ("mem", &self.mem),
        ] {
            if let Some(v) = v {
                out += &format!("#SBATCH --{flag}={v}\n");
            }
        }
        out
    }
}

impl SlurmSweep {
    fn header(&self, what: &str, job: &str, log: &str, cpus: u32) -> Result<String, String> {
        Ok(format!(
            "#!/bin/bash\n# Written by `swarm slurm`: {what}\n#SBATCH --job-name={job}\n#SBATCH --chdir={}\n#SBATCH --output={}/logs/{log}\n{}",
            directive_path(&self.cwd)?,
            directive_path(&self.out)?,
            self.resources.directives(cpus)
        ))
    }

    /// The job array: task I runs shard I of N into `shards/I`, skipping it when that
    /// directory already holds it complete.
    pub fn array_script(&self) -> Result<String, String> {
        let n = self.shards;
        let mut s = self.header(
            &format!("shard $SLURM_ARRAY_TASK_ID of {n} per array task."),
            &self.name,
            "shard-%a.log",
            self.resources.cpus_per_task,
        )?;
        s += &format!("#SBATCH --array=1-{n}\nset -euo pipefail\n");
        let args: Vec<String> = self
            .run_args
            .iter()
            .map(|a| sh(a))
            .collect::<Result<_, _>>()?;
        s += &format!(
            "exec {} run {} --shard \"$SLURM_ARRAY_TASK_ID/{n}\" --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" --out {}/\"$SLURM_ARRAY_TASK_ID\" --resume\n",
            sh(&self.swarm.display().to_string())?,
            args.join(" "),
            sh(&self.out.join("shards").display().to_string())?,
        );
        Ok(s)
    }

    /// The merge of every shard into `results/` (run after the whole array succeeded).
    pub fn merge_script(&self) -> Result<String, String> {
        let mut s = self.header(
            "merges the shards into results/ once every array task succeeded.",
            &format!("{}-merge", self.name),
            "merge.log",
            1,
        )?;
        s += &format!(
            "set -euo pipefail\nexec {} merge {} --force {}/{{1..{}}}\n",
            sh(&self.swarm.display().to_string())?,
            sh(&self.out.join("results").display().to_string())?,
            sh(&self.out.join("shards").display().to_string())?,
            self.shards
        );
        Ok(s)
    }

    /// Submits the array, then the merge to start once every task has succeeded.
    pub fn submit_script(&self) -> Result<String, String> {
        let script = |name: &str| sh(&self.out.join(name).display().to_string());
        Ok(format!(
            "#!/bin/bash\n# Written by `swarm slurm`: submits the {n} shards as one job array and the merge to run once all of them succeeded.\nset -euo pipefail\narray=$(sbatch --parsable {})\narray=${{array%%;*}}\nmerge=$(sbatch --parsable --dependency=afterok:\"$array\" {})\nmerge=${{merge%%;*}}\necho \"submitted the shards as job array $array and the merge as job $merge\"\necho \"results: {}\"\n",
            script("shards.sbatch")?,
            script("merge.sbatch")?,
            self.out.join("results").display(),
            n = self.shards,
        ))
    }

    /// Write the three scripts into `out` (creating it and `logs/`); `out` may hold only
    /// what an earlier `swarm slurm` and its jobs wrote there.
    pub fn write(&self) -> Result<(), String> {
        check_directory(&self.out)?;
        let scripts = [
            ("shards.sbatch", self.array_script()?),
            ("merge.sbatch", self.merge_script()?),
            ("submit.sh", self.submit_script()?),
        ];
        let mkdir = |p: &Path| {
            std::fs::create_dir_all(p).map_err(|e| format!("cannot create `{}`: {e}", p.display()))
        };
        mkdir(&self.out.join("logs"))?;
        for (name, text) in scripts {
            let path = self.out.join(name);
            std::fs::write(&path, text)
                .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
        }
        Ok(())
    }
}

/// `out` must be new, empty, or an earlier `swarm slurm` directory (so its shards resume).
fn check_directory(out: &Path) -> Result<(), String> {
    if out.is_file() {
        return Err(format!("`{}` is a file, not a directory", out.display()));
    }
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        if !SCRIPTS.contains(&name.as_str()) && !DIRS.contains(&name.as_str()) {
            return Err(format!(
                "`{}` holds `{name}`, which `swarm slurm` did not write; use a new or empty directory",
                out.display()
            ));
        }
    }
    Ok(())
}

/// A job name from the scenario's file name (`fig4_7.swarm` -> `swarm-fig4_7`).
pub fn job_name(scenario: &Path) -> String {
    let stem = scenario
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let clean: String = stem
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || "_-.".contains(*c))
        .collect();
    format!("swarm-{clean}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_that_would_break_a_directive_are_refused() {
        let ok = Resources {
            partition: Some("short,long".into()),
            time: Some("1-12:00:00".into()),
            cpus_per_task: 4,
            mem: Some("4G".into()),
        };
        assert!(ok.validate().is_ok());
        let bad = [
            Resources {
                partition: Some("a b".into()),
                ..ok.clone()
            },
            Resources {
                time: Some("1h\n#SBATCH --x".into()),
                ..ok.clone()
            },
            Resources {
                mem: Some("4GG".into()),
                ..ok.clone()
            },
            Resources {
                mem: Some("G".into()),
                ..ok.clone()
            },
            Resources {
                cpus_per_task: 0,
                ..ok.clone()
            },
        ];
        for r in bad {
            assert!(r.validate().is_err(), "{r:?}");
        }
    }
}
