//! One replicate on the points back-end, in DeMaMAS's step order (thesis ch. 5).
//! At the start of each step the sites' timed changes due apply, the agents' positions
//! are taken and the messages of the previous step are what can be heard. Then each agent,
//! in index order:
//!
//! 1. hears one message chosen uniformly among its neighbours' (within `comm_radius`).
//!    DeMaMAS's pair loop checks only the higher-index agent of a pair for being latent,
//!    so a latent agent hears only neighbours of higher index (thesis ch. 5);
//!    `points { latent_hears_higher_index = 1 }` reproduces this, which the thesis's
//!    adaptation times and its communication-range result depend on;
//! 2. senses the sites it has just entered (first entry only: a site is reported again
//!    only after the agent has left it); its own option refreshes its estimate
//!    (`reestimate own option`; 0 if the option has gone), another present option is
//!    what it found;
//! 3. if it is going to resample an option it heard about (*latent*: it sends nothing and
//!    takes no discovery or spontaneous rule; with `listen while resampling` it may still
//!    be recruited by the message it heard, as in DeMaMAS), it heads for the option along
//!    the shortest path and, once within the option's radius, estimates it and resumes
//!    exploring with a random heading; otherwise it runs the decision update
//!    ([`crate::agents::decide`]);
//! 4. moves `step_length` along its heading, which is redrawn uniformly every
//!    `straight_steps` steps (the counter starts at a random phase), wrapping around the
//!    torus or reflecting off the walls;
//! 5. sends its message for the next step, if it shares.
//!
//! Then the state counts are recorded (time = steps done) and the stop condition checked.
//! All randomness comes from the replicate's one stream in a fixed order.

use super::grid::Grid;
use super::setup::PointsSetup;
use super::site_cells::SiteCells;
use crate::agents::decide::{self, Found, Message, View};
use crate::agents::record::Recorder;
use crate::agents::sites::{self, Sites};
use crate::ir::Plan;
use crate::ir::program::{AfterSpec, Program};
use crate::ir::{RunError, RunResult, TrackedRobot};
use crate::rng::Stream;
use std::f64::consts::TAU;

pub fn run_replicate(plan: &Plan, rng: &mut Stream) -> Result<RunResult, RunError> {
    let setup = plan
        .world::<PointsSetup>()
        .ok_or_else(|| RunError::new("the plan has no points world".to_string()))?;
    let mut sim = Sim::new(plan, setup, rng)?;
    sim.run(rng);
    Ok(sim.finish())
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Goal {
    /// Going to resample this site (latent).
    Site(usize),
    /// Going to this point (after `go to` / `go away`), still deciding and sending.
    Point(f64, f64),
}

#[derive(Clone, Debug)]
struct Agent {
    x: f64,
    y: f64,
    /// Unit heading vector.
    hx: f64,
    hy: f64,
    walk: u32,
    state: u32,
    estimate: f64,
    goal: Option<Goal>,
    /// Reached its `go to` / `go away` point since its last decision (`on arrival`).
    arrived: bool,
}

struct Sim<'a> {
    plan: &'a Plan,
    setup: &'a PointsSetup,
    program: &'a Program,
    sites: Sites,
    agents: Vec<Agent>,
    /// Per agent, its memory (`memory x = ...`): agent i's is `memory[i * m..(i + 1) * m]`
    /// for the program's m entries.
    memory: Vec<f64>,
    /// Which sites a point may be inside (`None` with more sites than it holds).
    site_cells: Option<SiteCells>,
    /// With `site_cells`, per agent, the sites it is inside (bit k for site k), for
    /// first-entry sensing ...
    inside_bits: Vec<u64>,
    /// ... and without, per agent and site: is the agent inside the site?
    inside: Vec<bool>,
    /// The sites agents can sense now (present or gone), bit k for site k (with
    /// `site_cells`).
    visible: u64,
    /// The agents at their positions at the start of the step; those with a message out
    /// (from the last step) can be heard.
    grid: Grid,
    messages: Vec<Option<Message>>,
    next_messages: Vec<Option<Message>>,
    counts: Vec<i64>,
    step: u64,
    recorder: Recorder<'a>,
}

