//! `swarm plot` and `swarm run --plot`: the SVG parses as XML and shows the declared series
//! (one legend entry and one band per line, the axis labels from the names in the file), a
//! snapshot of one small figure, the default figures without declarations, and missing
//! files reported with the entry that writes them.

use crate::common::{self, swarm};
use std::path::{Path, PathBuf};

/// A fresh directory under the system's temporary folder (removed first if it is there).
fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swarm-plot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// `tests/plots/small.swarm` run with `--plot` into `out`.
fn small_run(out: &Path) {
    let file = common::root().join("tests/plots/small.swarm");
    let (code, stdout, err) = swarm(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--plot",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("wrote 3 figures"), "{stdout}");
}

/// Every `<text>`'s content, trimmed.
fn texts(doc: &roxmltree::Document) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

fn count(doc: &roxmltree::Document, tag: &str) -> usize {
    doc.descendants().filter(|n| n.has_tag_name(tag)).count()
}

#[test]
fn declared_plots_are_valid_svg_with_their_series_and_labels() {
    let out = temp("declared");
    small_run(&out);
    let share = std::fs::read_to_string(out.join("plots/share_reached_over_m_by_k.svg")).unwrap();
    let doc = roxmltree::Document::parse(&share).unwrap();
    let t = texts(&doc);
    for label in [
        "Share of runs ending reached, over m by k",
        "m",
        "share reached (95 % CI)",
        "k = 1",
        "k = 2",
    ] {
        assert!(t.iter().any(|s| s == label), "no text `{label}` in {t:?}");
    }
    // One legend entry per value of `by`; no bands on a share.
    assert_eq!(t.iter().filter(|s| s.starts_with("k = ")).count(), 2);
    assert_eq!(count(&doc, "polygon"), 0);

    let series = std::fs::read_to_string(out.join("plots/X_over_t_with_band.svg")).unwrap();
    let doc = roxmltree::Document::parse(&series).unwrap();
    let t = texts(&doc);
    // A single series over time: one line and one 95 % band per condition (2 x 3).
    assert_eq!(count(&doc, "polygon"), 6, "{t:?}");
    assert_eq!(
        t.iter().filter(|s| s.starts_with("k = ")).count(),
        6,
        "{t:?}"
    );
    assert!(
        t.iter().any(|s| s == "t (s)") && t.iter().any(|s| s == "X (mean, 95 % band)"),
        "{t:?}"
    );
    assert!(t.iter().any(|s| s == "k = 2, m = 4"), "{t:?}");
    // The heat map: a cell per (m, k) pair, each labelled with its share, the values of
    // both parameters as tick labels.
    let heat = std::fs::read_to_string(out.join("plots/share_reached_over_m_k.svg")).unwrap();
    let doc = roxmltree::Document::parse(&heat).unwrap();
    let t = texts(&doc);
    let cells = std::fs::read_to_string(out.join("conditions.csv")).unwrap();
    let shares: Vec<String> = cells
        .lines()
        .filter(|l| l.contains(",reached,"))
        .map(|l| {
            let v: f64 = l.split(',').nth(6).unwrap().parse().unwrap();
            swarmlang::diagnostic::format_number((v * 100.0).round() / 100.0)
        })
        .collect();
    assert_eq!(shares.len(), 6);
    for s in &shares {
        assert!(t.contains(s), "no cell labelled {s} in {t:?}");
    }
    for tick in ["1", "2", "4", "m", "k"] {
        assert!(
            t.iter().any(|s| s == tick),
            "no tick or axis label {tick} in {t:?}"
        );
    }
    // PNGs beside the SVGs, drawn with the bundled font.
    let png = std::fs::read(out.join("plots/X_over_t_with_band.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_small_plot_svg_is_stable() {
    let out = temp("snapshot");
    small_run(&out);
    let share = std::fs::read_to_string(out.join("plots/share_reached_over_m_by_k.svg")).unwrap();
    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("plot_small", share);
    });
    std::fs::remove_dir_all(&out).unwrap();
}

/// A folder without the files a plot reads says which file and which entry writes it.
#[test]
fn missing_files_name_the_entry_that_writes_them() {
    let out = temp("missing");
    small_run(&out);
    std::fs::remove_file(out.join("series.csv")).unwrap();
    let (code, _, err) = swarm(&["plot", out.to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(
        err.contains("SW022") && err.contains("has no `series.csv`"),
        "{err}"
    );
    assert!(
        err.contains("`plot X over t with band`") && err.contains("sample every"),
        "{err}"
    );
    std::fs::remove_file(out.join("conditions.csv")).unwrap();
    let (_, _, err) = swarm(&["plot", out.to_str().unwrap()]);
    assert!(err.contains("has no `conditions.csv`"), "{err}");
    let empty = temp("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let (_, _, err) = swarm(&["plot", empty.to_str().unwrap()]);
    assert!(
        err.contains("has no `manifest.json`") && err.contains("swarm run FILE --out DIR"),
        "{err}"
    );
    std::fs::remove_dir_all(&out).unwrap();
    std::fs::remove_dir_all(&empty).unwrap();
}

/// Without `plot` entries: every outcome's share over the first swept parameter by the
/// second, and every sampled series; a rerun with --force replaces the figures too.
#[test]
fn without_declarations_the_default_figures_are_drawn() {
    let dir = temp("defaults");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(common::root().join("tests/plots/small.swarm")).unwrap();
    let text: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("plot "))
        .map(|l| format!("{l}\n"))
        .collect();
    let file = dir.join("defaults.swarm");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let args = [
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--plot",
    ];
    let (code, _, err) = swarm(&args);
    assert_eq!(code, 0, "{err}");
    let mut names: Vec<String> = std::fs::read_dir(out.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".svg"))
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "X_over_t_with_band.svg",
            "share_reached_over_k_by_m.svg",
            "share_short_over_k_by_m.svg"
        ]
    );
    let (code, _, err) = swarm(&[&args[..], &["--force"]].concat());
    assert!(
        code == 0,
        "a rerun with --force replaces an output folder with its figures: {err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run with `items` (tests/worlds/forage.swarm: two sources, two runs sampled every
/// minute): the default figures include each source's collection rate, items per minute
/// over each sampling interval, one line per source with its 95 % band, at the values
/// trajectories.csv's cumulative `collected[j]` give.
#[test]
fn default_figures_show_each_sources_collection_rate_with_a_band() {
    let out = temp("rates");
    let file = common::root().join("tests/worlds/forage.swarm");
    let args = [
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    let (code, _, err) = swarm(&[&args[..], &["--plot"]].concat());
    assert_eq!(code, 0, "{err}");
    let svg = std::fs::read_to_string(out.join("plots/collection_rate_over_t_with_band.svg"))
        .expect("the rate figure is written");
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let words = texts(&doc);
    for w in ["collection_rate[1]", "collection_rate[2]", "t (s)"] {
        assert!(words.iter().any(|t| t == w), "{w} missing from {words:?}");
    }
    assert!(
        words
            .iter()
            .any(|t| t.contains("items/min") && t.contains("95 % band")),
        "{words:?}"
    );
    // The figure's points against the rates computed here from trajectories.csv.
    let folder = swarmlang::plot::Folder::read(&out).unwrap();
    let plots = swarmlang::plot::default_plots(&folder);
    let figures = swarmlang::plot::figures_of(&folder, &plots).unwrap();
    let rate = figures
        .iter()
        .find(|f| f.stem == "collection_rate_over_t_with_band")
        .unwrap();
    let text = std::fs::read_to_string(out.join("trajectories.csv")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // condition, replicate, time, walk, home, collected[1], collected[2], ...
    let mut delivered = 0.0;
    for (j, column) in [(1, 5), (2, 6)] {
        let line = rate
            .lines
            .iter()
            .find(|l| l.label == format!("collection_rate[{j}]"))
            .unwrap();
        assert_eq!(line.points.len(), 4, "one point per interval of 4 min");
        for (k, &(t, mean, ci)) in line.points.iter().enumerate() {
            let per_run: Vec<f64> = [0.0, 1.0]
                .iter()
                .map(|&rep| {
                    let at = |i: usize| {
                        rows.iter()
                            .find(|r| r[1] == rep && r[2] == 60.0 * i as f64)
                            .unwrap()[column]
                    };
                    at(k + 1) - at(k)
                })
                .collect();
            assert_eq!(t, 60.0 * (k + 1) as f64);
            let expected = (per_run[0] + per_run[1]) / 2.0;
            assert!(
                (mean - expected).abs() < 1e-12,
                "{j} at {t}: {mean} {expected}"
            );
            let (lo, hi) = ci.expect("two runs give a band");
            assert!(lo <= mean && mean <= hi);
            delivered += per_run[0] + per_run[1];
        }
    }
    assert!(
        delivered > 0.0,
        "some item was delivered: the rates are not all 0"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

/// With `items`, a scenario may declare plots of `collection_rate[j]` and `collected[j]`,
/// labelled in items per minute and items; a misspelt one gets a did-you-mean, and without
/// `items` neither is recorded.
#[test]
fn item_series_can_be_declared_where_the_scenario_has_items() {
    let dir = temp("declared-items");
    std::fs::create_dir_all(&dir).unwrap();
    let forage = std::fs::read_to_string(common::root().join("tests/worlds/forage.swarm")).unwrap();
    let with = |plots: &str, keep_items: bool| {
        let text: String = forage
            .lines()
            .filter(|l| keep_items || !l.trim_start().starts_with("items "))
            .map(|l| match l {
                "  replicates 2" => format!("{l}\n{plots}\n"),
                _ => format!("{l}\n"),
            })
            .collect();
        let file = dir.join(format!("f{}.swarm", text.len()));
        std::fs::write(&file, text).unwrap();
        file
    };
    let good = with(
        "  plot collection_rate[j] over t with band\n  plot collected[1] over t",
        true,
    );
    let out = dir.join("out");
    let (code, _, err) = swarm(&[
        "run",
        good.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--plot",
    ]);
    assert_eq!(code, 0, "{err}");
    let svg =
        std::fs::read_to_string(out.join("plots/collection_rate_i_over_t_with_band.svg")).unwrap();
    let words = texts(&roxmltree::Document::parse(&svg).unwrap());
    assert!(
        words
            .iter()
            .any(|t| t == "collection_rate (items/min, mean, 95 % band)"),
        "{words:?}"
    );
    assert!(words.iter().any(|t| t == "collection_rate[2]"), "{words:?}");
    let svg = std::fs::read_to_string(out.join("plots/collected_1_over_t.svg")).unwrap();
    let words = texts(&roxmltree::Document::parse(&svg).unwrap());
    assert!(
        words.iter().any(|t| t == "collected[1] (items, mean)"),
        "{words:?}"
    );
    let misspelt = with("  plot collection_rates over t", true);
    let (code, _, err) = swarm(&["check", misspelt.to_str().unwrap()]);
    assert!(
        code != 0 && err.contains("did you mean `collection_rate`?"),
        "{err}"
    );
    let without = with("  plot collection_rate[j] over t", false);
    let (code, _, err) = swarm(&["check", without.to_str().unwrap()]);
    assert!(
        code != 0 && err.contains("`collection_rate` is not recorded by the run"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
