//! Characters that look like an ASCII one in a statement, each with the
//! fix a syntax error's hint gives.

/// Characters that look like an ASCII one, with the fix.
pub(super) const LOOKALIKES: [(&str, &str); 14] = [
    ("’", "a velocity is written with the ASCII apostrophe ': x'"),
    ("‘", "a velocity is written with the ASCII apostrophe ': x'"),
    ("′", "a velocity is written with the ASCII apostrophe ': x'"),
    ("´", "a velocity is written with the ASCII apostrophe ': x'"),
    ("`", "a velocity is written with the ASCII apostrophe ': x'"),
    (
        "“",
        "a title is written between ASCII double quotes: \"...\"",
    ),
    (
        "”",
        "a title is written between ASCII double quotes: \"...\"",
    ),
    ("½", "write fractions with '/': 1/2"),
    ("⅓", "write fractions with '/': 1/3"),
    ("¼", "write fractions with '/': 1/4"),
    ("¾", "write fractions with '/': 3/4"),
    ("·", "multiplication is written '*'"),
    ("×", "multiplication is written '*'"),
    (
        "\u{307}",
        "dot notation is not written: a velocity is x' (a prime)",
    ),
];
