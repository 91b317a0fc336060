"""Where HPA*'s extra length comes from at clusters of 10: the route through the clusters.

Issue 16 asks HPA* at its default clusters of 10 to come within 1 % of the optimum on
average; on random512-10-0 it is about 1.5 % long. This script separates the two possible
causes on the map's long scenarios (buckets in the top tenth, ``--sample`` of them, seeded
as the suite): the smoothing, or the clusters the abstract path chose. For each query it
takes HPA*'s raw path (``smooth=False``), marks the clusters its cells lie in, and runs A*
on the grid with every other cluster blocked (the best path through the chosen clusters),
and again with the clusters one ring around them added. It prints the mean and worst
length over the optimum of HPA* (smoothed), of those two corridor searches, and the median
time of HPA* and of HPA* followed by each corridor search, as a ratio to A* on the whole
grid (measured back to back in one process, after a warm-up). A corridor search that is
about as long as HPA* says the route, not the smoothing, is what is long.

Needs ``../shared/benchmarks`` (or ``$POLYPLAN_BENCHMARKS``). Run (about a minute)::

    python benchmarks/hpa_star_route.py
    python benchmarks/hpa_star_route.py --map room/8room_000.map
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import gridbridge
from polyplan.bench.suite import require_benchmark_data


def timed(planner, a, b):
    t0 = time.perf_counter()
    res = planner.query(a, b)
    return res, time.perf_counter() - t0


def corridor(blocked: np.ndarray, cells: np.ndarray, size: int, ring: int) -> np.ndarray:
    """``blocked`` with every cell outside the clusters of the path ``cells`` (and ``ring``
    rings of clusters around them) blocked too."""
    rows, cols = blocked.shape
    n_r, n_c = -(-rows // size), -(-cols // size)
    keep = np.zeros((n_r, n_c), bool)
    keep[cells[:, 0] // size, cells[:, 1] // size] = True
    # A diagonal step across a cluster corner needs both cells beside it free (no corner
    # cutting), and those lie in the two other clusters at that corner.
    keep[cells[1:, 0] // size, cells[:-1, 1] // size] = True
    keep[cells[:-1, 0] // size, cells[1:, 1] // size] = True
    for _ in range(ring):
        grown = keep.copy()
        grown[1:, :] |= keep[:-1, :]
        grown[:-1, :] |= keep[1:, :]
        grown[:, 1:] |= keep[:, :-1]
        grown[:, :-1] |= keep[:, 1:]
        grown[1:, 1:] |= keep[:-1, :-1]
        grown[1:, :-1] |= keep[:-1, 1:]
        grown[:-1, 1:] |= keep[1:, :-1]
        grown[:-1, :-1] |= keep[1:, 1:]
        keep = grown
    inside = np.repeat(np.repeat(keep, size, axis=0), size, axis=1)[:rows, :cols]
    return blocked | ~inside


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", default="random/random512-10-0.map",
                    help="a Moving AI map under movingai/")
    ap.add_argument("--sample", type=int, default=25, help="long scenarios answered")
    ap.add_argument("--cluster-size", type=int, default=10)
    args = ap.parse_args()
    data = require_benchmark_data(Path(__file__).resolve().parent)
    path = data / "movingai" / args.map
    grid = gridbridge.read_movingai(path)
    scens = gridbridge.read_scenarios(f"{path}.scen")
    top = max(q.bucket for q in scens)
    longest = [q for q in scens if q.bucket >= 0.9 * top]
    rng = np.random.default_rng(7)
    picked = [longest[i] for i in rng.choice(len(longest), min(args.sample, len(longest)),
                                             replace=False)]
    size = args.cluster_size
    astar = gridbridge.AStar(grid)
    hpa = gridbridge.HPAStar(grid, cluster_size=size)
    raw = gridbridge.HPAStar(grid, cluster_size=size, smooth=False)
    q0 = picked[0]
    for planner in (astar, hpa, raw):
        planner.query(q0.start_point, q0.goal_point)
    rows = {"hpa_star": [], "corridor": [], "corridor + 1 ring": []}
    times = {"hpa_star": [], "corridor": [], "corridor + 1 ring": []}
    for q in picked:
        a, b = q.start_point, q.goal_point
        _, t_astar = timed(astar, a, b)
        res, t_hpa = timed(hpa, a, b)
        rows["hpa_star"].append(res.cost / q.optimal_length)
        times["hpa_star"].append(t_hpa / t_astar)
        cells = raw.query(a, b).cells
        for name, ring in (("corridor", 0), ("corridor + 1 ring", 1)):
            inside = gridbridge.AStar(grid.with_blocked(corridor(grid.blocked, cells, size,
                                                                 ring)))
            inside.query(a, b)  # its move table is built; time the search alone
            got, t_in = timed(inside, a, b)
            if not got.ok:
                print(f"{name}: no path inside the chosen clusters", file=sys.stderr)
                return 1
            rows[name].append(got.cost / q.optimal_length)
            times[name].append((t_hpa + t_in) / t_astar)
    print(f"{path.name}, clusters of {size}: {len(picked)} long scenarios (buckets "
          f">= {0.9 * top:.0f})")
    print(f"{'path':20s} {'mean length':>12s} {'worst':>8s} {'median time x astar':>20s}")
    for name in rows:
        print(f"{name:20s} {statistics.fmean(rows[name]):12.4f} {max(rows[name]):8.4f} "
              f"{statistics.median(times[name]):20.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
