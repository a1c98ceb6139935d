//! Seeded random streams. One stream per replicate, derived from (seed, condition key, replicate)
//! by SplitMix64 mixing, feeding a Xoshiro256++ generator: portable and stable across
//! platforms, and independent of how replicates are spread over threads. Exponential
//! variates come from rand_distr's `Exp1`; the crate versions are pinned by Cargo.lock.

use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::{Rng, SeedableRng};

pub struct Stream(Xoshiro256PlusPlus);

/// SplitMix64's output function: a bijective, well-mixing map of 64-bit words.
pub fn mix(z: u64) -> u64 {
    splitmix(z)
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Stream {
    pub fn new(seed: u64, condition: u64, replicate: u64) -> Stream {
        let key = splitmix(splitmix(splitmix(seed) ^ condition) ^ replicate);
        Stream(Xoshiro256PlusPlus::seed_from_u64(key))
    }

    /// Uniform in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Exponential with mean 1 (rand_distr's ziggurat sampler, several times faster than
    /// inverting a uniform with `ln`, and exact).
    #[inline]
    pub fn exponential(&mut self) -> f64 {
        use rand_distr::Distribution;
        rand_distr::Exp1.sample(&mut self.0)
    }
}

impl Stream {
    /// Standard normal variate (rand_distr's ziggurat).
    #[inline]
    pub fn normal(&mut self) -> f64 {
        use rand_distr::Distribution;
        rand_distr::StandardNormal.sample(&mut self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::Stream;

    #[test]
    fn streams_differ_by_replicate_and_repeat_by_seed() {
        let a: Vec<f64> = (0..4)
            .map({
                let mut s = Stream::new(7, 0, 0);
                move |_| s.uniform()
            })
            .collect();
        let b: Vec<f64> = (0..4)
            .map({
                let mut s = Stream::new(7, 0, 0);
                move |_| s.uniform()
            })
            .collect();
        let mut c = Stream::new(7, 0, 1);
        assert_eq!(a, b);
        assert_ne!(a[0], c.uniform());
    }

    #[test]
    fn exponential_mean_is_one() {
        let mut s = Stream::new(1, 2, 3);
        let n = 200_000;
        let mean: f64 = (0..n).map(|_| s.exponential()).sum::<f64>() / n as f64;
        // sd of the mean is 1/sqrt(n) ~ 0.0022: allow 5 sd.
        assert!((mean - 1.0).abs() < 0.011, "{mean}");
    }
}
