//! The Python export: the standard library only (`math`), shaped for
//! `scipy.integrate.solve_ivp(lambda t, y: rhs(t, y), …)`.

use super::code::{Code, Syntax};
use super::{
    ExportError, Idents, Plan, SIGN_NOTE, body, describe_point, header, literal, lower_triangle,
    param_comment,
};
use crate::symbolic::Fun;

const KEYWORDS: &[&str] = &[
    "False", "None", "True", "and", "as", "assert", "async", "await", "break", "class", "continue",
    "def", "del", "elif", "else", "except", "finally", "for", "from", "global", "if", "import",
    "in", "is", "lambda", "nonlocal", "not", "or", "pass", "raise", "return", "try", "while",
    "with", "yield", "match", "case", "type",
];

const RESERVED: &[&str] = &[
    "math",
    "state",
    "rate",
    "p",
    "t",
    "T",
    "V",
    "mass",
    "force",
    "pivot",
    "total",
    "row",
    "col",
    "inner",
    "PARAMS",
    "STATE_SIZE",
    "COORDINATES",
    "INITIAL_STATE",
    "EQUILIBRIA",
    "rhs",
    "energy",
    "sign",
    "range",
    "float",
    "len",
    "list",
    "abs",
    "ZeroDivisionError",
    "ValueError",
];

struct Python;

impl Syntax for Python {
    fn nan(&self) -> String {
        "math.nan".into()
    }
    fn infinity(&self) -> String {
        "math.inf".into()
    }
    fn pi(&self) -> String {
        "math.pi".into()
    }
    fn call(&self, f: Fun, argument: &Code) -> String {
        match f {
            Fun::Sign => format!("sign({})", argument.text),
            Fun::Ln => format!("math.log({})", argument.text),
            Fun::Abs => format!("math.fabs({})", argument.text),
            f => format!("math.{}({})", f.name(), argument.text),
        }
    }
    fn sqrt(&self, argument: &Code) -> String {
        format!("math.sqrt({})", argument.text)
    }
    fn powi(&self, base: &Code, k: i64) -> String {
        format!("{}**{k}", base.at(super::code::Prec::Atom))
    }
    fn pow(&self, base: &Code, exponent: &Code) -> String {
        format!("math.pow({}, {})", base.text, exponent.text)
    }
}

fn number(x: f64) -> String {
    literal(x, "math.nan", "math.inf")
}

impl super::Statements for Python {
    fn bind_state(&self, name: &str, i: usize) -> String {
        format!("    {name} = state[{i}]\n")
    }
    fn bind_param(&self, name: &str, key: &str) -> String {
        format!("    {name} = p[\"{key}\"]\n")
    }
    fn bind_local(&self, name: &str, value: &str) -> String {
        format!("    {name} = {value}\n")
    }
}

