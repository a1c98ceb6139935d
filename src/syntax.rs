//! The only module that touches pest: parses a file's text into the spanned [`crate::ast`].
//! Pest's own errors are converted to our [`Diagnostic`] with a span and readable rule names.
//! Front end: may import the foundation and `ast`.

use crate::ast::*;
use crate::diagnostic::Diagnostic;
use crate::span::{FileId, Span, Spanned};
use crate::units::{self, Dim};
use pest::Parser;
use pest::iterators::Pair;

pub mod cst;
mod recover;
pub use recover::{ITEM_WORDS, open_braces};

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/swarm.pest"]
struct SwarmParser;

type P<'a> = Pair<'a, Rule>;

/// Parse one file. After a syntax error, parsing resumes at the next item (a line that
/// starts with `species`, `reaction`, ...; see `syntax::recover`), so every syntax error of a
/// file is reported in one pass; conversion problems (a malformed number) are all
/// collected.
pub fn parse_file(file: FileId, text: &str) -> Result<File, Vec<Diagnostic>> {
    let parsed = SwarmParser::parse(Rule::file, text)
        .map(|mut pairs| pairs.next().expect("pest returns the requested rule"))
        .map_err(|e| recover::all_errors(file, text, e));
    parsed.and_then(|pair| {
        let mut cx = Cx {
            file,
            errors: vec![],
            depth: 0,
        };
        let items = pair
            .into_inner()
            .filter(|p| p.as_rule() != Rule::EOI)
            .map(|p| cx.item(p))
            .collect();
        if cx.errors.is_empty() {
            Ok(File { items })
        } else {
            Err(cx.errors)
        }
    })
}

/// Parse a standalone expression (a `--set` value on the command line).
pub fn parse_expr(file: FileId, text: &str) -> Result<Expr, Vec<Diagnostic>> {
    let whole = text.to_string();
    let pair = parse_rule(file, &whole, Rule::expr)?;
    let end = pair.as_span().end();
    if end != whole.trim_end().len() {
        let span = Span::new(file, end, whole.len());
        return Err(vec![
            Diagnostic::error("SW000", "unexpected text after the value")
                .at(span, "not part of the value"),
        ]);
    }
    let mut cx = Cx {
        file,
        errors: vec![],
        depth: 0,
    };
    let e = cx.expr(pair);
    if cx.errors.is_empty() {
        Ok(e)
    } else {
        Err(cx.errors)
    }
}

fn parse_rule(file: FileId, text: &str, rule: Rule) -> Result<P<'_>, Vec<Diagnostic>> {
    match SwarmParser::parse(rule, text) {
        Ok(mut pairs) => Ok(pairs.next().expect("pest returns the requested rule")),
        Err(e) => Err(vec![syntax_error(file, text, e)]),
    }
}

fn syntax_error(file: FileId, text: &str, e: pest::error::Error<Rule>) -> Diagnostic {
    syntax_error_at(file, text, 0, e)
}

/// The diagnostic of pest's error `e` in `text[offset..]` (the part of a file parsed
/// after an earlier error), with spans in the whole `text`.
fn syntax_error_at(
    file: FileId,
    text: &str,
    offset: usize,
    e: pest::error::Error<Rule>,
) -> Diagnostic {
    let (start, end) = match e.location {
        pest::error::InputLocation::Pos(p) => (p + offset, next_char_end(text, p + offset)),
        pest::error::InputLocation::Span((a, b)) => (a + offset, b + offset),
    };
    let (message, label) = match &e.variant {
        pest::error::ErrorVariant::ParsingError { positives, .. } => {
            let mut names: Vec<&str> = positives.iter().filter_map(|r| rule_name(*r)).collect();
            names.sort();
            names.dedup();
            let found = found_text(text, start);
            let expected = if names.is_empty() {
                recover::ITEMS.to_string()
            } else {
                names.join(", ")
            };
            (
                format!("syntax error: expected {expected}, found {found}"),
                format!("expected {expected}"),
            )
        }
        pest::error::ErrorVariant::CustomError { message } => (message.clone(), message.clone()),
    };
    let d = Diagnostic::error("SW000", message);
    recover::explain(d, file, text, start, end, label)
}

fn next_char_end(text: &str, p: usize) -> usize {
    text[p.min(text.len())..]
        .chars()
        .next()
        .map(|c| p + c.len_utf8())
        .unwrap_or(p)
}

fn found_text(text: &str, p: usize) -> String {
    let rest = &text[p.min(text.len())..];
    match rest.split_whitespace().next() {
        None => "end of file".to_string(),
        Some(w) => format!("`{}`", w.chars().take(20).collect::<String>()),
    }
}

