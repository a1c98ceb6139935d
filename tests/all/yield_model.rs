//! `swarm yield fit` and `swarm yield map` (the yield model of chapter 6) as users run
//! them, and their diagnostics: every fixture in `tests/fixtures/yield/` names the
//! diagnostics it must produce in a `# expect: CODE@LINE ...` line, checked both ways, and
//! its rendered report is a snapshot.

use crate::common::{self, swarm};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use swarmlang::rng::Stream;
use swarmlang::source::SourceMap;
use swarmlang::yield_model::data::SeriesLayout;
use swarmlang::yield_model::params::{Fill, PerSource};
use swarmlang::yield_model::source::items_per_minute;

fn snapshot(name: &str, text: &str) {
    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!(name, text);
    });
}

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("swarm-yield-{}-{name}", std::process::id()))
}

/// Table 6.1 row 2 (d = 1 m and 0.5 m), N_crit = 100.
const TRUTH: [(u32, f64, f64, f64, f64); 2] = [
    (1, 0.951, 0.0004, 3.692, 1.0),
    (2, 1.091, 0.805, 0.991, 0.5),
];

/// Pairs from eq 6.5 at 10, 20, ..., 400 robots with normal noise of sd 0.5 items/min
/// (seed 2019).
fn synthetic_pairs() -> String {
    let mut s = Stream::new(2019, 12, 0);
    let mut out = String::from("source,robots_on_trail,items_per_minute\n");
    for (j, beta, t0, kappa, d) in TRUTH {
        for i in 1..=40 {
            let n = 10.0 * i as f64;
            let y = (items_per_minute(beta, t0, kappa / 100.0, d, n) + 0.5 * s.normal()).max(0.0);
            out.push_str(&format!("{j},{n},{y}\n"));
        }
    }
    out
}

