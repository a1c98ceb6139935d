//! One-line documentation the server shows on hover and in completion: the grammar's
//! keywords and the builtin functions. Tests keep both tables in step with the grammar
//! and with `ir::builtin::NAMES`.

/// (keyword, what it does)
pub const KEYWORDS: &[(&str, &str)] = &[
    (
        "import",
        "import a module: `import stdlib/decision/cdci with { n = 6 }`",
    ),
    ("with", "parameter overrides for an imported module"),
    (
        "allow",
        "accept these lint warnings in this file: `allow SW104`",
    ),
    (
        "param",
        "a parameter with its default: `param n = 6`; `--set n=9` and sweeps change it",
    ),
    ("let", "a named value or family: `let v[i in 1..n] = ...`"),
    ("fn", "a function of its arguments: `fn h(i) = ...`"),
    (
        "size",
        "the system size S of mass action (bimolecular rates are divided by it)",
    ),
    (
        "species",
        "a species with its initial count: `species X = 100`",
    ),
    (
        "reaction",
        "a reaction: `reaction name: A + B -> 2 B rate c`",
    ),
    (
        "rate",
        "mass-action rate constant (the propensity is c times the reactant counts)",
    ),
    ("propensity", "an explicit propensity (used as written)"),
    (
        "at",
        "a timed change: `at 25 s: X = 50`, or a site's position",
    ),
    (
        "behaviour",
        "a robot behaviour: a probabilistic finite state machine",
    ),
    (
        "states",
        "the behaviour's states, with initial counts: `states U = S, C[i in 1..n]`",
    ),
    (
        "transition",
        "a transition between states: `transition t: A -> B [on ...] rate r`",
    ),
    (
        "on",
        "what triggers a transition: `message from X`, `discovery(i)` or `arrival`",
    ),
    (
        "message",
        "triggered by a message from a robot in the given state",
    ),
    ("discovery", "triggered by finding option i: `discovery(i)`"),
    (
        "arrival",
        "triggered when the robot reaches the goal it navigated to",
    ),
    (
        "robot",
        "how the behaviour runs on a robot (agent back-ends)",
    ),
    (
        "update",
        "how often the robot takes a decision step: `update every 50 ticks`",
    ),
    (
        "broadcast",
        "how often the robot sends messages: `broadcast every 32 ticks`",
    ),
    (
        "probability",
        "per-step probability scale of rates, or a share probability",
    ),
    (
        "estimate",
        "a noisy quality estimate: `estimate v noise sigma within 0 to 1`",
    ),
    ("memory", "a number each robot keeps: `memory visits = 0`"),
    (
        "after",
        "what a robot does after a transition: go away, go to, resample, set",
    ),
    ("share", "which states send messages, with what probability"),
    (
        "combine",
        "`combine by coin`: a fair coin picks between a discovery and a message",
    ),
    (
        "reestimate",
        "`reestimate own option`: a fresh estimate on finding one's option again",
    ),
    (
        "listen",
        "`listen while resampling`: still hear messages on the way",
    ),
    ("led", "the LED colour shown in a state"),
    (
        "experiment",
        "the experiment: back-end, swarm, stop, outcomes, sweeps, replicates",
    ),
    (
        "backend",
        "the back-end that runs it: ssa, kilobot or points",
    ),
    ("replicates", "runs per sweep condition"),
    (
        "seed",
        "the master seed (every replicate has its own stream from it)",
    ),
    (
        "sweep",
        "a parameter's values to run: `sweep n in [3, 6]` or `in 0 to 1 step 0.1`",
    ),
    (
        "stop",
        "when a run stops: `stop when max(C) >= 160 or t >= 10`",
    ),
    (
        "outcome",
        "an outcome class: `outcome correct when ...`, `outcome undecided otherwise`",
    ),
    (
        "observe",
        "a named observable recorded on the sampling grid",
    ),
    (
        "sample",
        "the sampling interval of trajectories: `sample every 1 s`",
    ),
    (
        "expect",
        "a result tested by `swarm test`: `expect share(correct) >= 0.9`",
    ),
    (
        "times",
        "`times from T`: outcome times are reported from T on",
    ),
    ("arena", "the arena's size: `arena 2 m by 2 m`"),
    ("robots", "how many robots"),
    (
        "place",
        "where robots start: `place uniform` or `place rings [...] radius r`",
    ),
    (
        "motion",
        "the robots' motion: `random_walk(...)`, `straight` or a motion machine",
    ),
    (
        "site",
        "an option site: `site A at (x, y) radius r quality q`",
    ),
    ("track", "record every robot's position: `track every 1 s`"),
    ("wall", "a wall segment: `wall from (x1, y1) to (x2, y2)`"),
    (
        "rotate",
        "rotate the sites about a point by run: `rotate sites about (x, y) in n steps`",
    ),
    ("for", "a motion state's duration"),
    ("in", "an index range (`i in 1..n`) or a sweep's values"),
    (
        "where",
        "a guard on an index family: `[i in 1..n, j in 1..n where j != i]`",
    ),
    ("if", "`if c then a else b`"),
    ("then", "`if c then a else b`"),
    ("else", "`if c then a else b`"),
    ("and", "logical and"),
    ("or", "logical or"),
    ("not", "logical not"),
    ("true", "the truth value true"),
    ("false", "the truth value false"),
    ("t", "the time since the start of the run"),
    (
        "when",
        "a condition: of a stop, an outcome, an expectation or a motion switch",
    ),
    (
        "otherwise",
        "the outcome of every run no other outcome claims",
    ),
    ("every", "an interval"),
    (
        "within",
        "a range (`within 0.1 to 1`) or a tolerance (`within 5 s +- 1 s`)",
    ),
];

