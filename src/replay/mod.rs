//! `swarm replay DIR [--condition C] [--replicate K] -o replay.html`: one tracked run of an
//! output folder as a self-contained HTML page that animates it (arena, walls, sites with
//! their qualities, each robot as a disc with its heading and its LED or state colour,
//! the tracked fields as a colour layer under the robots;
//! play/pause, a time slider, speed, the time and per-state counts).
//! Top layer: reads the run's files (`positions.csv`, `world.json`, `fields.csv`); may import every layer
//! below `cli` (here: foundation, `ir`).

mod fields;
mod pack;
mod page;
mod track;

pub use page::{CANVAS, FIELD_ALPHA, FIELD_COLOURS, PAD, STATE_COLOURS};
pub use track::Track;

use crate::diagnostic::Diagnostic;
use std::path::Path;

/// What was written: the page's size and the packed track's.
pub struct Written {
    pub bytes: usize,
    /// The packed track and fields before compression, bytes.
    pub raw: usize,
    pub frames: usize,
    pub robots: usize,
}

/// Write the replay page of run `replicate` of condition `condition` (1-based) in `dir`.
pub fn replay(
    dir: &Path,
    condition: usize,
    replicate: usize,
    out: &Path,
) -> Result<Written, Diagnostic> {
    let track = track::read(dir, condition, replicate)?;
    let packed = pack::pack(&track);
    let title = format!(
        "swarm replay: {} (condition {condition}, replicate {replicate})",
        dir.display()
    );
    let html = page::html(&title, &track, &packed, "s");
    std::fs::write(out, &html).map_err(|e| {
        Diagnostic::error("SW022", format!("cannot write `{}`: {e}", out.display()))
    })?;
    Ok(Written {
        bytes: html.len(),
        raw: packed.raw,
        frames: track.times.len(),
        robots: track.robots,
    })
}

/// A CSV file's reader and the positions of the named columns in its header (in the
/// order named), or what is missing.
fn columns<'t, const N: usize>(
    text: &'t str,
    names: [&str; N],
) -> Result<(csv::Reader<&'t [u8]>, [usize; N]), String> {
    let mut r = csv::ReaderBuilder::new().from_reader(text.as_bytes());
    let header = r.headers().map_err(|e| e.to_string())?.clone();
    let mut found = [0; N];
    for (slot, name) in found.iter_mut().zip(names) {
        *slot = header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("no `{name}` column"))?;
    }
    Ok((r, found))
}
