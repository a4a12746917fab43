//! The identifier class, once: the grammar's `ident` rule (Unicode letters,
//! marks, digits and `_`, not starting with a digit) in Rust, with pest's
//! own tables of the Unicode categories so that the two cannot disagree (a
//! property test compares them on every kind of character).

/// A character that may start an identifier: `ASCII_ALPHA | LETTER | '_'`.
pub fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_' || (!c.is_ascii() && pest::unicode::LETTER(c))
}

/// A character that may continue an identifier:
/// `ASCII_ALPHANUMERIC | LETTER | MARK | NUMBER | '_'`.
pub fn is_ident_continue(c: char) -> bool {
    c.is_ascii_alphanumeric()
        || c == '_'
        || (!c.is_ascii()
            && (pest::unicode::LETTER(c) || pest::unicode::MARK(c) || pest::unicode::NUMBER(c)))
}

/// True when `text` is one whole identifier (keywords included).
pub fn is_identifier(text: &str) -> bool {
    let mut chars = text.chars();
    chars.next().is_some_and(is_ident_start) && chars.all(is_ident_continue)
}
