//! `expect` decided over runs: a true claim at its exact boundary fails no more often than
//! the stated level over many seeds (false alarms), a false one is caught (power), and
//! `swarm test` exits as documented.

use crate::common;
use swarmlang::experiment::expect::{Verdict, decide};
use swarmlang::experiment::{self, Overrides};

/// One molecule fires at rate 1 within 1 s: P(fired) = 1 - e^-1 exactly.
fn scenario(claim: &str) -> String {
    format!(
        "species X = 1\nspecies Y = 0\nreaction fire: X -> Y rate 1\nexperiment {{\n\
         replicates 200\n  stop when Y == 1 or t >= 1 s\n  outcome fired when Y == 1\n\
         outcome waiting otherwise\n  {claim}\n}}\n"
    )
}

fn verdicts(text: &str, seeds: std::ops::Range<u64>, alpha: f64) -> Vec<Verdict> {
    let path = common::root().join("scenarios/expect_test.swarm");
    let loaded = swarmlang::loader::load_source(&path, text.to_string()).unwrap();
    let checked = swarmlang::check::check(&loaded);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    seeds
        .map(|seed| {
            let over = Overrides {
                seed: Some(seed),
                ..Default::default()
            };
            let x = experiment::prepare(&checked.model, &over).unwrap();
            let r = experiment::run(&x, 1, false).unwrap();
            let d = decide(&x, &r, alpha);
            assert_eq!(d.len(), 1);
            d[0].verdict
        })
        .collect()
}

/// The claim is true, at its boundary: the exact test may reject it at most alpha of the
/// time. 200 seeds at alpha = 0.05: at most 10 expected; more than 20 has probability
/// about 0.1 % if the level holds.
#[test]
fn a_true_claim_fails_at_most_at_the_stated_level() {
    let p = 1.0 - (-1.0f64).exp();
    let text = scenario(&format!("expect share(fired) >= {p}"));
    let v = verdicts(&text, 0..200, 0.05);
    let fails = v.iter().filter(|v| **v == Verdict::Fail).count();
    assert!(fails <= 20, "{fails} false alarms in 200");
    // ... and, being on the boundary, it is never shown to hold either.
    assert!(v.iter().filter(|v| **v == Verdict::Pass).count() <= 20);
}

/// 200 runs, share 0.632 (standard error 0.034): a claim of 0.82 is 5.5 standard errors
/// away and one of 0.45 5.3 below, against a one-sided critical value of 2.33 at alpha =
/// 0.01: power above 99.9 % each, so 18 of 20 seeds is a loose bound. The mean outcome
/// time E[min(T, 1)] = 1 - e^-1 (sd 0.36, standard error 0.025) against +- 0.15 s: 5.9
/// standard errors each side.
#[test]
fn a_false_claim_is_caught_and_a_clearly_true_one_passes() {
    let v = verdicts(&scenario("expect share(fired) >= 0.82"), 0..20, 0.01);
    let fails = v.iter().filter(|v| **v == Verdict::Fail).count();
    assert!(fails >= 18, "{v:?}");
    let v = verdicts(&scenario("expect share(fired) >= 0.45"), 0..20, 0.01);
    assert!(
        v.iter().filter(|v| **v == Verdict::Pass).count() >= 18,
        "{v:?}"
    );
    // The mean outcome time, E[min(T, 1)] = 1 - e^-1 for T ~ Exp(1).
    let v = verdicts(
        &scenario("expect mean(decision_time) within 0.632 s +- 0.15 s"),
        0..20,
        0.01,
    );
    assert!(
        v.iter().filter(|v| **v == Verdict::Pass).count() >= 18,
        "{v:?}"
    );
}

