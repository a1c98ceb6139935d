//! The source text a report shows: the file as it is, or, when a line the report shows is
//! too long for the renderer, a view of it with long lines clipped around the labels.
//! miette's graphical renderer pads to a label's column with a formatting width, which
//! panics past column 65,535 (a 100,000-character line, 10^5 nested parentheses); long
//! lines are also unreadable. So a line longer than [`MAX_LINE`] bytes keeps only
//! [`AROUND`] bytes either side of each label end on it (and its start when no label ends
//! there), joined by `…`; labels are moved onto the same text in the view, and the
//! `file:line:column` header still names the original column. Lines the report does not
//! show are left empty (their line breaks kept, so line numbers do not change).
//! Part of `diagnostic` (foundation): std and miette only.

use miette::{MietteError, MietteSpanContents, SourceCode, SourceSpan, SpanContents};

/// Lines up to this many bytes are shown whole. At most 4 columns a byte (a tab), a shown
/// line stays far below the renderer's 65,535 columns; no shipped file comes near it.
pub const MAX_LINE: usize = 240;
/// Bytes kept before and after a label end on a clipped line.
const AROUND: usize = 40;
/// Lines shown above and below the labelled ones (miette's default, set explicitly: the
/// clipped view keeps exactly these).
pub const CONTEXT_LINES: usize = 1;
const ELLIPSIS: &str = "…";

/// One kept piece of a clipped line: original bytes `from..to` (relative to the line
/// start) at `at` in the view (absolute).
#[derive(Clone, Copy, Debug)]
struct Piece {
    from: usize,
    to: usize,
    at: usize,
}

/// A clipped line: where it starts in the view, and its kept pieces.
#[derive(Debug)]
struct ClippedLine {
    view_start: usize,
    view_end: usize,
    pieces: Vec<Piece>,
}

/// The text miette reads for one report.
#[derive(Debug)]
pub struct View {
    text: String,
    clipped: Vec<ClippedLine>,
}

/// A line of `text` from byte `start`: its end (before the line break) and the break's
/// length (0 at the end of the text). Breaks are `\n`, `\r\n` and `\r`, as miette counts
/// them.
fn line_from(text: &[u8], start: usize) -> (usize, usize) {
    let mut i = start;
    while i < text.len() {
        match text[i] {
            b'\n' => return (i, 1),
            b'\r' if text.get(i + 1) == Some(&b'\n') => return (i, 2),
            b'\r' => return (i, 1),
            _ => i += 1,
        }
    }
    (i, 0)
}

/// The start of the line holding byte `offset`.
fn line_start(text: &[u8], offset: usize) -> usize {
    text[..offset]
        .iter()
        .rposition(|b| matches!(b, b'\n' | b'\r'))
        .map_or(0, |i| i + 1)
}

/// The start of the line `n` lines above the one starting at `start` (or the first).
fn lines_up(text: &[u8], mut start: usize, n: usize) -> usize {
    for _ in 0..n {
        if start == 0 {
            break;
        }
        // Step over the previous line's break (`\r\n` counts once).
        let mut end = start - 1;
        if end > 0 && text[end] == b'\n' && text[end - 1] == b'\r' {
            end -= 1;
        }
        start = line_start(text, end);
    }
    start
}

fn floor_boundary(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn ceil_boundary(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i += 1;
    }
    i
}

