//! The concrete syntax tree: pest's parse tree as plain data, with every token as written,
//! comments included, for the tools that must keep all of the text: the formatter
//! ([`crate::fmt`]) and the language server. The tree knows no construct by name: it is
//! read from the grammar's own rule kinds (which rules are atomic), which
//! [`grammar`] takes from `grammar/swarm.pest` with pest_meta, so a construct added to the
//! grammar appears here with no change to this file.
//! Part of `syntax`, the only code touching pest.

use super::{Rule, parse_rule};
use crate::diagnostic::Diagnostic;
use crate::span::FileId;
use pest::iterators::Pair;
use std::collections::BTreeSet;
use std::sync::OnceLock;

/// Facts about the grammar itself, read from its source.
#[derive(Debug)]
pub struct Grammar {
    /// Rules whose text is one token (`@{...}` and `${...}`).
    pub atomic: BTreeSet<String>,
    /// Of those, the compound-atomic ones (`${...}`): one token that still has inner pairs.
    pub compound: BTreeSet<String>,
    /// Literal words of the grammar (`param`, `reaction`, `every`, ...): its keywords
    /// (the words of non-atomic rules and of the rule `keyword`; not a number's `e`).
    pub words: BTreeSet<String>,
    /// Each rule's literal strings, in source order.
    pub literals: std::collections::BTreeMap<String, Vec<String>>,
    /// Literal punctuation (`->`, `..`, `+-`, `{`, ...), longest first.
    pub punctuation: Vec<String>,
    /// Rules whose `{ ... }` holds a comma-separated list (`with { a = 1, b = 2 }`), as
    /// opposed to a block of entries (`experiment { ... }`).
    pub lists: BTreeSet<String>,
}

const GRAMMAR_TEXT: &str = include_str!("../../grammar/swarm.pest");

/// The grammar's facts, read once.
pub fn grammar() -> &'static Grammar {
    static GRAMMAR: OnceLock<Grammar> = OnceLock::new();
    GRAMMAR.get_or_init(|| read_grammar(GRAMMAR_TEXT))
}

fn read_grammar(text: &str) -> Grammar {
    use pest_meta::ast::{Expr, RuleType};
    let pairs = pest_meta::parser::parse(pest_meta::parser::Rule::grammar_rules, text)
        .expect("grammar/swarm.pest parses (pest_derive compiled it)");
    let rules = pest_meta::parser::consume_rules(pairs).expect("the grammar is valid");
    let mut g = Grammar {
        atomic: BTreeSet::new(),
        compound: BTreeSet::new(),
        words: BTreeSet::new(),
        punctuation: vec![],
        lists: BTreeSet::new(),
        literals: Default::default(),
    };
    for rule in &rules {
        match rule.ty {
            RuleType::Atomic => {
                g.atomic.insert(rule.name.clone());
            }
            RuleType::CompoundAtomic => {
                g.atomic.insert(rule.name.clone());
                g.compound.insert(rule.name.clone());
            }
            _ => {}
        }
        let literals: Vec<String> = rule
            .expr
            .iter_top_down()
            .filter_map(|e| match e {
                Expr::Str(s) | Expr::Insens(s) => Some(s),
                _ => None,
            })
            .collect();
        if braces_hold_a_list(&literals) {
            g.lists.insert(rule.name.clone());
        }
        let keywords = rule.name == "keyword" || !g.atomic.contains(&rule.name);
        for l in &literals {
            add_literal(&mut g, l.clone(), keywords);
        }
        g.literals.insert(rule.name.clone(), literals);
    }
    g.punctuation
        .sort_by(|a, b| b.len().cmp(&a.len()).then(a.cmp(b)));
    g.punctuation.dedup();
    g
}

/// A `,` between a `{` and its `}` in a rule's literals, read in source order.
fn braces_hold_a_list(literals: &[String]) -> bool {
    let mut open = false;
    for l in literals {
        match l.as_str() {
            "{" => open = true,
            "}" => open = false,
            "," if open => return true,
            _ => {}
        }
    }
    false
}

