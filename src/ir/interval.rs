//! Closed intervals of reals, for bounding an expression over a time window (see
//! [`super::bounds`]); a NaN end widens to the whole line, so a bound is never too tight.

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

pub const ANY: Interval = Interval {
    lo: f64::NEG_INFINITY,
    hi: f64::INFINITY,
};
pub const BOOL: Interval = Interval { lo: 0.0, hi: 1.0 };

impl Interval {
    pub fn point(v: f64) -> Self {
        Interval { lo: v, hi: v }
    }
    pub fn new(a: f64, b: f64) -> Self {
        if a.is_nan() || b.is_nan() {
            ANY
        } else {
            Interval {
                lo: a.min(b),
                hi: a.max(b),
            }
        }
    }
    pub fn is_point(self) -> bool {
        self.lo == self.hi
    }
    pub fn hull(self, o: Interval) -> Interval {
        Interval {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }
    /// Apply a monotone non-decreasing function.
    pub fn monotone(self, f: impl Fn(f64) -> f64) -> Interval {
        Interval::new(f(self.lo), f(self.hi))
    }
    pub fn corners(self, o: Interval, f: impl Fn(f64, f64) -> f64) -> Interval {
        let c = [
            f(self.lo, o.lo),
            f(self.lo, o.hi),
            f(self.hi, o.lo),
            f(self.hi, o.hi),
        ];
        if c.iter().any(|v| v.is_nan()) {
            return ANY;
        }
        Interval {
            lo: c.iter().copied().fold(f64::INFINITY, f64::min),
            hi: c.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}
