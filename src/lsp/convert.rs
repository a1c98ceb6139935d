//! Between the server's byte offsets and paths and the protocol's positions (UTF-16 code
//! units, as LSP counts by default) and URIs. Embedded stdlib modules have no file: they are
//! written to a cache folder ([`stdlib_cache`]) so an editor can open them.

use lsp_types::{Position, Range, Uri};
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Line starts of one text, for offset <-> position.
pub struct LineIndex<'t> {
    text: &'t str,
    starts: Vec<usize>,
}

impl<'t> LineIndex<'t> {
    pub fn new(text: &'t str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { text, starts }
    }

    pub fn position(&self, offset: usize) -> Position {
        let offset = offset.min(self.text.len());
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let start = self.starts[line];
        let prefix = self.text.get(start..offset).unwrap_or("");
        Position::new(line as u32, prefix.encode_utf16().count() as u32)
    }

    pub fn range(&self, start: usize, end: usize) -> Range {
        Range::new(self.position(start), self.position(end))
    }

    /// The byte offset of a position (clamped to the line and the text).
    pub fn offset(&self, p: Position) -> usize {
        let Some(&start) = self.starts.get(p.line as usize) else {
            return self.text.len();
        };
        let line_end = self.text[start..]
            .find('\n')
            .map_or(self.text.len(), |e| start + e);
        let mut units = 0;
        for (i, c) in self.text[start..line_end].char_indices() {
            if units >= p.character as usize {
                return start + i;
            }
            units += c.len_utf16();
        }
        line_end
    }
}

const EMBEDDED_PREFIX: &str = "<swarmlang>/stdlib";

/// The folder embedded stdlib modules are written to for the editor:
/// `$XDG_CACHE_HOME/swarmlang/stdlib` (else `~/.cache/...`, else the temporary folder).
pub fn stdlib_cache() -> PathBuf {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
        .unwrap_or_else(std::env::temp_dir);
    base.join("swarmlang").join("stdlib")
}

/// Where the editor finds a loaded file: itself, or for an embedded module its copy in the
/// cache (written when missing or stale).
pub fn editor_path(path: &Path, text: &str) -> PathBuf {
    let Ok(rest) = path.strip_prefix(EMBEDDED_PREFIX) else {
        return path.to_path_buf();
    };
    let copy = stdlib_cache().join(rest);
    if std::fs::read_to_string(&copy).ok().as_deref() != Some(text) {
        if let Some(dir) = copy.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let _ = std::fs::write(&copy, text);
    }
    copy
}

pub fn path_to_uri(path: &Path) -> Uri {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut s = String::from("file://");
    for b in absolute.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    Uri::from_str(&s).unwrap_or_else(|_| Uri::from_str("file:///").expect("a valid URI"))
}

/// The file a URI names; a URI of another scheme (an unsaved buffer) gets a name in the
/// working folder, so its relative imports resolve from there.
pub fn uri_to_path(uri: &Uri) -> PathBuf {
    let s = uri.as_str();
    match s.strip_prefix("file://") {
        Some(rest) => PathBuf::from(percent_decode(rest)),
        None => PathBuf::from("untitled.swarm"),
    }
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok());
        match (bytes[i], hex.and_then(|h| u8::from_str_radix(h, 16).ok())) {
            (b'%', Some(v)) => {
                out.push(v);
                i += 3;
            }
            (b, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_count_utf16_units() {
        let text = "ab\né x\n";
        let idx = LineIndex::new(text);
        assert_eq!(idx.position(0), Position::new(0, 0));
        let x = text.find('x').unwrap();
        assert_eq!(idx.position(x), Position::new(1, 2));
        assert_eq!(idx.offset(Position::new(1, 2)), x);
        assert_eq!(idx.offset(Position::new(9, 0)), text.len());
    }

    #[test]
    fn uris_round_trip_with_spaces() {
        let p = Path::new("/tmp/a dir/x.swarm");
        let uri = path_to_uri(p);
        assert_eq!(uri.as_str(), "file:///tmp/a%20dir/x.swarm");
        assert_eq!(uri_to_path(&uri), p);
    }
}
