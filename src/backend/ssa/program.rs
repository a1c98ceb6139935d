//! Expressions flattened to postfix code for the hot loop (the stop condition is evaluated
//! after every event). Evaluation has no allocation and no pointer chasing; every operator
//! is pure, so `if`, `and` and `or` evaluate both sides and select.

use crate::ast::BinaryOp;
use crate::ir::Ex;
use crate::ir::builtin::Builtin;
use crate::ir::ex::{aggregate, apply_binary, apply_builtin};

#[derive(Clone, Copy, Debug)]
enum Op {
    Const(f64),
    Species(u32),
    Time,
    Neg,
    Not,
    Bin(BinaryOp),
    Call(Builtin, u8),
    /// Aggregate over `ids[start..start + len]`.
    Agg(Builtin, u32, u32),
    /// Pops else, then, condition.
    Select,
}

/// The deepest stack [`Program::eval`] supports; deeper expressions use the tree.
const STACK: usize = 12;

#[derive(Clone, Debug)]
pub struct Program {
    code: Vec<Op>,
    ids: Vec<u32>,
    fallback: Option<Ex>,
}

impl Program {
    pub fn new(e: &Ex) -> Program {
        let mut p = Program {
            code: vec![],
            ids: vec![],
            fallback: None,
        };
        let depth = p.emit(e);
        if depth > STACK || e_has_wide_call(e) {
            p.fallback = Some(e.clone());
        }
        p
    }

    /// Emit code for `e`; returns the stack depth it needs.
    fn emit(&mut self, e: &Ex) -> usize {
        match e {
            Ex::Const(v) => self.push(Op::Const(*v), 1),
            Ex::Species(s) => self.push(Op::Species(*s), 1),
            // Lowering keeps averages and robot contexts out of reaction networks; NaN
            // shows a mistake instead of hiding it.
            Ex::Average(_) | Ex::Context(_) => self.push(Op::Const(f64::NAN), 1),
            Ex::Time => self.push(Op::Time, 1),
            Ex::Neg(a) => {
                let d = self.emit(a);
                self.push(Op::Neg, d)
            }
            Ex::Not(a) => {
                let d = self.emit(a);
                self.push(Op::Not, d)
            }
            Ex::Bin(op, a, b) => {
                let da = self.emit(a);
                let db = self.emit(b);
                self.push(Op::Bin(*op), da.max(db + 1))
            }
            Ex::Call(b, args) => {
                let mut depth = 0;
                for (k, a) in args.iter().enumerate() {
                    depth = depth.max(self.emit(a) + k);
                }
                self.push(Op::Call(*b, args.len() as u8), depth)
            }
            Ex::Agg(b, ids) => {
                let start = self.ids.len() as u32;
                self.ids.extend_from_slice(ids);
                self.push(Op::Agg(*b, start, ids.len() as u32), 1)
            }
            Ex::If(c, a, b) => {
                let dc = self.emit(c);
                let da = self.emit(a);
                let db = self.emit(b);
                self.push(Op::Select, dc.max(da + 1).max(db + 2))
            }
        }
    }

    fn push(&mut self, op: Op, depth: usize) -> usize {
        self.code.push(op);
        depth
    }

    #[inline]
    pub fn eval(&self, x: &[i64], t: f64) -> f64 {
        if let Some(e) = &self.fallback {
            return e.eval(x, t);
        }
        let mut stack = [0.0f64; STACK];
        let mut sp = 0usize;
        for op in &self.code {
            match *op {
                Op::Const(v) => {
                    stack[sp] = v;
                    sp += 1;
                }
                Op::Species(s) => {
                    stack[sp] = x[s as usize] as f64;
                    sp += 1;
                }
                Op::Time => {
                    stack[sp] = t;
                    sp += 1;
                }
                Op::Neg => stack[sp - 1] = -stack[sp - 1],
                Op::Not => stack[sp - 1] = if stack[sp - 1] == 0.0 { 1.0 } else { 0.0 },
                Op::Bin(op) => {
                    sp -= 1;
                    stack[sp - 1] = apply_binary(op, stack[sp - 1], stack[sp]);
                }
                Op::Call(b, n) => {
                    let n = n as usize;
                    let v = apply_builtin(b, &stack[sp - n..sp]);
                    sp -= n;
                    stack[sp] = v;
                    sp += 1;
                }
                Op::Agg(b, start, len) => {
                    stack[sp] = aggregate(b, x, &self.ids[start as usize..(start + len) as usize]);
                    sp += 1;
                }
                Op::Select => {
                    sp -= 2;
                    stack[sp - 1] = if stack[sp - 1] != 0.0 {
                        stack[sp]
                    } else {
                        stack[sp + 1]
                    };
                }
            }
        }
        stack[0]
    }
}

