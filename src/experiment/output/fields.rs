//! `fields.csv`: the fields of every tracked run (kilobot `field` entries with `track
//! every`), on the coarse grids `world.json` gives per field (`scene.fields`: columns,
//! rows, cell size). A row per (run, time, field, grid row) that is not all 0: `max` is
//! the frame's largest value and `levels` the row's cells west to east as levels 0-255
//! of it (a cell is the largest value of its block of the field's cells, about
//! `level / 255 * max`; 0 only where the block is all 0).

use super::Inputs;
use super::{field, swept_header, swept_values};
use std::fmt::Write as _;

/// The file's text.
pub fn write(o: &Inputs) -> String {
    let mut out = format!(
        "condition{},replicate,time,field,max,row,levels\n",
        swept_header(o.x)
    );
    for (c, runs) in o.x.conditions.iter().zip(&o.results.runs) {
        let scene = c.plan.backend.as_ref().and_then(|b| b.scene());
        let grids = scene.map(|s| s.fields).unwrap_or_default();
        for (k, run) in runs.iter().enumerate() {
            for f in &run.fields {
                let Some(grid) = grids.get(f.field as usize) else {
                    continue;
                };
                for (row, cells) in f.levels.chunks(grid.columns.max(1)).enumerate() {
                    if cells.iter().all(|l| *l == 0) {
                        continue;
                    }
                    let levels: Vec<String> = cells.iter().map(u8::to_string).collect();
                    let _ = writeln!(
                        out,
                        "{}{},{k},{},{},{},{row},{}",
                        c.index + 1,
                        swept_values(c),
                        f.time,
                        field(&grid.name),
                        f.max,
                        levels.join(" ")
                    );
                }
            }
        }
    }
    out
}
