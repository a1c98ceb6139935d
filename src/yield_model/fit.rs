//! The fit of eq 6.5 (with eq 6.6) to one source's (robots on trail, items per minute)
//! pairs by nonlinear least squares: beta, T_0 and kappa for a given N_crit, their standard
//! errors from the Jacobian at the optimum (sigma^2 (J^T J)^-1) and R^2_GoF.
//!
//! The `levenberg-marquardt` crate minimises over theta = (beta, ln T_0, ln kappa): the
//! logarithms keep T_0 and kappa positive and put T_0 = 0.0004 s and 0.8 s (Table 6.1) on
//! one scale. It starts from a profile: for fixed kappa the model is linear in 1/beta and
//! T_0/beta after inverting y, so a grid over kappa with a weighted linear solve each finds
//! the basin without a user's guess.

use super::data::Pair;
use super::source::{KILOBOT_SPEED, congestion_delay};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{Dyn, OMatrix, OVector, U3, Vector3, storage::Owned};

/// Items per minute per robot of ideal shuttling at unit distance: 60 v0 / 2.
const SHUTTLE: f64 = 60.0 * KILOBOT_SPEED / 2.0;

/// The fit needs this many pairs (three parameters and a residual variance, with room).
pub const MIN_POINTS: usize = 5;
/// ... at this many different robot counts (a line and a bend need four).
pub const MIN_DISTINCT: usize = 4;
/// J^T J is taken as singular beyond this condition number of J (in theta).
const MAX_CONDITION: f64 = 1e10;

/// A fitted value and its standard error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    pub value: f64,
    pub se: f64,
}

/// One source's fit.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    pub beta: Estimate,
    /// T_0, in s.
    pub t0: Estimate,
    pub kappa: Estimate,
    /// The N_crit the fit was given (kappa is identified only relative to it).
    pub n_crit: f64,
    /// R^2_GoF = 1 - SSE / SST over the pairs.
    pub r2: f64,
    pub points: usize,
    /// The residual standard deviation sigma, in items per minute.
    pub sigma: f64,
}

impl Fit {
    /// kappa / N_crit, the combination eq 6.6 identifies, with its standard error.
    pub fn kappa_per_ncrit(&self) -> Estimate {
        Estimate {
            value: self.kappa.value / self.n_crit,
            se: self.kappa.se / self.n_crit,
        }
    }
}

/// Why a source could not be fitted.
#[derive(Clone, Debug, PartialEq)]
pub enum FitError {
    TooFewPoints {
        points: usize,
        distinct: usize,
    },
    /// Every pair has the same items per minute: nothing to explain, R^2 undefined.
    NoSpread,
    /// No robot count on the trail slows the collection: T_0 and kappa are not in the data.
    NoCongestion,
    NotIdentifiable {
        condition: f64,
    },
    NoConvergence(String),
}

impl FitError {
    pub fn message(&self) -> String {
        match self {
            FitError::TooFewPoints { points, distinct } => format!(
                "too few pairs ({points}, at {distinct} robot count(s)): the fit needs at least {MIN_POINTS} pairs at {MIN_DISTINCT} different counts"
            ),
            FitError::NoSpread => "every pair has the same items per minute".into(),
            FitError::NoCongestion => {
                "the data show no congestion: T_0 and kappa cannot be fitted".into()
            }
            FitError::NotIdentifiable { condition } => format!(
                "beta, T_0 and kappa are not identifiable from these data (the Jacobian's condition number is {condition:.1e})"
            ),
            FitError::NoConvergence(why) => {
                format!("the least-squares fit did not converge: {why}")
            }
        }
    }

    pub fn help(&self) -> &'static str {
        match self {
            FitError::TooFewPoints { .. } | FitError::NoSpread => {
                "pool runs of several swarm sizes so that the robot counts on the trail spread out"
            }
            FitError::NoCongestion | FitError::NotIdentifiable { .. } => {
                "items per minute must level off or fall at high robot counts: add runs with more robots on the trail (larger swarms)"
            }
            FitError::NoConvergence(_) => {
                "check the data for outliers and that --source-distance is this source's distance"
            }
        }
    }
}

