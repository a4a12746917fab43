//! `vib lsp`: the Language Server Protocol over stdin/stdout (spec §4.2),
//! on `lsp-server` (the transport and message types of rust-analyzer) and
//! `lsp-types`. This file is the protocol: the handshake and the position
//! encoding agreed in it, the open documents, the message loop, and one
//! arm per request; the language features themselves are [`crate::lsp`].
//! Diagnostics are published on open and on every change; the document is
//! synchronised whole (`TextDocumentSyncKind::FULL`).

use std::collections::HashMap;
use std::panic::{AssertUnwindSafe, catch_unwind};

use lsp_server::{Connection, ErrorCode, Message, Notification, ProtocolError, Request, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Notification as _,
    PublishDiagnostics,
};
use lsp_types::request::{
    Completion, DocumentSymbolRequest, Formatting, GotoDefinition, HoverRequest, References,
    Request as _,
};
use lsp_types::{
    CompletionOptions, CompletionParams, CompletionResponse, DidChangeTextDocumentParams,
    DidCloseTextDocumentParams, DidOpenTextDocumentParams, DocumentFormattingParams,
    DocumentSymbolParams, DocumentSymbolResponse, GotoDefinitionParams, GotoDefinitionResponse,
    HoverParams, HoverProviderCapability, OneOf, PositionEncodingKind, PublishDiagnosticsParams,
    ReferenceParams, ServerCapabilities, TextDocumentSyncCapability, TextDocumentSyncKind, Uri,
};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Value, json};

use super::{CliError, CommandOutput};
use crate::lsp::{Analysis, Encoding, diagnostics, formatting};

/// Runs the server on stdin/stdout until the client says exit (or closes).
pub fn run_lsp() -> Result<CommandOutput, CliError> {
    let (connection, io_threads) = Connection::stdio();
    let served = serve(&connection);
    drop(connection);
    let shut_down = served.map_err(|e| CliError::Failed(format!("lsp: {e}")))?;
    io_threads
        .join()
        .map_err(|e| CliError::Failed(format!("lsp: {e}")))?;
    if shut_down {
        Ok(CommandOutput::default())
    } else {
        // The protocol's rule: exit without shutdown is status 1.
        Err(CliError::Failed(
            "lsp: the client left without a shutdown request".to_string(),
        ))
    }
}

/// The position encoding the client offers: UTF-8 when it offers it (the
/// standard `general.positionEncodings`, or clangd's `offsetEncoding`
/// that older clients such as Neovim 0.7 send), else UTF-16. The second
/// value says whether it was agreed through `offsetEncoding`.
fn negotiate(params: &Value) -> (Encoding, bool) {
    let capabilities = &params["capabilities"];
    let offers = |list: &Value| {
        list.as_array()
            .is_some_and(|l| l.iter().any(|e| e.as_str() == Some("utf-8")))
    };
    if offers(&capabilities["general"]["positionEncodings"]) {
        (Encoding::Utf8, false)
    } else if offers(&capabilities["offsetEncoding"]) {
        (Encoding::Utf8, true)
    } else {
        (Encoding::Utf16, false)
    }
}

fn capabilities(encoding: Encoding) -> ServerCapabilities {
    ServerCapabilities {
        position_encoding: Some(match encoding {
            Encoding::Utf8 => PositionEncodingKind::UTF8,
            Encoding::Utf16 => PositionEncodingKind::UTF16,
        }),
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec![" ".to_string(), "*".to_string(), "/".to_string()]),
            ..CompletionOptions::default()
        }),
        document_symbol_provider: Some(OneOf::Left(true)),
        document_formatting_provider: Some(OneOf::Left(true)),
        ..ServerCapabilities::default()
    }
}

/// Serves one client on `connection`: the handshake, then messages until
/// `exit` or until the client goes away. True when the client asked for a
/// shutdown first (a client that leaves after it, without `exit`, is fine).
pub fn serve(connection: &Connection) -> Result<bool, ProtocolError> {
    let (id, params) = connection.initialize_start()?;
    let (encoding, through_offset_encoding) = negotiate(&params);
    let mut result = json!({
        "capabilities": capabilities(encoding),
        "serverInfo": {"name": "vib", "version": env!("CARGO_PKG_VERSION")},
    });
    if through_offset_encoding {
        result["offsetEncoding"] = json!("utf-8");
    }
    connection.initialize_finish(id, result)?;
    let mut server = Server {
        connection,
        encoding,
        documents: HashMap::new(),
    };
    let mut shut_down = false;
    for message in &connection.receiver {
        match message {
            Message::Request(request) => {
                let id = request.id.clone();
                if request.method == "shutdown" {
                    shut_down = true;
                    server.send(Message::Response(Response::new_ok(id, ())));
                    continue;
                }
                if shut_down {
                    server.send(Message::Response(Response::new_err(
                        id,
                        ErrorCode::InvalidRequest as i32,
                        "the server is shutting down".to_string(),
                    )));
                    continue;
                }
                let response = catch_unwind(AssertUnwindSafe(|| server.request(request)))
                    .unwrap_or_else(|_| {
                        Response::new_err(
                            id,
                            ErrorCode::InternalError as i32,
                            "internal error in vib lsp".to_string(),
                        )
                    });
                server.send(Message::Response(response));
            }
            Message::Notification(notification) => {
                if notification.method == "exit" {
                    return Ok(shut_down);
                }
                // A panic here loses this notification only, never the server.
                let _ = catch_unwind(AssertUnwindSafe(|| server.notification(notification)));
            }
            Message::Response(_) => {}
        }
    }
    Ok(shut_down)
}

