//! Deciding an experiment's expectations over its runs (`swarm test`). Each (condition,
//! expectation) pair is one test with two one-sided p-values: `p_false`, the evidence that
//! the claim is false, and `p_true`, the evidence that it holds. Holm's step-down method
//! over all pairs first decides which fail (their `p_false`), then which of the rest pass
//! (their `p_true`), each family at level `alpha`; the others are inconclusive.
//!
//! - a share is tested exactly: k of n runs against the binomial at the claimed share
//!   (the one-sided tests whose inversion is the Clopper-Pearson interval);
//! - a mean is tested with Student's t (n - 1 degrees of freedom) on the runs' values;
//!   over hundreds of runs the t test is robust to the skewed times of decision models;
//! - `within lo +- d` is two one-sided tests (TOST): it passes when the mean (share) is
//!   shown above lo and below hi, and fails when it is shown outside either.
//!
//! May import: everything below `experiment`, and the experiment's own runs.

use super::stats::wilson;
use super::{Experiment, Results};
use crate::ir::RunResult;
use crate::ir::expect::{Bound, Expectation, Quantity};
use statrs::distribution::{Binomial, ContinuousCDF, DiscreteCDF, Normal, StudentsT};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Pass,
    Fail,
    Inconclusive,
}

/// One expectation in one condition, decided.
#[derive(Clone, Debug)]
pub struct Decision {
    pub condition: usize,
    pub expectation: Expectation,
    /// Runs the estimate is over.
    pub runs: usize,
    pub estimate: f64,
    /// A 95 % interval for the estimate (Wilson for shares, t for means).
    pub interval: (f64, f64),
    pub p_false: f64,
    pub p_true: f64,
    pub verdict: Verdict,
    /// For an inconclusive test: about how many runs would decide it, if the estimate
    /// stayed where it is (`None`: the estimate sits on the claimed bound).
    pub runs_needed: Option<u64>,
}

/// Decide every expectation of every condition at family level `alpha`.
pub fn decide(x: &Experiment, results: &Results, alpha: f64) -> Vec<Decision> {
    let mut rows = measure(x, results);
    conclude(&mut rows, alpha);
    rows
}

/// Every (condition, expectation) pair's estimate and p-values, still undecided: several
/// runs of one file (its `test` entries) are measured apart and concluded together.
pub fn measure(x: &Experiment, results: &Results) -> Vec<Decision> {
    x.conditions
        .iter()
        .zip(&results.runs)
        .flat_map(|(c, runs)| {
            let times_from = c.plan.times_from;
            c.plan
                .expectations
                .iter()
                .map(move |e| test(c.index, e, runs, times_from))
        })
        .collect()
}

/// Decide measured rows as one family at level `alpha` (Holm: failures first, then passes).
pub fn conclude(rows: &mut [Decision], alpha: f64) {
    holm(rows, alpha, |d| d.p_false, Verdict::Fail);
    holm(rows, alpha, |d| d.p_true, Verdict::Pass);
    let m = rows.len().max(1) as f64;
    for d in rows
        .iter_mut()
        .filter(|d| d.verdict == Verdict::Inconclusive)
    {
        d.runs_needed = runs_needed(d, alpha / m);
    }
}

/// Holm's step-down over the rows still inconclusive: sorted by `p`, the i-th smallest is
/// rejected while it is at most alpha / (m - i); rejected rows get `verdict`.
fn holm(rows: &mut [Decision], alpha: f64, p: impl Fn(&Decision) -> f64, verdict: Verdict) {
    let mut open: Vec<usize> = (0..rows.len())
        .filter(|&i| rows[i].verdict == Verdict::Inconclusive)
        .collect();
    open.sort_by(|&a, &b| p(&rows[a]).total_cmp(&p(&rows[b])));
    let m = open.len();
    for (i, &k) in open.iter().enumerate() {
        if p(&rows[k]) > alpha / (m - i) as f64 {
            break;
        }
        rows[k].verdict = verdict;
    }
}

fn test(condition: usize, e: &Expectation, runs: &[RunResult], times_from: f64) -> Decision {
    let row = match e.quantity {
        Quantity::Share(k) => share(
            runs.iter().filter(|r| r.outcome == k).count(),
            runs.len(),
            e.bound,
        ),
        _ => mean(&values(&e.quantity, runs, times_from), e.bound),
    };
    Decision {
        condition,
        expectation: e.clone(),
        verdict: Verdict::Inconclusive,
        runs_needed: None,
        ..row
    }
}

