//! The built-in functions of the expression language, each in one place: its name, how
//! many arguments it takes, its value, its bounds over intervals (for the SSA engine's
//! thinning), where it jumps, and its unit rule (for the checker). Adding a builtin is a
//! variant, a row of [`NAMES`] and an arm in each `match` below (docs/architecture.md).
//! May import: foundation, `ir::interval`.

use super::interval::{ANY, Interval};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Builtin {
    Exp,
    Log,
    Sqrt,
    Abs,
    /// Sine and cosine of an angle in radians.
    Sin,
    Cos,
    Min,
    Max,
    Clamp,
    /// Heaviside step: 1 when the argument is >= 0, else 0.
    Step,
    /// Unit ramp: clamp(x, 0, 1).
    Ramp,
    /// The largest whole number <= x.
    Floor,
    /// The nearest whole number, halves away from zero (2.5 -> 3, -2.5 -> -3).
    Round,
    Sum,
    ArgMax,
    ArgMin,
    /// `average(x, W)`: the mean of x over the last W of the run (agent back-ends; lowered
    /// to a trailing average the back-end keeps, never evaluated as a call).
    Average,
    /// `bit(x, k)`: bit k (from 0, the lowest) of the whole number floor(x), 0 or 1 (a
    /// sensor's sector bitmask: `bit(pheromone, 2)`); 0 for negative x or k outside 0..52.
    Bit,
    /// `direction(k, n)`: the angle of direction k of n equal sectors counter-clockwise,
    /// 2 pi k / n, wrapped into [-pi, pi) radians (`pivot toward direction(depot, 8)`).
    Direction,
}

pub const NAMES: &[(&str, Builtin)] = &[
    ("exp", Builtin::Exp),
    ("log", Builtin::Log),
    ("sqrt", Builtin::Sqrt),
    ("abs", Builtin::Abs),
    ("sin", Builtin::Sin),
    ("cos", Builtin::Cos),
    ("min", Builtin::Min),
    ("max", Builtin::Max),
    ("clamp", Builtin::Clamp),
    ("step", Builtin::Step),
    ("ramp", Builtin::Ramp),
    ("floor", Builtin::Floor),
    ("round", Builtin::Round),
    ("sum", Builtin::Sum),
    ("argmax", Builtin::ArgMax),
    ("argmin", Builtin::ArgMin),
    ("average", Builtin::Average),
    ("bit", Builtin::Bit),
    ("direction", Builtin::Direction),
];

pub fn lookup(name: &str) -> Option<Builtin> {
    NAMES.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}

/// How a builtin's result unit follows from its arguments' units.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnitRule {
    /// The argument must be a plain number, and so is the result (`exp`, `floor`: a whole
    /// number of metres depends on the unit written, so `floor(x / 1 cm)` says which).
    Plain,
    /// Any argument unit; the result is a plain number (`step`).
    PlainResult,
    /// The result has the argument's unit (`abs`).
    Same,
    /// Every argument has the same unit, which the result has (`min`, `clamp`).
    AllSame,
    /// Half the argument's unit (`sqrt`).
    Root,
    /// Not a plain call: aggregates and `average` are checked on their own.
    Special,
}

impl Builtin {
    /// Does a call with `n` plain arguments fit? (A call on a whole species family, such
    /// as `max(C)`, is an aggregate and is not counted here.)
    pub fn accepts(self, n: usize) -> bool {
        match self {
            Builtin::Min | Builtin::Max => n >= 2,
            Builtin::Clamp => n == 3,
            Builtin::Bit | Builtin::Direction => n == 2,
            Builtin::Sum | Builtin::ArgMax | Builtin::ArgMin => false,
            Builtin::Average => n == 2,
            _ => n == 1,
        }
    }

