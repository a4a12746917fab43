//! Printing expressions as text (the form users read and the parser reads
//! back) and as LaTeX. The order of terms and factors is a display order, not
//! the store's internal one: acceleration terms first, then velocity terms,
//! then the rest; in a product, sums first, then constants in declaration
//! order, then functions, then coordinates and their derivatives.

use super::number::Num;
use super::store::{Fun, Id, Node, RANK_ACCELERATION, RANK_TIME, RANK_VELOCITY, Store, SymKind};

/// Output syntax.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Syntax {
    /// `m*l^2*θ'' + m*g*l*sin(θ)`
    Text,
    /// `m l^{2} \ddot{\theta} + m g l \sin\left(\theta\right)`
    Latex,
}

const PREC_SUM: u8 = 1;
const PREC_PRODUCT: u8 = 2;
const PREC_POWER: u8 = 3;

/// Formats a float so that it reads back to the same value
/// ([`crate::format::format_round_trip`]).
pub fn format_float(x: f64) -> String {
    crate::format::format_round_trip(x)
}

/// The display order of a term before its text ([`Store::display_key`]).
type DisplayKey = (u8, bool, u32, i64);

impl Store {
    /// The text form.
    pub fn text(&self, e: Id) -> String {
        Printer {
            store: self,
            syntax: Syntax::Text,
        }
        .expr(e, 0)
    }

    /// The LaTeX form.
    pub fn latex(&self, e: Id) -> String {
        Printer {
            store: self,
            syntax: Syntax::Latex,
        }
        .expr(e, 0)
    }

    /// Either form.
    pub fn print(&self, e: Id, syntax: Syntax) -> String {
        Printer {
            store: self,
            syntax,
        }
        .expr(e, 0)
    }

    /// The numeric coefficient and the other factors of a term, without interning.
    pub fn coefficient_and_factors(&self, e: Id) -> (Num, Vec<Id>) {
        match self.node(e) {
            Node::Num(n) => (*n, Vec::new()),
            Node::Mul(xs) => match self.node(xs[0]) {
                Node::Num(n) => (*n, xs[1..].to_vec()),
                _ => (Num::ONE, xs.to_vec()),
            },
            _ => (Num::ONE, vec![e]),
        }
    }

    /// Display group of a term in a sum: 0 acceleration, 1 velocity, 2 other motion, 3 constant.
    pub fn term_group(&self, e: Id) -> u8 {
        let r = self.max_rank(e);
        if r >= RANK_ACCELERATION {
            0
        } else if r >= RANK_VELOCITY {
            1
        } else if r >= RANK_TIME {
            2
        } else {
            3
        }
    }

    /// The display order of the terms of a sum.
    pub fn display_terms(&self, terms: &[Id]) -> Vec<Id> {
        self.display_terms_with_text(terms)
            .into_iter()
            .map(|(t, _)| t)
            .collect()
    }

    /// [`Store::display_terms`] with each term's text form (its sort key).
    fn display_terms_with_text(&self, terms: &[Id]) -> Vec<(Id, String)> {
        let has_motion = terms.iter().any(|&t| self.term_group(t) <= 1);
        let mut keyed: Vec<(DisplayKey, String, Id)> = terms
            .iter()
            .map(|&t| (self.display_key(t, has_motion), self.text(t), t))
            .collect();
        keyed.sort_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
        keyed.into_iter().map(|k| (k.2, k.1)).collect()
    }

    /// The first of [`Store::display_terms`] (None for no terms), printing
    /// only the terms tied with it on the key before the text.
    pub fn display_lead(&self, terms: &[Id]) -> Option<Id> {
        let has_motion = terms.iter().any(|&t| self.term_group(t) <= 1);
        let keys: Vec<DisplayKey> = terms
            .iter()
            .map(|&t| self.display_key(t, has_motion))
            .collect();
        let least = *keys.iter().min()?;
        let mut lead: Option<(String, Id)> = None;
        for (&t, key) in terms.iter().zip(&keys) {
            if *key != least {
                continue;
            }
            let text = self.text(t);
            // The earliest of equal texts, as the stable sort keeps it.
            if lead.as_ref().is_none_or(|(best, _)| text < *best) {
                lead = Some((text, t));
            }
        }
        lead.map(|(_, t)| t)
    }

