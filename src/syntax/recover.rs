//! Syntax errors beyond the first, and what makes each one readable. Pest stops at the
//! first error; parsing resumes at the next item boundary (a line that starts, unindented,
//! with an item keyword), so a file's every syntax error is reported in one pass. Each
//! error gets the hints a new user needs: a keyword they nearly wrote, where an unclosed
//! `{` opened, a `robot` block outside a behaviour, `2I` for `2 I`, and a label at the end
//! of the line that is incomplete rather than at the next line's first word.

use super::{Rule, SwarmParser, syntax_error_at};
use crate::diagnostic::Diagnostic;
use crate::span::{FileId, Span};
use pest::Parser;

/// What may start a file's item, as the message lists it.
pub const ITEMS: &str = "an item (import, param, let, fn, size, species, reaction, at, behaviour, experiment, world, allow)";

/// The words an item starts with (the grammar's rule `item`).
pub const ITEM_WORDS: &[&str] = &[
    "import",
    "param",
    "let",
    "fn",
    "size",
    "species",
    "reaction",
    "at",
    "behaviour",
    "experiment",
    "world",
    "allow",
];

/// Syntax errors reported for one file at most; the rest are usually echoes of these.
pub const MAX_SYNTAX_ERRORS: usize = 20;

/// Every syntax error of `text`, starting with pest's first one.
pub(super) fn all_errors(
    file: FileId,
    text: &str,
    first: pest::error::Error<Rule>,
) -> Vec<Diagnostic> {
    let mut pos = position(&first);
    let mut errors = vec![syntax_error_at(file, text, 0, first)];
    let mut resumed = 0;
    while errors.len() < MAX_SYNTAX_ERRORS {
        let Some(next) = next_item(text, pos, resumed) else {
            break;
        };
        match SwarmParser::parse(Rule::file, &text[next..]) {
            Ok(_) => break,
            Err(e) => {
                pos = next + position(&e);
                errors.push(syntax_error_at(file, text, next, e));
            }
        }
        resumed = next;
    }
    errors
}

fn position(e: &pest::error::Error<Rule>) -> usize {
    match e.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((a, _)) => a,
    }
}

/// The first line start at or after `from` (and after `resumed`, so parsing moves on)
/// whose line begins with an item keyword.
fn next_item(text: &str, from: usize, resumed: usize) -> Option<usize> {
    let starts = std::iter::once(0).chain(text.match_indices('\n').map(|(i, _)| i + 1));
    starts
        .filter(|l| *l > resumed && *l >= from && *l < text.len())
        .find(|l| {
            let word = leading_word(&text[*l..]);
            ITEM_WORDS.contains(&word)
        })
}

/// The identifier-like word `rest` starts with.
fn leading_word(rest: &str) -> &str {
    let end = rest
        .find(|c: char| !super::cst::is_word_char(c))
        .unwrap_or(rest.len());
    &rest[..end]
}

/// Add the hints that apply to a syntax error at `start..end` of `text`, labelled `label`.
pub(super) fn explain(
    d: Diagnostic,
    file: FileId,
    text: &str,
    start: usize,
    end: usize,
    label: String,
) -> Diagnostic {
    let rest = &text[start.min(text.len())..];
    let word = leading_word(rest);
    let at_eof = rest.trim().is_empty();
    let mut d = match incomplete_line_end(text, start, word, &label) {
        Some(prev) => d
            .at(
                Span::new(file, prev, super::next_char_end(text, prev)),
                format!("{label} after this"),
            )
            .at(Span::new(file, start, end), "the next entry starts here"),
        None => d.at(Span::new(file, start, end), label),
    };
    if at_eof && let Some(open) = unclosed_brace(text) {
        d = d
            .at(Span::new(file, open, open + 1), "this `{` is never closed")
            .help("close it with `}`");
        return d;
    }
    if let Some(help) = word_hint(word, rest) {
        d = d.help(help);
    }
    d
}

/// A hint about the word the error found: a `robot` block at the top level, a keyword a
/// letter or two away, a coefficient written against its species.
fn word_hint(word: &str, rest: &str) -> Option<String> {
    if word == "robot" {
        return Some(
            "a `robot { ... }` block belongs inside a behaviour: `behaviour NAME { robot { ... } ... }`"
                .into(),
        );
    }
    let digits = word.chars().take_while(|c| c.is_ascii_digit()).count();
    if digits > 0 && digits < word.len() && !rest[digits..].starts_with(['e', 'E', '.']) {
        return Some(format!(
            "a coefficient and its species are two words: write `{} {}`",
            &word[..digits],
            &word[digits..]
        ));
    }
    let words = &super::cst::grammar().words;
    if word.is_empty() || words.contains(word) {
        return None;
    }
    crate::diagnostic::suggest(word, words.iter().map(String::as_str))
        .map(|s| format!("did you mean `{s}`?"))
}