    /// What a call with the wrong number of arguments is told it takes.
    pub fn arity_text(self) -> &'static str {
        match self {
            Builtin::Min | Builtin::Max => "two or more arguments (or one species family)",
            Builtin::Clamp => "three arguments: clamp(x, low, high)",
            Builtin::Bit => "two arguments: bit(x, k)",
            Builtin::Direction => "two arguments: direction(k, n)",
            _ => "one argument",
        }
    }

    /// Takes a whole species family, e.g. `max(C)`, `argmax(C)`, `sum(C)`.
    pub fn can_aggregate(self) -> bool {
        matches!(
            self,
            Builtin::Min | Builtin::Max | Builtin::Sum | Builtin::ArgMax | Builtin::ArgMin
        )
    }

    pub fn unit_rule(self) -> UnitRule {
        match self {
            Builtin::Exp
            | Builtin::Log
            | Builtin::Ramp
            | Builtin::Sin
            | Builtin::Cos
            | Builtin::Floor
            | Builtin::Round
            | Builtin::Bit
            | Builtin::Direction => UnitRule::Plain,
            Builtin::Step => UnitRule::PlainResult,
            Builtin::Abs => UnitRule::Same,
            Builtin::Sqrt => UnitRule::Root,
            Builtin::Min | Builtin::Max | Builtin::Clamp => UnitRule::AllSame,
            Builtin::Sum | Builtin::ArgMax | Builtin::ArgMin | Builtin::Average => {
                UnitRule::Special
            }
        }
    }

    /// The value of a plain call (arity checked by the checker).
    pub fn apply(self, args: &[f64]) -> f64 {
        let x = args[0];
        match self {
            Builtin::Exp => x.exp(),
            Builtin::Log => x.ln(),
            Builtin::Sqrt => x.sqrt(),
            Builtin::Abs => x.abs(),
            Builtin::Sin => x.sin(),
            Builtin::Cos => x.cos(),
            Builtin::Min => args.iter().copied().fold(f64::INFINITY, f64::min),
            Builtin::Max => args.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Builtin::Clamp => x.max(args[1]).min(args[2]),
            Builtin::Step => truth(x >= 0.0),
            Builtin::Ramp => x.clamp(0.0, 1.0),
            Builtin::Floor => x.floor(),
            Builtin::Round => x.round(),
            Builtin::Bit => bit(x, args[1]),
            Builtin::Direction => direction(x, args[1]),
            Builtin::Sum | Builtin::ArgMax | Builtin::ArgMin => {
                unreachable!("aggregates are Ex::Agg")
            }
            Builtin::Average => unreachable!("averages are lowered to trailing-average slots"),
        }
    }

    /// Bounds of a call whose arguments lie in `args`: valid, not necessarily tight.
    pub fn bound(self, args: &[Interval]) -> Interval {
        if args.iter().all(|a| a.is_point()) {
            return Interval::point(self.apply(&args.iter().map(|a| a.lo).collect::<Vec<_>>()));
        }
        let a = args[0];
        match self {
            Builtin::Exp => a.monotone(f64::exp),
            Builtin::Log if a.lo > 0.0 => a.monotone(f64::ln),
            Builtin::Sqrt if a.lo >= 0.0 => a.monotone(f64::sqrt),
            Builtin::Log | Builtin::Sqrt => ANY,
            Builtin::Abs if a.lo >= 0.0 => a,
            Builtin::Abs if a.hi <= 0.0 => Interval::new(-a.hi, -a.lo),
            Builtin::Abs => Interval::new(0.0, a.lo.abs().max(a.hi.abs())),
            Builtin::Sin | Builtin::Cos => Interval::new(-1.0, 1.0),
            Builtin::Bit => Interval::new(0.0, 1.0),
            Builtin::Direction => Interval::new(-std::f64::consts::PI, std::f64::consts::PI),
            Builtin::Step | Builtin::Ramp | Builtin::Floor | Builtin::Round => {
                a.monotone(|v| self.apply(&[v]))
            }
            Builtin::Min => Interval {
                lo: args.iter().map(|i| i.lo).fold(f64::INFINITY, f64::min),
                hi: args.iter().map(|i| i.hi).fold(f64::INFINITY, f64::min),
            },
            Builtin::Max => Interval {
                lo: args.iter().map(|i| i.lo).fold(f64::NEG_INFINITY, f64::max),
                hi: args.iter().map(|i| i.hi).fold(f64::NEG_INFINITY, f64::max),
            },
            Builtin::Clamp => Interval {
                lo: a.lo.max(args[1].lo).min(args[2].lo),
                hi: a.hi.max(args[1].hi).min(args[2].hi),
            },
            Builtin::Sum | Builtin::ArgMax | Builtin::ArgMin => {
                unreachable!("aggregates are Ex::Agg")
            }
            Builtin::Average => unreachable!("averages are lowered to trailing-average slots"),
        }
    }

    /// Argument levels where the value jumps or kinks, which the SSA engine makes exact
    /// breakpoints when the argument is affine in `t`. `floor` and `round` jump at every
    /// whole number: too many to list, so they are left to thinning, which is exact
    /// with the (valid) bounds above.
    pub fn kinks(self) -> &'static [f64] {
        match self {
            Builtin::Step => &[0.0],
            Builtin::Ramp => &[0.0, 1.0],
            _ => &[],
        }
    }
}