/// Fit eq 6.5 to `pairs` of a source at `distance` (m) with the given N_crit.
pub fn fit(pairs: &[Pair], distance: f64, n_crit: f64) -> Result<Fit, FitError> {
    enough(pairs)?;
    let start = profile_start(pairs, distance, n_crit)?;
    let problem = Problem {
        pairs,
        distance,
        n_crit,
        theta: start,
    };
    let (done, report) = LevenbergMarquardt::new().minimize(problem);
    if !report.termination.was_successful() {
        return Err(FitError::NoConvergence(why(&report.termination)));
    }
    summarise(&done)
}

/// Why the minimiser stopped, for users.
fn why(t: &TerminationReason) -> String {
    match t {
        TerminationReason::LostPatience => "it stopped at its limit of evaluations".into(),
        TerminationReason::Numerical(_) | TerminationReason::User(_) => {
            "the model overflowed (exp(kappa N / N_crit) beyond floating point)".into()
        }
        other => format!("{other:?}"),
    }
}

fn enough(pairs: &[Pair]) -> Result<(), FitError> {
    let mut counts: Vec<f64> = pairs.iter().map(|p| p.robots).collect();
    counts.sort_by(f64::total_cmp);
    counts.dedup();
    if pairs.len() < MIN_POINTS || counts.len() < MIN_DISTINCT {
        return Err(FitError::TooFewPoints {
            points: pairs.len(),
            distinct: counts.len(),
        });
    }
    let first = pairs[0].items_per_minute;
    if pairs.iter().all(|p| p.items_per_minute == first) {
        return Err(FitError::NoSpread);
    }
    Ok(())
}

/// The least-squares problem in theta = (beta, ln T_0, ln kappa).
struct Problem<'a> {
    pairs: &'a [Pair],
    distance: f64,
    n_crit: f64,
    theta: Vector3<f64>,
}

impl Problem<'_> {
    fn beta(&self) -> f64 {
        self.theta[0]
    }
    fn t0(&self) -> f64 {
        self.theta[1].exp()
    }
    fn kappa(&self) -> f64 {
        self.theta[2].exp()
    }

    /// The model's items per minute at N robots and its gradient in theta.
    fn model(&self, robots: f64) -> (f64, [f64; 3]) {
        let k = self.kappa() / self.n_crit;
        let delay = congestion_delay(self.t0(), k, robots);
        let d = self.distance + KILOBOT_SPEED * delay;
        let per_beta = SHUTTLE * robots / d;
        let f = self.beta() * per_beta;
        // d f / d ln T_0 = -f v0 T_C / d~;  d f / d ln kappa = -f v0 T_0 kN e^{kN} / d~.
        let kn = k * robots;
        let grad = [
            per_beta,
            -f * KILOBOT_SPEED * delay / d,
            -f * KILOBOT_SPEED * self.t0() * kn * kn.exp() / d,
        ];
        (f, grad)
    }

    fn sse(&self) -> f64 {
        self.pairs
            .iter()
            .map(|p| (self.model(p.robots).0 - p.items_per_minute).powi(2))
            .sum()
    }
}

impl LeastSquaresProblem<f64, Dyn, U3> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, U3>;
    type ParameterStorage = Owned<f64, U3>;

    fn set_params(&mut self, theta: &Vector3<f64>) {
        self.theta = *theta;
    }

    fn params(&self) -> Vector3<f64> {
        self.theta
    }

    fn residuals(&self) -> Option<OVector<f64, Dyn>> {
        let r = self
            .pairs
            .iter()
            .map(|p| self.model(p.robots).0 - p.items_per_minute);
        finite(OVector::<f64, Dyn>::from_iterator(self.pairs.len(), r))
    }

    fn jacobian(&self) -> Option<OMatrix<f64, Dyn, U3>> {
        let rows = self.pairs.iter().flat_map(|p| self.model(p.robots).1);
        finite(OMatrix::<f64, Dyn, U3>::from_row_iterator(
            self.pairs.len(),
            rows,
        ))
    }
}

