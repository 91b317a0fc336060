"""The floor under a grid query: what a query costs that plans nothing, beside JPS and JPS+.

Issue 16 asks goal bounding to make JPS+ a further 3x faster on the Moving AI street map
Berlin_1_256. A goal-bounded JPS+ answer cannot take less than a query whose start is its
goal: that query still checks both points, runs the compiled search once (it stops at once)
and builds the result (cells, world path, counters). This script answers the map's
scenarios (every ``--every``-th) with JPS, JPS+ and JPS+ with goal bounding, back to back in
one process after a warm-up, and prints each planner's median query time, its ratio to JPS+
and, for each planner, the median time of a query from a scenario's start to itself.
Every answer is checked against the scenario's optimal length.

Needs ``../shared/benchmarks`` (or ``$POLYPLAN_BENCHMARKS``). Run (about a minute, most of
it the goal-bounding build)::

    python benchmarks/grid_query_floor.py
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import gridbridge
from polyplan.bench.suite import require_benchmark_data

MAP = "street/Berlin_1_256.map"


def median_time(planner, pairs, rounds: int) -> float:
    """The median over ``pairs`` of each query's best time in ``rounds`` runs."""
    best = [float("inf")] * len(pairs)
    for _ in range(rounds):
        for i, (a, b) in enumerate(pairs):
            t0 = time.perf_counter()
            planner.query(a, b)
            best[i] = min(best[i], time.perf_counter() - t0)
    return statistics.median(best)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--every", type=int, default=20, help="answer every n-th scenario")
    ap.add_argument("--rounds", type=int, default=5, help="timed runs of each query")
    args = ap.parse_args()
    data = require_benchmark_data(Path(__file__).resolve().parent)
    path = data / "movingai" / MAP
    grid = gridbridge.read_movingai(path)
    scens = gridbridge.read_scenarios(f"{path}.scen")[::args.every]
    pairs = [(q.start_point, q.goal_point) for q in scens]
    same = [(q.start_point, q.start_point) for q in scens]
    planners = {"jps": gridbridge.JPS(grid), "jps_plus": gridbridge.JPSPlus(grid),
                "jps_plus goal_bounding": gridbridge.JPSPlus(grid, goal_bounding=True)}
    for name, planner in planners.items():
        for q in scens:
            res = planner.query(q.start_point, q.goal_point)
            if not res.ok or abs(res.cost - q.optimal_length) > 1e-6 * q.optimal_length:
                print(f"{name}: wrong answer {res.status.value} {res.cost} for "
                      f"{q.optimal_length}", file=sys.stderr)
                return 1
    times = {name: median_time(p, pairs, args.rounds) for name, p in planners.items()}
    floors = {name: median_time(p, same, args.rounds) for name, p in planners.items()}
    print(f"{MAP.split('/')[-1]}: {len(pairs)} scenarios, median of each query's best of "
          f"{args.rounds}")
    print(f"{'planner':24s} {'query us':>9s} {'x jps_plus':>10s} {'start = goal us':>16s}")
    for name in planners:
        print(f"{name:24s} {times[name] * 1e6:9.1f} {times[name] / times['jps_plus']:10.2f} "
              f"{floors[name] * 1e6:16.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
