//! `swarm lsp`: a Language Server Protocol server over stdio (on `lsp-server` and
//! `lsp-types`, as rust-analyzer). Each open document is analysed as `swarm lint` would
//! (`lsp/analysis.rs`) on open and on every change, and its diagnostics published; hover,
//! definition, references, completion, document symbols and formatting (through
//! [`crate::fmt`]) read that analysis. A request that fails, even by a panic, gets an error
//! response: the server keeps running.
//! Top layer: may import everything below `cli`.

mod analysis;
mod complete;
mod convert;
mod docs;
mod hover;
mod outline;
mod symbols;

use analysis::Analysis;
use convert::{LineIndex, editor_path, path_to_uri, uri_to_path};
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types::notification::Notification as _;
use lsp_types::request::Request as _;
use lsp_types::*;
use serde_json::Value;
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};

pub use convert::stdlib_cache;

type Error = Box<dyn std::error::Error + Send + Sync>;

/// Serve on standard input and output until the client says `exit`.
pub fn serve_stdio() -> Result<(), Error> {
    let (connection, io) = Connection::stdio();
    serve(&connection)?;
    drop(connection);
    io.join()?;
    Ok(())
}

fn capabilities() -> ServerCapabilities {
    ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec!["/".into()]),
            ..CompletionOptions::default()
        }),
        document_symbol_provider: Some(OneOf::Left(true)),
        document_formatting_provider: Some(OneOf::Left(true)),
        ..ServerCapabilities::default()
    }
}

/// Serve one connection: initialize, then requests and notifications until shutdown.
pub fn serve(connection: &Connection) -> Result<(), Error> {
    connection.initialize(serde_json::to_value(capabilities())?)?;
    let mut server = Server::default();
    loop {
        // Lint only when no edit is waiting: the document would change again anyway.
        if connection.receiver.is_empty()
            && let Some(out) = server.lint_one()
        {
            connection.sender.send(Message::Notification(out))?;
            continue;
        }
        let Ok(message) = connection.receiver.recv() else {
            break;
        };
        match message {
            Message::Request(req) => {
                if connection.handle_shutdown(&req)? {
                    return Ok(());
                }
                connection
                    .sender
                    .send(Message::Response(server.request(req)))?;
            }
            Message::Notification(n) => {
                for out in server.notification(n) {
                    connection.sender.send(Message::Notification(out))?;
                }
            }
            Message::Response(_) => {}
        }
    }
    Ok(())
}

struct Document {
    uri: Uri,
    text: String,
    analysis: Analysis,
    /// The last analysis whose text parsed, while the current one does not (mid-edit):
    /// completion offers its names.
    parsed: Option<Analysis>,
}

impl Document {
    fn parses(a: &Analysis) -> bool {
        a.trees.first().is_some_and(|t| t.is_some())
    }

    /// The analysis to take names from.
    fn names(&self) -> &Analysis {
        match &self.parsed {
            Some(p) if !Self::parses(&self.analysis) => p,
            _ => &self.analysis,
        }
    }
}

#[derive(Default)]
struct Server {
    documents: BTreeMap<String, Document>,
}

impl Server {
    fn request(&mut self, req: Request) -> Response {
        let id = req.id.clone();
        match catch_unwind(AssertUnwindSafe(|| self.dispatch(req))) {
            Ok(Ok(value)) => Response::new_ok(id, value),
            Ok(Err((code, message))) => Response::new_err(id, code as i32, message),
            Err(_) => Response::new_err(
                id,
                ErrorCode::InternalError as i32,
                "internal error (please report it)".into(),
            ),
        }
    }

    fn dispatch(&mut self, req: Request) -> Result<Value, (ErrorCode, String)> {
        let params = req.params;
        match req.method.as_str() {
            request::HoverRequest::METHOD => {
                let p: HoverParams = parse(params)?;
                reply(self.hover(&p.text_document_position_params))
            }
            request::GotoDefinition::METHOD => {
                let p: GotoDefinitionParams = parse(params)?;
                reply(self.definition(&p.text_document_position_params))
            }
            request::References::METHOD => {
                let p: ReferenceParams = parse(params)?;
                reply(self.references(&p.text_document_position))
            }
            request::Completion::METHOD => {
                let p: CompletionParams = parse(params)?;
                reply(self.completion(&p.text_document_position))
            }
            request::DocumentSymbolRequest::METHOD => {
                let p: DocumentSymbolParams = parse(params)?;
                reply(self.symbols(&p.text_document.uri))
            }
            request::Formatting::METHOD => {
                let p: DocumentFormattingParams = parse(params)?;
                reply(self.formatting(&p.text_document.uri))
            }
            other => Err((ErrorCode::MethodNotFound, format!("unknown method {other}"))),
        }
    }