/// The per-run values a mean is over (runs that stopped before a sampling time have no
/// value there and are left out).
/// Each run's value of the quantity (a run stopped before a sampling time has none).
fn values(q: &Quantity, runs: &[RunResult], times_from: f64) -> Vec<f64> {
    runs.iter()
        .filter_map(|r| value(q, r, times_from))
        .collect()
}

fn value(q: &Quantity, r: &RunResult, times_from: f64) -> Option<f64> {
    match q {
        Quantity::DecisionTime => Some(r.stop_time - times_from),
        Quantity::Final(k) => Some(r.final_values[*k]),
        Quantity::Sampled { observable, sample } => {
            r.samples.get(*sample).map(|(_, v)| v[*observable])
        }
        Quantity::Difference(a, b) => Some(value(a, r, times_from)? - value(b, r, times_from)?),
        Quantity::Share(_) => unreachable!("shares count outcomes"),
    }
}

fn blank(runs: usize, estimate: f64, interval: (f64, f64)) -> Decision {
    Decision {
        condition: 0,
        expectation: Expectation {
            entry: 0,
            text: String::new(),
            quantity: Quantity::DecisionTime,
            bound: Bound::Within { lo: 0.0, hi: 0.0 },
            span: Default::default(),
        },
        runs,
        estimate,
        interval,
        p_false: 1.0,
        p_true: 1.0,
        verdict: Verdict::Inconclusive,
        runs_needed: None,
    }
}

/// k of n runs against a claimed share.
fn share(k: usize, n: usize, bound: Bound) -> Decision {
    let estimate = if n == 0 {
        f64::NAN
    } else {
        k as f64 / n as f64
    };
    let mut d = blank(n, estimate, wilson(k, n));
    if n == 0 {
        return d;
    }
    // P(X <= k) and P(X >= k) when the true share is p.
    let at_most = |p: f64| binomial(n, p).map_or(1.0, |b| b.cdf(k as u64));
    let at_least = |p: f64| match k {
        0 => 1.0,
        _ => binomial(n, p).map_or(1.0, |b| b.sf(k as u64 - 1)),
    };
    (d.p_false, d.p_true) = match bound {
        Bound::Above { value, .. } => (at_most(value), at_least(value)),
        Bound::Below { value, .. } => (at_least(value), at_most(value)),
        Bound::Within { lo, hi } => tost(at_most(lo), at_least(hi), at_least(lo), at_most(hi)),
    };
    d
}

fn binomial(n: usize, p: f64) -> Option<Binomial> {
    Binomial::new(p.clamp(0.0, 1.0), n as u64).ok()
}

/// Two one-sided tests for `lo <= x <= hi`: (p_false, p_true) from the evidence that x is
/// below lo, above hi, above lo and below hi. False needs either side (Bonferroni over
/// the two); true needs both (intersection-union: the larger p).
fn tost(below_lo: f64, above_hi: f64, above_lo: f64, below_hi: f64) -> (f64, f64) {
    (
        (2.0 * below_lo.min(above_hi)).min(1.0),
        above_lo.max(below_hi),
    )
}

