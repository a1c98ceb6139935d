//! Seeded random streams. One stream per replicate, derived from (seed, condition key, replicate)
//! by SplitMix64 mixing, feeding a Xoshiro256++ generator: portable and stable across
//! platforms, and independent of how replicates are spread over threads. A `Stream` is a
//! `rand` generator (`TryRng` with no error, so `Rng`, and `SeedableRng`), so any `rand` or
//! `rand_distr` distribution samples from it; exponential and normal variates come from
//! rand_distr's ziggurats. The crate versions are pinned by Cargo.lock.
//! Foundation: imports no module of the crate.

use rand::rand_core::{Infallible, Rng, SeedableRng, TryRng};
use rand_xoshiro::Xoshiro256PlusPlus;

#[derive(Clone, Debug)]
pub struct Stream(Xoshiro256PlusPlus);

impl TryRng for Stream {
    type Error = Infallible;

    #[inline]
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok(self.0.next_u32())
    }

    #[inline]
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        Ok(self.0.next_u64())
    }

    #[inline]
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        self.0.fill_bytes(dst);
        Ok(())
    }
}

impl SeedableRng for Stream {
    type Seed = <Xoshiro256PlusPlus as SeedableRng>::Seed;

    fn from_seed(seed: Self::Seed) -> Stream {
        Stream(Xoshiro256PlusPlus::from_seed(seed))
    }

    /// Xoshiro's own expansion of a 64-bit seed (SplitMix64), which every stored result
    /// was drawn with.
    fn seed_from_u64(state: u64) -> Stream {
        Stream(Xoshiro256PlusPlus::seed_from_u64(state))
    }
}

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
        Stream::seed_from_u64(key)
    }

    /// Uniform in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Exponential with mean 1 (rand_distr's ziggurat sampler, several times faster than
    /// inverting a uniform with `ln`, and exact).
    #[inline]
    pub fn exponential(&mut self) -> f64 {
        use rand_distr::Distribution;
        rand_distr::Exp1.sample(self)
    }
}

impl Stream {
    /// Standard normal variate (rand_distr's ziggurat).
    #[inline]
    pub fn normal(&mut self) -> f64 {
        use rand_distr::Distribution;
        rand_distr::StandardNormal.sample(self)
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