/// `None` (which stops the minimiser) when a value overflowed: e^{kappa N / N_crit} can.
fn finite<M: nalgebra::Dim, N: nalgebra::Dim, S: nalgebra::storage::Storage<f64, M, N>>(
    m: nalgebra::Matrix<f64, M, N, S>,
) -> Option<nalgebra::Matrix<f64, M, N, S>> {
    m.iter().all(|v| v.is_finite()).then_some(m)
}

/// Estimates, standard errors and R^2 at the optimum.
fn summarise(p: &Problem) -> Result<Fit, FitError> {
    let m = p.pairs.len();
    let sse = p.sse();
    let sigma2 = sse / (m - 3) as f64;
    let var = theta_variances(p, sigma2)?;
    let estimate = |value: f64, se: f64| Estimate { value, se };
    let (t0, kappa) = (p.t0(), p.kappa());
    Ok(Fit {
        beta: estimate(p.beta(), var[0].sqrt()),
        // Standard errors of ln T_0 and ln kappa, carried to T_0 and kappa by their
        // derivatives (exact for the linearised covariance).
        t0: estimate(t0, t0 * var[1].sqrt()),
        kappa: estimate(kappa, kappa * var[2].sqrt()),
        n_crit: p.n_crit,
        r2: 1.0 - sse / total_sum_of_squares(p.pairs),
        points: m,
        sigma: sigma2.sqrt(),
    })
}

/// The diagonal of sigma^2 (J^T J)^-1 in theta, from the SVD J = U S V^T: (J^T J)^-1 =
/// V S^-2 V^T, so entry i is sigma^2 sum_k V_ik^2 / s_k^2. A J too ill-conditioned to
/// trust that inverse means the parameters are not identifiable.
fn theta_variances(p: &Problem, sigma2: f64) -> Result<[f64; 3], FitError> {
    let overflow = || FitError::NoConvergence("the model overflowed at the optimum".into());
    let svd = p.jacobian().ok_or_else(overflow)?.svd(false, true);
    let s = &svd.singular_values;
    let condition = s.max() / s.min();
    if !condition.is_finite() || condition > MAX_CONDITION {
        return Err(FitError::NotIdentifiable { condition });
    }
    let v_t = svd.v_t.as_ref().ok_or_else(overflow)?;
    Ok([0, 1, 2].map(|i| sigma2 * (0..3).map(|k| (v_t[(k, i)] / s[k]).powi(2)).sum::<f64>()))
}

fn total_sum_of_squares(pairs: &[Pair]) -> f64 {
    let mean = pairs.iter().map(|q| q.items_per_minute).sum::<f64>() / pairs.len() as f64;
    pairs
        .iter()
        .map(|q| (q.items_per_minute - mean).powi(2))
        .sum()
}

/// A start in theta from the profile over kappa: for each kappa on a grid, the best beta
/// and T_0 >= 0 of the inverted model; the kappa whose start fits best.
fn profile_start(pairs: &[Pair], distance: f64, n_crit: f64) -> Result<Vector3<f64>, FitError> {
    let most = pairs.iter().map(|p| p.robots).fold(0.0, f64::max);
    let mut best: Option<(f64, Vector3<f64>)> = None;
    for step in 0..80 {
        // kappa N_max / N_crit from 0.01 to 30, log-spaced.
        let reach = 0.01 * 3000f64.powf(step as f64 / 79.0);
        let kappa = reach * n_crit / most;
        let Some((beta, t0)) = linear_start(pairs, distance, kappa / n_crit) else {
            continue;
        };
        let theta = Vector3::new(beta, t0.ln(), kappa.ln());
        let sse = Problem {
            pairs,
            distance,
            n_crit,
            theta,
        }
        .sse();
        if sse.is_finite() && best.is_none_or(|(b, _)| sse < b) {
            best = Some((sse, theta));
        }
    }
    best.map(|(_, theta)| theta).ok_or(FitError::NoCongestion)
}