/// Names users understand for the rules pest says it expected.
fn rule_name(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::ident | Rule::name => "a name",
        Rule::expr | Rule::quantity | Rule::number | Rule::if_expr | Rule::unary | Rule::call => {
            "an expression"
        }
        Rule::integer | Rule::coefficient => "a whole number",
        Rule::import => "`import`",
        Rule::param => "`param`",
        Rule::let_def => "`let`",
        Rule::fn_def => "`fn`",
        Rule::size_def => "`size`",
        Rule::species => "`species`",
        Rule::reaction => "`reaction`",
        Rule::at_event => "`at`",
        Rule::experiment => "`experiment`",
        Rule::behaviour => "`behaviour`",
        Rule::states => "`states`",
        Rule::transition => "`transition`",
        Rule::trigger => "`on`",
        Rule::on_message | Rule::on_discovery => {
            "`message from ...`, `discovery(...)`, `arrival` or `ark message`"
        }
        Rule::EOI => "end of file",
        Rule::binders => "`[`",
        Rule::rate_law | Rule::mass_action | Rule::propensity => "`rate` or `propensity`",
        Rule::side | Rule::term | Rule::species_ref | Rule::empty_side => "a species or `0`",
        Rule::op_or | Rule::op_and | Rule::op_cmp | Rule::op_add | Rule::op_mul | Rule::op_pow => {
            "an operator"
        }
        Rule::index_list => "`[`",
        Rule::unit => "a unit",
        Rule::backend
        | Rule::replicates
        | Rule::seed
        | Rule::sweep
        | Rule::stop
        | Rule::outcome
        | Rule::observe
        | Rule::sample
        | Rule::arena
        | Rule::robots
        | Rule::place
        | Rule::motion
        | Rule::site
        | Rule::settings_block
        | Rule::change
        | Rule::times_from
        | Rule::expect
        | Rule::test_run
        | Rule::plot
        | Rule::track
        | Rule::wall
        | Rule::field
        | Rule::deposit
        | Rule::box_wall
        | Rule::items
        | Rule::rotate => {
            "an experiment entry (backend, replicates, seed, sweep, stop, outcome, observe, sample, arena, robots, place, motion, site, track, wall, box, field, deposit, items, rotate, at, times from, expect, test, plot, or a back-end's settings such as kilobot { ... })"
        }
        Rule::robot_block => "`robot`",
        Rule::r_update
        | Rule::r_broadcast
        | Rule::r_scale
        | Rule::r_estimate
        | Rule::r_memory
        | Rule::r_after
        | Rule::r_share
        | Rule::r_combine
        | Rule::r_reestimate
        | Rule::r_listen
        | Rule::r_led
        | Rule::r_quantise
        | Rule::r_entry
        | Rule::r_while => {
            "a robot entry (update, broadcast, probability, estimate, memory, after, share, combine, reestimate, listen, led, quantise, entry, while)"
        }
        Rule::a_led | Rule::a_set | Rule::a_go | Rule::a_motion | Rule::a_pivot => {
            "an action (led, set, go, forward, stop or pivot)"
        }
        Rule::a_for | Rule::a_until => "`for` or `until`",
        Rule::a_toward => "`left`, `right`, `either` or `toward`",
        Rule::t_when => "`when`",
        Rule::t_probability => "`probability`",
        Rule::t_from | Rule::t_to | Rule::t_any | Rule::t_return => "a state, `any` or `return`",
        Rule::on_ark => "`ark message`",
        Rule::led_rgb => {
            "a colour (off, red, green, blue, yellow, magenta, cyan, white or rgb(r, g, b))"
        }
        Rule::motion_machine => "`{` (a motion machine)",
        Rule::motion_state | Rule::motion_when => {
            "a motion state (`name: forward | turn left | turn right | turn either | stop [for D then next]`) or `when`"
        }
        Rule::m_forward | Rule::m_turn | Rule::m_stop => "`forward`, `turn` or `stop`",
        Rule::m_left | Rule::m_right | Rule::m_either => "`left`, `right` or `either`",
        Rule::m_uniform => "a duration (or `uniform(lo, hi)`)",
        Rule::place_rings | Rule::place_uniform => "`rings` or `uniform`",
        Rule::motion_straight | Rule::motion_walk => {
            "`straight`, `random_walk(...)` or a motion machine `{ ... }`"
        }
        Rule::go_away | Rule::go_to | Rule::resample | Rule::after_set => {
            "`go away`, `go to`, `resample` or `set`"
        }
        Rule::memory_assign => "a memory change `name = value`",
        Rule::sweep_list => "`[`",
        Rule::sweep_range => "a range `a to b step c`",
        Rule::outcome_when | Rule::outcome_otherwise => "`when` or `otherwise`",
        Rule::module_path => "a module path",
        Rule::overrides => "`with`",
        Rule::guard => "`where`",
        _ => return None,
    })
}

struct Cx {
    file: FileId,
    errors: Vec<Diagnostic>,
    /// Current nesting of the expression being converted (see [`MAX_NESTING`]).
    depth: usize,
}

/// Expressions nesting deeper than this, or chaining more operators, are rejected: every
/// later pass walks expressions recursively, and no model needs more.
const MAX_NESTING: usize = 200;
const MAX_CHAIN: usize = 2000;

impl Cx {
    /// The pair's source range, without the whitespace and comments pest lets a rule
    /// swallow after its last token (so a label points at the construct, not past it).
    fn span(&self, p: &P) -> Span {
        let start = p.as_span().start();
        Span::new(self.file, start, start + trimmed_len(p.as_str()))
    }

    fn ident(&self, p: P) -> Ident {
        Spanned::new(p.as_str().to_string(), self.span(&p))
    }

    fn import_when(&self, p: P) -> ImportWhen {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let param = self.ident(inner.next().unwrap());
        // The grammar admits only an optionally negative decimal literal.
        let value = inner.next().unwrap().as_str().parse().unwrap_or(f64::NAN);
        ImportWhen { param, value, span }
    }

    fn item(&mut self, p: P) -> Item {
        let span = self.span(&p);
        let rule = p.as_rule();
        let mut inner = p.into_inner();
        match rule {
            Rule::import => {
                let path = inner.next().unwrap();
                let path = Spanned::new(path.as_str().to_string(), self.span(&path));
                let mut overrides = vec![];
                let mut when = None;
                for part in inner {
                    match part.as_rule() {
                        Rule::overrides => {
                            overrides = part.into_inner().map(|a| self.assign(a)).collect()
                        }
                        _ => when = Some(self.import_when(part)),
                    }
                }
                Item::Import(Import {
                    path,
                    overrides,
                    when,
                })
            }
            Rule::param => {
                let name = self.ident(inner.next().unwrap());
                Item::Param(Assign {
                    name,
                    value: self.expr(inner.next().unwrap()),
                })
            }
            Rule::let_def | Rule::species => {
                let name = self.ident(inner.next().unwrap());
                let next = inner.next().unwrap();
                let (binders, value) = if next.as_rule() == Rule::binders {
                    (self.binders(next), self.expr(inner.next().unwrap()))
                } else {
                    (Binders::default(), self.expr(next))
                };
                if rule == Rule::let_def {
                    Item::Let {
                        name,
                        binders,
                        value,
                    }
                } else {
                    Item::Species {
                        name,
                        binders,
                        initial: value,
                    }
                }
            }
            Rule::fn_def => {
                let mut parts: Vec<P> = inner.collect();
                let body = self.expr(parts.pop().unwrap());
                let mut names = parts.into_iter().map(|p| self.ident(p));
                let name = names.next().unwrap();
                Item::Fn {
                    name,
                    params: names.collect(),
                    body,
                }
            }
            Rule::size_def => Item::Size(self.expr(inner.next().unwrap())),
            Rule::reaction => Item::Reaction(self.reaction(inner, span)),
            Rule::allow => Item::Allow(
                inner
                    .map(|c| Spanned::new(c.as_str().to_string(), self.span(&c)))
                    .collect(),
            ),
            Rule::at_event => {
                let time = self.expr(inner.next().unwrap());
                let assignments = inner
                    .map(|a| {
                        let mut ai = a.into_inner();
                        let target = self.species_ref(ai.next().unwrap());
                        (target, self.expr(ai.next().unwrap()))
                    })
                    .collect();
                Item::At(TimedEvent {
                    time,
                    assignments,
                    span,
                })
            }
            Rule::experiment => Item::Experiment(Box::new(self.experiment(inner, span))),
            // A world's entries are experiment entries; the grammar admits only world ones.
            Rule::world => Item::World(Box::new(WorldItem {
                world: self.experiment(inner, span).world,
                span,
            })),
            Rule::behaviour => Item::Behaviour(Box::new(self.behaviour(inner))),
            r => unreachable!("grammar produced an unexpected item {r:?}"),
        }
    }

