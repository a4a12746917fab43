//! Located errors as rendering data ([`Diagnostic`]: message, span, hint,
//! secondary [`Label`]s, a stable `code` naming the typed error it was made
//! from) and their rendering in the format of spec §2:
//! `FILE:LINE:COL: error: MESSAGE`, the source line, a caret line, a hint.
//! Also did-you-mean suggestions by edit distance. The typed errors live in
//! their stages (`syntax::SyntaxError`, `model::CheckProblem`); this module
//! knows none of them.

use crate::span::Span;

/// Whether a diagnostic is about the model or about how vib was called.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum DiagnosticKind {
    /// An error in the model file (exit status 1).
    #[default]
    Model,
    /// A usage error, such as `--set` of an unknown parameter (exit status 2);
    /// its span means nothing.
    Usage,
    /// A warning about a model that checks: printed, never a reason to stop.
    Warning,
}

/// A second place a diagnostic points at, as data: "first declared" at
/// the span of the first declaration. Rendered as `MESSAGE at LINE:COL`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Label {
    /// Where.
    pub span: Span,
    /// What is there, without the location (`first declared`).
    pub message: String,
}

/// One error, located in the source.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Diagnostic {
    /// What is wrong, one line, no trailing period.
    pub message: String,
    /// Where (byte range; empty for a point).
    pub span: Span,
    /// A suggestion, if one helps.
    pub hint: Option<String>,
    /// Other places that explain the error ("first declared here").
    pub labels: Vec<Label>,
    /// Model or usage error.
    pub kind: DiagnosticKind,
    /// A stable name of the kind of error (`unknown-name`,
    /// `syntax-unexpected`): the `code` of the typed error it was made
    /// from (`syntax::SyntaxError`, `model::CheckProblem`); empty when none.
    pub code: &'static str,
}

impl Diagnostic {
    /// A model error at `span`.
    pub fn error(message: impl Into<String>, span: Span) -> Diagnostic {
        Diagnostic {
            message: message.into(),
            span,
            hint: None,
            labels: Vec::new(),
            kind: DiagnosticKind::Model,
            code: "",
        }
    }

    /// A warning at `span` (rendered as `FILE:LINE:COL: warning: MESSAGE`).
    pub fn warning(message: impl Into<String>, span: Span) -> Diagnostic {
        Diagnostic {
            kind: DiagnosticKind::Warning,
            ..Diagnostic::error(message, span)
        }
    }

    /// A usage error (not located in the file).
    pub fn usage(message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            message: message.into(),
            span: Span::default(),
            hint: None,
            labels: Vec::new(),
            kind: DiagnosticKind::Usage,
            code: "",
        }
    }

    /// The same diagnostic with a stable code naming its kind.
    pub fn with_code(mut self, code: &'static str) -> Diagnostic {
        self.code = code;
        self
    }

    /// The same diagnostic with a hint.
    pub fn with_hint(mut self, hint: impl Into<String>) -> Diagnostic {
        self.hint = Some(hint.into());
        self
    }

    /// The same diagnostic pointing also at `span` (`first declared`).
    pub fn with_label(mut self, span: Span, message: impl Into<String>) -> Diagnostic {
        self.labels.push(Label {
            span,
            message: message.into(),
        });
        self
    }

    /// The hint line as rendered for `source`: the labels as `MESSAGE at
    /// LINE:COL`, then the hint, joined by `; `.
    pub fn hint_text(&self, source: &str) -> Option<String> {
        let mut parts: Vec<String> = self
            .labels
            .iter()
            .map(|label| {
                let (line, col) = line_col(source, label.span.start);
                format!("{} at {line}:{col}", label.message)
            })
            .collect();
        parts.extend(self.hint.clone());
        (!parts.is_empty()).then(|| parts.join("; "))
    }

    /// True for a usage error.
    pub fn is_usage(&self) -> bool {
        self.kind == DiagnosticKind::Usage
    }
}

/// 1-based line and column (in characters) of a byte offset; offsets inside
/// a character or past the end are clamped.
pub fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let offset = clamp_to_char_boundary(source, offset);
    let (line_index, line) = line_of(source, offset);
    let line_start = line.start;
    let column = source
        .get(line_start..offset)
        .map_or(0, |text| text.chars().count());
    (line_index + 1, column + 1)
}