/// The fit recovers Table 6.1 row 2 from noisy pairs (every estimate within 4 standard
/// errors, R^2 near 1), prints its table and writes the CSV that `map` reads back.
#[test]
fn fit_recovers_known_parameters_and_map_reads_its_output() {
    let data = temp("pairs.csv");
    let out = temp("fit.csv");
    std::fs::write(&data, synthetic_pairs()).unwrap();
    let _ = std::fs::remove_file(&out);
    let (code, stdout, err) = swarm(&[
        "yield",
        "fit",
        data.to_str().unwrap(),
        "--source-distance",
        "1=1m,2=50cm",
        "--ncrit",
        "100",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    snapshot(
        "yield_fit_table",
        &stdout.replace(out.to_str().unwrap(), "OUT"),
    );
    let csv = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    for (row, (_, beta, t0, kappa, _)) in rows.iter().zip(TRUTH) {
        for (value, se, truth) in [
            (row[3], row[4], beta),
            (row[5], row[6], t0),
            (row[7], row[8], kappa),
        ] {
            assert!(
                ((value - truth) / se).abs() < 4.0,
                "{value} ± {se} vs {truth}"
            );
        }
        assert!(row[11] > 0.99, "R^2 {}", row[11]);
    }
    let (code, stdout, err) = swarm(&[
        "yield",
        "map",
        "--params",
        out.to_str().unwrap(),
        "--swarm-size-max",
        "200",
        "--quality",
        "1",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.lines().nth(1).unwrap().starts_with("50       0, "),
        "{stdout}"
    );
    let (code, _, err) = swarm(&[
        "yield",
        "fit",
        data.to_str().unwrap(),
        "--source-distance",
        "1=1m,2=50cm",
        "--ncrit",
        "100",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "an existing --out needs --force");
    assert!(err.contains("--force"), "{err}");
    std::fs::remove_file(&data).unwrap();
    std::fs::remove_file(&out).unwrap();
}

/// A run's series (the layout of trajectories.csv) gives one pair per run and source;
/// runs of exact eq 6.5 rates recover the parameters with R^2 = 1.
#[test]
fn fit_reads_a_runs_series() {
    let mut text = String::from("condition,replicate,time,collected[1],on_trail[1]\n");
    let (beta, t0, kappa, d) = (1.035, 0.18, 1.483, 0.6);
    for (k, robots) in [20.0, 60.0, 100.0, 140.0, 180.0, 220.0, 260.0]
        .iter()
        .enumerate()
    {
        let rate = items_per_minute(beta, t0, kappa / 50.0, d, *robots);
        for minute in [0.0, 30.0, 45.0, 60.0] {
            text.push_str(&format!(
                "1,{k},{},{},{robots}\n",
                minute * 60.0,
                rate * minute
            ));
        }
    }
    let data = temp("series.csv");
    std::fs::write(&data, text).unwrap();
    let (code, stdout, err) = swarm(&[
        "yield",
        "fit",
        data.to_str().unwrap(),
        "--source-distance",
        "1=0.6m",
        "--ncrit",
        "50",
    ]);
    std::fs::remove_file(&data).unwrap();
    assert_eq!(code, 0, "{err}");
    let row = stdout.lines().nth(1).unwrap();
    for want in ["1.035 ± ", "0.18 ± ", "1.483 ± ", "1.0000  7 "] {
        assert!(row.contains(want), "{want} in {row}");
    }
}

/// The map of Table 6.1 row 2: up to 200 workers all on the nearer source, 500 split; with
/// T_C = 0 all on the nearer source at every count. The CSV of a small grid is a snapshot.
#[test]
fn map_prints_the_best_allocations_and_writes_the_grid() {
    let params = "scenarios/ch6/yield/table6_1_b.csv";
    let (code, stdout, err) = swarm(&[
        "yield",
        "map",
        "--params",
        params,
        "--swarm-size-max",
        "500",
    ]);
    assert_eq!(code, 0, "{err}");
    snapshot("yield_map_best_b", &stdout);
    let (_, free, _) = swarm(&[
        "yield",
        "map",
        "--params",
        params,
        "--swarm-size-max",
        "500",
        "--no-congestion",
    ]);
    let rows: Vec<&str> = free
        .lines()
        .skip(1)
        .filter(|l| !l.starts_with('('))
        .collect();
    assert_eq!(rows.len(), 4, "{free}");
    for row in rows {
        let size = row.split_whitespace().next().unwrap();
        assert!(
            row.contains(&format!("{size}, 0, ")),
            "all of S on A_2: {row}"
        );
        assert_eq!(row.split_whitespace().nth(1), Some("0,"), "{row}");
    }
    let out = temp("map.csv");
    let _ = std::fs::remove_file(&out);
    let (code, _, err) = swarm(&[
        "yield",
        "map",
        "--params",
        params,
        "--swarm-size-max",
        "500",
        "--shares",
        "3",
        "--workers-step",
        "250",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    snapshot("yield_map_grid_b", &std::fs::read_to_string(&out).unwrap());
    std::fs::remove_file(&out).unwrap();
}

#[test]
fn bad_flags_are_usage_errors() {
    let pairs = "tests/fixtures/yield/degenerate.csv";
    for (args, says) in [
        (
            vec!["--source-distance", "1=1", "--ncrit", "100"],
            "needs a unit of length",
        ),
        (
            vec!["--source-distance", "1=1m", "--ncrit", "0"],
            "not above zero",
        ),
        (
            vec!["--source-distance", "x=1m", "--ncrit", "100"],
            "not a source id",
        ),
        (
            vec![
                "--source-distance",
                "1=1m",
                "--ncrit",
                "100",
                "--window",
                "60min,30min",
            ],
            "T1 < T2",
        ),
    ] {
        let mut all = vec!["yield", "fit", pairs];
        all.extend(args);
        let (code, _, err) = swarm(&all);
        assert_eq!(code, 2, "{all:?}: {err}");
        assert!(err.contains(says), "{all:?}: {err}");
    }
    let (code, _, err) = swarm(&[
        "yield",
        "map",
        "--params",
        "scenarios/ch6/yield/table6_1_a.csv",
        "--swarm-size-max",
        "100000000",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("more than"), "{err}");
}

/// (line, code) of the `# expect:` markers of a fixture.
fn expected(text: &str) -> BTreeSet<(usize, String)> {
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("# expect:"))
        .unwrap_or("");
    line.split_whitespace()
        .map(|m| {
            let (code, at) = m.split_once('@').unwrap();
            (at.parse().unwrap(), code.to_string())
        })
        .collect()
}

/// What the library reports for a fixture (a `params_` one read as a map's table, the
/// others fitted at 1 m and 0.5 m with N_crit = 100), with the rendering.
fn diagnose(path: &Path) -> (BTreeSet<(usize, String)>, String) {
    let mut sources = SourceMap::default();
    let name = path.file_name().unwrap().to_string_lossy();
    let mut errors = if name.starts_with("params_") {
        swarmlang::yield_model::map_sources(&mut sources, path, &Fill::default())
            .err()
            .unwrap_or_default()
    } else {
        let distances = BTreeMap::from([(1, 1.0), (2, 0.5)]);
        let n_crit = PerSource {
            all: Some(100.0),
            ..PerSource::default()
        };
        swarmlang::yield_model::fit_file(
            &mut sources,
            path,
            &SeriesLayout::default(),
            &distances,
            &n_crit,
        )
        .err()
        .unwrap_or_default()
    };
    swarmlang::diagnostic::normalise(&mut errors);
    let rendered = swarmlang::diagnostic::render(&sources, &errors, false);
    let found = errors
        .iter()
        .map(|d| {
            (
                d.primary_span().map_or(0, |s| sources.line_of(s)),
                d.code.to_string(),
            )
        })
        .collect();
    (found, rendered)
}

#[test]
fn every_yield_fixture_reports_exactly_its_markers() {
    let dir = common::root().join("tests/fixtures/yield");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 8);
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let (found, rendered) = diagnose(&path);
        assert_eq!(found, expected(&text), "{}\n{rendered}", path.display());
        let relative = path
            .strip_prefix(common::root())
            .unwrap()
            .display()
            .to_string();
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        snapshot(
            &format!("yield_{name}"),
            &rendered.replace(&path.display().to_string(), &relative),
        );
    }
}