/// When the error is the first word of its line and that word is a keyword (it starts the
/// next entry), the previous line is what is incomplete: the offset of its last character
/// (comments and blank lines skipped). Not for an entry that is itself wrong.
fn incomplete_line_end(text: &str, start: usize, word: &str, label: &str) -> Option<usize> {
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let first_on_line = text[line_start..start].trim().is_empty();
    let an_entry_was_expected = label.contains("an item")
        || label.contains("entry")
        || label.contains("end of file")
        || label.contains("`}`");
    if !first_on_line
        || line_start == 0
        || an_entry_was_expected
        || !super::cst::grammar().words.contains(word)
    {
        return None;
    }
    let mut end = line_start - 1;
    loop {
        let from = text[..end].rfind('\n').map_or(0, |i| i + 1);
        let line = &text[from..end];
        let code = line.split('#').next().unwrap_or("").trim_end();
        if !code.is_empty() {
            return Some(from + code.len() - code.chars().last()?.len_utf8());
        }
        if from == 0 {
            return None;
        }
        end = from - 1;
    }
}

/// The innermost `{` never closed (comments skipped), if any.
fn unclosed_brace(text: &str) -> Option<usize> {
    open_braces(text).pop()
}

/// The offsets of every `{` of `text` not yet closed, outermost first (a `#` comment's
/// braces are skipped): what recovery labels and what the language server completes in.
pub fn open_braces(text: &str) -> Vec<usize> {
    let mut open = vec![];
    for line_start in std::iter::once(0).chain(text.match_indices('\n').map(|(i, _)| i + 1)) {
        let line = &text[line_start..];
        let line = &line[..line.find('\n').unwrap_or(line.len())];
        let code = &line[..line.find('#').unwrap_or(line.len())];
        for (i, c) in code.char_indices() {
            match c {
                '{' => open.push(line_start + i),
                '}' => {
                    open.pop();
                }
                _ => {}
            }
        }
    }
    open
}

#[cfg(test)]
mod tests {
    use super::*;

    fn errors(text: &str) -> Vec<Diagnostic> {
        crate::syntax::parse_file(0, text).err().unwrap_or_default()
    }

    #[test]
    fn every_broken_item_is_reported_in_one_pass() {
        let text = "species S = 1\nreaction a: S -> 0 1\nspecies T = \nreaction b: S -> 0 rate 1\nparam = 3\n";
        let d = errors(text);
        assert_eq!(d.len(), 3, "{d:?}");
        let lines: Vec<usize> = d
            .iter()
            .map(|d| {
                text[..d.primary_span().unwrap().start]
                    .matches('\n')
                    .count()
                    + 1
            })
            .collect();
        assert_eq!(lines, [2, 3, 5], "{d:?}");
    }

    #[test]
    fn a_misspelt_keyword_gets_a_suggestion() {
        let d = errors("specie S = 1\n");
        assert_eq!(
            d[0].message,
            format!("syntax error: expected {ITEMS}, found `specie`")
        );
        assert_eq!(d[0].help.as_deref(), Some("did you mean `species`?"));
        let d = errors("species S = 1\nexperiment {\n  replicate 3\n  stop when t >= 1 s\n}\n");
        assert_eq!(d[0].help.as_deref(), Some("did you mean `replicates`?"));
    }

    #[test]
    fn a_robot_block_at_the_top_level_says_where_it_belongs() {
        let d = errors("robot { }\n");
        assert!(
            d[0].help.as_deref().unwrap().contains("inside a behaviour"),
            "{d:?}"
        );
    }

    #[test]
    fn a_coefficient_against_its_species_suggests_a_space() {
        let d = errors("species S = 1\nspecies I = 1\nreaction r: S + I -> 2I rate 1\n");
        assert_eq!(
            d[0].help.as_deref(),
            Some("a coefficient and its species are two words: write `2 I`")
        );
    }

    #[test]
    fn an_unclosed_brace_names_where_it_opened() {
        let text = "species S = 1\nexperiment {\n  stop when t >= 1 s\n";
        let d = errors(text);
        let open = text.find('{').unwrap();
        assert!(
            d[0].labels
                .iter()
                .any(|l| l.span.start == open && l.text == "this `{` is never closed"),
            "{d:?}"
        );
    }

    #[test]
    fn a_missing_rate_points_at_the_end_of_its_line() {
        let text = "species X = 1\nreaction decay: X -> 0   # no rate\nexperiment {\n  stop when t >= 1 s\n}\n";
        let d = errors(text);
        assert_eq!(d.len(), 1, "{d:?}");
        let at = d[0].primary_span().unwrap().start;
        assert_eq!(&text[at..at + 1], "0", "{d:?}");
    }
}
