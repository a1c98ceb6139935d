//! A CSV file read for the yield model, every cell with its span, so that a bad cell is
//! reported at its file, line and column. The `csv` crate decodes the records (quotes,
//! CRLF, `#` comment lines); the cells' byte ranges are found here in the raw text, which
//! the crate does not give.

use super::MALFORMED;
use crate::diagnostic::{Diagnostic, suggest};
use crate::source::SourceMap;
use crate::span::{FileId, Span};
use std::path::Path;

/// Files longer than this many data rows are refused: every row is held in memory, and
/// a fit over ten million points says nothing that a million do not.
pub const MAX_ROWS: usize = 10_000_000;

/// One cell: its decoded text and where it is.
#[derive(Clone, Debug)]
pub struct Cell {
    pub text: String,
    pub span: Span,
}

/// A data row: its cells and the span of the whole row.
#[derive(Clone, Debug)]
pub struct Row {
    pub cells: Vec<Cell>,
    pub span: Span,
}

/// A CSV file with a header row.
#[derive(Clone, Debug)]
pub struct Table {
    pub file: FileId,
    pub header: Vec<Cell>,
    pub rows: Vec<Row>,
}

impl Table {
    /// Read `path` into `sources` and parse it. A file that cannot be read is one
    /// diagnostic without a span, naming the file.
    pub fn read(sources: &mut SourceMap, path: &Path) -> Result<Table, Vec<Diagnostic>> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            vec![Diagnostic::error(
                MALFORMED,
                format!("cannot read `{}`: {e}", path.display()),
            )]
        })?;
        let file = sources.add(path.display().to_string(), path.to_path_buf(), text);
        Table::parse(file, &sources.file(file).text)
    }

    /// Parse the text of a loaded file: the header and the rows, every row with as many
    /// cells as the header has names.
    pub fn parse(file: FileId, text: &str) -> Result<Table, Vec<Diagnostic>> {
        let mut records = records(file, text)?.into_iter();
        let Some(header) = records.next() else {
            return Err(vec![
                Diagnostic::error(MALFORMED, "the file has no header row")
                    .at(Span::new(file, 0, 0), "empty")
                    .help("the first line that is not a `#` comment names the columns"),
            ]);
        };
        let rows: Vec<Row> = records.collect();
        let errors: Vec<Diagnostic> = rows
            .iter()
            .filter(|r| r.cells.len() != header.cells.len())
            .map(|r| wrong_width(r, header.cells.len()))
            .collect();
        if !errors.is_empty() {
            return Err(errors);
        }
        Ok(Table {
            file,
            header: header.cells,
            rows,
        })
    }

    /// The index of the column named `name`, if there is one.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|c| c.text == name)
    }

    /// The index of each named column; a missing one is an error at the header with the
    /// closest header name as a suggestion.
    pub fn require(&self, names: &[&str], what: &str) -> Result<Vec<usize>, Vec<Diagnostic>> {
        let mut found = vec![];
        let mut errors = vec![];
        for name in names {
            match self.column(name) {
                Some(i) => found.push(i),
                None => errors.push(self.missing(name, what)),
            }
        }
        if errors.is_empty() {
            Ok(found)
        } else {
            Err(errors)
        }
    }

    /// The error for a missing column `name`: at the header name closest to it when one
    /// is (a misspelling), at the whole header otherwise.
    pub fn missing(&self, name: &str, what: &str) -> Diagnostic {
        let names = self.header.iter().map(|c| c.text.as_str());
        let error =
            Diagnostic::error(MALFORMED, format!("no column `{name}`")).help(what.to_string());
        match suggest(name, names).and_then(|s| self.column(&s)) {
            Some(i) => error.at(self.header[i].span, format!("did you mean `{name}`?")),
            None => error.at(self.header_span(), "this header"),
        }
    }

    /// The span of the whole header row.
    pub fn header_span(&self) -> Span {
        let first = self.header.first().map(|c| c.span).unwrap_or_default();
        let last = self.header.last().map(|c| c.span).unwrap_or_default();
        first.to(last)
    }

    /// The span of the whole file (for problems of the data as a whole).
    pub fn span(&self) -> Span {
        let end = self
            .rows
            .last()
            .map(|r| r.span)
            .unwrap_or(self.header_span());
        self.header_span().to(end)
    }
}

/// A cell as a finite number; otherwise an error at the cell naming the column.
pub fn number(cell: &Cell, column: &str) -> Result<f64, Diagnostic> {
    match cell.text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(
            Diagnostic::error(MALFORMED, format!("`{}` is not a number", cell.text))
                .at(cell.span, format!("column `{column}`"))
                .help("cells hold plain decimal numbers (`12`, `0.5`, `1e-3`), without units"),
        ),
    }
}

fn wrong_width(row: &Row, want: usize) -> Diagnostic {
    Diagnostic::error(
        MALFORMED,
        format!("this row has {} cells, the header {want}", row.cells.len()),
    )
    .at(row.span, "this row")
    .help("every row has one cell per header name (leave a cell empty between two commas)")
}

/// Every record of the text (the header first), with the cells' spans.
fn records(file: FileId, text: &str) -> Result<Vec<Row>, Vec<Diagnostic>> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let mut rows = vec![];
    for record in reader.records() {
        if rows.len() > MAX_ROWS {
            return Err(vec![too_long(file, text, &rows)]);
        }
        let record = record.map_err(|e| vec![undecodable(file, text, &e)])?;
        let start = past_comments(text, record.position().map_or(0, |p| p.byte() as usize));
        rows.push(row(file, text, start, &record));
    }
    Ok(rows)
}

