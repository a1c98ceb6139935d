//! Physical dimensions and the unit words of the language. Values are stored in base units
//! (seconds, metres); a [`Dim`] records the exponents so the checker can reject `5 s + 2 m`.
//! Foundation: imports no module of the crate.

/// The Kilobot clock: 31 ticks per second (kilolib's TICKS_PER_SEC). Every tick count in
/// the project (the `ticks` unit, robot timers, motion durations) converts through it.
pub const TICKS_PER_SECOND: u32 = 31;
/// [`TICKS_PER_SECOND`] as a rate, 1/s.
pub const TICK_RATE: f64 = TICKS_PER_SECOND as f64;

use std::fmt;

/// Exponents of time and length. `Dim::NONE` is a plain number (a count, a probability, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Dim {
    pub time: i8,
    pub length: i8,
}

impl Dim {
    pub const NONE: Dim = Dim { time: 0, length: 0 };
    pub const TIME: Dim = Dim { time: 1, length: 0 };
    pub const RATE: Dim = Dim {
        time: -1,
        length: 0,
    };
    pub const LENGTH: Dim = Dim { time: 0, length: 1 };

    pub fn times(self, other: Dim) -> Dim {
        Dim {
            time: self.time + other.time,
            length: self.length + other.length,
        }
    }
    pub fn per(self, other: Dim) -> Dim {
        Dim {
            time: self.time - other.time,
            length: self.length - other.length,
        }
    }
    pub fn powi(self, k: i8) -> Dim {
        Dim {
            time: self.time * k,
            length: self.length * k,
        }
    }
    pub fn is_none(self) -> bool {
        self == Dim::NONE
    }
}

/// The base unit of a dimension as written after a value (`s`, `m`, `/s`, `m/s`,
/// `m^2/s`); empty for a plain number.
pub fn base_symbol(d: Dim) -> String {
    let power = |name: &str, e: i8| match e {
        1 => name.to_string(),
        e => format!("{name}^{e}"),
    };
    let mut up = vec![];
    let mut down = vec![];
    for (name, e) in [("m", d.length), ("s", d.time)] {
        match e {
            0 => {}
            e if e > 0 => up.push(power(name, e)),
            e => down.push(power(name, -e)),
        }
    }
    match down.is_empty() {
        true => up.join(" "),
        false => format!("{}/{}", up.join(" "), down.join(" ")),
    }
}

/// A value in base units with its unit symbol, e.g. `600 s`, `0.5 /s`, `3`.
pub fn with_symbol(value: String, d: Dim) -> String {
    match base_symbol(d) {
        s if s.is_empty() => value,
        s => format!("{value} {s}"),
    }
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_none() {
            return write!(f, "a plain number");
        }
        let mut parts = Vec::new();
        for (name, exp) in [("time", self.time), ("length", self.length)] {
            match exp {
                0 => {}
                1 => parts.push(name.to_string()),
                e => parts.push(format!("{name}^{e}")),
            }
        }
        write!(f, "{}", parts.join(" * "))
    }
}

/// The factor to base units and the dimension of a unit word, e.g. `min` -> (60, time).
/// A leading `/` makes it a reciprocal unit (`/s` is a rate).
pub fn unit(text: &str) -> Option<(f64, Dim)> {
    // A compound unit `mm/s`: the first word over the second.
    if let Some((num, den)) = text.split_once('/')
        && !num.is_empty()
    {
        let (a, da) = unit(num)?;
        let (b, db) = unit(den)?;
        return Some((a / b, da.per(db)));
    }
    let (per, word) = match text.strip_prefix('/') {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    let (factor, dim) = match word {
        "ms" => (1e-3, Dim::TIME),
        "s" => (1.0, Dim::TIME),
        "min" => (60.0, Dim::TIME),
        "h" => (3600.0, Dim::TIME),
        "ticks" => (1.0 / TICK_RATE, Dim::TIME),
        // A step of the points back-end, which counts model time in steps of 1 s.
        "steps" => (1.0, Dim::TIME),
        "mm" => (1e-3, Dim::LENGTH),
        "cm" => (1e-2, Dim::LENGTH),
        "m" => (1.0, Dim::LENGTH),
        // An angle is a plain number of radians.
        "deg" => (std::f64::consts::PI / 180.0, Dim::NONE),
        _ => return None,
    };
    Some(if per {
        (1.0 / factor, Dim::NONE.per(dim))
    } else {
        (factor, dim)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_symbols_read_as_units() {
        assert_eq!(base_symbol(Dim::NONE), "");
        assert_eq!(base_symbol(Dim::TIME), "s");
        assert_eq!(base_symbol(Dim::RATE), "/s");
        assert_eq!(base_symbol(Dim::LENGTH.per(Dim::TIME)), "m/s");
        assert_eq!(base_symbol(Dim::LENGTH.powi(2)), "m^2");
        assert_eq!(with_symbol("5".into(), Dim::TIME), "5 s");
    }

    #[test]
    fn minutes_are_sixty_seconds_and_per_second_is_a_rate() {
        assert_eq!(unit("min"), Some((60.0, Dim::TIME)));
        assert_eq!(unit("/s"), Some((1.0, Dim::RATE)));
        assert_eq!(unit("/min").unwrap().0, 1.0 / 60.0);
        assert_eq!(unit("furlong"), None);
    }

    #[test]
    fn compound_units_divide() {
        let (f, d) = unit("mm/s").unwrap();
        assert!((f - 1e-3).abs() < 1e-15);
        assert_eq!(d, Dim::LENGTH.per(Dim::TIME));
        assert_eq!(unit("cm/min").unwrap().0, 0.01 / 60.0);
        assert_eq!(unit("mm/x"), None);
    }

    #[test]
    fn dimensions_compose() {
        assert_eq!(Dim::TIME.times(Dim::RATE), Dim::NONE);
        assert_eq!(Dim::LENGTH.per(Dim::TIME).to_string(), "time^-1 * length");
        assert_eq!(Dim::TIME.powi(2).to_string(), "time^2");
    }
}
