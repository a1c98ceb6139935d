//! The findable points of a sparse [`super::grid::Grid`] copied into one contiguous list
//! per cell's 3 x 3 block, rebuilt with the grid, so that a listener tests its block's
//! candidates as one run of column entries, four at a time with bit masks: no loop over
//! the block's runs of cells (one to six, their lengths unpredictable), and 274
//! instructions per listener instead of 459 on the thesis's S = 50 (BENCHMARKS.md). Each
//! findable point is copied into the nine blocks around its cell: a few hundred copies
//! per step in the thesis's sparse swarms, about 100 instructions per agent-step.
//!
//! The order: the grid's scan (`Grid::scan_block`) lists a block row by row, rows y - 1,
//! y, y + 1 (wrapped), each row's cells by increasing number. A list is filled from the
//! grid's cells in increasing number, so it is in that order except in a torus's first
//! and last rows, whose blocks hold the wrapped row last (first row) or first (last row)
//! where the scan has it first or last: their bits are rotated into the scan's order, so
//! the k-th hit of the mask is the k-th point of the scan's list and a draw picks the same
//! point.
//!
//! May import: foundation (`rng`).

use crate::rng::Stream;

/// Column entries tested at once.
pub const LANES: usize = 4;

/// The most points a list may hold on this path (one bit each in a `u32`).
pub const MOST: usize = 32;

/// The near points of a block found by [`BlockLists::mask`]: bit k of `mask` is hit k in
/// the scan's order, column entry `base + (k + shift) mod len`.
#[derive(Default)]
pub struct Hits {
    pub mask: u32,
    base: u32,
    len: u32,
    shift: u32,
}

#[derive(Clone)]
pub struct BlockLists {
    width: f64,
    height: f64,
    torus: bool,
    r2: f64,
    /// Per grid cell, the blocks that hold its points: its nine neighbours' (the bin past
    /// a wall, so that every cell has nine and the copying loop a fixed length).
    targets: Vec<[u32; 9]>,
    /// Per block (then the bin), where its entries start; one more entry, the end.
    start: Vec<u32>,
    fill: Vec<u32>,
    /// Per block, the rotation into the scan's order (0 but in a torus's edge rows).
    shift: Vec<u32>,
    /// The blocks of a torus's first and last rows: the block, the cells of its wrapped
    /// row, and whether that row is stored last (first row) or first (last row).
    wrapped: Vec<(u32, [u32; 3], bool)>,
    /// The entries as columns (position, number), with at least `LANES` entries past the
    /// last list.
    xs: Vec<f64>,
    ys: Vec<f64>,
    ids: Vec<u32>,
}

impl BlockLists {
    /// The lists for an `nx` x `ny` grid over a `width` x `height` region, periodic if
    /// `torus`; `None` for a torus narrower than 3 cells (a block would list a cell twice).
    pub fn new(
        nx: usize,
        ny: usize,
        size: (f64, f64),
        torus: bool,
        radius: f64,
    ) -> Option<BlockLists> {
        if torus && (nx < 3 || ny < 3) || nx == 0 || ny == 0 {
            return None;
        }
        let cells = nx * ny;
        let bin = cells as u32;
        let wrap = |k: i64, n: usize| match torus {
            true => Some(k.rem_euclid(n as i64) as usize),
            false => (0..n as i64).contains(&k).then_some(k as usize),
        };
        let targets = (0..cells)
            .map(|c| {
                let mut t = [bin; 9];
                for (k, (dy, dx)) in (-1..=1)
                    .flat_map(|dy| (-1..=1).map(move |dx| (dy, dx)))
                    .enumerate()
                {
                    let x = wrap((c % nx) as i64 + dx, nx);
                    let y = wrap((c / nx) as i64 + dy, ny);
                    if let (Some(x), Some(y)) = (x, y) {
                        t[k] = (y * nx + x) as u32;
                    }
                }
                t
            })
            .collect();
        let mut wrapped = vec![];
        if torus {
            for x in 0..nx {
                let row = |y: usize| [x + nx - 1, x, x + 1].map(|k| (y * nx + k % nx) as u32);
                wrapped.push((x as u32, row(ny - 1), true));
                wrapped.push(((cells - nx + x) as u32, row(0), false));
            }
        }
        Some(BlockLists {
            width: size.0,
            height: size.1,
            torus,
            r2: radius * radius,
            targets,
            start: vec![0; cells + 2],
            fill: vec![],
            shift: vec![0; cells],
            wrapped,
            xs: vec![],
            ys: vec![],
            ids: vec![],
        })
    }

