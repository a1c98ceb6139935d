//! Nanoseconds per reaction event of the SSA engine on the CDCI network (n = 6, S = 200),
//! against rebop's `define_system!` macro on the same constant network.
//!
//! Run with `cargo bench --bench ssa`. Optional environment variables:
//! * `SSA_BENCH_SECS` — wall-time budget of one measurement round (default 1.0 s);
//! * `SSA_BENCH_ROUNDS` — rounds per row (default 3); the table shows the median round and
//!   the fastest one.
//! * `SSA_BENCH_FILTER` — only run rows whose label contains this text.
//! * `SSA_BENCH_REPLICATES` — run exactly this many replicates per round instead of a time
//!   budget: the same work on every run, for instruction counts under
//!   `valgrind --tool=callgrind --toggle-collect='*swarm_round*'` (or `'*rebop_round*'`).
//!
//! Every row runs whole replicates, one seeded stream each, on one thread, and divides the
//! wall time by the number of events fired. Setup (parsing, checking, lowering,
//! `Network::new`) is done once per row, outside the timed region; `Engine::new(..).run`
//! (a new engine per replicate) is inside it, as in real use. The rows' rounds run in
//! turn (round 1 of every row, then round 2, ...), so a change of the machine's speed
//! during the run falls on every row alike; each ratio line gives the ratio of the
//! medians and the median and range of the ratios of rounds run side by side.

use std::hint::black_box;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use swarmlang::backend::ssa::{Engine, Network};
use swarmlang::experiment::{Overrides, prepare};
use swarmlang::ir::Plan;
use swarmlang::rng::Stream;

const S: f64 = 200.0;
const QUORUM: i64 = 160; // 0.8 * S

// ---------------------------------------------------------------------------------------
// swarmlang

fn plan_for(schedule: u32, stop: &str) -> Plan {
    let text = format!(
        "import stdlib/decision/cdci with {{ n = 6, r = 100, schedule = {schedule} }}\n\
         experiment {{\n  backend ssa\n  replicates 1\n  seed 1\n  stop when {stop}\n}}\n"
    );
    // The file need not exist: the text is given, and `stdlib/` imports resolve from the
    // crate's own stdlib folder.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/cdci_bench.swarm");
    let loaded = match swarmlang::loader::load_source(&path, text) {
        Ok(l) => l,
        Err((_, e)) => panic!("bench scenario does not load: {e:?}"),
    };
    let checked = swarmlang::check::check(&loaded);
    assert!(
        !checked.has_errors(),
        "bench scenario does not check: {:?}",
        checked.diagnostics
    );
    let experiment = match prepare(&checked.model, &Overrides::default()) {
        Ok(x) => x,
        Err(e) => panic!("bench scenario does not lower: {e:?}"),
    };
    let plan = experiment.conditions.into_iter().next().unwrap().plan;
    assert_eq!(plan.net.reactions.len(), 48, "CDCI n = 6 has 48 reactions");
    assert_eq!(plan.net.species.len(), 7);
    assert_eq!(plan.net.species[0], "U", "species order U, C[1..6]");
    plan
}

struct Round {
    elapsed: Duration,
    events: u64,
    replicates: u64,
    /// Replicates that reached the quorum max(C) >= 0.8 S.
    quorum: u64,
    /// Sum of stop times.
    time: f64,
}

impl Round {
    fn ns_per_event(&self) -> f64 {
        self.elapsed.as_nanos() as f64 / self.events as f64
    }
}

/// How long a round lasts: a wall-time budget, or a fixed number of replicates.
#[derive(Clone, Copy)]
enum Budget {
    Time(Duration),
    Replicates(u64),
}

impl Budget {
    fn more(self, start: Instant, done: u64) -> bool {
        match self {
            Budget::Time(d) => start.elapsed() < d,
            Budget::Replicates(n) => done < n,
        }
    }
}

