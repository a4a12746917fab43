"""RK4 over exported models, as vib's fixed-step RK4: for each module path
given, a line "== NAME" then one row per step, "t,state...,T,V" (repr)."""
import importlib.util
import inspect
import sys


def run(path, dt, t_end):
    spec = importlib.util.spec_from_file_location("model", path)
    model = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(model)
    y = list(model.INITIAL_STATE)
    steps = int(t_end / dt + 0.5)
    # A model with t in T or V exports energy(state, p, t).
    takes_t = "t" in inspect.signature(model.energy).parameters
    rows = []
    for step in range(steps + 1):
        t = step * dt
        T, V = model.energy(y, t=t) if takes_t else model.energy(y)
        rows.append(",".join(repr(float(v)) for v in [t] + y + [T, V]))
        if step == steps:
            break
        k1 = model.rhs(t, y)
        k2 = model.rhs(t + 0.5 * dt, [a + 0.5 * dt * b for a, b in zip(y, k1)])
        k3 = model.rhs(t + 0.5 * dt, [a + 0.5 * dt * b for a, b in zip(y, k2)])
        k4 = model.rhs(t + dt, [a + dt * b for a, b in zip(y, k3)])
        y = [a + dt / 6.0 * (b + 2.0 * c + 2.0 * d + e) for a, b, c, d, e in zip(y, k1, k2, k3, k4)]
    return rows


dt, t_end = float(sys.argv[1]), float(sys.argv[2])
for path in sys.argv[3:]:
    print("== " + path)
    print("\n".join(run(path, dt, t_end)))
