//! `vib lsp` spoken to as a client would: the binary spawned, framed
//! JSON-RPC messages written to its stdin, its answers read from stdout
//! (every read bounded by a timeout, so a server that misbehaves fails the
//! test instead of hanging it). One test per request, and the diagnostics
//! compared with `vib check`'s.

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

use serde_json::{Value, json};

use crate::common::{example, example_source, vib};

/// Longest wait for one message.
const TIMEOUT: Duration = Duration::from_secs(20);

struct Client {
    child: Child,
    stdin: ChildStdin,
    messages: Receiver<Value>,
    next_id: i64,
    /// Notifications read while waiting for a response.
    notifications: Vec<Value>,
}

fn read_message(reader: &mut impl BufRead) -> Option<Value> {
    let mut length = None;
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(value) = line.strip_prefix("Content-Length: ") {
            length = value.parse::<usize>().ok();
        }
    }
    let mut body = vec![0; length?];
    reader.read_exact(&mut body).ok()?;
    serde_json::from_slice(&body).ok()
}

impl Client {
    /// Spawns `vib lsp` and does the handshake with these client capabilities.
    fn start(capabilities: Value) -> (Client, Value) {
        let binary = vib().get_program().to_owned();
        let mut child = Command::new(binary)
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start vib lsp: {e}"));
        let stdin = child.stdin.take().unwrap_or_else(|| panic!("no stdin"));
        let stdout = child.stdout.take().unwrap_or_else(|| panic!("no stdout"));
        let (sender, messages) = channel();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(stdout);
            while let Some(message) = read_message(&mut reader) {
                if sender.send(message).is_err() {
                    break;
                }
            }
        });
        let mut client = Client {
            child,
            stdin,
            messages,
            next_id: 1,
            notifications: Vec::new(),
        };
        let result = client.request(
            "initialize",
            json!({"processId": null, "rootUri": null, "capabilities": capabilities}),
        );
        client.notify("initialized", json!({}));
        (client, result)
    }

    fn send(&mut self, message: &Value) {
        let body = message.to_string();
        let framed = format!("Content-Length: {}\r\n\r\n{body}", body.len());
        self.stdin
            .write_all(framed.as_bytes())
            .and_then(|()| self.stdin.flush())
            .unwrap_or_else(|e| panic!("cannot write to vib lsp: {e}"));
    }

    fn next(&mut self) -> Value {
        self.messages
            .recv_timeout(TIMEOUT)
            .unwrap_or_else(|e| panic!("no message from vib lsp within {TIMEOUT:?}: {e}"))
    }

    /// The whole response (`result` or `error`) to a request.
    fn call(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(&json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        loop {
            let message = self.next();
            if message.get("id") == Some(&json!(id)) {
                return message;
            }
            self.notifications.push(message);
        }
    }

    fn request(&mut self, method: &str, params: Value) -> Value {
        let response = self.call(method, params);
        assert!(response.get("error").is_none(), "{method}: {response}");
        response["result"].clone()
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(&json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    /// The next notification of `method` (one read earlier first).
    fn notification(&mut self, method: &str) -> Value {
        if let Some(i) = self
            .notifications
            .iter()
            .position(|n| n["method"] == method)
        {
            return self.notifications.remove(i)["params"].clone();
        }
        loop {
            let message = self.next();
            if message["method"] == method {
                return message["params"].clone();
            }
        }
    }

    fn open(&mut self, uri: &str, text: &str) -> Value {
        self.notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "vib", "version": 1, "text": text}}),
        );
        self.notification("textDocument/publishDiagnostics")
    }

    fn at(&mut self, method: &str, uri: &str, line: u32, character: u32) -> Value {
        let mut params = json!({"textDocument": {"uri": uri},
                                "position": {"line": line, "character": character}});
        if method == "textDocument/references" {
            params["context"] = json!({"includeDeclaration": true});
        }
        self.request(method, params)
    }

    /// Shutdown and exit; the server must end with status 0.
    fn stop(mut self) {
        let result = self.call("shutdown", Value::Null);
        assert_eq!(result["result"], Value::Null, "{result}");
        self.notify("exit", Value::Null);
        for _ in 0..200 {
            if let Ok(Some(status)) = self.child.try_wait() {
                assert!(status.success(), "vib lsp exited with {status}");
                return;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.child.kill();
        panic!("vib lsp did not exit after shutdown and exit");
    }
}

impl Drop for Client {
    fn drop(&mut self) {
        // A failed test must not leave the server running.
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

const URI: &str = "file:///tmp/model.vib";

fn hover_text(hover: &Value) -> String {
    hover["contents"]["value"]
        .as_str()
        .unwrap_or("")
        .to_string()
}

/// `FILE:LINE:COL: SEVERITY: MESSAGE` lines of `vib check FILE`.
fn check_lines(path: &std::path::Path) -> Vec<(u64, u64, String, String)> {
    let output = vib()
        .arg("check")
        .arg(path)
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    let prefix = format!("{}:", path.display());
    stderr
        .lines()
        .filter_map(|line| {
            let rest = line.strip_prefix(&prefix)?;
            let mut parts = rest.splitn(4, ':');
            let line_number = parts.next()?.parse().ok()?;
            let column = parts.next()?.parse().ok()?;
            let severity = parts.next()?.trim().to_string();
            let message = parts.next()?.trim().to_string();
            Some((line_number, column, severity, message))
        })
        .collect()
}

#[test]
fn initialize_agrees_on_the_position_encoding() {
    let (client, result) = Client::start(json!({}));
    let capabilities = &result["capabilities"];
    assert_eq!(capabilities["positionEncoding"], "utf-16");
    assert_eq!(capabilities["textDocumentSync"], 1);
    for provider in [
        "hoverProvider",
        "definitionProvider",
        "referencesProvider",
        "documentSymbolProvider",
        "documentFormattingProvider",
    ] {
        assert_eq!(capabilities[provider], true, "{provider}");
    }
    assert!(capabilities["completionProvider"].is_object());
    assert_eq!(result["serverInfo"]["name"], "vib");
    client.stop();
    let (client, result) =
        Client::start(json!({"general": {"positionEncodings": ["utf-8", "utf-16"]}}));
    assert_eq!(result["capabilities"]["positionEncoding"], "utf-8");
    client.stop();
    // Neovim 0.7 offers UTF-8 through clangd's extension.
    let (client, result) = Client::start(json!({"offsetEncoding": ["utf-8", "utf-16"]}));
    assert_eq!(result["offsetEncoding"], "utf-8");
    client.stop();
}

#[test]
fn diagnostics_are_those_of_vib_check() {
    let (mut client, _) = Client::start(json!({}));
    for name in [
        "errors/semantics/several_errors.vib",
        "errors/names/unicode_typo.vib",
        "errors/syntax/two_errors.vib",
        "errors/units/add_mismatch.vib",
    ] {
        let path = example(name);
        let uri = format!("file://{}", path.display());
        let published = client.open(&uri, &example_source(name));
        assert_eq!(published["uri"], uri.as_str());
        let expected = check_lines(&path);
        let diagnostics = published["diagnostics"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        assert!(!expected.is_empty(), "{name}");
        assert_eq!(diagnostics.len(), expected.len(), "{name}: {published}");
        for (diagnostic, (line, column, severity, message)) in diagnostics.iter().zip(&expected) {
            // These files have no character outside the BMP before an error,
            // so UTF-16 units are vib check's characters.
            assert_eq!(
                diagnostic["range"]["start"]["line"],
                json!(line - 1),
                "{name}"
            );
            assert_eq!(
                diagnostic["range"]["start"]["character"],
                json!(column - 1),
                "{name}"
            );
            assert_eq!(diagnostic["message"], message.as_str(), "{name}");
            assert_eq!(severity, "error");
            assert_eq!(diagnostic["severity"], 1);
            assert_eq!(diagnostic["source"], "vib");
            assert!(
                diagnostic["code"].as_str().is_some_and(|c| !c.is_empty()),
                "{diagnostic}"
            );
        }
    }
    // The hint and "first declared" are related information.
    let published = client.open(URI, &example_source("errors/semantics/several_errors.vib"));
    let first = &published["diagnostics"][0];
    let related = first["relatedInformation"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    assert_eq!(related.len(), 1, "{first}");
    assert_eq!(related[0]["message"], "first declared");
    assert_eq!(
        related[0]["location"]["range"]["start"],
        json!({"line": 2, "character": 6})
    );
    let typo = client.open(URI, &example_source("errors/names/unicode_typo.vib"));
    assert_eq!(
        typo["diagnostics"][0]["relatedInformation"][0]["message"],
        "hint: declare it first: `param θ2 = …` (or `let θ2 = …`)"
    );
    client.stop();
}

#[test]
fn diagnostics_follow_changes_and_count_utf16_or_bytes() {
    let text = "param m = 1 kg*m^2\ncoord θ rad\nkinetic 1/2*m*θ'^2 + qq\n";
    let (mut client, _) = Client::start(json!({}));
    let published = client.open(URI, text);
    let start = &published["diagnostics"][0]["range"]["start"];
    assert_eq!(start, &json!({"line": 2, "character": 21}), "{published}");
    assert_eq!(published["diagnostics"][0]["range"]["end"]["character"], 23);
    // A change that fixes it clears the diagnostics; a warning is a warning.
    client.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": URI, "version": 2},
               "contentChanges": [{"text": "param m = 1 kg*m^2\ncoord θ rad\nkinetic 1/2*m*θ'^2\ninit θ = 30\n"}]}),
    );
    let published = client.notification("textDocument/publishDiagnostics");
    assert_eq!(published["version"], 2);
    let warning = &published["diagnostics"][0];
    assert_eq!(warning["severity"], 2, "{published}");
    assert!(
        warning["message"]
            .as_str()
            .is_some_and(|m| m.contains("rad")),
        "{warning}"
    );
    client.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": URI, "version": 3},
               "contentChanges": [{"text": "param m = 1 kg*m^2\ncoord θ rad\nkinetic 1/2*m*θ'^2\n"}]}),
    );
    let published = client.notification("textDocument/publishDiagnostics");
    assert_eq!(published["diagnostics"], json!([]));
    client.notify(
        "textDocument/didClose",
        json!({"textDocument": {"uri": URI}}),
    );
    assert_eq!(
        client.notification("textDocument/publishDiagnostics")["diagnostics"],
        json!([])
    );
    client.stop();
    // In bytes, θ is two.
    let (mut client, _) = Client::start(json!({"general": {"positionEncodings": ["utf-8"]}}));
    let published = client.open(URI, text);
    assert_eq!(
        published["diagnostics"][0]["range"]["start"]["character"],
        22
    );
    let hover = client.at("textDocument/hover", URI, 2, 16);
    assert!(
        hover_text(&hover).contains("velocity of coordinate `θ`"),
        "{hover}"
    );
    client.stop();
}

