//! A track packed small for the page: positions quantised (1 mm, coarser in arenas wider
//! than 30 m so that a step fits 16 bits) and delta-encoded per robot frame to frame,
//! headings in 256 steps, state and LED indices in a byte each; planes laid one after the
//! other (x deltas, y deltas, headings, states, LEDs), gzip-compressed and base64-encoded.
//! The fields' levels (a byte per coarse cell and frame) are packed the same way apart.
//! The browser undoes it with its own `DecompressionStream` (no library, no network).

use super::track::Track;
use base64::Engine as _;
use std::io::Write as _;

pub struct Packed {
    /// Metres per quantisation step.
    pub quantum: f64,
    pub base64: String,
    /// Bytes before compression.
    pub raw: usize,
    /// The fields' levels (every layer's frames one after the other), gzip and base64.
    pub fields_base64: String,
}

fn gzip_base64(raw: &[u8]) -> String {
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    gz.write_all(raw).expect("writing to memory");
    let zipped = gz.finish().expect("writing to memory");
    base64::engine::general_purpose::STANDARD.encode(zipped)
}

pub fn pack(t: &Track) -> Packed {
    let width = t.scene["width"].as_f64().unwrap_or(1.0);
    let height = t.scene["height"].as_f64().unwrap_or(1.0);
    let quantum = (width.max(height) / 30_000.0).max(0.001);
    let q = |v: f64| (v / quantum).round() as i32;
    let n = t.poses.len();
    let (mut xs, mut ys) = (Vec::with_capacity(2 * n), Vec::with_capacity(2 * n));
    let (mut hs, mut ss, mut ls) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let mut last = vec![(0i32, 0i32); t.robots];
    for (k, &(x, y, h, s, l)) in t.poses.iter().enumerate() {
        let r = k % t.robots.max(1);
        let (qx, qy) = (q(x), q(y));
        // A jump beyond 16 bits (a torus wrap in a huge arena) is clamped, not wrapped.
        let dx = (qx - last[r].0).clamp(i16::MIN as i32, i16::MAX as i32) as i16;
        let dy = (qy - last[r].1).clamp(i16::MIN as i32, i16::MAX as i32) as i16;
        last[r] = (last[r].0 + dx as i32, last[r].1 + dy as i32);
        xs.extend_from_slice(&dx.to_le_bytes());
        ys.extend_from_slice(&dy.to_le_bytes());
        let turn = h.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU;
        hs.push(((turn * 256.0).round() as u32 % 256) as u8);
        ss.push(s);
        ls.push(l);
    }
    let raw: Vec<u8> = [xs, ys, hs, ss, ls].concat();
    let fields: Vec<u8> = t
        .fields
        .iter()
        .flat_map(|f| f.levels.iter().copied())
        .collect();
    Packed {
        quantum,
        base64: gzip_base64(&raw),
        raw: raw.len() + fields.len(),
        fields_base64: gzip_base64(&fields),
    }
}
