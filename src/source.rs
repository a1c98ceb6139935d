//! Loaded source files. Spans index into this map; diagnostics read file names and text here.
//! Foundation: may import `span`.

use crate::span::{FileId, Span};
use std::path::PathBuf;

#[derive(Clone, Debug)]
pub struct SourceFile {
    /// The name shown to users (the path as given, or `stdlib/...`).
    pub name: String,
    pub path: PathBuf,
    pub text: String,
}

#[derive(Clone, Debug, Default)]
pub struct SourceMap {
    files: Vec<SourceFile>,
}

impl SourceMap {
    pub fn add(&mut self, name: String, path: PathBuf, text: String) -> FileId {
        self.files.push(SourceFile { name, path, text });
        self.files.len() - 1
    }

    pub fn file(&self, id: FileId) -> &SourceFile {
        &self.files[id]
    }

    pub fn files(&self) -> &[SourceFile] {
        &self.files
    }

    /// The text a span covers.
    pub fn slice(&self, span: Span) -> &str {
        &self.files[span.file].text[span.start..span.end]
    }

    /// One-based line number of a span's start.
    pub fn line_of(&self, span: Span) -> usize {
        let text = &self.files[span.file].text;
        text[..span.start.min(text.len())].matches('\n').count() + 1
    }
}
