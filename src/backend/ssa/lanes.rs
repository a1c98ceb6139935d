//! Small constant networks in four-wide lanes: the tables and the vector type of the
//! engine's lane event loop (`Engine::lane_events`).
//!
//! When every channel of a network is a constant packed entry (`scale * x_a * x_b`) and
//! there are at most [`MAX_CHANNELS`] of them, the engine keeps each channel's two factor
//! counts and its propensity in vectors of four lanes and recomputes every propensity
//! after each event (each member's change of every lane's factors is precomputed here),
//! instead of refreshing the channels that read a changed count one by one. Why: in the
//! direct method's refresh each new propensity goes through a chain of loads and stores
//! (the member's dependents, their entries, the counts, the old value), and the selection
//! then loads what was just stored; recomputing all of a small network's propensities in
//! registers costs fewer cycles than that chain (on CDCI's 28 channels, about a seventh of
//! an event; see BENCHMARKS.md). The selection stays the engine's scan of the running sum.
//! It is the same direct method, so the model is unchanged; the total is summed in
//! another order than the scalar loop's running total, so the draws differ from it.
//!
//! Layout: channel k sits in row `k / 4`, lane `k % 4`, so the rows stored one after the
//! other are the channels in order.
//!
//! The vector type has two implementations: AVX2 ([`Avx2`], chosen at run time where the
//! processor has it) and plain arrays ([`Plain`]). Every operation is one IEEE operation
//! per lane or a move, in the same order in both, so a run gives the same result bit for
//! bit whichever the processor has.
//!
//! May import: `network` (the packed entries and members the tables are built from).

use super::network::{Hot, Member};

/// The most channels the lane loop takes (eight rows of four lanes).
pub(crate) const MAX_CHANNELS: usize = 32;
/// The most members (ways of firing) it takes: the change tables hold `2 * rows` vectors per
/// member, so this bounds them at 128 KiB.
const MAX_MEMBERS: usize = 256;

/// Per-lane tables of a network the lane loop can run.
#[derive(Clone, Debug)]
pub(crate) struct LaneTables {
    /// `ceil(channels / 4)`: the vectors per quantity.
    pub rows: usize,
    pub channels: usize,
    /// Row r's scales; padding lanes have scale 0 and factors 1.
    pub scale: Vec<[f64; 4]>,
    /// Row r's first and second factor species (`species` itself is the constant 1).
    pub first: Vec<[u32; 4]>,
    pub second: Vec<[u32; 4]>,
    /// Member m's change of each lane's first and second factor: row r at `m * rows + r`.
    pub first_change: Vec<[f64; 4]>,
    pub second_change: Vec<[f64; 4]>,
    /// Channel k's members: `members[member_range[k].0 as usize..member_range[k].1 as usize]`.
    pub member_range: Vec<(u32, u32)>,
    /// Per member, what the loop needs when it fires, in one place.
    pub members: Vec<LaneMember>,
    /// The processor has AVX2 (checked once, when the network is compiled).
    pub avx2: bool,
}

/// A member as the lane loop reads it: its share of the channel and its count changes.
/// Why a table of its own: the engine's member and step tables hold more than the loop
/// needs (names, change ranges), so one member's choice and changes took several
/// dependent loads; here they are one small record.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LaneMember {
    /// Cumulative share of the channel's scale up to and including this member.
    pub cumulative: f64,
    /// The member's first two count changes (species, change), padded with `(0, 0)`.
    pub changes: [(u32, i64); 2],
    /// It changes more than two species: the loop then takes the engine's general update.
    pub more: bool,
}

impl LaneTables {
    /// Tables for channels whose packed entries are `hot` (one per channel, in channel
    /// order), or `None` when the network is not one the lane loop takes: a channel without
    /// a constant packed entry, more than [`MAX_CHANNELS`] channels or too many members.
    pub(crate) fn new(
        hot: &[Option<Hot>],
        members: &[Member],
        member_range: &[(usize, usize)],
        species: usize,
    ) -> Option<Self> {
        let channels = hot.len();
        debug_assert_eq!(member_range.len(), channels);
        let constant = hot.iter().all(|h| matches!(h, Some(h) if h.coef == 0));
        // (With no species there is no count to pad the member changes with.)
        let small = channels <= MAX_CHANNELS && members.len() <= MAX_MEMBERS;
        if channels == 0 || species == 0 || !small || !constant {
            return None;
        }
        let rows = channels.div_ceil(4);
        let one = species as u32;
        let mut t = LaneTables {
            rows,
            channels,
            scale: vec![[0.0; 4]; rows],
            first: vec![[one; 4]; rows],
            second: vec![[one; 4]; rows],
            first_change: vec![[0.0; 4]; members.len() * rows],
            second_change: vec![[0.0; 4]; members.len() * rows],
            member_range: member_range
                .iter()
                .map(|&(start, end)| (start as u32, end as u32))
                .collect(),
            members: members.iter().map(LaneMember::of).collect(),
            avx2: has_avx2(),
        };
        for (k, h) in hot.iter().enumerate() {
            let h = h.expect("checked above");
            let (r, l) = place(k);
            t.scale[r][l] = h.scale;
            t.first[r][l] = h.a;
            t.second[r][l] = h.b;
        }
        for (m, member) in members.iter().enumerate() {
            for &(s, d) in &member.delta {
                for (r, l) in (0..channels).map(place) {
                    if t.first[r][l] == s {
                        t.first_change[m * rows + r][l] += d as f64;
                    }
                    if t.second[r][l] == s {
                        t.second_change[m * rows + r][l] += d as f64;
                    }
                }
            }
        }
        Some(t)
    }
}