    fn assign(&mut self, p: P) -> Assign {
        let mut inner = p.into_inner();
        let name = self.ident(inner.next().unwrap());
        Assign {
            name,
            value: self.expr(inner.next().unwrap()),
        }
    }

    fn binders(&mut self, p: P) -> Binders {
        let mut out = Binders::default();
        for b in p.into_inner() {
            match b.as_rule() {
                Rule::binder => {
                    let mut bi = b.into_inner();
                    let name = self.ident(bi.next().unwrap());
                    let lo = self.expr(bi.next().unwrap());
                    let hi = self.expr(bi.next().unwrap());
                    out.vars.push(Binder { name, lo, hi });
                }
                Rule::guard => out.guard = Some(self.expr(b.into_inner().next().unwrap())),
                r => unreachable!("unexpected {r:?} in binders"),
            }
        }
        out
    }

    /// `[i in 1..n]` if present, and the pair after it.
    fn optional_binders<'a>(
        &mut self,
        inner: &mut pest::iterators::Pairs<'a, Rule>,
    ) -> (Binders, P<'a>) {
        let next = inner.next().unwrap();
        if next.as_rule() == Rule::binders {
            (self.binders(next), inner.next().unwrap())
        } else {
            (Binders::default(), next)
        }
    }

    /// `rate c` or `propensity a`.
    fn rate_law(&mut self, p: P) -> RateLaw {
        let law = p.into_inner().next().unwrap();
        let is_mass_action = law.as_rule() == Rule::mass_action;
        let e = self.expr(law.into_inner().next().unwrap());
        if is_mass_action {
            RateLaw::MassAction(e)
        } else {
            RateLaw::Propensity(e)
        }
    }

    fn reaction(&mut self, mut inner: pest::iterators::Pairs<Rule>, span: Span) -> Reaction {
        let name = self.ident(inner.next().unwrap());
        let (binders, next) = self.optional_binders(&mut inner);
        let reactants = self.side(next);
        let products = self.side(inner.next().unwrap());
        let law = self.rate_law(inner.next().unwrap());
        Reaction {
            name,
            binders,
            reactants,
            products,
            law,
            span,
            transition: None,
        }
    }

    fn side(&mut self, p: P) -> Vec<Term> {
        p.into_inner()
            .filter(|t| t.as_rule() == Rule::term)
            .map(|t| {
                let mut ti = t.into_inner();
                let first = ti.next().unwrap();
                if first.as_rule() == Rule::coefficient {
                    let c = first.into_inner().next().unwrap();
                    let coefficient = Some(if c.as_rule() == Rule::integer {
                        self.integer_expr(c)
                    } else {
                        self.expr(c)
                    });
                    Term {
                        coefficient,
                        species: self.species_ref(ti.next().unwrap()),
                    }
                } else {
                    Term {
                        coefficient: None,
                        species: self.species_ref(first),
                    }
                }
            })
            .collect()
    }

    fn integer_expr(&mut self, p: P) -> Expr {
        let span = self.span(&p);
        let v = p.as_str().parse::<f64>().unwrap_or(f64::NAN);
        Spanned::new(ExprKind::Number(v, Dim::NONE), span)
    }

    /// `expect STAT(target [at T]) claim [when c]`.
    fn expectation(&mut self, mut ei: pest::iterators::Pairs<'_, Rule>, span: Span) -> Expectation {
        let stat = match ei.next().unwrap().as_str() {
            "share" => ExpectStat::Share,
            _ => ExpectStat::Mean,
        };
        let target = self.species_ref(ei.next().unwrap());
        let mut next = ei.next().unwrap();
        let at = (next.as_rule() == Rule::expect_at).then(|| {
            let t = self.expr(next.clone().into_inner().next().unwrap());
            next = ei.next().unwrap();
            t
        });
        let minus = (next.as_rule() == Rule::expect_minus).then(|| {
            let mut mi = next.clone().into_inner();
            let target = self.species_ref(mi.next().unwrap());
            let at = mi.next().map(|a| self.expr(a.into_inner().next().unwrap()));
            next = ei.next().unwrap();
            (target, at)
        });
        let claim = self.claim(next);
        let when = ei.next().map(|w| self.expr(w.into_inner().next().unwrap()));
        Expectation {
            stat,
            target,
            at,
            minus,
            claim,
            when,
            span,
        }
    }

    /// `plot Y over AXIS [by NAME] [with band]`.
    fn plot(&mut self, mut pi: pest::iterators::Pairs<'_, Rule>, span: Span) -> PlotEntry {
        let y = pi.next().unwrap();
        let y = if y.as_rule() == Rule::plot_stat {
            let mut inner = y.into_inner();
            let stat = match inner.next().unwrap().as_str() {
                "share" => ExpectStat::Share,
                _ => ExpectStat::Mean,
            };
            PlotY::Stat(stat, self.ident(inner.next().unwrap()))
        } else {
            PlotY::Series(self.species_ref(y))
        };
        let axis = pi.next().unwrap();
        let over = Spanned::new(axis.as_str().to_string(), self.span(&axis));
        let mut entry = PlotEntry {
            y,
            over,
            across: None,
            by: None,
            band: false,
            span,
        };
        for p in pi {
            match p.as_rule() {
                Rule::plot_by => entry.by = Some(self.ident(p.into_inner().next().unwrap())),
                Rule::plot_across => {
                    entry.across = Some(self.ident(p.into_inner().next().unwrap()))
                }
                _ => entry.band = true,
            }
        }
        entry
    }

    fn claim(&mut self, p: P) -> Claim {
        let rule = p.as_rule();
        let mut inner = p.into_inner();
        if rule == Rule::expect_within {
            let centre = self.expr(inner.next().unwrap());
            let tolerance = self.expr(inner.next().unwrap());
            return Claim::Within { centre, tolerance };
        }
        let op = inner.next().unwrap().as_str();
        let value = self.expr(inner.next().unwrap());
        Claim::Compare {
            above: op.starts_with('>'),
            strict: !op.ends_with('='),
            value,
        }
    }

    fn species_ref(&mut self, p: P) -> SpeciesRef {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let name = self.ident(inner.next().unwrap());
        let indices = inner
            .next()
            .map(|l| l.into_inner().map(|e| self.expr(e)).collect())
            .unwrap_or_default();
        SpeciesRef {
            name,
            indices,
            span,
        }
    }

    fn behaviour(&mut self, mut inner: pest::iterators::Pairs<Rule>) -> Behaviour {
        let name = self.ident(inner.next().unwrap());
        let mut b = Behaviour {
            name,
            states: vec![],
            transitions: vec![],
            robot: None,
        };
        for entry in inner {
            let span = self.span(&entry);
            if entry.as_rule() == Rule::states {
                for decl in entry.into_inner() {
                    b.states.push(self.state_decl(decl));
                }
            } else if entry.as_rule() == Rule::robot_block {
                let block = self.robot_block(entry.into_inner(), span);
                if b.robot.is_some() {
                    self.duplicate(span, "a `robot` block");
                }
                b.robot = Some(block);
            } else {
                b.transitions
                    .push(self.transition(entry.into_inner(), span));
            }
        }
        b
    }

    fn state_decl(&mut self, p: P) -> StateDecl {
        let mut d = StateDecl {
            name: Spanned::new(String::new(), self.span(&p)),
            binders: Binders::default(),
            initial: None,
        };
        for (k, part) in p.into_inner().enumerate() {
            match part.as_rule() {
                Rule::ident if k == 0 => d.name = self.ident(part),
                Rule::binders => d.binders = self.binders(part),
                _ => d.initial = Some(self.expr(part)),
            }
        }
        d
    }

    fn transition(&mut self, inner: pest::iterators::Pairs<Rule>, span: Span) -> Transition {
        let mut inner = inner.peekable();
        let name = self.ident(inner.next().unwrap());
        let binders = match inner.peek() {
            Some(p) if p.as_rule() == Rule::binders => self.binders(inner.next().unwrap()),
            _ => Binders::default(),
        };
        let mut robot = RobotForm::default();
        let from = self.transition_end(inner.next().unwrap(), &mut robot.from_any);
        let to = self.transition_end(inner.next().unwrap(), &mut robot.to_return);
        let mut trigger = None;
        let mut law = None;
        for part in inner {
            let pspan = self.span(&part);
            match part.as_rule() {
                Rule::trigger => trigger = Some(self.trigger(part.into_inner().next().unwrap())),
                Rule::t_when => robot.when = Some(self.expr(part.into_inner().next().unwrap())),
                Rule::t_probability => {
                    let e = self.expr(part.into_inner().next().unwrap());
                    law = Some(RateLaw::MassAction(Spanned::new(
                        ExprKind::Number(1.0, Dim::NONE),
                        pspan,
                    )));
                    robot.probability = Some(e);
                }
                _ => law = Some(self.rate_law(part)),
            }
        }
        let law = law.unwrap_or_else(|| {
            robot.no_law = Some(span);
            RateLaw::MassAction(Spanned::new(ExprKind::Number(1.0, Dim::NONE), span))
        });
        Transition {
            name,
            binders,
            from,
            to,
            trigger,
            law,
            span,
            robot,
        }
    }

    /// A transition's source or target: a state, or `any` / `return` (a placeholder
    /// reference named after the word, its span kept in `mark`).
    fn transition_end(&mut self, p: P, mark: &mut Option<Span>) -> SpeciesRef {
        let inner = p.into_inner().next().unwrap();
        if matches!(inner.as_rule(), Rule::t_any | Rule::t_return) {
            let span = self.span(&inner);
            *mark = Some(span);
            return SpeciesRef {
                name: self.ident(inner),
                indices: vec![],
                span,
            };
        }
        self.species_ref(inner)
    }

    fn trigger(&mut self, t: P) -> Trigger {
        let tspan = self.span(&t);
        match t.as_rule() {
            Rule::on_arrival => Trigger::Arrival(tspan),
            Rule::on_ark => Trigger::Ark(tspan),
            Rule::on_message => Trigger::Message(self.species_ref(t.into_inner().next().unwrap())),
            _ => Trigger::Discovery(self.expr(t.into_inner().next().unwrap())),
        }
    }

    fn experiment(&mut self, inner: pest::iterators::Pairs<Rule>, span: Span) -> Experiment {
        let mut x = Experiment {
            span: Some(span),
            ..Default::default()
        };
        for entry in inner {
            let espan = self.span(&entry);
            let rule = entry.as_rule();
            let mut ei = entry.into_inner();
            match rule {
                Rule::backend => x.backend = Some(self.ident(ei.next().unwrap())),
                Rule::replicates => x.replicates = Some(self.expr(ei.next().unwrap())),
                Rule::seed => x.seed = Some(self.expr(ei.next().unwrap())),
                Rule::stop => x.stop = Some(self.expr(ei.next().unwrap())),
                Rule::sample => x.sample_every = Some(self.expr(ei.next().unwrap())),
                Rule::times_from => x.times_from = Some(self.expr(ei.next().unwrap())),
                Rule::observe => {
                    let name = self.ident(ei.next().unwrap());
                    x.observables.push(Assign {
                        name,
                        value: self.expr(ei.next().unwrap()),
                    });
                }
                Rule::expect => {
                    let e = self.expectation(ei, espan);
                    x.expectations.push(e);
                }
                Rule::test_run => {
                    let replicates = self.expr(ei.next().unwrap());
                    let pins = ei.map(|a| self.assign(a)).collect();
                    x.test_runs.push(TestRun {
                        replicates,
                        pins,
                        span: espan,
                    });
                }
                Rule::plot => {
                    let p = self.plot(ei, espan);
                    x.plots.push(p);
                }
                Rule::outcome => {
                    let name = self.ident(ei.next().unwrap());
                    let body = ei.next().unwrap();
                    let when = if body.as_rule() == Rule::outcome_when {
                        Some(self.expr(body.into_inner().next().unwrap()))
                    } else {
                        None
                    };
                    x.outcomes.push(Outcome { name, when });
                }
                Rule::sweep => {
                    let name = self.ident(ei.next().unwrap());
                    let vals = ei.next().unwrap();
                    let values = if vals.as_rule() == Rule::sweep_list {
                        SweepValues::List(vals.into_inner().map(|e| self.expr(e)).collect())
                    } else {
                        let mut vi = vals.into_inner();
                        let from = self.expr(vi.next().unwrap());
                        let to = self.expr(vi.next().unwrap());
                        let step = self.expr(vi.next().unwrap());
                        SweepValues::Range {
                            from: Box::new(from),
                            to: Box::new(to),
                            step: Box::new(step),
                        }
                    };
                    x.sweeps.push(Sweep {
                        name,
                        values,
                        span: espan,
                    });
                }
                Rule::arena => {
                    let w = self.expr(ei.next().unwrap());
                    let h = self.expr(ei.next().unwrap());
                    x.world.arena = Some((w, h, espan));
                }
                Rule::robots => x.world.robots = Some(self.expr(ei.next().unwrap())),
                Rule::place => x.world.place = Some(self.placement(ei.next().unwrap(), espan)),
                Rule::motion => x.world.motion = Some(self.motion(ei.next().unwrap(), espan)),
                Rule::site => {
                    let name = self.ident(ei.next().unwrap());
                    let (binders, next) = self.optional_binders(&mut ei);
                    let mut about = None;
                    let at = if next.as_rule() == Rule::site_random {
                        None
                    } else if next.as_rule() == Rule::site_polar {
                        let mut pi = next.into_inner();
                        let d = self.expr(pi.next().unwrap());
                        let a = self.expr(pi.next().unwrap());
                        about = Some(self.species_ref(pi.next().unwrap()));
                        Some((d, a))
                    } else {
                        let x0 = self.expr(next);
                        Some((x0, self.expr(ei.next().unwrap())))
                    };
                    let sh = ei.next().unwrap();
                    let shape = if sh.as_rule() == Rule::site_size {
                        let mut wh = sh.into_inner();
                        let w = self.expr(wh.next().unwrap());
                        SiteShape::Size(w, self.expr(wh.next().unwrap()))
                    } else {
                        SiteShape::Radius(self.expr(sh.into_inner().next().unwrap()))
                    };
                    let quality = self.expr(ei.next().unwrap());
                    x.world.sites.push(Site {
                        name,
                        binders,
                        at,
                        about,
                        shape,
                        quality,
                        span: espan,
                    });
                }
                Rule::settings_block => {
                    let name = self.ident(ei.next().unwrap());
                    let entries = ei.map(|a| self.assign(a)).collect();
                    x.world.settings.push(SettingsBlock { name, entries });
                }
                Rule::change => {
                    let time = self.expr(ei.next().unwrap());
                    for c in ei {
                        let span = self.span(&c);
                        let rule = c.as_rule();
                        let mut ci = c.into_inner();
                        let site = self.species_ref(ci.next().unwrap());
                        let kind = match rule {
                            Rule::ch_appear => SiteChangeKind::Appears(site),
                            Rule::ch_disappear => SiteChangeKind::Disappears(site),
                            Rule::ch_quality => {
                                SiteChangeKind::Quality(site, self.expr(ci.next().unwrap()))
                            }
                            _ => SiteChangeKind::Swap(site, self.species_ref(ci.next().unwrap())),
                        };
                        x.world.changes.push(SiteChange {
                            time: time.clone(),
                            kind,
                            span,
                        });
                    }
                }
                Rule::track => x.world.track = Some(self.expr(ei.next().unwrap())),
                Rule::rotate => {
                    let v: Vec<Expr> = ei
                        .map(|e| {
                            if e.as_rule() == Rule::integer {
                                self.integer_expr(e)
                            } else {
                                self.expr(e)
                            }
                        })
                        .collect();
                    let [cx, cy, k]: [Expr; 3] = v.try_into().expect("three expressions");
                    x.world.rotate = Some((cx, cy, k));
                }
                Rule::wall => {
                    let mut v: Vec<Expr> = ei.map(|e| self.expr(e)).collect();
                    let (y1, x1, y0) = (v.pop().unwrap(), v.pop().unwrap(), v.pop().unwrap());
                    let x0 = v.pop().unwrap();
                    x.world.walls.push(WallSpec {
                        from: (x0, y0),
                        to: (x1, y1),
                        span: espan,
                    });
                }
                Rule::field => {
                    let name = self.ident(ei.next().unwrap());
                    let entries = ei.map(|a| self.assign(a)).collect();
                    x.world.fields.push(FieldDecl {
                        name,
                        entries,
                        span: espan,
                    });
                }
                Rule::deposit => {
                    let field = self.ident(ei.next().unwrap());
                    let amount = self.expr(ei.next().unwrap());
                    let t = ei.next().unwrap();
                    let on = t.as_rule() == Rule::deposit_on;
                    let inner = t.into_inner().next().unwrap();
                    let trigger = if on {
                        DepositTrigger::On(self.ident(inner))
                    } else {
                        DepositTrigger::While(self.expr(inner))
                    };
                    x.world.deposits.push(Deposit {
                        field,
                        amount,
                        trigger,
                        span: espan,
                    });
                }
                Rule::box_wall => {
                    let mut v: Vec<Expr> = ei.map(|e| self.expr(e)).collect();
                    let yaw = (v.len() == 5).then(|| v.pop().unwrap());
                    let (h, w, y) = (v.pop().unwrap(), v.pop().unwrap(), v.pop().unwrap());
                    x.world.boxes.push(BoxSpec {
                        centre: (v.pop().unwrap(), y),
                        size: (w, h),
                        yaw,
                        span: espan,
                    });
                }
                Rule::items => {
                    let source = self.ident(ei.next().unwrap());
                    let depot = self.ident(ei.next().unwrap());
                    let paths = ei.next().map(|p| {
                        let mut pi = p.into_inner();
                        let rule = if pi.next().unwrap().as_rule() == Rule::paths_side {
                            PathRule::Side
                        } else {
                            PathRule::Angle
                        };
                        (rule, self.expr(pi.next().unwrap()))
                    });
                    x.world.items = Some(Items {
                        source,
                        depot,
                        paths,
                        span: espan,
                    });
                }
                r => unreachable!("unexpected experiment entry {r:?}"),
            }
        }
        x
    }

    fn placement(&mut self, p: P, span: Span) -> Placement {
        let rule = p.as_rule();
        let mut inner = p.into_inner();
        if rule == Rule::place_rings {
            let counts = inner
                .next()
                .unwrap()
                .into_inner()
                .map(|e| self.expr(e))
                .collect();
            let radius = self.expr(inner.next().unwrap());
            Placement::Rings {
                counts,
                radius,
                span,
            }
        } else if rule == Rule::place_within {
            let mut next = || self.expr(inner.next().unwrap());
            let from = (next(), next());
            let to = (next(), next());
            Placement::Within {
                from: Box::new(from),
                to: Box::new(to),
                span,
            }
        } else {
            let margin = inner.next().map(|e| self.expr(e));
            Placement::Uniform { margin, span }
        }
    }

    fn motion(&mut self, p: P, span: Span) -> MotionSpec {
        if p.as_rule() == Rule::motion_straight {
            return MotionSpec::Straight(span);
        }
        if p.as_rule() == Rule::motion_machine {
            return MotionSpec::Machine(Box::new(self.motion_machine(p, span)));
        }
        let mut inner = p.into_inner();
        let straight = self.expr(inner.next().unwrap());
        let turn_min = self.expr(inner.next().unwrap());
        let turn_max = self.expr(inner.next().unwrap());
        MotionSpec::RandomWalk(Box::new(RandomWalkSpec {
            straight,
            turn_min,
            turn_max,
            span,
        }))
    }

    fn motion_machine(&mut self, p: P, span: Span) -> MotionMachine {
        let mut m = MotionMachine {
            states: vec![],
            whens: vec![],
            span,
        };
        for entry in p.into_inner() {
            let espan = self.span(&entry);
            let rule = entry.as_rule();
            let mut ei = entry.into_inner();
            if rule == Rule::motion_when {
                let (binders, next) = self.optional_binders(&mut ei);
                let state = self.species_ref(next);
                let to = self.ident(ei.next().unwrap());
                m.whens.push(MotionWhen {
                    binders,
                    state,
                    to,
                    span: espan,
                });
                continue;
            }
            let name = self.ident(ei.next().unwrap());
            let act = ei.next().unwrap();
            let action = match act.as_rule() {
                Rule::m_forward => MotorAction::Forward,
                Rule::m_stop => MotorAction::Stop,
                _ => MotorAction::Turn(match act.into_inner().next().unwrap().as_rule() {
                    Rule::m_left => Some(TurnSide::Left),
                    Rule::m_right => Some(TurnSide::Right),
                    _ => None,
                }),
            };
            let then = ei.next().map(|d| {
                let duration = if d.as_rule() == Rule::m_uniform {
                    let mut lh = d.into_inner();
                    let lo = self.expr(lh.next().unwrap());
                    Duration::Uniform(lo, self.expr(lh.next().unwrap()))
                } else {
                    Duration::Fixed(self.expr(d))
                };
                (duration, self.ident(ei.next().unwrap()))
            });
            m.states.push(MotionState {
                name,
                action,
                then,
                span: espan,
            });
        }
        m
    }

    fn robot_block(&mut self, inner: pest::iterators::Pairs<Rule>, span: Span) -> RobotBlock {
        let mut r = RobotBlock {
            span,
            ..RobotBlock::default()
        };
        for entry in inner {
            let espan = self.span(&entry);
            let rule = entry.as_rule();
            let mut ei = entry.into_inner();
            let set = |slot: &mut Option<Expr>, e: Expr, this: &mut Self, what: &str| {
                if slot.is_some() {
                    this.duplicate(espan, what);
                }
                *slot = Some(e);
            };
            match rule {
                Rule::r_update => {
                    let e = self.expr(ei.next().unwrap());
                    set(&mut r.update, e, self, "the update period");
                }
                Rule::r_broadcast => {
                    let e = self.expr(ei.next().unwrap());
                    set(&mut r.broadcast, e, self, "the broadcast period");
                }
                Rule::r_scale => {
                    let e = self.expr(ei.next().unwrap());
                    set(&mut r.scale, e, self, "the probability scale");
                }
                Rule::r_estimate => {
                    let name = self.ident(ei.next().unwrap());
                    let noise = self.expr(ei.next().unwrap());
                    let low = self.expr(ei.next().unwrap());
                    let high = self.expr(ei.next().unwrap());
                    let step = ei.next().map(|e| self.expr(e));
                    if r.estimate.is_some() {
                        self.duplicate(espan, "an estimate");
                    }
                    r.estimate = Some(Estimate {
                        name,
                        noise,
                        low,
                        high,
                        step,
                    });
                }
                Rule::r_after => {
                    let transition = self.ident(ei.next().unwrap());
                    let mut after = After {
                        transition,
                        action: None,
                        sets: Vec::new(),
                    };
                    // `after a, b, c set ...`: the same action and changes for each.
                    let mut also = Vec::new();
                    for part in ei {
                        match part.as_rule() {
                            Rule::ident => also.push(self.ident(part)),
                            Rule::go_away => {
                                let d = self.expr(part.into_inner().next().unwrap());
                                after.action = Some(AfterAction::GoAway(d));
                            }
                            Rule::go_to => {
                                let mut xy = part.into_inner();
                                let x0 = self.expr(xy.next().unwrap());
                                let y0 = self.expr(xy.next().unwrap());
                                after.action = Some(AfterAction::GoTo(x0, y0));
                            }
                            Rule::resample => after.action = Some(AfterAction::Resample),
                            _ => after.sets = self.memory_sets(part),
                        }
                    }
                    let same: Vec<After> = also
                        .into_iter()
                        .map(|transition| After {
                            transition,
                            ..after.clone()
                        })
                        .collect();
                    r.after.push(after);
                    r.after.extend(same);
                }
                Rule::r_memory => {
                    let name = self.ident(ei.next().unwrap());
                    let initial = self.expr(ei.next().unwrap());
                    r.memory.push(Memory { name, initial });
                }
                Rule::r_share => {
                    let (binders, next) = self.optional_binders(&mut ei);
                    let state = self.species_ref(next);
                    let probability = self.expr(ei.next().unwrap());
                    r.share.push(Share {
                        binders,
                        state,
                        probability,
                        span: espan,
                    });
                }
                Rule::r_combine => {
                    if r.combine_by_coin {
                        self.duplicate(espan, "`combine by coin`");
                    }
                    r.combine_by_coin = true;
                }
                Rule::r_listen => {
                    if r.listen_while_resampling {
                        self.duplicate(espan, "`listen while resampling`");
                    }
                    r.listen_while_resampling = true;
                }
                Rule::r_led => {
                    let (binders, next) = self.optional_binders(&mut ei);
                    let state = self.species_ref(next);
                    let colour = self.led_colour(ei.next().unwrap());
                    r.leds.push(Led {
                        binders,
                        state,
                        colour,
                        span: espan,
                    });
                }
                Rule::r_quantise => {
                    if r.quantise_percent {
                        self.duplicate(espan, "`quantise percent`");
                    }
                    r.quantise_percent = true;
                    r.quantise_when = ei.next().map(|e| self.expr(e));
                }
                Rule::r_entry | Rule::r_while => {
                    let (binders, next) = self.optional_binders(&mut ei);
                    let state = self.species_ref(next);
                    let actions = ei.map(|a| self.action(a)).collect();
                    r.actions.push(StateActions {
                        repeat: rule == Rule::r_while,
                        binders,
                        state,
                        actions,
                        span: espan,
                    });
                }
                Rule::r_reestimate => {
                    if r.reestimate {
                        self.duplicate(espan, "`reestimate own option`");
                    }
                    r.reestimate = true;
                }
                other => unreachable!("unexpected robot entry {other:?}"),
            }
        }
        r
    }

    /// One action of an `entry` or `while` list.
    fn action(&mut self, p: P) -> Action {
        let span = self.span(&p);
        let rule = p.as_rule();
        let mut inner = p.into_inner();
        let first = inner.next().unwrap();
        match rule {
            Rule::a_led => Action::Led(self.led_colour(first), span),
            Rule::a_set => {
                let mut ai = first.into_inner();
                let name = self.ident(ai.next().unwrap());
                Action::Set(name, self.expr(ai.next().unwrap()))
            }
            Rule::a_go => Action::Go(self.species_ref(first)),
            _ => {
                let motion = match first.as_rule() {
                    Rule::m_forward => Move::Forward,
                    Rule::m_stop => Move::Stop,
                    _ => {
                        let side = first.into_inner().next().unwrap();
                        match side.as_rule() {
                            Rule::m_left => Move::Pivot(Some(TurnSide::Left)),
                            Rule::m_right => Move::Pivot(Some(TurnSide::Right)),
                            Rule::m_either => Move::Pivot(None),
                            _ => Move::Toward(self.expr(side.into_inner().next().unwrap())),
                        }
                    }
                };
                let end = match inner.next() {
                    None => ActionEnd::Open,
                    Some(e) if e.as_rule() == Rule::a_until => {
                        ActionEnd::Until(self.expr(e.into_inner().next().unwrap()))
                    }
                    Some(e) => ActionEnd::For(self.duration(e.into_inner().next().unwrap())),
                };
                Action::Motion(MotionAction { motion, end, span })
            }
        }
    }

    /// `uniform(lo, hi)` or a fixed duration.
    fn duration(&mut self, d: P) -> Duration {
        if d.as_rule() == Rule::m_uniform {
            let mut lh = d.into_inner();
            let lo = self.expr(lh.next().unwrap());
            Duration::Uniform(lo, self.expr(lh.next().unwrap()))
        } else {
            Duration::Fixed(self.expr(d))
        }
    }

    /// A named colour or `rgb(r, g, b)`.
    fn led_colour(&mut self, c: P) -> LedColour {
        if c.as_rule() == Rule::led_rgb {
            let mut ch = c.into_inner().map(|e| self.expr(e));
            let (r0, g0, b0) = (ch.next(), ch.next(), ch.next());
            LedColour::Rgb(Box::new([r0.unwrap(), g0.unwrap(), b0.unwrap()]))
        } else {
            LedColour::Named(self.ident(c))
        }
    }

    /// `set a = x, b = y` after a transition.
    fn memory_sets(&mut self, p: P) -> Vec<(Ident, Expr)> {
        p.into_inner()
            .map(|assign| {
                let mut ai = assign.into_inner();
                let name = self.ident(ai.next().unwrap());
                (name, self.expr(ai.next().unwrap()))
            })
            .collect()
    }

    /// A setting given twice in one block.
    fn duplicate(&mut self, span: Span, what: &str) {
        self.errors.push(
            Diagnostic::error("SW002", format!("{what} is given twice"))
                .at(span, "second one here")
                .help("give it once"),
        );
    }

    fn expr(&mut self, p: P) -> Expr {
        let span = self.span(&p);
        if self.depth >= MAX_NESTING {
            return self.too_deep(span, format!("more than {MAX_NESTING} levels"));
        }
        self.depth += 1;
        let e = self.expr_node(p, span);
        self.depth -= 1;
        e
    }

    fn too_deep(&mut self, span: Span, what: String) -> Expr {
        if !self
            .errors
            .iter()
            .any(|d| d.message.contains("nests too deeply"))
        {
            let d = Diagnostic::error("SW000", "this expression nests too deeply").at(span, what);
            self.errors.push(d.help("split it into `let` definitions"));
        }
        Spanned::new(ExprKind::Number(0.0, Dim::NONE), span)
    }

    fn expr_node(&mut self, p: P, span: Span) -> Expr {
        match p.as_rule() {
            Rule::expr | Rule::postfix => self.expr(p.into_inner().next().unwrap()),
            Rule::if_expr => {
                let mut i = p.into_inner();
                let c = self.expr(i.next().unwrap());
                let a = self.expr(i.next().unwrap());
                let b = self.expr(i.next().unwrap());
                Spanned::new(ExprKind::If(Box::new(c), Box::new(a), Box::new(b)), span)
            }
            Rule::or_expr | Rule::and_expr | Rule::add_expr | Rule::mul_expr | Rule::cmp_expr => {
                self.left_assoc(p)
            }
            Rule::not_expr | Rule::unary => self.prefix(p),
            Rule::power => {
                let mut i = p.into_inner();
                let base = self.expr(i.next().unwrap());
                match (i.next(), i.next()) {
                    (Some(_), Some(exp)) => {
                        let exp = self.expr(exp);
                        Spanned::new(
                            ExprKind::Binary(BinaryOp::Pow, Box::new(base), Box::new(exp)),
                            span,
                        )
                    }
                    _ => base,
                }
            }
            Rule::call => {
                let mut i = p.into_inner();
                let name = self.ident(i.next().unwrap());
                let args = i.map(|a| self.expr(a)).collect();
                Spanned::new(ExprKind::Call(name, args), span)
            }
            Rule::indexed => {
                let mut i = p.into_inner();
                let name = self.ident(i.next().unwrap());
                let idx = i
                    .next()
                    .unwrap()
                    .into_inner()
                    .map(|a| self.expr(a))
                    .collect();
                Spanned::new(ExprKind::Index(name, idx), span)
            }
            Rule::name => Spanned::new(ExprKind::Name(p.as_str().to_string()), span),
            Rule::time => Spanned::new(ExprKind::Time, span),
            Rule::boolean => Spanned::new(ExprKind::Bool(p.as_str() == "true"), span),
            Rule::quantity => self.quantity(p),
            r => unreachable!("unexpected expression rule {r:?}"),
        }
    }

    fn quantity(&mut self, p: P) -> Expr {
        let span = self.span(&p);
        let mut i = p.into_inner();
        let number = i.next().unwrap();
        let value = match number.as_str().parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                let d = Diagnostic::error(
                    "SW000",
                    format!("`{}` is not a finite number", number.as_str()),
                );
                self.errors.push(d.at(self.span(&number), "too large"));
                0.0
            }
        };
        let (factor, dim) = i
            .next()
            .and_then(|u| units::unit(u.as_str()))
            .unwrap_or((1.0, Dim::NONE));
        Spanned::new(ExprKind::Number(value * factor, dim), span)
    }

    fn left_assoc(&mut self, p: P) -> Expr {
        let span = self.span(&p);
        if p.clone().into_inner().count() > 2 * MAX_CHAIN {
            return self.too_deep(span, format!("more than {MAX_CHAIN} operators in a row"));
        }
        let mut i = p.into_inner();
        let mut acc = self.expr(i.next().unwrap());
        while let Some(op) = i.next() {
            let rhs = self.expr(i.next().unwrap());
            let op = binary_op(op.as_str());
            let span = acc.span.to(rhs.span);
            acc = Spanned::new(ExprKind::Binary(op, Box::new(acc), Box::new(rhs)), span);
        }
        acc
    }

    fn prefix(&mut self, p: P) -> Expr {
        let span = self.span(&p);
        let parts: Vec<P> = p.into_inner().collect();
        if parts.len() > MAX_NESTING {
            return self.too_deep(span, format!("more than {MAX_NESTING} prefix operators"));
        }
        let (ops, operand) = parts.split_at(parts.len() - 1);
        let mut e = self.expr(operand[0].clone());
        for op in ops.iter().rev() {
            let kind = if op.as_rule() == Rule::op_neg {
                UnaryOp::Neg
            } else {
                UnaryOp::Not
            };
            let s = Span::new(self.file, op.as_span().start(), span.end);
            e = Spanned::new(ExprKind::Unary(kind, Box::new(e)), s);
        }
        e
    }
}

