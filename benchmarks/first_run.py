"""The first ``polyplan demo`` after an install, and where its compile time goes.

Issue 14 asks the first run of ``polyplan demo`` (numba's cache empty, every planner's
kernels to compile) to take at most 20 s. This script starts a fresh process whose numba
cache is an empty temporary folder (``NUMBA_CACHE_DIR``), runs the demo there and prints its
wall time, the CPU time it and its children used, and the demo's own "kernels ready" time.

With ``--serial`` it instead compiles every planner in one fresh process, one after the
other (``warm_up(workers=1)``), and prints the seconds each planner's first query took,
largest first: the compile time each one adds (a kernel two planners share counts for the
one compiled first: A*, then the registries' order). Their sum is the compile work the
demo's child processes share.

Run (about a minute and a half on two cores; ``--serial`` about two and a half)::

    python benchmarks/first_run.py
    python benchmarks/first_run.py --serial
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import subprocess
import sys
import tempfile
import time

SERIAL = """
import time
import gridbridge, polyplan
from gridbridge.bridge.registries import warm_up
t0 = time.perf_counter()
first = warm_up([*polyplan.PLANNERS.values(), *gridbridge.PLANNERS.values()], workers=1)
for cls, s in sorted(first.items(), key=lambda kv: -kv[1]):
    print(f"{cls.name:22s} {s:6.1f} s")
print(f"{'all, one process':22s} {time.perf_counter() - t0:6.1f} s")
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--serial", action="store_true",
                    help="compile every planner in one process and print each one's seconds")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        if args.serial:
            cmd = [sys.executable, "-c", SERIAL]
        else:
            cmd = [sys.executable, "-m", "polyplan", "demo", "--out", out]
        t0 = time.perf_counter()
        run = subprocess.run(cmd, env=env, capture_output=True, text=True)
        wall = time.perf_counter() - t0
    if run.returncode != 0:
        print(run.stdout, run.stderr, sep="\n", file=sys.stderr)
        return 1
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
    if args.serial:
        print(run.stdout, end="")
        return 0
    ready = re.search(r"kernels ready after (\d+) s", run.stdout + run.stderr)
    print(f"first polyplan demo: {wall:.1f} s wall, {cpu.ru_utime + cpu.ru_stime:.0f} s CPU "
          f"(with its child processes), kernels ready after "
          f"{ready.group(1) if ready else '?'} s; {os.cpu_count()} cores")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