impl LaneMember {
    fn of(member: &Member) -> Self {
        let mut changes = [(0, 0); 2];
        for (slot, &change) in changes.iter_mut().zip(&member.delta) {
            *slot = change;
        }
        LaneMember {
            cumulative: member.cumulative,
            changes,
            more: member.delta.len() > 2,
        }
    }
}

/// Channel k's row and lane.
fn place(k: usize) -> (usize, usize) {
    (k / 4, k % 4)
}

#[cfg(target_arch = "x86_64")]
fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

#[cfg(not(target_arch = "x86_64"))]
fn has_avx2() -> bool {
    false
}

/// Four f64 lanes. Implementations must give the same bits for every operation.
pub(crate) trait Lanes: Copy {
    fn load(v: &[f64; 4]) -> Self;
    fn store(self, out: &mut [f64; 4]);
    fn add(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    /// The sum of the lanes, as `(v0 + v2) + (v1 + v3)`.
    fn sum(self) -> f64;
}

/// The portable implementation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plain([f64; 4]);

impl Lanes for Plain {
    #[inline(always)]
    fn load(v: &[f64; 4]) -> Self {
        Plain(*v)
    }
    #[inline(always)]
    fn store(self, out: &mut [f64; 4]) {
        *out = self.0;
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Plain([0, 1, 2, 3].map(|l| self.0[l] + o.0[l]))
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Plain([0, 1, 2, 3].map(|l| self.0[l] * o.0[l]))
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        let v = self.0;
        (v[0] + v[2]) + (v[1] + v[3])
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx2::Avx2;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::Lanes;
    use std::arch::x86_64::*;

    /// The AVX2 implementation. Its methods may only run where the processor has AVX2:
    /// the engine calls them from a function compiled for it, after checking
    /// [`super::LaneTables::avx2`].
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct Avx2(__m256d);

    // SAFETY (every method): AVX2 is present (see the type's doc); the loads and stores
    // are of whole `[f64; 4]`s, in their unaligned forms.
    impl Lanes for Avx2 {
        #[inline(always)]
        fn load(v: &[f64; 4]) -> Self {
            Avx2(unsafe { _mm256_loadu_pd(v.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, out: &mut [f64; 4]) {
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_add_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_mul_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn sum(self) -> f64 {
            unsafe {
                let halves = _mm_add_pd(
                    _mm256_castpd256_pd128(self.0),
                    _mm256_extractf128_pd(self.0, 1),
                );
                _mm_cvtsd_f64(_mm_add_sd(halves, _mm_unpackhi_pd(halves, halves)))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Lanes, Plain};

    /// Every operation of the AVX2 type gives the portable type's bits, on random values
    /// of the kind the loop sees (non-negative, of mixed magnitudes, some zero or huge).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_lanes_give_the_portable_bits() {
        use super::Avx2;
        use crate::rng::Stream;
        if !super::has_avx2() {
            return;
        }
        let mut rng = Stream::new(11, 0, 0);
        // No NaN: the loop never holds one, and which operand's payload a NaN sum carries
        // is the compiler's choice for the scalar form.
        let mut value = || match (rng.uniform() * 6.0) as u32 {
            0 => 0.0,
            1 => f64::MAX / 2.0,
            _ => rng.uniform() * 10f64.powi((rng.uniform() * 40.0) as i32 - 20),
        };
        let bits = |v: [f64; 4]| v.map(f64::to_bits);
        let out = |v: &dyn Fn(&mut [f64; 4])| {
            let mut o = [0.0; 4];
            v(&mut o);
            bits(o)
        };
        for _ in 0..20_000 {
            let a = [value(), value(), value(), value()];
            let b = [value(), value(), value(), value()];
            let (pa, pb) = (Plain::load(&a), Plain::load(&b));
            let (va, vb) = (Avx2::load(&a), Avx2::load(&b));
            assert_eq!(out(&|o| pa.add(pb).store(o)), out(&|o| va.add(vb).store(o)));
            assert_eq!(out(&|o| pa.mul(pb).store(o)), out(&|o| va.mul(vb).store(o)));
            assert_eq!(pa.sum().to_bits(), va.sum().to_bits());
        }
    }

    #[test]
    fn the_sum_adds_every_lane() {
        assert_eq!(Plain::load(&[1.0, 2.0, 4.0, 8.0]).sum(), 15.0);
    }
}
