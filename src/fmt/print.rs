//! Layout elements to text: lines, indentation, blank lines, comments and wrapping (the
//! wrapping rule is described in [`super::layout`]).

use super::WIDTH;
use super::layout::{BREAK_AFTER_EQUALS, Class, El, Mode, Tok};

const INDENT: usize = 2;
const CONTINUATION: usize = 4;

struct Piece {
    tok: Tok,
    /// A preferred wrap point before this token, with its priority.
    wrap: Option<usize>,
}

#[derive(Default)]
struct Printer {
    out: String,
    /// Block nesting.
    depth: usize,
    modes: Vec<Mode>,
    line: Vec<Piece>,
    /// Indentation of the current line, and of the entry it belongs to.
    line_indent: usize,
    entry_indent: usize,
    /// The next line continues the current entry (after a comment inside it).
    continuation: bool,
    /// A `{` ended the line: the next token starts a new one (unless it is a comment).
    break_pending: bool,
    /// Nothing was written yet in the current block (no blank line goes there).
    block_start: bool,
    wrap: Option<usize>,
    /// A `{` directly followed by its `}`.
    empty_block: bool,
}

pub fn print(elements: &[El]) -> String {
    let mut p = Printer {
        block_start: true,
        ..Printer::default()
    };
    for i in 0..elements.len() {
        p.element(elements, i);
    }
    p.flush();
    p.out
}

impl Printer {
    fn element(&mut self, els: &[El], i: usize) {
        match &els[i] {
            El::Entry if !self.in_inline_list() => {
                self.flush();
                self.continuation = false;
            }
            El::Entry => {}
            El::Wrap(p) => self.wrap = Some(*p),
            El::Open(mode, tok) => {
                self.open(*mode, tok, matches!(els.get(i + 1), Some(El::Close(_))))
            }
            El::Close(tok) => self.close(tok),
            El::Tok(t) if t.class == Class::Comment => self.comment(t, mid_entry(els, i)),
            El::Tok(t) => self.push(t.clone()),
        }
    }

    fn in_inline_list(&self) -> bool {
        self.modes.last() == Some(&Mode::List { broken: false })
    }

    fn open(&mut self, mode: Mode, tok: &Tok, empty: bool) {
        self.push(tok.clone());
        self.modes.push(mode);
        self.depth += 1;
        self.empty_block = empty;
        if !empty && mode != (Mode::List { broken: false }) {
            self.break_pending = true;
            self.block_start = true;
        }
    }

    fn close(&mut self, tok: &Tok) {
        let mode = self.modes.pop().unwrap_or(Mode::Block);
        self.depth = self.depth.saturating_sub(1);
        if self.empty_block || mode == (Mode::List { broken: false }) {
            self.empty_block = false;
            self.push(tok.clone());
            return;
        }
        self.flush();
        self.continuation = false;
        self.block_start = true; // no blank line before the `}`
        self.push(tok.clone());
        self.block_start = false;
    }

    fn comment(&mut self, t: &Tok, mid_entry: bool) {
        if t.newlines == 0 && !self.line.is_empty() {
            self.line.push(Piece {
                tok: t.clone(),
                wrap: None,
            });
            self.break_pending = false;
            self.flush();
        } else {
            self.flush();
            self.break_pending = false;
            if t.newlines >= 2 && !self.block_start && !self.continuation {
                self.out.push('\n');
            }
            let indent = self.depth * INDENT + if mid_entry { CONTINUATION } else { 0 };
            self.write_line(indent, &t.text);
        }
        self.continuation = mid_entry;
    }

    fn push(&mut self, tok: Tok) {
        if self.break_pending {
            self.flush();
            self.break_pending = false;
        }
        if self.line.is_empty() {
            self.start_line(&tok);
        }
        let wrap = self.wrap.take();
        self.line.push(Piece { tok, wrap });
    }

    fn start_line(&mut self, first: &Tok) {
        self.entry_indent = self.depth * INDENT;
        self.line_indent = self.entry_indent + if self.continuation { CONTINUATION } else { 0 };
        if first.newlines >= 2 && !self.block_start && !self.continuation {
            self.out.push('\n');
        }
    }