impl View {
    /// The view of `text` for labels `spans` (byte offset, length), and the labels moved
    /// onto it: `None` when every line the report shows is short enough to render as it is.
    pub fn of(text: &str, spans: &[(usize, usize)]) -> Option<(View, Vec<(usize, usize)>)> {
        let bytes = text.as_bytes();
        let clamp = |o: usize| floor_boundary(text, o.min(text.len()));
        let first = spans.iter().map(|s| clamp(s.0)).min()?;
        let last = spans.iter().map(|s| clamp(s.0 + s.1)).max()?;
        let from = lines_up(bytes, line_start(bytes, first), CONTEXT_LINES);
        // The shown lines (start, end before the break, break length): from `from` to
        // the line `CONTEXT_LINES` below the one holding the last label end.
        let mut lines = Vec::new();
        let mut start = from;
        let mut below: Option<usize> = None;
        loop {
            let (end, brk) = line_from(bytes, start);
            lines.push((start, end, brk));
            match below.as_mut() {
                Some(n) => *n += 1,
                None if end + brk > last || brk == 0 => below = Some(0),
                None => {}
            }
            if brk == 0 || below.is_some_and(|n| n >= CONTEXT_LINES) {
                break;
            }
            start = end + brk;
        }
        if lines.iter().all(|(s, e, _)| e - s <= MAX_LINE) {
            return None;
        }
        // Earlier lines become their bare line breaks, so line numbers stay.
        let mut view: String = bytes[..from]
            .iter()
            .filter(|b| matches!(b, b'\n' | b'\r'))
            .map(|b| *b as char)
            .collect();
        let mut points: Vec<usize> = spans
            .iter()
            .flat_map(|&(o, l)| [clamp(o), clamp(o + l)])
            .collect();
        points.sort_unstable();
        points.dedup();
        let mut moved = std::collections::BTreeMap::new();
        let mut clipped = Vec::new();
        for (s, e, brk) in lines {
            // The points on this line (its break included).
            let here: Vec<usize> = points
                .iter()
                .copied()
                .filter(|p| (s..e + brk).contains(p) || (brk == 0 && *p == e))
                .collect();
            let line_view = view.len();
            if e - s <= MAX_LINE {
                view.push_str(&text[s..e + brk]);
                moved.extend(here.iter().map(|&p| (p, line_view + p - s)));
                continue;
            }
            let rel: Vec<usize> = here.iter().map(|p| (p - s).min(e - s)).collect();
            let c = clip(&mut view, &text[s..e], &rel);
            for &p in &here {
                let r = p - s;
                let at = match c.pieces.iter().find(|q| (q.from..=q.to).contains(&r)) {
                    Some(q) => q.at + r - q.from,
                    // In the line break.
                    None => c.view_end + (r - (e - s)),
                };
                moved.insert(p, at);
            }
            clipped.push(c);
            view.push_str(&text[e..e + brk]);
        }
        let spans = spans
            .iter()
            .map(|&(o, l)| {
                let at = |p: usize| moved.get(&clamp(p)).copied().unwrap_or(0);
                let (a, b) = (at(o), at(o + l));
                (a, b.saturating_sub(a))
            })
            .collect();
        Some((
            View {
                text: view,
                clipped,
            },
            spans,
        ))
    }

    /// The original column (in bytes, as miette counts) of view offset `at`, which miette
    /// found at `column` of the view.
    fn column(&self, at: usize, column: usize) -> usize {
        match self
            .clipped
            .iter()
            .find(|c| (c.view_start..=c.view_end).contains(&at))
        {
            Some(c) => c
                .pieces
                .iter()
                .rev()
                .find(|p| p.at <= at)
                .map_or(column, |p| p.from + (at - p.at).min(p.to - p.from)),
            None => column,
        }
    }
}

/// Append the kept pieces of a long `line` around `points` (offsets in the line) to `view`.
fn clip(view: &mut String, line: &str, points: &[usize]) -> ClippedLine {
    let mut ranges: Vec<(usize, usize)> = if points.is_empty() {
        vec![(0, floor_boundary(line, 2 * AROUND))]
    } else {
        points
            .iter()
            .map(|&p| {
                (
                    floor_boundary(line, p.saturating_sub(AROUND)),
                    ceil_boundary(line, (p + AROUND).min(line.len())),
                )
            })
            .collect()
    };
    ranges.sort_unstable();
    let mut merged: Vec<(usize, usize)> = Vec::new();
    for (a, b) in ranges {
        match merged.last_mut() {
            Some(last) if a <= last.1 + ELLIPSIS.len() => last.1 = last.1.max(b),
            _ => merged.push((a, b)),
        }
    }
    let view_start = view.len();
    let mut pieces = Vec::new();
    let mut prev = 0;
    for (a, b) in merged {
        if a > prev || (a > 0 && pieces.is_empty()) {
            view.push_str(ELLIPSIS);
        }
        pieces.push(Piece {
            from: a,
            to: b,
            at: view.len(),
        });
        view.push_str(&line[a..b]);
        prev = b;
    }
    if prev < line.len() {
        view.push_str(ELLIPSIS);
    }
    ClippedLine {
        view_start,
        view_end: view.len(),
        pieces,
    }
}