fn e_has_wide_call(e: &Ex) -> bool {
    let mut wide = false;
    e.visit(&mut |n| wide |= matches!(n, Ex::Call(_, args) if args.len() > 8));
    wide
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Postfix code and the tree agree on a mixed expression at many points.
    #[test]
    fn program_matches_tree_evaluation() {
        let e = Ex::Bin(
            BinaryOp::Or,
            Box::new(Ex::Bin(
                BinaryOp::Ge,
                Box::new(Ex::Agg(Builtin::Max, vec![0, 1, 2])),
                Box::new(Ex::Const(5.0)),
            )),
            Box::new(Ex::If(
                Box::new(Ex::Bin(
                    BinaryOp::Gt,
                    Box::new(Ex::Time),
                    Box::new(Ex::Const(1.0)),
                )),
                Box::new(Ex::Call(
                    Builtin::Min,
                    vec![Ex::Species(0), Ex::Neg(Box::new(Ex::Time))],
                )),
                Box::new(Ex::Agg(Builtin::ArgMax, vec![0, 1, 2])),
            )),
        );
        let p = Program::new(&e);
        for a in 0..6 {
            for t in [0.0, 0.5, 1.5, 3.0] {
                let x = [a, 5 - a, 2];
                assert_eq!(p.eval(&x, t), e.eval(&x, t), "x = {x:?}, t = {t}");
            }
        }
    }
}

/// The stop condition as checked after each event. Terms `t >= T` of the top-level `or`
/// with T at or past the horizon cannot hold between events (the run ends at the horizon
/// anyway), so only the other terms are evaluated; `max(C) >= c` becomes a direct scan.
#[derive(Clone, Debug)]
pub enum EventStop {
    Never,
    AnyAtLeast(Vec<u32>, f64),
    Program(Program),
}

impl EventStop {
    pub fn new(stop: &Ex, horizon: f64) -> EventStop {
        let mut terms = Vec::new();
        or_terms(stop, &mut terms);
        terms.retain(|e| !is_late_time_limit(e, horizon));
        match terms.as_slice() {
            [] => EventStop::Never,
            [Ex::Bin(BinaryOp::Ge, a, c)]
                if matches!(**a, Ex::Agg(Builtin::Max, _)) && c.constant().is_some() =>
            {
                let Ex::Agg(_, ids) = &**a else {
                    unreachable!("matched above")
                };
                EventStop::AnyAtLeast(ids.clone(), c.constant().expect("matched above"))
            }
            _ => {
                let joined = terms
                    .into_iter()
                    .cloned()
                    .reduce(|a, b| Ex::Bin(BinaryOp::Or, Box::new(a), Box::new(b)))
                    .expect("not empty");
                EventStop::Program(Program::new(&joined))
            }
        }
    }

    #[inline]
    pub fn holds(&self, x: &[i64], t: f64) -> bool {
        match self {
            EventStop::Never => false,
            EventStop::AnyAtLeast(ids, c) => ids.iter().any(|&i| x[i as usize] as f64 >= *c),
            EventStop::Program(p) => p.eval(x, t) != 0.0,
        }
    }
}

fn or_terms<'a>(e: &'a Ex, out: &mut Vec<&'a Ex>) {
    match e {
        Ex::Bin(BinaryOp::Or, a, b) => {
            or_terms(a, out);
            or_terms(b, out);
        }
        other => out.push(other),
    }
}

fn is_late_time_limit(e: &Ex, horizon: f64) -> bool {
    match e {
        Ex::Bin(BinaryOp::Ge | BinaryOp::Gt, a, b) if **a == Ex::Time => {
            b.constant().is_some_and(|c| c >= horizon)
        }
        Ex::Bin(BinaryOp::Le | BinaryOp::Lt, a, b) if **b == Ex::Time => {
            a.constant().is_some_and(|c| c >= horizon)
        }
        _ => false,
    }
}

#[cfg(test)]
mod stop_tests {
    use super::*;

    #[test]
    fn a_quorum_or_time_limit_becomes_a_direct_scan() {
        let stop = Ex::Bin(
            BinaryOp::Or,
            Box::new(Ex::Bin(
                BinaryOp::Ge,
                Box::new(Ex::Agg(Builtin::Max, vec![1, 2])),
                Box::new(Ex::Const(5.0)),
            )),
            Box::new(Ex::Bin(
                BinaryOp::Ge,
                Box::new(Ex::Time),
                Box::new(Ex::Const(10.0)),
            )),
        );
        let check = EventStop::new(&stop, 10.0);
        assert!(matches!(check, EventStop::AnyAtLeast(_, 5.0)));
        for x in [[0, 4, 4], [0, 5, 0], [9, 0, 4]] {
            assert_eq!(check.holds(&x, 3.0), stop.eval(&x, 3.0) != 0.0, "{x:?}");
        }
        assert!(matches!(
            EventStop::new(
                &Ex::Bin(BinaryOp::Ge, Box::new(Ex::Time), Box::new(Ex::Const(10.0))),
                10.0
            ),
            EventStop::Never
        ));
    }
}