/// For a fixed k = kappa / N_crit, eq 6.5 inverted is linear: 60 v0 N / (2 y) = a d + b v0
/// (e^{kN} - 1) with a = 1 / beta, b = T_0 / beta. Weighted least squares (weights making
/// the residuals those of y, to first order) gives (beta, T_0); `None` without a positive
/// T_0.
fn linear_start(pairs: &[Pair], distance: f64, k: f64) -> Option<(f64, f64)> {
    let (mut s_dd, mut s_du, mut s_uu, mut s_dz, mut s_uz) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for p in pairs
        .iter()
        .filter(|p| p.robots > 0.0 && p.items_per_minute > 0.0)
    {
        let z = SHUTTLE * p.robots / p.items_per_minute;
        let u = KILOBOT_SPEED * (k * p.robots).exp_m1();
        let w = (p.items_per_minute / z).powi(2);
        s_dd += w * distance * distance;
        s_du += w * distance * u;
        s_uu += w * u * u;
        s_dz += w * distance * z;
        s_uz += w * u * z;
    }
    let det = s_dd * s_uu - s_du * s_du;
    let a = (s_dz * s_uu - s_du * s_uz) / det;
    let b = (s_dd * s_uz - s_du * s_dz) / det;
    (a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite()).then(|| (1.0 / a, b / a))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::yield_model::source::items_per_minute;

    fn exact(beta: f64, t0: f64, kappa: f64, d: f64, n_crit: f64) -> Vec<Pair> {
        (1..=40)
            .map(|i| {
                let robots = 5.0 * i as f64;
                Pair {
                    robots,
                    items_per_minute: items_per_minute(beta, t0, kappa / n_crit, d, robots),
                }
            })
            .collect()
    }

    /// Exact data from Table 6.1 row 2 (both sources): the fit gives the parameters back
    /// and R^2 = 1.
    #[test]
    fn exact_data_are_recovered_with_r2_one() {
        for (beta, t0, kappa, d) in [
            (0.951, 0.0004, 3.692, 1.0),
            (1.091, 0.805, 0.991, 0.5),
            (1.035, 0.18, 1.483, 0.6),
        ] {
            let f = fit(&exact(beta, t0, kappa, d, 50.0), d, 50.0).unwrap();
            assert!((f.beta.value / beta - 1.0).abs() < 1e-6, "{f:?}");
            assert!((f.t0.value / t0 - 1.0).abs() < 1e-4, "{f:?}");
            assert!((f.kappa.value / kappa - 1.0).abs() < 1e-5, "{f:?}");
            assert!((f.r2 - 1.0).abs() < 1e-12, "{f:?}");
        }
    }

    /// Eq 6.5 plus normal noise (sd 0.5 items/min) at 5, 10, ..., 200 robots: one stream
    /// per repetition.
    fn noisy(rep: u64, truth: (f64, f64, f64), d: f64, n_crit: f64) -> Vec<Pair> {
        let mut stream = crate::rng::Stream::new(2019, 6, rep);
        exact(truth.0, truth.1, truth.2, d, n_crit)
            .into_iter()
            .map(|p| Pair {
                items_per_minute: (p.items_per_minute + 0.5 * stream.normal()).max(0.0),
                ..p
            })
            .collect()
    }

    /// Known parameters (Table 6.1 row 1, source 1; N_crit = 50 puts the peak at about
    /// 160 robots) are recovered from noisy data: each estimate within 3 SE of the truth,
    /// and over 300 repetitions the 95 % intervals cover the truth 95 % of the time
    /// (between 90 % and 98.7 %: beyond 4 binomial SDs of 95 %).
    #[test]
    fn noisy_data_recover_the_parameters_with_honest_standard_errors() {
        let truth = (1.035, 0.18, 1.483);
        let reps = 300;
        let mut covered = [0usize; 3];
        for rep in 0..reps {
            let f = fit(&noisy(rep, truth, 0.6, 50.0), 0.6, 50.0).unwrap();
            let z = [
                (f.beta.value - truth.0) / f.beta.se,
                (f.t0.value - truth.1) / f.t0.se,
                (f.kappa.value - truth.2) / f.kappa.se,
            ];
            if rep == 0 {
                assert!(z.iter().all(|z| z.abs() < 3.0), "{z:?} {f:?}");
                assert!(f.r2 > 0.99 && (f.sigma - 0.5).abs() < 0.15, "{f:?}");
            }
            for (c, z) in covered.iter_mut().zip(z) {
                *c += usize::from(z.abs() < 1.96);
            }
        }
        for c in covered {
            let share = c as f64 / reps as f64;
            assert!(
                (0.90..=0.987).contains(&share),
                "coverage {covered:?} of {reps}"
            );
        }
    }

    /// Arbitrary data (random counts, rates and distances, zeros, huge and tiny N_crit)
    /// give a fit with finite values and standard errors or an error: never a panic,
    /// never a NaN.
    #[test]
    fn arbitrary_data_fit_or_fail_cleanly() {
        for rep in 0..300 {
            let mut s = crate::rng::Stream::new(7, 6, rep);
            let n = 5 + (s.uniform() * 40.0) as usize;
            let scale = 10f64.powf(s.uniform() * 12.0 - 4.0);
            let pairs: Vec<Pair> = (0..n)
                .map(|_| Pair {
                    robots: (s.uniform() * 300.0).floor(),
                    items_per_minute: s.uniform() * scale,
                })
                .collect();
            let n_crit = 10f64.powf(s.uniform() * 20.0 - 10.0);
            if let Ok(f) = fit(&pairs, 0.01 + s.uniform() * 2.0, n_crit) {
                for e in [f.beta, f.t0, f.kappa] {
                    assert!(
                        e.value.is_finite() && e.se.is_finite() && e.se >= 0.0,
                        "{f:?}"
                    );
                }
                assert!(f.r2.is_finite() && f.r2 <= 1.0, "{f:?}");
            }
        }
    }

    #[test]
    fn a_straight_line_has_no_congestion_to_fit() {
        let pairs: Vec<Pair> = (1..=10)
            .map(|i| Pair {
                robots: i as f64,
                items_per_minute: 0.3 * i as f64,
            })
            .collect();
        let e = fit(&pairs, 1.0, 100.0).unwrap_err();
        assert!(
            matches!(e, FitError::NoCongestion | FitError::NotIdentifiable { .. }),
            "{e:?}"
        );
    }

    #[test]
    fn too_few_or_flat_data_are_refused() {
        let few = exact(1.0, 0.1, 1.0, 1.0, 10.0)[..4].to_vec();
        assert_eq!(
            fit(&few, 1.0, 10.0),
            Err(FitError::TooFewPoints {
                points: 4,
                distinct: 4
            })
        );
        let same = vec![
            Pair {
                robots: 3.0,
                items_per_minute: 1.0
            };
            10
        ];
        assert_eq!(
            fit(&same, 1.0, 10.0),
            Err(FitError::TooFewPoints {
                points: 10,
                distinct: 1
            })
        );
        let flat: Vec<Pair> = (0..6)
            .map(|i| Pair {
                robots: i as f64,
                items_per_minute: 2.0,
            })
            .collect();
        assert_eq!(fit(&flat, 1.0, 10.0), Err(FitError::NoSpread));
    }
}