    /// Takes the grid's findable points in its order (by cell, then number: position and
    /// number), the cell of each point and the count of each cell: a counting sort of
    /// their copies into the blocks, then the rotations of the edge rows' blocks.
    pub fn rebuild(
        &mut self,
        sorted: &[(f64, f64, u32)],
        cell_of: impl Fn(u32) -> u32,
        count_of: impl Fn(u32) -> u32,
    ) {
        let start = &mut self.start;
        start.iter_mut().for_each(|s| *s = 0);
        for &(_, _, id) in sorted {
            for &b in &self.targets[cell_of(id) as usize] {
                start[b as usize + 1] += 1;
            }
        }
        let mut total = 0;
        for s in start.iter_mut() {
            total += *s;
            *s = total;
        }
        let columns = total as usize + LANES;
        if self.xs.len() < columns {
            self.xs.resize(columns, 0.0);
            self.ys.resize(columns, 0.0);
            self.ids.resize(columns, 0);
        }
        self.fill.clear();
        self.fill.extend_from_slice(start);
        // Columns and fill cut to lengths known equal, so that one bounds check serves
        // each copy's three writes.
        let n = self.xs.len().min(self.ys.len()).min(self.ids.len());
        let (xs, ys, ids) = (&mut self.xs[..n], &mut self.ys[..n], &mut self.ids[..n]);
        let fill = &mut self.fill[..];
        for &(x, y, id) in sorted {
            for &b in &self.targets[cell_of(id) as usize] {
                let Some(f) = fill.get_mut(b as usize) else {
                    continue;
                };
                let e = *f as usize;
                if e < n {
                    (xs[e], ys[e], ids[e]) = (x, y, id);
                }
                *f += 1;
            }
        }
        for &(b, row, last) in &self.wrapped {
            let n = self.start[b as usize + 1] - self.start[b as usize];
            let g: u32 = row.iter().map(|&c| count_of(c)).sum();
            // Stored last, listed first: hit 0 is entry n - g; stored first, listed last:
            // hit 0 is entry g.
            self.shift[b as usize] = if last { n - g } else { g };
        }
    }

    /// Into `hits`, the findable points within the radius of `p` (other than `me`,
    /// numbered `from` or above) in grid cell c's block, in the scan's order: `LANES`
    /// column entries tested at once, the entries past the list masked off, the bits
    /// rotated into the scan's order. False (having drawn nothing) when the list holds
    /// more than `MOST` points.
    // Inlined: its one caller runs it for every listener at every step.
    #[inline(always)]
    pub fn mask(&self, c: usize, p: (f64, f64), me: u32, from: u32, hits: &mut Hits) -> bool {
        let s = self.start[c] as usize;
        let n = self.start[c + 1] as usize - s;
        let columns = self.xs.len().min(self.ys.len()).min(self.ids.len());
        // (`s + n + LANES <= columns` holds by construction. Checked, as `lanes` relies
        // on it: the last group reads up to LANES - 1 entries past the list.)
        if n > MOST || s + n + LANES > columns {
            return false;
        }
        let mut bits = self.lanes(s, p, me, from) as u64;
        let mut k = LANES;
        while k < n {
            bits |= (self.lanes(s + k, p, me, from) as u64) << k;
            k += LANES;
        }
        let low = !(u64::MAX << n);
        let bits = bits & low;
        let shift = self.shift[c] as u64;
        // Rotate right by `shift` within n bits (`shift <= n <= MOST`).
        let bits = ((bits >> shift) | (bits << (n as u64 - shift))) & low;
        *hits = Hits {
            mask: bits as u32,
            base: s as u32,
            len: n as u32,
            shift: shift as u32,
        };
        true
    }

