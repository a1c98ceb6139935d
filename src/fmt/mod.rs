//! `swarm fmt`: one canonical layout for scenario files. Only whitespace changes: every
//! token and every comment stays, in order, and the result is checked to parse to the same
//! tree before it is returned (so a layout bug can never change or lose text).
//!
//! The formatter knows the grammar only through its parse tree ([`crate::syntax::cst`]):
//! - every top-level item, and every child of a `{ ... }` whose children are not separated
//!   by commas (a *block*: behaviours, `robot`, `experiment`, motion machines), starts its own
//!   line, indented by two spaces per level;
//! - a `{ ... }` whose children are separated by commas (a *list*: `with { ... }`, settings
//!   blocks) stays on one line, unless it was broken after its `{` or holds a comment: then
//!   one child per line;
//! - tokens are separated by one space, except around `..` and `^`, inside `( )` and
//!   `[ ]`, before `,` and `:`, after a unary minus and between a name and its `(` or `[`;
//! - blank lines between entries are kept (at most one); comments stay where they are, a
//!   comment after code is separated from it by two spaces (nothing is aligned);
//! - a line wider than [`WIDTH`] columns is wrapped outermost first (never inside brackets
//!   while a break outside them exists), continuation lines indented four spaces more (the
//!   rule is documented in `fmt/layout.rs` and the README).
//!
//! A construct the rules above do not name (one added to the grammar later) is formatted by
//! the same generic rules. Front end: may import the foundation and `syntax`.

mod layout;
mod print;

use crate::diagnostic::Diagnostic;
use crate::syntax::cst;

/// The width at which lines are wrapped.
pub const WIDTH: usize = 100;

#[derive(Debug)]
pub enum FmtError {
    /// The file does not parse: its syntax errors (file 0).
    Syntax(Vec<Diagnostic>),
    /// The formatter would have changed the file's meaning or comments: a bug of the
    /// formatter, the text is left as it was.
    Internal(String),
}

/// Format a scenario file's text (diagnostics are in file 0).
pub fn format(text: &str) -> Result<String, FmtError> {
    // The AST parse enforces the nesting limits the tree walk relies on.
    crate::syntax::parse_file(0, text).map_err(FmtError::Syntax)?;
    let tree = cst::parse_tree(0, text).map_err(FmtError::Syntax)?;
    let elements = layout::flatten(&tree, text);
    let formatted = print::print(&elements);
    verify(text, &tree, &formatted)?;
    Ok(formatted)
}