/// A [`View`] as miette reads it: the view's text, with the column of a label (the
/// report's `file:line:column` header) given in the original line.
#[derive(Debug)]
pub struct ViewSource(pub View);

impl SourceCode for ViewSource {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        let inner = self
            .0
            .text
            .read_span(span, context_lines_before, context_lines_after)?;
        let column = if context_lines_before == 0 {
            self.0.column(span.offset(), inner.column())
        } else {
            inner.column()
        };
        Ok(Box::new(MietteSpanContents::new(
            inner.data(),
            *inner.span(),
            inner.line(),
            column,
            inner.line_count(),
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::{MAX_LINE, View};

    /// The text `len` bytes from `at`.
    fn around(text: &str, at: usize, len: usize) -> &str {
        &text[at..(at + len).min(text.len())]
    }

    #[test]
    fn short_lines_are_shown_as_they_are() {
        let text = "a\nparam x = zz\nb\n";
        assert!(View::of(text, &[(12, 2)]).is_none());
    }

    /// A label far along a long line lands on the same text in the view, which is short;
    /// the other shown lines stay whole and earlier lines keep their breaks.
    #[test]
    fn labels_on_a_long_line_keep_their_text() {
        let text = format!(
            "x\r\ny\nparam a = {}zz + {}1\nlast\nunshown\n",
            " ".repeat(70_000),
            "q".repeat(5_000)
        );
        let zz = text.find("zz").unwrap();
        let one = text.rfind('1').unwrap();
        let (view, moved) = View::of(&text, &[(zz, 2), (one, 1), (zz, one + 1 - zz)]).unwrap();
        let shown = &view.text;
        assert!(shown.len() < 1_000, "{} bytes", shown.len());
        assert_eq!(around(shown, moved[0].0, moved[0].1), "zz");
        assert_eq!(around(shown, moved[1].0, moved[1].1), "1");
        // The long label spans the elided middle: its ends are still on zz and 1.
        assert_eq!(around(shown, moved[2].0, 2), "zz");
        assert_eq!(&shown[moved[2].0 + moved[2].1 - 1..][..1], "1");
        assert!(shown.starts_with("\r\ny\n…"), "{shown:?}");
        assert!(
            shown.contains('…') && shown.ends_with("1\nlast\n"),
            "{shown:?}"
        );
        assert!(shown.lines().all(|l| l.len() <= MAX_LINE));
        // The header column is the original one.
        let col = text[..zz].len() - text[..zz].rfind('\n').unwrap() - 1;
        assert_eq!(view.column(moved[0].0, 0), col);
    }

    /// A long line without a label end on it (inside a multi-line label) shows its start.
    #[test]
    fn a_long_line_inside_a_label_shows_its_start() {
        let text = format!("a = (\n{}\n)\n", "1 + ".repeat(10_000));
        let (view, moved) = View::of(&text, &[(4, text.len() - 5)]).unwrap();
        assert_eq!(around(&view.text, moved[0].0, 1), "(");
        assert_eq!(&view.text[moved[0].0 + moved[0].1 - 1..][..1], ")");
        assert!(view.text.lines().all(|l| l.len() <= MAX_LINE));
    }

    /// Clipping respects multi-byte characters.
    #[test]
    fn clipping_never_splits_a_character() {
        let text = format!("x = {}zz{}\n", "é".repeat(50_000), "ü".repeat(50_000));
        let zz = text.find("zz").unwrap();
        let (view, moved) = View::of(&text, &[(zz, 2)]).unwrap();
        assert_eq!(around(&view.text, moved[0].0, 2), "zz");
    }
}
