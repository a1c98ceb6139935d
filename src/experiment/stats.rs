//! Small statistics for summaries: Wilson score intervals for proportions, mean, standard
//! deviation and median.

/// 95 % Wilson score interval for k successes out of n.
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054_f64;
    let (n, p) = (n as f64, k as f64 / n as f64);
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / denom;
    // At k = 0 (k = n) the lower (upper) end is 0 (1) exactly; computed, it is a difference
    // of two equal numbers and comes out as rounding noise (2e-19).
    let lo = if k == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k as f64 == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    (lo, hi)
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moments {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    pub median: f64,
}

pub fn moments(values: &[f64]) -> Option<Moments> {
    if values.is_empty() {
        return None;
    }
    let n = values.len();
    // Equal values have that mean and no spread exactly (a sum divided back is not always).
    let mean = if values.iter().all(|v| *v == values[0]) {
        values[0]
    } else {
        values.iter().sum::<f64>() / n as f64
    };
    let var = if n > 1 {
        values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64
    } else {
        0.0
    };
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let median = if n % 2 == 1 {
        sorted[n / 2]
    } else {
        (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0
    };
    Some(Moments {
        n,
        mean,
        sd: var.sqrt(),
        median,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_a_published_value() {
        // 8 of 10: Wilson 95 % interval (0.490, 0.943).
        let (lo, hi) = wilson(8, 10);
        assert!(
            (lo - 0.4902).abs() < 1e-3 && (hi - 0.9433).abs() < 1e-3,
            "{lo} {hi}"
        );
    }

    #[test]
    fn the_ends_of_the_interval_at_no_and_all_successes_are_exact() {
        for n in [1, 3, 7, 10, 33, 100, 1000, 12345] {
            assert_eq!(wilson(0, n).0, 0.0, "n = {n}");
            assert_eq!(wilson(n, n).1, 1.0, "n = {n}");
        }
    }

    #[test]
    fn equal_values_have_their_value_as_mean_and_no_spread() {
        let m = moments(&[0.1; 7]).unwrap();
        assert_eq!((m.mean, m.sd, m.median), (0.1, 0.0, 0.1));
    }

    #[test]
    fn moments_of_a_small_sample() {
        let m = moments(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!((m.mean, m.median), (2.5, 2.5));
        assert!((m.sd - 1.290_994).abs() < 1e-6);
    }
}
