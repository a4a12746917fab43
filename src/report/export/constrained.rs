//! The end of an exported `rhs` for a model with constraints (spec §3.8):
//! the augmented system [[M, Φ_qᵀ], [Φ_q, 0]] [q''; λ] = [f; γ] filled from
//! the computed entries and solved by Gaussian elimination with partial
//! pivoting, in C, Python or Rust; q'' goes into the rate, λ is dropped.

/// The exported languages, as this code needs them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    /// C99.
    C,
    /// Python 3, standard library only.
    Python,
    /// Rust without dependencies.
    Rust,
}

/// The entries of the augmented system, as expressions of the target.
pub(crate) struct Entries<'a> {
    /// Number of coordinates.
    pub n: usize,
    /// The constraints' names.
    pub names: &'a [String],
    /// (i, j) of M's lower triangle with each entry's expression.
    pub mass: Vec<(usize, usize, &'a str)>,
    /// f, n entries.
    pub force: &'a [String],
    /// Φ_q row-major, m×n.
    pub gradient: &'a [String],
    /// γ, m entries.
    pub bias: &'a [String],
}

/// The end of `rhs` for a plan with constraints, from the computed roots
/// `results` (M's lower triangle `triangle`, f, Φ_q, γ in that order);
/// `None` for a plan without constraints.
pub(crate) fn rhs_end(
    target: Target,
    plan: &crate::analysis::export_plan::Plan,
    triangle: &[(usize, usize, crate::symbolic::Id)],
    results: &[String],
) -> Option<String> {
    let (n, m) = (plan.n(), plan.constraints.len());
    if m == 0 {
        return None;
    }
    let (mass, rest) = results.split_at(triangle.len().min(results.len()));
    let (force, rest) = rest.split_at(n.min(rest.len()));
    let (gradient, bias) = rest.split_at((m * n).min(rest.len()));
    let entries = Entries {
        n,
        names: &plan.constraints.names,
        mass: triangle
            .iter()
            .zip(mass)
            .map(|(&(i, j, _), v)| (i, j, v.as_str()))
            .collect(),
        force,
        gradient,
        bias,
    };
    Some(solve_code(target, &entries))
}

