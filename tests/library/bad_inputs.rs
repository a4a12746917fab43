//! Malformed input never panics or overflows the stack: each case gets a
//! located error or, where valid, is accepted.

use vib::diagnostics::{Diagnostic, line_col, render};
use vib::model::check_source;

fn errors(source: &str) -> Vec<Diagnostic> {
    match check_source(source, &[]) {
        Ok(_) => panic!("expected errors"),
        Err(errors) => errors,
    }
}

const HEAD: &str = "param m = 1 kg\nparam k = 1 N/m\ncoord x m\nkinetic 1/2*m*x'^2\n";

#[test]
fn twenty_thousand_nested_parentheses_are_rejected_at_the_limit() {
    let source = format!(
        "{HEAD}let a = {}x{}\n",
        "(".repeat(20_000),
        ")".repeat(20_000)
    );
    let found = errors(&source);
    assert_eq!(found.len(), 1);
    assert!(found[0].message.contains("nested more than 200"));
    let line = HEAD.lines().count() + 1;
    assert_eq!(line_col(&source, found[0].span.start), (line, 9 + 200));
}

#[test]
fn nesting_just_below_the_limit_is_accepted() {
    let source = format!(
        "coord x\nkinetic x'^2\nlet a = {}x + 1{}\npotential a^2\n",
        "(".repeat(199),
        ")".repeat(199)
    );
    assert!(check_source(&source, &[]).is_ok());
    let calls = format!(
        "{HEAD}let a = {}x/(1 m){}\n",
        "sin(".repeat(150),
        ")".repeat(150)
    );
    assert!(check_source(&calls, &[]).is_err());
    let calls = format!(
        "coord x\nkinetic x'^2\nlet a = {}x{}\n",
        "sin(".repeat(150),
        ")".repeat(150)
    );
    assert!(check_source(&calls, &[]).is_ok());
}

#[test]
fn a_long_power_chain_is_rejected_not_overflowed() {
    let source = format!("coord x\nkinetic x'^2\nlet a = x{}\n", "^x".repeat(50_000));
    let found = errors(&source);
    assert!(found.iter().any(|d| d.message.contains("nested more than")));
}

#[test]
fn runs_of_unary_minus_fold() {
    let source = format!("coord x\nkinetic {}x'^2\n", "-".repeat(100_000));
    assert!(check_source(&source, &[]).is_ok());
}

#[test]
fn a_line_of_200000_terms_is_accepted() {
    let mut line = String::from("potential k*x^2");
    for i in 0..200_000 {
        line.push_str(&format!(" + k*x^2/{}", i % 7 + 1));
    }
    assert!(line.len() > 1_600_000);
    let source = format!("{HEAD}{line}\n");
    let model = match check_source(&source, &[]) {
        Ok(model) => model,
        Err(e) => panic!("{:?}", e.first()),
    };
    assert_eq!(model.potential.len(), 1);
}

#[test]
fn a_number_beyond_f64_is_an_error_at_the_number() {
    let source = format!("{HEAD}let a = 1e99999*m\n");
    let found = errors(&source);
    assert_eq!(found.len(), 1);
    assert_eq!(
        source.get(found[0].span.start..found[0].span.end),
        Some("1e99999")
    );
    assert!(found[0].message.contains("does not fit"));
    // Tiny numbers round to zero, which is finite.
    assert!(check_source(&format!("{HEAD}let a = 1e-99999\n"), &[]).is_ok());
}

#[test]
fn nm_is_not_a_unit() {
    let found = errors("param k = 5 Nm\ncoord x m\nkinetic 1/2*x'^2\n");
    let unit = found.iter().find(|d| d.message == "unknown unit 'Nm'");
    assert_eq!(
        unit.and_then(|d| d.hint.as_deref()),
        Some("did you mean 'N*m'?")
    );
}

#[test]
fn binary_bytes_give_errors_not_panics() {
    let bytes: Vec<u8> = (0..4096u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    let text = String::from_utf8_lossy(&bytes);
    let found = errors(&text);
    assert!(!found.is_empty());
    let rendered = render("bin.vib", &text, &found);
    assert!(rendered.starts_with("bin.vib:"));
}

#[test]
fn an_empty_file_is_located_at_one_one() {
    for source in ["", "   \n# only a comment\n"] {
        let found = errors(source);
        assert_eq!(found.len(), 2);
        assert!(
            found
                .iter()
                .all(|d| line_col(source, d.span.start) == (1, 1))
        );
        let rendered = render("empty.vib", source, &found);
        assert!(rendered.starts_with("empty.vib:1:1: error: the model has no coordinate\n"));
    }
}

#[test]
fn keywords_as_names_are_reserved_words() {
    let found = errors("let param = 1\ncoord x\nkinetic x'^2\n");
    assert!(found[0].message.contains("'param' is a reserved word"));
}
