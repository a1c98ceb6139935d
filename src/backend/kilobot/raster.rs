//! Wall boxes (`box at (x, y) size w by h yaw a`) and the wall raster the ARK's virtual
//! wall sensor reads (thesis ch. 6): a boolean grid over the arena where a cell is wall when
//! its centre lies within `inflation` of a box, of an internal `wall` or of the arena's own
//! walls (the thesis's simulated ARK marks every box inflated by 1 cm, at 900-1000 cells/m).
//! Indices of points outside the grid are clamped.

use super::world::{WALL_THICKNESS, Wall};

/// A static rectangular wall: centre, half sizes along its own axes, and yaw (radians,
/// counter-clockwise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallBox {
    pub centre: (f64, f64),
    pub half: (f64, f64),
    pub yaw: f64,
}

impl WallBox {
    /// The box a straight `wall` is (1 cm thick along its segment).
    pub fn of_wall(w: &Wall) -> WallBox {
        let (dx, dy) = (w.to.0 - w.from.0, w.to.1 - w.from.1);
        WallBox {
            centre: ((w.from.0 + w.to.0) / 2.0, (w.from.1 + w.to.1) / 2.0),
            half: (dx.hypot(dy) / 2.0, WALL_THICKNESS / 2.0),
            yaw: dy.atan2(dx),
        }
    }

    /// Distance from the point to the box (0 inside).
    pub fn distance_to(&self, p: (f64, f64)) -> f64 {
        BoxFrame::of(self).distance_to(p)
    }
}

/// A [`WallBox`] with its turn's cosine and sine worked out, for distance queries in a loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxFrame {
    centre: (f64, f64),
    half: (f64, f64),
    cos: f64,
    sin: f64,
}

impl BoxFrame {
    pub fn of(b: &WallBox) -> BoxFrame {
        let (sin, cos) = b.yaw.sin_cos();
        BoxFrame {
            centre: b.centre,
            half: b.half,
            cos,
            sin,
        }
    }

    /// Distance from the point to the box (0 inside).
    pub fn distance_to(&self, (x, y): (f64, f64)) -> f64 {
        let (dx, dy) = (x - self.centre.0, y - self.centre.1);
        let (lx, ly) = (
            self.cos * dx + self.sin * dy,
            -self.sin * dx + self.cos * dy,
        );
        let ex = (lx.abs() - self.half.0).max(0.0);
        let ey = (ly.abs() - self.half.1).max(0.0);
        ex.hypot(ey)
    }
}

/// The four boxes closing an arena [0, W] x [0, H] from outside (as `world` builds them).
pub fn arena_boxes(width: f64, height: f64) -> [WallBox; 4] {
    let t = WALL_THICKNESS;
    let b = |x, y, hx, hy| WallBox {
        centre: (x, y),
        half: (hx, hy),
        yaw: 0.0,
    };
    [
        b(width / 2.0, -t / 2.0, width / 2.0 + t, t / 2.0),
        b(width / 2.0, height + t / 2.0, width / 2.0 + t, t / 2.0),
        b(-t / 2.0, height / 2.0, t / 2.0, height / 2.0 + t),
        b(width + t / 2.0, height / 2.0, t / 2.0, height / 2.0 + t),
    ]
}

/// The largest number of cells of the wall raster (one byte each): 64 M, 64 MB per run.
pub const MAX_RASTER_CELLS: f64 = 64_000_000.0;

#[derive(Clone, Debug, PartialEq)]
pub struct Raster {
    pub cells_per_metre: f64,
    pub nx: usize,
    pub ny: usize,
    wall: Vec<bool>,
    /// Per block of [`BLOCK`] x [`BLOCK`] cells, whether it holds a wall cell: a sensor
    /// window away from walls is rejected in a few look-ups.
    blocks: Vec<bool>,
    bx: usize,
}

/// The side of a block of the raster's occupancy summary, cells.
const BLOCK: usize = 16;

