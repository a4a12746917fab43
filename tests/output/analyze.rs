//! `vib analyze` on every example, as text and `--json`, as reviewed insta
//! snapshots; the JSON is also checked to be the library's analysis.

use crate::common::vib;

use serde_json::Value;
use std::path::Path;

/// Runs `vib analyze FILE ARGS...`, asserts success and an empty stderr, returns stdout.
fn analyze(path: &Path, args: &[&str]) -> String {
    let output = vib()
        .arg("analyze")
        .arg(path)
        .args(args)
        .output()
        .unwrap_or_else(|error| panic!("cannot run vib: {error}"));
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(
        output.status.success(),
        "vib analyze {} {args:?} failed: {stderr}",
        path.display()
    );
    assert_eq!(stderr, "", "vib analyze {} {args:?} warned", path.display());
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// Equal JSON, numbers within 4 ulp: serde_json's default float parser
/// (without `float_roundtrip`) may be one ulp off the printed digits.
fn assert_json_close(actual: &Value, expected: &Value, at: &str) {
    match (actual, expected) {
        (Value::Number(a), Value::Number(e)) => {
            let (a, e) = (a.as_f64(), e.as_f64());
            let close = match (a, e) {
                (Some(a), Some(e)) => (a - e).abs() <= 4.0 * f64::EPSILON * e.abs(),
                _ => false,
            };
            assert!(close, "{at}: {a:?} != {e:?}");
        }
        (Value::Array(a), Value::Array(e)) => {
            assert_eq!(a.len(), e.len(), "{at}: array length");
            for (index, (a, e)) in a.iter().zip(e).enumerate() {
                assert_json_close(a, e, &format!("{at}[{index}]"));
            }
        }
        (Value::Object(a), Value::Object(e)) => {
            let (ka, ke): (Vec<&String>, Vec<&String>) = (a.keys().collect(), e.keys().collect());
            assert_eq!(ka, ke, "{at}: keys");
            for (key, value) in a {
                assert_json_close(value, &e[key], &format!("{at}.{key}"));
            }
        }
        _ => assert_eq!(actual, expected, "{at}"),
    }
}

#[test]
fn analyze_text_of_every_example() {
    // The snapshot, and spec §3.1 on the same output (one `vib analyze`
    // process per example: the driven nonlinear ones take seconds each).
    let mut files = 0;
    insta::glob!("../../examples", "*.vib", |path| {
        let text = analyze(path, &[]);
        assert_no_trivial_factors(path, &text);
        files += 1;
        insta::assert_snapshot!(text);
    });
    assert!(files >= 20);
}

/// `vib analyze --json` of `path` is the library's analysis of it (numbers
/// within 4 ulp); the command may add the notes of the nonlinear check
/// (spec §3.9, computed by `vib analyze` only) after the library's own.
/// Returns the checked model.
fn assert_prints_the_library_analysis(path: &std::path::Path, printed: &Value) -> vib::Model {
    let source = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("read: {e}"));
    let model = vib::model::check_source(&source, &[]).unwrap_or_else(|e| panic!("{e:?}"));
    let analysis = vib::analysis::analyze(&model, &[]).unwrap_or_else(|e| panic!("{e}"));
    let mut library = serde_json::to_value(&analysis).unwrap_or_else(|e| panic!("{e}"));
    let mut json = printed.clone();
    let notes = |v: &mut Value| match v.get_mut("notes").map(Value::take) {
        Some(Value::Array(notes)) => notes,
        _ => Vec::new(),
    };
    let (printed_notes, own) = (notes(&mut json), notes(&mut library));
    assert!(
        printed_notes.starts_with(&own),
        "{}: notes {printed_notes:?}",
        path.display()
    );
    assert_json_close(&json, &library, &path.display().to_string());
    model
}

#[test]
fn analyze_json_of_every_example() {
    insta::glob!("../../examples", "*.vib", |path| {
        let text = analyze(path, &["--json"]);
        let json: Value = serde_json::from_str(&text)
            .unwrap_or_else(|error| panic!("{}: not JSON: {error}", path.display()));
        // The command prints the library's analysis.
        assert_prints_the_library_analysis(path, &json);
        insta::assert_snapshot!(text);
    });
}

/// The expressions `analyze` prints: the standard forms and free responses.
fn printed_expressions(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|line| {
            let line = line.trim_start();
            if let Some(rest) = line.strip_prefix("standard form: ") {
                return rest.split("   (").next().map(str::to_string);
            }
            line.split_once("(t) = ").map(|(_, rest)| rest.to_string())
        })
        .collect()
}

/// Spec §3.1: no `1*`, `+ -`, `0*` or `x^1` in the printed equations of
/// `text`, the output of `vib analyze` of `path`.
fn assert_no_trivial_factors(path: &Path, text: &str) {
    for expression in printed_expressions(text) {
        let padded = format!(" {expression} ");
        for pattern in [" 1*", "(1*", "+ -", "- -", " 0*", "^1 ", "^1*", "^1)"] {
            assert!(
                !padded.contains(pattern),
                "{}: '{pattern}' in {expression}",
                path.display()
            );
        }
    }
}

#[test]
fn printed_expressions_are_found() {
    // The helper above sees the lines it should (so its test can fail).
    let text = analyze(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/damped_bolt.vib"),
        &[],
    );
    assert_eq!(
        printed_expressions(&text),
        [
            "x'' + 2.2358*x' + 17435*x = 0",
            "0.0100004*exp(-1.11789*t)*sin(132.037*t + 1.56233)"
        ]
    );
}

#[test]
fn analyze_of_every_constrained_example() {
    // Spec §3.8: text and JSON (the JSON the library's analysis), and the
    // free responses without trivial factors.
    insta::glob!("../../examples/constraints", "*.vib", |path| {
        let text = analyze(path, &[]);
        assert_no_trivial_factors(path, &text);
        insta::assert_snapshot!("constrained_text", text);
        let json_text = analyze(path, &["--json"]);
        let json: Value = serde_json::from_str(&json_text)
            .unwrap_or_else(|error| panic!("{}: not JSON: {error}", path.display()));
        let model = assert_prints_the_library_analysis(path, &json);
        assert_eq!(
            json["degrees_of_freedom"],
            Value::from(model.coords.len() - 1)
        );
        insta::assert_snapshot!("constrained_json", json_text);
    });
}