/// The 0-based index of the line holding byte `offset` (a char boundary)
/// and its byte range, its `\n` included.
fn line_of(source: &str, offset: usize) -> (usize, std::ops::Range<usize>) {
    let before = source.get(..offset).unwrap_or(source);
    let index = before.bytes().filter(|&b| b == b'\n').count();
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    let end = source
        .get(offset..)
        .and_then(|rest| rest.find('\n'))
        .map_or(source.len(), |i| offset + i + 1);
    (index, start..end)
}

fn clamp_to_char_boundary(source: &str, offset: usize) -> usize {
    let mut offset = offset.min(source.len());
    while offset > 0 && !source.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// Renders diagnostics, sorted by position, each as
///
/// ```text
/// FILE:LINE:COL: error: MESSAGE
/// 3 | potential 1/2*kk*x^2
///   |               ^^
///   = hint: did you mean 'k'?
/// ```
///
/// Every block ends with a newline; blocks are separated by a blank line.
pub fn render(file_name: &str, source: &str, diagnostics: &[Diagnostic]) -> String {
    let mut sorted: Vec<&Diagnostic> = diagnostics.iter().collect();
    sorted.sort_by_key(|d| (d.span.start, d.span.end));
    let blocks: Vec<String> = sorted
        .iter()
        .map(|d| render_one(file_name, source, d))
        .collect();
    blocks.join("\n")
}

fn render_one(file_name: &str, source: &str, diagnostic: &Diagnostic) -> String {
    let start = clamp_to_char_boundary(source, diagnostic.span.start);
    let (line, column) = line_col(source, start);
    let severity = match diagnostic.kind {
        DiagnosticKind::Warning => "warning",
        DiagnosticKind::Model | DiagnosticKind::Usage => "error",
    };
    let mut out = format!(
        "{file_name}:{line}:{column}: {severity}: {}\n",
        diagnostic.message
    );
    let (_, line_range) = line_of(source, start);
    let line_text = source
        .get(line_range.start..line_range.end)
        .unwrap_or("")
        .trim_end_matches(['\n', '\r']);
    let gutter = line.to_string();
    let pad = " ".repeat(gutter.len());
    // A very long line is shown around the span only.
    let (shown, before) = window(line_text, column - 1);
    let end = clamp_to_char_boundary(source, diagnostic.span.end.max(start));
    let span_chars = source
        .get(start..end.min(line_range.end))
        .map_or(0, |s| s.trim_end_matches(['\n', '\r']).chars().count());
    let width = span_chars.clamp(1, shown.chars().count().saturating_sub(before).max(1));
    out.push_str(&format!("{gutter} | {}\n", expand_tabs(&shown)));
    let lead: String = shown
        .chars()
        .take(before)
        .map(|c| if c == '\t' { "    " } else { " " })
        .collect();
    out.push_str(&format!("{pad} | {lead}{}\n", "^".repeat(width)));
    if let Some(hint) = diagnostic.hint_text(source) {
        out.push_str(&format!("{pad} = hint: {hint}\n"));
    }
    out
}

/// At most this many characters of a source line are shown.
const MAX_SHOWN: usize = 120;

/// The part of `line` to show, and the column of the span's start in it.
fn window(line: &str, column: usize) -> (String, usize) {
    let count = line.chars().count();
    if count <= MAX_SHOWN {
        return (line.to_string(), column);
    }
    let first = column.saturating_sub(MAX_SHOWN / 2);
    let shown: String = line.chars().skip(first).take(MAX_SHOWN).collect();
    (shown, column - first)
}

fn expand_tabs(text: &str) -> String {
    text.replace('\t', "    ")
}

/// Edit distance between two strings, by characters: insertions,
/// deletions, substitutions and swaps of neighbours each count one (the
/// optimal string alignment distance, by `strsim`).
pub fn edit_distance(a: &str, b: &str) -> usize {
    strsim::osa_distance(a, b)
}

/// The crate's one did-you-mean (names, functions, units, `--set` names,
/// CSV columns): the candidate nearest to `word` when it is near enough (a
/// third of the word's length, at least one edit; a candidate differing
/// only in case is nearest); ties go to the earlier candidate. Words over
/// 64 characters are not compared, which bounds the cost on hostile input.
pub fn suggest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    let length = word.chars().count();
    if length > 64 {
        return None;
    }
    let limit = (length / 3).max(1);
    let mut best: Option<(usize, &str)> = None;
    for candidate in candidates {
        if candidate == word || candidate.chars().count() > 64 {
            continue;
        }
        let distance = if candidate.to_lowercase() == word.to_lowercase() {
            0
        } else {
            edit_distance(word, candidate)
        };
        if distance <= limit && best.is_none_or(|(d, _)| distance < d) {
            best = Some((distance, candidate));
        }
    }
    best.map(|(_, c)| c.to_string())
}