/// Run replicates k = first, first + 1, ... until the budget is spent. Never inlined, so
/// callgrind can count exactly the timed region.
#[inline(never)]
fn swarm_round(plan: &Plan, net: &Network, first: u64, budget: Budget) -> Round {
    let mut r = Round {
        elapsed: Duration::ZERO,
        events: 0,
        replicates: 0,
        quorum: 0,
        time: 0.0,
    };
    let start = Instant::now();
    let mut k = first;
    while budget.more(start, r.replicates) {
        let mut rng = Stream::new(2024, 0, k);
        let res = Engine::new(plan, net)
            .run(&mut rng)
            .expect("replicate runs");
        let res = black_box(res);
        r.events += res.events;
        r.replicates += 1;
        r.time += res.stop_time;
        if res.final_state[1..].iter().any(|&c| c >= QUORUM) {
            r.quorum += 1;
        }
        k += 1;
    }
    r.elapsed = start.elapsed();
    r
}

// ---------------------------------------------------------------------------------------
// rebop: the same 48 reactions, in the same order as the lowered plan (discover[1..6],
// abandon[1..6], recruit[1..6], inhibit[i, j != i]). rebop's mass action is
// rate * product of reactant counts, with no system size, so the bimolecular constants are
// ours divided by S: h v_i / S with h = r k = 100 (5 for option 1, 4.5 for the others).

macro_rules! cdci_rebop {
    // `$d1` and `$rate1` both come from the caller, so the rate may name the parameter
    // (macro hygiene keeps local names from different expansions apart).
    ($name:ident, $d1:ident, $rate1:expr) => {
        rebop::define_system! {
            $d1 d a1 a h1 h;
            $name { U, C1, C2, C3, C4, C5, C6 }
            discover_1: U => C1 @ $rate1
            discover_2: U => C2 @ d
            discover_3: U => C3 @ d
            discover_4: U => C4 @ d
            discover_5: U => C5 @ d
            discover_6: U => C6 @ d
            abandon_1: C1 => U @ a1
            abandon_2: C2 => U @ a
            abandon_3: C3 => U @ a
            abandon_4: C4 => U @ a
            abandon_5: C5 => U @ a
            abandon_6: C6 => U @ a
            recruit_1: C1 + U => C1 + C1 @ h1
            recruit_2: C2 + U => C2 + C2 @ h
            recruit_3: C3 + U => C3 + C3 @ h
            recruit_4: C4 + U => C4 + C4 @ h
            recruit_5: C5 + U => C5 + C5 @ h
            recruit_6: C6 + U => C6 + C6 @ h
            inhibit_1_2: C1 + C2 => C1 + U @ h1
            inhibit_1_3: C1 + C3 => C1 + U @ h1
            inhibit_1_4: C1 + C4 => C1 + U @ h1
            inhibit_1_5: C1 + C5 => C1 + U @ h1
            inhibit_1_6: C1 + C6 => C1 + U @ h1
            inhibit_2_1: C2 + C1 => C2 + U @ h
            inhibit_2_3: C2 + C3 => C2 + U @ h
            inhibit_2_4: C2 + C4 => C2 + U @ h
            inhibit_2_5: C2 + C5 => C2 + U @ h
            inhibit_2_6: C2 + C6 => C2 + U @ h
            inhibit_3_1: C3 + C1 => C3 + U @ h
            inhibit_3_2: C3 + C2 => C3 + U @ h
            inhibit_3_4: C3 + C4 => C3 + U @ h
            inhibit_3_5: C3 + C5 => C3 + U @ h
            inhibit_3_6: C3 + C6 => C3 + U @ h
            inhibit_4_1: C4 + C1 => C4 + U @ h
            inhibit_4_2: C4 + C2 => C4 + U @ h
            inhibit_4_3: C4 + C3 => C4 + U @ h
            inhibit_4_5: C4 + C5 => C4 + U @ h
            inhibit_4_6: C4 + C6 => C4 + U @ h
            inhibit_5_1: C5 + C1 => C5 + U @ h
            inhibit_5_2: C5 + C2 => C5 + U @ h
            inhibit_5_3: C5 + C3 => C5 + U @ h
            inhibit_5_4: C5 + C4 => C5 + U @ h
            inhibit_5_6: C5 + C6 => C5 + U @ h
            inhibit_6_1: C6 + C1 => C6 + U @ h
            inhibit_6_2: C6 + C2 => C6 + U @ h
            inhibit_6_3: C6 + C3 => C6 + U @ h
            inhibit_6_4: C6 + C4 => C6 + U @ h
            inhibit_6_5: C6 + C5 => C6 + U @ h
        }
    };
}

