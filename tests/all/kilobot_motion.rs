//! Fig 3.7b groundwork (issue 3): 600 Kilobots driving straight for 60 s. Without noise the
//! MSD is (v t)^2 exactly; with the thesis's wheel-bias noise the simulated MSD at 60 s
//! matches its expectation computed from the noise model by quadrature.

use swarmlang::backend::kilobot::motion::{
    AXLE, Drive, Motors, Pose, WheelBias, actual_speeds, advance,
};
use swarmlang::backend::kilobot::setup::Noise;
use swarmlang::rng::Stream;

/// The default forward speed, m/s.
fn forward_speed() -> f64 {
    Drive::default().speed
}

const ROBOTS: usize = 600;
const STEPS: usize = 600; // 60 s of 0.1 s control steps

fn squared_displacements(noise: bool) -> Vec<f64> {
    let mut rng = Stream::new(37, 0, 0);
    (0..ROBOTS)
        .map(|k| {
            let bias = if noise {
                let Noise {
                    bias_mean, bias_sd, ..
                } = Noise::default();
                WheelBias {
                    left: bias_mean + bias_sd * rng.normal(),
                    right: bias_mean + bias_sd * rng.normal(),
                }
            } else {
                WheelBias::default()
            };
            let start = Pose {
                x: k as f64,
                y: 0.0,
                theta: 0.7 * k as f64,
            };
            let mut p = start;
            for _ in 0..STEPS {
                p = advance(
                    p,
                    actual_speeds(Motors::Forward, bias, Drive::default()),
                    0.1,
                );
            }
            (p.x - start.x).powi(2) + (p.y - start.y).powi(2)
        })
        .collect()
}

/// E[D^2] at time t: with u = (b_l + b_r)/2 ~ N(mu, sd^2/2) and w = b_r - b_l ~ N(0, 2 sd^2)
/// independent, D^2 = (v + u)^2 * 2 (1 - cos(w t / L)) / (w / L)^2, so the expectation
/// factorises; the w part is integrated numerically (Simpson, +-10 sd).
fn expected_msd(t: f64) -> f64 {
    let Noise {
        bias_mean, bias_sd, ..
    } = Noise::default();
    let speed = (forward_speed() + bias_mean).powi(2) + bias_sd * bias_sd / 2.0;
    let s = (2.0f64).sqrt() * bias_sd;
    let g = |w: f64| {
        let omega = w / AXLE;
        if (omega * t).abs() < 1e-6 {
            t * t
        } else {
            2.0 * (1.0 - (omega * t).cos()) / (omega * omega)
        }
    };
    let density =
        |w: f64| (-(w * w) / (2.0 * s * s)).exp() / (s * (2.0 * std::f64::consts::PI).sqrt());
    let (n, lo, hi) = (20_000, -10.0 * s, 10.0 * s);
    let h = (hi - lo) / n as f64;
    let integral: f64 = (0..=n)
        .map(|k| {
            let w = lo + k as f64 * h;
            let weight = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            weight * g(w) * density(w)
        })
        .sum::<f64>()
        * h
        / 3.0;
    speed * integral
}

#[test]
fn noise_free_msd_is_v_t_squared() {
    let d2 = squared_displacements(false);
    let want = (forward_speed() * 60.0).powi(2);
    assert!(
        d2.iter().all(|d| (d - want).abs() < 1e-9 * want),
        "{:?}",
        &d2[..3]
    );
}

#[test]
fn biased_msd_at_60_s_matches_the_noise_model() {
    let d2 = squared_displacements(true);
    let n = d2.len() as f64;
    let mean = d2.iter().sum::<f64>() / n;
    let sd = (d2.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let expected = expected_msd(60.0);
    let z = (mean - expected) / (sd / n.sqrt());
    assert!(
        z.abs() < 3.0,
        "MSD {mean:.6e} vs expected {expected:.6e} (z = {z:.2})"
    );
    // The noise bends the curve below (v t)^2, as in Fig 3.7b.
    assert!(expected < (forward_speed() * 60.0).powi(2));
}

// ---- the same through the whole kilobot back-end (rapier2d world, controllers, runner) ----

use crate::common;

/// Mean squared displacement at 60 s of scenarios/ch3/fig3_7b.swarm for one noise setting.
fn scenario_msd_at_60_s(noise: f64) -> f64 {
    let path = common::root().join("scenarios/ch3/fig3_7b.swarm");
    let (x, r) = common::run(&path, &[("noise", noise)], None, 0);
    let column = x.conditions[0]
        .plan
        .observables
        .iter()
        .position(|(n, _)| n == "msd")
        .expect("the kilobot back-end records msd");
    let run = &r.runs[0][0];
    assert_eq!(run.stop_time, 60.0);
    run.final_values[column]
}

/// Robots start moving at the second control step and reach full speed within it, so
/// they drive as if they started between 0.1 s and 0.2 s late (ARGoS: about 0.15 s).
#[test]
fn scenario_noise_free_msd_is_v_t_squared_after_the_start_delay() {
    let msd = scenario_msd_at_60_s(0.0);
    let (late, early) = (
        (forward_speed() * (60.0 - 0.2)).powi(2),
        (forward_speed() * (60.0 - 0.1)).powi(2),
    );
    // The odd collision of 600 robots in 80 m x 80 m costs at most 0.3 % of the mean.
    assert!(
        msd > late * 0.997 && msd < early,
        "MSD {msd:.6} not in [{late:.6}, {early:.6}]"
    );
}

#[test]
fn scenario_biased_msd_at_60_s_matches_the_noise_model() {
    let msd = scenario_msd_at_60_s(1.0);
    // Spread of one robot's squared displacement, from the direct model above.
    let d2 = squared_displacements(true);
    let n = d2.len() as f64;
    let mean = d2.iter().sum::<f64>() / n;
    let sd = (d2.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let expected = expected_msd(60.0 - 0.15);
    let z = (msd - expected) / (sd / (ROBOTS as f64).sqrt());
    assert!(
        z.abs() < 3.0,
        "MSD {msd:.6e} vs expected {expected:.6e} (z = {z:.2})"
    );
    assert!(
        msd < 0.5 * (forward_speed() * 60.0).powi(2),
        "the bias bends the curve"
    );
}