    /// The display order of a term before its text: group (accelerations,
    /// velocities, other motion, constants), a negative constant last, the
    /// leading rank, the motion degree.
    fn display_key(&self, t: Id, has_motion: bool) -> DisplayKey {
        // Constants close a sum with velocities (`m*x'' + k*x - m*g`)
        // and open one without (`1 - cos(θ)`).
        let group = match self.term_group(t) {
            3 if !has_motion => 0,
            g => g + u8::from(!has_motion),
        };
        let (c, factors) = self.coefficient_and_factors(t);
        let constant = self.term_group(t) == 3;
        let negative = constant && c.is_negative();
        let lead = if constant {
            self.max_rank(t)
        } else {
            self.motion_rank(t)
        };
        (group, negative, lead, self.motion_degree(&factors))
    }

    /// The total integer power of the non-constant factors (`x^3` → 3, `sin(θ)*cos(θ)` → 2).
    fn motion_degree(&self, factors: &[Id]) -> i64 {
        factors
            .iter()
            .filter(|&&f| !self.is_constant(f))
            .map(|&f| match self.node(f) {
                Node::Pow(_, x) => self.as_num(*x).and_then(Num::as_integer).unwrap_or(1),
                _ => 1,
            })
            .sum()
    }

    /// For ordering motion terms: the rank of the highest derivative's coordinate.
    fn motion_rank(&self, e: Id) -> u32 {
        let top = self.max_rank(e);
        // Fold the class away so x1'' sorts with x1' and x1 by coordinate order.
        let class_base = if top >= RANK_ACCELERATION {
            RANK_ACCELERATION
        } else if top >= RANK_VELOCITY {
            RANK_VELOCITY
        } else if top >= RANK_TIME + 1_000_000 {
            RANK_TIME + 1_000_000
        } else {
            // Only time: a forcing term, printed after the coordinates' terms.
            return u32::MAX;
        };
        top - class_base
    }

    /// The function of a factor `f(a)` or `f(a)^n` (so `sin(θ)*cos(θ)` reads in [`Fun`]'s order).
    fn factor_function(&self, f: Id) -> Option<Fun> {
        let base = match self.node(f) {
            Node::Pow(b, _) => *b,
            _ => f,
        };
        match self.node(base) {
            Node::Call(fun, _) => Some(*fun),
            _ => None,
        }
    }

    fn factor_key(&self, f: Id) -> (u8, u32) {
        let base = match self.node(f) {
            Node::Pow(b, _) => *b,
            _ => f,
        };
        match self.node(base) {
            // Sums of constants lead (`(m + m_s/3)*x''`), sums of motion close (`m*g*l*(1 - cos(θ))`).
            Node::Add(_) if self.is_constant(base) => (0, self.min_rank(base)),
            Node::Add(_) => (5, self.min_rank(base)),
            Node::Sym(s) => {
                let sym = self.symbol(*s);
                match sym.kind {
                    SymKind::Constant | SymKind::Pi => (1, sym.rank),
                    _ => (4, sym.rank),
                }
            }
            _ => {
                if self.is_constant(base) {
                    (2, self.min_rank(base))
                } else {
                    (3, self.max_rank(base))
                }
            }
        }
    }
}

struct Printer<'a> {
    store: &'a Store,
    syntax: Syntax,
}

