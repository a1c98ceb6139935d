//! Statistical snapshots: a run's distributions per condition (outcome counts; mean, sd and
//! quantiles of the outcome time and of every observable at the stop), kept as a
//! reviewable text file, and the two-sample comparison of a new run against one. A change
//! of random streams leaves the distributions alone and passes; a change of the model's
//! distribution fails, naming the condition and the quantity.
//!
//! Comparisons: an outcome's count by Fisher's exact test (two-sided, the sum of the
//! hypergeometric probabilities no larger than the observed one); a mean by Welch's t
//! test; Holm's step-down over every comparison of the file at family level alpha.
//!
//! May import: everything below `experiment`, and the experiment's own runs.

use super::stats::{Moments, moments};
use super::summary::outcome_names;
use super::{Experiment, Results};
use crate::diagnostic::format_number as num;
use crate::ir::expect::DECISION_TIME;
use statrs::distribution::{ContinuousCDF, Discrete, Hypergeometric, StudentsT};
use std::fmt::Write as _;

/// What a snapshot keeps of one condition.
#[derive(Clone, Debug, PartialEq)]
pub struct ConditionStats {
    /// `strategy = 0, n = 3` (or `all runs`): how conditions are matched.
    pub label: String,
    pub runs: usize,
    pub outcomes: Vec<(String, usize)>,
    /// (quantity, n, mean, sd, 10 %, 50 %, 90 % quantiles).
    pub quantities: Vec<QuantityStats>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct QuantityStats {
    pub name: String,
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    pub quantiles: [f64; 3],
}

#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub scenario: String,
    pub version: String,
    pub seed: u64,
    /// Parameters pinned with `--set` (name, value in base units): a rerun pins them too.
    pub pinned: Vec<(String, f64)>,
    pub conditions: Vec<ConditionStats>,
}

/// The distributions of a finished run.
pub fn take(scenario: &str, x: &Experiment, r: &Results) -> Snapshot {
    let conditions = x
        .conditions
        .iter()
        .zip(&r.runs)
        .map(|(c, runs)| {
            let names = outcome_names(c);
            let outcomes = names
                .iter()
                .enumerate()
                .map(|(k, n)| (n.clone(), runs.iter().filter(|r| r.outcome == k).count()))
                .collect();
            let times: Vec<f64> = runs
                .iter()
                .map(|r| r.stop_time - c.plan.times_from)
                .collect();
            let mut quantities = vec![quantity(DECISION_TIME, &times)];
            for (k, (name, _)) in c.plan.observables.iter().enumerate() {
                let v: Vec<f64> = runs.iter().map(|r| r.final_values[k]).collect();
                quantities.push(quantity(name, &v));
            }
            ConditionStats {
                label: label(&c.swept),
                runs: runs.len(),
                outcomes,
                quantities: quantities.into_iter().flatten().collect(),
            }
        })
        .collect();
    Snapshot {
        scenario: scenario.to_string(),
        version: env!("CARGO_PKG_VERSION").to_string(),
        seed: x.settings.seed,
        pinned: x.pinned.clone(),
        conditions,
    }
}

fn label(swept: &[(String, f64)]) -> String {
    if swept.is_empty() {
        return "all runs".into();
    }
    let v: Vec<String> = swept
        .iter()
        .map(|(n, v)| format!("{n} = {}", num(*v)))
        .collect();
    v.join(", ")
}

/// Finite values only: a NaN observable (e.g. an MSD a back-end does not fill) is not a
/// distribution to compare.
fn quantity(name: &str, values: &[f64]) -> Option<QuantityStats> {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let Moments { n, mean, sd, .. } = moments(&finite)?;
    let mut sorted = finite;
    sorted.sort_by(f64::total_cmp);
    let q = |p: f64| sorted[((p * (n - 1) as f64).round() as usize).min(n - 1)];
    Some(QuantityStats {
        name: name.to_string(),
        n,
        mean,
        sd,
        quantiles: [q(0.1), q(0.5), q(0.9)],
    })
}