/// (builtin, what it computes)
pub const BUILTINS: &[(&str, &str)] = &[
    ("exp", "e to the power x"),
    ("log", "natural logarithm"),
    ("sqrt", "square root"),
    ("abs", "absolute value"),
    ("sin", "sine of an angle in radians"),
    ("cos", "cosine of an angle in radians"),
    (
        "min",
        "the smallest argument, or the smallest element of a family",
    ),
    (
        "max",
        "the largest argument, or the largest element of a family",
    ),
    ("clamp", "`clamp(x, lo, hi)`: x limited to [lo, hi]"),
    (
        "step",
        "Heaviside step: 1 when the argument is >= 0, else 0",
    ),
    ("ramp", "unit ramp: clamp(x, 0, 1)"),
    ("floor", "the largest whole number <= x"),
    ("round", "the nearest whole number, halves away from zero"),
    ("sum", "the sum of a family's elements"),
    ("argmax", "the index of a family's largest element"),
    ("argmin", "the index of a family's smallest element"),
    (
        "average",
        "`average(x, W)`: the mean of x over the last W of the run (agent back-ends)",
    ),
    (
        "bit",
        "`bit(x, k)`: bit k (from 0) of a bitmask such as a sector sensor, 0 or 1",
    ),
    (
        "direction",
        "`direction(k, n)`: the angle 2 pi k / n of sector k of n, wrapped into (-pi, pi]",
    ),
];

pub fn keyword(word: &str) -> Option<&'static str> {
    KEYWORDS.iter().find(|(k, _)| *k == word).map(|(_, d)| *d)
}

pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTINS.iter().find(|(k, _)| *k == name).map(|(_, d)| *d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::cst::grammar;

    #[test]
    fn every_documented_keyword_is_in_the_grammar() {
        for (k, _) in KEYWORDS {
            assert!(
                grammar().words.contains(*k),
                "`{k}` is not a word of the grammar"
            );
        }
    }

    #[test]
    fn every_builtin_is_documented() {
        let names: Vec<&str> = crate::ir::builtin::NAMES.iter().map(|(n, _)| *n).collect();
        let documented: Vec<&str> = BUILTINS.iter().map(|(n, _)| *n).collect();
        assert_eq!(names, documented);
    }
}
