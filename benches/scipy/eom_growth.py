#!/usr/bin/env python3
"""The README speed rows `vib eom` N-link and its growth: whole processes,
binaries interleaved K rounds, best and median CPU (user + system from
wait4's rusage) and max RSS of `BIN eom /tmp/pendN.vib`, then the growth
exponent by least squares on log-log of the best times.

    cargo bench --bench derive --no-run    # or write pN.vib as benches/models/mod.rs does
    python3 benches/scipy/eom_growth.py 3 10,20,30,40,50 /tmp/vib-before target/release/vib

The N-link files are /tmp/pendN.vib (unit masses and lengths, as
benches/models/mod.rs writes them).
"""
import math
import os
import statistics
import subprocess
import sys

rounds = int(sys.argv[1])
sizes = [int(x) for x in sys.argv[2].split(',')]
binaries = sys.argv[3:]
cpu = {(b, n): [] for b in binaries for n in sizes}
rss = {(b, n): 0 for b in binaries for n in sizes}
for _ in range(rounds):
    for n in sizes:
        for b in binaries:
            p = subprocess.Popen([b, 'eom', f'/tmp/pend{n}.vib'], stdout=subprocess.DEVNULL)
            _, _, usage = os.wait4(p.pid, 0)
            cpu[(b, n)].append(usage.ru_utime + usage.ru_stime)
            rss[(b, n)] = max(rss[(b, n)], usage.ru_maxrss)
print('load', ' '.join(f'{x:.2f}' for x in os.getloadavg()))
for n in sizes:
    for b in binaries:
        v = cpu[(b, n)]
        print(f'N={n:3d} {b:40s} best {min(v)*1000:8.1f} ms  median '
              f'{statistics.median(v)*1000:8.1f} ms  max RSS {rss[(b, n)]/1024:6.1f} MB')
for b in binaries:
    xs = [math.log(n) for n in sizes]
    ys = [math.log(min(cpu[(b, n)])) for n in sizes]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    print(f'{b}: growth N^{slope:.2f}')