/// The first byte at or after `start` that is not in a blank or `#` comment line: the
/// crate's record position is where it began skipping them.
fn past_comments(text: &str, mut start: usize) -> usize {
    while start < text.len() {
        let rest = &text[start..];
        let line = rest.find('\n').map_or(rest.len(), |i| i + 1);
        let content = rest[..line].trim_end_matches(['\n', '\r']);
        if !(content.is_empty() || content.starts_with('#')) {
            break;
        }
        start += line;
    }
    start
}

/// A decoded record and the spans of its cells in the raw text from `start`. The two
/// agree cell for cell; should they not (a stray quote), every cell points at the row.
fn row(file: FileId, text: &str, start: usize, record: &csv::StringRecord) -> Row {
    let ranges = cell_ranges(text, start);
    let whole = Span::new(file, start, ranges.last().map_or(start, |r| r.1).max(start));
    let span_of = |i: usize| match ranges.get(i) {
        Some(&(a, b)) if ranges.len() == record.len() => Span::new(file, a, b),
        _ => whole,
    };
    Row {
        cells: record
            .iter()
            .enumerate()
            .map(|(i, t)| Cell {
                text: t.to_string(),
                span: span_of(i),
            })
            .collect(),
        span: whole,
    }
}

/// The byte ranges of the cells of the record starting at `start`, spaces trimmed: cells
/// end at a comma, the record at a line break, neither counting inside double quotes.
fn cell_ranges(text: &str, start: usize) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut out = vec![];
    let (mut cell, mut quoted, mut i) = (start, false, start);
    while i < bytes.len() {
        match bytes[i] {
            b'"' => quoted = !quoted,
            b',' if !quoted => {
                out.push(trimmed(text, cell, i));
                cell = i + 1;
            }
            b'\n' | b'\r' if !quoted => break,
            _ => {}
        }
        i += 1;
    }
    out.push(trimmed(text, cell, i));
    out
}

fn trimmed(text: &str, a: usize, b: usize) -> (usize, usize) {
    let s = &text[a..b];
    let lead = s.len() - s.trim_start().len();
    let trail = s.len() - s.trim_end().len();
    (a + lead, (b - trail).max(a + lead))
}

fn undecodable(file: FileId, text: &str, e: &csv::Error) -> Diagnostic {
    let at = e
        .position()
        .map_or(0, |p| p.byte() as usize)
        .min(text.len());
    Diagnostic::error(MALFORMED, format!("not a readable CSV file: {e}"))
        .at(Span::new(file, at, at), "here")
}

fn too_long(file: FileId, text: &str, rows: &[Row]) -> Diagnostic {
    let at = rows.last().map_or(0, |r| r.span.start);
    Diagnostic::error(
        MALFORMED,
        format!("the file has more than {MAX_ROWS} data rows"),
    )
    .at(
        Span::new(file, at, at.min(text.len())),
        "the first row beyond the limit",
    )
    .help("pool fewer runs, or average them before fitting")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Table, Vec<Diagnostic>> {
        Table::parse(0, text)
    }

    fn slice(text: &str, s: Span) -> &str {
        &text[s.start..s.end]
    }

    #[test]
    fn cells_carry_their_spans_past_comments_quotes_and_crlf() {
        let text = "# a comment\r\nsource, robots\r\n1,\"2.5\"\r\n\r\n  3 , 4\r\n";
        let t = parse(text).unwrap();
        assert_eq!(slice(text, t.header[1].span), "robots");
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.rows[0].cells[1].text, "2.5");
        assert_eq!(slice(text, t.rows[0].cells[1].span), "\"2.5\"");
        assert_eq!(slice(text, t.rows[1].cells[0].span), "3");
        assert_eq!(slice(text, t.rows[1].cells[1].span), "4");
    }

    #[test]
    fn a_row_of_the_wrong_width_is_named() {
        let text = "a,b\n1,2\n3\n";
        let e = parse(text).unwrap_err();
        assert_eq!(e.len(), 1);
        assert_eq!(e[0].message, "this row has 1 cells, the header 2");
        assert_eq!(slice(text, e[0].primary_span().unwrap()), "3");
    }

    #[test]
    fn a_missing_column_suggests_the_closest_name() {
        let t = parse("source,robots_on_trial\n").unwrap();
        let e = t.require(&["robots_on_trail"], "").unwrap_err();
        assert_eq!(e[0].labels[0].text, "did you mean `robots_on_trail`?");
        assert_eq!(e[0].primary_span(), Some(t.header[1].span));
    }

    #[test]
    fn an_empty_file_has_no_header() {
        let e = parse("# only a comment\n").unwrap_err();
        assert_eq!(e[0].message, "the file has no header row");
    }

    #[test]
    fn numbers_must_be_finite_decimals() {
        let t = parse("a\nNaN\n1 m\n2.5\n").unwrap();
        assert!(number(&t.rows[0].cells[0], "a").is_err());
        assert!(number(&t.rows[1].cells[0], "a").is_err());
        assert_eq!(number(&t.rows[2].cells[0], "a").unwrap(), 2.5);
    }
}