/// Full precision where a comparison reads the number back; quantiles are for review.
fn exact(v: f64) -> String {
    format!("{v:?}")
}

impl Snapshot {
    pub fn to_text(&self) -> String {
        let mut out = format!(
            "# swarmlang statistical snapshot of {}\n# compare a new run with `swarm test --snapshot`; rewrite with `--update`\nversion {}\nseed {}\n",
            self.scenario, self.version, self.seed
        );
        for (name, v) in &self.pinned {
            let _ = writeln!(out, "set {name} {}", exact(*v));
        }
        for c in &self.conditions {
            let _ = writeln!(out, "\ncondition {}\nruns {}", c.label, c.runs);
            for (name, count) in &c.outcomes {
                let _ = writeln!(out, "outcome {name} {count}");
            }
            for q in &c.quantities {
                let _ = writeln!(
                    out,
                    "mean {} n {} mean {} sd {} q10 {} q50 {} q90 {}",
                    q.name,
                    q.n,
                    exact(q.mean),
                    exact(q.sd),
                    num(q.quantiles[0]),
                    num(q.quantiles[1]),
                    num(q.quantiles[2])
                );
            }
        }
        out
    }

    /// Read a snapshot back; the error names the line.
    pub fn parse(text: &str) -> Result<Snapshot, String> {
        let mut s = Snapshot {
            scenario: String::new(),
            version: String::new(),
            seed: 0,
            pinned: vec![],
            conditions: vec![],
        };
        for (n, line) in text.lines().enumerate() {
            let bad = |what: &str| format!("line {}: {what}: `{line}`", n + 1);
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                if let Some(name) = line.strip_prefix("# swarmlang statistical snapshot of ") {
                    s.scenario = name.to_string();
                }
                continue;
            }
            let (key, rest) = line
                .split_once(' ')
                .ok_or_else(|| bad("expected `key value`"))?;
            match key {
                "version" => s.version = rest.to_string(),
                "seed" => s.seed = rest.parse().map_err(|_| bad("not a seed"))?,
                "set" => {
                    let (name, v) = rest
                        .rsplit_once(' ')
                        .ok_or_else(|| bad("expected `set NAME VALUE`"))?;
                    let v = v.parse().map_err(|_| bad("not a number"))?;
                    s.pinned.push((name.to_string(), v));
                }
                "condition" => s.conditions.push(ConditionStats {
                    label: rest.to_string(),
                    runs: 0,
                    outcomes: vec![],
                    quantities: vec![],
                }),
                _ => {
                    let c = s
                        .conditions
                        .last_mut()
                        .ok_or_else(|| bad("before any `condition`"))?;
                    parse_entry(c, key, rest).ok_or_else(|| bad("unreadable entry"))?;
                }
            }
        }
        Ok(s)
    }
}

fn parse_entry(c: &mut ConditionStats, key: &str, rest: &str) -> Option<()> {
    match key {
        "runs" => c.runs = rest.parse().ok()?,
        "outcome" => {
            let (name, count) = rest.rsplit_once(' ')?;
            c.outcomes.push((name.to_string(), count.parse().ok()?));
        }
        "mean" => {
            // `NAME n N mean M sd S q10 .. q50 .. q90 ..`; NAME may hold spaces (`C[1, 2]`).
            let at = rest.rfind(" n ")?;
            let (name, fields) = (&rest[..at], &rest[at + 1..]);
            let f: Vec<&str> = fields.split(' ').collect();
            let get = |k: &str| f.iter().position(|x| *x == k).and_then(|i| f.get(i + 1));
            let val = |k: &str| get(k).and_then(|v| v.parse::<f64>().ok());
            c.quantities.push(QuantityStats {
                name: name.to_string(),
                n: get("n")?.parse().ok()?,
                mean: val("mean")?,
                sd: val("sd")?,
                quantiles: [val("q10")?, val("q50")?, val("q90")?],
            });
        }
        _ => return None,
    }
    Some(())
}

