//! The ARK's virtual sensors of thesis ch. 6 (as its simulated ARK computes them), computed
//! from a robot's tracked pose: its origin (the axle midpoint, 9.2 mm behind the disc centre, as
//! the thesis's simulated ARK uses) and heading.
//!
//! - **Sector sensors** over a grid (a field, the wall raster): the square window of cells
//!   `from..=to` around the robot's cell in both directions, its own cell skipped; a cell
//!   that is set (`> 0`, or wall) at angle a from the heading (to the cell's centre, in
//!   (-90, 90) degrees) sets bit floor(a / 45) + 2: bit 0 = [-90, -45) (right) .. bit 3 =
//!   [45, 90) (left). Exactly +-90 degrees counts for no sector.
//! - **Depot direction**: round(a / 45) mod 8 of the depot centre's angle a from the
//!   heading, counter-clockwise (0 ahead, 2 left, 4 behind, 6 right).
//! - **Areas**: the first area (depot, then the sources in order) whose centre is within
//!   its radius (<=) of the origin.
//! - **The message** of the cycle, by the simulated ARK's priority depot > wall > source >
//!   pheromone ([`AlfMessage`]).
//!
//! [`sense`] writes the ARK-cycle inputs (the rows of `catalogue::kilobot::INPUTS` from
//! `ARK_INPUTS_FROM`), in order.

use super::env::Env;
use super::motion::Pose;
use crate::ir::catalogue::kilobot::input;
use std::f64::consts::FRAC_PI_4;
use std::ops::Range;

/// A square window of a grid, in cells around the robot's cell (`-5..=4`: the thesis's
/// pheromone antennae).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    pub from: i64,
    pub to: i64,
}

/// A grid a sector sensor reads: its size, cell size and which cells are set.
pub trait SectorGrid {
    fn size(&self) -> (usize, usize);
    fn cells_per_metre(&self) -> f64;
    fn is_set(&self, i: usize, j: usize) -> bool;
    /// Whether any cell of columns `i` and rows `j` may be set (a cheap, conservative test
    /// that lets a sensor far from any set cell skip its window).
    fn any_in(&self, i: std::ops::Range<usize>, j: std::ops::Range<usize>) -> bool;
    /// The part of columns `cols` of row `j` outside which no cell is set (a grid that
    /// keeps no such summary answers `cols`).
    fn row_span(&self, _j: usize, cols: Range<usize>) -> Range<usize> {
        cols
    }
}

impl SectorGrid for super::field::Field {
    fn size(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }
    fn cells_per_metre(&self) -> f64 {
        self.spec.cells_per_metre
    }
    fn is_set(&self, i: usize, j: usize) -> bool {
        self.get(i, j) > 0.0
    }
    fn any_in(&self, i: std::ops::Range<usize>, j: std::ops::Range<usize>) -> bool {
        self.any_in(i, j)
    }
    fn row_span(&self, j: usize, cols: Range<usize>) -> Range<usize> {
        let (lo, hi) = self.row_span(j);
        cols.start.max(lo)..cols.end.min(hi)
    }
}

impl SectorGrid for super::raster::Raster {
    fn size(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }
    fn cells_per_metre(&self) -> f64 {
        self.cells_per_metre
    }
    fn is_set(&self, i: usize, j: usize) -> bool {
        self.is_wall(i, j)
    }
    fn any_in(&self, i: std::ops::Range<usize>, j: std::ops::Range<usize>) -> bool {
        self.any_in(i, j)
    }
}

