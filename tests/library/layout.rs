//! `vib fmt` on the examples: every top-level example is in canonical
//! layout, and a copy of it with its layout spoiled (alignment and spacing
//! changed, statements run together on one line where no comment stops
//! it) formats back to the example, with the same derived equations.

use vib::syntax::format_source;
use vib::{check_source, derive};

use crate::common::{example_names, example_source};

/// The example with its white space spoiled: runs of spaces become one,
/// `*`, `^` and `=` get spaces around them, and a line without a comment
/// is joined to the next one when that starts a statement.
fn spoiled(source: &str) -> String {
    let mut out = String::new();
    for line in source.lines() {
        let (code, comment) = match line.find('#') {
            Some(at) => line.split_at(at),
            None => (line, ""),
        };
        let mut code: String = code.split_whitespace().collect::<Vec<_>>().join(" ");
        if !code.starts_with("model") {
            for op in ["*", "^", "="] {
                code = code.replace(op, &format!(" {op} "));
            }
        }
        let joined = out.ends_with(' ');
        if code.is_empty() && joined {
            // A comment line or a blank line ends the joined statements.
            out.pop();
            out.push('\n');
        }
        if code.is_empty() && comment.is_empty() {
            out.push('\n');
            continue;
        }
        if code.is_empty() && line.starts_with(' ') {
            out.push(' ');
        }
        out.push_str(&code);
        if comment.is_empty() {
            // Statements run together on one line.
            out.push(' ');
        } else {
            if !code.is_empty() {
                out.push(' ');
            }
            out.push_str(comment);
            out.push('\n');
        }
    }
    out
}

fn equations(name: &str, source: &str) -> Vec<String> {
    let model = check_source(source, &[]).unwrap_or_else(|e| panic!("{name}: {e:?}"));
    let derived = derive(&model).unwrap_or_else(|e| panic!("{name}: {e}"));
    derived.equation_texts()
}

#[test]
fn every_example_is_formatted_and_formatting_keeps_its_equations() {
    let mut names = example_names();
    assert!(names.len() > 30, "{names:?}");
    // The constrained examples live in a folder of their own.
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/constraints");
    let mut constrained: Vec<String> = std::fs::read_dir(&folder)
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|name| name.ends_with(".vib"))
                .map(|name| format!("constraints/{name}"))
                .collect()
        })
        .unwrap_or_default();
    constrained.sort();
    assert!(constrained.len() >= 4, "{constrained:?}");
    names.extend(constrained);
    for name in names {
        let source = example_source(&name);
        let formatted = format_source(&source).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(
            formatted, source,
            "{name} is not in canonical layout: vib fmt -w examples/{name}"
        );
        let spoiled = spoiled(&source);
        assert_ne!(spoiled, source, "{name}");
        assert_eq!(
            equations(&name, &spoiled),
            equations(&name, &source),
            "{name}"
        );
        let restored = format_source(&spoiled).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(restored, source, "{name}: spoiled as\n{spoiled}");
        assert_eq!(
            equations(&name, &restored),
            equations(&name, &source),
            "{name}"
        );
    }
}
