//! Malformed input never panics: thousands of deterministic mutations of the scenario
//! corpus (deleted, inserted and replaced characters, truncations, swapped lines) go through
//! loading, checking, linting and lowering; each must end in diagnostics or a plan.

use crate::common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// A small deterministic generator (SplitMix64) so failures reproduce.
pub(crate) struct Gen(pub(crate) u64);

impl Gen {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub(crate) fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const PIECES: &[&str] = &[
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    ":",
    "=",
    "->",
    "+",
    "-",
    "*",
    "/",
    "^",
    "..",
    "0",
    "1e999",
    "-1",
    "0.5",
    " s",
    " min",
    "/s",
    "t",
    "n",
    "C",
    "C[1]",
    "if",
    "then",
    "else",
    "where",
    "sum(",
    "max(",
    "step(",
    "x",
    "é",
    "\n",
    "#",
    "reaction",
    "species",
    "param",
    "import stdlib/decision/cdci",
    "experiment {",
    "stop when",
    "sweep n in [",
    "at 1 s:",
    "999999999999",
    "0 ->",
];

pub(crate) fn mutate(text: &str, g: &mut Gen) -> String {
    let chars: Vec<char> = text.chars().collect();
    let p = g.below(chars.len() + 1);
    let head: String = chars[..p].iter().collect();
    let tail: String = chars[p..].iter().collect();
    match g.below(5) {
        0 => head,
        1 => format!(
            "{head}{}",
            chars
                .get(p + 1..)
                .map(|c| c.iter().collect::<String>())
                .unwrap_or_default()
        ),
        2 => format!("{head}{}{tail}", PIECES[g.below(PIECES.len())]),
        3 => {
            let q = (p + 1 + g.below(8)).min(chars.len());
            format!(
                "{head}{}{}",
                PIECES[g.below(PIECES.len())],
                chars[q..].iter().collect::<String>()
            )
        }
        _ => {
            let mut lines: Vec<&str> = text.lines().collect();
            if lines.len() > 1 {
                let (a, b) = (g.below(lines.len()), g.below(lines.len()));
                lines.swap(a, b);
            }
            lines.join("\n")
        }
    }
}

fn exercise(path: &Path, text: String) {
    let loaded = match swarmlang::loader::load_source(path, text) {
        Ok(l) => l,
        Err(_) => return,
    };
    let checked = swarmlang::check::check(&loaded);
    let linted = swarmlang::lint::lint(&checked);
    let _ = swarmlang::experiment::check_errors(&checked);
    let _ = swarmlang::diagnostic::render(&loaded.sources, &linted, false);
}

pub(crate) fn corpus() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in [
        "scenarios/ch4",
        "stdlib/decision",
        "tests/validation",
        "tests/fixtures/invalid",
        "tests/fixtures/lint",
    ] {
        for e in std::fs::read_dir(common::root().join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "swarm") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn mutated_scenarios_never_panic() {
    let mut g = Gen(2026);
    let mut cases = 0;
    for path in corpus() {
        let original = std::fs::read_to_string(&path).unwrap();
        for _ in 0..150 {
            let mut text = original.clone();
            for _ in 0..=g.below(3) {
                text = mutate(&text, &mut g);
            }
            let shown = text.clone();
            let result = catch_unwind(AssertUnwindSafe(|| exercise(&path, text)));
            assert!(
                result.is_ok(),
                "panic on a mutation of {}:\n{shown}",
                path.display()
            );
            cases += 1;
        }
    }
    assert!(cases > 2000);
}

/// Load and lint a scenario given as text; the diagnostics and their rendering.
fn lint_text(name: &str, text: String) -> (Vec<swarmlang::diagnostic::Diagnostic>, String) {
    let path = common::root().join("scenarios").join(name);
    let (sources, diagnostics) = match swarmlang::loader::load_source(&path, text) {
        Ok(l) => {
            let d = swarmlang::lint::lint(&swarmlang::check::check(&l));
            (l.sources, d)
        }
        Err((l, e)) => (l.sources, e),
    };
    let rendered = swarmlang::diagnostic::render(&sources, &diagnostics, false);
    (diagnostics, rendered)
}

/// A label past column 65,535 (miette pads to it with a formatting width, which panics
/// there) is drawn on a clipped line, on the right text, under the original column.
#[test]
fn a_label_past_column_65535_is_drawn_on_a_clipped_line() {
    let text = format!("param a = {}zz\n", " ".repeat(70_000));
    let (d, rendered) = lint_text("far.swarm", text);
    assert!(d.iter().any(|d| d.code == "SW001"), "{d:?}");
    assert!(rendered.contains("far.swarm:1:70011]"), "{rendered}");
    let line = rendered
        .lines()
        .find(|l| l.contains("│ …") && l.contains("zz"))
        .unwrap_or_else(|| panic!("no clipped line:\n{rendered}"));
    assert!(line.len() < 200, "{line}");
    let under = rendered.lines().find(|l| l.contains('┬')).unwrap();
    assert_eq!(
        under.chars().position(|c| c == '─'),
        line.chars().position(|c| c == 'z'),
        "the label is not under `zz`:\n{rendered}"
    );
}

/// 10^5 nested parentheses on one line end in a diagnostic drawn on a short line.
#[test]
fn deep_nesting_on_one_line_is_a_drawn_diagnostic() {
    let n = 100_000;
    let text = format!("param a = {}1{} + zz\n", "(".repeat(n), ")".repeat(n));
    let (d, rendered) = lint_text("deep.swarm", text);
    assert!(d.iter().any(|d| d.is_error()), "{d:?}");
    assert!(rendered.lines().all(|l| l.len() < 1_000), "{rendered}");
}

/// `swarm lint a b c` lints every file, whatever happens in one.
#[test]
fn lint_goes_on_to_the_next_file() {
    let dir = std::env::temp_dir().join(format!("swarm-robust-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let far = dir.join("far.swarm");
    std::fs::write(&far, format!("param a = {}zz\n", " ".repeat(70_000))).unwrap();
    let ok = common::root().join("scenarios/ch3/fig3_7b.swarm");
    let (far, ok) = (far.to_str().unwrap(), ok.to_str().unwrap());
    let (code, stdout, _) = common::swarm(&["lint", far, ok, far]);
    assert_eq!(code, 1, "{stdout}");
    assert_eq!(
        stdout.matches("far.swarm: 1 error(s)").count(),
        2,
        "{stdout}"
    );
    assert!(stdout.contains("fig3_7b.swarm: clean"), "{stdout}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An unknown 100,000-character name, beside a defined one a letter away, gets its
/// diagnostic (without a "did you mean": the distance would cost 10^10 steps).
#[test]
fn an_unknown_long_name_is_diagnosed_without_a_suggestion() {
    let long = "n".repeat(100_000);
    let text = format!("param {long}a = 1\nparam b = {long}b\n");
    let (d, _) = lint_text("long_name.swarm", text);
    let unknown: Vec<_> = d.iter().filter(|d| d.code == "SW001").collect();
    assert_eq!(unknown.len(), 1, "{d:?}");
    assert!(unknown[0].message.contains(&format!("{long}b")));
    assert_eq!(unknown[0].help, None);
}

/// A family of 10^5 reactions compiles for the ssa back-end (channels and dependencies
/// are found through maps: scanning every channel per reaction took 10^10 steps).
#[test]
fn a_large_reaction_family_compiles() {
    let n = 100_000;
    let text = format!(
        "species X[i in 1..{n}] = 1\nreaction decay[i in 1..{n}]: X[i] -> 0 rate 1\n\
         reaction grow[i in 1..{n}]: X[i] -> 2 X[i] rate 0.5\n\
         experiment {{\n  stop when t >= 1 s\n  replicates 1\n}}\n"
    );
    let x = common::prepare_text("large_family.swarm", &text);
    assert_eq!(x.conditions[0].plan.net.reactions.len(), 2 * n);
}

/// Check a scenario given as text as `swarm check` does: its errors and their rendering.
fn check_text(name: &str, text: String) -> (Vec<swarmlang::diagnostic::Diagnostic>, String) {
    let path = common::root().join("scenarios").join(name);
    let loaded =
        swarmlang::loader::load_source(&path, text).unwrap_or_else(|(_, e)| panic!("{e:?}"));
    let errors = swarmlang::experiment::check_errors(&swarmlang::check::check(&loaded));
    let rendered = swarmlang::diagnostic::render(&loaded.sources, &errors, false);
    (errors, rendered)
}

/// A five-line file with a million bad family elements reports one diagnostic that counts
/// the others (it printed a million, 368 MB).
#[test]
fn a_million_bad_elements_are_one_diagnostic() {
    let text = "species X[i in 1..1000000] = -1\n\
                reaction decay[i in 1..1000000]: X[i] -> 0 rate 1\n\
                experiment {\n  stop when t >= 1 s\n}\n";
    let (errors, rendered) = check_text("million.swarm", text.to_string());
    assert_eq!(errors.len(), 1, "{rendered}");
    assert_eq!(errors[0].count(), 1_000_000);
    assert!(rendered.contains("and 999999 more like this at the same place"));
    assert!(rendered.len() < 2_000, "{rendered}");
}

/// Many distinct mistakes: the list stops at MAX_DIAGNOSTICS with a note counting the rest.
#[test]
fn a_file_with_thousands_of_mistakes_shows_the_first_hundred() {
    let text: String = (0..5000).map(|i| format!("param p{i} = q{i}\n")).collect();
    let (errors, rendered) = check_text("mistakes.swarm", text);
    let max = swarmlang::diagnostic::MAX_DIAGNOSTICS;
    assert_eq!(errors.len(), max + 1);
    let note = errors.last().unwrap();
    assert_eq!(note.code, swarmlang::diagnostic::TOO_MANY);
    assert_eq!(
        note.message,
        format!("... and {} more errors, not shown", 5000 - max)
    );
    assert_eq!(errors.iter().map(|d| d.count()).sum::<usize>(), 5000);
    assert!(rendered.len() < 100 * max * 4, "{} bytes", rendered.len());
}

/// The one error `swarm check` reports for a scenario that asks for too much: SW008 with
/// a span and a help, before anything big is allocated.
fn limit_error(name: &str, text: &str) -> swarmlang::diagnostic::Diagnostic {
    let (errors, rendered) = check_text(name, text.to_string());
    assert_eq!(errors.len(), 1, "{rendered}");
    let d = errors.into_iter().next().unwrap();
    assert_eq!(d.code, "SW008", "{rendered}");
    assert!(d.primary_span().is_some() && d.help.is_some(), "{rendered}");
    d
}

const DECAY: &str = "species X = 1\nreaction r: X -> 0 rate 1\n";

#[test]
fn a_family_of_a_million_by_a_million_is_refused() {
    let d = limit_error(
        "square.swarm",
        "species X[i in 1..1e6, j in 1..1e6] = 0\nreaction r[i in 1..10]: X[i, 1] -> 0 rate 1\n\
         experiment {\n  stop when t >= 1 s\n}\n",
    );
    assert!(
        d.message
            .contains("1000000000000 (1000000 x 1000000) index tuples; the limit is 2000000"),
        "{}",
        d.message
    );
}

/// Bounds that grow with an earlier index are caught while listing.
#[test]
fn a_family_with_growing_bounds_is_refused() {
    let d = limit_error(
        "triangle.swarm",
        "species X[i in 1..1e6, j in 1..i] = 0\nexperiment {\n  stop when t >= 1 s\n}\n",
    );
    assert!(
        d.message.contains("more than 2000000 index tuples"),
        "{}",
        d.message
    );
}

#[test]
fn a_sweep_of_32_million_conditions_is_refused() {
    let text = format!(
        "param a = 1\nparam b = 1\n{DECAY}experiment {{\n  sweep a in 1 to 100000 step 1\n\
         sweep b in 1 to 320 step 1\n  stop when t >= 1 s\n}}\n"
    );
    let d = limit_error("sweep.swarm", &text);
    assert!(
        d.message.contains(
            "32000000 conditions (100000 values of `a` x 320 values of `b`); the limit is 100000"
        ),
        "{}",
        d.message
    );
}

/// Families that grow with the swept parameter fill the conditions' plans.
#[test]
fn a_sweep_of_growing_families_is_refused() {
    let text = "param n = 1\nspecies C[i in 1..100000 * n] = 0\n\
                reaction r[i in 1..100000 * n]: C[i] -> 0 rate 1\n\
                experiment {\n  sweep n in 1 to 1000 step 1\n  stop when t >= 1 s\n}\n";
    let d = limit_error("growing.swarm", text);
    assert!(
        d.message
            .contains("the limit for all conditions together is 4000000"),
        "{}",
        d.message
    );
}

#[test]
fn sampling_every_nanosecond_is_refused() {
    let text = format!("{DECAY}experiment {{\n  stop when t >= 10 s\n  sample every 1e-9 s\n}}\n");
    let d = limit_error("nano.swarm", &text);
    assert!(
        d.message
            .contains("records 10000000002 samples per run; the limit is 1000000"),
        "{}",
        d.message
    );
}

#[test]
fn sampling_a_run_of_a_trillion_seconds_is_refused() {
    let text = format!("{DECAY}experiment {{\n  stop when t >= 1e12 s\n  sample every 1 s\n}}\n");
    let d = limit_error("long_run.swarm", &text);
    assert!(
        d.message.contains("1000000000002 samples per run"),
        "{}",
        d.message
    );
}

#[test]
fn ten_million_sampled_replicates_are_refused() {
    let text = format!(
        "{DECAY}experiment {{\n  stop when t >= 50 s\n  sample every 1 s\n  replicates 10000000\n}}\n"
    );
    let d = limit_error("replicates.swarm", &text);
    assert!(
        d.message
            .contains("10000000 runs (1 condition x 10000000 replicates)")
            && d.message.contains("the limit is 4 GB"),
        "{}",
        d.message
    );
}

#[test]
fn tracking_a_big_swarm_every_millisecond_is_refused() {
    let text = "behaviour b {\n  states U = 1000, C\n  transition go: U -> C rate 0.1\n}\n\
                experiment {\n  backend points\n  track every 1 ms\n  stop when t >= 100 s\n}\n";
    let d = limit_error("tracks.swarm", text);
    assert!(
        d.message
            .contains("keeps 100002000 poses per run; the limit is 10000000"),
        "{}",
        d.message
    );
}

/// An arena of 10^17 m asked the kilobot back-end for a 215 GB neighbour grid.
#[test]
fn an_arena_of_1e17_metres_is_refused() {
    for backend in ["kilobot", "points"] {
        let text = format!(
            "behaviour b {{\n  states U = 10, C\n  transition go: U -> C rate 0.1\n}}\n\
             experiment {{\n  backend {backend}\n  arena 1e17 m by 0.2 m\n  stop when t >= 10 s\n}}\n"
        );
        let d = limit_error("arena.swarm", &text);
        assert!(
            d.message
                .contains("the arena width is 100000000000000000 m; the limit is 1000000 m"),
            "{backend}: {}",
            d.message
        );
    }
}

/// A time limit that folds to infinity would let runs go on for ever.
#[test]
fn an_infinite_time_limit_is_refused() {
    let text = format!("{DECAY}experiment {{\n  stop when t >= 1e300 s * 1e300\n}}\n");
    let d = limit_error("forever.swarm", &text);
    assert_eq!(d.message, "the time limit of the stop condition is inf");
}

/// The ssa back-end's event cap is its `max_events` setting, and the run that reaches it
/// fails with a message naming the setting; a larger cap lets the same run finish.
#[test]
fn the_ssa_event_cap_is_a_setting_named_by_its_error() {
    let scenario = |cap: &str| {
        format!(
            "species X = 100\nreaction flip: X -> X rate 1\nexperiment {{\n  ssa {{ max_events = {cap} }}\n\
             stop when t >= 10 s\n  replicates 1\n}}\n"
        )
    };
    let x = common::prepare_text("capped.swarm", &scenario("500"));
    let failure = swarmlang::experiment::run(&x, 1, false)
        .err()
        .expect("the cap stops the run");
    let message = failure.error.message;
    assert!(
        message.contains("reached 500 events") && message.contains("`max_events`"),
        "{message}"
    );
    let x = common::prepare_text("uncapped.swarm", &scenario("1e10"));
    let r = swarmlang::experiment::run(&x, 1, false).unwrap();
    assert!(r.runs[0][0].events > 500);
    let d = limit_error("zero_cap.swarm", &scenario("0"));
    assert!(d.message.contains("`max_events` is 0"), "{}", d.message);
}

/// A death rate of 1e16 beside an immigration rate of 1: each arrival leaves at once, and
/// a running propensity sum that cancelled (1e16 + 1 - 1e16 = 0 in floats) would stop the
/// run after the first departure. The arrivals N to t = 100 are Poisson(100): over 20
/// runs their sum is Poisson(2000), sd 44.7; 5 sd either side is a false alarm of 6e-7.
#[test]
fn a_huge_propensity_leaving_the_sum_does_not_stop_the_run() {
    let text = "species X = 0\nspecies N = 0\nreaction arrive: 0 -> X + N rate 1 /s\n\
                reaction leave: X -> 0 rate 1e16 /s\nexperiment {\n  replicates 20\n  seed 3\n\
                stop when t >= 100 s\n}\n";
    let x = common::prepare_text("cancellation.swarm", text);
    let r = swarmlang::experiment::run(&x, 1, false).unwrap();
    let n_index = x.conditions[0]
        .plan
        .observables
        .iter()
        .position(|(name, _)| name == "N")
        .unwrap();
    let arrivals: f64 = r.runs[0].iter().map(|run| run.final_values[n_index]).sum();
    assert!(
        (arrivals - 2000.0).abs() < 5.0 * 2000f64.sqrt(),
        "{arrivals}"
    );
}

/// Propensities whose sum passes the largest float end the run with an error naming the
/// cause, not a run of one event that exits 0.
#[test]
fn propensities_past_the_largest_float_are_an_error() {
    let text = "species X = 10\nreaction r: X -> 0 propensity 1e308 * X / 1 s\n\
                experiment {\n  replicates 1\n  stop when t >= 1 s\n}\n";
    let x = common::prepare_text("overflow.swarm", text);
    let err = match swarmlang::experiment::run(&x, 1, false) {
        Ok(_) => panic!("an infinite propensity ran"),
        Err(e) => format!("{e:?}"),
    };
    assert!(err.contains("propensit"), "{err}");
}

/// Grammar-aware generation: random reaction-network scenarios built from the grammar's
/// pieces (parameters with extreme values, families, coefficients, rate laws, timed
/// changes, sweeps, sampling), each checked, linted, prepared and, when it prepares, run
/// under a small event cap. None may panic; every run ends in results or a run error.
#[test]
fn generated_scenarios_never_panic() {
    let mut g = Gen(13);
    let mut ran = 0;
    // CI runs 200; a long run: SWARM_FUZZ_CASES=100000 cargo test --test all generated.
    let cases = std::env::var("SWARM_FUZZ_CASES")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(200);
    for case in 0..cases {
        let text = generate(&mut g);
        if std::env::var_os("SWARM_FUZZ_TRACE").is_some() {
            eprintln!("case {case}:\n{text}");
        }
        let shown = text.clone();
        let result = catch_unwind(AssertUnwindSafe(|| run_generated(case, text)));
        match result {
            Ok(true) => ran += 1,
            Ok(false) => {}
            Err(_) => panic!("panic on generated scenario {case}:\n{shown}"),
        }
    }
    assert!(
        ran > cases / 10,
        "only {ran} of {cases} generated scenarios ran"
    );
}

const VALUES: &[&str] = &[
    "0", "1", "0.5", "2", "-1", "1e308", "1e-300", "3 s", "1e16", "100", "n", "k * 2",
];
const RATES: &[&str] = &[
    "k",
    "1",
    "0",
    "k / 1 s",
    "1e16",
    "max(k, 0.1)",
    "if t < 1 s then 1 else k",
    "step(t - 1 s) * k",
    "1 / k",
    "k ^ 2",
    "floor(k)",
];

fn pick<'a>(g: &mut Gen, xs: &[&'a str]) -> &'a str {
    xs[g.below(xs.len())]
}

/// One scenario: 1-3 parameters, a species family and a scalar, 1-4 reactions, maybe a
/// timed change, an experiment with a small event cap.
fn generate(g: &mut Gen) -> String {
    let mut out = format!(
        "param k = {}\nparam n = {}\n",
        pick(g, VALUES),
        1 + g.below(4)
    );
    if g.below(2) == 0 {
        out += &format!("param extra = {}\n", pick(g, VALUES));
    }
    out += &format!(
        "species X = {}\nspecies C[i in 1..n] = {}\n",
        g.below(20),
        g.below(5)
    );
    for r in 0..1 + g.below(4) {
        let (lhs, rhs) = match g.below(5) {
            0 => ("0".to_string(), "X".to_string()),
            1 => ("X".to_string(), "0".to_string()),
            2 => (format!("{} X", 1 + g.below(3)), "C[1]".to_string()),
            3 => ("X + C[1]".to_string(), format!("{} C[1]", 1 + g.below(3))),
            _ => ("C[1]".to_string(), "X".to_string()),
        };
        let law = if g.below(4) == 0 {
            "propensity"
        } else {
            "rate"
        };
        out += &format!("reaction r{r}: {lhs} -> {rhs} {law} {}\n", pick(g, RATES));
    }
    if g.below(3) == 0 {
        out += &format!("at {} s: k = {}\n", g.below(3), pick(g, VALUES));
    }
    out += &format!(
        "experiment {{\n  replicates {}\n  seed {}\n  stop when X >= {} or t >= {} s\n",
        1 + g.below(3),
        g.below(1000),
        1 + g.below(50),
        1 + g.below(5)
    );
    if g.below(2) == 0 {
        out += &format!("  sweep k in [{}, {}]\n", pick(g, VALUES), pick(g, VALUES));
    }
    if g.below(2) == 0 {
        out += &format!(
            "  sample every {}\n",
            pick(g, &["0.5 s", "1 s", "0.1 s", "1e-9 s"])
        );
    }
    if g.below(2) == 0 {
        out += "  observe x = X\n  observe ratio = X / sum(C)\n";
    }
    out + "  ssa { max_events = 20000 }\n}\n"
}

/// Check, lint, prepare and run one generated file; whether it ran.
fn run_generated(case: usize, text: String) -> bool {
    let path = common::root().join(format!("scenarios/generated_{case}.swarm"));
    let Ok(loaded) = swarmlang::loader::load_source(&path, text) else {
        return false;
    };
    let checked = swarmlang::check::check(&loaded);
    let linted = swarmlang::lint::lint(&checked);
    let _ = swarmlang::diagnostic::render(&loaded.sources, &linted, false);
    if checked.has_errors() {
        return false;
    }
    let Ok(x) = swarmlang::experiment::prepare(&checked.model, &Default::default()) else {
        return false;
    };
    if let Ok(r) = swarmlang::experiment::run(&x, 1, false) {
        let s = swarmlang::experiment::summary::summarise_all(&x, &r);
        let _ = swarmlang::experiment::summary::render("generated", &x, &s);
        let _ = swarmlang::experiment::summary::warnings(&x, &r);
    }
    true
}