/// The Python source of a plan.
pub fn write(plan: &Plan) -> Result<String, ExportError> {
    let idents = Idents::new(plan, "Python", KEYWORDS, RESERVED);
    let n = plan.n();
    let command = super::rerun_command(plan, "python");
    let mut head = header(plan, &idents, "Python (standard library only)", &command);
    head.push(String::new());
    head.push("Use, e.g. with SciPy:".to_string());
    head.push(
        "    sol = scipy.integrate.solve_ivp(lambda t, y: rhs(t, y), (0.0, 10.0), INITIAL_STATE)"
            .to_string(),
    );
    head.push("rhs raises ZeroDivisionError where M is singular.".to_string());
    let mut out = String::from("\"\"\"");
    for (i, line) in head.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str(&line.replace('\\', "\\\\").replace("\"\"\"", "\\\"\\\"\\\""));
    }
    out.push_str("\n\"\"\"\n\nimport math\n\n");
    out.push_str(&format!("# Number of coordinates n; the state holds [q..., q'...].\nCOORDINATES = {n}\nSTATE_SIZE = {}\n\n", 2 * n));
    out.push_str("# The parameters, in SI.\nPARAMS = {\n");
    for (p, name) in plan.params.iter().zip(&idents.params) {
        out.push_str(&format!(
            "    \"{name}\": {},  # {}\n",
            number(p.value),
            param_comment(p)
        ));
    }
    out.push_str("}\n\n");
    let mut state_names: Vec<String> = plan.coords.iter().map(|c| c.name.clone()).collect();
    state_names.extend(plan.coords.iter().map(|c| format!("{}'", c.name)));
    out.push_str(&format!(
        "# The initial state of the model (its `init`; zeros where none is given): [{}].\nINITIAL_STATE = [{}]\n\n",
        state_names.join(", "),
        plan.initial.iter().map(|x| number(*x)).collect::<Vec<_>>().join(", ")
    ));

    let triangle = lower_triangle(plan);
    let mut roots: Vec<_> = triangle.iter().map(|&(_, _, m)| m).collect();
    roots.extend(plan.force.iter().copied());
    roots.extend(plan.constraints.gradient.iter().copied());
    roots.extend(plan.constraints.bias.iter().copied());
    let rhs = body(plan, &idents, &Python, &roots)?;
    let energy = body(plan, &idents, &Python, &[plan.kinetic, plan.potential])?;
    if rhs.uses_sign || energy.uses_sign {
        out.push_str("\ndef sign(x):\n    \"\"\"");
        out.push_str(&SIGN_NOTE.join("\n    "));
        out.push_str("\n    \"\"\"\n    return 0.0 if x == 0.0 else math.copysign(1.0, x)\n\n");
    }
    out.push_str("\ndef rhs(t, state, p=PARAMS):\n");
    out.push_str(
        "    \"\"\"The rate [q', q''] of the state at time t, with M(q) q'' = f(q, q', t).\"\"\"\n",
    );
    super::statements(&rhs, &idents, &Python, &mut out);
    let (mass_values, force_values) = rhs.results.split_at(triangle.len().min(rhs.results.len()));
    let velocities: Vec<String> = (0..n).map(|i| format!("state[{}]", n + i)).collect();
    if let Some(code) = super::constrained::rhs_end(
        super::constrained::Target::Python,
        plan,
        &triangle,
        &rhs.results,
    ) {
        out.push_str(&code);
    } else if n == 1 {
        let m = mass_values.first().cloned().unwrap_or_default();
        let f = force_values.first().cloned().unwrap_or_default();
        out.push_str(&format!("    mass = {m}\n    force = {f}\n"));
        out.push_str("    if not (mass > 0.0 and math.isfinite(mass)):\n        raise ZeroDivisionError(f\"the mass matrix is singular at t = {t}\")\n");
        out.push_str(&format!("    return [{}, force / mass]\n", velocities[0]));
    } else {
        out.push_str(&format!(
            "    # M (lower triangle) and f.\n    mass = [[0.0] * {n} for row in range({n})]\n"
        ));
        for ((i, j, _), value) in triangle.iter().zip(mass_values) {
            out.push_str(&format!("    mass[{i}][{j}] = {value}\n"));
        }
        out.push_str(&format!(
            "    force = [\n{}    ]\n",
            force_values
                .iter()
                .map(|v| format!("        {v},\n"))
                .collect::<String>()
        ));
        out.push_str(&format!(
            "    # M = L L^T in place (lower triangle), then L z = f and L^T q'' = z.
    for col in range({n}):
        pivot = mass[col][col]
        for inner in range(col):
            pivot -= mass[col][inner] * mass[col][inner]
        if not (pivot > 1e-300 and math.isfinite(pivot)):
            raise ZeroDivisionError(f\"the mass matrix is singular at t = {{t}}\")
        pivot = math.sqrt(pivot)
        mass[col][col] = pivot
        for row in range(col + 1, {n}):
            total = mass[row][col]
            for inner in range(col):
                total -= mass[row][inner] * mass[col][inner]
            mass[row][col] = total / pivot
    for row in range({n}):
        total = force[row]
        for inner in range(row):
            total -= mass[row][inner] * force[inner]
        force[row] = total / mass[row][row]
    for row in range({last}, -1, -1):
        total = force[row]
        for inner in range(row + 1, {n}):
            total -= mass[inner][row] * force[inner]
        force[row] = total / mass[row][row]
    return [{v}] + force
",
            last = n - 1,
            v = velocities.join(", ")
        ));
    }
    let with_time = plan.energies_depend_on_time();
    out.push_str(&format!(
        "\n\ndef energy(state, p=PARAMS{}):\n    \"\"\"The kinetic energy T and the potential energy V at a state [J].\"\"\"\n",
        if with_time { ", t=0.0" } else { "" }
    ));
    super::statements(&energy, &idents, &Python, &mut out);
    out.push_str(&format!(
        "    T = {}\n    V = {}\n    return (T, V)\n",
        energy.results.first().cloned().unwrap_or_default(),
        energy.results.get(1).cloned().unwrap_or_default()
    ));
    out.push_str("\n\n# The linearisation M q'' + C q' + K (q - q0) = 0 about each equilibrium q0\n# found in the coordinates' ranges, at the default parameter values (these\n# constants do not follow changes of PARAMS).\n");
    for note in &plan.equilibrium_notes {
        out.push_str(&format!("# Note: {note}.\n"));
    }
    let matrix = |values: &[f64]| super::bracketed_matrix(values, n, number);
    out.push_str("EQUILIBRIA = [\n");
    for e in &plan.equilibria {
        out.push_str(&format!("    {{  # {}\n", describe_point(plan, &e.point)));
        out.push_str(&format!(
            "        \"point\": [{}],\n",
            e.point
                .iter()
                .map(|x| number(*x))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        out.push_str(&format!("        \"M\": {},\n", matrix(&e.mass)));
        out.push_str(&format!("        \"C\": {},\n", matrix(&e.damping)));
        out.push_str(&format!("        \"K\": {},\n", matrix(&e.stiffness)));
        out.push_str("    },\n");
    }
    out.push_str("]\n");
    Ok(out)
}
