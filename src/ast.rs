//! The abstract syntax tree of a scenario file, exactly as written (names unresolved, units
//! as literals). Produced by [`crate::syntax`], consumed by [`crate::check`].
//! Front end: may import the foundation.

use crate::span::{Span, Spanned};
use crate::units::Dim;

pub type Ident = Spanned<String>;
pub type Expr = Spanned<ExprKind>;

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A number in base units (seconds, metres) with its dimension.
    Number(f64, Dim),
    Bool(bool),
    Time,
    Name(String),
    /// `C[i, j]`: an element of a species or `let` family.
    Index(Ident, Vec<Expr>),
    Call(Ident, Vec<Expr>),
    Unary(UnaryOp, Box<Expr>),
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    If(Box<Expr>, Box<Expr>, Box<Expr>),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnaryOp {
    Neg,
    Not,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    And,
    Or,
}

impl BinaryOp {
    pub fn is_comparison(self) -> bool {
        matches!(
            self,
            Self::Eq | Self::Ne | Self::Lt | Self::Le | Self::Gt | Self::Ge
        )
    }
    pub fn is_logical(self) -> bool {
        matches!(self, Self::And | Self::Or)
    }
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Add => "+",
            Self::Sub => "-",
            Self::Mul => "*",
            Self::Div => "/",
            Self::Pow => "^",
            Self::Eq => "==",
            Self::Ne => "!=",
            Self::Lt => "<",
            Self::Le => "<=",
            Self::Gt => ">",
            Self::Ge => ">=",
            Self::And => "and",
            Self::Or => "or",
        }
    }
}

/// `i in 1..n`
#[derive(Clone, Debug, PartialEq)]
pub struct Binder {
    pub name: Ident,
    pub lo: Expr,
    pub hi: Expr,
}

