//! Property tests of the front end: random token streams and random bytes
//! never panic, and printing an AST then parsing it gives the same AST
//! (spans aside).

use proptest::prelude::*;
use vib::model::check_source;
use vib::span::Span;
use vib::syntax::ast::*;
use vib::syntax::{parse, print_file};

/// The tokens of random streams: the one table's reserved words, then these.
fn tokens() -> Vec<&'static str> {
    vib::syntax::KEYWORDS
        .iter()
        .copied()
        .chain(OTHER_TOKENS)
        .collect()
}

const OTHER_TOKENS: [&str; 30] = [
    "x", "θ", "m", "k", "x'", "θ'", "=", "+", "-", "*", "/", "^", "(", ")", "[", "]", ",", "1",
    "0.5", "1e-3", "1e99999", "\"t\"", "sin", "sqrt", "N/m", "kg", "mm", "deg", "#c\n", "\n",
];

proptest! {
    #![proptest_config(crate::config(256))]

    #[test]
    fn random_token_streams_never_panic(stream in prop::collection::vec(prop::sample::select(tokens()), 0..60)) {
        let source = stream.join(" ");
        let _ = check_source(&source, &[]);
    }

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = check_source(&text, &[]);
    }

    #[test]
    fn printing_then_parsing_gives_the_same_ast(expr in expression()) {
        let file = File {
            statements: vec![Statement {
                kind: StatementKind::Let {
                    name: Name { text: "a", span: Span::default() },
                    expr,
                },
                span: Span::default(),
            }],
        };
        let printed = print_file(&file);
        let parsed = parse(&printed);
        prop_assert!(parsed.is_ok(), "{printed}: {parsed:?}");
        let mut parsed = parsed.unwrap_or(File { statements: vec![] });
        strip_file(&mut parsed);
        prop_assert_eq!(parsed, file, "{}", printed);
    }
}

fn leaf() -> impl Strategy<Value = Expr<'static>> {
    let number = (0u32..100_000, -5i64..5).prop_map(|(n, e)| {
        let digits = n.to_string();
        let exponent = if n == 0 { 0 } else { e };
        ExprKind::Number(NumberLit {
            digits: digits.into(),
            exponent,
        })
    });
    let name = prop::sample::select(vec!["x", "θ1", "m_s", "ω", "k"]);
    prop_oneof![
        number,
        name.clone().prop_map(ExprKind::Ident),
        name.prop_map(ExprKind::Primed),
    ]
    .prop_map(|kind| Expr {
        kind,
        span: Span::default(),
    })
}

fn boxed(e: Expr<'static>) -> Box<Expr<'static>> {
    Box::new(e)
}

fn expression() -> impl Strategy<Value = Expr<'static>> {
    leaf().prop_recursive(5, 40, 4, |inner| {
        let add = prop_oneof![Just(AddOp::Add), Just(AddOp::Sub)];
        let mul = prop_oneof![Just(MulOp::Mul), Just(MulOp::Div)];
        let func = prop::sample::select(vec!["sin", "sqrt", "sign", "foo"]);
        prop_oneof![
            inner.clone().prop_map(|e| ExprKind::Neg(boxed(e))),
            (
                inner.clone(),
                prop::collection::vec((add, inner.clone()), 1..4)
            )
                .prop_map(|(first, rest)| ExprKind::Sum(boxed(first), rest)),
            (
                inner.clone(),
                prop::collection::vec((mul, inner.clone()), 1..4)
            )
                .prop_map(|(first, rest)| ExprKind::Product(boxed(first), rest)),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| ExprKind::Pow(boxed(a), boxed(b))),
            (func, inner).prop_map(|(f, a)| ExprKind::Call(
                Name {
                    text: f,
                    span: Span::default()
                },
                boxed(a)
            )),
        ]
        .prop_map(|kind| Expr {
            kind,
            span: Span::default(),
        })
    })
}

fn strip_file(file: &mut File<'_>) {
    for statement in &mut file.statements {
        statement.span = Span::default();
        if let StatementKind::Let { name, expr } = &mut statement.kind {
            name.span = Span::default();
            strip(expr);
        }
    }
}

fn strip(expr: &mut Expr<'_>) {
    expr.span = Span::default();
    match &mut expr.kind {
        ExprKind::Neg(a) => strip(a),
        ExprKind::Sum(first, rest) => {
            strip(first);
            rest.iter_mut().for_each(|(_, e)| strip(e));
        }
        ExprKind::Product(first, rest) => {
            strip(first);
            rest.iter_mut().for_each(|(_, e)| strip(e));
        }
        ExprKind::Pow(a, b) => {
            strip(a);
            strip(b);
        }
        ExprKind::Call(name, a) => {
            name.span = Span::default();
            strip(a);
        }
        _ => {}
    }
}