    fn flush(&mut self) {
        if self.line.is_empty() {
            return;
        }
        let lines = wrap(
            &self.line,
            self.line_indent,
            self.entry_indent + CONTINUATION,
        );
        for (indent, text) in lines {
            self.write_line(indent, &text);
        }
        self.line.clear();
        self.wrap = None;
    }

    fn write_line(&mut self, indent: usize, text: &str) {
        self.out.extend(std::iter::repeat_n(' ', indent));
        self.out.push_str(text);
        self.out.push('\n');
        self.block_start = false;
    }
}

/// Whether the comment at `i` sits inside an entry (more of the entry follows it).
fn mid_entry(els: &[El], i: usize) -> bool {
    for el in &els[i + 1..] {
        match el {
            El::Tok(t) if t.class == Class::Comment => continue,
            El::Entry | El::Close(_) => return false,
            _ => return true,
        }
    }
    false
}

/// The separator between two tokens on a line.
fn separator(a: &Tok, b: &Tok) -> &'static str {
    use Class::*;
    if b.class == Comment {
        return "  ";
    }
    if (a.text == "{" && b.text == "}") || a.class == Open {
        return "";
    }
    if matches!(b.class, Close | Comma | Colon) {
        return "";
    }
    if [a, b].iter().any(|t| t.text == ".." || t.rule == "op_pow") || a.rule == "op_neg" {
        return "";
    }
    if b.class == Open {
        return match a.class {
            Ident => "",
            Word | Keyword | Close if !b.spaced => "",
            _ => " ",
        };
    }
    " "
}

fn width(pieces: &[Piece]) -> usize {
    pieces
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let sep = if i == 0 {
                0
            } else {
                separator(&pieces[i - 1].tok, &p.tok).len()
            };
            sep + p.tok.text.chars().count()
        })
        .sum()
}

fn render(pieces: &[Piece]) -> String {
    let mut s = String::new();
    for (i, p) in pieces.iter().enumerate() {
        if i > 0 {
            s.push_str(separator(&pieces[i - 1].tok, &p.tok));
        }
        s.push_str(&p.tok.text);
    }
    s
}

/// Break a line's pieces into lines of at most [`WIDTH`] columns where it can (see
/// [`super::layout`] for the rule); returns (indentation, text) per line.
fn wrap(pieces: &[Piece], indent: usize, continuation: usize) -> Vec<(usize, String)> {
    // A comment after the code does not count: it may overflow, it never causes a break.
    let (code, comment) = match pieces.split_last() {
        Some((last, code)) if last.tok.class == Class::Comment && !code.is_empty() => {
            (code, Some(last))
        }
        _ => (pieces, None),
    };
    if indent + width(code) <= WIDTH {
        return vec![(indent, render(pieces))];
    }
    let mut starts = preferred_breaks(code, indent);
    starts.insert(0, 0);
    starts.push(code.len());
    let mut lines = vec![];
    for w in starts.windows(2) {
        let first = lines.is_empty();
        let line_indent = if first { indent } else { continuation };
        fill(&code[w[0]..w[1]], line_indent, continuation, &mut lines);
    }
    if let (Some(c), Some((_, last))) = (comment, lines.last_mut()) {
        last.push_str(separator(&code[code.len() - 1].tok, &c.tok));
        last.push_str(&c.tok.text);
    }
    lines
}

/// The construct's preferred wrap points, highest priority first, as many as it takes for
/// the first line to fit; returned in source order.
fn preferred_breaks(pieces: &[Piece], indent: usize) -> Vec<usize> {
    let mut points: Vec<(usize, usize)> = pieces
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.wrap.map(|prio| (prio, i)))
        .filter(|(_, i)| *i > 0)
        .collect();
    points.sort_by(|a, b| b.cmp(a));
    let mut chosen: Vec<usize> = vec![];
    for (_, i) in points {
        let first_end = chosen.iter().copied().min().unwrap_or(pieces.len());
        if indent + width(&pieces[..first_end]) <= WIDTH {
            break;
        }
        chosen.push(i);
    }
    chosen.sort();
    chosen
}

