//! A behaviour's per-state actions (`entry S: ...`, `while S: ...` in its robot block)
//! lowered to [`Action`] lists: colours resolved, memory names to slots, states to numbers,
//! durations and conditions to expressions over the robot's context (its memory and
//! inputs; the estimate a state's rule would read is not in scope here).
//! May import: foundation, front end, `ir`, `check` (through the [`Lowerer`]).

use super::agents::{colour, per_state, robot_ex};
use super::{Lowerer, plan::species_ref};
use crate::ast::{self, ActionEnd, Duration, TurnSide};
use crate::diagnostic::Diagnostic;
use crate::ir::program::{Action, End, Move};

/// Per state, its entry actions and its repeated (`while`) actions.
pub(super) type StateLists = (Vec<Vec<Action>>, Vec<Vec<Action>>);

pub(super) fn state_actions(
    lw: &mut Lowerer,
    robot: &ast::RobotBlock,
    states: usize,
) -> Option<StateLists> {
    let (mut entry, mut during) = (vec![Vec::new(); states], vec![Vec::new(); states]);
    let mut ok = true;
    for sa in &robot.actions {
        let lists = per_state(lw, &sa.binders, &sa.state, |lw, _| list(lw, &sa.actions));
        let Some(lists) = lists else {
            ok = false;
            continue;
        };
        let target = if sa.repeat { &mut during } else { &mut entry };
        for (s, actions) in lists {
            if !target[s as usize].is_empty() {
                lw.error(
                    Diagnostic::error(
                        "SW002",
                        format!(
                            "state `{}` has two `{}` lists",
                            lw.species_names[s as usize],
                            if sa.repeat { "while" } else { "entry" }
                        ),
                    )
                    .at(sa.span, "second list")
                    .help("write all its actions in one list, in order"),
                );
                ok = false;
            }
            target[s as usize] = actions;
        }
    }
    for (s, list) in during.iter().enumerate() {
        if !list.is_empty() && list.iter().all(|a| !matches!(a, Action::Move { .. })) {
            let span = robot.actions.iter().find(|a| a.repeat).map(|a| a.span);
            lw.error(
                Diagnostic::error(
                    "SW016",
                    format!(
                        "the `while` actions of state `{}` take no time",
                        lw.species_names[s]
                    ),
                )
                .at(span.unwrap_or(robot.span), "repeated without end")
                .help("a `while` list repeats for as long as the robot stays: give it a motion (`forward for 1 s`), or use `entry`"),
            );
            ok = false;
        }
    }
    ok.then_some((entry, during))
}

fn list(lw: &mut Lowerer, actions: &[ast::Action]) -> Option<Vec<Action>> {
    let out: Vec<Option<Action>> = actions.iter().map(|a| action(lw, a)).collect();
    out.into_iter().collect()
}

fn action(lw: &mut Lowerer, a: &ast::Action) -> Option<Action> {
    Some(match a {
        ast::Action::Led(ast::LedColour::Rgb(ch), _) => {
            let [r, g, b] = &**ch;
            let channels = [
                robot_ex(lw, r, None)?,
                robot_ex(lw, g, None)?,
                robot_ex(lw, b, None)?,
            ];
            // Constant channels are checked against 0..3 now; others the robot evaluates
            // when the action runs.
            if channels.iter().all(|c| c.constant().is_some()) {
                Action::Led(colour(lw, &ast::LedColour::Rgb(ch.clone()))?)
            } else {
                Action::LedOf(Box::new(channels))
            }
        }
        ast::Action::Led(c, _) => Action::Led(colour(lw, c)?),
        ast::Action::Set(name, value) => {
            let Some(crate::check::Symbol::Memory(k)) = lw.model.symbols.get(&name.node).copied()
            else {
                return None; // reported by the checker
            };
            Action::Set(k as u32, robot_ex(lw, value, None)?)
        }
        ast::Action::Go(state) => Action::Go(species_ref(lw, state)?),
        ast::Action::Motion(m) => Action::Move {
            motion: motion(lw, &m.motion)?,
            end: end(lw, &m.end)?,
        },
    })
}

fn motion(lw: &mut Lowerer, m: &ast::Move) -> Option<Move> {
    Some(match m {
        ast::Move::Forward => Move::Forward,
        ast::Move::Stop => Move::Stop,
        ast::Move::Pivot(side) => Move::Pivot(side.map(|s| s == TurnSide::Left)),
        ast::Move::Toward(angle) => Move::Toward(robot_ex(lw, angle, None)?),
    })
}

fn end(lw: &mut Lowerer, e: &ActionEnd) -> Option<End> {
    Some(match e {
        ActionEnd::Open => End::Open,
        ActionEnd::Until(c) => End::Until(robot_ex(lw, c, None)?),
        ActionEnd::For(Duration::Fixed(d)) => {
            let ex = robot_ex(lw, d, None)?;
            if let Some(v) = ex.constant()
                && v < 0.0
            {
                lw.error(
                    Diagnostic::error("SW008", format!("an action's duration is {v} s"))
                        .at(d.span, "negative")
                        .help("durations are at least 0 s"),
                );
                return None;
            }
            End::For(ex)
        }
        ActionEnd::For(Duration::Uniform(lo, hi)) => {
            let lo_v = super::agents::at_least(lw, lo, "an action's shortest duration", 0.0)?;
            let hi_v = lw.constant(hi, "an action's longest duration")?;
            if hi_v < lo_v {
                lw.error(
                    Diagnostic::error(
                        "SW008",
                        format!("uniform({lo_v} s, {hi_v} s) has its bounds the wrong way round"),
                    )
                    .at(hi.span, "below the shortest")
                    .help("write uniform(shortest, longest)"),
                );
                return None;
            }
            End::Uniform(lo_v, hi_v)
        }
    })
}
