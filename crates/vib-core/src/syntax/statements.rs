//! The one table of the language's statements: each statement's keyword,
//! kind, form and one-line meaning. The parser's keyword lists and its
//! "expected a statement" words, the checker's reserved words, the hints,
//! the editor's completion and the tests all read it; a tidy test holds
//! the grammar's keyword rules and docs/language.md against it. A new
//! statement is a row here, its rule in `grammar/vib.pest` (with its
//! `NAME_only` entry), its arm in the parser's `rules_of`, and the checker.

/// Which statement: the compiler-checked name of each row of [`STATEMENTS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Keyword {
    /// `model "TITLE"`
    Model,
    /// `param NAME = NUMBER [UNIT]`
    Param,
    /// `let NAME = EXPR`
    Let,
    /// `coord NAME [UNIT] [in [LO, HI]]`
    Coord,
    /// `kinetic EXPR`
    Kinetic,
    /// `potential EXPR`
    Potential,
    /// `dissipation EXPR`
    Dissipation,
    /// `force NAME = EXPR`
    Force,
    /// `constraint NAME: LHS = RHS`
    Constraint,
    /// `init NAME = Q, NAME' = Q, ...`
    Init,
}

/// One statement of the language.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StatementDef {
    /// Its kind.
    pub kind: Keyword,
    /// The word that starts it.
    pub keyword: &'static str,
    /// The next word is a name (declared, or the coordinate a force acts
    /// on), never the start of another statement: `let param = 1` is a
    /// reserved-word error, not two statements.
    pub names_next: bool,
    /// Its form, as docs/language.md heads its section.
    pub form: &'static str,
    /// What it means, in one line.
    pub summary: &'static str,
    /// A complete example.
    pub example: &'static str,
}

/// Every statement, in the order of the spec's table.
pub const STATEMENTS: [StatementDef; 10] = [
    StatementDef {
        kind: Keyword::Model,
        keyword: "model",
        names_next: false,
        form: "model \"TITLE\"",
        summary: "the model's title (at most once)",
        example: "model \"Spring and bolt\"",
    },
    StatementDef {
        kind: Keyword::Param,
        keyword: "param",
        names_next: true,
        form: "param NAME = NUMBER [UNIT]",
        summary: "a parameter: a literal number with an optional unit, stored in SI",
        example: "param k = 857.8 N/m",
    },
    StatementDef {
        kind: Keyword::Let,
        keyword: "let",
        names_next: true,
        form: "let NAME = EXPR",
        summary: "a named expression: a derived constant, or substituted where used",
        example: "let c_cr = 2*sqrt(k*m)",
    },
    StatementDef {
        kind: Keyword::Coord,
        keyword: "coord",
        names_next: true,
        form: "coord NAME [UNIT] [in [LO, HI]]",
        summary: "a generalized coordinate, its unit and where to look for equilibria",
        example: "coord x m in [-0.1, 0.1]",
    },
    StatementDef {
        kind: Keyword::Kinetic,
        keyword: "kinetic",
        names_next: false,
        form: "kinetic EXPR",
        summary: "a term of the kinetic energy T",
        example: "kinetic 1/2*m*x'^2",
    },
    StatementDef {
        kind: Keyword::Potential,
        keyword: "potential",
        names_next: false,
        form: "potential EXPR",
        summary: "a term of the potential energy V (no velocities)",
        example: "potential 1/2*k*x^2",
    },
    StatementDef {
        kind: Keyword::Dissipation,
        keyword: "dissipation",
        names_next: false,
        form: "dissipation EXPR",
        summary: "a term of Rayleigh's dissipation function D",
        example: "dissipation 1/2*c*x'^2",
    },
    StatementDef {
        kind: Keyword::Force,
        keyword: "force",
        names_next: true,
        form: "force NAME = EXPR",
        summary: "a generalized non-conservative force on a coordinate",
        example: "force x = F0*cos(w*t)",
    },
    StatementDef {
        kind: Keyword::Constraint,
        keyword: "constraint",
        names_next: true,
        form: "constraint NAME: LHS = RHS",
        summary: "a holonomic constraint LHS = RHS between coordinates, held by the multiplier λ_NAME",
        example: "constraint rod: x^2 + y^2 = l^2",
    },
    StatementDef {
        kind: Keyword::Init,
        keyword: "init",
        names_next: false,
        form: "init NAME = Q, NAME' = Q, ...",
        summary: "the initial state (missing values are 0)",
        example: "init x = 10 mm, x' = 0",
    },
];

/// The reserved words: the statement keywords, then `in`.
pub const KEYWORDS: [&str; STATEMENTS.len() + 1] = keywords();

const fn keywords() -> [&'static str; STATEMENTS.len() + 1] {
    let mut words = [""; STATEMENTS.len() + 1];
    let mut i = 0;
    while i < STATEMENTS.len() {
        words[i] = STATEMENTS[i].keyword;
        i += 1;
    }
    words[i] = "in";
    words
}

/// The statement that `keyword` starts.
pub fn statement(keyword: &str) -> Option<&'static StatementDef> {
    STATEMENTS.iter().find(|s| s.keyword == keyword)
}

/// The statement keywords as a sentence: "model, param, … or init".
pub fn keyword_list() -> String {
    let mut text = String::new();
    for (i, s) in STATEMENTS.iter().enumerate() {
        if i > 0 {
            text.push_str(if i + 1 == STATEMENTS.len() {
                " or "
            } else {
                ", "
            });
        }
        text.push_str(s.keyword);
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords_are_the_statements_then_in() {
        assert_eq!(KEYWORDS.len(), STATEMENTS.len() + 1);
        assert_eq!(KEYWORDS[0], "model");
        assert_eq!(KEYWORDS[STATEMENTS.len()], "in");
        assert_eq!(
            keyword_list(),
            "model, param, let, coord, kinetic, potential, dissipation, force, constraint or init"
        );
        for s in &STATEMENTS {
            assert!(s.form.starts_with(s.keyword), "{s:?}");
            assert!(s.example.starts_with(s.keyword), "{s:?}");
            assert_eq!(statement(s.keyword), Some(s));
        }
    }
}
