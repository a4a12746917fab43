"""SymEngine's derivation of the N-link pendulum's Lagrange equations, the
anchor of the README's `vib eom` rows.

The model is the one benches/models/mod.rs writes (unit masses and
lengths, g = 9.81): X1 = l1 sin q1, Y1 = -l1 cos q1, X_i = X_{i-1} +
l_i sin q_i, Y_i = Y_{i-1} - l_i cos q_i, T = sum m_i (X_i'^2 + Y_i'^2)/2,
V = sum m_i g Y_i. As vib does, q, q', q'' are independent symbols and d/dt
is the chain rule over them; each equation is
d/dt(dT/dq_i') - dT/dq_i + dV/dq_i, expanded (SymEngine has no trigonometric
simplification, so its equations keep cos q_i cos q_j + sin q_i sin q_j
where vib writes cos(q_i - q_j)). Prints the best CPU time (time.process_time)
of the derivation over the repeats, in one Python process, import excluded.

Usage: python3 benches/scipy/symengine_derive.py N [REPEATS]
"""

import sys
import time

import symengine as se


def derive(n):
    g = se.Symbol("g")
    m = [se.Symbol(f"m{i}") for i in range(1, n + 1)]
    l = [se.Symbol(f"l{i}") for i in range(1, n + 1)]
    q = [se.Symbol(f"q{i}") for i in range(1, n + 1)]
    v = [se.Symbol(f"q{i}_d") for i in range(1, n + 1)]
    a = [se.Symbol(f"q{i}_dd") for i in range(1, n + 1)]

    def rate(e):
        return sum(
            (se.diff(e, q[j]) * v[j] + se.diff(e, v[j]) * a[j] for j in range(n)),
            se.Integer(0),
        )

    x, y = se.Integer(0), se.Integer(0)
    kinetic, potential = se.Integer(0), se.Integer(0)
    for i in range(n):
        x = x + l[i] * se.sin(q[i])
        y = y - l[i] * se.cos(q[i])
        kinetic += m[i] * (rate(x) ** 2 + rate(y) ** 2) / 2
        potential += m[i] * g * y
    kinetic = se.expand(kinetic)
    potential = se.expand(potential)
    equations = []
    for i in range(n):
        momentum = se.expand(se.diff(kinetic, v[i]))
        lhs = rate(momentum) - se.diff(kinetic, q[i]) + se.diff(potential, q[i])
        equations.append(se.expand(lhs))
    return equations


def main():
    n = int(sys.argv[1])
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    best = float("inf")
    for _ in range(repeats):
        start = time.process_time()
        equations = derive(n)
        best = min(best, time.process_time() - start)
    terms = sum(len(e.args) for e in equations)
    print(f"symengine {se.__version__}: {n}-link pendulum, {terms} terms, best {best:.4f} s CPU")


if __name__ == "__main__":
    main()
