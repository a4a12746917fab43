//! The C99 export: `<math.h>` only, clean under `-Wall -Wextra -Werror`.

use super::code::{Code, Syntax};
use super::{
    ExportError, Idents, Input, Plan, SIGN_NOTE, body, describe_point, header, literal,
    lower_triangle, param_comment,
};
use crate::symbolic::Fun;

const KEYWORDS: &[&str] = &[
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "_Bool",
    "_Complex",
    "_Imaginary",
    // <math.h> names the generated code calls or a reader would expect to mean the function.
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "sinh",
    "cosh",
    "tanh",
    "exp",
    "log",
    "sqrt",
    "pow",
    "fabs",
    "copysign",
    "isfinite",
    "NAN",
    "INFINITY",
    "HUGE_VAL",
];

const RESERVED: &[&str] = &[
    "state",
    "rate",
    "p",
    "t",
    "T",
    "V",
    "mass",
    "force",
    "pivot",
    "sum",
    "row",
    "col",
    "inner",
    "vib_params",
    "vib_default_params",
    "vib_initial_state",
    "vib_rhs",
    "vib_energy",
    "vib_sign",
    "vib_equilibrium",
    "vib_equilibria",
    "VIB_STATE_SIZE",
    "VIB_COORDINATES",
    "VIB_EQUILIBRIUM_COUNT",
    "main",
];

struct C;

impl Syntax for C {
    fn nan(&self) -> String {
        "NAN".into()
    }
    fn infinity(&self) -> String {
        "INFINITY".into()
    }
    fn pi(&self) -> String {
        "3.141592653589793".into()
    }
    fn call(&self, f: Fun, argument: &Code) -> String {
        let name = match f {
            Fun::Ln => "log",
            Fun::Abs => "fabs",
            Fun::Sign => "vib_sign",
            f => f.name(),
        };
        format!("{name}({})", argument.text)
    }
    fn sqrt(&self, argument: &Code) -> String {
        format!("sqrt({})", argument.text)
    }
    fn powi(&self, base: &Code, k: i64) -> String {
        format!("pow({}, {})", base.text, self.number(k as f64))
    }
    fn pow(&self, base: &Code, exponent: &Code) -> String {
        format!("pow({}, {})", base.text, exponent.text)
    }
}

fn number(x: f64) -> String {
    literal(x, "NAN", "INFINITY")
}

fn comment_block(lines: &[String], indent: &str) -> String {
    let mut out = format!("{indent}/*\n");
    for line in lines {
        if line.is_empty() {
            out.push_str(&format!("{indent} *\n"));
        } else {
            out.push_str(&format!("{indent} * {}\n", line.replace("*/", "* /")));
        }
    }
    out.push_str(&format!("{indent} */\n"));
    out
}

impl super::Statements for C {
    fn bind_state(&self, name: &str, i: usize) -> String {
        format!("    const double {name} = state[{i}];\n")
    }
    fn bind_param(&self, name: &str, _key: &str) -> String {
        format!("    const double {name} = p->{name};\n")
    }
    fn bind_local(&self, name: &str, value: &str) -> String {
        format!("    const double {name} = {value};\n")
    }
}

