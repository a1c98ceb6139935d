//! The span-free expression IR the engines evaluate: names resolved to species indices,
//! parameters, `let` values and user functions substituted, constants folded. Offers point
//! evaluation, interval evaluation over a time window (for thinning bounds), and the times
//! at which an expression jumps (breakpoints).

use crate::ast::BinaryOp;
use crate::ir::builtin::Builtin;

#[derive(Clone, Debug, PartialEq)]
pub enum Ex {
    Const(f64),
    /// The count of species k.
    Species(u32),
    /// Trailing average k of the plan (`average(x, W)`; agent back-ends fill it).
    Average(u32),
    /// Slot k of a robot rule's context (see [`crate::ir::program::Rule`]'s `rate`): 0 the
    /// robot's own estimate, 1 the sender's, `2 + m` memory m.
    Context(u32),
    Time,
    Neg(Box<Ex>),
    Not(Box<Ex>),
    Bin(BinaryOp, Box<Ex>, Box<Ex>),
    Call(Builtin, Vec<Ex>),
    /// sum / max / min / argmax / argmin over the listed species (argmax is 1-based).
    Agg(Builtin, Vec<u32>),
    If(Box<Ex>, Box<Ex>, Box<Ex>),
}

fn truth(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

pub fn apply_binary(op: BinaryOp, a: f64, b: f64) -> f64 {
    match op {
        BinaryOp::Add => a + b,
        BinaryOp::Sub => a - b,
        BinaryOp::Mul => a * b,
        BinaryOp::Div => a / b,
        BinaryOp::Pow => a.powf(b),
        BinaryOp::Eq => truth(a == b),
        BinaryOp::Ne => truth(a != b),
        BinaryOp::Lt => truth(a < b),
        BinaryOp::Le => truth(a <= b),
        BinaryOp::Gt => truth(a > b),
        BinaryOp::Ge => truth(a >= b),
        BinaryOp::And => truth(a != 0.0 && b != 0.0),
        BinaryOp::Or => truth(a != 0.0 || b != 0.0),
    }
}

/// The value of a plain builtin call (see [`Builtin::apply`]).
pub fn apply_builtin(b: Builtin, args: &[f64]) -> f64 {
    b.apply(args)
}

/// sum / max / min / argmax / argmin of the listed species (argmax is 1-based).
pub fn aggregate(b: Builtin, x: &[i64], ids: &[u32]) -> f64 {
    let vals = ids.iter().map(|&i| x[i as usize]);
    match b {
        Builtin::Sum => vals.sum::<i64>() as f64,
        Builtin::Max => vals.max().unwrap_or(0) as f64,
        Builtin::Min => vals.min().unwrap_or(0) as f64,
        Builtin::ArgMax => pick(vals, |a, b| a > b),
        Builtin::ArgMin => pick(vals, |a, b| a < b),
        _ => unreachable!("not an aggregate"),
    }
}

/// What an expression reads: species counts (`Ex::Species`, `Ex::Agg`), trailing averages
/// (`Ex::Average`) or a robot's context slots (`Ex::Context`). A view that has no such
/// values reads NaN, which makes a lowering mistake visible instead of silently 0.
pub trait Counts {
    fn count(&self, i: u32) -> f64;
    fn aggregate(&self, b: Builtin, ids: &[u32]) -> f64;
    fn average(&self, _k: u32) -> f64 {
        f64::NAN
    }
    fn context(&self, _k: u32) -> f64 {
        f64::NAN
    }
}

impl Counts for [i64] {
    fn count(&self, i: u32) -> f64 {
        self[i as usize] as f64
    }
    fn aggregate(&self, b: Builtin, ids: &[u32]) -> f64 {
        aggregate(b, self, ids)
    }
}

/// A robot rule's context slots. Robot rates never read counts or aggregate (lowering
/// rejects it).
impl Counts for [f64] {
    fn count(&self, _: u32) -> f64 {
        f64::NAN
    }
    fn aggregate(&self, _: Builtin, _: &[u32]) -> f64 {
        f64::NAN
    }
    fn context(&self, k: u32) -> f64 {
        self[k as usize]
    }
}

/// Species counts and the current trailing averages (`average(x, W)`).
pub struct WithAverages<'a> {
    pub counts: &'a [i64],
    pub averages: &'a [f64],
}

impl Counts for WithAverages<'_> {
    fn count(&self, i: u32) -> f64 {
        self.counts[i as usize] as f64
    }
    fn aggregate(&self, b: Builtin, ids: &[u32]) -> f64 {
        aggregate(b, self.counts, ids)
    }
    fn average(&self, k: u32) -> f64 {
        self.averages[k as usize]
    }
}

/// 1-based position of the first extreme value.
fn pick(vals: impl Iterator<Item = i64>, better: impl Fn(i64, i64) -> bool) -> f64 {
    let mut best: Option<(usize, i64)> = None;
    for (k, v) in vals.enumerate() {
        if best.is_none_or(|(_, b)| better(v, b)) {
            best = Some((k, v));
        }
    }
    best.map(|(k, _)| (k + 1) as f64).unwrap_or(0.0)
}

impl Ex {
    pub fn constant(&self) -> Option<f64> {
        if let Ex::Const(v) = self {
            Some(*v)
        } else {
            None
        }
    }

    pub fn eval(&self, x: &[i64], t: f64) -> f64 {
        self.eval_in(x, t)
    }

    /// Evaluate with trailing averages (agent back-ends; see [`WithAverages`]).
    pub fn eval_averaged(&self, x: &WithAverages, t: f64) -> f64 {
        self.eval_in(x, t)
    }

