"""The clearance planner against the visibility graph: what a clearance costs.

For each map and clearance (a fraction of the map's extent), the same seeded queries (pairs of
free points that are themselves clear of the clearance) go to ``ClearancePlanner`` and
``VisibilityGraph`` in one process. Prints the build time, the median query time, the median
and largest ratio of the exact clearance-path length to the shortest length, the smallest
clearance measured along the returned polylines (shapely distance; must be >= the clearance),
and how many queries the clearance disconnects (NO_PATH).

Run::

    python benchmarks/clearance.py
    python benchmarks/clearance.py --maps office --queries 10
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import shapely

import polyplan

FRACTIONS = (0.005, 0.01, 0.02)


def _clear_queries(pmap: polyplan.PolygonMap, c: float, n: int, seed: int):
    pts = pmap.sample_free(20 * n, seed=seed)
    pts = pts[shapely.distance(shapely.points(pts), pmap.free_space.boundary) >= c]
    return [(tuple(a), tuple(b)) for a, b in zip(pts[0:2 * n:2], pts[1:2 * n:2])]


def run(maps: list[str], n: int, seed: int) -> list[dict]:
    rows = []
    for name in maps:
        pmap = polyplan.datasets.load(name)
        xmin, ymin, xmax, ymax = pmap.bounds
        extent = max(xmax - xmin, ymax - ymin)
        vg = polyplan.VisibilityGraph(pmap)
        for frac in FRACTIONS:
            c = frac * extent
            queries = _clear_queries(pmap, c, n, seed)
            t0 = time.perf_counter()
            cp = polyplan.ClearancePlanner(pmap, clearance=c)
            build = time.perf_counter() - t0
            times, ratios, kept, lost = [], [], [], 0
            for s, t in queries:
                res = cp.query(s, t)
                times.append(res.stats.time_s)
                if not res.ok:
                    lost += 1
                    continue
                ratios.append(res.stats.extra["exact_length"] / vg.query(s, t).length)
                segs = shapely.linestrings(np.stack([res.path[:-1], res.path[1:]], axis=1))
                kept.append(float(shapely.distance(segs, pmap.free_space.boundary).min()))
            rows.append({"map": name, "clearance": c, "build_s": build,
                         "query_ms": 1e3 * statistics.median(times),
                         "ratio_med": statistics.median(ratios) if ratios else float("nan"),
                         "ratio_max": max(ratios) if ratios else float("nan"),
                         "min_kept": min(kept) if kept else float("nan"),
                         "no_path": lost, "queries": len(queries)})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=["office", "cluttered", "maze"])
    ap.add_argument("--queries", type=int, default=20)
    ap.add_argument("--seed", type=int, default=5)
    args = ap.parse_args(argv)
    warm = polyplan.random_world(3, seed=0)
    polyplan.ClearancePlanner(warm).query(*warm.sample_free(2, seed=0))
    rows = run(args.maps, args.queries, args.seed)
    head = (f"{'map':<10} {'clearance':>9} {'build s':>8} {'query ms':>9} {'len/VG med':>10} "
            f"{'len/VG max':>10} {'min kept':>9} {'no path':>8}")
    print(head)
    print("-" * len(head))
    bad = 0
    for r in rows:
        print(f"{r['map']:<10} {r['clearance']:>9.3f} {r['build_s']:>8.3f} {r['query_ms']:>9.2f} "
              f"{r['ratio_med']:>10.4f} {r['ratio_max']:>10.4f} {r['min_kept']:>9.4f} "
              f"{r['no_path']:>4}/{r['queries']:<3}")
        bad += r["min_kept"] < r["clearance"] - 1e-9
    print("clearance kept on every path" if not bad else f"CLEARANCE VIOLATED in {bad} rows")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
