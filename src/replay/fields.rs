//! The tracked fields of one run as the replay draws them: `fields.csv`'s rows of that run
//! (levels of each frame's own largest value) put on the track's frames and rescaled to
//! the largest value the field reached in the run, so that colours compare across frames.

use super::track::FieldLayer;

/// One row of `fields.csv`, of the chosen run.
struct Row {
    frame: usize,
    field: usize,
    max: f64,
    row: usize,
    levels: Vec<u8>,
}

/// The layers of run (condition, replicate) from `text`, on the grids `grids` (world.json's
/// `scene.fields`) and the track's frame times.
pub fn read(
    grids: &serde_json::Value,
    text: &str,
    (condition, replicate): (usize, usize),
    times: &[f64],
) -> Result<Vec<FieldLayer>, String> {
    let mut layers = layers(grids, times.len());
    if layers.is_empty() {
        return Ok(layers);
    }
    let rows = rows(text, (condition, replicate), times, &layers)?;
    for r in &rows {
        layers[r.field].max = layers[r.field].max.max(r.max);
    }
    for r in rows {
        let layer = &mut layers[r.field];
        let at = (r.frame * layer.rows + r.row) * layer.columns;
        for (i, &level) in r.levels.iter().enumerate() {
            layer.levels[at + i] = rescale(level, r.max / layer.max);
        }
    }
    Ok(layers)
}

/// A level of a frame's largest value as a level of the run's (`ratio` = frame / run).
fn rescale(level: u8, ratio: f64) -> u8 {
    if level == 0 {
        return 0;
    }
    (level as f64 * ratio).ceil().clamp(1.0, 255.0) as u8
}

fn layers(grids: &serde_json::Value, frames: usize) -> Vec<FieldLayer> {
    let grids = grids.as_array().map(Vec::as_slice).unwrap_or_default();
    grids
        .iter()
        .map(|g| {
            let size = |k: &str| g[k].as_u64().unwrap_or(0) as usize;
            let (columns, rows) = (size("columns"), size("rows"));
            FieldLayer {
                name: g["name"].as_str().unwrap_or("field").to_string(),
                columns,
                rows,
                cell_width: g["cell_width"].as_f64().unwrap_or(0.0),
                cell_height: g["cell_height"].as_f64().unwrap_or(0.0),
                max: 0.0,
                levels: vec![0; frames * columns * rows],
            }
        })
        .collect()
}

fn rows(
    text: &str,
    (condition, replicate): (usize, usize),
    times: &[f64],
    layers: &[FieldLayer],
) -> Result<Vec<Row>, String> {
    let (mut r, [rep, time, field, max, row, levels]) =
        super::columns(text, ["replicate", "time", "field", "max", "row", "levels"])?;
    let mut out = vec![];
    for (line, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| e.to_string())?;
        let bad = |what: &str| format!("row {}: {what}", line + 2);
        let num = |i: usize| rec.get(i).and_then(|v| v.parse::<f64>().ok());
        if num(0) != Some(condition as f64) || num(rep) != Some(replicate as f64) {
            continue;
        }
        let name = rec.get(field).unwrap_or("");
        let f = layers
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| bad(&format!("world.json has no field `{name}`")))?;
        let at = num(time).ok_or_else(|| bad("no time"))?;
        let frame = times
            .iter()
            .position(|t| *t == at)
            .ok_or_else(|| bad(&format!("positions.csv has no frame at t = {at}")))?;
        let j = num(row)
            .filter(|j| *j >= 0.0 && (*j as usize) < layers[f].rows)
            .ok_or_else(|| bad("no row of the field's grid"))?;
        let cells: Vec<u8> = rec
            .get(levels)
            .unwrap_or("")
            .split(' ')
            .map(|v| v.parse::<u8>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad("levels are not numbers 0-255"))?;
        if cells.len() != layers[f].columns {
            return Err(bad(&format!(
                "{} levels for a grid {} cells wide",
                cells.len(),
                layers[f].columns
            )));
        }
        out.push(Row {
            frame,
            field: f,
            max: num(max)
                .filter(|m| *m > 0.0)
                .ok_or_else(|| bad("no positive max"))?,
            row: j as usize,
            levels: cells,
        });
    }
    Ok(out)
}
