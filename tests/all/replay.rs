//! `swarm replay` in a real browser: a tracked Kilobot run's page opened in headless
//! Chromium (Debian's `chromium`, installed if absent) at two times through the page's
//! slider, and the screenshots' pixels checked against `positions.csv`: each robot's disc,
//! in its state's colour, where the file puts it (within a few pixels), and the slider
//! moving the discs away from where they were. Also: the page needs no network, and a
//! folder without tracks says which entry writes them.

use crate::common::{self, swarm};
use crate::tools;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use swarmlang::replay::{CANVAS, PAD, STATE_COLOURS};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swarm-replay-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// `file` (from the repository's root) run into `out` with `extra` arguments, and its
/// replay page, whose writing `says` how many robots and frames it holds.
fn tracked_run(file: &str, extra: &[&str], out: &Path, says: &str) -> PathBuf {
    let file = common::root().join(file);
    let mut args = vec![
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = swarm(&args);
    assert_eq!(code, 0, "{err}");
    let page = out.join("replay.html");
    let (code, stdout, err) = swarm(&[
        "replay",
        out.to_str().unwrap(),
        "-o",
        page.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains(says), "{stdout}");
    page
}

/// A robot at one frame, as positions.csv gives it.
#[derive(Clone, Debug)]
struct Pose {
    x: f64,
    y: f64,
    state: String,
}

/// frame -> robots, from positions.csv (condition 1, replicate 0).
fn frames(dir: &Path) -> Vec<Vec<Pose>> {
    let text = std::fs::read_to_string(dir.join("positions.csv")).unwrap();
    let mut by_time: Vec<(String, Vec<Pose>)> = vec![];
    for line in text.lines().skip(1) {
        let c: Vec<&str> = line.split(',').collect();
        let pose = Pose {
            x: c[4].parse().unwrap(),
            y: c[5].parse().unwrap(),
            state: c[7].to_string(),
        };
        match by_time.last_mut() {
            Some((t, robots)) if t == c[2] => robots.push(pose),
            _ => by_time.push((c[2].to_string(), vec![pose])),
        }
    }
    by_time.into_iter().map(|(_, r)| r).collect()
}

/// The state colours the page uses, by state name (the order of world.json's states).
fn state_colours(dir: &Path) -> HashMap<String, [u8; 3]> {
    let world: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("world.json")).unwrap()).unwrap();
    let states = world["conditions"][0]["states"].as_array().unwrap();
    states
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let hex = STATE_COLOURS[k % STATE_COLOURS.len()];
            let ch = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).unwrap();
            (s.as_str().unwrap().to_string(), [ch(1), ch(3), ch(5)])
        })
        .collect()
}

