//! `vib lsp`: the time from a change of a 200-line model to its published
//! diagnostics (spec §4.2: at most 50 ms), beside `vib check` of the same
//! file. Four figures: the check in process (parse, check, render), the
//! server in process (a `didChange` through `lsp_server`'s in-memory
//! connection until `publishDiagnostics` comes back), the `vib lsp` binary
//! over its stdin/stdout pipes, and the `vib check` binary (a process
//! started per run, so its start-up is in the figure). Criterion medians of
//! 2026-12-22 on the shared 2-core machine at a load of 12.8: check in
//! process 4.10 ms, server in process 4.87 ms, `vib lsp` over pipes
//! 6.94 ms, `vib check` process 11.7 ms (the goal: 50 ms).
//! `cargo bench --bench lsp -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use lsp_server::{Connection, Message, Notification, Request, RequestId};
use serde_json::{Value, json};

/// A chain of 40 masses: 80 params, 40 coordinates, 80 energy lines, a title.
fn model_200_lines() -> String {
    let mut source = String::from("model \"chain of 40 masses\"\n");
    for i in 0..40 {
        source.push_str(&format!("param m{i} = {}.5 kg\n", i + 1));
        source.push_str(&format!("param k{i} = {} N/m\n", 100 + i));
    }
    for i in 0..40 {
        source.push_str(&format!("coord x{i} mm in [-10, 10]\n"));
    }
    for i in 0..40 {
        let stretch = if i == 0 {
            "x0".to_string()
        } else {
            format!("(x{i} - x{})", i - 1)
        };
        source.push_str(&format!(
            "kinetic 1/2*m{i}*x{i}'^2\npotential 1/2*k{i}*{stretch}^2\n"
        ));
    }
    source
}

/// The model with its last line broken (a different text each time, with one error).
fn edited(source: &str, n: usize) -> String {
    format!("{source}potential 1/2*k0*x0^2 + qq{n}\n")
}

const URI: &str = "file:///bench/chain.vib";

fn initialize_params() -> Value {
    json!({"processId": null, "rootUri": null, "capabilities": {}})
}

fn did_change(text: &str, version: usize) -> Value {
    json!({"textDocument": {"uri": URI, "version": version}, "contentChanges": [{"text": text}]})
}

/// Reads messages until a notification (the published diagnostics) or a
/// response comes.
fn read_message(reader: &mut impl BufRead) -> Value {
    match Message::read(reader) {
        Ok(Some(Message::Notification(n))) => n.params,
        Ok(Some(Message::Response(r))) => r.response_result.unwrap_or(Value::Null),
        other => panic!("vib lsp: {other:?}"),
    }
}

fn bench(c: &mut Criterion) {
    let source = model_200_lines();
    let lines = source.lines().count();
    assert_eq!(lines, 201, "{lines} lines");
    if let Err(errors) = vib::model::check_source(&source, &[]) {
        panic!("the chain does not check: {:?}", errors.first());
    }
    let broken = edited(&source, 0);
    assert!(vib::model::check_source(&broken, &[]).is_err());

    c.bench_function("check_200_lines_in_process", |b| {
        b.iter(|| match vib::model::check_source(black_box(&broken), &[]) {
            Ok(model) => model.params.len(),
            Err(errors) => vib::render_diagnostics("chain.vib", &broken, &errors).len(),
        })
    });

    // The server in process, on the in-memory connection.
    let (server, client) = Connection::memory();
    let thread = std::thread::spawn(move || vib::cli::lsp::serve(&server));
    let send = |message: Message| {
        client
            .sender
            .send(message)
            .unwrap_or_else(|e| panic!("{e}"))
    };
    send(Message::Request(Request::new(
        RequestId::from(1),
        "initialize".to_string(),
        initialize_params(),
    )));
    let _ = client.receiver.recv();
    send(Message::Notification(Notification::new(
        "initialized".to_string(),
        json!({}),
    )));
    send(Message::Notification(Notification::new(
        "textDocument/didOpen".to_string(),
        json!({"textDocument": {"uri": URI, "languageId": "vib", "version": 0, "text": source}}),
    )));
    let _ = client.receiver.recv();
    let mut version = 0;
    c.bench_function("lsp_change_to_diagnostics_in_process", |b| {
        b.iter(|| {
            version += 1;
            let text = edited(&source, version);
            send(Message::Notification(Notification::new(
                "textDocument/didChange".to_string(),
                did_change(&text, version),
            )));
            match client.receiver.recv() {
                Ok(Message::Notification(n)) => n.params["diagnostics"].as_array().map(Vec::len),
                other => panic!("{other:?}"),
            }
        })
    });
    send(Message::Request(Request::new(
        RequestId::from(2),
        "shutdown".to_string(),
        Value::Null,
    )));
    let _ = client.receiver.recv();
    send(Message::Notification(Notification::new(
        "exit".to_string(),
        Value::Null,
    )));
    let _ = thread.join();

    // The binary over pipes.
    let binary = env!("CARGO_BIN_EXE_vib");
    let mut child = Command::new(binary)
        .arg("lsp")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start vib lsp: {e}"));
    let mut stdin = child.stdin.take().unwrap_or_else(|| panic!("no stdin"));
    let mut stdout = BufReader::new(child.stdout.take().unwrap_or_else(|| panic!("no stdout")));
    let mut write = |value: Value| {
        let message: Message = serde_json::from_value(value).unwrap_or_else(|e| panic!("{e}"));
        message
            .write(&mut stdin)
            .and_then(|()| stdin.flush())
            .unwrap_or_else(|e| panic!("{e}"))
    };
    write(
        json!({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": initialize_params()}),
    );
    read_message(&mut stdout);
    write(json!({"jsonrpc": "2.0", "method": "initialized", "params": {}}));
    write(json!({"jsonrpc": "2.0", "method": "textDocument/didOpen",
                 "params": {"textDocument": {"uri": URI, "languageId": "vib", "version": 0, "text": source}}}));
    read_message(&mut stdout);
    c.bench_function("lsp_change_to_diagnostics_vib_lsp_process", |b| {
        b.iter(|| {
            version += 1;
            let text = edited(&source, version);
            write(json!({"jsonrpc": "2.0", "method": "textDocument/didChange",
                         "params": did_change(&text, version)}));
            read_message(&mut stdout)["diagnostics"]
                .as_array()
                .map(Vec::len)
        })
    });
    write(json!({"jsonrpc": "2.0", "id": 2, "method": "shutdown", "params": null}));
    read_message(&mut stdout);
    write(json!({"jsonrpc": "2.0", "method": "exit", "params": null}));
    let _ = child.wait();

    let file = std::env::temp_dir().join(format!("vib-bench-lsp-{}.vib", std::process::id()));
    std::fs::write(&file, &broken).unwrap_or_else(|e| panic!("{e}"));
    c.bench_function("vib_check_process_200_lines", |b| {
        b.iter(|| {
            Command::new(binary)
                .arg("check")
                .arg(&file)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status()
                .map(|s| s.code())
        })
    });
    let _ = std::fs::remove_file(&file);
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
