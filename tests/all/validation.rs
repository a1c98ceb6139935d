//! Distributions against closed forms, with the DSMTS statistics: at every
//! grid time t = 0..50, Z_t = sqrt(n) (mean - mu) / sigma must satisfy |Z| < 3 and
//! Y_t = sqrt(n/2) (S2 / sigma^2 - 1), S2 computed about the known mean, |Y| < 5.
//! Each model is a scenario file in tests/validation/ run by the engine, 10,000 replicates.

use crate::common;

use swarmlang::experiment::Results;

/// (mean, variance) of X at time t.
type Truth = dyn Fn(f64) -> (f64, f64);

fn dsmts(file: &str, truth: &Truth) {
    let (_, results) = common::run(
        &common::root().join("tests/validation").join(file),
        &[],
        None,
        0,
    );
    let Results { runs } = results;
    let runs = &runs[0];
    let n = runs.len() as f64;
    assert!(n >= 10_000.0);
    let grid = runs[0].samples.len();
    assert_eq!(grid, 51, "samples at t = 0..50");
    for g in 0..grid {
        let t = runs[0].samples[g].0;
        let xs: Vec<f64> = runs.iter().map(|r| r.samples[g].1[0]).collect();
        let (mu, var) = truth(t);
        if var == 0.0 {
            assert!(
                xs.iter().all(|x| *x == mu),
                "{file}: t = {t}: every sample must be {mu}"
            );
            continue;
        }
        let mean = xs.iter().sum::<f64>() / n;
        let s2 = xs.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / n;
        let z = n.sqrt() * (mean - mu) / var.sqrt();
        let y = (n / 2.0).sqrt() * (s2 / var - 1.0);
        assert!(
            z.abs() < 3.0,
            "{file}: t = {t}: Z = {z:.2} (mean {mean:.4}, expected {mu:.4})"
        );
        assert!(
            y.abs() < 5.0,
            "{file}: t = {t}: Y = {y:.2} (S2 {s2:.4}, expected {var:.4})"
        );
    }
}

fn immigration_death(alpha: f64, mu: f64, x0: f64, t: f64) -> (f64, f64) {
    let e = (-mu * t).exp();
    let mean = alpha / mu * (1.0 - e) + x0 * e;
    let var = alpha / mu * (1.0 - e) + x0 * e * (1.0 - e);
    (mean, var)
}

#[test]
fn birth_death_matches_dsmts_001_01() {
    let (x0, lambda, mu) = (100.0, 0.1, 0.11);
    let truth = move |t: f64| {
        let r: f64 = lambda - mu;
        let e = (r * t).exp();
        (x0 * e, x0 * (lambda + mu) / (lambda - mu) * e * (e - 1.0))
    };
    // The published reference values at t = 50.
    let (m, v) = truth(50.0);
    assert!((m - 60.65307).abs() < 1e-4 && (v.sqrt() - 22.38677).abs() < 1e-4);
    dsmts("birth_death.swarm", &truth);
}

#[test]
fn immigration_death_matches_dsmts_002_01() {
    let truth = |t: f64| immigration_death(1.0, 0.1, 0.0, t);
    let (m, v) = truth(50.0);
    assert!((m - 9.93262).abs() < 1e-4 && (v.sqrt() - 3.15161).abs() < 1e-4);
    dsmts("immigration_death.swarm", &truth);
}

#[test]
fn timed_reset_matches_dsmts_002_09() {
    // X := 50 at t = 25; the grid value at 25 is the state after the reset.
    let truth = |t: f64| {
        if t < 25.0 {
            immigration_death(1.0, 0.1, 0.0, t)
        } else {
            immigration_death(1.0, 0.1, 50.0, t - 25.0)
        }
    };
    let (m, v) = truth(50.0);
    assert!((m - 13.2834).abs() < 1e-3 && (v.sqrt() - 3.59812).abs() < 1e-3);
    dsmts("timed_reset.swarm", &truth);
}

#[test]
fn batch_immigration_matches_its_closed_form() {
    let (alpha, b, mu) = (1.0, 5.0, 0.1);
    let truth = move |t: f64| {
        let mean = alpha * b / mu * (1.0 - (-mu * t).exp());
        (
            mean,
            mean + alpha * b * (b - 1.0) / (2.0 * mu) * (1.0 - (-2.0 * mu * t).exp()),
        )
    };
    dsmts("batch_immigration.swarm", &truth);
}