/// rebop's macro keeps no event count. The macro evaluates every rate expression once per
/// loop iteration, and each call of `advance_until` runs exactly one iteration that fires
/// nothing (the one whose candidate time passes `tmax`), so a counter in the first rate gives
/// events = iterations - calls. The counted system is a second copy; timings come from the
/// uncounted one, and the same seeds give the same trajectories (checked), so its event
/// counts are exact for the timed runs.
static ITERATIONS: AtomicU64 = AtomicU64::new(0);

#[inline(always)]
fn tick() {
    // A plain load + store (no locked read-modify-write): single-threaded use only.
    ITERATIONS.store(ITERATIONS.load(Ordering::Relaxed) + 1, Ordering::Relaxed);
}

cdci_rebop!(CdciRebop, d1, d1);
cdci_rebop!(CdciRebopCounted, d1, {
    tick();
    d1
});

macro_rules! rebop_setup {
    ($ty:ident, $seed:expr) => {{
        let h = 100.0; // r k
        let (v1, v) = (10.0, 9.0);
        let mut p = $ty::with_parameters(v1, v, 1.0 / v1, 1.0 / v, h * v1 / S, h * v / S);
        p.seed($seed);
        p.U = S as isize;
        p
    }};
}

/// How a rebop replicate stops: at `t_end` only, or also when max(C) >= quorum, checked
/// every `check` seconds (rebop's macro cannot stop on a state condition).
#[derive(Clone, Copy)]
enum RebopStop {
    Time(f64),
    QuorumEvery { check: f64, t_end: f64 },
}

macro_rules! rebop_replicate {
    ($p:expr, $stop:expr, $calls:expr) => {{
        let p = &mut $p;
        match $stop {
            RebopStop::Time(t_end) => {
                p.advance_until(t_end);
                $calls += 1;
            }
            RebopStop::QuorumEvery { check, t_end } => {
                let mut step = 1u32;
                loop {
                    let t = (step as f64 * check).min(t_end);
                    p.advance_until(t);
                    $calls += 1;
                    let c = [p.C1, p.C2, p.C3, p.C4, p.C5, p.C6];
                    if t >= t_end || c.iter().any(|&c| c as i64 >= QUORUM) {
                        break;
                    }
                    step += 1;
                }
            }
        }
        [p.U, p.C1, p.C2, p.C3, p.C4, p.C5, p.C6]
    }};
}

fn rebop_seed(k: u64) -> u64 {
    0x5EED_0000 + k
}

/// Timed round with the uncounted system; returns the round (events still 0) and the
/// replicates' final states. Never inlined (see `swarm_round`).
#[inline(never)]
fn rebop_round(stop: RebopStop, first: u64, budget: Budget) -> (Round, Vec<[isize; 7]>) {
    let mut r = Round {
        elapsed: Duration::ZERO,
        events: 0,
        replicates: 0,
        quorum: 0,
        time: 0.0,
    };
    let mut finals = Vec::new();
    let mut calls = 0u64;
    let start = Instant::now();
    let mut k = first;
    while budget.more(start, r.replicates) {
        let mut p = rebop_setup!(CdciRebop, rebop_seed(k));
        let state = black_box(rebop_replicate!(p, stop, calls));
        r.time += p.t;
        finals.push(state);
        r.replicates += 1;
        k += 1;
    }
    r.elapsed = start.elapsed();
    black_box(calls);
    r.quorum = finals
        .iter()
        .filter(|s| s[1..].iter().any(|&c| c as i64 >= QUORUM))
        .count() as u64;
    (r, finals)
}

/// Replay the same seeds with the counted system: exact event counts.
fn rebop_count(stop: RebopStop, first: u64, finals: &[[isize; 7]]) -> u64 {
    let mut calls = 0u64;
    ITERATIONS.store(0, Ordering::Relaxed);
    for (i, expect) in finals.iter().enumerate() {
        let mut p = rebop_setup!(CdciRebopCounted, rebop_seed(first + i as u64));
        let state = rebop_replicate!(p, stop, calls);
        assert_eq!(&state, expect, "counted rebop replay diverged");
    }
    ITERATIONS.load(Ordering::Relaxed) - calls
}