/// The 4-bit sector mask a robot at `pose` senses over `grid` in `window`.
pub fn sectors(grid: &impl SectorGrid, pose: Pose, window: Window) -> u8 {
    let (nx, ny) = grid.size();
    let c = grid.cells_per_metre();
    let cell = |v: f64, n: usize| (v * c).floor().clamp(0.0, (n - 1) as f64) as i64;
    let (ci, cj) = (cell(pose.x, nx), cell(pose.y, ny));
    let span = |c: i64, n: usize| {
        let lo = (c + window.from).clamp(0, n as i64) as usize;
        lo..((c + window.to + 1).clamp(0, n as i64) as usize)
    };
    if !grid.any_in(span(ci, nx), span(cj, ny)) {
        return 0;
    }
    let (sin, cos) = pose.theta.sin_cos();
    let mut mask = 0u8;
    let window_cols = span(ci, nx);
    let slope = sin / cos;
    for j in span(cj, ny) {
        let centre_y = (j as f64 + 0.5) / c;
        let cols = front_columns(pose, (cos, slope), centre_y, c, window_cols.clone());
        for i in grid.row_span(j, cols) {
            if (i as i64, j as i64) == (ci, cj) || !grid.is_set(i, j) {
                continue;
            }
            let centre = ((i as f64 + 0.5) / c, centre_y);
            if let Some(bit) = sector_fast(pose, (sin, cos), centre) {
                mask |= 1 << bit;
                if mask == 0b1111 {
                    return mask;
                }
            }
        }
    }
    mask
}

/// The columns of `cols` in row `centre_y` that may lie in the front half-plane: those
/// more than one cell behind the line through the robot across its heading are left out
/// (their cells are far behind the test's margin, so the mask is the same; half of a
/// window is behind the robot).
#[inline]
fn front_columns(
    pose: Pose,
    (cos, slope): (f64, f64),
    centre_y: f64,
    c: f64,
    cols: Range<usize>,
) -> Range<usize> {
    if cos.abs() < 1e-3 {
        return cols;
    }
    // ahead(i) = ((i + 0.5) / c - x) cos + (centre_y - y) sin is 0 at column `zero`
    // (`slope` = sin / cos).
    let zero = (pose.x - (centre_y - pose.y) * slope) * c - 0.5;
    if !zero.is_finite() {
        return cols;
    }
    let clamp = |v: f64| v.clamp(cols.start as f64, cols.end as f64) as usize;
    if cos > 0.0 {
        clamp(zero.floor() - 1.0)..cols.end
    } else {
        cols.start..clamp(zero.ceil() + 2.0)
    }
}

/// [`sector_of`] without an `atan2` where the answer is clear: a point well behind, or
/// well inside one sector (by its components along and across the heading), is decided
/// by comparisons; within a relative 1e-9 of a sector's edge (far above rounding error)
/// the exact angle decides, so the mask is the same as [`sector_of`]'s.
fn sector_fast(pose: Pose, (sin, cos): (f64, f64), (x, y): (f64, f64)) -> Option<u8> {
    let (dx, dy) = (x - pose.x, y - pose.y);
    let ahead = dx * cos + dy * sin;
    let left = dy * cos - dx * sin;
    let margin = 1e-9 * (dx.abs() + dy.abs());
    if ahead < -margin {
        return None;
    }
    let clear = ahead > margin && left.abs() > margin && (left.abs() - ahead).abs() > margin;
    if !clear {
        return sector_of(pose, (x, y));
    }
    Some(match (left > 0.0, left.abs() > ahead) {
        (true, true) => 3,
        (true, false) => 2,
        (false, false) => 1,
        (false, true) => 0,
    })
}

/// The sector (0..3) of a point seen from `pose`, or `None` outside the front half-plane.
pub fn sector_of(pose: Pose, (x, y): (f64, f64)) -> Option<u8> {
    let a = relative_angle(pose, (x, y));
    let bin = (a / FRAC_PI_4).floor() + 2.0;
    (a.abs() < std::f64::consts::FRAC_PI_2).then_some(bin.clamp(0.0, 3.0) as u8)
}

/// The angle of point (x, y) from the robot's heading, in (-pi, pi], counter-clockwise.
pub fn relative_angle(pose: Pose, (x, y): (f64, f64)) -> f64 {
    use std::f64::consts::{PI, TAU};
    // Wrapped only when needed, so that an angle already in range keeps its last bit.
    let mut a = (y - pose.y).atan2(x - pose.x) - pose.theta.rem_euclid(TAU);
    if a > PI {
        a -= TAU;
    }
    if a <= -PI {
        a += TAU;
    }
    a
}

