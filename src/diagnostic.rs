//! Diagnostics: a code, a severity, a message and labelled spans. Every pass returns a list of
//! them (users see every problem at once); [`render`] turns them into miette reports at the edge.
//! Foundation: may import `span`, `codes`, `source`.

mod view;

use crate::source::SourceMap;
use crate::span::Span;
use miette::{GraphicalReportHandler, GraphicalTheme, LabeledSpan, NamedSource};
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::hash::{Hash, Hasher};
use view::{View, ViewSource};

pub use crate::codes::Severity;

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Label {
    pub span: Span,
    pub text: String,
}

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Diagnostic {
    /// Stable code, e.g. `SW001`; see [`crate::codes`] for the list.
    pub code: &'static str,
    pub severity: Severity,
    pub message: String,
    pub labels: Vec<Label>,
    pub help: Option<String>,
    /// How many more diagnostics this one stands for: those of the same code at the same
    /// labels merged into it (one per element of an index family, one per condition of a
    /// sweep; see [`Merger`]), told in its help. For a closing note ([`TOO_MANY`]), how
    /// many diagnostics it stands for.
    pub more: usize,
}

/// The code of the closing notes of a list cut at [`MAX_DIAGNOSTICS`].
pub const TOO_MANY: &str = "SW018";

/// A file's diagnostics beyond this many (after merging) are not shown but counted in
/// closing notes: a five-line file could otherwise print a million (368 MB), which
/// nobody reads; a hundred is more than any shipped fixture has.
pub const MAX_DIAGNOSTICS: usize = 100;

