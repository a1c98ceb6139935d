//! Shards and merge as users run them (`swarm run --shard I/N`, `swarm merge`): the merged
//! output is the single run's, byte for byte, for any number of shards; merge refuses
//! shards of another sweep, missing, duplicated, failed or damaged shards, naming them;
//! `--resume` skips a complete shard and redoes a damaged one; the scripts `swarm slurm`
//! writes run the same sweep when bash runs them task by task.

use crate::common::{self, assert_same_outputs, swarm_in};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swarm-shards-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `swarm run ARGS --shard I/N --out shards-N/I` for every I, then `swarm merge`; returns
/// the merge's stdout.
fn shard_and_merge(dir: &Path, args: &[&str], n: u64) -> String {
    let mut dirs = vec![];
    for i in 1..=n {
        let (shard, out) = (format!("{i}/{n}"), format!("shards-{n}/{i}"));
        let mut a = args.to_vec();
        a.extend(["--threads", "1", "--shard", &shard, "--out", &out]);
        let (code, _, err) = swarm_in(dir, &a);
        assert_eq!(code, 0, "shard {shard}: {err}");
        dirs.push(out);
    }
    let merged = format!("merged-{n}");
    let mut a = vec!["merge", merged.as_str()];
    // Any order: merge sorts the shards itself.
    a.extend(dirs.iter().rev().map(|d| d.as_str()));
    let (code, out, err) = swarm_in(dir, &a);
    assert_eq!(code, 0, "merge of {n}: {err}");
    out
}

/// The summary without its last line (`wrote DIR`).
fn summary(stdout: &str) -> &str {
    stdout
        .trim_end()
        .rsplit_once('\n')
        .map_or(stdout, |(s, _)| s)
}

