"""The `vib map` speed goal (§3.10, issue 25): one `vib map` process of the
21 x 21 grid of the damped Ziegler pendulum against the same grid as 441
`vib --set P=... --set c=... analyze` processes, interleaved in one run.

    python3 benches/scipy/map_vs_processes.py [VIB] [ROUNDS]

VIB defaults to target/release/vib; ROUNDS (default 5) passes of the 441
processes, each between batches of map runs. Wall time by
time.perf_counter, CPU (user + system) by getrusage(RUSAGE_CHILDREN).
Prints best and median of each and the ratios.
"""

import os
import resource
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
VIB = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "release", "vib")
ROUNDS = int(sys.argv[2]) if len(sys.argv) > 2 else 5
MODEL = os.path.join(ROOT, "examples", "ziegler_damped.vib")
MAP = [VIB, "map", MODEL, "--param", "P=0:3:0.15", "--param", "c=0:0.5:0.025"]
GRID = [(round(0.15 * i, 10), round(0.025 * j, 10)) for i in range(21) for j in range(21)]


def cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(commands):
    """Wall and CPU seconds of running the commands one after another."""
    c0, t0 = cpu(), time.perf_counter()
    for command in commands:
        subprocess.run(command, stdout=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t0, cpu() - c0


def main():
    processes = [
        [VIB, "--set", f"P={p}", "--set", f"c={c}", "analyze", MODEL] for p, c in GRID
    ]
    maps, many = [], []
    timed([MAP])  # warm the page cache
    for _ in range(ROUNDS):
        for _ in range(10):
            maps.append(timed([MAP]))
        many.append(timed(processes))
        for _ in range(10):
            maps.append(timed([MAP]))
    best = lambda xs, k: min(x[k] for x in xs)
    median = lambda xs, k: statistics.median(x[k] for x in xs)
    for name, xs in (("map", maps), ("441 processes", many)):
        print(
            f"{name}: wall best {best(xs, 0) * 1e3:.2f} ms, median {median(xs, 0) * 1e3:.2f} ms; "
            f"CPU best {best(xs, 1) * 1e3:.2f} ms, median {median(xs, 1) * 1e3:.2f} ms ({len(xs)} runs)"
        )
    for k, what in ((0, "wall"), (1, "CPU")):
        print(
            f"{what}: best 1/{best(many, k) / best(maps, k):.0f}, "
            f"median 1/{median(many, k) / median(maps, k):.0f}"
        )
    print(os.popen("uptime").read().strip())


if __name__ == "__main__":
    main()