/// The statements that fill and solve the augmented system and write q''.
pub(crate) fn solve_code(target: Target, e: &Entries) -> String {
    let (n, m) = (e.n, e.names.len());
    let size = n + m;
    let mut out = String::new();
    let names = e.names.join(", ");
    let intro = match target {
        Target::Python => format!(
            "    # The constraints ({names}): [[M, G^T], [G, 0]] [q''; lambda] = [f; gamma],\n    # G = dPhi/dq, by Gaussian elimination with partial pivoting.\n"
        ),
        Target::Rust => format!(
            "    // The constraints ({names}): [[M, G^T], [G, 0]] [q''; lambda] = [f; gamma],\n    // G = dPhi/dq, by Gaussian elimination with partial pivoting.\n"
        ),
        Target::C => format!(
            "    /* The constraints ({names}): [[M, G^T], [G, 0]] [q''; lambda] = [f; gamma],\n     * G = dPhi/dq, by Gaussian elimination with partial pivoting. */\n"
        ),
    };
    out.push_str(&intro);
    let mut sets: Vec<(usize, usize, String)> = Vec::new();
    for &(i, j, value) in &e.mass {
        sets.push((i, j, value.to_string()));
        if i != j {
            sets.push((j, i, format!("a[{i}][{j}]")));
        }
    }
    for k in 0..m {
        for j in 0..n {
            let g = e
                .gradient
                .get(k * n + j)
                .cloned()
                .unwrap_or_else(|| "0.0".into());
            sets.push((n + k, j, g));
            sets.push((j, n + k, format!("a[{}][{j}]", n + k)));
        }
    }
    for (i, f) in e.force.iter().enumerate() {
        sets.push((i, size, f.clone()));
    }
    for (k, g) in e.bias.iter().enumerate() {
        sets.push((n + k, size, g.clone()));
    }
    match target {
        Target::C => {
            out.push_str(&format!(
                "    double a[{size}][{cols}];\n    for (int row = 0; row < {size}; ++row) {{\n        for (int col = 0; col <= {size}; ++col) {{\n            a[row][col] = 0.0;\n        }}\n    }}\n",
                cols = size + 1
            ));
            for (i, j, v) in &sets {
                out.push_str(&format!("    a[{i}][{j}] = {v};\n"));
            }
            out.push_str(&format!(
                "    for (int col = 0; col < {size}; ++col) {{
        int best = col;
        for (int row = col + 1; row < {size}; ++row) {{
            if (fabs(a[row][col]) > fabs(a[best][col])) {{
                best = row;
            }}
        }}
        if (!(fabs(a[best][col]) > 1e-300) || !isfinite(a[best][col])) {{
            return 1; /* singular here: dependent constraints or M singular on them */
        }}
        for (int k = 0; k <= {size}; ++k) {{
            double swap = a[col][k];
            a[col][k] = a[best][k];
            a[best][k] = swap;
        }}
        for (int row = col + 1; row < {size}; ++row) {{
            double factor = a[row][col] / a[col][col];
            for (int k = col; k <= {size}; ++k) {{
                a[row][k] -= factor * a[col][k];
            }}
        }}
    }}
    for (int row = {last}; row >= 0; --row) {{
        double sum = a[row][{size}];
        for (int k = row + 1; k < {size}; ++k) {{
            sum -= a[row][k] * a[k][{size}];
        }}
        a[row][{size}] = sum / a[row][row];
    }}
    for (int row = 0; row < {n}; ++row) {{
        rate[{n} + row] = a[row][{size}];
    }}
    return 0;
}}

",
                last = size - 1
            ));
        }
        Target::Python => {
            out.push_str(&format!(
                "    a = [[0.0] * {cols} for row in range({size})]\n",
                cols = size + 1
            ));
            for (i, j, v) in &sets {
                out.push_str(&format!("    a[{i}][{j}] = {v}\n"));
            }
            out.push_str(&format!(
                "    for col in range({size}):
        best = max(range(col, {size}), key=lambda row: abs(a[row][col]))
        if not (abs(a[best][col]) > 1e-300 and math.isfinite(a[best][col])):
            raise ZeroDivisionError(f\"the constrained system is singular at t = {{t}}\")
        a[col], a[best] = a[best], a[col]
        for row in range(col + 1, {size}):
            factor = a[row][col] / a[col][col]
            for k in range(col, {cols}):
                a[row][k] -= factor * a[col][k]
    for row in range({last}, -1, -1):
        total = a[row][{size}]
        for k in range(row + 1, {size}):
            total -= a[row][k] * a[k][{size}]
        a[row][{size}] = total / a[row][row]
    return [{v}] + [a[row][{size}] for row in range({n})]
",
                cols = size + 1,
                last = size - 1,
                v = (0..n)
                    .map(|i| format!("state[{}]", n + i))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        Target::Rust => {
            out.push_str(&format!(
                "    let mut a = [[0.0f64; {cols}]; {size}];\n",
                cols = size + 1
            ));
            for (i, j, v) in &sets {
                out.push_str(&format!("    a[{i}][{j}] = {v};\n"));
            }
            out.push_str(&format!(
                "    for col in 0..{size} {{
        let mut best = col;
        for row in col + 1..{size} {{
            if a[row][col].abs() > a[best][col].abs() {{
                best = row;
            }}
        }}
        if !(a[best][col].abs() > 1e-300 && a[best][col].is_finite()) {{
            // Singular here: dependent constraints, or M singular on them.
            rate[{n}..{state}].fill(f64::NAN);
            return;
        }}
        a.swap(col, best);
        for row in col + 1..{size} {{
            let factor = a[row][col] / a[col][col];
            for k in col..{cols} {{
                a[row][k] -= factor * a[col][k];
            }}
        }}
    }}
    for row in (0..{size}).rev() {{
        let mut sum = a[row][{size}];
        for k in row + 1..{size} {{
            sum -= a[row][k] * a[k][{size}];
        }}
        a[row][{size}] = sum / a[row][row];
    }}
    for row in 0..{n} {{
        rate[{n} + row] = a[row][{size}];
    }}
}}

",
                cols = size + 1,
                state = 2 * n
            ));
        }
    }
    out
}
