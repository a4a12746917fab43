#!/usr/bin/env python3
"""The README speed row `vib frf --nonlinear`: whole processes interleaved
K rounds, best and median CPU (user + system from wait4's rusage) of

    BIN frf examples/duffing_hardening.vib --param w=0.5:2:0.04 --nonlinear --json

for each binary given, and of the SciPy anchor
`python3 benches/scipy/duffing_continuation.py 0.032` (the whole Python
process, and the shooting + continuation alone as the script times it with
process_time); then each binary's ratio to the anchor (best to best,
median to median), with the load before and after.

    python3 benches/scipy/nonlinear_frf_timing.py 5 /tmp/vib-before target/release/vib

Run from the repository's root.
"""
import os
import statistics
import subprocess
import sys

rounds = int(sys.argv[1])
binaries = sys.argv[2:]
command = ['frf', 'examples/duffing_hardening.vib', '--param', 'w=0.5:2:0.04',
           '--nonlinear', '--json']
anchor = [sys.executable, 'benches/scipy/duffing_continuation.py', '0.032']


def run(argv):
    """CPU seconds of the whole process and its standard output."""
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    out = p.stdout.read()
    _, status, usage = os.wait4(p.pid, 0)
    if status != 0:
        sys.exit(f'{argv[0]} failed')
    return usage.ru_utime + usage.ru_stime, out.decode()


load_before = os.getloadavg()
cpu = {b: [] for b in binaries}
scipy_process, scipy_own = [], []
for _ in range(rounds):
    for b in binaries:
        cpu[b].append(run([b] + command)[0])
    seconds, out = run(anchor)
    scipy_process.append(seconds)
    # "points 200, folds [...], 8.24 s"
    scipy_own.append(float(out.strip().rsplit(',', 1)[1].split()[0]))
load_after = os.getloadavg()
print('load before', ' '.join(f'{x:.2f}' for x in load_before),
      'after', ' '.join(f'{x:.2f}' for x in load_after))
best, median = min, statistics.median
print(f'{"SciPy (whole process)":40s} best {best(scipy_process):7.3f} s  '
      f'median {median(scipy_process):7.3f} s')
print(f'{"SciPy (its own timing)":40s} best {best(scipy_own):7.3f} s  '
      f'median {median(scipy_own):7.3f} s')
for b in binaries:
    v = cpu[b]
    print(f'{b:40s} best {best(v):7.3f} s  median {median(v):7.3f} s  '
          f'ratio to SciPy\'s own timing 1/{best(scipy_own) / best(v):.1f} best, '
          f'1/{median(scipy_own) / median(v):.1f} median; to its process '
          f'1/{best(scipy_process) / best(v):.1f}, 1/{median(scipy_process) / median(v):.1f}')