/// One quantity of one condition, compared.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub condition: String,
    /// `outcome correct` or `mean decision_time`.
    pub quantity: String,
    /// Snapshot and new: (estimate, 95 % interval).
    pub before: (f64, (f64, f64)),
    pub after: (f64, (f64, f64)),
    pub p: f64,
    pub differs: bool,
}

/// Compare a new snapshot with a recorded one: the comparisons (Holm-decided at `alpha`)
/// and the structural differences (conditions or quantities in one and not the other).
pub fn compare(old: &Snapshot, new: &Snapshot, alpha: f64) -> (Vec<Comparison>, Vec<String>) {
    let mut rows = vec![];
    let mut missing = vec![];
    for o in &old.conditions {
        let Some(n) = new.conditions.iter().find(|n| n.label == o.label) else {
            missing.push(format!("condition `{}` is not in the new run", o.label));
            continue;
        };
        compare_condition(o, n, &mut rows, &mut missing);
    }
    for n in &new.conditions {
        if !old.conditions.iter().any(|o| o.label == n.label) {
            missing.push(format!("condition `{}` is not in the snapshot", n.label));
        }
    }
    holm(&mut rows, alpha);
    (rows, missing)
}

fn compare_condition(
    o: &ConditionStats,
    n: &ConditionStats,
    rows: &mut Vec<Comparison>,
    missing: &mut Vec<String>,
) {
    for (name, k_old) in &o.outcomes {
        let k_new = n
            .outcomes
            .iter()
            .find(|(m, _)| m == name)
            .map_or(0, |(_, k)| *k);
        let share = |k: usize, runs: usize| {
            let p = k as f64 / runs.max(1) as f64;
            (p, super::stats::wilson(k, runs))
        };
        rows.push(Comparison {
            condition: o.label.clone(),
            quantity: format!("outcome {name}"),
            before: share(*k_old, o.runs),
            after: share(k_new, n.runs),
            p: fisher(*k_old, o.runs, k_new, n.runs),
            differs: false,
        });
    }
    for q in &o.quantities {
        let Some(m) = n.quantities.iter().find(|m| m.name == q.name) else {
            missing.push(format!(
                "`{}` of condition `{}` is not in the new run",
                q.name, o.label
            ));
            continue;
        };
        rows.push(Comparison {
            condition: o.label.clone(),
            quantity: format!("mean {}", q.name),
            before: (q.mean, t_interval(q)),
            after: (m.mean, t_interval(m)),
            p: welch(q, m),
            differs: false,
        });
    }
}

fn t_interval(q: &QuantityStats) -> (f64, f64) {
    if q.n < 2 {
        return (q.mean, q.mean);
    }
    let t = StudentsT::new(0.0, 1.0, (q.n - 1) as f64).expect("n >= 2");
    let half = t.inverse_cdf(0.975) * q.sd / (q.n as f64).sqrt();
    (q.mean - half, q.mean + half)
}

/// Holm's step-down: sorted by p, the i-th smallest differs while p <= alpha / (m - i).
fn holm(rows: &mut [Comparison], alpha: f64) {
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&a, &b| rows[a].p.total_cmp(&rows[b].p));
    let m = order.len();
    for (i, &k) in order.iter().enumerate() {
        if rows[k].p > alpha / (m - i) as f64 {
            break;
        }
        rows[k].differs = true;
    }
}

/// Fisher's exact test of k1 of n1 against k2 of n2, two-sided.
pub fn fisher(k1: usize, n1: usize, k2: usize, n2: usize) -> f64 {
    let (total, successes) = ((n1 + n2) as u64, (k1 + k2) as u64);
    let Ok(h) = Hypergeometric::new(total, successes, n1 as u64) else {
        return 1.0;
    };
    let lo = successes.saturating_sub(n2 as u64);
    let hi = successes.min(n1 as u64);
    let observed = h.pmf(k1 as u64);
    // Relative slack so ties of equal probability count, as R's fisher.test does.
    let p: f64 = (lo..=hi)
        .map(|k| h.pmf(k))
        .filter(|&q| q <= observed * (1.0 + 1e-7))
        .sum();
    p.min(1.0)
}