    fn notification(&mut self, n: Notification) -> Vec<Notification> {
        let run = catch_unwind(AssertUnwindSafe(|| self.notify(n)));
        run.unwrap_or_default()
    }

    fn notify(&mut self, n: Notification) -> Vec<Notification> {
        match n.method.as_str() {
            notification::DidOpenTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<DidOpenTextDocumentParams>(n.params) else {
                    return vec![];
                };
                self.update(p.text_document.uri, p.text_document.text)
            }
            notification::DidChangeTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<DidChangeTextDocumentParams>(n.params) else {
                    return vec![];
                };
                match p.content_changes.into_iter().last() {
                    Some(change) => self.update(p.text_document.uri, change.text),
                    None => vec![],
                }
            }
            notification::DidCloseTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<DidCloseTextDocumentParams>(n.params) else {
                    return vec![];
                };
                self.documents.remove(p.text_document.uri.as_str());
                vec![publish(p.text_document.uri, vec![])]
            }
            _ => vec![],
        }
    }

    /// Lint one document whose diagnostics are only the checker's; its new diagnostics.
    fn lint_one(&mut self) -> Option<Notification> {
        let doc = self.documents.values_mut().find(|d| !d.analysis.linted)?;
        doc.analysis.lint();
        Some(publish(
            doc.uri.clone(),
            lsp_diagnostics(&doc.analysis, &doc.uri),
        ))
    }

    /// Analyse a document's new text and publish its diagnostics.
    fn update(&mut self, uri: Uri, text: String) -> Vec<Notification> {
        let analysis = analysis::analyse(&uri_to_path(&uri), &text);
        let diagnostics = lsp_diagnostics(&analysis, &uri);
        let old = self.documents.remove(uri.as_str());
        let parsed = match old {
            _ if Document::parses(&analysis) => None,
            Some(old) if Document::parses(&old.analysis) => Some(old.analysis),
            Some(old) => old.parsed,
            None => None,
        };
        let doc = Document {
            uri: uri.clone(),
            text,
            analysis,
            parsed,
        };
        self.documents.insert(uri.as_str().to_string(), doc);
        vec![publish(uri, diagnostics)]
    }

    fn document(&self, uri: &Uri) -> Result<&Document, (ErrorCode, String)> {
        self.documents.get(uri.as_str()).ok_or((
            ErrorCode::InvalidParams,
            format!("document {} is not open", uri.as_str()),
        ))
    }

    fn at(
        &self,
        p: &TextDocumentPositionParams,
    ) -> Result<(&Document, usize), (ErrorCode, String)> {
        let doc = self.document(&p.text_document.uri)?;
        Ok((doc, LineIndex::new(&doc.text).offset(p.position)))
    }

    fn hover(&self, p: &TextDocumentPositionParams) -> Result<Option<Hover>, (ErrorCode, String)> {
        let (doc, offset) = self.at(p)?;
        let index = LineIndex::new(&doc.text);
        Ok(
            hover::hover(&doc.analysis, 0, offset).map(|(md, s, e)| Hover {
                contents: HoverContents::Markup(MarkupContent {
                    kind: MarkupKind::Markdown,
                    value: md,
                }),
                range: Some(index.range(s, e)),
            }),
        )
    }

    fn definition(
        &self,
        p: &TextDocumentPositionParams,
    ) -> Result<Option<GotoDefinitionResponse>, (ErrorCode, String)> {
        let (doc, offset) = self.at(p)?;
        let a = &doc.analysis;
        let uri = &p.text_document.uri;
        if let Some(file) = imported_module_at(a, offset) {
            let loc = location(a, uri, file, 0, 0);
            return Ok(Some(GotoDefinitionResponse::Scalar(loc)));
        }
        let Some(path) = symbols::ident_at(a, 0, offset) else {
            return Ok(None);
        };
        let defs = symbols::definitions(a);
        Ok(symbols::resolve(a, &defs, 0, &path).map(|target| {
            let (file, s, e) = match target {
                symbols::Target::Global(d) => (d.file, d.start, d.end),
                symbols::Target::Local(f, s, e) => (f, s, e),
            };
            GotoDefinitionResponse::Scalar(location(a, uri, file, s, e))
        }))
    }

    fn references(
        &self,
        p: &TextDocumentPositionParams,
    ) -> Result<Option<Vec<Location>>, (ErrorCode, String)> {
        let (doc, offset) = self.at(p)?;
        let a = &doc.analysis;
        let Some(path) = symbols::ident_at(a, 0, offset) else {
            return Ok(None);
        };
        let defs = symbols::definitions(a);
        let Some(target) = symbols::resolve(a, &defs, 0, &path) else {
            return Ok(None);
        };
        let uri = &p.text_document.uri;
        let refs = symbols::references(a, &target);
        Ok(Some(
            refs.into_iter()
                .map(|(f, s, e)| location(a, uri, f, s, e))
                .collect(),
        ))
    }

    fn completion(
        &self,
        p: &TextDocumentPositionParams,
    ) -> Result<Option<CompletionResponse>, (ErrorCode, String)> {
        let (doc, offset) = self.at(p)?;
        let items = complete::complete(&doc.analysis, doc.names(), offset);
        Ok(Some(CompletionResponse::Array(items)))
    }

    fn symbols(&self, uri: &Uri) -> Result<Option<DocumentSymbolResponse>, (ErrorCode, String)> {
        let doc = self.document(uri)?;
        Ok(Some(DocumentSymbolResponse::Nested(outline::outline(
            &doc.analysis,
        ))))
    }

    fn formatting(&self, uri: &Uri) -> Result<Option<Vec<TextEdit>>, (ErrorCode, String)> {
        let doc = self.document(uri)?;
        let Ok(formatted) = crate::fmt::format(&doc.text) else {
            return Ok(None);
        };
        if formatted == doc.text {
            return Ok(Some(vec![]));
        }
        let index = LineIndex::new(&doc.text);
        let whole = index.range(0, doc.text.len());
        Ok(Some(vec![TextEdit::new(whole, formatted)]))
    }
}

