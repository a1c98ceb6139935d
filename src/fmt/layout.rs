//! From the parse tree to a flat list of layout elements: tokens (with how they were
//! separated in the source), entry starts, `{ ... }` blocks and lists, and the preferred
//! wrap points.
//!
//! Wrapping a line wider than [`super::WIDTH`] (a comment after its code is not counted: it
//! may run past the width, it never causes a break):
//! 1. first at the construct's preferred points ([`WRAP_BEFORE`]: a reaction before its rate
//!    law; a transition before its rate law or probability, then before its `when`, then
//!    before its trigger, as far as needed for its first line to fit; an `after` before its
//!    `set`);
//! 2. then, outermost first, at the points where a line may break: before a binary
//!    operator, a keyword or `->`, after a comma or after the `=` of a definition
//!    ([`BREAK_AFTER_EQUALS`]). Only the points nested in the fewest brackets (`( )`, `[ ]`,
//!    an inline `{ }`) are tried: never a break inside brackets while one outside them
//!    exists. Among those where the line fits, the one shallowest in the parse tree wins
//!    (the last of those): after a definition's `=`, then before `else`/`then`, then before
//!    the operator of lowest precedence (`or`, `and`, comparisons, `+ -`, `* /`); where
//!    none fits, the first. A piece between two such breaks that is still too wide is
//!    wrapped the same way by the points inside it.
//!
//! Continuation lines are indented four spaces more than the entry.

use crate::syntax::cst::{Child, Node, Token, TokenKind, grammar};

/// A construct's preferred wrap points: before these children, the last tried first.
pub const WRAP_BEFORE: &[(&str, &[&str])] = &[
    ("reaction", &["rate_law"]),
    (
        "transition",
        &["trigger", "t_when", "t_probability", "rate_law"],
    ),
    ("r_after", &["after_set"]),
];

/// The definitions after whose `=` a line may break (`fn f(x) =`, then the body).
pub const BREAK_AFTER_EQUALS: &[&str] = &[
    "param", "let_def", "fn_def", "species", "observe", "r_memory",
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// A name (the grammar's `ident`).
    Ident,
    /// A literal word of the grammar.
    Keyword,
    /// Any other word-like token: a number, a quantity, a module path.
    Word,
    Open,
    Close,
    Comma,
    Colon,
    Punct,
    Comment,
}

#[derive(Clone, Debug)]
pub struct Tok {
    pub text: String,
    pub class: Class,
    /// The rule of the node the token belongs to (`op_neg` for a unary minus).
    pub rule: String,
    /// Newlines between the previous token and this one in the source.
    pub newlines: usize,
    /// Whether the source had whitespace before it.
    pub spaced: bool,
    /// How deep the token's node is in the parse tree (wrapping prefers shallow points).
    pub level: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Block,
    List { broken: bool },
}

#[derive(Clone, Debug)]
pub enum El {
    Tok(Tok),
    /// The next tokens start an entry (a top-level item, a block's child).
    Entry,
    Open(Mode, Tok),
    Close(Tok),
    /// A preferred wrap point, with its priority (higher is tried first).
    Wrap(usize),
}

struct Flattener<'t> {
    text: &'t str,
    out: Vec<El>,
    prev_end: usize,
    level: usize,
}

pub fn flatten(tree: &Node, text: &str) -> Vec<El> {
    let mut f = Flattener {
        text,
        out: vec![],
        prev_end: 0,
        level: 0,
    };
    f.node(tree);
    f.out
}