impl<'a> Sim<'a> {
    fn new(plan: &'a Plan, setup: &'a PointsSetup, rng: &mut Stream) -> Result<Sim<'a>, RunError> {
        let program = &setup.program;
        let mut specs = setup.sites.clone();
        sites::place_random(&mut specs, setup.width, setup.height, setup.torus, rng)?;
        let sites = Sites::new(specs, &setup.site_events);
        let states = program.starting_states(setup.agents, rng);
        let mut counts = vec![0; plan.net.species.len()];
        let agents: Vec<Agent> = states
            .iter()
            .map(|&state| {
                counts[state as usize] += 1;
                let (x, y) = (rng.uniform() * setup.width, rng.uniform() * setup.height);
                let angle = rng.uniform() * TAU;
                let walk = ((rng.uniform() * setup.straight_steps as f64) as u32)
                    .min(setup.straight_steps - 1);
                let estimate = match program.state_site[state as usize] {
                    Some(k) if sites.visible(k) && !sites.gone(k) => {
                        decide::sense(Some(program), sites.specs[k].quality, rng)
                    }
                    _ => 0.0,
                };
                Agent {
                    x,
                    y,
                    hx: angle.cos(),
                    hy: angle.sin(),
                    walk,
                    state,
                    estimate,
                    goal: None,
                    arrived: false,
                }
            })
            .collect();
        let n = agents.len();
        // Nothing has been sensed yet: an agent that starts on a site finds it at step 1.
        let site_cells = SiteCells::new(&sites.specs, setup.width, setup.height, setup.torus);
        let (inside_bits, inside) = match site_cells {
            Some(_) => (vec![0; n], vec![]),
            None => (vec![], vec![false; n * sites.specs.len()]),
        };
        let visible = visible_bits(&sites);
        let start: Vec<f64> = program.memory.iter().map(|m| m.1).collect();
        let memory = start.repeat(n);
        let mut sim = Sim {
            plan,
            setup,
            program,
            sites,
            agents,
            memory,
            site_cells,
            inside_bits,
            inside,
            visible,
            grid: Grid::new(setup.width, setup.height, setup.comm_radius, setup.torus, n),
            messages: vec![None; n],
            next_messages: vec![None; n],
            counts,
            step: 0,
            recorder: Recorder::new(plan, setup.track_every),
        };
        // Agents that start committed have a message out before the first step, heard in it.
        for i in 0..n {
            sim.next_messages[i] = sim.message(i, 0.0, rng);
        }
        std::mem::swap(&mut sim.messages, &mut sim.next_messages);
        Ok(sim)
    }

    fn run(&mut self, rng: &mut Stream) {
        let steps = (self.plan.horizon - 1e-9).ceil().max(0.0) as u64;
        self.record();
        if self.recorder.stopped(&self.counts, 0.0) {
            return;
        }
        while self.step < steps {
            let t0 = self.step as f64;
            if self.sites.advance(t0) {
                self.visible = visible_bits(&self.sites);
            }
            let agents = self.agents.iter().zip(&self.messages);
            self.grid
                .rebuild(agents.map(|(a, m)| (a.x, a.y, m.is_some())));
            for i in 0..self.agents.len() {
                self.agent_step(i, t0, rng);
            }
            std::mem::swap(&mut self.messages, &mut self.next_messages);
            self.step += 1;
            self.record();
            if self.recorder.stopped(&self.counts, self.step as f64) {
                break;
            }
        }
    }

    fn agent_step(&mut self, i: usize, t: f64, rng: &mut Stream) {
        let latent = matches!(self.agents[i].goal, Some(Goal::Site(_)));
        let listens = !latent || self.program.listen_while_resampling;
        let higher_only = latent && self.setup.latent_hears_higher_index;
        let heard = if listens {
            self.hear(i, higher_only, rng)
        } else {
            None
        };
        let found = self.sense(i, rng);
        if latent {
            // On its way it may be recruited again (`listen while resampling`).
            if heard.is_some() {
                let view = self.view(i, None, heard, t);
                if let Some(c) = decide::decide_social(self.program, &view, rng) {
                    self.take(i, c, t, rng);
                }
            }
            if let Some(Goal::Site(k)) = self.agents[i].goal {
                self.resample(i, k, rng);
            }
        } else {
            let view = self.view(i, found, heard, t);
            let choice = decide::decide(self.program, &view, rng);
            self.agents[i].arrived = false;
            if let Some(c) = choice {
                self.take(i, c, t, rng);
                // A recruit sets off for the option in the same step (DeMaMAS's
                // updateOpinion, then goToTotem, then move).
                if let Some(Goal::Site(k)) = self.agents[i].goal {
                    self.resample(i, k, rng);
                }
            }
        }
        self.advance(i, rng);
        self.next_messages[i] = self.message(i, t, rng);
    }

    /// One message chosen uniformly among the neighbours' messages of the last step.
    /// (`higher_only`: DeMaMAS's quirk for latent agents, see the module docs.)
    // Inlined: it runs for every agent at every step.
    #[inline(always)]
    fn hear(&mut self, i: usize, higher_only: bool, rng: &mut Stream) -> Option<Message> {
        let from = if higher_only { i as u32 + 1 } else { 0 };
        let j = self.grid.sample_neighbour(i as u32, rng, from)?;
        self.messages[j as usize]
    }

    /// First-entry sensing: the own option refreshes the estimate, another present one is
    /// returned as found (the first in site order, if several are entered at once). Only
    /// the sites `site_cells` gives for the agent's position can hold it.
    // Inlined: it runs for every agent at every step, and mostly tests one site or none.
    #[inline(always)]
    fn sense(&mut self, i: usize, rng: &mut Stream) -> Option<Found> {
        let Some(cells) = &self.site_cells else {
            return self.sense_every_site(i, rng);
        };
        let a = &self.agents[i];
        let mut near = cells.at(a.x, a.y) & self.visible;
        let mut now = 0u64;
        while near != 0 {
            let k = near.trailing_zeros() as usize;
            near &= near - 1;
            now |= u64::from(in_site(self.setup, &self.sites, k, a.x, a.y)) << k;
        }
        let mut entered = now & !self.inside_bits[i];
        self.inside_bits[i] = now;
        let mut found = None;
        while entered != 0 {
            let k = entered.trailing_zeros() as usize;
            entered &= entered - 1;
            self.enter(i, k, &mut found, rng);
        }
        found
    }

    /// [`Sim::sense`] over every site, for more sites than `site_cells` holds.
    #[inline(never)]
    fn sense_every_site(&mut self, i: usize, rng: &mut Stream) -> Option<Found> {
        let ns = self.sites.specs.len();
        let mut found = None;
        for k in 0..ns {
            if !self.sites.visible(k) {
                continue;
            }
            let a = &self.agents[i];
            let now = in_site(self.setup, &self.sites, k, a.x, a.y);
            let entered = now && !self.inside[i * ns + k];
            self.inside[i * ns + k] = now;
            if entered {
                self.enter(i, k, &mut found, rng);
            }
        }
        found
    }

    /// Agent i has just entered site k: its own option refreshes its estimate; another,
    /// present, is what it found, unless it found one before in this step.
    fn enter(&mut self, i: usize, k: usize, found: &mut Option<Found>, rng: &mut Stream) {
        let own = self.program.state_site[self.agents[i].state as usize] == Some(k);
        if own {
            if self.program.reestimate {
                self.agents[i].estimate = self.estimate_of(k, rng);
            }
        } else if !self.sites.gone(k) && found.is_none() {
            *found = Some(Found {
                site: k,
                estimate: self.estimate_of(k, rng),
            });
        }
    }

    fn estimate_of(&self, k: usize, rng: &mut Stream) -> f64 {
        if self.sites.gone(k) || !self.sites.visible(k) {
            0.0
        } else {
            decide::sense(Some(self.program), self.sites.specs[k].quality, rng)
        }
    }

    /// A latent agent heads for the site it resamples; within its radius it estimates it.
    fn resample(&mut self, i: usize, k: usize, rng: &mut Stream) {
        let (x, y) = (self.agents[i].x, self.agents[i].y);
        if in_site(self.setup, &self.sites, k, x, y) {
            let q = self.estimate_of(k, rng);
            let angle = rng.uniform() * TAU;
            let a = &mut self.agents[i];
            a.estimate = q;
            a.goal = None;
            a.hx = angle.cos();
            a.hy = angle.sin();
        } else {
            let s = &self.sites.specs[k];
            self.head_for(i, s.x, s.y);
        }
    }

    /// Agent i's memory.
    fn memory_of(&self, i: usize) -> &[f64] {
        let m = self.program.memory.len();
        &self.memory[i * m..(i + 1) * m]
    }

    fn view(&self, i: usize, found: Option<Found>, heard: Option<Message>, t: f64) -> View<'_> {
        let a = &self.agents[i];
        View {
            state: a.state,
            estimate: a.estimate,
            memory: self.memory_of(i),
            inputs: &[],
            found,
            heard,
            arrived: a.arrived,
            t,
            quantum: 0.0,
        }
    }

    /// Take the chosen rule: the new state and estimate, and where the agent goes.
    fn take(&mut self, i: usize, c: decide::Choice, t: f64, rng: &mut Stream) {
        let p = self.program;
        let rule = &p.rules[c.rule];
        let m = p.memory.len();
        decide::remember(p, &c, &mut self.memory[i * m..(i + 1) * m], &[], t);
        let before = self.agents[i].state;
        self.counts[before as usize] -= 1;
        self.counts[rule.to as usize] += 1;
        let goal = match rule.after {
            Some(AfterSpec::Resample) => p.state_site[rule.to as usize].map(Goal::Site),
            Some(AfterSpec::GoTo(x, y)) => Some(Goal::Point(x, y)),
            Some(AfterSpec::GoAway(d)) => Some(self.away_point(i, d, rng)),
            None => None,
        };
        let a = &mut self.agents[i];
        a.state = rule.to;
        a.estimate = decide::estimate_after(p, rule.to, c.estimate);
        a.goal = goal;
        if matches!(goal, Some(Goal::Site(_))) {
            a.estimate = 0.0;
        }
    }

    /// A uniform point of the arena at least `d` from the agent (by rejection).
    fn away_point(&self, i: usize, d: f64, rng: &mut Stream) -> Goal {
        let a = &self.agents[i];
        for _ in 0..1000 {
            let (x, y) = (
                rng.uniform() * self.setup.width,
                rng.uniform() * self.setup.height,
            );
            if self.grid.distance2((a.x, a.y), (x, y)) >= d * d {
                return Goal::Point(x, y);
            }
        }
        Goal::Point(a.x, a.y)
    }

    fn head_for(&mut self, i: usize, x: f64, y: f64) {
        let s = self.setup;
        let a = &mut self.agents[i];
        let (mut dx, mut dy) = (x - a.x, y - a.y);
        if s.torus {
            dx -= s.width * (dx / s.width).round();
            dy -= s.height * (dy / s.height).round();
        }
        let len = dx.hypot(dy);
        if len > 0.0 {
            a.hx = dx / len;
            a.hy = dy / len;
        }
    }

    fn advance(&mut self, i: usize, rng: &mut Stream) {
        let s = self.setup;
        match self.agents[i].goal {
            Some(Goal::Point(x, y)) => {
                let a = &self.agents[i];
                if self.grid.distance2((a.x, a.y), (x, y)) <= s.step_length * s.step_length {
                    self.agents[i].goal = None;
                    self.agents[i].arrived = true;
                } else {
                    self.head_for(i, x, y);
                }
            }
            Some(Goal::Site(_)) => {}
            None => {
                let a = &mut self.agents[i];
                a.walk += 1;
                if a.walk >= s.straight_steps {
                    a.walk = 0;
                    let angle = rng.uniform() * TAU;
                    a.hx = angle.cos();
                    a.hy = angle.sin();
                }
            }
        }
        let a = &mut self.agents[i];
        a.x += s.step_length * a.hx;
        a.y += s.step_length * a.hy;
        if s.torus {
            a.x = wrap(a.x, s.width);
            a.y = wrap(a.y, s.height);
        } else {
            reflect(&mut a.x, &mut a.hx, s.width);
            reflect(&mut a.y, &mut a.hy, s.height);
        }
    }

    fn message(&self, i: usize, t: f64, rng: &mut Stream) -> Option<Message> {
        let a = &self.agents[i];
        if matches!(a.goal, Some(Goal::Site(_))) {
            return None;
        }
        let memory = self.memory_of(i);
        decide::shares(self.program, a.state, a.estimate, (memory, &[]), t, rng).then_some(
            Message {
                sender_state: a.state,
                estimate: a.estimate,
            },
        )
    }

    fn record(&mut self) {
        let t = self.step as f64;
        self.recorder.step(&self.counts, t, |_| None);
        let (agents, memory) = (&self.agents, &self.memory);
        let m = self.program.memory.len();
        self.recorder.track(t, || tracked(agents, memory, m));
    }

    fn finish(self) -> RunResult {
        let t = self.step as f64;
        let events = self.step * self.agents.len() as u64;
        self.recorder.finish(self.counts, t, events, |_| None)
    }
}