impl Diagnostic {
    pub fn error(code: &'static str, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            severity: Severity::Error,
            message: message.into(),
            labels: vec![],
            help: None,
            more: 0,
        }
    }

    pub fn warning(code: &'static str, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Self::error(code, message)
        }
    }

    /// A name given twice: the error, pointing at the second definition and the first (one
    /// shape for every "defined twice" of the checker and the lowering).
    pub fn defined_twice(
        code: &'static str,
        message: impl Into<String>,
        second: Span,
        first: Span,
    ) -> Self {
        Self::error(code, message)
            .at(second, "second definition")
            .at(first, "first definition here")
    }

    pub fn at(mut self, span: Span, text: impl Into<String>) -> Self {
        self.labels.push(Label {
            span,
            text: text.into(),
        });
        self
    }

    pub fn help(mut self, text: impl Into<String>) -> Self {
        self.help = Some(text.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    pub fn primary_span(&self) -> Option<Span> {
        self.labels.first().map(|l| l.span)
    }

    /// How many diagnostics this one counts for: itself and those merged into it, or for a
    /// closing note, those it stands for.
    pub fn count(&self) -> usize {
        if self.code == TOO_MANY {
            self.more
        } else {
            1 + self.more
        }
    }

    /// The help as shown: the diagnostic's own, and how many more it stands for.
    pub fn shown_help(&self) -> Option<String> {
        let more = (self.more > 0 && self.code != TOO_MANY)
            .then(|| format!("and {} more like this at the same place", self.more));
        match (&self.help, more) {
            (Some(h), Some(m)) => Some(format!("{h}\n{m}")),
            (h, m) => h.clone().or(m),
        }
    }
}

/// Where a diagnostic is: its code, severity and labels. Diagnostics at the same place
/// are one problem met many times (each element of a family, each condition of a sweep).
type Place = (&'static str, Severity, Vec<Label>);

fn hash_of(d: &Diagnostic) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    d.hash(&mut h);
    h.finish()
}

/// Collects diagnostics, merging those at the same place (same code, severity and labels)
/// into the first one met, which counts them in [`Diagnostic::more`]; exact duplicates
/// are dropped (a user function checked at two call sites reports its mistake once).
/// Diagnostics without a label are never merged. Memory grows with the places, not with
/// the diagnostics: a family of a million bad elements keeps one.
#[derive(Debug, Default)]
pub struct Merger {
    /// Each place's diagnostic (an index into the list) and the hashes of those met there.
    places: HashMap<Place, (usize, HashSet<u64>)>,
    /// The hashes of the diagnostics without a label.
    unplaced: HashSet<u64>,
}

impl Merger {
    /// Add `d` to `list` (which only this merger may have filled).
    pub fn push(&mut self, list: &mut Vec<Diagnostic>, d: Diagnostic) {
        let hash = hash_of(&d);
        if d.labels.is_empty() || d.code == TOO_MANY {
            if self.unplaced.insert(hash) {
                list.push(d);
            }
            return;
        }
        let place = (d.code, d.severity, d.labels.clone());
        match self.places.get_mut(&place) {
            Some((at, seen)) => {
                if seen.insert(hash) {
                    list[*at].more += d.count();
                }
            }
            None => {
                self.places
                    .insert(place, (list.len(), HashSet::from([hash])));
                list.push(d);
            }
        }
    }
}

pub fn has_errors(diagnostics: &[Diagnostic]) -> bool {
    diagnostics.iter().any(Diagnostic::is_error)
}

/// Put a file's diagnostics in order for users: sorted by file and position, merged by
/// place ([`Merger`]: one diagnostic per problem, with the count of its repeats), and cut
/// at [`MAX_DIAGNOSTICS`], the rest counted in closing notes ([`TOO_MANY`], one for the
/// errors, one for the warnings, at the first one not shown). Normalising again (a list
/// gathered from normalised ones) keeps the counts.
pub fn normalise(diagnostics: &mut Vec<Diagnostic>) {
    // Notes of an earlier cut: what they stand for is still hidden.
    let mut hidden = Hidden::default();
    diagnostics.retain(|d| {
        let note = d.code == TOO_MANY;
        if note {
            hidden.add(d);
        }
        !note
    });
    diagnostics.sort_by_key(|d| (d.primary_span().map(|s| (s.file, s.start, s.end)), d.code));
    let mut merger = Merger::default();
    let mut merged = Vec::new();
    for d in diagnostics.drain(..) {
        merger.push(&mut merged, d);
    }
    if merged.len() > MAX_DIAGNOSTICS {
        for d in merged.drain(MAX_DIAGNOSTICS..) {
            hidden.add(&d);
        }
    }
    *diagnostics = merged;
    diagnostics.extend(hidden.notes());
}

/// The diagnostics a cut list does not show: how many of each severity, and where the
/// first of each is.
#[derive(Default)]
struct Hidden {
    errors: (usize, Option<Span>),
    warnings: (usize, Option<Span>),
}

impl Hidden {
    fn add(&mut self, d: &Diagnostic) {
        let slot = if d.is_error() {
            &mut self.errors
        } else {
            &mut self.warnings
        };
        slot.0 += d.count();
        slot.1 = match (slot.1, d.primary_span()) {
            (Some(a), Some(b)) => Some(std::cmp::min_by_key(a, b, |s| (s.file, s.start, s.end))),
            (a, b) => a.or(b),
        };
    }

    fn notes(self) -> Vec<Diagnostic> {
        let note = |(n, at): (usize, Option<Span>), d: Diagnostic| {
            (n > 0).then(|| {
                let d = Diagnostic { more: n, ..d }.help(format!(
                    "a file's list stops after {MAX_DIAGNOSTICS} diagnostics; fix those shown (one mistake often causes many) and check again"
                ));
                match at {
                    Some(span) => d.at(span, "the first one not shown"),
                    None => d,
                }
            })
        };
        let errors = note(
            self.errors,
            Diagnostic::error(
                TOO_MANY,
                format!("... and {} more errors, not shown", self.errors.0),
            ),
        );
        let warnings = note(
            self.warnings,
            Diagnostic::warning(
                TOO_MANY,
                format!("... and {} more warnings, not shown", self.warnings.0),
            ),
        );
        errors.into_iter().chain(warnings).collect()
    }
}

/// The text a report shows: the file, or a view of it with long lines clipped.
enum Text {
    Whole(NamedSource<String>),
    Clipped(NamedSource<ViewSource>),
}

/// The miette view of one diagnostic: its labels in the file of its primary span.
struct Report {
    diagnostic: Diagnostic,
    source: Option<Text>,
    labels: Vec<LabeledSpan>,
    help: Option<String>,
}

impl fmt::Debug for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.diagnostic.message)
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.diagnostic.message)
    }
}

impl std::error::Error for Report {}

impl miette::Diagnostic for Report {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(self.diagnostic.code))
    }
    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.diagnostic.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }
    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        self.source.as_ref().map(|s| match s {
            Text::Whole(s) => s as &dyn miette::SourceCode,
            Text::Clipped(s) => s as &dyn miette::SourceCode,
        })
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        if self.labels.is_empty() {
            None
        } else {
            Some(Box::new(self.labels.iter().cloned()))
        }
    }
}

