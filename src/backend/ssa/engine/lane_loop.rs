//! The engine's event loop for networks with lane tables (see `ssa::lanes` for the method
//! and why): every propensity recomputed in four-wide vectors after each event and stored
//! in order for the selection scan.
//! May import: its parent (the engine), `ssa::lanes`.

use super::{Engine, pick_member, positive_and_finite};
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
        let mut stored = Stored([0.0; 36]);
        stored.0[32..].fill(f64::NAN);
        let mut draws = Draws::new(rng);
        // Whether the last event drew its exponential but not its uniform (it ended the
        // window): the generator is then handed back just past that exponential.
        let mut half_drawn = false;
        let out = loop {
            // The propensities are not carried from one event to the next: computed here
            // and stored at once, they need no registers of their own across the event
            // (the factors take 14 of the 16 for CDCI), where carried they were spilled and
            // copied.
            let p: [V; R] = std::array::from_fn(|r| scale[r].mul(first[r].mul(second[r])));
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
            let (exponential, uniform) = draws.take(rng);
            let t_next = self.t + exponential / total;
            if t_next >= self.window_end {
                half_drawn = true;
                break Ok(false);
            }
            self.t = t_next;
            let (j, rest) = select_stored(&stored, tables.channels, uniform * total);
            let a_j = stored.0[j];
            let m = lane_member(tables, j, || rest / a_j);
            if let Err(e) = self.lane_counts(tables, m) {
                break Err(e);
            }
            let changes = m * R;
            for r in 0..R {
                // SAFETY: `LaneTables::new` made `rows` rows of changes per member, and m is
                // a member index (from `lane_member`).
                let (d1, d2) = unsafe {
                    (
                        tables.first_change.get_unchecked(changes + r),
                        tables.second_change.get_unchecked(changes + r),
                    )
                };
                first[r] = first[r].add(V::load(d1));
                second[r] = second[r].add(V::load(d2));
            }
            if checks_stop && net.stop.holds(&self.x, self.t) {
                break Ok(true);
            }
        };
        draws.settle(rng, half_drawn);
        self.leave_lanes(tables, &scale, &first, &second);
        out
    }

    /// Member m fires: its count changes, from the lane table when it has at most two,
    /// else from the engine's step tables ([`Engine::change_counts`]); the checks and
    /// errors are [`Engine::apply_counts`]'s either way.
    #[inline(always)]
    fn lane_counts(&mut self, tables: &LaneTables, m: usize) -> Result<(), RunError> {
        // SAFETY: m is a member index (from `lane_member`) and `LaneTables::new` made one
        // entry per member.
        let member = unsafe { tables.members.get_unchecked(m) };
        if member.more {
            return self.change_counts::<false>(m).map(|_| ());
        }
        // SAFETY: the changes are the member's own (species of the network) or the
        // padding (0, 0), and the network has a species.
        unsafe { self.apply_counts::<false>(m, member.changes) }
    }

    /// Hand the state back to the scalar form: the counts' float copies, every channel's
    /// propensity (the same bits as a fresh refresh: `scale * (x_a * x_b)`) and the total
    /// summed afresh.
    fn leave_lanes<V: Lanes, const R: usize>(
        &mut self,
        tables: &LaneTables,
        scale: &[V; R],
        first: &[V; R],
        second: &[V; R],
    ) {
        for (f, x) in self.xf.iter_mut().zip(&self.x) {
            *f = *x as f64;
        }
        let mut rows = [[0.0; 4]; R];
        for (r, row) in rows.iter_mut().enumerate() {
            scale[r].mul(first[r].mul(second[r])).store(row);
        }
        for k in 0..tables.channels {
            self.a[k] = rows[k / 4][k % 4];
        }
        self.resum();
    }
}

/// Events drawn ahead in one batch.
const BATCH: usize = 32;