/// The server's state: the open documents by URI.
struct Server<'c> {
    connection: &'c Connection,
    encoding: Encoding,
    documents: HashMap<String, (Uri, String)>,
}

/// The params of a request; the error says why they do not fit.
fn params<P: DeserializeOwned>(request: &Request) -> Result<P, String> {
    serde_json::from_value(request.params.clone())
        .map_err(|e| format!("invalid params of {}: {e}", request.method))
}

fn ok(request: &Request, result: impl Serialize) -> Response {
    Response::new_ok(request.id.clone(), result)
}

impl Server<'_> {
    fn send(&self, message: Message) {
        // The client went away: the loop ends when its channel closes.
        let _ = self.connection.sender.send(message);
    }

    fn text(&self, uri: &Uri) -> Option<&str> {
        self.documents
            .get(uri.as_str())
            .map(|(_, text)| text.as_str())
    }

    /// The answer to a request (an error response for bad params or an
    /// unknown method; `null` for a document that is not open).
    fn request(&mut self, request: Request) -> Response {
        self.answer(&request).unwrap_or_else(|message| {
            Response::new_err(request.id.clone(), ErrorCode::InvalidParams as i32, message)
        })
    }

    /// The answer, or why the params do not fit.
    fn answer(&self, request: &Request) -> Result<Response, String> {
        let encoding = self.encoding;
        Ok(match request.method.as_str() {
            HoverRequest::METHOD => {
                let p: HoverParams = params(request)?;
                let at = p.text_document_position_params;
                let hover = self
                    .text(&at.text_document.uri)
                    .and_then(|text| Analysis::new(text, encoding).hover(at.position));
                ok(request, hover)
            }
            GotoDefinition::METHOD => {
                let p: GotoDefinitionParams = params(request)?;
                let at = p.text_document_position_params;
                let uri = at.text_document.uri;
                let location = self
                    .text(&uri)
                    .and_then(|text| Analysis::new(text, encoding).definition(&uri, at.position));
                ok(request, location.map(GotoDefinitionResponse::Scalar))
            }
            References::METHOD => {
                let p: ReferenceParams = params(request)?;
                let at = p.text_document_position;
                let uri = at.text_document.uri;
                let locations = self.text(&uri).map(|text| {
                    Analysis::new(text, encoding).references(
                        &uri,
                        at.position,
                        p.context.include_declaration,
                    )
                });
                ok(request, locations)
            }
            Completion::METHOD => {
                let p: CompletionParams = params(request)?;
                let at = p.text_document_position;
                let items = self
                    .text(&at.text_document.uri)
                    .map(|text| Analysis::new(text, encoding).completion(at.position));
                ok(request, items.map(CompletionResponse::Array))
            }
            DocumentSymbolRequest::METHOD => {
                let p: DocumentSymbolParams = params(request)?;
                let symbols = self
                    .text(&p.text_document.uri)
                    .map(|text| Analysis::new(text, encoding).symbols());
                ok(request, symbols.map(DocumentSymbolResponse::Nested))
            }
            Formatting::METHOD => {
                let p: DocumentFormattingParams = params(request)?;
                let edits = self
                    .text(&p.text_document.uri)
                    .and_then(|text| formatting(text, encoding));
                ok(request, edits)
            }
            method => Response::new_err(
                request.id.clone(),
                ErrorCode::MethodNotFound as i32,
                format!("vib lsp does not answer {method}"),
            ),
        })
    }

    fn notification(&mut self, notification: Notification) {
        let decode = |n: &Notification| n.params.clone();
        match notification.method.as_str() {
            DidOpenTextDocument::METHOD => {
                if let Ok(p) =
                    serde_json::from_value::<DidOpenTextDocumentParams>(decode(&notification))
                {
                    let document = p.text_document;
                    self.open(document.uri, document.text, Some(document.version));
                }
            }
            DidChangeTextDocument::METHOD => {
                if let Ok(p) =
                    serde_json::from_value::<DidChangeTextDocumentParams>(decode(&notification))
                {
                    // Full synchronisation: the last change holds the whole text.
                    if let Some(change) = p.content_changes.into_iter().last() {
                        self.open(
                            p.text_document.uri,
                            change.text,
                            Some(p.text_document.version),
                        );
                    }
                }
            }
            DidCloseTextDocument::METHOD => {
                if let Ok(p) =
                    serde_json::from_value::<DidCloseTextDocumentParams>(decode(&notification))
                {
                    let uri = p.text_document.uri;
                    self.documents.remove(uri.as_str());
                    self.publish(uri, Vec::new(), None);
                }
            }
            _ => {}
        }
    }

    /// Stores the document's text and publishes its diagnostics.
    fn open(&mut self, uri: Uri, text: String, version: Option<i32>) {
        let found = diagnostics(&uri, &text, self.encoding);
        self.documents
            .insert(uri.as_str().to_string(), (uri.clone(), text));
        self.publish(uri, found, version);
    }

    fn publish(&self, uri: Uri, diagnostics: Vec<lsp_types::Diagnostic>, version: Option<i32>) {
        let params = PublishDiagnosticsParams {
            uri,
            diagnostics,
            version,
        };
        self.send(Message::Notification(Notification::new(
            PublishDiagnostics::METHOD.to_string(),
            params,
        )));
    }
}