fn parse<T: serde::de::DeserializeOwned>(params: Value) -> Result<T, (ErrorCode, String)> {
    serde_json::from_value(params).map_err(|e| (ErrorCode::InvalidParams, e.to_string()))
}

fn reply<T: serde::Serialize>(
    r: Result<T, (ErrorCode, String)>,
) -> Result<Value, (ErrorCode, String)> {
    let value = r?;
    serde_json::to_value(value).map_err(|e| (ErrorCode::InternalError, e.to_string()))
}

fn publish(uri: Uri, diagnostics: Vec<lsp_types::Diagnostic>) -> Notification {
    let params = PublishDiagnosticsParams {
        uri,
        diagnostics,
        version: None,
    };
    Notification::new(notification::PublishDiagnostics::METHOD.into(), params)
}

/// The module an `import` path at `offset` of the document brings in.
fn imported_module_at(a: &Analysis, offset: usize) -> Option<usize> {
    let tree = a.trees.first()?.as_ref()?;
    let node = *tree.path_at(offset).last()?;
    if node.rule != "module_path" {
        return None;
    }
    (0..a.imported_at.len())
        .find(|&f| a.imported_at[f].is_some_and(|s| s.file == 0 && s.start == node.start))
}

/// A range of a loaded file as a protocol location (the document keeps its own URI).
fn location(a: &Analysis, document: &Uri, file: usize, start: usize, end: usize) -> Location {
    let source = a.sources.file(file);
    let uri = if file == 0 {
        document.clone()
    } else {
        path_to_uri(&editor_path(&source.path, &source.text))
    };
    Location::new(uri, LineIndex::new(&source.text).range(start, end))
}

/// The analysis's diagnostics as the protocol's: the same code, message, help and labels
/// (as related locations). A diagnostic inside an imported module is shown on the import.
fn lsp_diagnostics(a: &Analysis, uri: &Uri) -> Vec<lsp_types::Diagnostic> {
    let root = LineIndex::new(a.text(0));
    a.diagnostics
        .iter()
        .map(|d| {
            let primary = d.labels.first().map(|l| l.span);
            let (range, prefix) = match primary {
                Some(s) if s.file == 0 => (root.range(s.start, s.end), String::new()),
                Some(s) => match a.import_in_root(s.file) {
                    Some(imp) => (
                        root.range(imp.start, imp.end),
                        format!("in `{}`: ", a.sources.file(s.file).name),
                    ),
                    None => (Range::default(), String::new()),
                },
                None => (Range::default(), String::new()),
            };
            let mut message = format!("{prefix}{}", d.message);
            if let Some(help) = d.shown_help() {
                message.push_str(&format!("\nhelp: {help}"));
            }
            let related = d
                .labels
                .iter()
                .map(|l| DiagnosticRelatedInformation {
                    location: location(a, uri, l.span.file, l.span.start, l.span.end),
                    message: l.text.clone(),
                })
                .collect();
            lsp_types::Diagnostic {
                range,
                severity: Some(match d.severity {
                    crate::codes::Severity::Error => DiagnosticSeverity::ERROR,
                    crate::codes::Severity::Warning => DiagnosticSeverity::WARNING,
                }),
                code: Some(NumberOrString::String(d.code.to_string())),
                source: Some("swarm".into()),
                message,
                related_information: Some(related),
                ..lsp_types::Diagnostic::default()
            }
        })
        .collect()
}