/// Greek letters and their Latin spellings, small letters first; `θ` and
/// `theta` are the same name to a reader, so did-you-mean treats them so.
const GREEK: [(&str, &str); 38] = [
    ("α", "alpha"),
    ("β", "beta"),
    ("γ", "gamma"),
    ("δ", "delta"),
    ("ε", "epsilon"),
    ("ϵ", "epsilon"),
    ("ζ", "zeta"),
    ("η", "eta"),
    ("θ", "theta"),
    ("ϑ", "theta"),
    ("ι", "iota"),
    ("κ", "kappa"),
    ("λ", "lambda"),
    ("μ", "mu"),
    ("ν", "nu"),
    ("ξ", "xi"),
    ("ο", "omicron"),
    ("π", "pi"),
    ("ρ", "rho"),
    ("σ", "sigma"),
    ("τ", "tau"),
    ("υ", "upsilon"),
    ("φ", "phi"),
    ("ϕ", "phi"),
    ("χ", "chi"),
    ("ψ", "psi"),
    ("ω", "omega"),
    ("Γ", "Gamma"),
    ("Δ", "Delta"),
    ("Θ", "Theta"),
    ("Λ", "Lambda"),
    ("Ξ", "Xi"),
    ("Π", "Pi"),
    ("Σ", "Sigma"),
    ("Φ", "Phi"),
    ("Ψ", "Psi"),
    ("Ω", "Omega"),
    ("µ", "mu"),
];

/// A name with every Greek letter spelt out (`θ1` → `theta1`): the common
/// form of `θ1` and `theta1`.
fn spelt_out(name: &str) -> String {
    let mut out = String::with_capacity(name.len() + 8);
    for c in name.chars() {
        let mut buffer = [0u8; 4];
        let letter: &str = c.encode_utf8(&mut buffer);
        match GREEK.iter().find(|(greek, _)| *greek == letter) {
            Some((_, latin)) => out.push_str(latin),
            None => out.push(c),
        }
    }
    out
}

/// The candidate that is `word` in another spelling of its Greek letters
/// (`θ` for `theta`, `theta1` for `θ1`, `Omega` for `Ω`), if there is one.
pub fn same_name_in_greek_or_latin<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    let spelt = spelt_out(word);
    candidates
        .into_iter()
        .find(|candidate| *candidate != word && spelt_out(candidate) == spelt)
        .map(str::to_string)
}

/// `word` lower-cased with its accents taken off (`Café` → `cafe`): two
/// names that differ only in case or accent have the same folded form.
fn folded(word: &str) -> String {
    use unicode_normalization::UnicodeNormalization;
    use unicode_normalization::char::is_combining_mark;
    word.nfd()
        .filter(|c| !is_combining_mark(*c))
        .collect::<String>()
        .to_lowercase()
}

/// The did-you-mean of an undeclared name, only where it is plausible
/// (spec §4, "Hints"): a candidate that differs only in case or accent, is
/// the same Greek letter spelt out (`θ` ↔ `theta`), or is within one edit
/// and at least three characters long. `c` is not offered `k`.
pub fn plausible_name<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str> + Clone,
) -> Option<String> {
    let word_folded = folded(word);
    let others = || candidates.clone().into_iter().filter(|c| *c != word);
    others()
        .find(|c| folded(c) == word_folded)
        .map(str::to_string)
        .or_else(|| same_name_in_greek_or_latin(word, candidates.clone()))
        .or_else(|| {
            others()
                .find(|c| c.chars().count() >= 3 && edit_distance(word, c) <= 1)
                .map(str::to_string)
        })
}

/// Did-you-mean for a name: the same name spelt with or without Greek
/// letters first, else the nearest by [`suggest`].
pub fn suggest_name<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str> + Clone,
) -> Option<String> {
    same_name_in_greek_or_latin(word, candidates.clone()).or_else(|| suggest(word, candidates))
}

