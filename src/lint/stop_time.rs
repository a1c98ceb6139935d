//! SW108 stop-reads-time.
//!
//! **What it does.** Reports a stop condition that reads `t` other than through comparisons
//! affine in `t` (`t >= 10 s`, `t - tau > 0 s`).
//!
//! **Why is this bad.** The engine checks the stop condition after every event and at every
//! breakpoint; the breakpoints of affine comparisons are known in advance, but a condition
//! like `X * t >= 6 s` can become true between events and is only seen at the next one.
//!
//! **Example.** `stop when X * t >= 6 s or t >= 10 s`; write the time part as its own
//! comparison, e.g. `t >= 6 s / X` is not affine either, so prefer a fixed threshold.

use super::Context;
use crate::ast::BinaryOp;
use crate::diagnostic::Diagnostic;
use crate::ir::Ex;

pub fn check(linted: &Context) -> Vec<Diagnostic> {
    let Some(x) = linted.experiment else {
        return vec![];
    };
    let Some(span) = linted
        .checked
        .model
        .experiment
        .stop
        .as_ref()
        .map(|e| e.span)
    else {
        return vec![];
    };
    if !x
        .conditions
        .iter()
        .any(|c| reads_time_nonaffinely(&c.plan.stop))
    {
        return vec![];
    }
    vec![
        Diagnostic::warning("SW108", "the stop condition reads `t` in a way whose crossing time is not known in advance")
            .at(span, "checked only after events and at breakpoints")
            .help("compare `t` with a constant (`t >= 10 s`) so the engine can stop exactly when it holds"),
    ]
}

fn reads_time_nonaffinely(e: &Ex) -> bool {
    match e {
        Ex::Time => true,
        Ex::Bin(op, a, b)
            if op.is_comparison()
                && Ex::Bin(BinaryOp::Sub, a.clone(), b.clone())
                    .affine()
                    .is_some() =>
        {
            false
        }
        Ex::Bin(_, a, b) => reads_time_nonaffinely(a) || reads_time_nonaffinely(b),
        Ex::Neg(a) | Ex::Not(a) => reads_time_nonaffinely(a),
        Ex::Call(_, args) => args.iter().any(reads_time_nonaffinely),
        Ex::If(c, a, b) => [c, a, b].iter().any(|e| reads_time_nonaffinely(e)),
        Ex::Const(_) | Ex::Species(_) | Ex::Average(_) | Ex::Context(_) | Ex::Agg(..) => false,
    }
}