#[test]
fn ramp_immigration_is_poisson_with_the_integrated_mean() {
    let (a, b, mu) = (0.5, 0.1, 0.1);
    let truth = move |t: f64| {
        let e = (-mu * t).exp();
        let m = a / mu * (1.0 - e) + b / mu * (t - (1.0 - e) / mu);
        (m, m)
    };
    dsmts("ramp_immigration.swarm", &truth);
}

#[test]
fn step_immigration_is_poisson_with_the_piecewise_mean() {
    let (a1, a2, t0, mu) = (1.0, 5.0, 20.5, 0.1);
    let truth = move |t: f64| {
        let before = |s: f64| a1 / mu * (1.0 - (-mu * s).exp());
        let m = if t < t0 {
            before(t)
        } else {
            before(t0) * (-mu * (t - t0)).exp() + a2 / mu * (1.0 - (-mu * (t - t0)).exp())
        };
        (m, m)
    };
    dsmts("step_immigration.swarm", &truth);
}

/// `at T: k = v` changes a rate constant at T exactly (a breakpoint, as a step would).
#[test]
fn parameter_changes_are_exact_breakpoints() {
    let segment =
        |m0: f64, a: f64, mu: f64, s: f64| m0 * (-mu * s).exp() + a / mu * (1.0 - (-mu * s).exp());
    let truth = move |t: f64| {
        let m1 = segment(0.0, 1.0, 0.1, t.min(20.5));
        let m = if t < 20.5 {
            m1
        } else if t < 35.5 {
            segment(m1, 5.0, 0.1, t - 20.5)
        } else {
            segment(segment(m1, 5.0, 0.1, 15.0), 5.0, 0.3, t - 35.5)
        };
        (m, m)
    };
    dsmts("param_change.swarm", &truth);
}

#[test]
fn competing_decays_split_a_shared_channel_by_rate() {
    let (a, b, x0) = (0.1, 0.3, 1000.0);
    let truth = move |t: f64| {
        let p = a / (a + b) * (1.0 - f64::exp(-(a + b) * t));
        (x0 * p, x0 * p * (1.0 - p))
    };
    dsmts("competing_decay.swarm", &truth);
}

/// m(t) for m' = alpha(t) - mu m, m(0) = 0, by superposition of the three immigration
/// terms (each linear ODE solved in closed form).
fn schedules_mean(t: f64) -> f64 {
    let mu: f64 = 0.1;
    let decay = |s: f64| 1.0 - (-mu * s).exp();
    // ramp 2 t / 30 up to t = 30, then 2
    let b = 2.0 / 30.0;
    let ramp_part = |s: f64| b / mu * (s - decay(s) / mu);
    let ramp = if t <= 30.0 {
        ramp_part(t)
    } else {
        ramp_part(30.0) * (-mu * (t - 30.0)).exp() + 2.0 / mu * decay(t - 30.0)
    };
    let base = 1.0 / mu * decay(t);
    let step = if t < 20.5 {
        0.0
    } else {
        4.0 / mu * decay(t - 20.5)
    };
    ramp + base + step
}

#[test]
fn closed_form_ramp_and_step_rate_constants_are_exact() {
    let truth = |t: f64| {
        let m = schedules_mean(t);
        (m, m)
    };
    dsmts("closed_form_schedules.swarm", &truth);
}

/// `floor` and `round` in a rate: X(t) ~ Poisson(integral of the rate), checked against the
/// integral summed exactly (the rate is piecewise constant between whole jump times).
#[test]
fn staircase_immigration_of_floor_and_round_is_poisson() {
    let rate = |s: f64| (s / 10.0).floor() + (s / 25.0).round();
    let truth = move |t: f64| {
        // The rate is constant on each interval between multiples of 2.5 s.
        let pieces = (t / 2.5).floor() as usize;
        let mut mean: f64 = (0..pieces).map(|k| 2.5 * rate(k as f64 * 2.5 + 1.25)).sum();
        mean += (t - pieces as f64 * 2.5) * rate(pieces as f64 * 2.5 + 1e-9);
        (mean, mean)
    };
    assert_eq!(truth(10.0).0, 0.0 + 0.0, "no arrivals before t = 10 s");
    assert!((truth(50.0).0 - 150.0).abs() < 1e-9, "{}", truth(50.0).0);
    dsmts("staircase_immigration.swarm", &truth);
}