fn binary_op(s: &str) -> BinaryOp {
    match s {
        "+" => BinaryOp::Add,
        "-" => BinaryOp::Sub,
        "*" => BinaryOp::Mul,
        "/" => BinaryOp::Div,
        "==" => BinaryOp::Eq,
        "!=" => BinaryOp::Ne,
        "<" => BinaryOp::Lt,
        "<=" => BinaryOp::Le,
        ">" => BinaryOp::Gt,
        ">=" => BinaryOp::Ge,
        "and" => BinaryOp::And,
        "or" => BinaryOp::Or,
        other => unreachable!("grammar produced operator {other}"),
    }
}

/// Length of `text` without trailing whitespace and trailing `#` comments.
fn trimmed_len(text: &str) -> usize {
    let mut end = text.trim_end().len();
    loop {
        let body = &text[..end];
        let line_start = body.rfind('\n').map_or(0, |k| k + 1);
        // A comment starts at a `#` on the last line (the language has no `#` in strings).
        match body[line_start..].find('#') {
            Some(k) => end = body[..line_start + k].trim_end().len(),
            None => return end,
        }
        if end == 0 {
            return 0;
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn spans_end_at_the_last_token_not_at_trailing_comments() {
        assert_eq!(super::trimmed_len("rate k   # comment\n  "), 6);
        assert_eq!(super::trimmed_len("a\n  # one\n  # two\n"), 1);
        assert_eq!(super::trimmed_len("x + y"), 5);
        assert_eq!(super::trimmed_len("# only"), 0);
    }

    use super::*;

    fn parse(src: &str) -> File {
        parse_file(0, src).unwrap_or_else(|e| panic!("{e:?}"))
    }

    #[test]
    fn parses_an_indexed_reaction_with_a_guard() {
        let f = parse(
            "reaction inhibit[i in 1..n, j in 1..n where j != i]: C[i] + C[j] -> C[i] + U rate h(i) * v[i]",
        );
        let Item::Reaction(r) = &f.items[0] else {
            panic!("not a reaction")
        };
        assert_eq!(r.binders.vars.len(), 2);
        assert!(r.binders.guard.is_some());
        assert_eq!(r.reactants.len(), 2);
        assert_eq!(r.products[1].species.name.node, "U");
    }

    #[test]
    fn units_convert_to_base_units() {
        let f = parse("param tau0 = 5 min\nparam k = 2 /min");
        let Item::Param(a) = &f.items[0] else {
            panic!()
        };
        assert_eq!(a.value.node, ExprKind::Number(300.0, Dim::TIME));
        let Item::Param(b) = &f.items[1] else {
            panic!()
        };
        assert_eq!(b.value.node, ExprKind::Number(2.0 / 60.0, Dim::RATE));
    }

    #[test]
    fn precedence_and_power_are_conventional() {
        let e = parse_expr(0, "-2 ^ 2 + 3 * 4").unwrap();
        let ExprKind::Binary(BinaryOp::Add, l, _) = e.node else {
            panic!("{:?}", e.node)
        };
        assert!(matches!(l.node, ExprKind::Unary(UnaryOp::Neg, _)));
    }

    #[test]
    fn a_syntax_error_points_at_the_offending_token() {
        let err = parse_file(0, "param n = \nspecies X = 1").unwrap_err();
        assert_eq!(err.len(), 1);
        assert!(
            err[0].message.contains("expected an expression"),
            "{}",
            err[0].message
        );
    }

    #[test]
    fn batch_coefficients_and_empty_sides() {
        let f = parse("reaction batch: 0 -> 5 X rate alpha");
        let Item::Reaction(r) = &f.items[0] else {
            panic!()
        };
        assert!(r.reactants.is_empty());
        assert_eq!(
            r.products[0].coefficient.as_ref().unwrap().node,
            ExprKind::Number(5.0, Dim::NONE)
        );
    }
}
