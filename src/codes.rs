//! Every diagnostic code of swarmlang in one table: the checker's errors (SW0xx, no rule
//! name; they cannot be allowed) and the lint rules (SW1xx, each with the name of its rule
//! file in `lint/`). `swarm lint --rules` prints it; `allow SWxxx` is checked against it.
//! A leaf: imports nothing of the crate.

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    Warning,
    Error,
}

/// One stable diagnostic code.
#[derive(Debug)]
pub struct Code {
    pub code: &'static str,
    /// The lint rule's name (`unused-parameter`); `None` for a checker error.
    pub name: Option<&'static str>,
    /// The default severity (checker codes are always errors).
    pub severity: Severity,
    pub summary: &'static str,
}

impl Code {
    /// A lint rule's code, which `allow` may silence; checker errors cannot be.
    pub fn is_lint(&self) -> bool {
        self.name.is_some()
    }
}

pub const CODES: &[Code] = &[
    Code {
        code: "SW000",
        name: None,
        severity: Severity::Error,
        summary: "syntax error",
    },
    Code {
        code: "SW001",
        name: None,
        severity: Severity::Error,
        summary: "undefined name (with a suggestion)",
    },
    Code {
        code: "SW002",
        name: None,
        severity: Severity::Error,
        summary: "duplicate definition",
    },
    Code {
        code: "SW003",
        name: None,
        severity: Severity::Error,
        summary: "wrong number of arguments or indices",
    },
    Code {
        code: "SW004",
        name: None,
        severity: Severity::Error,
        summary: "wrong kind of value (truth value vs number, family vs element)",
    },
    Code {
        code: "SW005",
        name: None,
        severity: Severity::Error,
        summary: "unit mismatch",
    },
    Code {
        code: "SW006",
        name: None,
        severity: Severity::Error,
        summary: "a constant context reads species or time",
    },
    Code {
        code: "SW007",
        name: None,
        severity: Severity::Error,
        summary: "index out of range",
    },
    Code {
        code: "SW008",
        name: None,
        severity: Severity::Error,
        summary: "invalid value (count, size, range, replicates)",
    },
    Code {
        code: "SW009",
        name: None,
        severity: Severity::Error,
        summary: "experiment problem (back-end, stop condition)",
    },
    Code {
        code: "SW010",
        name: None,
        severity: Severity::Error,
        summary: "cannot read the scenario file",
    },
    Code {
        code: "SW011",
        name: None,
        severity: Severity::Error,
        summary: "cannot find or read an imported module",
    },
    Code {
        code: "SW012",
        name: None,
        severity: Severity::Error,
        summary: "import cycle",
    },
    Code {
        code: "SW013",
        name: None,
        severity: Severity::Error,
        summary: "module imported twice",
    },
    Code {
        code: "SW014",
        name: None,
        severity: Severity::Error,
        summary: "definition in terms of itself",
    },
    Code {
        code: "SW015",
        name: None,
        severity: Severity::Error,
        summary: "a transition names a state its behaviour does not have",
    },
    Code {
        code: "SW016",
        name: None,
        severity: Severity::Error,
        summary: "robot behaviour problem (unknown transition, a rate a robot cannot evaluate)",
    },
    Code {
        code: "SW017",
        name: None,
        severity: Severity::Error,
        summary: "world problem (no arena, bad placement, unknown settings block or setting)",
    },
    Code {
        code: "SW018",
        name: None,
        severity: Severity::Error,
        summary: "too many diagnostics: the rest of the file's are counted, not shown (a warning when all of those are warnings)",
    },
    Code {
        code: "SW020",
        name: None,
        severity: Severity::Error,
        summary: "a constant rate is negative or not finite",
    },
    Code {
        code: "SW021",
        name: None,
        severity: Severity::Error,
        summary: "plot problem (a plot of something the run does not record, an unknown axis)",
    },
    Code {
        code: "SW022",
        name: None,
        severity: Severity::Error,
        summary: "nothing to show: an output folder lacks a file a command reads, or a file has nothing to draw",
    },
    Code {
        code: "SW023",
        name: None,
        severity: Severity::Error,
        summary: "field, deposit, box or items problem (unknown key or name, unstable field, a back-end that cannot run it)",
    },
    Code {
        code: "SW024",
        name: None,
        severity: Severity::Error,
        summary: "import chosen by a parameter (`import ... when p == v`) problem: outside the scenario file, a parameter that is not one plain number, a value no import is chosen for",
    },
    Code {
        code: "SW101",
        name: Some("unused-parameter"),
        severity: Severity::Warning,
        summary: "a parameter is never used",
    },
    Code {
        code: "SW102",
        name: Some("unused-species"),
        severity: Severity::Warning,
        summary: "a species takes part in no reaction and is never observed",
    },
    Code {
        code: "SW103",
        name: Some("negative-rate"),
        severity: Severity::Error,
        summary: "a rate or propensity is negative for some value in the sweep",
    },
    Code {
        code: "SW104",
        name: Some("reaction-never-fires"),
        severity: Severity::Warning,
        summary: "a reaction's rate is always zero or it needs a species that is never present",
    },
    Code {
        code: "SW105",
        name: Some("species-never-produced"),
        severity: Severity::Warning,
        summary: "no reaction or timed change ever increases a species",
    },
    Code {
        code: "SW106",
        name: Some("species-never-consumed"),
        severity: Severity::Warning,
        summary: "no reaction ever decreases a species",
    },
    Code {
        code: "SW107",
        name: Some("unused-definition"),
        severity: Severity::Warning,
        summary: "a `let` value or function is never used",
    },
    Code {
        code: "SW108",
        name: Some("stop-reads-time"),
        severity: Severity::Warning,
        summary: "the stop condition reads t other than through affine comparisons",
    },
    Code {
        code: "SW109",
        name: Some("robot-probability-out-of-range"),
        severity: Severity::Warning,
        summary: "on robots, scale x rate can leave [0, 1] for some value in the sweep",
    },
    Code {
        code: "SW110",
        name: Some("input-without-world"),
        severity: Severity::Warning,
        summary: "a kilobot input is read whose world part (a field, items) the experiment does not declare",
    },
    Code {
        code: "SW201",
        name: None,
        severity: Severity::Error,
        summary: "`swarm yield`: a data or parameter file is unreadable or not in its layout (header, cells per row, numbers)",
    },
    Code {
        code: "SW202",
        name: None,
        severity: Severity::Error,
        summary: "`swarm yield`: a value out of range (negative count, bad source id, zero distance, a source given twice)",
    },
    Code {
        code: "SW203",
        name: None,
        severity: Severity::Error,
        summary: "`swarm yield fit`: too few or too flat pairs to fit a source",
    },
    Code {
        code: "SW204",
        name: None,
        severity: Severity::Error,
        summary: "`swarm yield fit`: the fit failed (no congestion in the data, parameters not identifiable, no convergence)",
    },
];

/// The entry for `code`.
pub fn find(code: &str) -> Option<&'static Code> {
    CODES.iter().find(|c| c.code == code)
}