/// Fill one segment, outermost first: the break points nested in the fewest brackets are
/// the only ones tried (among those where the line fits, the shallowest in the tree, the
/// last of those; where none fits, the first); a piece between two of them that is still too
/// wide is filled the same way with the points inside it.
fn fill(pieces: &[Piece], indent: usize, continuation: usize, lines: &mut Vec<(usize, String)>) {
    let outer = outer_points(pieces);
    let mut start = 0;
    let mut line_indent = indent;
    while line_indent + width(&pieces[start..]) > WIDTH {
        let Some(at) = fill_break(&pieces[start..], &outer, start, line_indent) else {
            break;
        };
        fill_inner(&pieces[start..start + at], line_indent, continuation, lines);
        start += at;
        line_indent = continuation;
    }
    fill_inner(&pieces[start..], line_indent, continuation, lines);
}

/// A piece of a segment between two outer points: one line if it fits or has no break point
/// of its own, else filled by its own outermost points.
fn fill_inner(
    pieces: &[Piece],
    indent: usize,
    continuation: usize,
    lines: &mut Vec<(usize, String)>,
) {
    if indent + width(pieces) <= WIDTH || outer_points(pieces).is_empty() {
        lines.push((indent, render(pieces)));
    } else {
        fill(pieces, indent, continuation, lines);
    }
}

/// The break points nested in the fewest brackets (`( )`, `[ ]`, an inline `{ }`).
fn outer_points(pieces: &[Piece]) -> Vec<usize> {
    let mut depth = 0i64;
    let mut points: Vec<(i64, usize)> = vec![];
    for k in 0..pieces.len() {
        if k > 0 && can_break_before(pieces, k) {
            points.push((depth, k));
        }
        depth += bracket(&pieces[k].tok);
    }
    let Some(outer) = points.iter().map(|(d, _)| *d).min() else {
        return vec![];
    };
    points
        .into_iter()
        .filter(|(d, _)| *d == outer)
        .map(|(_, k)| k)
        .collect()
}

fn bracket(t: &Tok) -> i64 {
    match (t.class, t.text.as_str()) {
        (Class::Open, _) | (Class::Punct, "{") => 1,
        (Class::Close, _) | (Class::Punct, "}") => -1,
        _ => 0,
    }
}

/// Where to break the rest of a segment that starts at piece `offset`: one of its outer
/// points (given as indices into the whole segment).
fn fill_break(pieces: &[Piece], outer: &[usize], offset: usize, indent: usize) -> Option<usize> {
    let points: Vec<usize> = outer
        .iter()
        .filter(|&&k| k > offset && k < offset + pieces.len())
        .map(|&k| k - offset)
        .collect();
    let fitting = points
        .iter()
        .copied()
        .filter(|&k| indent + width(&pieces[..k]) <= WIDTH);
    let best = fitting.min_by_key(|&k| (break_level(pieces, k), std::cmp::Reverse(k)));
    best.or_else(|| points.first().copied())
}

fn can_break_before(pieces: &[Piece], k: usize) -> bool {
    let t = &pieces[k].tok;
    if t.class == Class::Comment {
        return false;
    }
    let binary =
        t.rule.starts_with("op_") && !matches!(t.rule.as_str(), "op_neg" | "op_not" | "op_pow");
    let keyword = t.class == Class::Keyword;
    binary
        || keyword
        || t.text == "->"
        || pieces[k - 1].tok.class == Class::Comma
        || after_definition(&pieces[k - 1].tok)
        || pieces[k].wrap.is_some()
}

/// The `=` of a definition (`fn f(x) = ...`, `let`, `param`, ...): a break may follow it.
fn after_definition(t: &Tok) -> bool {
    t.text == "=" && BREAK_AFTER_EQUALS.contains(&t.rule.as_str())
}

/// How deep in the parse tree a break before piece `k` cuts (after a comma or a
/// definition's `=`: at that token).
fn break_level(pieces: &[Piece], k: usize) -> usize {
    if pieces[k - 1].tok.class == Class::Comma || after_definition(&pieces[k - 1].tok) {
        pieces[k - 1].tok.level
    } else {
        pieces[k].tok.level
    }
}
