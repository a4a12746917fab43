#!/usr/bin/env python3
"""The README speed row `vib simulate` 5-link against the hand-written Rust
process: whole processes, interleaved (one run of each in turn, N times),
wall time by time.perf_counter, CPU time (user + system) by
getrusage(RUSAGE_CHILDREN); best and median of each, with the load.

    cargo build --release
    cargo bench --bench evaluate --no-run     # prints the bench binary's path
    python3 benches/by_hand/simulate_speed.py 30 target/release/deps/evaluate-HASH \\
        vib=target/release/vib [main=/tmp/vib-main ...]

Each NAME=BINARY runs `BINARY simulate five_link.vib --t-end 10 --every 0.01
--rtol 1e-8` (CSV to a pipe it reads and discards); the bench binary runs
`--simulate-by-hand` (benches/by_hand/simulate.rs: the same rows). The model
is the evaluate bench's five_link_source (benches/models, masses and
lengths of benches/by_hand/simulate.rs), written to a temporary file.
"""

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

MASSES = [1.0, 0.8, 1.2, 0.6, 0.9]
LENGTHS = [1.0, 0.7, 0.9, 0.5, 0.8]
DEGREES = [30, -20, 45, 10, -35]


def five_link() -> str:
    lines = ['model "5-link pendulum"', "param g = 9.81 m/s^2"]
    for i, (m, l) in enumerate(zip(MASSES, LENGTHS), 1):
        lines += [f"param m{i} = {m:g} kg", f"param l{i} = {l:g} m"]
    lines += [f"coord q{i} rad" for i in range(1, 6)]
    lines += ["let X1 = l1*sin(q1)", "let Y1 = -l1*cos(q1)"]
    for i in range(2, 6):
        lines += [f"let X{i} = X{i-1} + l{i}*sin(q{i})", f"let Y{i} = Y{i-1} - l{i}*cos(q{i})"]
    for i in range(1, 6):
        lines += [f"kinetic 1/2*m{i}*(X{i}'^2 + Y{i}'^2)", f"potential m{i}*g*Y{i}"]
    lines.append("init " + ", ".join(f"q{i} = {d} deg" for i, d in enumerate(DEGREES, 1)))
    return "\n".join(lines) + "\n"


def run(argv):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    runs, hand = int(sys.argv[1]), sys.argv[2]
    with tempfile.NamedTemporaryFile("w", suffix=".vib", delete=False) as f:
        f.write(five_link())
    args = ["simulate", f.name, "--t-end", "10", "--every", "0.01", "--rtol", "1e-8"]
    commands = [(name, [binary] + args) for name, binary in (a.split("=", 1) for a in sys.argv[3:])]
    commands.append(("hand", [hand, "--simulate-by-hand"]))
    times = {name: [] for name, _ in commands}
    try:
        for _ in range(runs):
            for name, argv in commands:
                times[name].append(run(argv))
    finally:
        os.unlink(f.name)
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"load {load}; {runs} interleaved runs each")
    best_hand = [min(w for w, _ in times["hand"]), min(c for _, c in times["hand"])]
    for name, _ in commands:
        wall = [w for w, _ in times[name]]
        cpu = [c for _, c in times[name]]
        ratio = f"  ({min(wall) / best_hand[0]:.2f}x wall, {min(cpu) / best_hand[1]:.2f}x CPU of hand at best)"
        print(
            f"{name:>6}: wall best {min(wall) * 1e3:6.2f} ms, median {statistics.median(wall) * 1e3:6.2f} ms;"
            f" CPU best {min(cpu) * 1e3:6.2f} ms, median {statistics.median(cpu) * 1e3:6.2f} ms"
            + (ratio if name != "hand" else "")
        )


main()
