//! The Rust export: no dependencies, clean under `-D warnings`.

use super::code::{Code, Prec, Syntax};
use super::{
    ExportError, Idents, Input, Plan, SIGN_NOTE, body, describe_point, header, literal,
    lower_triangle, param_comment,
};
use crate::symbolic::Fun;

const KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut",
    "pub", "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "type",
    "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "union", "f64", "usize",
    "std", "core",
];

const RESERVED: &[&str] = &[
    "state",
    "rate",
    "p",
    "t",
    "kinetic",
    "potential",
    "mass",
    "force",
    "pivot",
    "sum",
    "row",
    "col",
    "inner",
    "Params",
    "Equilibrium",
    "STATE_SIZE",
    "COORDINATES",
    "EQUILIBRIA",
    "initial_state",
    "rhs",
    "energy",
    "sign",
];

struct Rust;

impl Syntax for Rust {
    fn nan(&self) -> String {
        "f64::NAN".into()
    }
    fn infinity(&self) -> String {
        "f64::INFINITY".into()
    }
    fn pi(&self) -> String {
        "std::f64::consts::PI".into()
    }
    fn call(&self, f: Fun, argument: &Code) -> String {
        let method = match f {
            Fun::Sign => return format!("sign({})", argument.text),
            Fun::Ln => "ln",
            f => f.name(),
        };
        if argument.is_name() {
            format!("{}.{method}()", argument.text)
        } else {
            format!("f64::{method}({})", argument.text)
        }
    }
    fn sqrt(&self, argument: &Code) -> String {
        self.call_method("sqrt", argument)
    }
    fn powi(&self, base: &Code, k: i64) -> String {
        format!("f64::powi({}, {k})", base.text)
    }
    fn pow(&self, base: &Code, exponent: &Code) -> String {
        format!("f64::powf({}, {})", base.text, exponent.text)
    }
}

impl Rust {
    fn call_method(&self, method: &str, argument: &Code) -> String {
        if argument.is_name() {
            format!("{}.{method}()", argument.text)
        } else {
            format!("f64::{method}({})", argument.text)
        }
    }
}

fn number(x: f64) -> String {
    literal(x, "f64::NAN", "f64::INFINITY")
}

impl super::Statements for Rust {
    fn bind_state(&self, name: &str, i: usize) -> String {
        format!("    let {name} = state[{i}];\n")
    }
    fn bind_param(&self, name: &str, _key: &str) -> String {
        format!("    let {name} = p.{name};\n")
    }
    fn bind_local(&self, name: &str, value: &str) -> String {
        format!("    let {name}: f64 = {value};\n")
    }
}

