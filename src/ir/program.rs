//! A behaviour compiled for agents (robots on the kilobot back-end, point agents on the
//! points back-end): states, rules with compiled rate expressions, and how the agent
//! shares, estimates and moves after a rule. Built by `lower::agents`, run by
//! `agents::decide` and the back-ends.

use crate::ir::Ex;
use crate::rng::Stream;

/// A behaviour compiled for robots: its states (the plan's species, in order), the robots
/// starting in each, and its transitions as rules with compiled rate expressions.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    pub states: Vec<String>,
    pub initial: Vec<i64>,
    /// Decision-update period, ticks.
    pub update_ticks: f64,
    /// Broadcast period, ticks.
    pub broadcast_ticks: f64,
    /// A rule with rate r fires with probability min(1, scale * r) at an update.
    pub scale: f64,
    pub estimate: Option<EstimateSpec>,
    pub rules: Vec<Rule>,
    /// Per state, the rules leaving it that can fire, in rule order (derived from `rules`;
    /// a rate that is a constant <= 0 is left out).
    pub rules_from: Vec<Vec<u32>>,
    /// Per state, `rules_from` by trigger, in rule order (derived: see [`StateRules::of`]).
    pub by_trigger: Vec<StateRules>,
    /// The site a state stands for (from the discovery rules into it), if any.
    pub state_site: Vec<Option<usize>>,
    /// Per state: the probability that a robot in it sends its message at a broadcast
    /// (over the context `[own estimate]`); `None` never sends.
    pub share: Vec<Option<Ex>>,
    /// `combine by coin`: see `agents::decide`.
    pub combine_by_coin: bool,
    /// `reestimate own option`: finding its own option again refreshes the estimate.
    pub reestimate: bool,
    /// `listen while resampling`: an agent on its way to resample still takes message
    /// rules (only those: see `agents::decide::decide_social`).
    pub listen_while_resampling: bool,
    /// Per state, the LED colour a robot shows in it (off when `None`; kilobot only).
    pub leds: Vec<Option<Rgb>>,
    /// The robot's memory (`memory visits = 0`): names and starting values. Memory k is
    /// slot `2 + k` of a rule's context.
    pub memory: Vec<(String, f64)>,
    /// The back-end inputs the behaviour reads (catalogue names, e.g. `site`), in the
    /// order of their slots: input k is `Ex::Context(INPUT_SLOTS_FROM + k)`. The back-end
    /// writes them into every robot's context before its controller runs.
    pub inputs: Vec<String>,
    /// `quantise percent`: probabilities are drawn as `P * 100 > rand() % 100` (see
    /// `agents::decide::probability`).
    pub percent: bool,
    /// Per state, what a robot does on entering it (`entry S: ...`), in order.
    pub entry: Vec<Vec<Action>>,
    /// Per state, what it repeats while it stays (`while S: ...`), after its entry actions.
    pub during: Vec<Vec<Action>>,
}

/// The rules that can leave one state, by the trigger that lets them fire (each list in
/// rule order), so that a decision update reads only the rules of the group it draws for.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StateRules {
    /// Spontaneous and `on arrival` rules.
    pub spontaneous: Vec<u32>,
    /// Rules taken on a discovery.
    pub discovery: Vec<u32>,
    /// Rules taken on a message.
    pub message: Vec<u32>,
}

impl StateRules {
    /// Per state, its rules of `rules_from` by trigger (step and ARK rules are in none).
    pub fn of(rules: &[Rule], rules_from: &[Vec<u32>]) -> Vec<StateRules> {
        let group = |from: &[u32], pick: fn(RuleTrigger) -> bool| -> Vec<u32> {
            let keep = |k: &&u32| pick(rules[**k as usize].trigger);
            from.iter().filter(keep).copied().collect()
        };
        rules_from
            .iter()
            .map(|from| StateRules {
                spontaneous: group(from, |t| {
                    matches!(t, RuleTrigger::Spontaneous | RuleTrigger::Arrival)
                }),
                discovery: group(from, |t| matches!(t, RuleTrigger::Discovery(_))),
                message: group(from, |t| matches!(t, RuleTrigger::Message(_))),
            })
            .collect()
    }
}

/// The most memory entries a behaviour may declare.
pub const MAX_MEMORY: usize = 8;
/// The context slot of memory entry 0 (slots 0 and 1 are the two estimates, see
/// [`Rule::rate`]); memory m is `Ex::Context(MEMORY_SLOTS_FROM + m)`.
pub const MEMORY_SLOTS_FROM: u32 = 2;
/// The most back-end inputs one behaviour may read.
pub const MAX_INPUTS: usize = 16;
/// The context slot of input 0: after every memory slot, so that a behaviour without
/// inputs evaluates over the same (short) context as before inputs existed.
pub const INPUT_SLOTS_FROM: u32 = MEMORY_SLOTS_FROM + MAX_MEMORY as u32;
/// The length of the context a robot evaluates its expressions over: two estimates, its
/// memory and its inputs.
pub const CONTEXT: usize = INPUT_SLOTS_FROM as usize + MAX_INPUTS;
/// `Rule::to` of an `A -> return` rule: the state the last interrupt left.
pub const RETURN: u32 = u32::MAX;

/// One action of a state's `entry` or `while` list.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Show this colour until the robot changes state.
    Led(Rgb),
    /// Show the colour these channels give, evaluated over the robot's context when the
    /// action runs (rounded, clamped to 0..3): `led rgb(led_red, led_green, led_blue)`
    /// keeps the colour the ARK last saw.
    LedOf(Box<[Ex; 3]>),
    /// Memory k becomes the value (over the robot's context).
    Set(u32, Ex),
    /// Enter this state (its entry actions start).
    Go(u32),
    /// Drive the motors until the end.
    Move { motion: Move, end: End },
}