// ---------------------------------------------------------------------------------------
// Driver

struct Row {
    label: String,
    /// Median round's ns/event, fastest round's ns/event.
    median: f64,
    best: f64,
    events_per_rep: f64,
    mean_stop: f64,
    replicates: u64,
    quorum_share: f64,
    note: &'static str,
}

fn summarise(label: &str, rounds: Vec<Round>, note: &'static str) -> Row {
    let mut ns: Vec<f64> = rounds.iter().map(Round::ns_per_event).collect();
    ns.sort_by(f64::total_cmp);
    let events: u64 = rounds.iter().map(|r| r.events).sum();
    let reps: u64 = rounds.iter().map(|r| r.replicates).sum();
    let quorum: u64 = rounds.iter().map(|r| r.quorum).sum();
    let time: f64 = rounds.iter().map(|r| r.time).sum();
    Row {
        label: label.to_string(),
        median: ns[ns.len() / 2],
        best: ns[0],
        events_per_rep: events as f64 / reps as f64,
        mean_stop: time / reps as f64,
        replicates: reps,
        quorum_share: quorum as f64 / reps as f64,
        note,
    }
}

fn env_f64(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    // `cargo bench` passes `--bench`; ignore arguments.
    let secs = env_f64("SSA_BENCH_SECS", 1.0);
    let budget = match env_f64("SSA_BENCH_REPLICATES", 0.0) as u64 {
        0 => Budget::Time(Duration::from_secs_f64(secs)),
        n => Budget::Replicates(n),
    };
    let rounds = env_f64("SSA_BENCH_ROUNDS", 3.0).max(1.0) as usize;
    let filter = std::env::var("SSA_BENCH_FILTER").unwrap_or_default();
    let warm = match budget {
        Budget::Time(_) => Budget::Time(Duration::from_millis(150)),
        Budget::Replicates(_) => Budget::Replicates(1),
    };

    // Every row is a job that runs one round at a time; the rounds of all rows are run in
    // turn (round 1 of every row, then round 2, ...), so that a drift of the machine's speed
    // during the run (a shared host) falls on every row alike, and the per-round ratios
    // below compare rounds run side by side.
    struct Job<'a> {
        label: &'static str,
        note: &'static str,
        /// One round from replicate `first` on.
        round: Box<dyn FnMut(u64, Budget) -> Round + 'a>,
        rounds: Vec<Round>,
        /// The first replicate of the next round.
        next: u64,
    }
    let mut jobs: Vec<Job> = Vec::new();

    let swarm_cases: [(&str, u32, &str); 8] = [
        ("swarmlang const  t>=2", 0, "t >= 2 s"),
        ("swarmlang const  t>=10", 0, "t >= 10 s"),
        (
            "swarmlang const  quorum|t>=10",
            0,
            "max(C) >= 0.8 * S or t >= 10 s",
        ),
        ("swarmlang ramp   t>=10", 1, "t >= 10 s"),
        (
            "swarmlang ramp   quorum|t>=10",
            1,
            "max(C) >= 0.8 * S or t >= 10 s",
        ),
        ("swarmlang step   t>=10", 2, "t >= 10 s"),
        (
            "swarmlang step   quorum|t>=10",
            2,
            "max(C) >= 0.8 * S or t >= 10 s",
        ),
        ("swarmlang step   t>=2 (h=0)", 2, "t >= 2 s"),
    ];
    for (label, schedule, stop) in swarm_cases {
        if !label.contains(&filter) {
            continue;
        }
        let plan = plan_for(schedule, stop);
        let net = Network::new(&plan);
        jobs.push(Job {
            label,
            note: "exact count",
            round: Box::new(move |first, budget| swarm_round(&plan, &net, first, budget)),
            rounds: Vec::new(),
            next: 0,
        });
    }

    let rebop_cases = [
        ("rebop    const  t>=2", RebopStop::Time(2.0)),
        ("rebop    const  t>=10", RebopStop::Time(10.0)),
        (
            "rebop    const  quorum|t>=10",
            RebopStop::QuorumEvery {
                check: 0.01,
                t_end: 10.0,
            },
        ),
    ];
    for (label, stop) in rebop_cases {
        if !label.contains(&filter) {
            continue;
        }
        let note = match stop {
            RebopStop::Time(_) => "exact count (counted replay)",
            RebopStop::QuorumEvery { .. } => "exact count; quorum checked every 0.01 s",
        };
        jobs.push(Job {
            label,
            note,
            round: Box::new(move |first, budget| {
                let (mut r, finals) = rebop_round(stop, first, budget);
                r.events = rebop_count(stop, first, &finals);
                r
            }),
            rounds: Vec::new(),
            next: 0,
        });
    }

    // A warm-up round per row (replicates of its own, not counted), then the rounds in
    // turn, each row's rounds on replicates 0, 1, 2, ...
    for job in &mut jobs {
        (job.round)(1_000_000, warm);
    }
    for _ in 0..rounds {
        for job in &mut jobs {
            let r = (job.round)(job.next, budget);
            job.next += r.replicates;
            job.rounds.push(r);
        }
    }
    let per_round: Vec<(&str, Vec<f64>)> = jobs
        .iter()
        .map(|j| (j.label, j.rounds.iter().map(Round::ns_per_event).collect()))
        .collect();
    let rows: Vec<Row> = jobs
        .into_iter()
        .map(|j| summarise(j.label, j.rounds, j.note))
        .collect();

    let each = match budget {
        Budget::Time(d) => format!("{:.1} s", d.as_secs_f64()),
        Budget::Replicates(n) => format!("{n} replicates"),
    };
    println!(
        "\nCDCI n = 6, S = 200, r = 100 (h = 100); {rounds} rounds of {each} per row, one thread\n"
    );
    println!(
        "{:<32} {:>9} {:>9} {:>12} {:>8} {:>6} {:>7}  events",
        "case", "ns/event", "best", "events/rep", "mean t", "reps", "quorum"
    );
    for r in &rows {
        println!(
            "{:<32} {:>9.1} {:>9.1} {:>12.0} {:>8.3} {:>6} {:>6.0}%  {}",
            r.label,
            r.median,
            r.best,
            r.events_per_rep,
            r.mean_stop,
            r.replicates,
            100.0 * r.quorum_share,
            r.note
        );
    }

    let get = |l: &str| rows.iter().find(|r| r.label == l).map(|r| r.median);
    let rounds_of = |l: &str| {
        per_round
            .iter()
            .find(|(label, _)| *label == l)
            .map(|(_, v)| v)
    };
    // The ratio of the medians, then the median and range of the ratios of rounds run
    // side by side (round i of one row against round i of the other).
    let ratio = |what: &str, a: &str, b: &str| {
        if let (Some(x), Some(y), Some(ra), Some(rb)) = (get(a), get(b), rounds_of(a), rounds_of(b))
        {
            let mut paired: Vec<f64> = ra.iter().zip(rb).map(|(p, q)| p / q).collect();
            paired.sort_by(f64::total_cmp);
            println!(
                "{what:<52} {:>6.2}x   ({x:.1} / {y:.1} ns); rounds side by side: {:.2}x ({:.2}-{:.2}x)",
                x / y,
                paired[paired.len() / 2],
                paired[0],
                paired[paired.len() - 1]
            );
        }
    };
    println!("\nratios of median ns/event");
    ratio(
        "swarmlang / rebop, const t>=2",
        "swarmlang const  t>=2",
        "rebop    const  t>=2",
    );
    ratio(
        "swarmlang / rebop, const t>=10",
        "swarmlang const  t>=10",
        "rebop    const  t>=10",
    );
    ratio(
        "swarmlang / rebop, const quorum|t>=10",
        "swarmlang const  quorum|t>=10",
        "rebop    const  quorum|t>=10",
    );
    ratio(
        "ramp / const, t>=10",
        "swarmlang ramp   t>=10",
        "swarmlang const  t>=10",
    );
    ratio(
        "ramp / const, quorum|t>=10",
        "swarmlang ramp   quorum|t>=10",
        "swarmlang const  quorum|t>=10",
    );
    ratio(
        "step / const, t>=10",
        "swarmlang step   t>=10",
        "swarmlang const  t>=10",
    );
    ratio(
        "step / const, quorum|t>=10",
        "swarmlang step   quorum|t>=10",
        "swarmlang const  quorum|t>=10",
    );
}