impl Printer<'_> {
    fn latex(&self) -> bool {
        self.syntax == Syntax::Latex
    }

    fn expr(&self, e: Id, context: u8) -> String {
        let s = self.store;
        match s.node(e) {
            Node::Num(n) => self.number(*n, context),
            Node::Sym(x) => self.symbol(*x),
            Node::Add(xs) => {
                let body = self.sum(xs);
                if context > PREC_SUM {
                    self.paren(&body)
                } else {
                    body
                }
            }
            Node::Mul(_) | Node::Pow(..) => {
                let (c, factors) = s.coefficient_and_factors(e);
                let body = if c.is_negative() {
                    format!("-{}", self.product(c.neg(), &factors))
                } else {
                    self.product(c, &factors)
                };
                let is_power = matches!(s.node(e), Node::Pow(..));
                let needs = if c.is_negative() {
                    context >= PREC_PRODUCT
                } else if is_power {
                    context >= PREC_POWER && !self.is_sqrt_form(e)
                } else {
                    context >= PREC_PRODUCT
                };
                if needs { self.paren(&body) } else { body }
            }
            Node::Call(f, a) => self.call(*f, *a),
        }
    }

    fn is_sqrt_form(&self, e: Id) -> bool {
        match self.store.node(e) {
            Node::Pow(_, x) => self.store.as_num(*x) == Some(Num::Rat(1, 2)),
            _ => false,
        }
    }

    fn paren(&self, body: &str) -> String {
        if self.latex() {
            format!("\\left({body}\\right)")
        } else {
            format!("({body})")
        }
    }

    fn sum(&self, xs: &[Id]) -> String {
        let s = self.store;
        let mut out = String::new();
        for (i, (t, text)) in s.display_terms_with_text(xs).into_iter().enumerate() {
            let (c, factors) = s.coefficient_and_factors(t);
            let negative = c.is_negative();
            let magnitude = if negative { c.neg() } else { c };
            let body = if !self.latex() && matches!(s.node(t), Node::Mul(_)) {
                // The text form of a product is its magnitude's, after a
                // minus sign when negative: the sort key already holds it.
                match text.strip_prefix('-') {
                    Some(rest) if negative => rest.to_string(),
                    _ => text,
                }
            } else if factors.is_empty() {
                self.number(magnitude, PREC_SUM)
            } else {
                self.product(magnitude, &factors)
            };
            match (i, negative) {
                (0, true) => {
                    out.push('-');
                    out.push_str(&body);
                }
                (0, false) => out.push_str(&body),
                (_, true) => {
                    out.push_str(" - ");
                    out.push_str(&body);
                }
                (_, false) => {
                    out.push_str(" + ");
                    out.push_str(&body);
                }
            }
        }
        out
    }

    /// A product with a non-negative coefficient.
    fn product(&self, c: Num, factors: &[Id]) -> String {
        let s = self.store;
        let mut numerator: Vec<(Id, Option<Num>)> = Vec::new();
        let mut denominator: Vec<(Id, Option<Num>)> = Vec::new();
        let mut sorted = factors.to_vec();
        sorted.sort_by(|&a, &b| {
            s.factor_key(a)
                .cmp(&s.factor_key(b))
                .then_with(|| s.factor_function(a).cmp(&s.factor_function(b)))
                .then_with(|| s.cmp_structure(a, b))
        });
        for f in sorted {
            match s.node(f) {
                Node::Pow(b, x) => match s.as_num(*x) {
                    Some(n) if n.is_negative() => denominator.push((*b, Some(n.neg()))),
                    _ if s.looks_negative(*x) && s.as_num(*x).is_none() => {
                        denominator.push((f, None));
                    }
                    _ => numerator.push((f, None)),
                },
                _ => numerator.push((f, None)),
            }
        }
        let (num_part, den_part) = match c {
            Num::Rat(p, q) => (
                (p != 1).then(|| p.to_string()),
                (q != 1).then(|| q.to_string()),
            ),
            Num::Float(x) => ((x != 1.0).then(|| format_float(x)), None),
        };
        let mut top: Vec<String> = Vec::new();
        if let Some(p) = num_part {
            top.push(if self.latex() {
                latex_number_text(&p)
            } else {
                p
            });
        }
        for (f, _) in &numerator {
            top.push(match s.node(*f) {
                Node::Pow(b, x) => self.general_power(*b, *x),
                _ => self.expr(*f, PREC_PRODUCT),
            });
        }
        let mut bottom: Vec<String> = Vec::new();
        if let Some(q) = den_part {
            bottom.push(q);
        }
        for (f, exponent) in &denominator {
            bottom.push(match exponent {
                Some(n) => self.power_text(*f, *n),
                None => self.negated_power(*f),
            });
        }
        let join = if self.latex() { " " } else { "*" };
        if self.latex() && !bottom.is_empty() {
            let t = if top.is_empty() {
                "1".to_string()
            } else {
                top.join(join)
            };
            return format!("\\frac{{{t}}}{{{}}}", bottom.join(join));
        }
        let t = if top.is_empty() {
            "1".to_string()
        } else {
            top.join(join)
        };
        let lone_sum = denominator.len() == 1
            && matches!(s.node(denominator[0].0), Node::Add(_))
            && denominator[0].1.is_some_and(|n| n.is_one());
        if lone_sum && bottom.len() == 2 {
            // `x/4/(a - 1)`: read back, `4*(a - 1)` would distribute the 4.
            return format!("{t}/{}/{}", bottom[0], bottom[1]);
        }
        if bottom.is_empty() {
            t
        } else if bottom.len() == 1 {
            format!("{t}/{}", bottom[0])
        } else {
            format!("{t}/({})", bottom.join(join))
        }
    }

    /// `b^x` where x looks negative and is not a number: printed as `b^(-x)` in a denominator.
    fn negated_power(&self, f: Id) -> String {
        let s = self.store;
        let Node::Pow(b, x) = s.node(f) else {
            return self.expr(f, PREC_POWER);
        };
        let (c, factors) = s.coefficient_and_factors(*x);
        let exponent = if factors.is_empty() {
            self.number(c.neg(), PREC_POWER)
        } else {
            let body = self.product(c.neg(), &factors);
            if factors.len() == 1 && c.neg().is_one() {
                body
            } else {
                self.paren(&body)
            }
        };
        let base = self.expr(*b, PREC_POWER);
        if self.latex() {
            format!("{base}^{{{exponent}}}")
        } else {
            format!("{base}^{exponent}")
        }
    }

    /// base^x for an exponent that is not negative.
    fn general_power(&self, base: Id, x: Id) -> String {
        if let Some(n) = self.store.as_num(x) {
            return self.power_text(base, n);
        }
        let b = self.expr(base, PREC_POWER);
        let e = self.expr(x, PREC_POWER);
        if self.latex() {
            format!("{b}^{{{e}}}")
        } else {
            format!("{b}^{e}")
        }
    }

    /// base^n for a positive number n.
    fn power_text(&self, base: Id, n: Num) -> String {
        if n.is_one() {
            return self.expr(base, PREC_PRODUCT);
        }
        if n == Num::Rat(1, 2) {
            return self.sqrt(base);
        }
        let b = self.expr(base, PREC_POWER);
        let exponent = self.number(n, PREC_POWER);
        if self.latex() {
            format!("{b}^{{{}}}", self.number(n, 0))
        } else {
            format!("{b}^{exponent}")
        }
    }

    fn sqrt(&self, base: Id) -> String {
        let inner = self.expr(base, 0);
        if self.latex() {
            format!("\\sqrt{{{inner}}}")
        } else {
            format!("sqrt({inner})")
        }
    }

    fn number(&self, n: Num, context: u8) -> String {
        match n {
            Num::Rat(p, 1) => {
                if p < 0 && context >= PREC_PRODUCT {
                    self.paren(&p.to_string())
                } else {
                    p.to_string()
                }
            }
            Num::Rat(p, q) => {
                if self.latex() {
                    let body = format!("\\frac{{{}}}{{{q}}}", p.abs());
                    if p < 0 { format!("-{body}") } else { body }
                } else {
                    let body = format!("{p}/{q}");
                    if context >= PREC_PRODUCT {
                        format!("({body})")
                    } else {
                        body
                    }
                }
            }
            Num::Float(x) => {
                let body = format_float(x);
                let body = if self.latex() {
                    latex_number_text(&body)
                } else {
                    body
                };
                if (x < 0.0 && context >= PREC_PRODUCT)
                    || (context >= PREC_POWER && body.contains('e'))
                {
                    self.paren(&body)
                } else {
                    body
                }
            }
        }
    }

    fn symbol(&self, x: super::store::SymId) -> String {
        let s = self.store;
        if !self.latex() {
            return s.symbol_display_name(x);
        }
        let sym = s.symbol(x);
        match sym.kind {
            SymKind::Velocity(_) => latex_decorated(&sym.name, "\\dot"),
            SymKind::Acceleration(_) => latex_decorated(&sym.name, "\\ddot"),
            SymKind::Pi => "\\pi".to_string(),
            _ => latex_name(&sym.name),
        }
    }

    fn call(&self, f: Fun, a: Id) -> String {
        let arg = self.expr(a, 0);
        if self.latex() {
            let name = match f {
                Fun::Sin
                | Fun::Cos
                | Fun::Tan
                | Fun::Sinh
                | Fun::Cosh
                | Fun::Tanh
                | Fun::Exp
                | Fun::Ln => {
                    format!("\\{}", f.name())
                }
                Fun::Asin => "\\arcsin".to_string(),
                Fun::Acos => "\\arccos".to_string(),
                Fun::Atan => "\\arctan".to_string(),
                Fun::Abs => return format!("\\left|{arg}\\right|"),
                Fun::Sign => "\\operatorname{sign}".to_string(),
            };
            format!("{name}\\left({arg}\\right)")
        } else {
            format!("{}({arg})", f.name())
        }
    }
}