/// Welch's two-sample t test of the means, two-sided.
pub fn welch(a: &QuantityStats, b: &QuantityStats) -> f64 {
    let va = a.sd * a.sd / a.n.max(1) as f64;
    let vb = b.sd * b.sd / b.n.max(1) as f64;
    let se = (va + vb).sqrt();
    if se == 0.0 || a.n < 2 || b.n < 2 {
        return if a.mean == b.mean { 1.0 } else { 0.0 };
    }
    let t = (a.mean - b.mean) / se;
    let df = (va + vb).powi(2) / (va * va / (a.n - 1) as f64 + vb * vb / (b.n - 1) as f64);
    let dist = StudentsT::new(0.0, 1.0, df).expect("positive degrees of freedom");
    (2.0 * dist.sf(t.abs())).min(1.0)
}

/// The comparison as `swarm test --snapshot` prints it: every quantity that differs, then
/// the structural differences, then a count.
pub fn render(rows: &[Comparison], missing: &[String]) -> String {
    let mut out = String::new();
    for c in rows.iter().filter(|c| c.differs) {
        let _ = writeln!(
            out,
            "  DIFFERS  [{}] {}: snapshot {} [{}, {}], now {} [{}, {}] (p = {:.2e})",
            c.condition,
            c.quantity,
            num(c.before.0),
            num(c.before.1.0),
            num(c.before.1.1),
            num(c.after.0),
            num(c.after.1.0),
            num(c.after.1.1),
            c.p
        );
    }
    for m in missing {
        let _ = writeln!(out, "  DIFFERS  {m}");
    }
    let differ = rows.iter().filter(|c| c.differs).count();
    let _ = writeln!(
        out,
        "  {} of {} comparisons differ{}",
        differ,
        rows.len(),
        if missing.is_empty() {
            ""
        } else {
            "; the conditions or quantities changed"
        }
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// R: fisher.test(matrix(c(3, 1, 1, 3), 2))$p.value = 0.4857.
    #[test]
    fn fisher_matches_a_published_value() {
        assert!(
            (fisher(3, 4, 1, 4) - 0.485_714).abs() < 1e-5,
            "{}",
            fisher(3, 4, 1, 4)
        );
        assert!((fisher(5, 10, 5, 10) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn welch_separates_distant_means_only() {
        let q = |mean: f64| QuantityStats {
            name: "x".into(),
            n: 100,
            mean,
            sd: 1.0,
            quantiles: [0.0; 3],
        };
        assert!(welch(&q(0.0), &q(0.05)) > 0.5);
        assert!(welch(&q(0.0), &q(1.0)) < 1e-8);
    }

    #[test]
    fn a_snapshot_reads_back_what_it_wrote() {
        let s = Snapshot {
            scenario: "a.swarm".into(),
            version: "0.1.0".into(),
            seed: 7,
            pinned: vec![("tau0".into(), 0.1 + 0.2)],
            conditions: vec![ConditionStats {
                label: "k = 0.1, n = 3".into(),
                runs: 10,
                outcomes: vec![("correct".into(), 7), ("wrong".into(), 3)],
                quantities: vec![QuantityStats {
                    name: "C[1, 2]".into(),
                    n: 10,
                    mean: 0.1 + 0.2,
                    sd: 1.0 / 3.0,
                    quantiles: [0.0, 0.5, 1.0],
                }],
            }],
        };
        assert_eq!(Snapshot::parse(&s.to_text()).unwrap(), s);
        assert!(Snapshot::parse("runs 3\n").unwrap_err().contains("line 1"));
    }
}
