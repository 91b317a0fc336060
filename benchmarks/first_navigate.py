"""The first ``navigate`` after an install: how long it takes with numba's cache empty.

Issue 14 asks that a user's first ``gridbridge.navigate`` with D* Lite, A* or RTAA* take at
most 15 s (the compilation of its kernels included) and that the compilation never count in
the reported planning times. For each planner this script starts a fresh Python process
whose numba cache is an empty temporary folder (``NUMBA_CACHE_DIR``), so nothing is loaded
from an earlier run, and there navigates a seeded 128 x 128 random grid (density 0.2) from
corner to corner, sensor radius 2. It prints the wall time of that first call, the warm-up
``navigate`` reports apart (``Navigation.compile_s``) and the planning time it reports
(``replan_times.sum()``, which must not contain the compilation).

Run (about a minute on two cores; the processes run one after the other)::

    python benchmarks/first_navigate.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

PLANNERS = ("dstar_lite", "astar", "backward_astar", "rtaa")

CHILD = """
import sys, time
import numpy as np
from gridbridge import OccupancyGrid, navigate
rng = np.random.default_rng(1)
world = rng.random((128, 128)) < 0.2
world[0, 0] = world[-1, -1] = False
t0 = time.perf_counter()
nav = navigate(OccupancyGrid(world), (0.5, 0.5), (127.5, 127.5), planner=sys.argv[1],
               sensor_radius=2)
wall = time.perf_counter() - t0
print(f"{sys.argv[1]:15s} first navigate {wall:5.1f} s  warm-up (compile) {nav.compile_s:5.1f} s"
      f"  reported planning {nav.replan_times.sum():.3f} s  reached {nav.reached}")
"""


def main() -> int:
    for planner in PLANNERS:
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            run = subprocess.run([sys.executable, "-c", CHILD, planner], env=env,
                                 capture_output=True, text=True, check=False)
        if run.returncode:
            print(run.stderr, file=sys.stderr)
            return run.returncode
        print(run.stdout.strip(), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