fn latex_number_text(text: &str) -> String {
    match text.split_once('e') {
        Some((m, e)) => format!("{m} \\times 10^{{{e}}}"),
        None => text.to_string(),
    }
}

const GREEK: [(&str, char, &str); 24] = [
    ("alpha", 'α', "\\alpha"),
    ("beta", 'β', "\\beta"),
    ("gamma", 'γ', "\\gamma"),
    ("delta", 'δ', "\\delta"),
    ("epsilon", 'ε', "\\epsilon"),
    ("zeta", 'ζ', "\\zeta"),
    ("eta", 'η', "\\eta"),
    ("theta", 'θ', "\\theta"),
    ("iota", 'ι', "\\iota"),
    ("kappa", 'κ', "\\kappa"),
    ("lambda", 'λ', "\\lambda"),
    ("mu", 'μ', "\\mu"),
    ("nu", 'ν', "\\nu"),
    ("xi", 'ξ', "\\xi"),
    ("omicron", 'ο', "o"),
    ("rho", 'ρ', "\\rho"),
    ("sigma", 'σ', "\\sigma"),
    ("tau", 'τ', "\\tau"),
    ("upsilon", 'υ', "\\upsilon"),
    ("phi", 'φ', "\\phi"),
    ("chi", 'χ', "\\chi"),
    ("psi", 'ψ', "\\psi"),
    ("omega", 'ω', "\\omega"),
    ("Omega", 'Ω', "\\Omega"),
];