fn add_literal(g: &mut Grammar, s: String, keywords: bool) {
    if s.chars().all(is_word_char) && s.chars().next().is_some_and(|c| c.is_alphabetic()) {
        if keywords {
            g.words.insert(s);
        }
    } else if !s.is_empty() && !s.chars().any(|c| c.is_whitespace() || is_word_char(c)) {
        g.punctuation.push(s);
    }
}

pub fn is_word_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// What a token between a node's children is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TokenKind {
    /// A literal word of the grammar (a keyword).
    Word,
    /// Literal punctuation.
    Punct,
    /// `# ...` up to the end of its line (without the newline).
    Comment,
}

/// A token of a node's own text (not inside one of its child nodes), as a byte range.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Token {
    pub kind: TokenKind,
    pub start: usize,
    pub end: usize,
}

#[derive(Clone, Debug)]
pub enum Child {
    Node(Node),
    Token(Token),
}

/// One pair of the parse tree: its rule's name, its bytes (without the whitespace and
/// comments pest lets a rule swallow at its end) and its children in source order.
#[derive(Clone, Debug)]
pub struct Node {
    pub rule: String,
    pub start: usize,
    pub end: usize,
    /// The rule is atomic: the whole node is one token (its children, if compound, are
    /// kept for the tools that look inside, e.g. a quantity's number and unit).
    pub atomic: bool,
    pub children: Vec<Child>,
}

/// Parse a file into its concrete syntax tree (the same errors as [`super::parse_file`]'s
/// syntax errors).
pub fn parse_tree(file: FileId, text: &str) -> Result<Node, Vec<Diagnostic>> {
    let pair = parse_rule(file, text, Rule::file)?;
    Ok(build(pair, text))
}

fn build(pair: Pair<Rule>, text: &str) -> Node {
    let g = grammar();
    let rule = format!("{:?}", pair.as_rule());
    let span = pair.as_span();
    let atomic = g.atomic.contains(&rule);
    let mut children = vec![];
    let mut pos = span.start();
    for inner in pair.into_inner() {
        let (s, e) = (inner.as_span().start(), inner.as_span().end());
        if !atomic {
            lex(text, pos, s, &mut children);
        }
        children.push(Child::Node(build(inner, text)));
        pos = e;
    }
    if !atomic {
        lex(text, pos, span.end(), &mut children);
    }
    let end = if atomic {
        span.end()
    } else {
        last_code_end(&children).unwrap_or(span.start())
    };
    Node {
        rule,
        start: span.start(),
        end,
        atomic,
        children,
    }
}

/// Where the last token that is not a comment ends.
fn last_code_end(children: &[Child]) -> Option<usize> {
    children.iter().rev().find_map(|c| match c {
        Child::Token(t) if t.kind == TokenKind::Comment => None,
        Child::Token(t) => Some(t.end),
        Child::Node(n) if n.end > n.start => Some(n.end),
        Child::Node(_) => None,
    })
}

/// Split `text[from..to]` (text between child nodes: literals, whitespace, comments) into
/// tokens. Punctuation is matched longest first against the grammar's literals, so `->`
/// stays one token.
fn lex(text: &str, from: usize, to: usize, out: &mut Vec<Child>) {
    let g = grammar();
    let mut i = from;
    while i < to {
        let rest = &text[i..to];
        let c = rest.chars().next().expect("i < to");
        let (kind, len) = if c.is_whitespace() {
            i += c.len_utf8();
            continue;
        } else if c == '#' {
            let line = &rest[..rest.find('\n').unwrap_or(rest.len())];
            (TokenKind::Comment, line.trim_end_matches('\r').len())
        } else if is_word_char(c) {
            let n = rest.find(|c: char| !is_word_char(c)).unwrap_or(rest.len());
            (TokenKind::Word, n)
        } else {
            let n = g
                .punctuation
                .iter()
                .find(|p| rest.starts_with(p.as_str()))
                .map_or(c.len_utf8(), |p| p.len());
            (TokenKind::Punct, n)
        };
        out.push(Child::Token(Token {
            kind,
            start: i,
            end: i + len,
        }));
        i += len;
    }
}