const MODEL: &str = "model \"Bolt\"
param m = 49.2 g
param k = 857.8 N/m
let c_cr = 2*sqrt(k*m)
coord x mm in [-100, 100]
let y = 2*x
kinetic 1/2*m*x'^2
potential 1/2*k*x^2 + 0*y
init x = 10 mm
";

#[test]
fn hover_tells_kind_unit_dimension_and_value() {
    let (mut client, _) = Client::start(json!({}));
    client.open(URI, MODEL);
    let cases = [
        // param m: declared unit and SI.
        (
            (1, 6),
            vec![
                "**m** — parameter",
                "`49.2 g` = `0.0492 kg` in SI",
                "unit: `g`",
                "dimension: `kg`",
            ],
        ),
        // a use of k in the let.
        (
            (3, 18),
            vec![
                "**k** — parameter",
                "`857.8 N/m`",
                "dimension: `N/m` = `kg*s^-2`",
            ],
        ),
        (
            (3, 5),
            vec![
                "derived constant",
                "= `2*sqrt(k*m)`",
                "value: `12.993 N*s/m` in SI",
            ],
        ),
        (
            (4, 6),
            vec![
                "coordinate",
                "unit: `mm`",
                "`[-100, 100] mm` = `[-0.1, 0.1] m` in SI",
            ],
        ),
        (
            (6, 14),
            vec![
                "**x'** — velocity of coordinate `x`",
                "unit: `mm/s`",
                "dimension: `m/s`",
            ],
        ),
        (
            (5, 4),
            vec!["let, substituted", "= `2*x`", "dimension: `m`"],
        ),
        (
            (1, 15),
            vec!["**g** — unit", "`1 g` = `0.001 kg`", "dimension: `kg`"],
        ),
        (
            (2, 18),
            vec!["**m** — unit", "`1 m` = `1 m`", "`1 N/m` = `1 N/m`"],
        ),
        ((3, 13), vec!["**sqrt** — function"]),
    ];
    for ((line, character), expected) in cases {
        let hover = client.at("textDocument/hover", URI, line, character);
        let text = hover_text(&hover);
        for part in expected {
            assert!(
                text.contains(part),
                "at {line}:{character}: {part:?} not in {text:?}"
            );
        }
    }
    // White space has no hover.
    assert_eq!(client.at("textDocument/hover", URI, 0, 5), Value::Null);
    client.stop();
}