fn swarm_test(text: &str, args: &[&str]) -> (i32, String) {
    let dir = std::env::temp_dir().join(format!("swarm-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("t{}.swarm", text.len()));
    std::fs::write(&file, text).unwrap();
    let (code, out, _) =
        crate::common::swarm(&[&["test", file.to_str().unwrap()][..], args].concat());
    let _ = std::fs::remove_file(&file);
    (code, out)
}

#[test]
fn swarm_test_exits_by_the_verdicts() {
    let (code, out) = swarm_test(&scenario("expect share(fired) >= 0.5"), &[]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("pass"), "{out}");
    let (code, out) = swarm_test(&scenario("expect share(fired) >= 0.9"), &[]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("FAIL"), "{out}");
    // Five runs decide nothing; `--strict` makes that a failure.
    let few = scenario("expect share(fired) >= 0.5");
    let (code, out) = swarm_test(&few, &["--replicates", "5"]);
    assert!(code == 0 && out.contains("inconclusive"), "{code} {out}");
    let (code, _) = swarm_test(&few, &["--replicates", "5", "--strict"]);
    assert_eq!(code, 1);
}

/// `msd`, the column the kilobot back-end always records, is a target of `mean(...)`
/// (in m^2): 20 robots far apart drive straight for 10 s without noise, so the MSD at
/// 10 s is (v t)^2 = 0.01 m^2 less the start delay (0.1-0.2 s: 2-4 % short). On a
/// back-end that does not record it, the checker says it is not recorded.
#[test]
fn a_claim_on_the_kilobot_msd_is_checked_and_decided() {
    let text = |backend: &str| {
        format!(
            "let free = (1 cm/s * 10 s) * (1 cm/s * 10 s)\nexperiment {{\n  backend {backend}\n\
             arena 20 m by 20 m\n  robots 20\n  place uniform margin 1 m\n  motion straight\n\
             kilobot {{ bias_sd = 0 mm/s, bias_mean = 0 mm/s }}\n  stop when t >= 10 s\n\
             sample every 5 s\n  replicates 3\n  seed 4\n\
             expect mean(msd at 10 s) within 0.975 * free +- 0.015 * free\n}}\n"
        )
    };
    let x = common::prepare_text("msd_claim.swarm", &text("kilobot"));
    let r = experiment::run(&x, 1, false).unwrap();
    let d = decide(&x, &r, 0.01);
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].verdict, Verdict::Pass, "{d:?}");
    let path = common::root().join("scenarios/msd_claim_ssa.swarm");
    let loaded = swarmlang::loader::load_source(&path, text("ssa")).unwrap();
    let checked = swarmlang::check::check(&loaded);
    assert!(
        checked
            .diagnostics
            .iter()
            .any(|d| d.message.contains("`msd` is not recorded")),
        "{:?}",
        checked.diagnostics
    );
}

/// `test replicates N with p = v`: `swarm test` makes those runs instead of the declared
/// sweep (here 5 runs, too few to decide), Holm over all of them together; `--full` runs
/// the sweep as declared; an expectation no test run covers fails, naming it.
#[test]
fn swarm_test_makes_the_files_test_runs() {
    let text = |claims: &str| {
        format!(
            "param r = 1\nspecies X = 1\nspecies Y = 0\nreaction fire: X -> Y rate r\n\
             experiment {{\n  sweep r in [1, 3]\n  replicates 5\n  stop when Y == 1 or t >= 1 s\n\
             outcome fired when Y == 1\n  outcome waiting otherwise\n\
             expect share(fired) >= 0.5 when r == 1\n{claims}\n  test replicates 300 with r = 1\n}}\n"
        )
    };
    let (code, out) = swarm_test(&text(""), &[]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("test run `replicates 300, r = 1`"), "{out}");
    assert!(out.contains("of 300 runs") && out.contains("pass"), "{out}");
    let (code, out) = swarm_test(&text(""), &["--full"]);
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("of 5 runs") && out.contains("inconclusive"),
        "{out}"
    );
    let (code, out) = swarm_test(&text("expect share(fired) >= 0.9 when r == 3"), &[]);
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("expectation 2 holds in no condition of the file's test runs  FAIL"),
        "{out}"
    );
}
