//! The engine's event loop for networks with lane tables (see `ssa::lanes` for the method
//! and why): every propensity recomputed in four-wide vectors after each event and stored
//! in order for the selection scan.
//! May import: its parent (the engine), `ssa::lanes`.

use super::{Engine, positive_and_finite};
#[cfg(target_arch = "x86_64")]
use crate::backend::ssa::lanes::Avx2;
use crate::backend::ssa::lanes::{LaneTables, Lanes, Plain};
use crate::backend::ssa::program::EventStop;
use crate::ir::RunError;
use crate::rng::Stream;

/// The propensities in channel order, four per row (eight rows), then NaNs that stop the
/// scan (as in [`Engine::select`]); aligned so that a row's store is one vector store.
#[repr(align(32))]
struct Stored([f64; 36]);

impl Stored {
    fn row(&mut self, r: usize) -> &mut [f64; 4] {
        let (rows, _) = self.0.as_chunks_mut::<4>();
        &mut rows[r]
    }
}

impl Engine<'_> {
    /// Events inside the current window, by the lane loop. Returns true when the stop
    /// condition held.
    pub(super) fn window_lanes(
        &mut self,
        tables: &LaneTables,
        rng: &mut Stream,
    ) -> Result<bool, RunError> {
        // One copy of the loop per row count, so that its vectors are fixed-size arrays.
        macro_rules! by_rows {
            ($($rows:literal)*) => {
                match tables.rows {
                    $($rows => self.lanes_for::<$rows>(tables, rng),)*
                    _ => unreachable!("lane tables have 1 to 8 rows"),
                }
            };
        }
        by_rows!(1 2 3 4 5 6 7 8)
    }

    fn lanes_for<const R: usize>(
        &mut self,
        tables: &LaneTables,
        rng: &mut Stream,
    ) -> Result<bool, RunError> {
        #[cfg(target_arch = "x86_64")]
        if tables.avx2 {
            // SAFETY: the processor has AVX2 (checked when the tables were built).
            return unsafe { self.lanes_avx2::<R>(tables, rng) };
        }
        self.lane_events::<Plain, R>(tables, rng)
    }

    /// The loop compiled for AVX2. Safety: only where the processor has AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn lanes_avx2<const R: usize>(
        &mut self,
        tables: &LaneTables,
        rng: &mut Stream,
    ) -> Result<bool, RunError> {
        self.lane_events::<Avx2, R>(tables, rng)
    }

    #[inline(always)]
    fn lane_events<V: Lanes, const R: usize>(
        &mut self,
        tables: &LaneTables,
        rng: &mut Stream,
    ) -> Result<bool, RunError> {
        debug_assert_eq!(tables.rows, R);
        let net = self.net;
        let checks_stop = !matches!(net.stop, EventStop::Never);
        let gather = |species: &[u32; 4]| V::load(&species.map(|s| self.xf[s as usize]));
        let mut first: [V; R] = std::array::from_fn(|r| gather(&tables.first[r]));
        let mut second: [V; R] = std::array::from_fn(|r| gather(&tables.second[r]));
        let scale: [V; R] = std::array::from_fn(|r| V::load(&tables.scale[r]));
        let mut p: [V; R] = std::array::from_fn(|r| scale[r].mul(first[r].mul(second[r])));
        let mut stored = Stored([0.0; 36]);
        stored.0[32..].fill(f64::NAN);
        let out = loop {
            for (r, row) in p.iter().enumerate() {
                row.store(stored.row(r));
            }
            let total = row_sum(&p).sum();
            if !positive_and_finite(total) {
                if total.is_nan() || total == f64::INFINITY {
                    break Err(self.overflowed());
                }
                break Ok(false);
            }
            let t_next = self.t + rng.exponential() / total;
            if t_next >= self.window_end {
                break Ok(false);
            }
            self.t = t_next;
            let (j, rest) = select_stored(&stored, tables.channels, rng.uniform() * total);
            let a_j = stored.0[j];
            let m = self.member(j, || rest / a_j);
            if let Err(e) = self.change_counts::<false>(m) {
                break Err(e);
            }
            let changes = m * R;
            for r in 0..R {
                // SAFETY: `LaneTables::new` made `rows` rows of changes per member, and m is
                // a member index (from `member`).
                let (d1, d2) = unsafe {
                    (
                        tables.first_change.get_unchecked(changes + r),
                        tables.second_change.get_unchecked(changes + r),
                    )
                };
                first[r] = first[r].add(V::load(d1));
                second[r] = second[r].add(V::load(d2));
                p[r] = scale[r].mul(first[r].mul(second[r]));
            }
            if checks_stop && net.stop.holds(&self.x, self.t) {
                break Ok(true);
            }
        };
        self.leave_lanes(tables, &p);
        out
    }

    /// Hand the state back to the scalar form: the counts' float copies, every channel's
    /// propensity (the same bits as a fresh refresh: `scale * (x_a * x_b)`) and the total
    /// summed afresh.
    fn leave_lanes<V: Lanes, const R: usize>(&mut self, tables: &LaneTables, p: &[V; R]) {
        for (f, x) in self.xf.iter_mut().zip(&self.x) {
            *f = *x as f64;
        }
        let mut rows = [[0.0; 4]; R];
        for (row, v) in rows.iter_mut().zip(p) {
            v.store(row);
        }
        for k in 0..tables.channels {
            self.a[k] = rows[k / 4][k % 4];
        }
        self.resum();
    }
}

/// The rows added up as a tree (pairs of rows, then pairs of those), so the total waits
/// for about log2(R) additions rather than R - 1.
#[inline(always)]
fn row_sum<V: Lanes, const R: usize>(p: &[V; R]) -> V {
    let mut acc = *p;
    let mut width = R;
    while width > 1 {
        let half = width / 2;
        for r in 0..half {
            acc[r] = acc[r].add(acc[r + width - half]);
        }
        width -= half;
    }
    acc[0]
}

/// [`Engine::select`] over the stored rows (a copy of its scan: one function shared by
/// both measured 6 % slower here, so change both together): the channel whose running
/// sum first passes
/// `target`, and what is left of `target` within it. Rounding can leave `target` past
/// every sum (the scan then runs through the zero padding into the sentinel): the last
/// channel with a positive propensity is chosen.
#[inline(always)]
#[expect(
    clippy::neg_cmp_op_on_partial_ord,
    reason = "the scan stops on NaN, which `!(target >= next)` says and `target < next` does not"
)]
fn select_stored(stored: &Stored, channels: usize, target: f64) -> (usize, f64) {
    let mut i = 0;
    let mut below = 0.0;
    loop {
        // SAFETY: i only grows past an entry that is not NaN, and entries 32.. are NaN.
        let next = below + unsafe { *stored.0.get_unchecked(i) };
        if !(target >= next) {
            break;
        }
        below = next;
        i += 1;
    }
    // A channel of propensity 0 is never passed into (its sum equals the one before), so
    // below `channels` the scan stopped in a channel that can fire; past it, in the
    // padding or at the sentinel.
    if i < channels {
        return (i, target - below);
    }
    let last = (0..channels)
        .rev()
        .find(|&k| stored.0[k] > 0.0)
        .unwrap_or(0);
    (last, 0.0)
}