/// round(a / 45 degrees) mod 8 of the point's angle from the heading (0 ahead, 2 left).
pub fn direction8(pose: Pose, point: (f64, f64)) -> u8 {
    ((relative_angle(pose, point) / FRAC_PI_4).round() as i64).rem_euclid(8) as u8
}

/// The AA bits of the simulated ARK's message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MessageKind {
    Pheromone = 0,
    Depot = 1,
    Source = 2,
    Wall = 3,
}

/// One ARK message of the thesis's simulated ARK: 24 bits, `id(10) | type(4) | data(10)`,
/// with type = the depot direction and data = `AA VVVV 0000`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AlfMessage {
    /// The robot's id (10 bits).
    pub id: u16,
    pub depot_direction: u8,
    pub kind: MessageKind,
    /// VVVV: sector bits (pheromone, wall), the best delivered quality (depot) or the
    /// source's quality.
    pub value: u8,
}

impl AlfMessage {
    /// The message by the priority depot > wall > source > pheromone.
    pub fn by_priority(id: usize, s: &Sensed) -> AlfMessage {
        let (kind, value) = if s.in_depot {
            (MessageKind::Depot, s.best_quality)
        } else if s.wall != 0 {
            (MessageKind::Wall, f64::from(s.wall))
        } else if s.in_source {
            (MessageKind::Source, s.area_quality)
        } else {
            (MessageKind::Pheromone, f64::from(s.pheromone))
        };
        AlfMessage {
            id: (id & 0x3ff) as u16,
            depot_direction: s.depot_direction,
            kind,
            value: value.round().clamp(0.0, 15.0) as u8,
        }
    }

    /// The 24-bit word: id in bits 14..23, type in 10..13, data (AA VVVV 0000) in 0..9.
    pub fn pack(self) -> u32 {
        let data = (u32::from(self.kind as u8) << 8) | (u32::from(self.value & 0xf) << 4);
        (u32::from(self.id) << 14) | (u32::from(self.depot_direction & 0xf) << 10) | data
    }

    /// The message a 24-bit word holds.
    pub fn unpack(word: u32) -> AlfMessage {
        let kind = match (word >> 8) & 0b11 {
            0 => MessageKind::Pheromone,
            1 => MessageKind::Depot,
            2 => MessageKind::Source,
            _ => MessageKind::Wall,
        };
        AlfMessage {
            id: ((word >> 14) & 0x3ff) as u16,
            depot_direction: ((word >> 10) & 0xf) as u8,
            kind,
            value: ((word >> 4) & 0xf) as u8,
        }
    }
}

/// Everything the ARK senses for one robot in one cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sensed {
    pub area: i64,
    pub area_quality: f64,
    pub in_depot: bool,
    pub in_source: bool,
    pub depot_direction: u8,
    pub pheromone: u8,
    pub wall: u8,
    pub best_quality: f64,
    pub carrying: f64,
}

/// What the ARK senses for robot `i` at `pose` (its item state as it is now).
pub fn sensed(env: &Env, i: usize, pose: Pose) -> Sensed {
    let (area, area_quality) = env.area_at((pose.x, pose.y));
    let depot = env.depot_centre();
    Sensed {
        area,
        area_quality,
        in_depot: depot.is_some() && area == 0,
        in_source: area > 0,
        depot_direction: depot.map_or(0, |d| direction8(pose, d)),
        pheromone: env
            .sensed_field()
            .map_or(0, |f| sectors(f, pose, env.antenna)),
        wall: env
            .raster
            .as_ref()
            .map_or(0, |r| sectors(r, pose, env.wall_window)),
        best_quality: env.best_quality(),
        carrying: env.carrying(i),
    }
}