fn report(sources: &SourceMap, diagnostic: &Diagnostic) -> Report {
    let primary = diagnostic.primary_span();
    let mut spans = Vec::new();
    let mut texts = Vec::new();
    let mut notes = Vec::new();
    for label in &diagnostic.labels {
        if Some(label.span.file) == primary.map(|p| p.file) {
            spans.push((label.span.start, label.span.end - label.span.start));
            texts.push(label.text.clone());
        } else {
            let file = &sources.file(label.span.file).name;
            notes.push(format!(
                "{} ({}:{})",
                label.text,
                file,
                sources.line_of(label.span)
            ));
        }
    }
    let source = primary.map(|p| {
        let file = sources.file(p.file);
        match View::of(&file.text, &spans) {
            None => Text::Whole(NamedSource::new(file.name.clone(), file.text.clone())),
            Some((view, moved)) => {
                spans = moved;
                Text::Clipped(NamedSource::new(file.name.clone(), ViewSource(view)))
            }
        }
    });
    let labels = spans
        .into_iter()
        .zip(texts)
        .map(|((start, len), text)| LabeledSpan::new(Some(text), start, len))
        .collect();
    let help = match (&diagnostic.shown_help(), notes.is_empty()) {
        (Some(h), true) => Some(h.clone()),
        (h, false) => Some(
            h.iter()
                .cloned()
                .chain(notes)
                .collect::<Vec<_>>()
                .join("\n"),
        ),
        (None, true) => None,
    };
    Report {
        diagnostic: diagnostic.clone(),
        source,
        labels,
        help,
    }
}

/// Render diagnostics as text. `color` picks the terminal theme; without it the output is
/// plain ASCII-free of escape codes, stable for snapshots.
pub fn render(sources: &SourceMap, diagnostics: &[Diagnostic], color: bool) -> String {
    let theme = if color {
        GraphicalTheme::unicode()
    } else {
        GraphicalTheme::unicode_nocolor()
    };
    let handler = GraphicalReportHandler::new_themed(theme)
        .with_width(100)
        .with_context_lines(view::CONTEXT_LINES);
    let mut out = String::new();
    for d in diagnostics {
        let r = report(sources, d);
        let mut one = String::new();
        // Long lines are clipped (see `view`), so miette should not panic; should it all
        // the same, or fail, the diagnostic is still shown, plainly.
        let drawn = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            handler.render_report(&mut one, &r)
        }));
        match drawn {
            Ok(Ok(())) => out.push_str(&one),
            _ => out.push_str(&render_plain(sources, d)),
        }
    }
    out
}

/// A diagnostic without the source drawing: `severity[code]: message`, each label as
/// `file:line: text`, and the help.
fn render_plain(sources: &SourceMap, d: &Diagnostic) -> String {
    let sev = if d.is_error() { "error" } else { "warning" };
    let mut out = format!("{sev}[{}]: {}\n", d.code, d.message);
    for l in &d.labels {
        let file = &sources.file(l.span.file).name;
        out.push_str(&format!(
            "  at {file}:{}: {}\n",
            sources.line_of(l.span),
            l.text
        ));
    }
    if let Some(h) = &d.shown_help() {
        out.push_str(&format!("  help: {h}\n"));
    }
    out
}

/// Names longer than this get no "did you mean": the edit distance costs the product of
/// the two lengths (two 100,000-character names took 30 s), and nobody misspells a name
/// that long by a few letters.
pub const MAX_SUGGESTED_NAME: usize = 64;