/// The single run, then shard counts 1, 2, 3 and more shards than jobs: every merged
/// output and summary equals the single run's.
fn merged_equals_single(name: &str, args: &[&str], jobs: u64) {
    let dir = scratch(name);
    let mut single = args.to_vec();
    single.extend(["--threads", "2", "--out", "single"]);
    let (code, single_out, err) = swarm_in(&dir, &single);
    assert_eq!(code, 0, "{err}");
    for n in [1, 2, 3, jobs + 2] {
        let merged_out = shard_and_merge(&dir, args, n);
        assert_eq!(summary(&merged_out), summary(&single_out), "{n} shards");
        assert_same_outputs(&dir.join("single"), &dir.join(format!("merged-{n}")));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn scenario(path: &str) -> String {
    common::root().join(path).display().to_string()
}

#[test]
fn a_merged_sweep_with_outcomes_is_the_single_run() {
    let file = scenario("scenarios/ch4/fig4_7.swarm");
    // 16 conditions x 2 replicates.
    merged_equals_single("fig4_7", &["run", &file, "--replicates", "2"], 32);
}

#[test]
fn merged_trajectories_and_series_are_the_single_run() {
    let file = scenario("tests/validation/immigration_death.swarm");
    let args = [
        "run",
        &file,
        "--replicates",
        "5",
        "--set",
        "mu=0.2",
        "--seed",
        "7",
    ];
    merged_equals_single("sampled", &args, 5);
}

#[test]
fn merged_robot_tracks_are_the_single_run() {
    let dir = scratch("tracks-src");
    let file = dir.join("tracked.swarm");
    std::fs::write(
        &file,
        "param v = 1\nexperiment {\n  backend kilobot\n  arena 1 m by 1 m\n  robots 4\n  place uniform margin 5 cm\n  motion straight\n  track every 5 s\n  sweep v in [1, 2]\n  stop when t >= 10 s\n  replicates 2\n}\n",
    )
    .unwrap();
    let file = file.display().to_string();
    merged_equals_single("tracks", &["run", &file], 4);
    assert!(dir.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Two shard sets of one scenario that differ in one way; merge of shard 1 from the
/// first and shard 2 from the second must fail naming `what`.
fn refuses_mix(name: &str, first: &[&str], second: &[&str], what: &str) {
    let dir = scratch(name);
    let file = scenario("tests/validation/immigration_death.swarm");
    for (set, extra, i) in [("a", first, 1), ("b", second, 2)] {
        let mut args = vec!["run", &file];
        args.extend(extra);
        let (shard, out) = (format!("{i}/2"), format!("{set}/{i}"));
        args.extend(["--shard", &shard, "--out", &out]);
        let (code, _, err) = swarm_in(&dir, &args);
        assert_eq!(code, 0, "{err}");
    }
    let (code, _, err) = swarm_in(&dir, &["merge", "m", "a/1", "b/2"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("shard 2/2 (`") && err.contains("is from another sweep"),
        "{err}"
    );
    assert!(err.contains(what), "{what}: {err}");
    assert!(!dir.join("m").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn merge_refuses_shards_of_another_seed_override_or_replicates() {
    let r = ["--replicates", "3"];
    refuses_mix(
        "seed",
        &r,
        &["--replicates", "3", "--seed", "3"],
        "seed 3, not 2",
    );
    let (a, b) = (
        ["--set", "mu=0.2", r[0], r[1]],
        ["--set", "mu=0.3", r[0], r[1]],
    );
    refuses_mix(
        "set",
        &a,
        &b,
        "--set overrides mu=0.3 [3fd3333333333333], not mu=0.2",
    );
    refuses_mix("reps", &r, &["--replicates", "4"], "replicates 4, not 3");
}

#[test]
fn merge_refuses_shards_of_an_edited_scenario_or_another_version() {
    let dir = scratch("edited");
    let text =
        std::fs::read_to_string(common::root().join("tests/validation/immigration_death.swarm"))
            .unwrap();
    std::fs::write(dir.join("s.swarm"), &text).unwrap();
    let run = |i: u64| {
        let (shard, out) = (format!("{i}/2"), format!("s/{i}"));
        let args = [
            "run",
            "s.swarm",
            "--replicates",
            "3",
            "--shard",
            &shard,
            "--out",
            &out,
            "--force",
        ];
        let (code, _, err) = swarm_in(&dir, &args);
        assert_eq!(code, 0, "{err}");
    };
    run(1);
    std::fs::write(
        dir.join("s.swarm"),
        text.replace("param mu = 0.1", "param mu = 0.12"),
    )
    .unwrap();
    run(2);
    let (code, _, err) = swarm_in(&dir, &["merge", "m", "s/1", "s/2"]);
    assert_eq!(code, 1);
    assert!(err.contains("scenario (SHA-256 of its sources)"), "{err}");
    // Both shards of the edited file merge, but not once the file changes again.
    run(1);
    std::fs::write(dir.join("s.swarm"), &text).unwrap();
    let (code, _, err) = swarm_in(&dir, &["merge", "m", "s/1", "s/2"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("the scenario as loaded now is not the sweep the shards ran"),
        "{err}"
    );
    // A shard written by another version of swarm.
    std::fs::write(
        dir.join("s.swarm"),
        text.replace("param mu = 0.1", "param mu = 0.12"),
    )
    .unwrap();
    let manifest = dir.join("s/2/shard.json");
    let m = std::fs::read_to_string(&manifest).unwrap();
    let version = format!("\"version\": \"{}\"", env!("CARGO_PKG_VERSION"));
    std::fs::write(&manifest, m.replace(&version, "\"version\": \"0.0.1\"")).unwrap();
    let (code, _, err) = swarm_in(&dir, &["merge", "m", "s/1", "s/2"]);
    assert_eq!(code, 1);
    assert!(err.contains("swarm version 0.0.1, not 0.1.0"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn merge_names_missing_duplicated_and_damaged_shards() {
    let dir = scratch("coverage");
    let file = scenario("tests/validation/immigration_death.swarm");
    // Shard i of 4 of a 6-replicate sweep into `s/i`, with `extra` arguments.
    let shard = |i: u64, extra: &[&str]| {
        let (shard, out) = (format!("{i}/4"), format!("s/{i}"));
        let mut args = vec!["run", &file, "--replicates", "6", "--shard", &shard];
        args.extend(["--out", &out]);
        args.extend(extra);
        swarm_in(&dir, &args)
    };
    for i in 1..=4 {
        let (code, _, err) = shard(i, &[]);
        assert_eq!(code, 0, "{err}");
    }
    let (code, _, err) = swarm_in(&dir, &["merge", "m", "s/1", "s/2", "s/4"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("shard 3/4 is missing") && err.contains("--array=3 "),
        "{err}"
    );
    let (code, _, err) = swarm_in(&dir, &["merge", "m", "s/4", "s/1"]);
    assert_eq!(code, 1);
    let says = "2 of the 4 shards are missing: 2-3";
    assert!(err.contains(says) && err.contains("--array=2-3 "), "{err}");
    let (code, _, err) = swarm_in(&dir, &["merge", "m", "s/1", "s/2", "s/3", "s/4", "s/2"]);
    assert_eq!(code, 1);
    assert!(err.contains("shard 2/4 is given twice"), "{err}");
    // A damaged runs.bin: merge names the shard; --resume runs it again.
    let runs = dir.join("s/3/runs.bin");
    let mut bytes = std::fs::read(&runs).unwrap();
    bytes[0] ^= 1;
    std::fs::write(&runs, &bytes).unwrap();
    let (code, _, err) = swarm_in(&dir, &["merge", "m", "s/1", "s/2", "s/3", "s/4"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("shard 3/4 (`") && err.contains("does not match the SHA-256"),
        "{err}"
    );
    let resume = |i: u64| shard(i, &["--resume"]);
    let (code, out, err) = resume(2);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("already complete") && out.contains("skipped"),
        "{out}"
    );
    let (code, out, err) = resume(3);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("shard 3/4 ran 1 of the sweep's 6 runs"),
        "{out}"
    );
    let (code, _, err) = swarm_in(&dir, &["merge", "m", "s/1", "s/2", "s/3", "s/4"]);
    assert_eq!(code, 0, "{err}");
    // Without --resume a complete shard directory is not overwritten.
    let (code, _, err) = swarm_in(
        &dir,
        &[
            "run",
            &file,
            "--replicates",
            "6",
            "--shard",
            "1/4",
            "--out",
            "s/1",
        ],
    );
    assert_eq!(code, 1);
    assert!(err.contains("not empty"), "{err}");
    // With --resume, a directory holding another sweep's shard is refused too.
    let (code, _, err) = swarm_in(
        &dir,
        &[
            "run",
            &file,
            "--replicates",
            "7",
            "--shard",
            "1/4",
            "--out",
            "s/1",
            "--resume",
        ],
    );
    assert_eq!(code, 1);
    assert!(
        err.contains("of another sweep (replicates 6, not 7)"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failing_shard_exits_non_zero_and_merge_names_it() {
    let dir = scratch("failing");
    // The second condition exceeds the event cap: its replicates fail, the first's do not.
    std::fs::write(
        dir.join("f.swarm"),
        "param a = 1\nspecies X = 0\nreaction birth: 0 -> X rate a\nreaction death: X -> 0 rate 1\nexperiment {\n  ssa { max_events = 50 }\n  sweep a in [0.1, 100]\n  replicates 2\n  stop when t >= 10 s\n}\n",
    )
    .unwrap();
    let run = |i: u64| {
        let (shard, out) = (format!("{i}/2"), format!("s/{i}"));
        swarm_in(&dir, &["run", "f.swarm", "--shard", &shard, "--out", &out])
    };
    // Jobs 0..4: condition 1's replicates 0, 1 and condition 2's 0, 1; both shards get one
    // of condition 2.
    let (code, _, err) = run(1);
    assert_eq!(code, 1);
    assert!(
        err.contains("shard 1/2: run failed in condition 2 replicate 0")
            && err.contains("max_events"),
        "{err}"
    );
    let (code, _, _) = run(2);
    assert_eq!(code, 1);
    let (code, _, err) = swarm_in(&dir, &["merge", "m", "s/1", "s/2"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("shard 1/2 (`")
            && err.contains("failed: run failed in condition 2 replicate 0"),
        "{err}"
    );
    assert!(err.contains("--array=1-2 "), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_shard_arguments_are_usage_errors() {
    let dir = scratch("usage");
    let file = scenario("tests/validation/immigration_death.swarm");
    for (args, says) in [
        (vec!["--shard", "0/3", "--out", "x"], "numbered 1 to 3"),
        (vec!["--shard", "3", "--out", "x"], "expected I/N"),
        (vec!["--shard", "1/3"], "--out"),
        (vec!["--resume"], "--out"),
    ] {
        let mut a = vec!["run", file.as_str()];
        a.extend(args);
        let (code, _, err) = swarm_in(&dir, &a);
        assert_eq!(code, 2, "{a:?}: {err}");
        assert!(err.contains(says), "{a:?}: {err}");
    }
    let (code, _, err) = swarm_in(&dir, &["merge", "m", "nowhere"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("no shard in") && err.contains("nowhere"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The scripts `swarm slurm` writes, run by bash as SLURM would run them (one array task
/// at a time, then the merge), give the single run's output. (tests/slurm/run.sh submits
/// them to a real SLURM.)
#[test]
fn the_slurm_scripts_run_the_sweep_and_merge_it() {
    let dir = scratch("slurm");
    let file = scenario("tests/validation/immigration_death.swarm");
    let (code, out, err) = swarm_in(
        &dir,
        &[
            "slurm",
            &file,
            "--replicates",
            "4",
            "--shards",
            "3",
            "--out",
            "job",
            "--partition",
            "short",
            "--time",
            "0:10:00",
            "--cpus-per-task",
            "2",
            "--mem",
            "1G",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("bash ") && out.contains("submit.sh") && out.contains("--dependency=afterok:"),
        "{out}"
    );
    let array = std::fs::read_to_string(dir.join("job/shards.sbatch")).unwrap();
    for line in [
        "#SBATCH --array=1-3",
        "#SBATCH --partition=short",
        "#SBATCH --time=0:10:00",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --mem=1G",
        "--resume",
        "SLURM_CPUS_PER_TASK",
    ] {
        assert!(array.contains(line), "{line}: {array}");
    }
    let submit = std::fs::read_to_string(dir.join("job/submit.sh")).unwrap();
    assert!(
        submit.contains("--dependency=afterok:\"$array\""),
        "{submit}"
    );
    for task in 1..=3 {
        let status = Command::new("bash")
            .arg(dir.join("job/shards.sbatch"))
            .env("SLURM_ARRAY_TASK_ID", task.to_string())
            .env("SLURM_CPUS_PER_TASK", "2")
            .status()
            .unwrap();
        assert!(status.success(), "task {task}");
    }
    let status = Command::new("bash")
        .arg(dir.join("job/merge.sbatch"))
        .status()
        .unwrap();
    assert!(status.success());
    let (code, _, err) = swarm_in(
        &dir,
        &["run", &file, "--replicates", "4", "--out", "single"],
    );
    assert_eq!(code, 0, "{err}");
    assert_same_outputs(&dir.join("single"), &dir.join("job/results"));
    // Bad options are refused before anything is written.
    let (code, _, err) = swarm_in(
        &dir,
        &[
            "slurm", &file, "--shards", "2", "--out", "other", "--time", "1 h",
        ],
    );
    assert_eq!(code, 2);
    assert!(err.contains("--time `1 h`"), "{err}");
    assert!(!dir.join("other").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