/// A time-varying rate constant, evaluated at each thinning candidate. The schedules the
/// thesis uses (`k * ramp(a t + b)`, `k * step(a t + b)`, `a t + b`) get closed forms; the
/// rest runs as postfix code.
#[derive(Clone, Debug)]
pub enum Coefficient {
    Affine {
        slope: f64,
        intercept: f64,
    },
    Ramp {
        scale: f64,
        slope: f64,
        intercept: f64,
    },
    Step {
        scale: f64,
        slope: f64,
        intercept: f64,
    },
    Code(Program),
}

impl Coefficient {
    pub fn new(e: &Ex) -> Coefficient {
        let (scale, inner) = strip_scale(e);
        match inner {
            Ex::Call(Builtin::Ramp, args) if args[0].affine().is_some() => {
                let (slope, intercept) = args[0].affine().expect("checked");
                Coefficient::Ramp {
                    scale,
                    slope,
                    intercept,
                }
            }
            Ex::Call(Builtin::Step, args) if args[0].affine().is_some() => {
                let (slope, intercept) = args[0].affine().expect("checked");
                Coefficient::Step {
                    scale,
                    slope,
                    intercept,
                }
            }
            _ => match e.affine() {
                Some((slope, intercept)) => Coefficient::Affine { slope, intercept },
                None => Coefficient::Code(Program::new(e)),
            },
        }
    }

    /// Bounds over [t0, t1] for the closed forms (all monotone in t, so the end values are
    /// the bounds); `None` for general code, which the caller bounds by interval arithmetic.
    pub fn bounds(&self, t0: f64, t1: f64) -> Option<crate::ir::interval::Interval> {
        if matches!(self, Coefficient::Code(_)) {
            return None;
        }
        let (a, b) = (self.eval(&[], t0), self.eval(&[], t1));
        Some(crate::ir::interval::Interval {
            lo: a.min(b),
            hi: a.max(b),
        })
    }

    #[inline]
    pub fn eval(&self, x: &[i64], t: f64) -> f64 {
        match self {
            Coefficient::Affine { slope, intercept } => slope * t + intercept,
            Coefficient::Ramp {
                scale,
                slope,
                intercept,
            } => scale * (slope * t + intercept).clamp(0.0, 1.0),
            Coefficient::Step {
                scale,
                slope,
                intercept,
            } => {
                scale
                    * if slope * t + intercept >= 0.0 {
                        1.0
                    } else {
                        0.0
                    }
            }
            Coefficient::Code(p) => p.eval(x, t),
        }
    }
}

/// `k * inner` with the constant factors and divisors of a product pulled out.
fn strip_scale(e: &Ex) -> (f64, &Ex) {
    match e {
        Ex::Bin(BinaryOp::Mul, a, b) => match (a.constant(), b.constant()) {
            (Some(k), _) => {
                let (s, inner) = strip_scale(b);
                (k * s, inner)
            }
            (_, Some(k)) => {
                let (s, inner) = strip_scale(a);
                (s * k, inner)
            }
            _ => (1.0, e),
        },
        Ex::Bin(BinaryOp::Div, a, b) if b.constant().is_some_and(|k| k != 0.0) => {
            let (s, inner) = strip_scale(a);
            (s / b.constant().expect("checked"), inner)
        }
        _ => (1.0, e),
    }
}

#[cfg(test)]
mod coefficient_tests {
    use super::*;

    fn ramp_coefficient() -> Ex {
        // 100 * ramp(t / 5.5) * 9
        let ramp = Ex::Call(
            Builtin::Ramp,
            vec![Ex::Bin(
                BinaryOp::Div,
                Box::new(Ex::Time),
                Box::new(Ex::Const(5.5)),
            )],
        );
        Ex::Bin(
            BinaryOp::Mul,
            Box::new(Ex::Bin(
                BinaryOp::Mul,
                Box::new(Ex::Const(100.0)),
                Box::new(ramp),
            )),
            Box::new(Ex::Const(9.0)),
        )
    }

    #[test]
    fn closed_forms_agree_with_the_tree_to_rounding() {
        let step = Ex::Bin(
            BinaryOp::Mul,
            Box::new(Ex::Const(3.0)),
            Box::new(Ex::Call(
                Builtin::Step,
                vec![Ex::Bin(
                    BinaryOp::Sub,
                    Box::new(Ex::Time),
                    Box::new(Ex::Const(2.0)),
                )],
            )),
        );
        let affine = Ex::Bin(
            BinaryOp::Add,
            Box::new(Ex::Const(0.5)),
            Box::new(Ex::Bin(
                BinaryOp::Mul,
                Box::new(Ex::Const(0.1)),
                Box::new(Ex::Time),
            )),
        );
        for e in [ramp_coefficient(), step, affine] {
            let c = Coefficient::new(&e);
            assert!(
                !matches!(c, Coefficient::Code(_)),
                "{e:?} should have a closed form"
            );
            for k in 0..100 {
                let t = k as f64 * 0.1;
                let (a, b) = (c.eval(&[], t), e.eval(&[], t));
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "t = {t}: {a} vs {b}"
                );
            }
        }
    }
}