/// `[i in 1..n, j in 1..n where j != i]`
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Binders {
    pub vars: Vec<Binder>,
    pub guard: Option<Expr>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SpeciesRef {
    pub name: Ident,
    pub indices: Vec<Expr>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    pub coefficient: Option<Expr>,
    pub species: SpeciesRef,
}

#[derive(Clone, Debug, PartialEq)]
pub enum RateLaw {
    /// `rate c`: mass action with constant c (see the language reference for the convention).
    MassAction(Expr),
    /// `propensity a`: the propensity itself.
    Propensity(Expr),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Reaction {
    pub name: Ident,
    pub binders: Binders,
    pub reactants: Vec<Term>,
    pub products: Vec<Term>,
    pub law: RateLaw,
    pub span: Span,
    /// The behaviour transition this reaction was desugared from (robots run it as one).
    pub transition: Option<Box<Transition>>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Assign {
    pub name: Ident,
    pub value: Expr,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Import {
    pub path: Spanned<String>,
    pub overrides: Vec<Assign>,
    /// `when p == v`: the module belongs to the scenario only where parameter `p` is `v`.
    pub when: Option<ImportWhen>,
}

/// The condition of an `import ... when p == v`: a parameter of the importing scenario and
/// one plain number.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportWhen {
    pub param: Ident,
    pub value: f64,
    /// The whole `when p == v`.
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SweepValues {
    List(Vec<Expr>),
    Range {
        from: Box<Expr>,
        to: Box<Expr>,
        step: Box<Expr>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub name: Ident,
    pub values: SweepValues,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub name: Ident,
    /// `None` for `otherwise`.
    pub when: Option<Expr>,
}

#[derive(Clone, Debug, PartialEq, Default)]
pub struct Experiment {
    pub backend: Option<Ident>,
    pub replicates: Option<Expr>,
    pub seed: Option<Expr>,
    pub sweeps: Vec<Sweep>,
    pub stop: Option<Expr>,
    pub outcomes: Vec<Outcome>,
    pub observables: Vec<Assign>,
    pub sample_every: Option<Expr>,
    /// `times from T`: outcome times are reported as t - T.
    pub times_from: Option<Expr>,
    /// `expect ...`: results `swarm test` checks statistically.
    pub expectations: Vec<Expectation>,
    /// `test replicates N with p = v, ...`: the runs `swarm test` makes instead.
    pub test_runs: Vec<TestRun>,
    /// `plot ...`: figures `swarm plot` draws from the run's files.
    pub plots: Vec<PlotEntry>,
    pub world: World,
    pub span: Option<Span>,
}

/// `test replicates 12 with sigma2 = 0`: a reduced run that decides the expectations
/// (its pins work like `--set`).
#[derive(Clone, Debug, PartialEq)]
pub struct TestRun {
    pub replicates: Expr,
    pub pins: Vec<Assign>,
    pub span: Span,
}

/// `expect share(correct) >= 0.95 when n == 3`: a claim about the runs of every condition
/// where `when` holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Expectation {
    pub stat: ExpectStat,
    /// An outcome (for `share`), `decision_time` or an observable (for `mean`).
    pub target: SpeciesRef,
    /// `mean(x at T)`: the observable on the sampling grid at time T.
    pub at: Option<Expr>,
    /// `mean(x at T1 - y at T2)`: what is subtracted from the target in each run.
    pub minus: Option<(SpeciesRef, Option<Expr>)>,
    pub claim: Claim,
    pub when: Option<Expr>,
    pub span: Span,
}

/// `plot share(correct) over n by strategy`, `plot C[i] over t with band`.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotEntry {
    pub y: PlotY,
    /// A swept parameter, or `t` (a name spanned like any other).
    pub over: Ident,
    /// `over x, y`: the second swept parameter of a heat map.
    pub across: Option<Ident>,
    /// One line per value of this swept parameter.
    pub by: Option<Ident>,
    /// `with band`: the 95 % band around a series' mean.
    pub band: bool,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum PlotY {
    /// `share(outcome)` or `mean(decision_time)`, per condition.
    Stat(ExpectStat, Ident),
    /// An observable, species (family) or recorded column, over time.
    Series(SpeciesRef),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExpectStat {
    Share,
    Mean,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Claim {
    /// `>= v`, `> v`, `<= v`, `< v`: (at least?, strict?, v).
    Compare {
        above: bool,
        strict: bool,
        value: Expr,
    },
    /// `within v +- d`.
    Within { centre: Expr, tolerance: Expr },
}

/// `NAME { key = value, ... }`: one back-end's settings block.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingsBlock {
    pub name: Ident,
    pub entries: Vec<Assign>,
}

/// The world of an experiment on an agent back-end: arena, swarm, placement, motion,
/// option sites, walls and each back-end's settings.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct World {
    /// `arena W by H`
    pub arena: Option<(Expr, Expr, Span)>,
    /// `robots N`
    pub robots: Option<Expr>,
    pub place: Option<Placement>,
    pub motion: Option<MotionSpec>,
    pub sites: Vec<Site>,
    /// `NAME { key = value, ... }`: settings of the back-end called NAME, in file order.
    pub settings: Vec<SettingsBlock>,
    /// `track every 1 s`: record every robot's pose on this grid.
    pub track: Option<Expr>,
    /// `wall from (x0, y0) to (x1, y1)`: straight walls inside the arena.
    pub walls: Vec<WallSpec>,
    /// `rotate sites about (x, y) in k steps`: each run turns every site about the point by
    /// a random multiple of 360/k degrees.
    pub rotate: Option<(Expr, Expr, Expr)>,
    /// `at T: option[1] appears, ...`: timed changes of the sites.
    pub changes: Vec<SiteChange>,
    /// `field NAME { ... }`: scalar grid fields over the arena.
    pub fields: Vec<FieldDecl>,
    /// `deposit FIELD AMOUNT while COND | on TRANSITION`.
    pub deposits: Vec<Deposit>,
    /// `box at (x, y) size w by h yaw a`: static wall boxes.
    pub boxes: Vec<BoxSpec>,
    /// `items from SOURCE to DEPOT ...`: ARK-side items and their counters.
    pub items: Option<Items>,
}

/// `world { arena ..., site ..., box ... }`: the world a module describes.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldItem {
    pub world: World,
    pub span: Span,
}

/// `field pheromone { cells = 150 /m, ... }`
#[derive(Clone, Debug, PartialEq)]
pub struct FieldDecl {
    pub name: Ident,
    pub entries: Vec<Assign>,
    pub span: Span,
}

/// `deposit pheromone 250 while led_blue == 3` or `deposit pheromone 250 on drop`
#[derive(Clone, Debug, PartialEq)]
pub struct Deposit {
    pub field: Ident,
    pub amount: Expr,
    pub trigger: DepositTrigger,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum DepositTrigger {
    /// Every ARK cycle while this holds (over the robot's inputs and memory).
    While(Expr),
    /// Once each time the robot takes this transition.
    On(Ident),
}

/// `box at (x, y) size w by h yaw a`
#[derive(Clone, Debug, PartialEq)]
pub struct BoxSpec {
    pub centre: (Expr, Expr),
    pub size: (Expr, Expr),
    pub yaw: Option<Expr>,
    pub span: Span,
}

/// `items from source to depot paths by angle while led_green == 0`
#[derive(Clone, Debug, PartialEq)]
pub struct Items {
    pub source: Ident,
    pub depot: Ident,
    pub paths: Option<(PathRule, Expr)>,
    pub span: Span,
}

/// How robots are assigned to paths (`paths by ...`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathRule {
    /// To the source nearest in polar angle about the depot.
    Angle,
    /// Left or right of the line from the depot to the (one) source.
    Side,
}

/// One timed change of the environment.
#[derive(Clone, Debug, PartialEq)]
pub struct SiteChange {
    pub time: Expr,
    pub kind: SiteChangeKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SiteChangeKind {
    /// The site is absent before the change (and present from it on).
    Appears(SpeciesRef),
    Disappears(SpeciesRef),
    /// The site's quality becomes this value.
    Quality(SpeciesRef, Expr),
    /// The two sites exchange their qualities.
    Swap(SpeciesRef, SpeciesRef),
}

#[derive(Clone, Debug, PartialEq)]
pub struct WallSpec {
    pub from: (Expr, Expr),
    pub to: (Expr, Expr),
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Placement {
    /// `place uniform [margin d]`: uniform in the arena (keeping `d` from the walls), random
    /// headings.
    Uniform { margin: Option<Expr>, span: Span },
    /// `place uniform in (x0, y0) to (x1, y1)`: uniform over a box of the arena (the disc
    /// centres), random headings.
    Within {
        from: Box<(Expr, Expr)>,
        to: Box<(Expr, Expr)>,
        span: Span,
    },
    /// `place rings [4, 8, ...] radius r`: concentric polygons around the arena centre,
    /// radii doubling from `r`, facing the centre.
    Rings {
        counts: Vec<Expr>,
        radius: Expr,
        span: Span,
    },
}

impl Placement {
    pub fn span(&self) -> Span {
        match self {
            Placement::Uniform { span, .. }
            | Placement::Within { span, .. }
            | Placement::Rings { span, .. } => *span,
        }
    }
}

impl MotionSpec {
    pub fn span(&self) -> Span {
        match self {
            MotionSpec::Straight(span) => *span,
            MotionSpec::RandomWalk(w) => w.span,
            MotionSpec::Machine(m) => m.span,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum MotionSpec {
    /// Both motors on for the whole run.
    Straight(Span),
    /// `random_walk(straight, turn_min to turn_max)`: go straight for `straight`, then turn
    /// on the spot (cw or ccw, 50/50) for a duration uniform in [turn_min, turn_max].
    RandomWalk(Box<RandomWalkSpec>),
    /// `motion { walk: forward for 10 s then spin ... }`: a user-defined motion machine.
    Machine(Box<MotionMachine>),
}

/// A motion machine: its states (the first is where robots start) and the decision states
/// that put it into a state.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionMachine {
    pub states: Vec<MotionState>,
    pub whens: Vec<MotionWhen>,
    pub span: Span,
}

/// `name: turn either for uniform(0 s, 4 s) then walk`
#[derive(Clone, Debug, PartialEq)]
pub struct MotionState {
    pub name: Ident,
    pub action: MotorAction,
    /// How long the state lasts and the state after it (`None`: for ever).
    pub then: Option<(Duration, Ident)>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MotorAction {
    Forward,
    /// Turn on the spot; `None` = either way, 50/50 each time the state is entered.
    Turn(Option<TurnSide>),
    Stop,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TurnSide {
    Left,
    Right,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Duration {
    Fixed(Expr),
    /// Uniform in [lo, hi], drawn each time the state is entered.
    Uniform(Expr, Expr),
}

/// `when[i in 1..n]: C[i] -> rest`
#[derive(Clone, Debug, PartialEq)]
pub struct MotionWhen {
    pub binders: Binders,
    pub state: SpeciesRef,
    pub to: Ident,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RandomWalkSpec {
    pub straight: Expr,
    pub turn_min: Expr,
    pub turn_max: Expr,
    pub span: Span,
}

/// `site option[i in 1..n] at (x, y) radius r quality q` (or `at random`)
#[derive(Clone, Debug, PartialEq)]
pub struct Site {
    pub name: Ident,
    pub binders: Binders,
    /// `None` for `at random`: each run places the site uniformly, not overlapping others.
    pub at: Option<(Expr, Expr)>,
    /// `at distance d angle a from other`: `at` holds (d, a), about this site's centre.
    pub about: Option<SpeciesRef>,
    pub shape: SiteShape,
    pub quality: Expr,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SiteShape {
    /// `radius r`: a disc.
    Radius(Expr),
    /// `size w by h`: an axis-aligned rectangle centred at the site's point.
    Size(Expr, Expr),
}

/// `at 25 s: X = 50`
#[derive(Clone, Debug, PartialEq)]
pub struct TimedEvent {
    pub time: Expr,
    pub assignments: Vec<(SpeciesRef, Expr)>,
    pub span: Span,
}

/// `states U = S, C[i in 1..n]`: a state and how many robots start in it (default 0).
#[derive(Clone, Debug, PartialEq)]
pub struct StateDecl {
    pub name: Ident,
    pub binders: Binders,
    pub initial: Option<Expr>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Trigger {
    /// `on message from C[i]`: a robot in this state hears one in `C[i]`.
    Message(SpeciesRef),
    /// `on discovery(i)`: the robot finds option i.
    Discovery(Expr),
    /// `on arrival`: the robot has reached its navigation goal (robot back-ends only).
    Arrival(Span),
    /// `on ark message`: the robot has received an ARK message at this control step.
    Ark(Span),
}

/// `transition name[binders]: A -> B on ... rate r`
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    pub name: Ident,
    pub binders: Binders,
    pub from: SpeciesRef,
    pub to: SpeciesRef,
    pub trigger: Option<Trigger>,
    pub law: RateLaw,
    pub span: Span,
    /// The robot-only parts (`any`, `return`, `when`, `probability`, no law at all).
    pub robot: RobotForm,
}

/// The parts of a transition that only a robot back-end runs. A transition with none of
/// them is also a reaction (the micro-macro link); one with any is not.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RobotForm {
    /// `any -> B`: from every state, remembering the one it interrupts (`from` is then a
    /// placeholder naming `any`).
    pub from_any: Option<Span>,
    /// `A -> return`: back to the state the last `any` transition interrupted (`to` is a
    /// placeholder naming `return`).
    pub to_return: Option<Span>,
    /// `when COND`: checked at every control step.
    pub when: Option<Expr>,
    /// `probability p`: the chance it fires each time it is considered (clipped to [0, 1]).
    pub probability: Option<Expr>,
    /// No `rate`, `propensity` or `probability` was written (`law` is then `rate 1`).
    pub no_law: Option<Span>,
}

impl RobotForm {
    /// Has no reaction-network meaning.
    pub fn is_robot_only(&self) -> bool {
        self.from_any.is_some()
            || self.to_return.is_some()
            || self.when.is_some()
            || self.probability.is_some()
            || self.no_law.is_some()
    }
}

impl Transition {
    /// Runs only on robots (a robot form, or `on ark message`).
    pub fn is_robot_only(&self) -> bool {
        self.robot.is_robot_only() || matches!(self.trigger, Some(Trigger::Ark(_)))
    }

    /// Checked at every control step rather than at decision updates (`when`, `on ark
    /// message`).
    pub fn is_step_rule(&self) -> bool {
        self.robot.when.is_some() || matches!(self.trigger, Some(Trigger::Ark(_)))
    }
}

/// A probabilistic finite state machine.
#[derive(Clone, Debug, PartialEq)]
pub struct Behaviour {
    pub name: Ident,
    pub states: Vec<StateDecl>,
    pub transitions: Vec<Transition>,
    pub robot: Option<RobotBlock>,
}

/// `robot { ... }` inside a behaviour: how it runs on a robot.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RobotBlock {
    /// `update every 50 ticks`: the period of the decision update.
    pub update: Option<Expr>,
    /// `broadcast every 32 ticks`
    pub broadcast: Option<Expr>,
    /// `probability scale D`: a transition with rate r fires with probability D * r.
    pub scale: Option<Expr>,
    pub estimate: Option<Estimate>,
    /// `memory visits = 0`: numbers each robot keeps.
    pub memory: Vec<Memory>,
    pub after: Vec<After>,
    /// `share[i in 1..n]: C[i] probability p`: who sends messages, and how often.
    pub share: Vec<Share>,
    /// `combine by coin`
    pub combine_by_coin: bool,
    /// `reestimate own option`
    pub reestimate: bool,
    /// `listen while resampling`
    pub listen_while_resampling: bool,
    /// `led[i in 1..n]: C[i] cyan`: the LED colour shown in a state.
    pub leds: Vec<Led>,
    /// `quantise percent`: probabilities drawn as `P * 100 > rand() % 100`.
    pub quantise_percent: bool,
    /// `quantise percent when C`: only when the constant C holds (a profile switch).
    pub quantise_when: Option<Expr>,
    /// `entry S: ...` and `while S: ...`: a state's actions.
    pub actions: Vec<StateActions>,
    pub span: Span,
}

/// `entry S: a, b, c` (once, on entering S) or `while S: a, b` (repeated while in S).
#[derive(Clone, Debug, PartialEq)]
pub struct StateActions {
    pub repeat: bool,
    pub binders: Binders,
    pub state: SpeciesRef,
    pub actions: Vec<Action>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// `led red`: the LED shows this colour until the robot changes state.
    Led(LedColour, Span),
    /// `set x = value`: a memory change.
    Set(Ident, Expr),
    /// `go S`: the robot enters state S.
    Go(SpeciesRef),
    /// A motion primitive, and how long it lasts.
    Motion(MotionAction),
}

#[derive(Clone, Debug, PartialEq)]
pub struct MotionAction {
    pub motion: Move,
    pub end: ActionEnd,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Move {
    Forward,
    Stop,
    /// One-wheel pivot (the origin translates); `None` = a fair coin each time.
    Pivot(Option<TurnSide>),
    /// Pivot toward an angle (radians, counter-clockwise, robot frame): the side by its
    /// sign, for as long as turning that far takes (`pivot toward direction(k, 8)`).
    Toward(Expr),
}

#[derive(Clone, Debug, PartialEq)]
pub enum ActionEnd {
    /// No `for` or `until`: for ever (a `pivot toward` ends when it faces the angle).
    Open,
    For(Duration),
    Until(Expr),
}

/// `led[i in 1..n]: C[i] rgb(r, g, b)` or a named colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Led {
    pub binders: Binders,
    pub state: SpeciesRef,
    pub colour: LedColour,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum LedColour {
    Named(Ident),
    /// Channels 0..3 each.
    Rgb(Box<[Expr; 3]>),
}

/// `share[i in 1..n]: C[i] probability v[i]`
#[derive(Clone, Debug, PartialEq)]
pub struct Share {
    pub binders: Binders,
    pub state: SpeciesRef,
    pub probability: Expr,
    pub span: Span,
}

/// `estimate v noise sigma within lo to hi`: on robots, `v[i]` in rates reads the robot's
/// own estimate of option i's quality, drawn from N(quality, sigma^2) and clipped.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    pub name: Ident,
    pub noise: Expr,
    pub low: Expr,
    pub high: Expr,
    /// `step q`: estimates are rounded down to a multiple of q.
    pub step: Option<Expr>,
}

/// `memory visits = 0`: a number each robot keeps, starting at a constant value.
#[derive(Clone, Debug, PartialEq)]
pub struct Memory {
    pub name: Ident,
    pub initial: Expr,
}

/// `after recruit resample` / `after discover go away 50 cm set visits = visits + 1`
#[derive(Clone, Debug, PartialEq)]
pub struct After {
    pub transition: Ident,
    /// Where the robot goes (`None`: it carries on as its motion says).
    pub action: Option<AfterAction>,
    /// `set name = value, ...`: memory changes, all read with the memory as it was.
    pub sets: Vec<(Ident, Expr)>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum AfterAction {
    /// Navigate (by ARK GPS) to a random point at least this far away.
    GoAway(Expr),
    /// Navigate (by ARK GPS) to this point.
    GoTo(Expr, Expr),
    /// Go to the option of the new state to estimate its quality.
    Resample,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Import(Import),
    /// `world { ... }`: world entries merged into the importing scenario's experiment.
    World(Box<WorldItem>),
    Param(Assign),
    Let {
        name: Ident,
        binders: Binders,
        value: Expr,
    },
    Fn {
        name: Ident,
        params: Vec<Ident>,
        body: Expr,
    },
    Size(Expr),
    Species {
        name: Ident,
        binders: Binders,
        initial: Expr,
    },
    Reaction(Reaction),
    At(TimedEvent),
    /// `allow SW104, ...`: lint warnings this file accepts.
    Allow(Vec<Spanned<String>>),
    Behaviour(Box<Behaviour>),
    Experiment(Box<Experiment>),
}

/// One parsed file.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct File {
    pub items: Vec<Item>,
}

impl World {
    /// Every entry of the `NAME { ... }` blocks for back-end `backend`, in file order.
    pub fn settings_of(&self, backend: &str) -> Vec<Assign> {
        self.settings
            .iter()
            .filter(|b| b.name.node == backend)
            .flat_map(|b| b.entries.iter().cloned())
            .collect()
    }
}