/// A mean of per-run values against a claimed value.
fn mean(xs: &[f64], bound: Bound) -> Decision {
    let n = xs.len();
    let m = xs.iter().sum::<f64>() / n.max(1) as f64;
    if n < 2 {
        return blank(n, if n == 0 { f64::NAN } else { m }, (f64::NAN, f64::NAN));
    }
    let sd = (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    let se = sd / (n as f64).sqrt();
    let t = StudentsT::new(0.0, 1.0, (n - 1) as f64).expect("n >= 2 gives a valid t");
    let half = t.inverse_cdf(0.975) * se;
    let mut d = blank(n, m, (m - half, m + half));
    // P(T <= (m - v) / se) and its complement. With no spread (every run gave the same
    // value) t is undefined: the sign test's 2^-n takes its place, so two identical runs
    // decide nothing while seven decide at 0.01.
    let sign = 0.5f64.powi(n.min(2000) as i32);
    let below = |v: f64| match se > 0.0 {
        true => t.cdf((m - v) / se),
        false if m < v => sign,
        false => 1.0,
    };
    let above = |v: f64| match se > 0.0 {
        true => t.sf((m - v) / se),
        false if m > v => sign,
        false => 1.0,
    };
    // `below(v)` is the p-value for "the mean is >= v" against "it is < v".
    (d.p_false, d.p_true) = match bound {
        Bound::Above { value, .. } => (below(value), above(value)),
        Bound::Below { value, .. } => (above(value), below(value)),
        Bound::Within { lo, hi } => tost(below(lo), above(hi), above(lo), below(hi)),
    };
    d
}

/// Runs that would decide an inconclusive test at level `level`, by the normal
/// approximation: the estimate's distance to the nearest claimed bound must be z standard
/// errors.
fn runs_needed(d: &Decision, level: f64) -> Option<u64> {
    let distance = match d.expectation.bound {
        Bound::Above { value, .. } | Bound::Below { value, .. } => (d.estimate - value).abs(),
        Bound::Within { lo, hi } => (d.estimate - lo).abs().min((d.estimate - hi).abs()),
    };
    let spread = match d.expectation.quantity {
        Quantity::Share(_) => (d.estimate * (1.0 - d.estimate))
            .max(1.0 / d.runs.max(1) as f64)
            .sqrt(),
        _ => (d.interval.1 - d.interval.0) / 3.92 * (d.runs as f64).sqrt(),
    };
    if distance.is_nan() || distance <= 0.0 || !spread.is_finite() {
        return None;
    }
    let z = Normal::standard().inverse_cdf(1.0 - level);
    Some(
        ((z * spread / distance).powi(2))
            .ceil()
            .max(d.runs as f64 + 1.0) as u64,
    )
}

/// One row per decided (condition, expectation) of one run.
pub fn render_rows(x: &Experiment, decisions: &[Decision]) -> String {
    use crate::diagnostic::format_number as num;
    use std::fmt::Write as _;
    let mut out = String::new();
    let label = |d: &Decision| {
        let c = &x.conditions[d.condition];
        let v: Vec<String> = c
            .swept
            .iter()
            .map(|(n, v)| format!("{n} = {}", num(*v)))
            .collect();
        if v.is_empty() {
            "all runs".to_string()
        } else {
            v.join(", ")
        }
    };
    let claim_width = decisions
        .iter()
        .map(|d| d.expectation.text.len())
        .max()
        .unwrap_or(0);
    let label_width = decisions.iter().map(|d| label(d).len()).max().unwrap_or(0);
    for d in decisions {
        let label = label(d);
        let verdict = match d.verdict {
            Verdict::Pass => "pass".to_string(),
            Verdict::Fail => "FAIL".to_string(),
            Verdict::Inconclusive => match d.runs_needed {
                _ if d.runs < 2 && !matches!(d.expectation.quantity, Quantity::Share(_)) => {
                    "inconclusive (a mean needs at least 2 runs)".to_string()
                }
                Some(n) => format!("inconclusive (about {n} runs would decide)"),
                None => "inconclusive (the estimate is on the claimed bound)".to_string(),
            },
        };
        let interval = match d.interval.0.is_finite() && d.interval.1.is_finite() {
            true => format!("[{}, {}]", num(d.interval.0), num(d.interval.1)),
            false => "[no interval]".to_string(),
        };
        let estimate = match d.estimate.is_finite() {
            true => num(d.estimate),
            false => "-".to_string(),
        };
        let _ = writeln!(
            out,
            "  {:<claim_width$}  {label:<label_width$}  {estimate:>8} {interval} of {} runs, p {}  {verdict}",
            d.expectation.text,
            d.runs,
            p_value(d),
        );
    }
    out
}

/// The `expect` entries (numbered from 1) that no condition of the runs made tested:
/// skipped where `--set` pinned their conditions away, else a failure (a mistaken `when`,
/// or a `test` entry missing for them).
pub fn render_uncovered(entries: &[usize], pinned: bool, test_runs: bool) -> String {
    let mut out = String::new();
    for entry in entries {
        let line = match (pinned, test_runs) {
            (true, _) => format!(
                "  expectation {} holds in no condition left by --set  skipped\n",
                entry + 1
            ),
            (false, true) => format!(
                "  expectation {} holds in no condition of the file's test runs  FAIL\n",
                entry + 1
            ),
            (false, false) => format!(
                "  expectation {} holds in no condition of the sweep  FAIL\n",
                entry + 1
            ),
        };
        out += &line;
    }
    out
}

/// The p-value behind the verdict (for an inconclusive test, the smaller of the two).
fn p_value(d: &Decision) -> String {
    let p = match d.verdict {
        Verdict::Pass => d.p_true,
        Verdict::Fail => d.p_false,
        Verdict::Inconclusive => d.p_true.min(d.p_false),
    };
    if p < 1e-4 {
        "< 0.0001".into()
    } else {
        format!("= {p:.4}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn claim(quantity: Quantity, bound: Bound) -> Expectation {
        Expectation {
            entry: 0,
            text: "t".into(),
            quantity,
            bound,
            span: Default::default(),
        }
    }

    #[test]
    fn a_share_far_above_the_claim_passes_and_far_below_fails() {
        let high = share(
            980,
            1000,
            Bound::Above {
                value: 0.95,
                strict: false,
            },
        );
        assert!(high.p_true < 1e-4 && high.p_false > 0.99, "{high:?}");
        let low = share(
            900,
            1000,
            Bound::Above {
                value: 0.95,
                strict: false,
            },
        );
        assert!(low.p_false < 1e-6 && low.p_true > 0.99, "{low:?}");
    }

    /// The exact binomial tail: P(X <= 2 | n = 10, p = 0.5) = 56 / 1024.
    #[test]
    fn the_share_test_is_the_exact_binomial_tail() {
        let d = share(
            2,
            10,
            Bound::Above {
                value: 0.5,
                strict: false,
            },
        );
        assert!((d.p_false - 56.0 / 1024.0).abs() < 1e-12, "{}", d.p_false);
    }

    #[test]
    fn a_mean_inside_a_tolerance_passes_and_one_outside_fails() {
        let xs: Vec<f64> = (0..400)
            .map(|i| 5.0 + ((i % 7) as f64 - 3.0) * 0.01)
            .collect();
        let inside = mean(&xs, Bound::Within { lo: 4.9, hi: 5.1 });
        assert!(inside.p_true < 1e-6, "{inside:?}");
        let outside = mean(&xs, Bound::Within { lo: 5.2, hi: 5.4 });
        assert!(
            outside.p_false < 1e-6 && outside.p_true > 0.99,
            "{outside:?}"
        );
    }

    /// Identical runs: the sign test, not an exact verdict from two runs.
    #[test]
    fn a_mean_without_spread_needs_enough_runs() {
        let claim = Bound::Above {
            value: 1.0,
            strict: false,
        };
        let two = mean(&[2.0, 2.0], claim);
        assert_eq!(two.p_true, 0.25, "{two:?}");
        let ten = mean(&[2.0; 10], claim);
        assert_eq!(ten.p_true, 0.5f64.powi(10));
        assert_eq!(ten.p_false, 1.0);
        let below = mean(&[0.5; 10], claim);
        assert_eq!(below.p_false, 0.5f64.powi(10));
    }

    #[test]
    fn holm_decides_only_what_the_family_level_allows() {
        let mut rows: Vec<Decision> = [0.001, 0.02, 0.03]
            .iter()
            .map(|&p| Decision {
                p_false: p,
                expectation: claim(
                    Quantity::DecisionTime,
                    Bound::Above {
                        value: 0.0,
                        strict: false,
                    },
                ),
                ..blank(10, 0.0, (0.0, 0.0))
            })
            .collect();
        // alpha 0.05: 0.001 <= 0.05/3, 0.02 <= 0.05/2, 0.03 <= 0.05/1: all rejected.
        holm(&mut rows, 0.05, |d| d.p_false, Verdict::Fail);
        assert!(rows.iter().all(|d| d.verdict == Verdict::Fail));
        for d in &mut rows {
            d.verdict = Verdict::Inconclusive;
        }
        // alpha 0.03: 0.001 <= 0.01, then 0.02 > 0.015 stops.
        holm(&mut rows, 0.03, |d| d.p_false, Verdict::Fail);
        let failed: Vec<bool> = rows.iter().map(|d| d.verdict == Verdict::Fail).collect();
        assert_eq!(failed, [true, false, false]);
    }
}