#[test]
fn definition_and_references() {
    let (mut client, _) = Client::start(json!({}));
    client.open(URI, MODEL);
    // `k` in the let → its param.
    let definition = client.at("textDocument/definition", URI, 3, 18);
    assert_eq!(definition["uri"], URI);
    assert_eq!(
        definition["range"],
        json!({"start": {"line": 2, "character": 6}, "end": {"line": 2, "character": 7}})
    );
    // x: declared, used in y, x' in kinetic, x in potential, init.
    let references = client.at("textDocument/references", URI, 4, 6);
    let lines: Vec<u64> = references
        .as_array()
        .map(|r| {
            r.iter()
                .filter_map(|l| l["range"]["start"]["line"].as_u64())
                .collect()
        })
        .unwrap_or_default();
    assert_eq!(lines, [4, 5, 6, 7, 8], "{references}");
    let without = client.request(
        "textDocument/references",
        json!({"textDocument": {"uri": URI}, "position": {"line": 4, "character": 6},
               "context": {"includeDeclaration": false}}),
    );
    assert_eq!(without.as_array().map(Vec::len), Some(4));
    // A unit has no definition.
    assert_eq!(
        client.at("textDocument/definition", URI, 1, 15),
        Value::Null
    );
    client.stop();
}

fn labels(items: &Value) -> Vec<String> {
    items
        .as_array()
        .map(|items| {
            items
                .iter()
                .filter_map(|i| i["label"].as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn completion_offers_names_keywords_functions_and_units() {
    let (mut client, _) = Client::start(json!({}));
    let text = "param m = 1 kg\nparam k = 2 \ncoord x m\nkinetic 1/2*m*\nlet z = 1\n";
    client.open(URI, text);
    let units = labels(&client.at("textDocument/completion", URI, 1, 12));
    for unit in ["N", "mm", "kg", "rad", "deg", "GPa"] {
        assert!(units.contains(&unit.to_string()), "{unit} not in {units:?}");
    }
    assert!(!units.contains(&"sin".to_string()));
    let names = labels(&client.at("textDocument/completion", URI, 3, 14));
    for name in ["m", "k", "x", "x'", "sin", "sqrt", "potential", "t", "pi"] {
        assert!(names.contains(&name.to_string()), "{name} not in {names:?}");
    }
    // `z` is declared after the cursor: not in scope there.
    assert!(!names.contains(&"z".to_string()), "{names:?}");
    client.stop();
}

#[test]
fn document_symbols_list_the_declarations() {
    let (mut client, _) = Client::start(json!({}));
    client.open(URI, MODEL);
    let symbols = client.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": URI}}),
    );
    let names: Vec<(String, u64)> = symbols
        .as_array()
        .map(|s| {
            s.iter()
                .filter_map(|s| Some((s["name"].as_str()?.to_string(), s["kind"].as_u64()?)))
                .collect()
        })
        .unwrap_or_default();
    let expected = [("m", 14), ("k", 14), ("c_cr", 13), ("x", 8), ("y", 13)];
    let expected: Vec<(String, u64)> = expected.iter().map(|(n, k)| (n.to_string(), *k)).collect();
    assert_eq!(names, expected, "{symbols}");
    assert_eq!(symbols[0]["detail"], "param = 49.2 g");
    assert_eq!(
        symbols[0]["selectionRange"]["start"],
        json!({"line": 1, "character": 6})
    );
    client.stop();
}

#[test]
fn formatting_is_vib_fmt() {
    let (mut client, _) = Client::start(json!({}));
    let text = "param m=1 kg\nparam kk = 2 N/m # spring\ncoord x m\nkinetic 1/2*m*x' ^2\npotential 1/2*kk*x^2";
    client.open(URI, text);
    let edits = client.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": URI}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    let formatted = vib::syntax::format_source(text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(edits.as_array().map(Vec::len), Some(1), "{edits}");
    assert_eq!(edits[0]["newText"], formatted.as_str());
    assert_eq!(
        edits[0]["range"]["start"],
        json!({"line": 0, "character": 0})
    );
    assert_eq!(
        edits[0]["range"]["end"],
        json!({"line": 4, "character": 20})
    );
    // Formatted already: no edit; not parsing: null.
    client.open(URI, &formatted);
    let none = client.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": URI}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    assert_eq!(none, json!([]));
    client.open(URI, "param m = \n");
    let refused = client.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": URI}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    assert_eq!(refused, Value::Null);
    client.stop();
}

#[test]
fn a_file_that_does_not_parse_keeps_hovers_and_symbols() {
    let (mut client, _) = Client::start(json!({}));
    let text = "param m = 2 kg\ncoord x m\nlet e = 1/2*m*\nkinetic 1/2*m*x'^2\n";
    let published = client.open(URI, text);
    assert_eq!(published["diagnostics"][0]["code"], "syntax-unexpected-end");
    let hover = client.at("textDocument/hover", URI, 0, 6);
    assert!(
        hover_text(&hover).contains("`2 kg` = `2 kg` in SI"),
        "{hover}"
    );
    let symbols = client.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": URI}}),
    );
    assert_eq!(labels_of(&symbols, "name"), ["m", "x"]);
    client.stop();
}

fn labels_of(values: &Value, key: &str) -> Vec<String> {
    values
        .as_array()
        .map(|v| {
            v.iter()
                .filter_map(|v| v[key].as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn unknown_requests_and_documents() {
    let (mut client, _) = Client::start(json!({}));
    let response = client.call("textDocument/rename", json!({}));
    assert_eq!(response["error"]["code"], -32601, "{response}");
    let response = client.call("textDocument/hover", json!({"nonsense": true}));
    assert_eq!(response["error"]["code"], -32602, "{response}");
    // A document that was never opened: nothing.
    assert_eq!(
        client.at("textDocument/hover", "file:///nowhere.vib", 0, 0),
        Value::Null
    );
    client.stop();
}
