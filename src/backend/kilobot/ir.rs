//! Kilobot infrared messaging for one control step (thesis ch. 3, the ARGoS medium): every
//! robot that attempts to transmit succeeds with probability 1/(k+1), k being the number of
//! other attempting robots within range; a successful message reaches every robot strictly
//! within range with probability 1 - drop; a receiver keeps at most [`MAX_RX`] packets per
//! step, in sender order, and drops the rest.

use super::grid::Grid;
use crate::rng::Stream;

/// Packets a Kilobot can receive in one step (KILOBOT_MAX_RX).
pub const MAX_RX: usize = 4;

/// One control step's exchange and the buffers it reuses from step to step (a swarm's
/// exchange used to allocate a few vectors per robot every step).
#[derive(Default)]
pub struct Exchange {
    /// Whether each robot's transmission went out this step (it retries next step if not).
    sent: Vec<bool>,
    /// Senders whose messages each robot received: robot i's are
    /// `received[i * max_rx..][..received_len[i]]`, in sender order.
    received: Vec<u32>,
    received_len: Vec<u8>,
    max_rx: usize,
    /// Each transmitter's robots in range, in increasing index order: robot i's are
    /// `in_range[in_range_start[i]..in_range_start[i + 1]]` (empty for non-transmitters).
    in_range: Vec<u32>,
    in_range_start: Vec<u32>,
    scratch: Vec<u32>,
    grid: Option<Grid>,
}

impl Exchange {
    /// Whether robot i's transmission went out in the last [`Self::run`].
    pub fn sent(&self, i: usize) -> bool {
        self.sent[i]
    }

    /// The senders whose messages robot i received in the last [`Self::run`], in sender
    /// order, at most `max_rx`.
    pub fn inbox(&self, i: usize) -> &[u32] {
        &self.received[i * self.max_rx..][..self.received_len[i] as usize]
    }

    /// One step's exchange among robots at `origins`, of which `attempting` transmit.
    pub fn run(
        &mut self,
        origins: &[(f64, f64)],
        attempting: &[bool],
        range: f64,
        drop: f64,
        max_rx: usize,
        rng: &mut Stream,
    ) {
        let n = origins.len();
        assert!(
            max_rx <= usize::from(u8::MAX),
            "at most 255 packets per step"
        );
        self.max_rx = max_rx;
        self.sent.clear();
        self.sent.resize(n, false);
        self.received.clear();
        self.received.resize(n * max_rx, 0);
        self.received_len.clear();
        self.received_len.resize(n, 0);
        if range <= 0.0 {
            return;
        }
        let grid = self.grid.get_or_insert_with(Grid::empty);
        grid.rebuild(origins, range);
        // Only transmitters need their neighbours: to count competing transmitters, and as
        // the receivers of a successful message.
        self.in_range.clear();
        self.in_range_start.clear();
        self.in_range_start.push(0);
        for (i, &attempts) in attempting.iter().enumerate() {
            if attempts {
                grid.neighbours_into(origins, i, range, &mut self.scratch);
                self.in_range.extend_from_slice(&self.scratch);
            }
            self.in_range_start.push(self.in_range.len() as u32);
        }
        for i in (0..n).filter(|&i| attempting[i]) {
            let k = self
                .in_range(i)
                .iter()
                .filter(|&&j| attempting[j as usize])
                .count();
            self.sent[i] = rng.uniform() * (k as f64 + 1.0) < 1.0;
        }
        for sender in (0..n).filter(|&i| self.sent[i]) {
            let (a, b) = (
                self.in_range_start[sender] as usize,
                self.in_range_start[sender + 1] as usize,
            );
            for &r in &self.in_range[a..b] {
                let r = r as usize;
                if rng.uniform() >= drop && (self.received_len[r] as usize) < max_rx {
                    self.received[r * max_rx + self.received_len[r] as usize] = sender as u32;
                    self.received_len[r] += 1;
                }
            }
        }
    }