/// The C source of a plan.
pub fn write(plan: &Plan) -> Result<String, ExportError> {
    let idents = Idents::new(plan, "C", KEYWORDS, RESERVED);
    let n = plan.n();
    let mut out = String::new();
    let command = super::rerun_command(plan, "c");
    let mut head = header(plan, &idents, "C99 (<math.h> only)", &command);
    head.push(String::new());
    head.push(
        "Use: compile it with your program (cc -std=c99 ... -lm), or #include it in".to_string(),
    );
    head.push("exactly one file. vib_rhs returns non-zero where M is singular.".to_string());
    out.push_str(&comment_block(&head, ""));
    out.push_str("\n#include <math.h>\n\n");
    out.push_str(&format!("/* Number of coordinates n; the state holds [q..., q'...]. */\n#define VIB_COORDINATES {n}\n#define VIB_STATE_SIZE {}\n\n", 2 * n));

    // Parameters.
    out.push_str("/* The parameters, in SI. */\ntypedef struct {\n");
    if plan.params.is_empty() {
        out.push_str("    int no_parameters; /* the model has none; C needs a member */\n");
    }
    for (p, name) in plan.params.iter().zip(&idents.params) {
        out.push_str(&format!("    double {name}; /* {} */\n", param_comment(p)));
    }
    out.push_str("} vib_params;\n\n");
    out.push_str("/* The parameter values of the model. */\nvib_params vib_default_params(void)\n{\n    vib_params p;\n");
    if plan.params.is_empty() {
        out.push_str("    p.no_parameters = 0;\n");
    }
    for (p, name) in plan.params.iter().zip(&idents.params) {
        out.push_str(&format!("    p.{name} = {};\n", number(p.value)));
    }
    out.push_str("    return p;\n}\n\n");

    // Initial state.
    out.push_str("/* The initial state of the model (its `init`; zeros where none is given). */\nvoid vib_initial_state(double *state)\n{\n");
    let mut state_names: Vec<String> = plan.coords.iter().map(|c| c.name.clone()).collect();
    state_names.extend(plan.coords.iter().map(|c| format!("{}'", c.name)));
    for (i, (value, name)) in plan.initial.iter().zip(&state_names).enumerate() {
        out.push_str(&format!(
            "    state[{i}] = {}; /* {name} */\n",
            number(*value)
        ));
    }
    out.push_str("}\n\n");

    // Right-hand side.
    let mut roots: Vec<_> = lower_triangle(plan).iter().map(|&(_, _, m)| m).collect();
    roots.extend(plan.force.iter().copied());
    roots.extend(plan.constraints.gradient.iter().copied());
    roots.extend(plan.constraints.bias.iter().copied());
    let rhs = body(plan, &idents, &C, &roots)?;
    let energy = body(plan, &idents, &C, &[plan.kinetic, plan.potential])?;
    if rhs.uses_sign || energy.uses_sign {
        let lines: Vec<String> = SIGN_NOTE.iter().map(|s| s.to_string()).collect();
        out.push_str(&comment_block(&lines, ""));
        out.push_str("static double vib_sign(double x)\n{\n    return x == 0.0 ? 0.0 : copysign(1.0, x);\n}\n\n");
    }
    out.push_str("/*\n * The rate of the state at time t: rate = [q', q''] with M(q) q'' = f(q, q', t).\n * Returns 0, or 1 where M is singular (not positive definite) at this state.\n */\n");
    out.push_str(
        "int vib_rhs(double t, const double *state, double *rate, const vib_params *p)\n{\n",
    );
    if !rhs.uses_time {
        out.push_str("    (void)t;\n");
    }
    if !rhs.inputs.iter().any(|(_, i)| matches!(i, Input::Param(_))) {
        out.push_str("    (void)p;\n");
    }
    super::statements(&rhs, &idents, &C, &mut out);
    for i in 0..n {
        out.push_str(&format!("    rate[{i}] = state[{}];\n", n + i));
    }
    let triangle = lower_triangle(plan);
    let (mass_values, force_values) = rhs.results.split_at(triangle.len().min(rhs.results.len()));
    if let Some(code) =
        super::constrained::rhs_end(super::constrained::Target::C, plan, &triangle, &rhs.results)
    {
        out.push_str(&code);
    } else if n == 1 {
        let m = mass_values.first().cloned().unwrap_or_default();
        let f = force_values.first().cloned().unwrap_or_default();
        out.push_str(&format!(
            "    const double mass = {m};\n    const double force = {f};\n"
        ));
        out.push_str("    if (!(mass > 0.0) || !isfinite(mass)) {\n        return 1; /* M is singular here */\n    }\n");
        out.push_str("    rate[1] = force / mass;\n    return 0;\n}\n\n");
    } else {
        out.push_str(&format!("    /* M (lower triangle) and f. */\n    double mass[{n}][{n}];\n    double force[{n}];\n"));
        for ((i, j, _), value) in triangle.iter().zip(mass_values) {
            out.push_str(&format!("    mass[{i}][{j}] = {value};\n"));
        }
        for (i, value) in force_values.iter().enumerate() {
            out.push_str(&format!("    force[{i}] = {value};\n"));
        }
        out.push_str(&format!(
            "    /* M = L L^T in place (lower triangle), then L z = f and L^T q'' = z. */
    for (int col = 0; col < {n}; ++col) {{
        double pivot = mass[col][col];
        for (int inner = 0; inner < col; ++inner) {{
            pivot -= mass[col][inner] * mass[col][inner];
        }}
        if (!(pivot > 1e-300) || !isfinite(pivot)) {{
            return 1; /* M is singular here */
        }}
        pivot = sqrt(pivot);
        mass[col][col] = pivot;
        for (int row = col + 1; row < {n}; ++row) {{
            double sum = mass[row][col];
            for (int inner = 0; inner < col; ++inner) {{
                sum -= mass[row][inner] * mass[col][inner];
            }}
            mass[row][col] = sum / pivot;
        }}
    }}
    for (int row = 0; row < {n}; ++row) {{
        double sum = force[row];
        for (int inner = 0; inner < row; ++inner) {{
            sum -= mass[row][inner] * force[inner];
        }}
        force[row] = sum / mass[row][row];
    }}
    for (int row = {last}; row >= 0; --row) {{
        double sum = force[row];
        for (int inner = row + 1; inner < {n}; ++inner) {{
            sum -= mass[inner][row] * force[inner];
        }}
        force[row] = sum / mass[row][row];
        rate[{n} + row] = force[row];
    }}
    return 0;
}}

",
            last = n - 1
        ));
    }

    // Energies.
    let with_time = plan.energies_depend_on_time();
    out.push_str("/* The kinetic energy T and the potential energy V at a state [J]. */\n");
    out.push_str(&format!(
        "void vib_energy(const double *state, const vib_params *p, double *T, double *V{})\n{{\n",
        if with_time { ", double t" } else { "" }
    ));
    if !energy
        .inputs
        .iter()
        .any(|(_, i)| matches!(i, Input::State(_)))
    {
        out.push_str("    (void)state;\n");
    }
    if !energy
        .inputs
        .iter()
        .any(|(_, i)| matches!(i, Input::Param(_)))
    {
        out.push_str("    (void)p;\n");
    }
    if with_time && !energy.uses_time {
        out.push_str("    (void)t;\n");
    }
    super::statements(&energy, &idents, &C, &mut out);
    let t_value = energy.results.first().cloned().unwrap_or_default();
    let v_value = energy.results.get(1).cloned().unwrap_or_default();
    out.push_str(&format!("    *T = {t_value};\n    *V = {v_value};\n}}\n"));

    // Linearisation.
    out.push_str(
        "\n/*\n * The linearisation M q'' + C q' + K (q - q0) = 0 about each equilibrium q0\n * found in the coordinates' ranges, at the default parameter values (these\n * constants do not follow changes of vib_params).\n",
    );
    for note in &plan.equilibrium_notes {
        out.push_str(&format!(" * Note: {note}.\n"));
    }
    out.push_str(&format!(
        " */\n#define VIB_EQUILIBRIUM_COUNT {}\n\ntypedef struct {{\n    double point[{n}];\n    double mass[{n}][{n}];\n    double damping[{n}][{n}];\n    double stiffness[{n}][{n}];\n}} vib_equilibrium;\n",
        plan.equilibria.len()
    ));
    if !plan.equilibria.is_empty() {
        out.push_str("\nconst vib_equilibrium vib_equilibria[VIB_EQUILIBRIUM_COUNT] = {\n");
        let matrix = |values: &[f64]| -> String {
            let rows: Vec<String> = values
                .chunks(n.max(1))
                .map(|row| {
                    format!(
                        "{{{}}}",
                        row.iter()
                            .map(|x| number(*x))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })
                .collect();
            format!("{{{}}}", rows.join(", "))
        };
        for e in &plan.equilibria {
            out.push_str(&format!(
                "    {{ /* {} */\n",
                describe_point(plan, &e.point)
            ));
            out.push_str(&format!(
                "        {{{}}},\n",
                e.point
                    .iter()
                    .map(|x| number(*x))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            out.push_str(&format!("        {}, /* M */\n", matrix(&e.mass)));
            out.push_str(&format!("        {}, /* C */\n", matrix(&e.damping)));
            out.push_str(&format!("        {}, /* K */\n", matrix(&e.stiffness)));
            out.push_str("    },\n");
        }
        out.push_str("};\n");
    }
    Ok(out)
}