/// The Rust source of a plan.
pub fn write(plan: &Plan) -> Result<String, ExportError> {
    let idents = Idents::new(plan, "Rust", KEYWORDS, RESERVED);
    let n = plan.n();
    let command = super::rerun_command(plan, "rust");
    let mut head = header(plan, &idents, "Rust (no dependencies)", &command);
    head.push(String::new());
    head.push(
        "Use: `mod model;` (this file as model.rs) or compile it as a library crate.".to_string(),
    );
    head.push("rhs sets q'' to NaN where M is singular.".to_string());
    let mut out = String::new();
    for line in &head {
        if line.is_empty() {
            out.push_str("//!\n");
        } else {
            out.push_str(&format!("//! {line}\n"));
        }
    }
    out.push_str("\n// The names follow the model (`Omega`, `k_T`), and a program need not use every item.\n#![allow(non_snake_case, non_upper_case_globals, dead_code)]\n\n");
    out.push_str(&format!(
        "/// Number of coordinates n; the state holds [q..., q'...].\npub const COORDINATES: usize = {n};\n/// Length of the state.\npub const STATE_SIZE: usize = {};\n\n",
        2 * n
    ));
    out.push_str("/// The parameters, in SI.\n#[derive(Debug, Clone, Copy, PartialEq)]\npub struct Params {\n");
    for (p, name) in plan.params.iter().zip(&idents.params) {
        out.push_str(&format!(
            "    /// {}\n    pub {name}: f64,\n",
            param_comment(p)
        ));
    }
    out.push_str("}\n\nimpl Default for Params {\n    /// The parameter values of the model.\n    fn default() -> Self {\n        Params {\n");
    for (p, name) in plan.params.iter().zip(&idents.params) {
        out.push_str(&format!("            {name}: {},\n", number(p.value)));
    }
    out.push_str("        }\n    }\n}\n\n");
    let mut state_names: Vec<String> = plan.coords.iter().map(|c| c.name.clone()).collect();
    state_names.extend(plan.coords.iter().map(|c| format!("{}'", c.name)));
    out.push_str(&format!(
        "/// The initial state of the model (its `init`; zeros where none is given): [{}].\npub fn initial_state() -> [f64; STATE_SIZE] {{\n    [{}]\n}}\n\n",
        state_names.join(", "),
        plan.initial.iter().map(|x| number(*x)).collect::<Vec<_>>().join(", ")
    ));
    let triangle = lower_triangle(plan);
    let mut roots: Vec<_> = triangle.iter().map(|&(_, _, m)| m).collect();
    roots.extend(plan.force.iter().copied());
    roots.extend(plan.constraints.gradient.iter().copied());
    roots.extend(plan.constraints.bias.iter().copied());
    let rhs = body(plan, &idents, &Rust, &roots)?;
    let energy = body(plan, &idents, &Rust, &[plan.kinetic, plan.potential])?;
    if rhs.uses_sign || energy.uses_sign {
        for line in SIGN_NOTE {
            out.push_str(&format!("/// {line}\n"));
        }
        out.push_str(
            "fn sign(x: f64) -> f64 {\n    if x == 0.0 { 0.0 } else { 1.0f64.copysign(x) }\n}\n\n",
        );
    }
    out.push_str("/// The rate of the state at time t: rate = [q', q''] with M(q) q'' = f(q, q', t).\n/// Where M is singular (not positive definite) q'' is NaN.\npub fn rhs(t: f64, state: &[f64], rate: &mut [f64], p: &Params) {\n");
    if !rhs.uses_time {
        out.push_str("    let _ = t;\n");
    }
    if !rhs.inputs.iter().any(|(_, i)| matches!(i, Input::Param(_))) {
        out.push_str("    let _ = p;\n");
    }
    super::statements(&rhs, &idents, &Rust, &mut out);
    out.push_str(&format!(
        "    rate[..{n}].copy_from_slice(&state[{n}..{}]);\n",
        2 * n
    ));
    let (mass_values, force_values) = rhs.results.split_at(triangle.len().min(rhs.results.len()));
    if let Some(code) = super::constrained::rhs_end(
        super::constrained::Target::Rust,
        plan,
        &triangle,
        &rhs.results,
    ) {
        out.push_str(&code);
    } else if n == 1 {
        let m = mass_values.first().cloned().unwrap_or_default();
        let f = force_values.first().cloned().unwrap_or_default();
        out.push_str(&format!(
            "    let mass: f64 = {m};\n    let force: f64 = {f};\n"
        ));
        out.push_str("    rate[1] = if mass > 0.0 && mass.is_finite() {\n        force / mass\n    } else {\n        f64::NAN // M is singular here\n    };\n}\n\n");
    } else {
        out.push_str(&format!(
            "    // M (lower triangle) and f.\n    let mut mass = [[0.0f64; {n}]; {n}];\n"
        ));
        for ((i, j, _), value) in triangle.iter().zip(mass_values) {
            out.push_str(&format!("    mass[{i}][{j}] = {value};\n"));
        }
        out.push_str(&format!(
            "    let mut force = [\n{}    ];\n",
            force_values
                .iter()
                .map(|v| format!("        {v},\n"))
                .collect::<String>()
        ));
        out.push_str(&format!(
            "    // M = L L^T in place (lower triangle), then L z = f and L^T q'' = z.
    for col in 0..{n} {{
        let mut pivot = mass[col][col];
        for inner in 0..col {{
            pivot -= mass[col][inner] * mass[col][inner];
        }}
        if !(pivot > 1e-300 && pivot.is_finite()) {{
            // M is singular here.
            rate[{n}..{size}].fill(f64::NAN);
            return;
        }}
        let pivot = pivot.sqrt();
        mass[col][col] = pivot;
        for row in col + 1..{n} {{
            let mut sum = mass[row][col];
            for inner in 0..col {{
                sum -= mass[row][inner] * mass[col][inner];
            }}
            mass[row][col] = sum / pivot;
        }}
    }}
    for row in 0..{n} {{
        let mut sum = force[row];
        for inner in 0..row {{
            sum -= mass[row][inner] * force[inner];
        }}
        force[row] = sum / mass[row][row];
    }}
    for row in (0..{n}).rev() {{
        let mut sum = force[row];
        for inner in row + 1..{n} {{
            sum -= mass[inner][row] * force[inner];
        }}
        force[row] = sum / mass[row][row];
    }}
    rate[{n}..{size}].copy_from_slice(&force);
}}

",
            size = 2 * n
        ));
    }
    let with_time = plan.energies_depend_on_time();
    out.push_str(&format!(
        "/// The kinetic energy T and the potential energy V at a state [J].\npub fn energy(state: &[f64], p: &Params{}) -> (f64, f64) {{\n",
        if with_time { ", t: f64" } else { "" }
    ));
    if !energy
        .inputs
        .iter()
        .any(|(_, i)| matches!(i, Input::State(_)))
    {
        out.push_str("    let _ = state;\n");
    }
    if !energy
        .inputs
        .iter()
        .any(|(_, i)| matches!(i, Input::Param(_)))
    {
        out.push_str("    let _ = p;\n");
    }
    if with_time && !energy.uses_time {
        out.push_str("    let _ = t;\n");
    }
    super::statements(&energy, &idents, &Rust, &mut out);
    out.push_str(&format!(
        "    let kinetic: f64 = {};\n    let potential: f64 = {};\n    (kinetic, potential)\n}}\n\n",
        energy.results.first().cloned().unwrap_or_default(),
        energy.results.get(1).cloned().unwrap_or_default()
    ));
    out.push_str("/// The linearisation M q'' + C q' + K (q - q0) = 0 about an equilibrium q0.\n#[derive(Debug, Clone, Copy, PartialEq)]\npub struct Equilibrium {\n    /// q0, in SI.\n    pub point: [f64; COORDINATES],\n    /// M\n    pub mass: [[f64; COORDINATES]; COORDINATES],\n    /// C\n    pub damping: [[f64; COORDINATES]; COORDINATES],\n    /// K\n    pub stiffness: [[f64; COORDINATES]; COORDINATES],\n}\n\n");
    out.push_str("/// Each equilibrium found in the coordinates' ranges, at the default parameter\n/// values (these constants do not follow changes of `Params`).\n");
    for note in &plan.equilibrium_notes {
        out.push_str(&format!("/// Note: {note}.\n"));
    }
    let matrix = |values: &[f64]| super::bracketed_matrix(values, n, number);
    out.push_str(&format!(
        "pub const EQUILIBRIA: [Equilibrium; {}] = [\n",
        plan.equilibria.len()
    ));
    for e in &plan.equilibria {
        out.push_str(&format!(
            "    // {}\n    Equilibrium {{\n",
            describe_point(plan, &e.point)
        ));
        out.push_str(&format!(
            "        point: [{}],\n",
            e.point
                .iter()
                .map(|x| number(*x))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        out.push_str(&format!("        mass: {},\n", matrix(&e.mass)));
        out.push_str(&format!("        damping: {},\n", matrix(&e.damping)));
        out.push_str(&format!("        stiffness: {},\n", matrix(&e.stiffness)));
        out.push_str("    },\n");
    }
    out.push_str("];\n");
    let _ = Prec::Atom;
    Ok(out)
}
