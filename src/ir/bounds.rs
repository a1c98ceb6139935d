//! Interval evaluation: bounds of an expression over a time window with the state fixed.
//! The SSA engine thins time-varying propensities against these bounds, so they must be
//! valid (never below the true maximum); they need not be tight. Each builtin bounds
//! itself ([`super::builtin::Builtin::bound`]).

use super::ex::{Ex, apply_binary};
use super::interval::{ANY, BOOL, Interval};
use crate::ast::BinaryOp;

/// Bounds of `e` for t in [t0, t1], state `x`.
pub fn bounds(e: &Ex, x: &[i64], t0: f64, t1: f64) -> Interval {
    match e {
        Ex::Time => Interval::new(t0, t1),
        Ex::Const(_) | Ex::Species(_) | Ex::Average(_) | Ex::Context(_) | Ex::Agg(..) => {
            Interval::point(e.eval(x, t0))
        }
        Ex::Neg(a) => {
            let i = bounds(a, x, t0, t1);
            Interval::new(-i.hi, -i.lo)
        }
        Ex::Not(a) => logical(bounds(a, x, t0, t1), |v| v == 0.0),
        Ex::Bin(op, a, b) => binary(*op, bounds(a, x, t0, t1), bounds(b, x, t0, t1)),
        Ex::Call(b, args) => b.bound(
            &args
                .iter()
                .map(|a| bounds(a, x, t0, t1))
                .collect::<Vec<_>>(),
        ),
        Ex::If(c, a, b) => {
            let ic = bounds(c, x, t0, t1);
            if ic.lo > 0.0 || ic.hi < 0.0 {
                bounds(a, x, t0, t1)
            } else if ic.is_point() {
                bounds(b, x, t0, t1)
            } else {
                bounds(a, x, t0, t1).hull(bounds(b, x, t0, t1))
            }
        }
    }
}

fn logical(i: Interval, f: impl Fn(f64) -> bool) -> Interval {
    if i.is_point() {
        Interval::point(if f(i.lo) { 1.0 } else { 0.0 })
    } else {
        BOOL
    }
}

fn binary(op: BinaryOp, a: Interval, b: Interval) -> Interval {
    match op {
        BinaryOp::Add => Interval::new(a.lo + b.lo, a.hi + b.hi),
        BinaryOp::Sub => Interval::new(a.lo - b.hi, a.hi - b.lo),
        BinaryOp::Mul => a.corners(b, |p, q| p * q),
        BinaryOp::Div if b.lo > 0.0 || b.hi < 0.0 => a.corners(b, |p, q| p / q),
        BinaryOp::Div => ANY,
        BinaryOp::Pow if a.lo > 0.0 || (b.is_point() && b.lo.fract() == 0.0 && a.lo >= 0.0) => {
            a.corners(b, f64::powf)
        }
        BinaryOp::Pow if a.is_point() && b.is_point() => Interval::point(a.lo.powf(b.lo)),
        BinaryOp::Pow if b.is_point() && b.lo.fract() == 0.0 && b.lo.abs() < 1e9 => {
            integer_power(a, b.lo)
        }
        BinaryOp::Pow => ANY,
        _ if a.is_point() && b.is_point() => Interval::point(apply_binary(op, a.lo, b.lo)),
        BinaryOp::Lt if a.hi < b.lo => Interval::point(1.0),
        // `t < c` over [c, end) is false throughout (the window just after a timed change
        // at c): bounding it as maybe made thinning use the old value's rate, so a run
        // took time proportional to a changed-away rate constant.
        BinaryOp::Lt if a.lo >= b.hi => Interval::point(0.0),
        BinaryOp::Le if a.lo > b.hi => Interval::point(0.0),
        BinaryOp::Le if a.hi <= b.lo => Interval::point(1.0),
        BinaryOp::Gt if a.lo > b.hi => Interval::point(1.0),
        BinaryOp::Gt if a.hi <= b.lo => Interval::point(0.0),
        BinaryOp::Ge if a.hi < b.lo => Interval::point(0.0),
        BinaryOp::Ge if a.lo >= b.hi => Interval::point(1.0),
        _ => BOOL,
    }
}

