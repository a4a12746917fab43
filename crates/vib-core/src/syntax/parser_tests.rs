//! Unit tests of the parser: each statement rule with its spans, the
//! expression rules and their precedence, each error kind, and the
//! grammar's keywords and identifier class against the one table and the
//! one Rust definition.

use super::*;

fn one(source: &str) -> Statement<'_> {
    match parse(source) {
        Ok(file) if file.statements.len() == 1 => file.statements[0].clone(),
        other => panic!("{source:?} gave {other:?}"),
    }
}

fn errors(source: &str) -> Vec<SyntaxError> {
    match parse(source) {
        Ok(file) => panic!("{source:?} parsed: {file:?}"),
        Err(errors) => errors,
    }
}

fn text(source: &str, span: Span) -> &str {
    &source[span.start..span.end]
}

#[test]
fn model_takes_the_title_without_quotes() {
    let s = one("model \"Bolt\"");
    assert_eq!(s.kind, StatementKind::Model { title: "Bolt" });
    assert_eq!(s.span, Span { start: 0, end: 12 });
}

#[test]
fn param_keeps_sign_number_and_unit_with_spans() {
    let source = "param  k = -857.8 N/m  # stiffness";
    let s = one(source);
    let StatementKind::Param {
        name,
        negative,
        number,
        number_span,
        unit,
    } = s.kind
    else {
        panic!("{s:?}");
    };
    assert_eq!((name.text, text(source, name.span)), ("k", "k"));
    assert!(negative);
    assert_eq!((number.digits.as_ref(), number.exponent), ("8578", -1));
    assert_eq!(text(source, number_span), "-857.8");
    let unit = unit.unwrap_or_else(|| panic!("a unit"));
    assert_eq!(text(source, unit.span), "N/m");
    assert_eq!(text(source, s.span), "param  k = -857.8 N/m");
}

#[test]
fn let_coord_force_and_energies_build_their_kinds() {
    let s = one("let c_cr = 2*sqrt(k*m)");
    assert!(matches!(s.kind, StatementKind::Let { name, .. } if name.text == "c_cr"));
    let source = "coord θ deg in [-90, 90]";
    let s = one(source);
    let StatementKind::Coord { name, unit, range } = s.kind else {
        panic!("{s:?}");
    };
    assert_eq!(text(source, name.span), "θ");
    assert!(unit.is_some() && range.is_some());
    assert!(matches!(
        one("coord x").kind,
        StatementKind::Coord {
            unit: None,
            range: None,
            ..
        }
    ));
    assert!(matches!(
        one("kinetic 1/2*m*x'^2").kind,
        StatementKind::Kinetic(_)
    ));
    assert!(matches!(
        one("potential 1/2*k*x^2").kind,
        StatementKind::Potential(_)
    ));
    assert!(matches!(
        one("dissipation 1/2*c*x'^2").kind,
        StatementKind::Dissipation(_)
    ));
    let s = one("force x = -mu*N*sign(x')");
    assert!(matches!(s.kind, StatementKind::Force { coord, .. } if coord.text == "x"));
}

#[test]
fn init_items_are_positions_and_velocities() {
    let s = one("init x = 10 mm, x' = 0");
    let StatementKind::Init(items) = s.kind else {
        panic!("{s:?}");
    };
    assert_eq!(items.len(), 2);
}

#[test]
fn statements_split_at_keywords_but_not_after_a_declaring_one() {
    let file = parse("param m = 1 coord x kinetic 1/2*m*x'^2").unwrap_or_else(|e| panic!("{e:?}"));
    assert_eq!(file.statements.len(), 3);
    // `let param = 1`: the word after `let` is a name, so one statement
    // (and a reserved-word error later, in the checker).
    assert_eq!(parse("let param = 1").map(|f| f.statements.len()), Ok(1));
}

#[test]
fn power_binds_tighter_than_unary_minus_and_products_than_sums() {
    let s = one("potential -x^2 + a*b");
    let StatementKind::Potential(expr) = s.kind else {
        panic!("{s:?}");
    };
    let ExprKind::Sum(first, rest) = expr.kind else {
        panic!("{expr:?}");
    };
    let ExprKind::Neg(inner) = first.kind else {
        panic!("{first:?}");
    };
    assert!(matches!(inner.kind, ExprKind::Pow(_, _)));
    assert_eq!(rest.len(), 1);
    assert!(matches!(rest[0].1.kind, ExprKind::Product(_, _)));
}

#[test]
fn calls_primes_and_numbers_are_expressions() {
    let source = "kinetic sin(θ)*θ'*1e-3";
    let StatementKind::Kinetic(expr) = one(source).kind else {
        panic!("kinetic");
    };
    let ExprKind::Product(first, rest) = expr.kind else {
        panic!("product");
    };
    assert!(matches!(first.kind, ExprKind::Call(name, _) if name.text == "sin"));
    assert!(matches!(rest[0].1.kind, ExprKind::Primed("θ")));
    assert!(matches!(&rest[1].1.kind, ExprKind::Number(n) if n.digits == "1" && n.exponent == -3));
    assert_eq!(text(source, expr.span), "sin(θ)*θ'*1e-3");
}

