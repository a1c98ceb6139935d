//! The built-in functions of the expression language and their arities.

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
    Sum,
    ArgMax,
    ArgMin,
    /// `average(x, W)`: the mean of x over the last W of the run (agent back-ends; lowered
    /// to a trailing average the back-end keeps, never evaluated as a call).
    Average,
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
    ("sum", Builtin::Sum),
    ("argmax", Builtin::ArgMax),
    ("argmin", Builtin::ArgMin),
    ("average", Builtin::Average),
];

pub fn lookup(name: &str) -> Option<Builtin> {
    NAMES.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}

impl Builtin {
    /// Does a call with `n` plain arguments fit? (A call on a whole species family, such
    /// as `max(C)`, is an aggregate and is not counted here.)
    pub fn accepts(self, n: usize) -> bool {
        match self {
            Builtin::Min | Builtin::Max => n >= 2,
            Builtin::Clamp => n == 3,
            Builtin::Sum | Builtin::ArgMax | Builtin::ArgMin => false,
            Builtin::Average => n == 2,
            _ => n == 1,
        }
    }

    /// Takes a whole species family, e.g. `max(C)`, `argmax(C)`, `sum(C)`.
    pub fn can_aggregate(self) -> bool {
        matches!(
            self,
            Builtin::Min | Builtin::Max | Builtin::Sum | Builtin::ArgMax | Builtin::ArgMin
        )
    }
}
