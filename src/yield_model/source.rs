//! One food source of the yield model: its distance, quality and the three fitted constants
//! of eqs 6.5-6.6, and what they predict for a given number of robots on its trail.

/// The Kilobot's straight-line speed v0 of eqs 6.4-6.6 (1 cm/s), in m/s.
pub const KILOBOT_SPEED: f64 = 0.01;

/// A source A_j of eqs 6.4-6.6.
#[derive(Clone, Debug, PartialEq)]
pub struct Source {
    /// The source's id (`j`), as the data name it.
    pub id: u32,
    /// Normalised quality q_j = Q_j / Q_max (eq 6.4).
    pub quality: f64,
    /// Source-depot distance d_j, in m.
    pub distance: f64,
    /// beta_j: the share of ideal straight-line shuttling the robots achieve (eq 6.5).
    pub beta: f64,
    /// T_0,j: the time scale of the congestion delay, in s (eq 6.6).
    pub t0: f64,
    /// kappa_j: how sharply the congestion delay grows (eq 6.6).
    pub kappa: f64,
    /// N_crit,j: the number of robots at which congestion becomes significant (eq 6.6).
    /// The thesis gives no value; only kappa_j / N_crit,j enters the model.
    pub n_crit: f64,
}

/// Whether the yield counts the congestion delay T_C (eq 6.6) or sets it to zero, as
/// Fig 6.9's collision-free condition does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Congestion {
    On,
    Off,
}

impl Source {
    /// T_C,j(N) of eq 6.6: the extra travel time, in s, with N robots on the trail.
    pub fn congestion_delay(&self, robots: f64) -> f64 {
        congestion_delay(self.t0, self.kappa / self.n_crit, robots)
    }

    /// d~_j of eq 6.4: the distance lengthened by the congestion delay, in m.
    pub fn effective_distance(&self, robots: f64, congestion: Congestion) -> f64 {
        match congestion {
            Congestion::On => self.distance + KILOBOT_SPEED * self.congestion_delay(robots),
            Congestion::Off => self.distance,
        }
    }

    /// Items per minute from this source with N robots on its trail (eq 6.5 divided by
    /// T2 - T1, with the foraging rate phi_j = v0 / (2 d~_j)).
    pub fn items_per_minute(&self, robots: f64) -> f64 {
        items_per_minute(
            self.beta,
            self.t0,
            self.kappa / self.n_crit,
            self.distance,
            robots,
        )
    }

    /// This source's term of the yield R (eq 6.4), in 1/m^2, with N robots on its trail.
    pub fn yield_term(&self, robots: f64, congestion: Congestion) -> f64 {
        if robots <= 0.0 {
            return 0.0;
        }
        let d = self.effective_distance(robots, congestion);
        self.quality * self.beta * robots / (d * d)
    }
}

/// Where items per minute peak: (robots on the trail, items per minute there); `None`
/// when they never do (no congestion: T_0 or kappa is zero).
pub fn peak(s: &Source) -> Option<(f64, f64)> {
    if s.t0 <= 0.0 || s.kappa <= 0.0 {
        return None;
    }
    // With x = kappa N / N_crit the slope of N / d~(N) is zero where
    // (x - 1) e^x + 1 = d / (v0 T_0); the left side increases from 0 for x > 0.
    let target = s.distance / (KILOBOT_SPEED * s.t0);
    let g = |x: f64| (x - 1.0) * x.exp() + 1.0 - target;
    let mut hi = 1.0;
    while g(hi) < 0.0 && hi < 700.0 {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    let robots = 0.5 * (lo + hi) * s.n_crit / s.kappa;
    Some((robots, s.items_per_minute(robots)))
}

/// T_0 (e^{k N} - 1), with k = kappa / N_crit. A zero T_0 means no delay even where
/// e^{k N} overflows (0 * inf would be NaN).
pub fn congestion_delay(t0: f64, kappa_per_ncrit: f64, robots: f64) -> f64 {
    if t0 == 0.0 {
        return 0.0;
    }
    t0 * (kappa_per_ncrit * robots).exp_m1()
}

/// Items per minute of eq 6.5 for the given constants (the fit's model function):
/// 60 beta N v0 / (2 [d + v0 T_C(N)]).
pub fn items_per_minute(
    beta: f64,
    t0: f64,
    kappa_per_ncrit: f64,
    distance: f64,
    robots: f64,
) -> f64 {
    let d = distance + KILOBOT_SPEED * congestion_delay(t0, kappa_per_ncrit, robots);
    60.0 * beta * robots * KILOBOT_SPEED / (2.0 * d)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row1_source1() -> Source {
        Source {
            id: 1,
            quality: 1.0,
            distance: 0.6,
            beta: 1.035,
            t0: 0.180,
            kappa: 1.483,
            n_crit: 100.0,
        }
    }

    /// The low-density slope 60 beta v0 / (2 d) of docs/yield.md (0.518 items per
    /// minute per robot for Table 6.1 row 1, source 1).
    #[test]
    fn the_low_density_slope_is_ideal_shuttling_times_beta() {
        let s = row1_source1();
        let slope = s.items_per_minute(1e-6) / 1e-6;
        assert!((slope - 0.5175).abs() < 1e-6, "{slope}");
    }

    /// By hand: N = 100, N_crit = 100, kappa = 1.483: T_C = 0.18 (e^1.483 - 1) = 0.61311 s,
    /// d~ = 0.6 + 0.0061311 m; the term is 1.035 * 100 / d~^2.
    #[test]
    fn the_yield_term_uses_the_congested_distance() {
        let s = row1_source1();
        let tc = 0.18 * (1.483f64.exp() - 1.0);
        assert!((s.congestion_delay(100.0) - tc).abs() < 1e-12);
        assert!((tc - 0.613_11).abs() < 1e-5, "{tc}");
        let d = 0.6 + 0.01 * tc;
        let want = 1.035 * 100.0 / (d * d);
        assert!((s.yield_term(100.0, Congestion::On) - want).abs() < 1e-9);
        let free = 1.035 * 100.0 / 0.36;
        assert!((s.yield_term(100.0, Congestion::Off) - free).abs() < 1e-9);
    }

    /// The peak is where the slope of items per minute changes sign.
    #[test]
    fn the_peak_is_a_maximum() {
        let s = row1_source1();
        let (n, y) = peak(&s).unwrap();
        assert!(y > s.items_per_minute(n - 0.01) && y > s.items_per_minute(n + 0.01));
        assert!(n > 100.0 && n < 1000.0, "{n}");
    }

    #[test]
    fn no_delay_time_scale_means_no_delay_even_when_the_exponential_overflows() {
        assert_eq!(congestion_delay(0.0, 10.0, 1e6), 0.0);
        assert_eq!(congestion_delay(0.5, 0.01, 0.0), 0.0);
    }
}
