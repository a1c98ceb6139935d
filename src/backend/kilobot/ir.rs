//! Kilobot infrared messaging for one control step (thesis ch. 3, the ARGoS medium): every
//! robot that attempts to transmit succeeds with probability 1/(k+1), k being the number of
//! other attempting robots within range; a successful message reaches every robot strictly
//! within range with probability 1 - drop; a receiver keeps at most [`MAX_RX`] packets per
//! step, in sender order, and drops the rest.

use super::grid::Grid;
use crate::rng::Stream;

/// Packets a Kilobot can receive in one step (KILOBOT_MAX_RX).
pub const MAX_RX: usize = 4;

pub struct Exchange {
    /// Whether each robot's transmission went out this step (it retries next step if not).
    pub sent: Vec<bool>,
    /// Senders whose messages each robot received, at most `max_rx`.
    pub inbox: Vec<Vec<u32>>,
}

pub fn exchange(
    origins: &[(f64, f64)],
    attempting: &[bool],
    range: f64,
    drop: f64,
    max_rx: usize,
    rng: &mut Stream,
) -> Exchange {
    let n = origins.len();
    let mut sent = vec![false; n];
    let mut inbox = vec![Vec::new(); n];
    if range <= 0.0 {
        return Exchange { sent, inbox };
    }
    let grid = Grid::new(origins, range);
    // Only transmitters need their neighbours: to count competing transmitters, and as
    // the receivers of a successful message.
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for i in (0..n).filter(|&i| attempting[i]) {
        grid.neighbours_into(origins, i, range, &mut neighbours[i]);
    }
    for i in (0..n).filter(|&i| attempting[i]) {
        let k = neighbours[i]
            .iter()
            .filter(|&&j| attempting[j as usize])
            .count();
        sent[i] = rng.uniform() * (k as f64 + 1.0) < 1.0;
    }
    for sender in (0..n).filter(|&i| sent[i]) {
        for &r in &neighbours[sender] {
            if rng.uniform() >= drop && inbox[r as usize].len() < max_rx {
                inbox[r as usize].push(sender as u32);
            }
        }
    }
    Exchange { sent, inbox }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The range the tests place robots against, m (the `ir_range` default, 10 cm).
    const RANGE: f64 = 0.1;

    #[test]
    fn two_robots_in_range_each_get_through_half_the_time() {
        let mut rng = Stream::new(11, 0, 0);
        let origins = [(0.0, 0.0), (0.05, 0.0)];
        let trials = 20_000;
        let sent = (0..trials)
            .filter(|_| exchange(&origins, &[true, true], RANGE, 0.0, MAX_RX, &mut rng).sent[0])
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
            let x = exchange(&origins, &attempting, RANGE, 0.0, MAX_RX, &mut rng);
            assert!(x.inbox[0].len() <= MAX_RX);
            assert!(
                !x.inbox[0].contains(&9),
                "a robot exactly at the range is not heard"
            );
        }
    }

    #[test]
    fn dropped_messages_are_dropped_at_the_given_rate() {
        let mut rng = Stream::new(13, 0, 0);
        let origins = [(0.0, 0.0), (0.05, 0.0)];
        let trials = 20_000;
        let got = (0..trials)
            .filter(|_| {
                !exchange(&origins, &[true, false], RANGE, 0.25, MAX_RX, &mut rng).inbox[1]
                    .is_empty()
            })
            .count();
        // Binomial(20000, 0.75): sd = 61.2; allow 4 sd.
        assert!((got as f64 - 15_000.0).abs() < 245.0, "{got}");
    }
}