fn truth(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// Bit `k` of floor(x) (0 where it is not defined: x < 0, k not a whole number in 0..52).
fn bit(x: f64, k: f64) -> f64 {
    let whole_bit = (0.0..=52.0).contains(&k) && k.fract() == 0.0;
    if !((0.0..2f64.powi(53)).contains(&x) && whole_bit) {
        return 0.0;
    }
    truth((x.floor() as u64 >> k as u32) & 1 == 1)
}

/// 2 pi k / n wrapped into [-pi, pi).
fn direction(k: f64, n: f64) -> f64 {
    let pi = std::f64::consts::PI;
    (std::f64::consts::TAU * k / n + pi).rem_euclid(std::f64::consts::TAU) - pi
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_and_round_take_whole_numbers_as_documented() {
        assert_eq!(Builtin::Floor.apply(&[2.7]), 2.0);
        assert_eq!(Builtin::Floor.apply(&[-2.2]), -3.0);
        assert_eq!(Builtin::Round.apply(&[2.5]), 3.0);
        assert_eq!(Builtin::Round.apply(&[-2.5]), -3.0);
        assert_eq!(Builtin::Round.apply(&[2.49]), 2.0);
    }

    /// Every value of a monotone builtin over an interval lies in its bound.
    #[test]
    fn bounds_contain_the_values_of_every_monotone_builtin() {
        for b in [
            Builtin::Step,
            Builtin::Ramp,
            Builtin::Floor,
            Builtin::Round,
            Builtin::Exp,
        ] {
            for k in 0..40 {
                let lo = -3.0 + k as f64 * 0.17;
                let i = b.bound(&[Interval::new(lo, lo + 1.3)]);
                for j in 0..=26 {
                    let v = b.apply(&[lo + j as f64 * 0.05]);
                    assert!(i.lo <= v && v <= i.hi, "{b:?}: {v} outside {i:?}");
                }
            }
        }
    }

    #[test]
    fn bits_read_a_sector_mask_and_directions_wrap() {
        // 0b1010: sectors 1 and 3.
        let bits: Vec<f64> = (0..5)
            .map(|k| Builtin::Bit.apply(&[10.0, k as f64]))
            .collect();
        assert_eq!(bits, [0.0, 1.0, 0.0, 1.0, 0.0]);
        assert_eq!(Builtin::Bit.apply(&[-1.0, 0.0]), 0.0);
        assert_eq!(Builtin::Bit.apply(&[3.0, 0.5]), 0.0);
        let d = |k: f64| Builtin::Direction.apply(&[k, 8.0]);
        let pi = std::f64::consts::PI;
        assert!((d(1.0) - pi / 4.0).abs() < 1e-12);
        assert!((d(7.0) + pi / 4.0).abs() < 1e-12);
        assert!((d(4.0) + pi).abs() < 1e-12, "behind is -pi");
        assert_eq!(d(0.0), 0.0);
    }

    #[test]
    fn every_builtin_has_a_name() {
        let named = |b: Builtin| NAMES.iter().any(|(_, n)| *n == b);
        for (_, b) in NAMES {
            assert_eq!(
                lookup(NAMES.iter().find(|(_, n)| n == b).unwrap().0),
                Some(*b)
            );
        }
        assert!(named(Builtin::Floor) && named(Builtin::Round));
    }
}