/// The agents as the tracks record them; agent i's memory is `memory[i * m..(i + 1) * m]`.
fn tracked(agents: &[Agent], memory: &[f64], m: usize) -> Vec<TrackedRobot> {
    agents
        .iter()
        .enumerate()
        .map(|(i, a)| TrackedRobot {
            x: a.x,
            y: a.y,
            theta: a.hy.atan2(a.hx),
            state: a.state,
            led: [0, 0, 0],
            memory: TrackedRobot::memory_of(&memory[i * m..(i + 1) * m]),
        })
        .collect()
}

/// The sites agents can sense (present or gone), bit k for site k (of the first 64).
fn visible_bits(sites: &Sites) -> u64 {
    (0..sites.specs.len().min(64))
        .filter(|&k| sites.visible(k))
        .fold(0, |bits, k| bits | 1 << k)
}

/// Is (x, y) within site k's radius (`<=`, wrapped on the torus)?
fn in_site(setup: &PointsSetup, sites: &Sites, k: usize, x: f64, y: f64) -> bool {
    let s = &sites.specs[k];
    let (mut dx, mut dy) = ((x - s.x).abs(), (y - s.y).abs());
    if setup.torus {
        // min without NaN handling (positions are never NaN): a plain minsd.
        let fold = |d: f64, len: f64| if len - d < d { len - d } else { d };
        dx = fold(dx, setup.width);
        dy = fold(dy, setup.height);
    }
    s.contains(dx, dy, false)
}

fn wrap(v: f64, len: f64) -> f64 {
    if v < 0.0 {
        v + len
    } else if v >= len {
        v - len
    } else {
        v
    }
}

fn reflect(v: &mut f64, h: &mut f64, len: f64) {
    if *v < 0.0 {
        *v = -*v;
        *h = -*h;
    } else if *v > len {
        *v = 2.0 * len - *v;
        *h = -*h;
    }
}