impl Flattener<'_> {
    fn node(&mut self, n: &Node) {
        if n.atomic {
            let text = token_text(n, self.text);
            let class = if n.rule == "ident" {
                Class::Ident
            } else {
                Class::Word
            };
            self.tok(n.start, n.end, text, class, &n.rule);
        } else if n.rule == "file" {
            self.file(n);
        } else {
            self.inner(n);
        }
    }

    fn file(&mut self, n: &Node) {
        for child in &n.children {
            match child {
                Child::Node(c) if c.end > c.start => {
                    self.out.push(El::Entry);
                    self.level += 1;
                    self.node(c);
                    self.level -= 1;
                }
                Child::Node(_) => {}
                Child::Token(t) => self.own(t, n),
            }
        }
    }

    /// A node's children; those between its own `{` and `}` are entries.
    fn inner(&mut self, n: &Node) {
        let mut depth = 0usize;
        // Whether the previous thing inside the braces ends an entry (a word token after
        // it starts a new one).
        let mut after_entry = false;
        for (i, child) in n.children.iter().enumerate() {
            match child {
                Child::Token(t) if self.is(t, "{") => {
                    let mode = self.mode(n, i);
                    let tok = self.make(t.start, t.end, "{".into(), Class::Punct, &n.rule);
                    self.out.push(El::Open(mode, tok));
                    depth += 1;
                    after_entry = true;
                }
                Child::Token(t) if self.is(t, "}") && depth > 0 => {
                    depth -= 1;
                    let tok = self.make(t.start, t.end, "}".into(), Class::Punct, &n.rule);
                    self.out.push(El::Close(tok));
                }
                Child::Token(t) => {
                    if depth > 0 && t.kind == TokenKind::Word && after_entry {
                        self.out.push(El::Entry);
                    }
                    if t.kind != TokenKind::Comment {
                        after_entry = self.is(t, ",");
                    }
                    self.own(t, n);
                }
                Child::Node(c) => {
                    if depth > 0 && c.end > c.start {
                        self.out.push(El::Entry);
                    }
                    if let Some(p) = wrap_priority(&n.rule, &c.rule) {
                        self.out.push(El::Wrap(p));
                    }
                    self.level += 1;
                    self.node(c);
                    self.level -= 1;
                    after_entry = true;
                }
            }
        }
    }

    fn is(&self, t: &Token, s: &str) -> bool {
        &self.text[t.start..t.end] == s
    }

    /// A `{` at child `i` of `n` opens a list if the grammar says so; a list stays broken
    /// if the source broke it after the `{` or it holds a comment.
    fn mode(&self, n: &Node, i: usize) -> Mode {
        if !grammar().lists.contains(&n.rule) {
            return Mode::Block;
        }
        let Child::Token(open) = &n.children[i] else {
            return Mode::Block;
        };
        let after = &self.text[open.end..];
        let next = after.trim_start_matches([' ', '\t', '\r']);
        let broken = next.starts_with('\n') || next.starts_with('#') || self.holds_comment(n, i);
        Mode::List { broken }
    }

    fn holds_comment(&self, n: &Node, open: usize) -> bool {
        for child in &n.children[open + 1..] {
            match child {
                Child::Token(t) if self.is(t, "}") => return false,
                Child::Token(t) if t.kind == TokenKind::Comment => return true,
                Child::Node(c) if !c.comments(self.text).is_empty() => return true,
                _ => {}
            }
        }
        false
    }

    /// A token of the node's own text.
    fn own(&mut self, t: &Token, n: &Node) {
        let text = self.text[t.start..t.end].to_string();
        let class = match (t.kind, text.as_str()) {
            (TokenKind::Comment, _) => Class::Comment,
            (TokenKind::Word, _) => Class::Keyword,
            (_, "(" | "[") => Class::Open,
            (_, ")" | "]") => Class::Close,
            (_, ",") => Class::Comma,
            (_, ":") => Class::Colon,
            _ => Class::Punct,
        };
        self.tok(t.start, t.end, text, class, &n.rule);
    }

    fn tok(&mut self, start: usize, end: usize, text: String, class: Class, rule: &str) {
        let tok = self.make(start, end, text, class, rule);
        self.out.push(El::Tok(tok));
    }

    fn make(&mut self, start: usize, end: usize, text: String, class: Class, rule: &str) -> Tok {
        let gap = &self.text[self.prev_end.min(start)..start];
        self.prev_end = end;
        Tok {
            text,
            class,
            rule: rule.to_string(),
            newlines: gap.matches('\n').count(),
            spaced: !gap.is_empty(),
            level: self.level,
        }
    }
}

fn wrap_priority(parent: &str, child: &str) -> Option<usize> {
    let (_, children) = WRAP_BEFORE.iter().find(|(p, _)| *p == parent)?;
    children.iter().position(|c| *c == child)
}

/// An atomic token's text; inside a compound one (a quantity), runs of spaces become one.
fn token_text(n: &Node, text: &str) -> String {
    let raw = n.text(text);
    if !grammar().compound.contains(&n.rule) {
        return raw.to_string();
    }
    let mut out = String::with_capacity(raw.len());
    for c in raw.chars() {
        let blank = c == ' ' || c == '\t';
        if !(blank && out.ends_with(' ')) {
            out.push(if blank { ' ' } else { c });
        }
    }
    out
}