/// "did you mean" for a misspelt name, among `candidates`: the closest within a third of
/// its length (at least 1) in Damerau-Levenshtein distance.
pub fn suggest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<String> {
    let len = name.chars().count();
    if len > MAX_SUGGESTED_NAME {
        return None;
    }
    let limit = (len / 3).max(1);
    candidates
        .filter(|c| *c != name)
        // The distance is at least the difference in length: skip those too far apart
        // without computing it (and never a long candidate).
        .filter(|c| c.len() <= 4 * (len + limit) && c.chars().count().abs_diff(len) <= limit)
        .map(|c| (strsim::damerau_levenshtein(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .min()
        .map(|(_, c)| c.to_string())
}

/// A count for a message, which hostile input can make astronomically large: whole digits
/// up to 10^15, then scientific notation (`3.2e20`).
pub fn format_count(v: f64) -> String {
    if v.is_finite() && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v:.1e}")
    }
}

/// Format a number compactly and stably (at most 4 decimals, no trailing zeros), as
/// summaries, output files and messages show values.
pub fn format_number(v: f64) -> String {
    if v.is_finite() && v.abs() >= 1e12 {
        // Past a trillion, digits are noise to a reader (1e308 has 309).
        format!("{v:e}")
    } else if v == v.trunc() && v.abs() < 1e12 {
        format!("{}", v as i64)
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::{Diagnostic, MAX_DIAGNOSTICS, TOO_MANY, normalise, suggest};
    use crate::span::Span;

    fn at(start: usize, message: &str) -> Diagnostic {
        Diagnostic::error("SW008", message).at(Span::new(0, start, start + 1), "here")
    }

    /// Diagnostics at one place merge into the first, counting the others; exact
    /// duplicates are dropped, and those without a label are kept apart.
    #[test]
    fn diagnostics_at_one_place_merge_into_the_first() {
        let mut list: Vec<Diagnostic> = (0..1000).map(|i| at(5, &format!("X[{i}]"))).collect();
        list.push(at(5, "X[3]"));
        list.push(at(2, "elsewhere"));
        list.push(
            Diagnostic::warning("SW008", "the same place, a warning")
                .at(Span::new(0, 5, 6), "here"),
        );
        list.push(Diagnostic::error("SW009", "no span"));
        list.push(Diagnostic::error("SW009", "no span either"));
        normalise(&mut list);
        let shown: Vec<(&str, usize)> = list.iter().map(|d| (d.message.as_str(), d.more)).collect();
        assert_eq!(
            shown,
            [
                ("no span", 0),
                ("no span either", 0),
                ("elsewhere", 0),
                ("X[0]", 999),
                ("the same place, a warning", 0)
            ]
        );
        assert_eq!(
            list[3].shown_help().as_deref(),
            Some("and 999 more like this at the same place")
        );
        assert_eq!(list.iter().map(Diagnostic::count).sum::<usize>(), 1004);
    }

    /// A long list is cut, the rest counted in a closing note per severity, and cutting
    /// again (a list gathered from cut lists) keeps the counts.
    #[test]
    fn long_lists_are_cut_with_notes_that_count_the_rest() {
        let mut list: Vec<Diagnostic> = (0..250).map(|i| at(i, "bad")).collect();
        list.push(Diagnostic::warning("SW101", "w").at(Span::new(0, 900, 901), "w"));
        normalise(&mut list);
        assert_eq!(list.len(), MAX_DIAGNOSTICS + 2);
        let notes: Vec<_> = list.iter().filter(|d| d.code == TOO_MANY).collect();
        assert_eq!(notes[0].message, "... and 150 more errors, not shown");
        assert!(notes[0].is_error() && !notes[1].is_error());
        assert_eq!(notes[0].primary_span(), Some(Span::new(0, 100, 101)));
        assert_eq!((notes[0].count(), notes[1].count()), (150, 1));
        let mut again = list.clone();
        again.extend((1000..1100).map(|i| at(i, "more")));
        normalise(&mut again);
        let total: usize = again.iter().map(Diagnostic::count).sum();
        assert_eq!((again.len(), total), (MAX_DIAGNOSTICS + 2, 351));
        let notes: Vec<_> = again.iter().filter(|d| d.code == TOO_MANY).collect();
        assert_eq!(notes[0].message, "... and 250 more errors, not shown");
    }

    #[test]
    fn suggestions_are_the_closest_within_a_third_of_the_length() {
        let names = ["kappa", "k", "kappa_long_name", "sigma"];
        assert_eq!(
            suggest("kapa", names.iter().copied()).as_deref(),
            Some("kappa")
        );
        assert_eq!(suggest("xyz", names.iter().copied()), None);
        assert_eq!(suggest("kappa", names.iter().copied()), None);
    }

    /// Long names and candidates far apart in length are not compared: a quadratic
    /// distance over these would take minutes.
    #[test]
    fn long_names_get_no_suggestion_and_cost_nothing() {
        let long = "a".repeat(100_000);
        let near = format!("{long}b");
        assert_eq!(suggest(&near, [long.as_str()].into_iter()), None);
        assert_eq!(
            suggest("aaaa", [long.as_str(), "aaab"].into_iter()).as_deref(),
            Some("aaab")
        );
        let name = "a".repeat(64);
        let close = format!("{}b", "a".repeat(63));
        assert_eq!(
            suggest(&name, [long.as_str(), close.as_str()].into_iter()).as_deref(),
            Some(close.as_str())
        );
    }
}