/// The formatted text must have the same tokens, tree and comments as the original.
fn verify(text: &str, tree: &cst::Node, formatted: &str) -> Result<(), FmtError> {
    let again = cst::parse_tree(0, formatted).map_err(|e| {
        FmtError::Internal(format!(
            "the formatted text does not parse: {}",
            e.first().map(|d| d.message.as_str()).unwrap_or("")
        ))
    })?;
    if again.shape(formatted) != tree.shape(text) {
        return Err(FmtError::Internal(
            "the formatted text parses differently".into(),
        ));
    }
    if again.comments(formatted) != tree.comments(text) {
        return Err(FmtError::Internal(
            "the formatted text has different comments".into(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(text: &str) -> String {
        format(text).unwrap()
    }

    #[test]
    fn items_get_one_line_each_with_canonical_spacing() {
        assert_eq!(
            fmt("param   a=5  s param b = -  a*2^ 3\nlet v[i in 1 .. 3]=f( i ,2)"),
            "param a = 5 s\nparam b = -a * 2^3\nlet v[i in 1..3] = f(i, 2)\n"
        );
    }

    #[test]
    fn blocks_indent_and_lists_stay_inline() {
        let text = "import m with {a=1,b=2}\nbehaviour b { states U, C\n\n\n transition go: U -> C rate 1 robot { update every 5 s } }\nexperiment {}";
        assert_eq!(
            fmt(text),
            "import m with { a = 1, b = 2 }\nbehaviour b {\n  states U, C\n\n  transition go: U -> C rate 1\n  robot {\n    update every 5 s\n  }\n}\nexperiment {}\n"
        );
    }

    #[test]
    fn a_list_broken_after_its_brace_stays_broken() {
        let text = "import m with {\n a = 1, b = 2 }\n";
        assert_eq!(fmt(text), "import m with {\n  a = 1,\n  b = 2\n}\n");
    }

    #[test]
    fn comments_stay_in_place_without_alignment() {
        let text = "# head\n\nparam a = 1      # why\nexperiment { # opens\n  # inside\n  seed 1\n  # last\n}\n# tail\n";
        assert_eq!(
            fmt(text),
            "# head\n\nparam a = 1  # why\nexperiment {  # opens\n  # inside\n  seed 1\n  # last\n}\n# tail\n"
        );
    }

    #[test]
    fn a_comment_inside_an_expression_breaks_the_line() {
        let text = "let a = 1 +  # one\n  2\n";
        assert_eq!(fmt(text), "let a = 1 +  # one\n    2\n");
        assert_eq!(fmt(&fmt(text)), fmt(text));
    }

    #[test]
    fn long_transitions_break_before_the_rate_then_the_trigger() {
        let head = "behaviour b {\n  states U, C[i in 1..3]\n";
        let long = format!(
            "{head}  transition recruit_long[i in 1..3, j in 1..3 where j != i]: C[j] -> U on message from C[i] rate kappa_long_name * 2\n}}\n"
        );
        let out = fmt(&long);
        assert!(
            out.contains(
                "where j != i]: C[j] -> U on message from C[i]\n      rate kappa_long_name * 2\n"
            ),
            "{out}"
        );
        assert!(out.lines().all(|l| l.len() <= WIDTH));
        assert_eq!(fmt(&out), out);
    }

    #[test]
    fn long_expressions_break_after_the_definition_then_at_the_shallowest_operator() {
        let text = format!("let a = {}\n", ["(long_name_x + 1)"; 12].join(" * "));
        let out = fmt(&text);
        let lines: Vec<&str> = out.lines().collect();
        assert!(lines.iter().all(|l| l.len() <= WIDTH), "{out}");
        assert_eq!(lines[0], "let a =", "{out}");
        assert!(lines[1].starts_with("    (long_name_x + 1) *"), "{out}");
        assert!(lines[2].starts_with("    * (long_name_x"), "{out}");
        assert_eq!(fmt(&out), out);
    }

    #[test]
    fn a_body_too_long_after_its_definition_breaks_before_else() {
        let text = "fn h(i) = if schedule == 0 then r * k else if schedule == 1 then H_max * ramp(t / tau[i]) else H_max * step(t - tau[i])\n";
        assert_eq!(
            fmt(text),
            "fn h(i) =\n    if schedule == 0 then r * k\n    else if schedule == 1 then H_max * ramp(t / tau[i]) else H_max * step(t - tau[i])\n"
        );
    }

    #[test]
    fn no_break_inside_brackets_while_one_outside_them_exists() {
        let text = "world {\n  site o[i in 1..4] at (if i == 1 or i == 3 then 25 cm else 75 cm, if i <= 2 then 25 cm else 75 cm) radius 20 cm quality v[i, i]\n}\n";
        let out = fmt(text);
        assert_eq!(
            out,
            "world {\n  site o[i in 1..4]\n      at (if i == 1 or i == 3 then 25 cm else 75 cm, if i <= 2 then 25 cm else 75 cm) radius 20 cm\n      quality v[i, i]\n}\n"
        );
        assert_eq!(fmt(&out), out);
    }

    #[test]
    fn inside_brackets_the_outermost_points_come_first() {
        // The call is the only thing after the `=`: its commas, not the sums inside its
        // arguments' own parentheses, break it.
        let arg = "(long_argument_name + other_long_name)";
        let text = format!("let a = f({arg}, {arg}, {arg})\n");
        let out = fmt(&text);
        assert_eq!(out, format!("let a =\n    f({arg}, {arg},\n    {arg})\n"));
    }

    #[test]
    fn a_comment_after_the_code_never_breaks_it() {
        let comment = format!("# {}", "why ".repeat(25));
        let text = format!("param t_max = 100 s  {comment}\n");
        assert_eq!(fmt(&text), text);
    }

    #[test]
    fn windows_line_ends_become_unix_ones() {
        assert_eq!(
            fmt("param a = 1 # x\r\n\r\n\r\nparam b = 2\r\n"),
            "param a = 1  # x\n\nparam b = 2\n"
        );
    }

    #[test]
    fn syntax_errors_are_diagnostics() {
        assert!(matches!(format("param = 1"), Err(FmtError::Syntax(_))));
    }
}