fn latex_word(word: &str) -> String {
    if let Some(g) = GREEK.iter().find(|g| g.0 == word) {
        return g.2.to_string();
    }
    let mut chars = word.chars();
    if let (Some(c), None) = (chars.next(), chars.next()) {
        if let Some(g) = GREEK.iter().find(|g| g.1 == c) {
            return g.2.to_string();
        }
        if c == 'π' {
            return "\\pi".to_string();
        }
        if c == 'Θ' {
            return "\\Theta".to_string();
        }
        if c == 'Φ' {
            return "\\Phi".to_string();
        }
        if c == 'Ψ' {
            return "\\Psi".to_string();
        }
        return c.to_string();
    }
    let mut out = String::new();
    for c in word.chars() {
        match GREEK.iter().find(|g| g.1 == c) {
            Some(g) => {
                out.push_str(g.2);
                out.push(' ');
            }
            None => out.push(c),
        }
    }
    format!("\\mathrm{{{}}}", out.trim_end())
}

/// A LaTeX name: Greek letters as commands, `m_s` → `m_{s}`, `θ1` → `\theta_{1}`.
pub fn latex_name(name: &str) -> String {
    latex_decorated(name, "")
}

/// A LaTeX name with an accent (`\dot`, `\ddot`) on its base, not its
/// subscript: `θ1` with `\dot` → `\dot{\theta}_{1}`.
pub fn latex_decorated(name: &str, accent: &str) -> String {
    let name = subscripts_written_out(name);
    let (base, sub) = latex_parts(&name);
    let base = if accent.is_empty() {
        base
    } else {
        format!("{accent}{{{base}}}")
    };
    match sub {
        Some(sub) => format!("{base}_{{{sub}}}"),
        None => base,
    }
}

/// The ASCII digit of a subscript digit (`₀` → `0`).
pub fn subscript_digit(c: char) -> Option<char> {
    let offset = u32::from(c).checked_sub(0x2080).filter(|d| *d < 10)?;
    char::from_digit(offset, 10)
}

/// `F₀` as `F_0` (subscript digits after a `_`), so that LaTeX sets it
/// `F_{0}` rather than a raw `\mathrm{F₀}`.
fn subscripts_written_out(name: &str) -> std::borrow::Cow<'_, str> {
    let digit = subscript_digit;
    if !name.chars().any(|c| digit(c).is_some()) {
        return std::borrow::Cow::Borrowed(name);
    }
    let mut out = String::with_capacity(name.len());
    for c in name.chars() {
        match digit(c) {
            Some(d) => {
                if !out.ends_with('_') && !out.contains('_') {
                    out.push('_');
                }
                out.push(d);
            }
            None => out.push(c),
        }
    }
    std::borrow::Cow::Owned(out)
}

fn latex_parts(name: &str) -> (String, Option<String>) {
    if let Some((base, sub)) = name.split_once('_') {
        let simple = sub.chars().count() == 1 || sub.chars().all(|c| c.is_ascii_digit());
        let sub_text = if simple || GREEK.iter().any(|g| g.0 == sub) {
            latex_word(sub)
        } else {
            format!("\\mathrm{{{}}}", sub.replace('_', "\\_"))
        };
        return (latex_word(base), Some(sub_text));
    }
    let digits_at = name
        .char_indices()
        .rev()
        .take_while(|(_, c)| c.is_ascii_digit())
        .last()
        .map(|(i, _)| i);
    match digits_at {
        Some(i) if i > 0 => (latex_word(&name[..i]), Some(name[i..].to_string())),
        _ => (latex_word(name), None),
    }
}
