//! `vib export`: the equations of motion as one self-contained source file
//! in C, Python or Rust, for other integrators. Each file holds the
//! parameters (SI, named, as defaults), the state layout [q…, q'…], the
//! initial state, the right-hand side with the mass matrix solved inside
//! (the closed form for one coordinate, a Cholesky solve written out for
//! more), T and V, and M, C, K at each equilibrium as constants.
//!
//! The plan (`vib_core::analysis::export_plan`, a stage of the analysis)
//! gathers the pieces; [`code`] writes expressions as straight-line
//! code (shared subterms once, sin and cos once, no `pow` for small integer
//! powers); one module per language prints the file.

mod c;
pub mod code;
mod constrained;
pub mod names;
mod python;
mod rust;

use std::collections::BTreeSet;

use crate::analysis::export_plan as plan;
pub use crate::analysis::export_plan::{Plan, PlanError, plan};
use crate::mechanics::MechanicsError;
use code::{Block, Syntax, Unexportable, block};
use names::{Names, Renamed};

/// Why a model cannot be exported.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExportError {
    /// The model could not be derived.
    #[error("{0}")]
    Derive(#[from] MechanicsError),
    /// A derived constant is nested deeper than the exporter recurses.
    #[error("a derived constant is nested more than {limit} levels deep")]
    TooDeep {
        /// The deepest nesting exported.
        limit: usize,
    },
    /// A derived constant's definition broke the checked model's invariants
    /// (it names no constant, or depends on the state): a bug in vib.
    #[error("internal error: a derived constant {what}")]
    BadConstant {
        /// What is wrong with it.
        what: &'static str,
    },
    /// An expression cannot be written in the target language.
    #[error("{0}")]
    Code(#[from] Unexportable),
}

impl From<PlanError> for ExportError {
    fn from(e: PlanError) -> Self {
        match e {
            PlanError::Derive(e) => ExportError::Derive(e),
            PlanError::TooDeep { limit } => ExportError::TooDeep { limit },
            PlanError::BadConstant { what } => ExportError::BadConstant { what },
        }
    }
}

use crate::model::Model;
use crate::symbolic::{FxMap, Id, SymId, SymKind};

/// A target language.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Language {
    /// C99 with `<math.h>` only.
    C,
    /// Python 3 with the standard library only.
    Python,
    /// Rust without dependencies.
    Rust,
}

/// The exported source of a checked model; `source_name` is the model
/// file's name as given (for the header).
pub fn export(model: &Model, source_name: &str, language: Language) -> Result<String, ExportError> {
    let plan = plan(model, source_name)?;
    export_plan(&plan, language)
}

/// The exported source of a plan.
pub fn export_plan(plan: &Plan, language: Language) -> Result<String, ExportError> {
    match language {
        Language::C => c::write(plan),
        Language::Python => python::write(plan),
        Language::Rust => rust::write(plan),
    }
}

/// Where a symbol's value comes from inside a generated function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Input {
    /// `state[i]`
    State(usize),
    /// The parameter with this index.
    Param(usize),
}

/// The identifiers of one exported file.
#[derive(Debug, Clone)]
pub(crate) struct Idents {
    pub params: Vec<String>,
    pub lets: Vec<String>,
    pub coords: Vec<String>,
    pub velocities: Vec<String>,
    /// Every symbol's identifier (time as `t`).
    pub by_symbol: FxMap<SymId, String>,
    /// Model names changed on the way.
    pub renamed: Vec<Renamed>,
    /// The allocator, for the locals of the functions.
    pub names: Names,
}