#[test]
fn every_statement_of_the_table_parses_its_example() {
    for s in &STATEMENTS {
        assert!(
            parse(s.example).is_ok(),
            "{}: {:?}",
            s.keyword,
            parse(s.example)
        );
        assert_eq!(statement_rule(s.example), rules_of(s.kind)[1]);
    }
    assert_eq!(statement_rule("kinematic x"), Rule::statement_only);
}

#[test]
fn an_unknown_word_is_unexpected_with_a_keyword_hint() {
    let errors = errors("potental 1/2*k*x^2");
    assert!(
        matches!(&errors[0], SyntaxError::Unexpected { hint: Some(FoundHint::Keyword("potential")), span, .. } if span.start == 0),
        "{errors:?}"
    );
}

#[test]
fn a_missing_operand_is_an_unexpected_end_with_its_point() {
    let source = "potential 1/2*k*";
    let errors = errors(source);
    assert!(
        matches!(&errors[0], SyntaxError::UnexpectedEnd { end: StatementEnd::FileEnd, unclosed_paren: false, span, .. } if span.start == source.len()),
        "{errors:?}"
    );
    let errors = super::super::parse("potential (1 + x");
    assert!(
        matches!(&errors, Err(e) if matches!(e[0], SyntaxError::UnexpectedEnd { unclosed_paren: true, .. })),
        "{errors:?}"
    );
}

#[test]
fn every_statement_reports_its_own_first_error() {
    let errors = errors("param k = 1 +\ncoord x m in [1\nkinetic 1/2*m*x'^2");
    assert_eq!(errors.len(), 2, "{errors:?}");
}

#[test]
fn an_empty_file_has_no_statement_and_deep_nesting_is_bounded() {
    // No statement is the checker's error (located at 1:1), not the parser's.
    assert_eq!(
        parse("  # only a comment\n").map(|f| f.statements.len()),
        Ok(0)
    );
    let deep = format!(
        "potential {}x{}",
        "(".repeat(MAX_NESTING + 1),
        ")".repeat(MAX_NESTING + 1)
    );
    assert!(
        matches!(errors(&deep)[0], SyntaxError::NestedTooDeep { .. }),
        "{:?}",
        errors(&deep)
    );
}

#[test]
fn hints_for_common_mistakes() {
    let hint = |source: &str| match errors(source).first() {
        Some(SyntaxError::Unexpected { hint, .. }) => hint.clone(),
        other => panic!("{source}: {other:?}"),
    };
    assert_eq!(hint("param m = 2,5 kg"), Some(FoundHint::DecimalComma));
    assert_eq!(hint("param k = 2*3"), Some(FoundHint::ParamExpression));
    assert!(matches!(
        hint("param a = 9.81 m/s2"),
        Some(FoundHint::UnitPowerWithoutCaret { .. })
    ));
    assert!(matches!(
        hint("init x = 5 mm x' = 0"),
        Some(FoundHint::InitComma { .. })
    ));
}

#[test]
fn units_parse_alone_and_refuse_what_is_not_one() {
    assert!(parse_unit("N*s/m").is_ok());
    assert!(parse_unit("kg*m^2").is_ok());
    assert!(matches!(parse_unit("5 +"), Err(SyntaxError::NotAUnit(_))));
}

/// The grammar's keyword tokens (`kw_NAME = @{ "NAME" … }`), read from the file.
fn grammar_keywords() -> Vec<String> {
    let grammar = include_str!("../../grammar/vib.pest");
    grammar
        .lines()
        .filter_map(|line| {
            let rest = line.trim().strip_prefix("kw_")?;
            let (name, definition) = rest.split_once('=')?;
            let word = definition.split('"').nth(1)?;
            assert_eq!(name.trim(), word, "kw_{name} matches \"{word}\"");
            Some(word.to_string())
        })
        .collect()
}

#[test]
fn the_grammar_keywords_are_the_table_and_in() {
    let mut grammar = grammar_keywords();
    let mut table: Vec<String> = KEYWORDS.iter().map(|k| k.to_string()).collect();
    grammar.sort();
    table.sort();
    assert_eq!(grammar, table);
    for s in &STATEMENTS {
        let [keyword_rule, _, _] = rules_of(s.kind);
        assert!(is_keyword(keyword_rule));
        assert_eq!(format!("{keyword_rule:?}"), format!("kw_{}", s.keyword));
    }
}

#[test]
fn the_rust_identifier_class_is_the_grammars() {
    let grammar_says = |text: &str| {
        VibParser::parse(Rule::ident, text)
            .is_ok_and(|mut pairs| pairs.next().is_some_and(|pair| pair.as_str() == text))
    };
    // Every character of the Basic Multilingual Plane and a sample above it,
    // as a whole name and after a letter.
    let chars = (0u32..0x1_0000)
        .chain((0x1_0000..0x11_0000).step_by(97))
        .filter_map(char::from_u32);
    let mut checked = 0;
    for c in chars {
        let alone = c.to_string();
        assert_eq!(
            grammar_says(&alone),
            is_identifier(&alone),
            "{c:?} ({:X})",
            c as u32
        );
        let after = format!("a{c}");
        assert_eq!(
            grammar_says(&after),
            is_identifier(&after),
            "a{c:?} ({:X})",
            c as u32
        );
        checked += 1;
    }
    assert!(checked > 60_000);
    assert!(is_identifier("θ1") && is_identifier("m_s") && !is_identifier("1x"));
}