/// Fill `out` (the ARK-cycle inputs, positions `catalogue::kilobot::input`) for robot
/// `i` at `pose` with LED `led`.
pub fn sense(env: &Env, i: usize, pose: Pose, led: [u8; 3], out: &mut [f64]) {
    let s = sensed(env, i, pose);
    let m = AlfMessage::by_priority(i, &s);
    out[input::ARK_TYPE] = f64::from(m.kind as u8);
    out[input::ARK_VALUE] = f64::from(m.value);
    out[input::DEPOT_DIRECTION] = f64::from(s.depot_direction);
    out[input::AREA] = s.area as f64;
    out[input::AREA_QUALITY] = s.area_quality;
    out[input::CARRYING] = s.carrying;
    out[input::PHEROMONE_SECTORS] = f64::from(s.pheromone);
    out[input::WALL_SECTORS] = f64::from(s.wall);
    out[input::BEST_QUALITY] = s.best_quality;
    for (k, c) in led.iter().enumerate() {
        out[input::LED_RED + k] = f64::from(*c);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::kilobot::field::{Border, Field, FieldSpec};

    fn pose(x: f64, y: f64, degrees: f64) -> Pose {
        Pose {
            x,
            y,
            theta: degrees.to_radians(),
        }
    }

    /// A field of 128 cells per metre, so that cell centres and offsets are exact binary
    /// numbers and the 45-degree boundaries are hit exactly.
    fn field() -> Field {
        let spec = FieldSpec {
            name: "pheromone".into(),
            cells_per_metre: 128.0,
            period: 0.5,
            evaporation: 0.1,
            diffusion: 0.02,
            threshold: 0.5,
            cap: None,
            border: Border::Frozen,
        };
        Field::new(spec, 2.0, 2.0)
    }

    const ANTENNA: Window = Window { from: -5, to: 4 };

    /// A robot at the centre of cell (150, 150); a drop in a cell at offset (di, dj) of it.
    fn mask_with_drop_at(di: i64, dj: i64, heading: f64) -> u8 {
        let mut f = field();
        f.add((150 + di) as usize, (150 + dj) as usize, 250.0);
        sectors(&f, pose(150.5 / 128.0, 150.5 / 128.0, heading), ANTENNA)
    }

    /// The comparison shortcut gives exactly the angle's sector, including points on the
    /// edges (exactly ahead, at 45 degrees, sideways) and behind.
    #[test]
    fn the_fast_sector_test_agrees_with_the_angle() {
        let mut rng = crate::rng::Stream::new(3, 0, 0);
        for k in 0..200_000 {
            let heading = if k % 4 == 0 {
                (k % 16) as f64 * std::f64::consts::FRAC_PI_4
            } else {
                rng.uniform() * 7.0 - 0.5
            };
            let p = pose(0.3 + rng.uniform() * 0.01, 0.4, heading.to_degrees());
            let (dx, dy) = if k % 3 == 0 {
                let n = |r: &mut crate::rng::Stream| (r.uniform() * 9.0).floor() - 4.0;
                (n(&mut rng) * 0.005, n(&mut rng) * 0.005)
            } else {
                (rng.uniform() * 0.06 - 0.03, rng.uniform() * 0.06 - 0.03)
            };
            let point = (p.x + dx, p.y + dy);
            assert_eq!(
                super::sector_fast(p, p.theta.sin_cos(), point),
                sector_of(p, point),
                "heading {heading}, offset ({dx}, {dy})"
            );
        }
    }

    /// The window scanned cell by cell with the exact angle, as the sensor is defined.
    fn sectors_by_every_cell(f: &Field, p: Pose, window: Window) -> u8 {
        let (ci, cj) = f.cell_of(p.x, p.y);
        let mut mask = 0;
        for dj in window.from..=window.to {
            for di in window.from..=window.to {
                let (i, j) = (ci as i64 + di, cj as i64 + dj);
                let inside = i >= 0 && j >= 0 && i < f.nx as i64 && j < f.ny as i64;
                if (di, dj) == (0, 0) || !inside || f.get(i as usize, j as usize) <= 0.0 {
                    continue;
                }
                let centre = ((i as f64 + 0.5) / 128.0, (j as f64 + 0.5) / 128.0);
                if let Some(bit) = sector_of(p, centre) {
                    mask |= 1 << bit;
                }
            }
        }
        mask
    }

    /// Skipping the cells behind the robot and outside a row's non-zero span changes no
    /// mask: random sparse fields, poses anywhere (edges and corners included) and headings
    /// on and between the 45-degree lines, against the full scan.
    #[test]
    fn the_restricted_scan_equals_the_full_scan() {
        let mut rng = crate::rng::Stream::new(4, 0, 0);
        for k in 0..4000 {
            let mut f = field();
            let (x, y) = (rng.uniform() * 2.0, rng.uniform() * 2.0);
            let (ci, cj) = f.cell_of(x, y);
            for _ in 0..(k % 12) {
                let near = |c: usize, r: &mut crate::rng::Stream| {
                    (c as f64 + (r.uniform() * 13.0).floor() - 6.0).clamp(0.0, 255.0) as usize
                };
                let (i, j) = (near(ci, &mut rng), near(cj, &mut rng));
                f.add(i, j, 1.0);
            }
            let heading = if k % 3 == 0 {
                (k % 8) as f64 * 45.0
            } else {
                rng.uniform() * 720.0 - 360.0
            };
            let p = pose(x, y, heading);
            for window in [ANTENNA, Window { from: -30, to: 30 }] {
                assert_eq!(
                    sectors(&f, p, window),
                    sectors_by_every_cell(&f, p, window),
                    "pose ({x}, {y}, {heading} deg), window {window:?}"
                );
            }
        }
    }

    #[test]
    fn sectors_bin_by_floor_of_45_degrees() {
        assert_eq!(mask_with_drop_at(3, -2, 0.0), 0b0010, "-33.7 deg: bit 1");
        assert_eq!(mask_with_drop_at(3, -4, 0.0), 0b0001, "-53.1 deg: bit 0");
        assert_eq!(mask_with_drop_at(3, 2, 0.0), 0b0100, "33.7 deg: bit 2");
        assert_eq!(mask_with_drop_at(2, 3, 0.0), 0b1000, "56.3 deg: bit 3");
        assert_eq!(mask_with_drop_at(3, 0, 0.0), 0b0100, "0 deg is bit 2");
        assert_eq!(mask_with_drop_at(3, 3, 0.0), 0b1000, "45 deg is bit 3");
        assert_eq!(mask_with_drop_at(3, -3, 0.0), 0b0010, "-45 deg is bit 1");
    }

    #[test]
    fn only_the_front_half_plane_counts_and_exactly_sideways_is_none() {
        assert_eq!(mask_with_drop_at(-2, 1, 0.0), 0, "behind");
        assert_eq!(mask_with_drop_at(0, 3, 0.0), 0, "exactly +90 deg");
        assert_eq!(mask_with_drop_at(0, -3, 0.0), 0, "exactly -90 deg");
        // Turned to face +y, the same cell ahead-left is now ahead-right.
        assert_eq!(mask_with_drop_at(2, 3, 90.0), 0b0010);
    }

    #[test]
    fn the_window_runs_from_minus_5_to_4_and_skips_the_own_cell() {
        assert_eq!(mask_with_drop_at(0, 0, 0.0), 0, "own cell");
        assert_eq!(mask_with_drop_at(4, 0, 0.0), 0b0100, "+4 is in");
        assert_eq!(mask_with_drop_at(5, 0, 0.0), 0, "+5 is out");
        assert_eq!(mask_with_drop_at(4, 4, 0.0), 0b1000);
        assert_eq!(mask_with_drop_at(4, -5, 0.0), 0b0001, "-5 is in");
        assert_eq!(mask_with_drop_at(4, -6, 0.0), 0, "-6 is out");
        assert_eq!(mask_with_drop_at(4, 5, 0.0), 0, "+5 is out");
    }

    /// A wall 2.5 cm ahead of a robot (1 cm inflation, 1000 cells/m, window +-30 cells)
    /// is sensed in every sector; facing away, in none.
    #[test]
    fn the_wall_sensor_reads_the_inflated_raster_in_front() {
        use crate::backend::kilobot::raster::{Raster, WallBox};
        let wall = WallBox {
            centre: (1.025, 1.0),
            half: (0.0, 0.3),
            yaw: 0.0,
        };
        let r = Raster::new(2.0, 2.0, 1000.0, &[wall], 0.01);
        let window = Window { from: -30, to: 30 };
        // The window reaches 3 cm to each side, so the wall is seen from -63 to 63 degrees.
        assert_eq!(sectors(&r, pose(1.0, 1.0, 0.0), window), 0b1111, "ahead");
        assert_eq!(sectors(&r, pose(1.0, 1.0, 180.0), window), 0, "behind");
        assert_eq!(sectors(&r, pose(0.9, 1.0, 0.0), window), 0, "out of reach");
        // The wall runs across the window ahead: turned 60 degrees left, the right
        // sectors see it.
        assert_eq!(sectors(&r, pose(1.0, 1.0, 60.0), window) & 0b0011, 0b0011);
    }

    #[test]
    fn the_depot_direction_rounds_to_eighths_counter_clockwise() {
        let p = pose(1.0, 1.0, 0.0);
        assert_eq!(direction8(p, (2.0, 1.0)), 0);
        assert_eq!(direction8(p, (1.0, 2.0)), 2, "left");
        assert_eq!(direction8(p, (0.0, 1.0)), 4, "behind");
        assert_eq!(direction8(p, (1.0, 0.0)), 6, "right");
        // 22.4 degrees rounds to 0, 22.6 to 1; -22.6 to 7.
        let at = |deg: f64| {
            let a = f64::to_radians(deg);
            (1.0 + a.cos(), 1.0 + a.sin())
        };
        assert_eq!(direction8(p, at(22.4)), 0);
        assert_eq!(direction8(p, at(22.6)), 1);
        assert_eq!(direction8(p, at(-22.6)), 7);
        assert_eq!(
            direction8(pose(1.0, 1.0, 90.0), (2.0, 1.0)),
            6,
            "turned left, +x is right"
        );
    }

    #[test]
    fn the_message_priority_is_depot_wall_source_pheromone() {
        let s = Sensed {
            in_depot: true,
            in_source: true,
            wall: 0b0110,
            pheromone: 0b1000,
            best_quality: 10.0,
            area_quality: 4.0,
            depot_direction: 3,
            ..Sensed::default()
        };
        let m = |s: &Sensed| AlfMessage::by_priority(7, s);
        assert_eq!((m(&s).kind, m(&s).value), (MessageKind::Depot, 10));
        let s = Sensed {
            in_depot: false,
            ..s
        };
        assert_eq!((m(&s).kind, m(&s).value), (MessageKind::Wall, 0b0110));
        let s = Sensed { wall: 0, ..s };
        assert_eq!((m(&s).kind, m(&s).value), (MessageKind::Source, 4));
        let s = Sensed {
            in_source: false,
            ..s
        };
        assert_eq!((m(&s).kind, m(&s).value), (MessageKind::Pheromone, 0b1000));
    }

    #[test]
    fn messages_pack_into_24_bits_and_back() {
        let m = AlfMessage {
            id: 1023,
            depot_direction: 7,
            kind: MessageKind::Source,
            value: 15,
        };
        let w = m.pack();
        assert!(w < 1 << 24);
        assert_eq!(w & 0xf, 0, "the low four data bits are 0");
        assert_eq!(AlfMessage::unpack(w), m);
        assert_eq!((w >> 8) & 0b11, 0b10, "AA = 10 for a source");
    }
}