    /// Bit k set if column entry `s + k` (k < `LANES`) is within the radius of `p`, is not
    /// `me` and is numbered `from` or above: the four distances in two pairs of SSE2 lanes,
    /// with the same operations in the same order as [`super::grid::Grid::distance2`] (so
    /// the same bits), and no branch. The columns must hold entries `s..s + LANES`.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn lanes(&self, s: usize, p: (f64, f64), me: u32, from: u32) -> u32 {
        use std::arch::x86_64::*;
        debug_assert!(s + LANES <= self.xs.len().min(self.ys.len()).min(self.ids.len()));
        // SAFETY: SSE2 is part of x86-64's baseline, so its intrinsics can always run; the
        // loads read entries s..s + LANES, which the caller checked the columns hold.
        unsafe {
            let abs = _mm_set1_pd(f64::from_bits(!(1 << 63)));
            let torus = self.torus;
            let axis = |p: f64, column: &[f64], k: usize, len: f64| {
                let v = _mm_loadu_pd(column.as_ptr().add(s + k));
                let d = _mm_and_pd(_mm_sub_pd(_mm_set1_pd(p), v), abs);
                // min(len - d, d), as `distance2`'s fold (minpd returns its second operand
                // unless the first is smaller).
                if torus {
                    _mm_min_pd(_mm_sub_pd(_mm_set1_pd(len), d), d)
                } else {
                    d
                }
            };
            let near = |k: usize| {
                let dx = axis(p.0, &self.xs, k, self.width);
                let dy = axis(p.1, &self.ys, k, self.height);
                let d2 = _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
                _mm_movemask_pd(_mm_cmple_pd(d2, _mm_set1_pd(self.r2))) as u32
            };
            let within = near(0) | near(2) << 2;
            // Unsigned `id < from` as a signed comparison with the sign bits flipped.
            let flip = |v: u32| (v ^ 1 << 31) as i32;
            let ids = _mm_loadu_si128(self.ids.as_ptr().add(s).cast());
            let id = _mm_xor_si128(ids, _mm_set1_epi32(flip(0)));
            let below = _mm_cmplt_epi32(id, _mm_set1_epi32(flip(from)));
            let mine = _mm_cmpeq_epi32(ids, _mm_set1_epi32(me as i32));
            let out = _mm_movemask_ps(_mm_castsi128_ps(_mm_or_si128(below, mine))) as u32;
            within & !out
        }
    }

    /// The same bits as the x86-64 version, one entry at a time.
    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    fn lanes(&self, s: usize, p: (f64, f64), me: u32, from: u32) -> u32 {
        let mut bits = 0;
        for k in 0..LANES {
            let (x, y, id) = (self.xs[s + k], self.ys[s + k], self.ids[s + k]);
            let (mut dx, mut dy) = ((p.0 - x).abs(), (p.1 - y).abs());
            if self.torus {
                let fold = |d: f64, len: f64| if len - d < d { len - d } else { d };
                dx = fold(dx, self.width);
                dy = fold(dy, self.height);
            }
            let near = dx * dx + dy * dy <= self.r2;
            bits |= u32::from(near & (id != me) & (id >= from)) << k;
        }
        bits
    }

    /// A uniform choice among the hits: the draw of the grid's `pick` (`uniform() * n`,
    /// none for one hit), the hit of that rank found by tables instead of a loop over the
    /// bits before it (whose length no predictor guesses).
    #[inline(always)]
    pub fn pick(&self, hits: &Hits, rng: &mut Stream) -> Option<u32> {
        // Hits only among the first 8 entries (lists of up to 8, most of them): one byte.
        let k = if hits.mask < 0x100 {
            let bits = hits.mask as usize;
            let rank = draw_rank(POPCOUNT[bits] as u32, rng)?;
            SELECT[bits][rank as usize & 7] as u32
        } else {
            let byte = |r: usize| POPCOUNT[(hits.mask >> (8 * r)) as usize & 0xff] as u32;
            let c = [byte(0), byte(1), byte(2), byte(3)];
            let before = [0, c[0], c[0] + c[1], c[0] + c[1] + c[2]];
            let rank = draw_rank(before[3] + c[3], rng)?;
            let r = before[1..]
                .iter()
                .map(|&b| usize::from(rank >= b))
                .sum::<usize>();
            let bits = (hits.mask >> (8 * r)) as usize & 0xff;
            8 * r as u32 + SELECT[bits][(rank - before[r]) as usize & 7] as u32
        };
        let e = k + hits.shift;
        let e = if e >= hits.len { e - hits.len } else { e };
        self.ids.get((hits.base + e) as usize).copied()
    }
}

/// The rank of the hit drawn among n: the grid's `pick` draw (`uniform() * n`), none for
/// one hit, `None` for none.
#[inline(always)]
fn draw_rank(n: u32, rng: &mut Stream) -> Option<u32> {
    match n {
        0 => None,
        1 => Some(0),
        n => Some(((rng.uniform() * n as f64) as u32).min(n - 1)),
    }
}

/// Set bits per byte (x86-64's baseline has no popcnt instruction).
static POPCOUNT: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut b = 0;
    while b < 256 {
        t[b] = (b as u8).count_ones() as u8;
        b += 1;
    }
    t
};

/// Per byte, the position of its j-th set bit (j from 0; 0 past the last).
static SELECT: [[u8; 8]; 256] = {
    let mut t = [[0u8; 8]; 256];
    let mut b = 0;
    while b < 256 {
        let (mut k, mut j) = (0, 0);
        while k < 8 {
            if b >> k & 1 == 1 {
                t[b][j] = k as u8;
                j += 1;
            }
            k += 1;
        }
        b += 1;
    }
    t
};

#[cfg(test)]
mod tests {
    use super::{POPCOUNT, SELECT};

    #[test]
    fn tables_give_the_count_and_the_rank_of_set_bits() {
        for b in 0..256usize {
            assert_eq!(POPCOUNT[b] as u32, (b as u32).count_ones(), "{b:#b}");
            let set: Vec<u8> = (0..8).filter(|&k| b >> k & 1 == 1).collect();
            assert_eq!(&SELECT[b][..set.len()], &set[..], "{b:#b}");
        }
    }
}
