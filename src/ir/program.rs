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
}

/// The most memory entries a behaviour may declare.
pub const MAX_MEMORY: usize = 8;
/// The context slot of memory entry 0 (slots 0 and 1 are the two estimates, see
/// [`Rule::rate`]); memory m is `Ex::Context(MEMORY_SLOTS_FROM + m)`.
pub const MEMORY_SLOTS_FROM: u32 = 2;
/// The context slot of input 0: the named values a back-end's world writes for each robot
/// (its virtual sensors, `ir::catalogue::Input`); input k is
/// `Ex::Context(INPUT_SLOTS_FROM + k)`.
pub const INPUT_SLOTS_FROM: u32 = MEMORY_SLOTS_FROM + MAX_MEMORY as u32;
/// The most inputs a back-end may declare.
pub const MAX_INPUTS: usize = 16;
/// The length of the context a robot evaluates its expressions over: two estimates, its
/// memory and its inputs.
pub const CONTEXT: usize = INPUT_SLOTS_FROM as usize + MAX_INPUTS;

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