/// `[lo, hi]^k` for a whole k when the base may be negative: odd powers are monotone, even
/// powers dip to 0 when the base straddles it; negative powers blow up across 0.
fn integer_power(a: Interval, k: f64) -> Interval {
    if k < 0.0 && a.lo <= 0.0 && a.hi >= 0.0 {
        return ANY;
    }
    let (p, q) = (a.lo.powf(k), a.hi.powf(k));
    let even = k % 2.0 == 0.0;
    if even && a.lo < 0.0 && a.hi > 0.0 {
        return Interval::new(0.0, p.max(q));
    }
    Interval::new(p, q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::builtin::Builtin;

    fn ramp_rate() -> Ex {
        // 100 * ramp(t / 5)
        Ex::Bin(
            BinaryOp::Mul,
            Box::new(Ex::Const(100.0)),
            Box::new(Ex::Call(
                Builtin::Ramp,
                vec![Ex::Bin(
                    BinaryOp::Div,
                    Box::new(Ex::Time),
                    Box::new(Ex::Const(5.0)),
                )],
            )),
        )
    }

    /// After a timed change at c (a parameter lowered to `if t < c then old else new`),
    /// the window [c, end] sees only the new value: a point, so no thinning at the old
    /// rate (a change of 1e12 at t = 0 took days).
    #[test]
    fn a_changed_parameter_is_exact_from_the_change_on() {
        let changed = |op| {
            Ex::If(
                Box::new(Ex::Bin(op, Box::new(Ex::Time), Box::new(Ex::Const(2.0)))),
                Box::new(Ex::Const(1e12)),
                Box::new(Ex::Const(1.0)),
            )
        };
        assert_eq!(
            bounds(&changed(BinaryOp::Lt), &[], 2.0, 3.0),
            Interval::point(1.0)
        );
        assert_eq!(
            bounds(&changed(BinaryOp::Gt), &[], 1.0, 2.0),
            Interval::point(1.0)
        );
        assert_eq!(bounds(&changed(BinaryOp::Le), &[], 2.0, 3.0).hi, 1e12);
    }

    #[test]
    fn a_ramp_is_bounded_by_its_value_at_the_window_end() {
        let i = bounds(&ramp_rate(), &[], 1.0, 2.0);
        assert_eq!(i, Interval { lo: 20.0, hi: 40.0 });
    }

    #[test]
    fn bounds_contain_every_sampled_value() {
        let e = ramp_rate();
        for k in 0..100 {
            let (t0, t1) = (k as f64 * 0.07, k as f64 * 0.07 + 0.3);
            let b = bounds(&e, &[], t0, t1);
            for j in 0..=10 {
                let v = e.eval(&[], t0 + (t1 - t0) * j as f64 / 10.0);
                assert!(b.lo <= v && v <= b.hi, "{v} outside {b:?}");
            }
        }
    }

    #[test]
    fn integer_powers_of_a_sign_changing_base_are_bounded() {
        // (t - 5)^2 over [4, 7]: from 0 (at t = 5) to 4 (at t = 7).
        let e = Ex::Bin(
            BinaryOp::Pow,
            Box::new(Ex::Bin(
                BinaryOp::Sub,
                Box::new(Ex::Time),
                Box::new(Ex::Const(5.0)),
            )),
            Box::new(Ex::Const(2.0)),
        );
        assert_eq!(bounds(&e, &[], 4.0, 7.0), Interval { lo: 0.0, hi: 4.0 });
        let cube = Ex::Bin(
            BinaryOp::Pow,
            Box::new(Ex::Bin(
                BinaryOp::Sub,
                Box::new(Ex::Time),
                Box::new(Ex::Const(5.0)),
            )),
            Box::new(Ex::Const(3.0)),
        );
        assert_eq!(bounds(&cube, &[], 4.0, 7.0), Interval { lo: -1.0, hi: 8.0 });
    }

    #[test]
    fn a_step_is_exact_away_from_its_jump() {
        let e = Ex::Call(
            Builtin::Step,
            vec![Ex::Bin(
                BinaryOp::Sub,
                Box::new(Ex::Time),
                Box::new(Ex::Const(5.0)),
            )],
        );
        assert!(bounds(&e, &[], 5.5, 7.0).is_point());
        assert_eq!(bounds(&e, &[], 4.0, 6.0), Interval { lo: 0.0, hi: 1.0 });
        let mut bp = vec![];
        e.breakpoints(&mut bp);
        assert_eq!(bp, vec![5.0]);
    }
}
