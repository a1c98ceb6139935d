//! One tracked run as `swarm replay` reads it: `positions.csv` rows of one condition and
//! replicate, as frames of every robot's pose, state and LED; and `world.json`'s scene and
//! state names for that condition; the run's fields from `fields.csv` when it has them. A
//! missing file names the entry that writes it.

use crate::diagnostic::Diagnostic;
use std::path::Path;

/// Every robot at every tracked time of one run.
#[derive(Clone, Debug, Default)]
pub struct Track {
    pub times: Vec<f64>,
    pub robots: usize,
    /// Frame-major: `poses[frame * robots + robot]` = (x, y, heading, state, led).
    pub poses: Vec<(f64, f64, f64, u8, u8)>,
    /// Names of the states and LED colours the indices above refer to.
    pub states: Vec<String>,
    pub leds: Vec<String>,
    /// The condition's scene from `world.json` (JSON, as written).
    pub scene: serde_json::Value,
    /// `name = value` of the condition's swept parameters.
    pub condition: String,
    /// The tracked fields (`fields.csv`), when the run recorded any.
    pub fields: Vec<FieldLayer>,
}

/// One field of the run on its coarse grid, every frame's levels relative to the largest
/// value the field reached in the run.
#[derive(Clone, Debug, Default)]
pub struct FieldLayer {
    pub name: String,
    pub columns: usize,
    pub rows: usize,
    pub cell_width: f64,
    pub cell_height: f64,
    /// The largest value of the run (level 255).
    pub max: f64,
    /// Frame-major: `levels[frame * columns * rows + row * columns + column]`.
    pub levels: Vec<u8>,
}

fn missing(dir: &Path, name: &str, entry: &str) -> Diagnostic {
    Diagnostic::error(
        "SW022",
        format!("`{}` has no `{name}`: a replay reads it", dir.display()),
    )
    .help(format!("a run writes `{name}` with {entry}"))
}

fn bad(dir: &Path, name: &str, why: String) -> Diagnostic {
    Diagnostic::error(
        "SW022",
        format!("cannot read `{}`: {why}", dir.join(name).display()),
    )
    .help("the folder should hold the files of one `swarm run --out DIR`, unchanged")
}

const TRACK_ENTRY: &str =
    "`track every 1 s` (or another interval) in the experiment of a kilobot or points scenario";

/// The run `replicate` of condition `condition` (1-based) in `dir`.
pub fn read(dir: &Path, condition: usize, replicate: usize) -> Result<Track, Diagnostic> {
    let world = std::fs::read_to_string(dir.join("world.json"))
        .map_err(|_| missing(dir, "world.json", TRACK_ENTRY))?;
    let world: serde_json::Value =
        serde_json::from_str(&world).map_err(|e| bad(dir, "world.json", e.to_string()))?;
    let cond = world["conditions"]
        .as_array()
        .and_then(|cs| {
            cs.iter()
                .find(|c| c["condition"].as_u64() == Some(condition as u64))
        })
        .ok_or_else(|| {
            bad(
                dir,
                "world.json",
                format!("the run has no condition {condition}"),
            )
        })?;
    let text = std::fs::read_to_string(dir.join("positions.csv"))
        .map_err(|_| missing(dir, "positions.csv", TRACK_ENTRY))?;
    let mut track = Track {
        states: cond["states"]
            .as_array()
            .map(|s| {
                s.iter()
                    .filter_map(|v| v.as_str().map(String::from))
                    .collect()
            })
            .unwrap_or_default(),
        scene: cond["scene"].clone(),
        condition: describe(&cond["swept"]),
        ..Track::default()
    };
    rows(dir, &text, condition, replicate, &mut track)?;
    if track.times.is_empty() {
        return Err(bad(
            dir,
            "positions.csv",
            format!("no rows for condition {condition}, replicate {replicate}"),
        ));
    }
    if let Ok(text) = std::fs::read_to_string(dir.join("fields.csv")) {
        track.fields = super::fields::read(
            &cond["scene"]["fields"],
            &text,
            (condition, replicate),
            &track.times,
        )
        .map_err(|why| bad(dir, "fields.csv", why))?;
    }
    Ok(track)
}

fn describe(swept: &serde_json::Value) -> String {
    let parts: Vec<String> = swept
        .as_array()
        .into_iter()
        .flatten()
        .map(|s| format!("{} = {}", s["name"].as_str().unwrap_or("?"), s["value"]))
        .collect();
    parts.join(", ")
}

/// The rows of one run, in file order (time, then robot), into frames.
fn rows(
    dir: &Path,
    text: &str,
    condition: usize,
    replicate: usize,
    t: &mut Track,
) -> Result<(), Diagnostic> {
    let (mut r, [rep, time, robot, x, y, heading, state, led]) = super::columns(
        text,
        [
            "replicate",
            "time",
            "robot",
            "x",
            "y",
            "heading",
            "state",
            "led",
        ],
    )
    .map_err(|e| bad(dir, "positions.csv", e))?;
    for rec in r.records() {
        let rec = rec.map_err(|e| bad(dir, "positions.csv", e.to_string()))?;
        let num = |i: usize| {
            rec.get(i)
                .and_then(|v| v.parse::<f64>().ok())
                .unwrap_or(f64::NAN)
        };
        if num(0) as usize != condition || num(rep) as usize != replicate {
            continue;
        }
        let at = num(time);
        if t.times.last() != Some(&at) {
            t.times.push(at);
        }
        let i = num(robot) as usize;
        t.robots = t.robots.max(i + 1);
        let s = index_of(&mut t.states, rec.get(state).unwrap_or(""));
        let l = index_of(&mut t.leds, rec.get(led).unwrap_or("off"));
        t.poses.push((num(x), num(y), num(heading), s, l));
    }
    if t.poses.len() != t.times.len() * t.robots {
        return Err(bad(
            dir,
            "positions.csv",
            "the run's frames do not all list every robot".into(),
        ));
    }
    Ok(())
}

/// The index of `name` in `names` (added if new; at most 256 kept, the rest share the last).
fn index_of(names: &mut Vec<String>, name: &str) -> u8 {
    match names.iter().position(|n| n == name) {
        Some(k) => k.min(255) as u8,
        None => {
            names.push(name.to_string());
            (names.len() - 1).min(255) as u8
        }
    }
}