#[derive(Clone, Debug, PartialEq)]
pub enum Move {
    Forward,
    Stop,
    /// One-wheel pivot: left (counter-clockwise) if true; `None`: a fair coin each time.
    Pivot(Option<bool>),
    /// Pivot toward this angle (radians, counter-clockwise, robot frame, over the robot's
    /// context): its sign gives the side (a fair coin at exactly pi), its size the time.
    Toward(Ex),
}

#[derive(Clone, Debug, PartialEq)]
pub enum End {
    /// For ever (a `Toward` pivot: until it faces the angle).
    Open,
    /// For this many seconds (over the robot's context, evaluated when the action starts).
    For(Ex),
    /// For a time uniform in [lo, hi] seconds, drawn when the action starts.
    Uniform(f64, f64),
    /// Until the condition holds (checked at every control step).
    Until(Ex),
}

/// An LED colour, 2 bits per channel (0..3), as a Kilobot's `RGB(r, g, b)`.
pub type Rgb = [u8; 3];

/// The named LED colours (`red` is what the ARK reads as a GPS request).
pub const COLOURS: [(&str, Rgb); 8] = [
    ("off", [0, 0, 0]),
    ("red", [3, 0, 0]),
    ("green", [0, 3, 0]),
    ("blue", [0, 0, 3]),
    ("yellow", [3, 3, 0]),
    ("magenta", [3, 0, 3]),
    ("cyan", [0, 3, 3]),
    ("white", [3, 3, 3]),
];

pub const RED: Rgb = [3, 0, 0];

/// A colour's name, or `rgb(r g b)` for an unnamed one (no commas: it goes into CSV).
pub fn colour_name(c: Rgb) -> String {
    match COLOURS.iter().find(|(_, rgb)| *rgb == c) {
        Some((name, _)) => name.to_string(),
        None => format!("rgb({} {} {})", c[0], c[1], c[2]),
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimateSpec {
    pub noise: f64,
    pub low: f64,
    pub high: f64,
    /// Estimates are rounded down to a multiple of this (0 = exact).
    pub step: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Rule {
    pub name: String,
    pub from: u32,
    pub to: u32,
    pub trigger: RuleTrigger,
    /// The rate, over the robot's context: `Ex::Context(0)` is its own quality estimate
    /// (for a discovery, that of the site found, and then `Ex::Context(1)` its own),
    /// `Ex::Context(1)` the sender's, `Ex::Context(2 + k)` memory k.
    pub rate: Ex,
    pub after: Option<AfterSpec>,
    /// `after ... set`: memory k becomes the value (over the context, memory as it was).
    pub sets: Vec<(u32, Ex)>,
    /// `when COND`: the rule applies only where this holds.
    pub condition: Option<Ex>,
    /// `rate` is a probability (`probability p`, or 1 without a law): clipped to [0, 1],
    /// never scaled.
    pub probability: bool,
    /// Taken from another state (`any -> S`), it remembers that state for `return`.
    pub interrupt: bool,
    /// The transition in the source (for diagnostics).
    pub span: crate::span::Span,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RuleTrigger {
    Spontaneous,
    /// The robot has found this site (an ARK discovery message).
    Discovery(usize),
    /// The robot's last message came from a robot in this state.
    Message(u32),
    /// The robot has reached its navigation goal since its last update (`on arrival`).
    Arrival,
    /// `when COND` alone: considered at every control step.
    Step,
    /// `on ark message`: considered at a control step where an ARK message arrived.
    Ark,
}

impl RuleTrigger {
    /// Considered at every control step (not at decision updates).
    pub fn is_step(self) -> bool {
        matches!(self, RuleTrigger::Step | RuleTrigger::Ark)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AfterSpec {
    /// Go (by GPS) to a random point at least this far away, m.
    GoAway(f64),
    /// Go (by GPS) to this point, m.
    GoTo(f64, f64),
    /// Go to the new state's site and estimate its quality there.
    Resample,
}

impl Program {
    /// Whether a robot's messages can change anything: some rule is taken on a message
    /// from another robot (its sender's state and estimate). Without one, robots need not
    /// exchange messages at all.
    pub fn listens(&self) -> bool {
        self.rules
            .iter()
            .any(|r| matches!(r.trigger, RuleTrigger::Message(_)))
    }

    /// The first thing a back-end without motors, inputs or step rules cannot run, named
    /// for its diagnostic, with the transition's span when one is to blame.
    pub fn controller_feature(&self) -> Option<(&'static str, Option<crate::span::Span>)> {
        if let Some(r) = self.rules.iter().find(|r| r.trigger.is_step()) {
            return Some(("a `when` or `on ark message` transition", Some(r.span)));
        }
        if let Some(r) = self.rules.iter().find(|r| r.interrupt || r.to == RETURN) {
            return Some(("an `any` or `return` transition", Some(r.span)));
        }
        if !self.inputs.is_empty() {
            return Some(("a robot input", None));
        }
        if self.entry.iter().chain(&self.during).any(|a| !a.is_empty()) {
            return Some(("`entry` or `while` actions", None));
        }
        None
    }

    /// Each agent's starting state: the initial counts (state 0 for any agents beyond
    /// them), in a uniformly random agent order.
    pub fn starting_states(&self, agents: usize, rng: &mut Stream) -> Vec<u32> {
        let mut states: Vec<u32> = self
            .initial
            .iter()
            .enumerate()
            .flat_map(|(s, &n)| std::iter::repeat_n(s as u32, n.max(0) as usize))
            .collect();
        states.resize(agents, 0);
        for i in (1..states.len()).rev() {
            let j = ((rng.uniform() * (i + 1) as f64) as usize).min(i);
            states.swap(i, j);
        }
        states
    }
}
