//! Property tests of `vib fmt` (`syntax::format_source`) on generated
//! models: whole files of valid statements with random white space and
//! comments between their tokens and between the statements, and token
//! soups that happen to parse. Whatever parses is formatted (the
//! formatter's own check never refuses it), formatting twice changes
//! nothing, and the formatted text parses to the same syntax tree.

use proptest::prelude::*;
use vib::syntax::{format_source, parse, print_file};

use crate::statements::{space, statement, token_soup};

/// The three properties, for a text that parses.
fn formats_soundly(text: &str) -> Result<(), TestCaseError> {
    let Ok(file) = parse(text) else {
        return Ok(());
    };
    let once = format_source(text);
    prop_assert!(once.is_ok(), "{text:?}: {once:?}");
    let once = once.unwrap_or_default();
    let twice = format_source(&once);
    prop_assert_eq!(twice.as_deref(), Ok(once.as_str()), "{:?}", text);
    let reparsed = parse(&once);
    prop_assert!(reparsed.is_ok(), "{text:?} formatted as {once:?}");
    if let Ok(reparsed) = reparsed {
        prop_assert_eq!(print_file(&reparsed), print_file(&file), "{:?}", text);
    }
    Ok(())
}

const BETWEEN: [&str; 6] = [
    "\n",
    "\n\n",
    " ",
    "\n\n\n# a comment\n",
    "  # after\n",
    "\n  # indented\n",
];

proptest! {
    #![proptest_config(crate::config(512))]

    #[test]
    fn generated_models_format_idempotently_to_the_same_tree(
        statements in prop::collection::vec(
            (statement(), prop::sample::select(&BETWEEN[..])),
            1..8,
        ),
        before in space(),
    ) {
        let mut text = before.to_string();
        for (statement, between) in statements {
            text.push_str(&statement);
            text.push_str(between);
        }
        prop_assert!(parse(&text).is_ok(), "{:?}", text);
        formats_soundly(&text)?;
    }

    #[test]
    fn token_soups_that_parse_format_soundly(text in token_soup()) {
        formats_soundly(&text)?;
    }
}