/// The loop's random numbers, drawn [`BATCH`] events ahead: each event's exponential and
/// uniform, in the order one event at a time would draw them. Why: the exponential's
/// ziggurat has a rare slow path that calls `exp` and `ln`, and a call inside the loop
/// made the compiler save and restore the vector registers around it on every event;
/// drawn here, the calls sit outside the loop's hot path. When the loop stops,
/// [`Draws::settle`] hands back the generator exactly where drawing event by event would
/// have left it (the unused draws are undone by replaying the used ones from the batch's
/// start), so the draws and everything after them are the same as without the batch.
struct Draws {
    pairs: [(f64, f64); BATCH],
    /// The pairs drawn in this batch (0 before the first): `pairs[..drawn]`.
    drawn: usize,
    /// The next unused pair; `drawn` when the batch is spent.
    next: usize,
    /// The generator as it was before this batch was drawn.
    start: Stream,
}

impl Draws {
    fn new(rng: &Stream) -> Self {
        Draws {
            pairs: [(0.0, 0.0); BATCH],
            drawn: 0,
            next: 0,
            start: rng.clone(),
        }
    }

    /// The next event's (exponential, uniform).
    #[inline(always)]
    fn take(&mut self, rng: &mut Stream) -> (f64, f64) {
        if self.next == self.drawn {
            self.refill(rng);
        }
        // SAFETY: next < drawn <= BATCH (refilled above when it was spent).
        let pair = unsafe { *self.pairs.get_unchecked(self.next) };
        self.next += 1;
        pair
    }

    #[cold]
    #[inline(never)]
    fn refill(&mut self, rng: &mut Stream) {
        self.start = rng.clone();
        for pair in &mut self.pairs {
            let exponential = rng.exponential();
            *pair = (exponential, rng.uniform());
        }
        self.drawn = BATCH;
        self.next = 0;
    }

    /// Put `rng` where event-by-event drawing would have left it: the pairs taken from
    /// this batch, the last of them without its uniform when `half_drawn`.
    fn settle(self, rng: &mut Stream, half_drawn: bool) {
        *rng = self.start;
        let whole = self.next - usize::from(half_drawn);
        for _ in 0..whole {
            rng.exponential();
            rng.uniform();
        }
        if half_drawn {
            rng.exponential();
        }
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

/// Which member of channel j fires, given `u` uniform in [0, 1) (computed only when the
/// channel has more than one): [`Engine::member`] over the lane table.
#[inline(always)]
fn lane_member(tables: &LaneTables, j: usize, u: impl FnOnce() -> f64) -> usize {
    // SAFETY: j < channels (from `select_stored`), and `LaneTables::new` copied the
    // network's member ranges, which `Network::new` checked (non-empty, within `members`).
    unsafe {
        let (start, end) = *tables.member_range.get_unchecked(j);
        pick_member(
            &tables.members,
            (start as usize, end as usize),
            |m| m.cumulative,
            u,
        )
    }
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

#[cfg(test)]
mod tests {
    use super::{BATCH, Draws};
    use crate::rng::Stream;

    /// Drawn in batches, the loop's numbers are the ones drawing event by event gives,
    /// and the generator is handed back where that drawing would have left it, however
    /// many events the loop ran and whether its last one drew only its exponential.
    #[test]
    fn batched_draws_are_the_event_by_event_draws_and_leave_the_generator_there() {
        for events in [0, 1, BATCH - 1, BATCH, BATCH + 1, 3 * BATCH + 5] {
            for half_drawn in [false, true] {
                if events == 0 && half_drawn {
                    continue;
                }
                let mut rng = Stream::new(3, 1, events as u64);
                let mut reference = rng.clone();
                let mut draws = Draws::new(&rng);
                for e in 0..events {
                    let (exponential, uniform) = draws.take(&mut rng);
                    assert_eq!(exponential.to_bits(), reference.exponential().to_bits());
                    if half_drawn && e + 1 == events {
                        break;
                    }
                    assert_eq!(uniform.to_bits(), reference.uniform().to_bits());
                }
                draws.settle(&mut rng, half_drawn);
                let next: Vec<u64> = (0..4).map(|_| rng.uniform().to_bits()).collect();
                let expected: Vec<u64> = (0..4).map(|_| reference.uniform().to_bits()).collect();
                assert_eq!(next, expected, "{events} events, half drawn: {half_drawn}");
            }
        }
    }
}
