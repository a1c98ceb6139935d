//! The replay page: one self-contained HTML file (inline style, script and data; nothing
//! fetched) with the arena on a canvas and the controls beside it.

use super::pack::Packed;
use super::track::Track;
use crate::ir::program::COLOURS;

/// Canvas side and margin, px (the layout contract of `replay.js`).
pub const CANVAS: u32 = 640;
pub const PAD: u32 = 10;

/// The discs' fill per state, in the order states are listed (`world.json`).
pub const STATE_COLOURS: [&str; 10] = [
    "#9e9e9e", "#e69f00", "#0072b2", "#009e73", "#cc79a7", "#d55e00", "#56b4e9", "#f0e442",
    "#000000", "#882255",
];

/// Each field's colour, in the order of `world.json`'s fields: a cell is drawn over the
/// arena in it with opacity `FIELD_ALPHA.0 + FIELD_ALPHA.1 * level / 255` (no cell at
/// level 0), so a faint trail still shows.
pub const FIELD_COLOURS: [&str; 3] = ["#7b1fa2", "#00838f", "#c62828"];
pub const FIELD_ALPHA: (f64, f64) = (0.15, 0.85);

const SCRIPT: &str = include_str!("replay.js");

/// An LED colour name (`yellow`, `rgb(1 2 3)`) as CSS (the ring of a lit LED).
fn led_css(name: &str) -> String {
    if name == "off" {
        return "#555555".to_string();
    }
    let rgb = COLOURS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|c| c.1)
        .or_else(|| {
            let inner = name.strip_prefix("rgb(")?.strip_suffix(')')?;
            let ch: Vec<u8> = inner.split(' ').filter_map(|v| v.parse().ok()).collect();
            (ch.len() == 3).then(|| [ch[0], ch[1], ch[2]])
        });
    match rgb {
        Some(c) => format!("#{:02x}{:02x}{:02x}", c[0] * 85, c[1] * 85, c[2] * 85),
        None => "#555555".to_string(),
    }
}

/// The page's metadata, as the script reads it.
pub fn meta(t: &Track, p: &Packed, time_unit: &str) -> serde_json::Value {
    serde_json::json!({
        "canvas": CANVAS, "pad": PAD, "scene": t.scene, "times": t.times, "robots": t.robots,
        "quantum": p.quantum, "states": t.states, "leds": t.leds,
        "state_colours": (0..t.states.len()).map(|k| STATE_COLOURS[k % STATE_COLOURS.len()]).collect::<Vec<_>>(),
        "led_colours": t.leds.iter().map(|l| led_css(l)).collect::<Vec<_>>(),
        "time_unit": time_unit,
        "fields": t.fields.iter().enumerate().map(|(k, f)| serde_json::json!({
            "name": f.name, "columns": f.columns, "rows": f.rows, "cell_width": f.cell_width,
            "cell_height": f.cell_height, "max": f.max,
            "colour": FIELD_COLOURS[k % FIELD_COLOURS.len()],
        })).collect::<Vec<_>>(),
        "field_alpha": [FIELD_ALPHA.0, FIELD_ALPHA.1],
    })
}

pub fn html(title: &str, t: &Track, p: &Packed, time_unit: &str) -> String {
    let meta = meta(t, p, time_unit).to_string().replace("</", "<\\/");
    let title = escape(title);
    let condition = escape(&t.condition);
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ margin: 0; font: 14px sans-serif; display: flex; }}
canvas {{ display: block; }}
#side {{ padding: 12px; min-width: 260px; }}
#slider {{ width: 240px; }}
.sw {{ display: inline-block; width: 12px; height: 12px; margin-right: 6px; border: 1px solid #222; vertical-align: middle; }}
td {{ padding: 1px 8px 1px 0; }}
</style></head>
<body>
<canvas id="arena" width="{CANVAS}" height="{CANVAS}"></canvas>
<div id="side">
<h3>{title}</h3>
<p>{condition}</p>
<p><button id="play">play</button>
<select id="speed"><option value="1">1x</option><option value="10">10x</option><option value="60" selected>60x</option><option value="300">300x</option><option value="1800">1800x</option></select></p>
<p><input id="slider" type="range" min="0" value="0" step="1"></p>
<p id="time"></p>
<table><thead><tr><th>state</th><th>robots</th></tr></thead><tbody id="counts"></tbody></table>
<p id="legend-note">{note}</p>
<table id="field-legend"></table>
</div>
<script id="meta" type="application/json">{meta}</script>
<script id="track" type="application/octet-stream">{data}</script>
<script id="fields" type="application/octet-stream">{fields}</script>
<script>{SCRIPT}</script>
</body></html>
"#,
        note = "Each disc is a robot in its state's colour; a ring shows a lit LED in its colour; the dot marks the heading.",
        data = p.base64,
        fields = p.fields_base64,
    )
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
