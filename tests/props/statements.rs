//! Property tests of the parser on statements: random token soups after every
//! statement keyword, valid statements of every kind (with white space and
//! comments between their tokens), and valid statements damaged by a cut or
//! an inserted token. The parser never panics; every error lies inside the
//! text on character boundaries; what parses prints back to text that parses
//! to the same printed form; valid statements always parse.

use proptest::prelude::*;
use vib::syntax::{parse, print_file};

/// Parses `text` and checks the properties every input must have.
fn parses_soundly(text: &str) -> Result<bool, TestCaseError> {
    match parse(text) {
        Ok(file) => {
            let printed = print_file(&file);
            let reparsed = parse(&printed);
            prop_assert!(
                reparsed.is_ok(),
                "{text:?} printed as {printed:?}: {reparsed:?}"
            );
            if let Ok(reparsed) = reparsed {
                prop_assert_eq!(print_file(&reparsed), printed, "{:?}", text);
            }
            Ok(true)
        }
        Err(errors) => {
            prop_assert!(!errors.is_empty(), "{text:?}: an error without diagnostics");
            for error in &errors {
                let span = error.span();
                prop_assert!(
                    span.start <= span.end
                        && span.end <= text.len()
                        && text.is_char_boundary(span.start)
                        && text.is_char_boundary(span.end),
                    "{text:?}: {error:?}"
                );
                prop_assert!(!error.to_string().is_empty(), "{text:?}: {error:?}");
            }
            Ok(false)
        }
    }
}

const SPACES: [&str; 7] = ["", " ", "  ", "\t", "\n", " # note\n", "\u{FEFF}"];

pub(crate) fn space() -> impl Strategy<Value = &'static str> {
    prop::sample::select(&SPACES[..])
}

fn expression() -> impl Strategy<Value = String> {
    let leaf = prop::sample::select(
        &[
            "x", "θ1", "m_s", "k", "in", "µ", "x'", "θ'", "2", "0.5", ".5", "5.", "1e-3",
            "49.2E+3", "007",
        ][..],
    )
    .prop_map(str::to_string);
    leaf.prop_recursive(6, 64, 3, |inner| {
        prop_oneof![
            (
                inner.clone(),
                space(),
                prop::sample::select(&["+", "-", "*", "/", "^"][..]),
                space(),
                inner.clone()
            )
                .prop_map(|(a, s1, op, s2, b)| format!("{a}{s1}{op}{s2}{b}")),
            (space(), inner.clone()).prop_map(|(s, a)| format!("-{s}{a}")),
            (space(), inner.clone(), space()).prop_map(|(s1, a, s2)| format!("({s1}{a}{s2})")),
            (space(), inner.clone()).prop_map(|(s, a)| format!("sin{s}({a})")),
        ]
    })
}

fn unit() -> impl Strategy<Value = String> {
    let factor = (
        prop::sample::select(&["m", "kg", "N", "s", "1", "µm", "deg", "inch"][..]),
        prop::sample::select(&["", "^2", " ^ -1", "^-3"][..]),
    )
        .prop_map(|(name, power)| format!("{name}{power}"));
    prop::collection::vec(
        (
            factor,
            space(),
            prop::sample::select(&["*", "/"][..]),
            space(),
        ),
        1..4,
    )
    .prop_map(|parts| {
        let mut text = String::new();
        for (i, (factor, s1, op, s2)) in parts.iter().enumerate() {
            if i > 0 {
                text.push_str(&format!("{s1}{op}{s2}"));
            }
            text.push_str(factor);
        }
        text
    })
}

fn quantity() -> impl Strategy<Value = String> {
    (expression(), prop::option::of(unit())).prop_map(|(e, u)| match u {
        Some(u) => format!("{e} {u}"),
        None => e,
    })
}

pub(crate) fn statement() -> impl Strategy<Value = String> {
    prop_oneof![
        (space(), expression()).prop_map(|(s, e)| format!("kinetic {s}{e}")),
        (space(), expression()).prop_map(|(s, e)| format!("potential{s} {e}")),
        (space(), expression()).prop_map(|(s, e)| format!("dissipation {s}{e}")),
        (space(), expression()).prop_map(|(s, e)| format!("let a{s}={s}{e}")),
        (space(), expression()).prop_map(|(s, e)| format!("force x {s}= {e}")),
        (
            prop::sample::select(&["", "-", "+"][..]),
            prop::sample::select(&["5", "0.25", ".5e-3", "7."][..]),
            prop::option::of(unit())
        )
            .prop_map(|(sign, n, u)| format!("param k = {sign}{n} {}", u.unwrap_or_default())),
        (prop::option::of(unit()), quantity(), quantity(), space()).prop_map(|(u, lo, hi, s)| {
            format!("coord x {} in{s}[{lo}{s},{s}{hi}]", u.unwrap_or_default())
        }),
        (quantity(), quantity(), space())
            .prop_map(|(a, b, s)| format!("init x{s}= {a}{s},{s}θ' = {b}")),
        space().prop_map(|s| format!("model{s}\"a # title\"")),
    ]
}

const NOISE: [&str; 24] = [
    "x", "'", "''", "e", ".", "1.", ".5e", "µm", "θ̇", "\u{FEFF}", "\t", "Nm", "in", "in2", "m^-2",
    "^-", "--", "1/s", "5mm", "(", ")", ",", "=", "\u{0C}",
];

/// Each statement's start from the one table: its keyword, and for one
/// that names something next, through the `=` of its example.
fn keyword_starts() -> Vec<String> {
    vib::syntax::STATEMENTS
        .iter()
        .map(|s| match s.example.split_once('=') {
            Some((before, _)) if s.names_next => format!("{}=", before),
            _ => s.keyword.to_string(),
        })
        .collect()
}

const SOUP: [&str; 36] = [
    "x", "θ1", "m", "k", "in", "x'", "=", "+", "-", "*", "/", "^", "(", ")", "[", "]", ",", "1",
    "0.5", ".5", "5.", "1e-3", "2e", "\"t\"", "sin", "sqrt", "N/m", "kg", "mm", "deg", "1/s",
    "#c\n", "\n", "'", "µm", "m^-2",
];

/// A statement's start followed by up to 24 tokens of [`SOUP`], with white
/// space and comments between them.
pub(crate) fn token_soup() -> impl Strategy<Value = String> {
    (
        prop::sample::select(keyword_starts()),
        prop::collection::vec((prop::sample::select(&SOUP[..]), space()), 0..24),
    )
        .prop_map(|(start, tokens)| {
            let mut text = start.to_string();
            for (token, space) in tokens {
                text.push_str(space);
                text.push_str(token);
            }
            text
        })
}

proptest! {
    #![proptest_config(crate::config(512))]

    #[test]
    fn token_soups_after_every_keyword_parse_soundly(text in token_soup()) {
        parses_soundly(&text)?;
    }

    #[test]
    fn valid_statements_parse(text in statement(), before in space(), after in space()) {
        let text = format!("{before}{text}{after}");
        prop_assert!(parses_soundly(&text)?, "rejected: {:?}", text);
    }

    #[test]
    fn damaged_statements_parse_soundly(
        text in statement(),
        cut in 0usize..200,
        noise in prop::sample::select(&NOISE[..]),
    ) {
        let mut damaged = text.clone();
        let mut at = cut.min(damaged.len());
        while !damaged.is_char_boundary(at) {
            at -= 1;
        }
        damaged.insert_str(at, noise);
        parses_soundly(&damaged)?;
        parses_soundly(&text[..at])?;
    }
}