/// Letters written with a dot (or two) above for a time derivative, and the
/// letter under it: `ẋ` is x with one dot (a velocity), `ẍ` with two.
const DOTTED: [(char, char, u8); 13] = [
    ('ẋ', 'x', 1),
    ('ẍ', 'x', 2),
    ('ẏ', 'y', 1),
    ('ÿ', 'y', 2),
    ('ż', 'z', 1),
    ('ṡ', 's', 1),
    ('ṙ', 'r', 1),
    ('ṗ', 'p', 1),
    ('ḣ', 'h', 1),
    ('ẇ', 'w', 1),
    ('ẅ', 'w', 2),
    ('ȧ', 'a', 1),
    ('ṫ', 't', 1),
];

/// A name written in dot notation (`ẋ`, `ẍ`, `θ̇`, `θ̈`): the name without
/// its dots and how many dots it had. Only a trailing dotted letter counts.
pub fn dot_notation(name: &str) -> Option<(String, u8)> {
    let mut chars: Vec<char> = name.chars().collect();
    let last = *chars.last()?;
    // Combining dot above (U+0307) and diaeresis (U+0308).
    let dots = match last {
        '\u{307}' => Some(1),
        '\u{308}' => Some(2),
        _ => None,
    };
    if let Some(dots) = dots {
        chars.pop();
        let base: String = chars.into_iter().collect();
        return (!base.is_empty()).then_some((base, dots));
    }
    let (_, letter, dots) = DOTTED.iter().find(|(dotted, _, _)| *dotted == last)?;
    chars.pop();
    chars.push(*letter);
    Some((chars.into_iter().collect(), *dots))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_edits() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("θ", "θ1"), 1);
    }

    #[test]
    fn greek_letters_match_their_spelt_out_names() {
        assert_eq!(suggest_name("θ", ["g", "theta"]).as_deref(), Some("theta"));
        assert_eq!(suggest_name("theta", ["g", "θ"]).as_deref(), Some("θ"));
        assert_eq!(
            suggest_name("θ1", ["theta1", "θ2"]).as_deref(),
            Some("theta1")
        );
        assert_eq!(suggest_name("Omega", ["ω", "Ω"]).as_deref(), Some("Ω"));
        assert_eq!(suggest_name("phi", ["ϕ"]).as_deref(), Some("ϕ"));
        assert_eq!(suggest_name("kk", ["k"]).as_deref(), Some("k"));
    }

    #[test]
    fn dot_notation_is_read_as_derivatives() {
        assert_eq!(dot_notation("ẋ"), Some(("x".to_string(), 1)));
        assert_eq!(dot_notation("ẍ"), Some(("x".to_string(), 2)));
        assert_eq!(dot_notation("θ\u{307}"), Some(("θ".to_string(), 1)));
        assert_eq!(dot_notation("x1"), None);
        assert_eq!(dot_notation("\u{307}"), None);
    }

    #[test]
    fn suggestions_pick_the_nearest_name() {
        assert_eq!(suggest("kk", ["m", "k", "c"]).as_deref(), Some("k"));
        assert_eq!(suggest("theat", ["theta", "x"]).as_deref(), Some("theta"));
        assert_eq!(suggest("zzzz", ["theta", "x"]), None);
    }

    #[test]
    fn line_and_column_count_characters() {
        let source = "coord θ rad\nkinetic θ'^2";
        assert_eq!(line_col(source, 0), (1, 1));
        let offset = source.find("kinetic").unwrap_or(0);
        assert_eq!(line_col(source, offset), (2, 1));
        let theta = source.rfind('θ').unwrap_or(0);
        assert_eq!(line_col(source, theta), (2, 9));
        let after = source.find("rad").unwrap_or(0);
        assert_eq!(line_col(source, after), (1, 9));
    }

    #[test]
    fn render_has_the_spec_format() {
        let source = "param k = 1\npotential 1/2*kk*x^2\n";
        let start = source.find("kk").unwrap_or(0);
        let d = Diagnostic::error(
            "unknown name 'kk'",
            Span {
                start,
                end: start + 2,
            },
        )
        .with_hint("did you mean 'k'?");
        let text = render("a.vib", source, &[d]);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines.first().copied(),
            Some("a.vib:2:15: error: unknown name 'kk'")
        );
        assert_eq!(lines.get(1).copied(), Some("2 | potential 1/2*kk*x^2"));
        assert_eq!(lines.get(2).copied(), Some("  |               ^^"));
        assert_eq!(lines.get(3).copied(), Some("  = hint: did you mean 'k'?"));
    }
}
