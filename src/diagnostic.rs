//! Diagnostics: a code, a severity, a message and labelled spans. Every pass returns a list of
//! them (users see every problem at once); [`render`] turns them into miette reports at the edge.
//! Foundation: may import `span`, `codes`, `source`.

mod view;

use crate::source::SourceMap;
use crate::span::Span;
use miette::{GraphicalReportHandler, GraphicalTheme, LabeledSpan, NamedSource};
use std::fmt;
use view::{View, ViewSource};

pub use crate::codes::Severity;

#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub span: Span,
    pub text: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// Stable code, e.g. `SW001`; see [`crate::codes`] for the list.
    pub code: &'static str,
    pub severity: Severity,
    pub message: String,
    pub labels: Vec<Label>,
    pub help: Option<String>,
}

impl Diagnostic {
    pub fn error(code: &'static str, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            severity: Severity::Error,
            message: message.into(),
            labels: vec![],
            help: None,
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
}

pub fn has_errors(diagnostics: &[Diagnostic]) -> bool {
    diagnostics.iter().any(Diagnostic::is_error)
}

/// Sort by file and position and drop exact duplicates (a user function checked at two call
/// sites reports its own mistake once).
pub fn normalise(diagnostics: &mut Vec<Diagnostic>) {
    diagnostics.sort_by_key(|d| (d.primary_span().map(|s| (s.file, s.start, s.end)), d.code));
    diagnostics.dedup();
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
    let help = match (&diagnostic.help, notes.is_empty()) {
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
    if let Some(h) = &d.help {
        out.push_str(&format!("  help: {h}\n"));
    }
    out
}

/// The one-line `file:line: severity[code]: message` form, used by tests and `--format short`.
pub fn render_short(sources: &SourceMap, diagnostics: &[Diagnostic]) -> String {
    let mut out = String::new();
    for d in diagnostics {
        let place = match d.primary_span() {
            Some(s) => format!("{}:{}", sources.file(s.file).name, sources.line_of(s)),
            None => "<scenario>".to_string(),
        };
        let sev = if d.is_error() { "error" } else { "warning" };
        out.push_str(&format!("{place}: {sev}[{}]: {}\n", d.code, d.message));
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

/// Format a number compactly and stably (at most 4 decimals, no trailing zeros), as
/// summaries, output files and messages show values.
pub fn format_number(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e12 {
        format!("{}", v as i64)
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::suggest;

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