impl Raster {
    /// The raster of `boxes` inflated by `inflation` over a `width` x `height` arena.
    pub fn new(
        width: f64,
        height: f64,
        cells_per_metre: f64,
        boxes: &[WallBox],
        inflation: f64,
    ) -> Raster {
        let nx = super::field::cells_along(width, cells_per_metre);
        let ny = super::field::cells_along(height, cells_per_metre);
        let mut r = Raster {
            cells_per_metre,
            nx,
            ny,
            wall: vec![false; nx * ny],
            blocks: vec![],
            bx: nx.div_ceil(BLOCK),
        };
        for b in boxes {
            r.mark(b, inflation);
        }
        r.blocks = vec![false; r.bx * ny.div_ceil(BLOCK)];
        for j in 0..ny {
            for i in (0..nx).filter(|&i| r.wall[j * nx + i]) {
                r.blocks[(j / BLOCK) * r.bx + i / BLOCK] = true;
            }
        }
        r
    }

    /// Whether a cell of columns `i` and rows `j` may be wall (from the blocks).
    pub fn any_in(&self, i: std::ops::Range<usize>, j: std::ops::Range<usize>) -> bool {
        if i.is_empty() || j.is_empty() {
            return false;
        }
        let cols = i.start / BLOCK..=(i.end - 1) / BLOCK;
        (j.start / BLOCK..=(j.end - 1) / BLOCK)
            .any(|bj| cols.clone().any(|bi| self.blocks[bj * self.bx + bi]))
    }

    /// Mark the cells whose centres lie within `inflation` of the box (only the cells of
    /// its axis-aligned bounding box are visited).
    fn mark(&mut self, b: &WallBox, inflation: f64) {
        let frame = BoxFrame::of(b);
        let (s, c) = (frame.sin, frame.cos);
        let reach_x = c.abs() * b.half.0 + s.abs() * b.half.1 + inflation;
        let reach_y = s.abs() * b.half.0 + c.abs() * b.half.1 + inflation;
        let h = 1.0 / self.cells_per_metre;
        let range = |centre: f64, reach: f64, n: usize| {
            let lo = ((centre - reach) / h).floor().max(0.0) as usize;
            let hi = (((centre + reach) / h).ceil().max(0.0) as usize).min(n);
            lo..hi
        };
        for j in range(b.centre.1, reach_y, self.ny) {
            for i in range(b.centre.0, reach_x, self.nx) {
                let centre = ((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
                if frame.distance_to(centre) <= inflation {
                    self.wall[j * self.nx + i] = true;
                }
            }
        }
    }

    pub fn is_wall(&self, i: usize, j: usize) -> bool {
        self.wall[j * self.nx + i]
    }

    /// The cell under point (x, y), clamped to the grid.
    pub fn cell_of(&self, x: f64, y: f64) -> (usize, usize) {
        let c = self.cells_per_metre;
        // Clamped first, then truncated: the floor of a value in [0, n - 1] without a libm
        // call (NaN clamps to NaN and casts to 0, as before).
        let clamp = |v: f64, n: usize| (v * c).clamp(0.0, (n - 1) as f64) as usize;
        (clamp(x, self.nx), clamp(y, self.ny))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 cm x 1 m box turned by 90 degrees lies along x; inflated by 1 cm it marks the
    /// cells within 3 cm of its centre line, and nothing 3.1 cm away.
    #[test]
    fn a_turned_box_is_rastered_with_its_inflation() {
        let b = WallBox {
            centre: (1.0, 1.0),
            half: (0.02, 0.5),
            yaw: std::f64::consts::FRAC_PI_2,
        };
        let r = Raster::new(2.0, 2.0, 1000.0, &[b], 0.01);
        let at = |x: f64, y: f64| {
            let (i, j) = r.cell_of(x, y);
            r.is_wall(i, j)
        };
        assert!(at(0.6, 1.0) && at(1.4, 1.029) && at(1.0, 0.9705));
        assert!(!at(1.0, 1.031) && !at(1.0, 0.969), "beyond the inflation");
        assert!(!at(1.515, 1.0), "beyond the end");
    }

    #[test]
    fn the_arena_walls_mark_its_edge() {
        let r = Raster::new(1.0, 1.0, 1000.0, &arena_boxes(1.0, 1.0), 0.01);
        assert!(r.is_wall(0, 500) && r.is_wall(999, 500) && r.is_wall(500, 9));
        assert!(!r.is_wall(500, 10) && !r.is_wall(500, 500));
    }
}