    fn in_range(&self, i: usize) -> &[u32] {
        &self.in_range[self.in_range_start[i] as usize..self.in_range_start[i + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The range the tests place robots against, m (the `ir_range` default, 10 cm).
    const RANGE: f64 = 0.1;

    /// One step's exchange at [`RANGE`] with at most [`MAX_RX`] packets, in fresh buffers.
    fn once(origins: &[(f64, f64)], attempting: &[bool], drop: f64, rng: &mut Stream) -> Exchange {
        let mut ex = Exchange::default();
        ex.run(origins, attempting, RANGE, drop, MAX_RX, rng);
        ex
    }

    #[test]
    fn two_robots_in_range_each_get_through_half_the_time() {
        let mut rng = Stream::new(11, 0, 0);
        let origins = [(0.0, 0.0), (0.05, 0.0)];
        let trials = 20_000;
        let sent = (0..trials)
            .filter(|_| once(&origins, &[true, true], 0.0, &mut rng).sent(0))
            .count();
        // Binomial(20000, 1/2): sd = 70.7; allow 4 sd.
        assert!((sent as f64 - 10_000.0).abs() < 283.0, "{sent}");
    }

    #[test]
    fn reception_is_strictly_within_range_and_limited_to_four() {
        let mut rng = Stream::new(12, 0, 0);
        // A receiver at the origin, eight senders at 9 cm around it, one exactly at 10 cm.
        let mut origins = vec![(0.0, 0.0)];
        for k in 0..8 {
            let a = k as f64 * std::f64::consts::TAU / 8.0;
            origins.push((0.09 * a.cos(), 0.09 * a.sin()));
        }
        origins.push((RANGE, 0.0));
        let mut attempting = vec![true; origins.len()];
        attempting[0] = false;
        for _ in 0..200 {
            let x = once(&origins, &attempting, 0.0, &mut rng);
            assert!(x.inbox(0).len() <= MAX_RX);
            assert!(
                !x.inbox(0).contains(&9),
                "a robot exactly at the range is not heard"
            );
        }
    }

    /// One exchange reused over steps of other swarm sizes and transmitters sends and
    /// delivers as a fresh one each step, drawing the same numbers.
    #[test]
    fn a_reused_exchange_matches_a_fresh_one() {
        let mut place = Stream::new(14, 0, 0);
        let (mut reused_rng, mut fresh_rng) = (Stream::new(15, 0, 0), Stream::new(15, 0, 0));
        let mut reused = Exchange::default();
        for n in [40, 3, 0, 60, 25] {
            let origins: Vec<(f64, f64)> = (0..n)
                .map(|_| (place.uniform() * 0.4, place.uniform() * 0.4))
                .collect();
            let attempting: Vec<bool> = (0..n).map(|_| place.uniform() < 0.6).collect();
            reused.run(&origins, &attempting, RANGE, 0.1, MAX_RX, &mut reused_rng);
            let fresh = once(&origins, &attempting, 0.1, &mut fresh_rng);
            for i in 0..n {
                assert_eq!(reused.sent(i), fresh.sent(i), "{n} robots, robot {i}");
                assert_eq!(reused.inbox(i), fresh.inbox(i), "{n} robots, robot {i}");
            }
            assert_eq!(reused_rng.uniform(), fresh_rng.uniform());
        }
    }

    #[test]
    fn dropped_messages_are_dropped_at_the_given_rate() {
        let mut rng = Stream::new(13, 0, 0);
        let origins = [(0.0, 0.0), (0.05, 0.0)];
        let trials = 20_000;
        let got = (0..trials)
            .filter(|_| {
                !once(&origins, &[true, false], 0.25, &mut rng)
                    .inbox(1)
                    .is_empty()
            })
            .count();
        // Binomial(20000, 0.75): sd = 61.2; allow 4 sd.
        assert!((got as f64 - 15_000.0).abs() < 245.0, "{got}");
    }
}