impl Idents {
    /// Names the model's symbols for a language with these keywords and
    /// the names its generated code uses itself.
    pub fn new(
        plan: &Plan,
        language: &'static str,
        keywords: &[&'static str],
        reserved: &[&str],
    ) -> Idents {
        let mut names = Names::new(language, keywords, reserved);
        let mut by_symbol = FxMap::default();
        let coords: Vec<String> = plan
            .coords
            .iter()
            .map(|c| names.model_name(&c.name, "coordinate"))
            .collect();
        let params: Vec<String> = plan
            .params
            .iter()
            .map(|p| names.model_name(&p.name, "parameter"))
            .collect();
        let lets: Vec<String> = plan
            .lets
            .iter()
            .map(|l| names.model_name(&l.name, "constant"))
            .collect();
        let velocities: Vec<String> = coords
            .iter()
            .map(|c| names.fresh(&format!("{c}_dot")))
            .collect();
        for (i, c) in plan.coords.iter().enumerate() {
            by_symbol.insert(c.position, coords[i].clone());
            by_symbol.insert(c.velocity, velocities[i].clone());
        }
        for (p, name) in plan.params.iter().zip(&params) {
            by_symbol.insert(p.symbol, name.clone());
        }
        for (l, name) in plan.lets.iter().zip(&lets) {
            by_symbol.insert(l.symbol, name.clone());
        }
        if let Some(t) = plan.time {
            by_symbol.insert(t, "t".to_string());
        }
        Idents {
            params,
            lets,
            coords,
            velocities,
            by_symbol,
            renamed: names.renamed.clone(),
            names,
        }
    }
}

/// A derived constant computed inside a function.
#[derive(Debug, Clone, Default)]
pub(crate) struct LetCode {
    /// Its own locals.
    pub locals: Vec<(String, String)>,
    /// Its identifier.
    pub name: String,
    /// Its value.
    pub value: String,
}

/// The body of one generated function: the inputs it reads, the derived
/// constants it computes, its locals and its results.
#[derive(Debug, Clone, Default)]
pub(crate) struct Body {
    /// `(identifier, where from)`, state first, then parameters.
    pub inputs: Vec<(String, Input)>,
    /// Derived constants in declaration order.
    pub lets: Vec<LetCode>,
    /// Locals of the results.
    pub locals: Vec<(String, String)>,
    /// One value per root.
    pub results: Vec<String>,
    /// True when the code reads `t`.
    pub uses_time: bool,
    /// True when the code calls the sign helper.
    pub uses_sign: bool,
}

/// How a language spells the statements of a function body: binding an
/// input, and a computed local. The walk over a [`Body`] is [`statements`].
pub(crate) trait Statements {
    /// `name = state[i]` for state entry `i`.
    fn bind_state(&self, name: &str, i: usize) -> String;
    /// `name = <parameter>`, where `key` is the parameter's exported name.
    fn bind_param(&self, name: &str, key: &str) -> String;
    /// `name = value` for a computed local (a derived constant or a shared subterm).
    fn bind_local(&self, name: &str, value: &str) -> String;
}

/// The statements that bind a body's inputs (the state, then the
/// parameters) and compute its derived constants and locals, one a line.
pub(crate) fn statements(
    body: &Body,
    idents: &Idents,
    language: &dyn Statements,
    out: &mut String,
) {
    for (name, input) in &body.inputs {
        let line = match input {
            Input::State(i) => language.bind_state(name, *i),
            Input::Param(i) => {
                let key = idents.params.get(*i).map_or(name.as_str(), String::as_str);
                language.bind_param(name, key)
            }
        };
        out.push_str(&line);
    }
    for constant in &body.lets {
        for (local, value) in &constant.locals {
            out.push_str(&language.bind_local(local, value));
        }
        out.push_str(&language.bind_local(&constant.name, &constant.value));
    }
    for (local, value) in &body.locals {
        out.push_str(&language.bind_local(local, value));
    }
}

/// A row-major n×n matrix as nested brackets, `[[a, b], [c, d]]` (Python
/// lists, Rust arrays), each number spelt by `number`.
pub(crate) fn bracketed_matrix(values: &[f64], n: usize, number: fn(f64) -> String) -> String {
    let rows: Vec<String> = values
        .chunks(n.max(1))
        .map(|row| {
            let entries: Vec<String> = row.iter().map(|x| number(*x)).collect();
            format!("[{}]", entries.join(", "))
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

/// Writes `roots` as the body of a function.
pub(crate) fn body(
    plan: &Plan,
    idents: &Idents,
    syntax: &dyn Syntax,
    roots: &[Id],
) -> Result<Body, ExportError> {
    let mut names = idents.names.clone();
    let store = &plan.store;
    let lookup = |s: SymId| -> Option<String> {
        match store.symbol(s).kind {
            SymKind::Pi => Some(syntax.pi()),
            _ => idents.by_symbol.get(&s).cloned(),
        }
    };
    let main: Block = block(store, roots, syntax, &mut names, &lookup)?;
    let mut symbols: BTreeSet<SymId> = main.symbols.clone();
    let mut uses_sign = main.uses_sign;
    // The derived constants used, with those their definitions use.
    let mut needed = vec![false; plan.lets.len()];
    for (i, l) in plan.lets.iter().enumerate().rev() {
        if symbols.contains(&l.symbol) {
            needed[i] = true;
            let mut inner = names.clone();
            let b = block(store, &[l.definition], syntax, &mut inner, &lookup)?;
            symbols.extend(b.symbols.iter().copied());
        }
    }
    let mut lets = Vec::new();
    for (i, l) in plan.lets.iter().enumerate() {
        if needed[i] {
            let b = block(store, &[l.definition], syntax, &mut names, &lookup)?;
            uses_sign |= b.uses_sign;
            let value = b.roots.first().cloned().unwrap_or_default();
            lets.push(LetCode {
                locals: b.locals,
                name: idents.lets[i].clone(),
                value,
            });
        }
    }
    let n = plan.n();
    let mut inputs = Vec::new();
    for (i, c) in plan.coords.iter().enumerate() {
        if symbols.contains(&c.position) {
            inputs.push((idents.coords[i].clone(), Input::State(i)));
        }
    }
    for (i, c) in plan.coords.iter().enumerate() {
        if symbols.contains(&c.velocity) {
            inputs.push((idents.velocities[i].clone(), Input::State(n + i)));
        }
    }
    for (i, p) in plan.params.iter().enumerate() {
        if symbols.contains(&p.symbol) {
            inputs.push((idents.params[i].clone(), Input::Param(i)));
        }
    }
    Ok(Body {
        inputs,
        lets,
        locals: main.locals,
        results: main.roots,
        uses_time: plan.time.is_some_and(|t| symbols.contains(&t)),
        uses_sign,
    })
}

/// The lower triangle of M, row by row: (i, j, id) with j ≤ i.
pub(crate) fn lower_triangle(plan: &Plan) -> Vec<(usize, usize, Id)> {
    let n = plan.n();
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..=i {
            if let Some(&m) = plan.mass.get(i * n + j) {
                out.push((i, j, m));
            }
        }
    }
    out
}

/// A number for data (round trip, always with a point or an exponent).
pub(crate) fn literal(x: f64, nan: &str, infinity: &str) -> String {
    if x.is_nan() {
        return nan.to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 {
            infinity.to_string()
        } else {
            format!("-{infinity}")
        };
    }
    let text = format!("{:?}", x + 0.0);
    if text.contains(['.', 'e', 'E']) {
        text
    } else {
        format!("{text}.0")
    }
}

/// Equations longer than this (in all) are left out of the header.
const MAX_HEADER_EQUATIONS: usize = 2_000;

/// The header lines shared by every language (without comment markers).
pub(crate) fn header(plan: &Plan, idents: &Idents, language: &str, command: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let title = plan
        .title
        .as_ref()
        .map(|t| format!(" \"{t}\""))
        .unwrap_or_default();
    lines.push(format!(
        "The equations of motion of {}{title}, exported by vib {} as {language}.",
        plan.source_name,
        env!("CARGO_PKG_VERSION")
    ));
    lines.push(format!(
        "Generated: re-run `{command}` after changing the model."
    ));
    lines.push(String::new());
    let total: usize = plan.equations.iter().map(|e| e.len()).sum();
    if total <= MAX_HEADER_EQUATIONS {
        lines.push("Equations of motion (Lagrange):".to_string());
        for e in &plan.equations {
            lines.push(format!("    {e}"));
        }
    } else {
        lines.push(format!(
            "The {} equations of motion are too long for this header ({total} characters): `vib eom` prints them.",
            plan.equations.len()
        ));
    }
    lines.push(String::new());
    let n = plan.n();
    let mut layout: Vec<String> = idents.coords.clone();
    layout.extend(idents.velocities.iter().cloned());
    lines.push(format!(
        "State ({} values, SI): [{}]",
        2 * n,
        layout.join(", ")
    ));
    for (i, c) in plan.coords.iter().enumerate() {
        let unit = if c.si_unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", c.si_unit)
        };
        let rate_unit = if c.si_unit.is_empty() {
            " [1/s]".to_string()
        } else {
            format!(" [{}/s]", c.si_unit)
        };
        lines.push(format!(
            "    state[{i}] = {} ({}){unit}, state[{}] = {} ({}'){rate_unit}",
            idents.coords[i],
            c.name,
            n + i,
            idents.velocities[i],
            c.name,
        ));
    }
    lines.push(format!(
        "The rate is [q', q'']: the mass matrix M(q) is solved inside ({}).",
        if n == 1 {
            "q'' = f/M"
        } else {
            "Cholesky, M being symmetric positive definite where the coordinates are regular"
        }
    ));
    if !idents.renamed.is_empty() {
        lines.push(String::new());
        lines.push("Names changed on the way from the model:".to_string());
        for r in &idents.renamed {
            lines.push(format!("    {} -> {} ({})", r.model, r.exported, r.reason));
        }
    }
    if plan.energies_depend_on_time() {
        lines.push(String::new());
        lines.push(
            "T or V depends on t in this model: the energy function takes t as its last argument."
                .to_string(),
        );
    }
    lines
}

/// The comment on the sign helper.
pub(crate) const SIGN_NOTE: [&str; 3] = [
    "sign(x): -1, 0 or 1 (copysign with 0 at 0), as in the model's Coulomb friction.",
    "A plain integrator chatters where a friction contact sticks: stick-slip needs",
    "event handling (vib simulate does it; docs/language.md, Coulomb friction).",
];

/// The point of an equilibrium for a comment: `θ = 0 rad, x = 0.1 m`.
pub(crate) fn describe_point(plan: &Plan, point: &[f64]) -> String {
    plan.coords
        .iter()
        .zip(point)
        .map(|(c, v)| {
            let unit = if c.si_unit.is_empty() {
                String::new()
            } else {
                format!(" {}", c.si_unit)
            };
            format!("{} = {}{unit}", c.name, literal(*v, "nan", "inf"))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// A parameter's comment: its SI unit and its declaration where that differs.
pub(crate) fn param_comment(p: &plan::ParamEntry) -> String {
    let unit = if p.si_unit.is_empty() {
        "dimensionless".to_string()
    } else {
        p.si_unit.clone()
    };
    match &p.declared {
        Some(declared) => format!("{} [{unit}] (declared {declared})", p.name),
        None => format!("{} [{unit}]", p.name),
    }
}

/// The command that writes the file again.
pub(crate) fn rerun_command(plan: &Plan, language: &str) -> String {
    if plan.source_name == "<stdin>" {
        format!("vib export - --lang {language} < MODEL.vib")
    } else {
        format!("vib export {} --lang {language}", plan.source_name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exported(source: &str, language: Language) -> String {
        let model = crate::model::check_source(source, &[]).unwrap_or_else(|e| panic!("{e:?}"));
        export(&model, "test.vib", language).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn small_powers_are_products_and_shared_terms_are_computed_once() {
        let source = "param k = 2\ncoord x\ncoord y\n\
                      kinetic x'^2/2 + y'^2/2\n\
                      potential k*x^4/4 + (x - y)^2 + sin(x - y) + cos(x - y) + x^7 + sqrt(1 + y^2)\n";
        let c = exported(source, Language::C);
        assert!(!c.contains("pow(x, 4"), "{c}");
        assert!(c.contains("x*x*x"), "{c}");
        assert!(
            c.contains("pow(x, 6.0)") || c.contains("pow(x, 7.0)"),
            "{c}"
        );
        // sin and cos of x - y: one local each, x - y once.
        let rhs =
            &c[c.find("int vib_rhs").unwrap_or(0)..c.find("void vib_energy").unwrap_or(c.len())];
        assert_eq!(rhs.matches("sin(").count(), 1, "{rhs}");
        assert_eq!(rhs.matches("cos(").count(), 1, "{rhs}");
        assert_eq!(rhs.matches("x - y").count(), 1, "{rhs}");
        assert!(rhs.contains("sqrt("), "{rhs}");
    }

    #[test]
    fn time_in_the_energies_adds_a_time_argument() {
        let source = "param w = 3 1/s\nparam A = 0.1 m\nparam k = 2 N/m\nparam m = 1 kg\ncoord x m\n\
                      let Y = A*sin(w*t)\nkinetic m*x'^2/2\npotential k*(x - Y)^2/2\n";
        let c = exported(source, Language::C);
        assert!(c.contains("double *T, double *V, double t)"), "{c}");
        let python = exported(source, Language::Python);
        assert!(
            python.contains("def energy(state, p=PARAMS, t=0.0):"),
            "{python}"
        );
        let rust = exported(source, Language::Rust);
        assert!(
            rust.contains("pub fn energy(state: &[f64], p: &Params, t: f64)"),
            "{rust}"
        );
    }

    #[test]
    fn friction_exports_the_plain_sign_with_its_caveat() {
        let source = "param m = 1 kg\nparam k = 100 N/m\nparam F = 1 N\ncoord x m\n\
                      kinetic m*x'^2/2\npotential k*x^2/2\nforce x = -F*sign(x')\n";
        for language in [Language::C, Language::Python, Language::Rust] {
            let text = exported(source, language);
            assert!(text.contains("copysign"), "{text}");
            assert!(text.contains("stick-slip needs"), "{text}");
        }
        let without = exported("coord x\nkinetic x'^2/2\npotential x^2/2\n", Language::C);
        assert!(
            !without.contains("vib_sign"),
            "an unused helper would warn: {without}"
        );
    }

    #[test]
    fn derived_constants_follow_the_parameters() {
        let source = "param m = 2 kg\nparam k = 8 N/m\nlet c = 2*sqrt(k*m)/10\ncoord x m\n\
                      kinetic m*x'^2/2\npotential k*x^2/2\ndissipation c*x'^2/2\n";
        let python = exported(source, Language::Python);
        assert!(python.contains("c = "), "{python}");
        assert!(
            python.contains("math.sqrt(k*m)") || python.contains("math.sqrt(m*k)"),
            "{python}"
        );
        assert!(
            !python.contains("\"c\":"),
            "a derived constant is no parameter: {python}"
        );
    }
}