impl Node {
    /// The node's source text (trimmed of swallowed whitespace and comments).
    pub fn text<'t>(&self, text: &'t str) -> &'t str {
        &text[self.start..self.end]
    }

    pub fn nodes(&self) -> impl Iterator<Item = &Node> {
        self.children.iter().filter_map(|c| match c {
            Child::Node(n) => Some(n),
            Child::Token(_) => None,
        })
    }

    /// Every comment in the subtree, in source order.
    pub fn comments<'t>(&self, text: &'t str) -> Vec<&'t str> {
        let mut out = vec![];
        self.walk_tokens(&mut |t| {
            if t.kind == TokenKind::Comment {
                out.push(&text[t.start..t.end]);
            }
        });
        out
    }

    fn walk_tokens(&self, f: &mut impl FnMut(&Token)) {
        for c in &self.children {
            match c {
                Child::Token(t) => f(t),
                Child::Node(n) => n.walk_tokens(f),
            }
        }
    }

    /// The tree as a list of rule names and token texts, with nothing of the layout: two
    /// texts with the same shape parse to the same syntax tree. Comments are left out
    /// (compare [`Node::comments`] for them).
    pub fn shape(&self, text: &str) -> Vec<String> {
        let mut out = vec![];
        self.shape_into(text, &mut out);
        out
    }

    fn shape_into(&self, text: &str, out: &mut Vec<String>) {
        out.push(self.rule.clone());
        if self.atomic && self.children.is_empty() {
            out.push(self.text(text).to_string());
        }
        for c in &self.children {
            match c {
                Child::Node(n) => n.shape_into(text, out),
                Child::Token(t) if t.kind != TokenKind::Comment => {
                    out.push(text[t.start..t.end].to_string())
                }
                Child::Token(_) => {}
            }
        }
    }

    /// The innermost nodes containing byte `offset`, outermost first.
    pub fn path_at(&self, offset: usize) -> Vec<&Node> {
        let mut path = vec![self];
        let mut at = self;
        while let Some(n) = at
            .nodes()
            .find(|n| n.start <= offset && offset < n.end.max(n.start + 1))
        {
            path.push(n);
            at = n;
        }
        path
    }

    /// Every node of the subtree, depth first.
    pub fn descendants(&self) -> Vec<&Node> {
        let mut out = vec![self];
        let mut i = 0;
        while i < out.len() {
            let n = out[i];
            out.extend(n.nodes());
            i += 1;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grammar_facts_come_from_the_pest_file() {
        let g = grammar();
        assert!(g.atomic.contains("ident") && g.compound.contains("quantity"));
        assert!(!g.atomic.contains("reaction"));
        assert!(g.words.contains("reaction") && g.words.contains("behaviour"));
        assert!(
            !g.words.contains("e") && g.words.contains("t"),
            "not a number's exponent"
        );
        assert!(g.literals["unit_word"].contains(&"ticks".to_string()));
        assert!(g.punctuation.contains(&"->".to_string()));
        assert!(g.lists.contains("overrides") && g.lists.contains("settings_block"));
        assert!(!g.lists.contains("experiment") && !g.lists.contains("behaviour"));
        let arrow = g.punctuation.iter().position(|p| p == "->").unwrap();
        let minus = g.punctuation.iter().position(|p| p == "-").unwrap();
        assert!(arrow < minus, "longest first");
    }

    #[test]
    fn the_tree_keeps_every_comment_and_token() {
        let text = "param a = 5 s  # five\n# alone\nreaction r: A -> 0 rate a\n";
        let tree = parse_tree(0, text).unwrap();
        assert_eq!(tree.comments(text), ["# five", "# alone"]);
        let shape = tree.shape(text);
        assert!(shape.contains(&"->".to_string()) && shape.contains(&"quantity".to_string()));
        let param = tree.nodes().next().unwrap();
        assert_eq!(param.text(text), "param a = 5 s");
    }
}