    /// Evaluate over real-valued slots (a robot's context: slot 0 is its estimate).
    pub fn eval_f(&self, x: &[f64], t: f64) -> f64 {
        self.eval_in(x, t)
    }

    fn eval_in<C: Counts + ?Sized>(&self, x: &C, t: f64) -> f64 {
        match self {
            Ex::Const(v) => *v,
            Ex::Species(i) => x.count(*i),
            Ex::Average(k) => x.average(*k),
            Ex::Context(k) => x.context(*k),
            Ex::Time => t,
            Ex::Neg(a) => -a.eval_in(x, t),
            Ex::Not(a) => truth(a.eval_in(x, t) == 0.0),
            Ex::Bin(BinaryOp::And, a, b) => truth(a.eval_in(x, t) != 0.0 && b.eval_in(x, t) != 0.0),
            Ex::Bin(BinaryOp::Or, a, b) => truth(a.eval_in(x, t) != 0.0 || b.eval_in(x, t) != 0.0),
            Ex::Bin(op, a, b) => apply_binary(*op, a.eval_in(x, t), b.eval_in(x, t)),
            Ex::Call(b, args) => {
                let mut vals = [0.0; 4];
                if args.len() <= 4 {
                    for (v, a) in vals.iter_mut().zip(args) {
                        *v = a.eval_in(x, t);
                    }
                    apply_builtin(*b, &vals[..args.len()])
                } else {
                    apply_builtin(
                        *b,
                        &args.iter().map(|a| a.eval_in(x, t)).collect::<Vec<_>>(),
                    )
                }
            }
            Ex::Agg(b, ids) => x.aggregate(*b, ids),
            Ex::If(c, a, b) => {
                if c.eval_in(x, t) != 0.0 {
                    a.eval_in(x, t)
                } else {
                    b.eval_in(x, t)
                }
            }
        }
    }

    pub fn reads_time(&self) -> bool {
        let mut found = false;
        self.visit(&mut |e| found |= matches!(e, Ex::Time));
        found
    }

    /// Whether it reads a trailing average.
    pub fn reads_average(&self) -> bool {
        let mut found = false;
        self.visit(&mut |e| found |= matches!(e, Ex::Average(_)));
        found
    }

    /// The context slots it reads, sorted and unique.
    pub fn context_slots(&self) -> Vec<u32> {
        let mut out = Vec::new();
        self.visit(&mut |e| {
            if let Ex::Context(k) = e {
                out.push(*k)
            }
        });
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Species read by this expression, sorted and unique.
    pub fn species(&self) -> Vec<u32> {
        let mut out = Vec::new();
        self.visit(&mut |e| match e {
            Ex::Species(i) => out.push(*i),
            Ex::Agg(_, ids) => out.extend_from_slice(ids),
            _ => {}
        });
        out.sort_unstable();
        out.dedup();
        out
    }

    pub fn visit(&self, f: &mut impl FnMut(&Ex)) {
        f(self);
        match self {
            Ex::Neg(a) | Ex::Not(a) => a.visit(f),
            Ex::Bin(_, a, b) => {
                a.visit(f);
                b.visit(f);
            }
            Ex::Call(_, args) => args.iter().for_each(|a| a.visit(f)),
            Ex::If(c, a, b) => {
                c.visit(f);
                a.visit(f);
                b.visit(f);
            }
            Ex::Const(_)
            | Ex::Species(_)
            | Ex::Average(_)
            | Ex::Context(_)
            | Ex::Time
            | Ex::Agg(..) => {}
        }
    }

    /// `Some((slope, intercept))` when the expression is `slope * t + intercept`.
    pub fn affine(&self) -> Option<(f64, f64)> {
        match self {
            Ex::Const(v) => Some((0.0, *v)),
            Ex::Time => Some((1.0, 0.0)),
            Ex::Neg(a) => a.affine().map(|(s, c)| (-s, -c)),
            Ex::Bin(BinaryOp::Add, a, b) => a
                .affine()
                .zip(b.affine())
                .map(|((s1, c1), (s2, c2))| (s1 + s2, c1 + c2)),
            Ex::Bin(BinaryOp::Sub, a, b) => a
                .affine()
                .zip(b.affine())
                .map(|((s1, c1), (s2, c2))| (s1 - s2, c1 - c2)),
            Ex::Bin(BinaryOp::Mul, a, b) => match (a.affine()?, b.affine()?) {
                ((0.0, k), (s, c)) | ((s, c), (0.0, k)) => Some((k * s, k * c)),
                _ => None,
            },
            Ex::Bin(BinaryOp::Div, a, b) => match (a.affine()?, b.affine()?) {
                ((s, c), (0.0, k)) if k != 0.0 => Some((s / k, c / k)),
                _ => None,
            },
            _ => None,
        }
    }

    /// Times where the expression may jump or kink: where a builtin's argument reaches one
    /// of its kinks (`step` at 0, `ramp` at 0 and 1) and where compared differences are 0,
    /// where those are affine in `t`.
    pub fn breakpoints(&self, out: &mut Vec<f64>) {
        let mut root = |e: &Ex, level: f64| {
            if let Some((s, c)) = e.affine()
                && s != 0.0
            {
                out.push((level - c) / s);
            }
        };
        self.visit(&mut |e| match e {
            Ex::Call(b, a) if !b.kinks().is_empty() => {
                b.kinks().iter().for_each(|level| root(&a[0], *level))
            }
            Ex::Bin(op, a, b) if op.is_comparison() => {
                root(&Ex::Bin(BinaryOp::Sub, a.clone(), b.clone()), 0.0)
            }
            _ => {}
        });
    }
}
