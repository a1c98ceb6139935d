//! Option sites as lowered: where they are (declared, or placed at random per run), their
//! quality, and their timed changes. The agent runtime (`agents::sites`) applies them.

#[derive(Clone, Debug, PartialEq)]
pub struct SiteSpec {
    pub name: String,
    /// The site's index tuple (`option[2]` has `[2]`); `on discovery(i)` matches `[i]`.
    pub index: Vec<i64>,
    pub x: f64,
    pub y: f64,
    /// Placed uniformly at random in each run (`site ... at random`); `x`, `y` unused.
    pub random: bool,
    /// A disc's radius; for a rectangle, the radius of the circle around it (what the
    /// placement keeps clear).
    pub radius: f64,
    /// A rectangle's half width and half height (`size w by h`); `None` for a disc.
    pub half: Option<(f64, f64)>,
    pub quality: f64,
}

impl SiteSpec {
    /// Is a point at offset (dx, dy) from the site's centre inside it? `strict`: on the
    /// boundary counts as outside (the ARK's test), otherwise as inside (DeMaMAS's).
    pub fn contains(&self, dx: f64, dy: f64, strict: bool) -> bool {
        match self.half {
            Some((hw, hh)) if strict => dx.abs() < hw && dy.abs() < hh,
            Some((hw, hh)) => dx.abs() <= hw && dy.abs() <= hh,
            None if strict => dx * dx + dy * dy < self.radius * self.radius,
            None => dx * dx + dy * dy <= self.radius * self.radius,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SiteEventKind {
    Appear,
    Disappear,
    Quality(f64),
    /// Exchange qualities with this site.
    Swap(usize),
}

/// A timed change of one site.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SiteEvent {
    /// s (on the points back-end: steps).
    pub time: f64,
    pub site: usize,
    pub kind: SiteEventKind,
}
