//! Identifiers for the exported source: model names made identifiers of
//! the target language (Greek letters transliterated, `θ` → `theta`), kept
//! clear of the language's keywords and of the names the generated code
//! uses itself, and unique; every change is recorded for the file's header.

use std::collections::BTreeSet;

/// A model name that was changed on its way into the source, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Renamed {
    /// The name in the model.
    pub model: String,
    /// The identifier in the source.
    pub exported: String,
    /// Why (`transliterated`, `a keyword of Python`, `taken by …`).
    pub reason: String,
}

/// Hands out identifiers, each at most once.
#[derive(Debug, Clone)]
pub struct Names {
    taken: BTreeSet<String>,
    owners: std::collections::BTreeMap<String, String>,
    keywords: BTreeSet<&'static str>,
    language: &'static str,
    /// The changes made to model names, in the order they were made.
    pub renamed: Vec<Renamed>,
}

/// Greek letters (and the micro sign) by their usual Latin names.
const GREEK: &[(char, &str)] = &[
    ('α', "alpha"),
    ('β', "beta"),
    ('γ', "gamma"),
    ('δ', "delta"),
    ('ε', "epsilon"),
    ('ϵ', "epsilon"),
    ('ζ', "zeta"),
    ('η', "eta"),
    ('θ', "theta"),
    ('ϑ', "theta"),
    ('ι', "iota"),
    ('κ', "kappa"),
    ('λ', "lambda"),
    ('μ', "mu"),
    ('µ', "mu"),
    ('ν', "nu"),
    ('ξ', "xi"),
    ('ο', "omicron"),
    ('π', "pi"),
    ('ρ', "rho"),
    ('σ', "sigma"),
    ('ς', "sigma"),
    ('τ', "tau"),
    ('υ', "upsilon"),
    ('φ', "phi"),
    ('ϕ', "phi"),
    ('χ', "chi"),
    ('ψ', "psi"),
    ('ω', "omega"),
    ('Α', "Alpha"),
    ('Β', "Beta"),
    ('Γ', "Gamma"),
    ('Δ', "Delta"),
    ('Ε', "Epsilon"),
    ('Ζ', "Zeta"),
    ('Η', "Eta"),
    ('Θ', "Theta"),
    ('Ι', "Iota"),
    ('Κ', "Kappa"),
    ('Λ', "Lambda"),
    ('Μ', "Mu"),
    ('Ν', "Nu"),
    ('Ξ', "Xi"),
    ('Ο', "Omicron"),
    ('Π', "Pi"),
    ('Ρ', "Rho"),
    ('Σ', "Sigma"),
    ('Τ', "Tau"),
    ('Υ', "Upsilon"),
    ('Φ', "Phi"),
    ('Χ', "Chi"),
    ('Ψ', "Psi"),
    ('Ω', "Omega"),
];

/// An ASCII identifier for a model name: ASCII letters, digits and `_`
/// kept, Greek letters spelled out, subscript digits as `_` and the digit
/// (`F₀` → `F_0`), anything else as `u` and its code point in hex; a
/// leading digit gets a `_` before it.
pub fn transliterate(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for c in name.chars() {
        if c.is_ascii_alphanumeric() || c == '_' {
            out.push(c);
        } else if let Some((_, latin)) = GREEK.iter().find(|(g, _)| *g == c) {
            out.push_str(latin);
        } else if let Some(digit) = crate::symbolic::subscript_digit(c) {
            // `F₀` → `F_0`: the subscript as readers write it in ASCII.
            if !out.ends_with('_') {
                out.push('_');
            }
            out.push(digit);
        } else {
            out.push_str(&format!("u{:04x}", c as u32));
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    out
}

impl Names {
    /// An allocator for `language` (named in the header's reasons) whose
    /// `keywords` and `reserved` names (those the generated code uses
    /// itself) are never handed out.
    pub fn new(language: &'static str, keywords: &[&'static str], reserved: &[&str]) -> Names {
        Names {
            taken: reserved.iter().map(|s| s.to_string()).collect(),
            owners: reserved
                .iter()
                .map(|s| (s.to_string(), "the generated code".to_string()))
                .collect(),
            keywords: keywords.iter().copied().collect(),
            language,
            renamed: Vec::new(),
        }
    }

    /// The identifier of a model name (`what` says what it is, for the
    /// header); changes are recorded in [`Names::renamed`].
    pub fn model_name(&mut self, name: &str, what: &str) -> String {
        let base = transliterate(name);
        let mut reason = (base != name).then(|| "transliterated".to_string());
        let exported = if self.keywords.contains(base.as_str()) {
            reason = Some(format!("'{base}' is a keyword of {}", self.language));
            self.fresh(&format!("{base}_"))
        } else if self.taken.contains(&base) {
            let owner = self.owners.get(&base).cloned().unwrap_or_default();
            reason = Some(format!("'{base}' is taken by {owner}"));
            self.fresh(&format!("{base}_"))
        } else {
            self.fresh(&base)
        };
        self.owners
            .insert(exported.clone(), format!("{what} {name}"));
        if let Some(reason) = reason {
            self.renamed.push(Renamed {
                model: name.to_string(),
                exported: exported.clone(),
                reason,
            });
        }
        exported
    }

    /// `base`, or `base2`, `base3`, … : the first one not taken (and no keyword).
    pub fn fresh(&mut self, base: &str) -> String {
        let mut candidate = base.to_string();
        let mut k = 2;
        while self.taken.contains(&candidate) || self.keywords.contains(candidate.as_str()) {
            candidate = format!("{base}{k}");
            k += 1;
        }
        self.taken.insert(candidate.clone());
        self.owners
            .entry(candidate.clone())
            .or_insert_with(|| "the generated code".to_string());
        candidate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn greek_letters_are_spelled_out() {
        assert_eq!(transliterate("θ1"), "theta1");
        assert_eq!(transliterate("Ω"), "Omega");
        assert_eq!(transliterate("m_s"), "m_s");
        assert_eq!(transliterate("ω_n"), "omega_n");
        assert_eq!(transliterate("é"), "u00e9");
    }

    #[test]
    fn collisions_and_keywords_are_renamed_visibly() {
        let mut names = Names::new("Python", &["lambda"], &["state"]);
        assert_eq!(names.model_name("θ", "coordinate"), "theta");
        assert_eq!(names.model_name("theta", "parameter"), "theta_");
        assert_eq!(names.model_name("λ", "parameter"), "lambda_");
        assert_eq!(names.model_name("state", "parameter"), "state_");
        assert_eq!(names.renamed.len(), 4);
        assert!(names.renamed[1].reason.contains("coordinate θ"));
        assert!(names.renamed[2].reason.contains("keyword of Python"));
        assert_eq!(names.fresh("theta"), "theta2");
    }
}