/// Screenshot of the page opened at `frame` (the page moves its slider there).
fn screenshot(chromium: &str, page: &Path, frame: usize, shot: &Path) -> (u32, u32, Vec<u8>) {
    let url = format!("file://{}#frame={frame}", page.display());
    let out = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
        ])
        .args([
            "--force-device-scale-factor=1",
            "--window-size=960,660",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--screenshot={}", shot.display()))
        .arg(url)
        .output()
        .unwrap();
    assert!(
        shot.exists(),
        "no screenshot: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let decoder = png::Decoder::new(std::fs::File::open(shot).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let rgb: Vec<u8> = buf[..info.buffer_size()]
        .chunks(channels)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    (info.width, info.height, rgb)
}

/// The pixel where the page draws a point of the 1 m x 1 m arena.
fn pixel(x: f64, y: f64) -> (i64, i64) {
    let scale = (CANVAS - 2 * PAD) as f64;
    (
        (PAD as f64 + x * scale).round() as i64,
        (PAD as f64 + (1.0 - y) * scale).round() as i64,
    )
}

fn near(a: [u8; 3], b: [u8; 3]) -> bool {
    a.iter()
        .zip(b)
        .all(|(p, q)| (*p as i32 - q as i32).abs() <= 10)
}

/// Whether the 5 x 5 block around a point holds mostly `colour` (a few pixels' slack).
fn shows(img: &(u32, u32, Vec<u8>), (px, py): (i64, i64), colour: [u8; 3]) -> bool {
    let (w, _, rgb) = img;
    let mut hits = 0;
    for dy in -2..=2 {
        for dx in -2..=2 {
            let i = (((py + dy) * *w as i64 + px + dx) * 3) as usize;
            if near([rgb[i], rgb[i + 1], rgb[i + 2]], colour) {
                hits += 1;
            }
        }
    }
    hits >= 13
}

/// Robots with no other robot within `d` metres (their discs are not covered).
fn clear(robots: &[Pose], k: usize, d: f64) -> bool {
    robots
        .iter()
        .enumerate()
        .all(|(j, o)| j == k || (o.x - robots[k].x).hypot(o.y - robots[k].y) > d)
}

#[test]
fn robots_are_drawn_where_positions_csv_puts_them_and_the_slider_moves_them() {
    let chromium = tools::require("chromium", "chromium");
    let out = temp("browser");
    let page = tracked_run(
        "tests/replay/tracked.swarm",
        &[],
        &out,
        "50 robots, 25 frames",
    );
    robots_follow_positions_csv(&chromium, &out, &page);
}

/// The shipped Fig 5.15 scenario, which tracks nothing itself, replayed as a user would:
/// one condition and one run of it (`--set`, `--replicates`) tracked from the command line
/// (`--track 1 min`: the hour's 61 frames).
#[test]
fn the_shipped_fig5_15_tracked_from_the_command_line_plays_in_chromium() {
    let chromium = tools::require("chromium", "chromium");
    let out = temp("fig5_15");
    let extra = [
        "--set",
        "rule_used=0",
        "--replicates",
        "1",
        "--track",
        "1 min",
    ];
    let page = tracked_run(
        "scenarios/ch5/fig5_15.swarm",
        &extra,
        &out,
        "50 robots, 61 frames",
    );
    robots_follow_positions_csv(&chromium, &out, &page);
}

/// Screenshots of `page` at its first and last frames: every robot standing clear of the
/// others is drawn in its state's colour where `positions.csv` puts it, and the places
/// robots left show no disc at the end.
fn robots_follow_positions_csv(chromium: &str, out: &Path, page: &Path) {
    let html = std::fs::read_to_string(page).unwrap();
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "the page must not fetch anything"
    );
    let frames = frames(out);
    let colours = state_colours(out);
    let last = frames.len() - 1;
    let shots = [
        (0, screenshot(chromium, page, 0, &out.join("a.png"))),
        (last, screenshot(chromium, page, last, &out.join("b.png"))),
    ];
    let body = 0.0165;
    for (frame, img) in &shots {
        let robots = &frames[*frame];
        let mut checked = 0;
        for (k, r) in robots.iter().enumerate() {
            if !clear(robots, k, 2.5 * body) {
                continue;
            }
            checked += 1;
            let colour = colours[&r.state];
            assert!(
                shows(img, pixel(r.x, r.y), colour),
                "frame {frame}: robot {k} ({r:?}) is not drawn in {colour:?} at {:?}",
                pixel(r.x, r.y)
            );
        }
        assert!(
            checked >= 20,
            "only {checked} robots stand clear at frame {frame}"
        );
    }
    // The slider moved them: where a robot stood at frame 0 (drawn there in the first
    // screenshot) and no robot stands at the last frame, the last screenshot shows no
    // disc of its colour.
    let (first, end) = (&frames[0], &frames[last]);
    let img = &shots[1].1;
    let mut vacated = 0;
    for (k, r) in first.iter().enumerate() {
        let gone = end
            .iter()
            .all(|o| (o.x - r.x).hypot(o.y - r.y) > 2.5 * body);
        if !gone || !clear(first, k, 2.5 * body) {
            continue;
        }
        vacated += 1;
        let p = pixel(r.x, r.y);
        let colour = colours[&r.state];
        assert!(
            !shows(img, p, colour),
            "robot {k}'s old place {p:?} still shows its disc at the last frame"
        );
    }
    assert!(vacated >= 10, "only {vacated} robots left their place");
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn a_folder_without_tracks_names_the_entry_that_writes_them() {
    let out = temp("untracked");
    let file = common::root().join("tests/plots/small.swarm");
    let (code, _, err) = swarm(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = swarm(&[
        "replay",
        out.to_str().unwrap(),
        "-o",
        out.join("r.html").to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(
        err.contains("SW022") && err.contains("has no `world.json`") && err.contains("track every"),
        "{err}"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

/// `fields.csv` of run (1, 0): (time, field) -> row -> levels, with each row's max.
fn field_rows(dir: &Path) -> HashMap<(String, usize), (f64, Vec<u8>)> {
    let text = std::fs::read_to_string(dir.join("fields.csv")).unwrap();
    let mut out = HashMap::new();
    for line in text.lines().skip(1) {
        let c: Vec<&str> = line.split(',').collect();
        assert_eq!((c[0], c[1], c[3]), ("1", "0", "pheromone"), "{line}");
        let levels = c[6].split(' ').map(|v| v.parse().unwrap()).collect();
        out.insert(
            (c[2].to_string(), c[5].parse().unwrap()),
            (c[4].parse().unwrap(), levels),
        );
    }
    out
}

/// A tracked run with a field (tests/replay/field.swarm: 10 robots depositing at their
/// origins into 2 cm cells): every robot's cell holds pheromone at every tracked time
/// after the start (the deposit lands where positions.csv puts the robot), and the page
/// draws each cell of fields.csv in the field's colour at the opacity its level gives,
/// under the robots (cells away from every robot checked), and nothing where the field
/// is 0; the slider changes the layer with the frame.
#[test]
fn tracked_fields_are_a_colour_layer_at_the_cells_fields_csv_gives() {
    let chromium = tools::require("chromium", "chromium");
    let out = temp("field");
    let page = tracked_run("tests/replay/field.swarm", &[], &out, "10 robots, 4 frames");
    let world: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("world.json")).unwrap()).unwrap();
    let grid = &world["conditions"][0]["scene"]["fields"][0];
    let (columns, rows) = (
        grid["columns"].as_u64().unwrap() as usize,
        grid["rows"].as_u64().unwrap() as usize,
    );
    let cell = grid["cell_width"].as_f64().unwrap();
    assert_eq!(
        (columns, rows, cell),
        (50, 50, 0.02),
        "2 cm cells, one block each"
    );
    let fields = field_rows(&out);
    let frames = frames(&out);
    let times = ["0", "10", "20", "30"];
    let level = |t: &str, i: usize, j: usize| fields.get(&(t.to_string(), j)).map_or(0, |r| r.1[i]);
    for (f, t) in times.iter().enumerate().skip(1) {
        for r in &frames[f] {
            let (i, j) = ((r.x / cell) as usize, (r.y / cell) as usize);
            assert!(
                level(t, i, j) > 0,
                "t = {t}: no pheromone under the robot at {r:?}"
            );
        }
    }
    assert!(
        times
            .iter()
            .all(|t| *t != "0" || !fields.keys().any(|k| k.0 == *t)),
        "nothing at t = 0"
    );
    let run_max = fields.values().map(|r| r.0).fold(0.0, f64::max);
    let colour = {
        let hex = swarmlang::replay::FIELD_COLOURS[0];
        let ch = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).unwrap() as f64;
        [ch(1), ch(3), ch(5)]
    };
    let (a0, a1) = swarmlang::replay::FIELD_ALPHA;
    let mut shots = vec![];
    for f in [1, 3] {
        let img = screenshot(&chromium, &page, f, &out.join(format!("f{f}.png")));
        let (mut lit, mut bare) = (0, 0);
        for j in 1..rows - 1 {
            for i in 1..columns - 1 {
                let (x, y) = ((i as f64 + 0.5) * cell, (j as f64 + 0.5) * cell);
                if frames[f].iter().any(|r| (r.x - x).hypot(r.y - y) < 0.035) {
                    continue;
                }
                let (px, py) = pixel(x, y);
                let k = ((py * img.0 as i64 + px) * 3) as usize;
                let got = [img.2[k], img.2[k + 1], img.2[k + 2]];
                let l = level(times[f], i, j);
                let want = if l == 0 {
                    bare += 1;
                    [255, 255, 255]
                } else {
                    lit += 1;
                    let row_max = fields[&(times[f].to_string(), j)].0;
                    let on_page = (l as f64 * row_max / run_max).ceil().clamp(1.0, 255.0);
                    let a = a0 + a1 * on_page / 255.0;
                    colour.map(|c| (255.0 * (1.0 - a) + c * a).round() as u8)
                };
                assert!(
                    got.iter()
                        .zip(want)
                        .all(|(g, w)| (*g as i32 - w as i32).abs() <= 6),
                    "frame {f}: cell ({i}, {j}) of level {l} shows {got:?}, not {want:?}"
                );
            }
        }
        assert!(
            lit >= 40 && bare >= 1000,
            "frame {f}: {lit} lit and {bare} bare cells checked"
        );
        shots.push(img);
    }
    assert_ne!(shots[0].2, shots[1].2, "the slider changes the picture");
    std::fs::remove_dir_all(&out).unwrap();
}
