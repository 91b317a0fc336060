"""Visibility-graph planners side by side: polyplan against its Python peers.

Random worlds with about 400, 1,600 and 4,000 obstacle vertices, the same seeded queries for
every planner, in one process. Prints build time, median query time, the ratio of each
peer's time to polyplan's, and the largest relative length disagreement (which must stay
under 1e-9).

Peers (the optional ``bench`` extra: ``pip install ".[bench]"``):

* extremitypathfinder 2.7.2 (``PolygonEnvironment``: reduced visibility graph, A*),
* pyvisgraph 0.2.1 (``VisGraph``: rotational sweep, Dijkstra; pure Python, so it is slow and
  only run up to ``--pyvisgraph-max`` vertices).

Run::

    python benchmarks/polygon_peers.py                  # all three sizes, both peers
    python benchmarks/polygon_peers.py --sizes 50 --queries 5

A peer that is not installed is reported as missing and skipped.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from peers import PEERS

import polyplan

# random_world obstacle counts that give about 400, 1,600 and 4,000 obstacle vertices.
DEFAULT_SIZES = (50, 200, 480)


def _timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t0


def run(sizes, n_queries: int, peers: list[str], pyvisgraph_max: int, seed: int) -> list[dict]:
    rows = []
    for n_obs in sizes:
        pmap = polyplan.random_world(n_obs, seed=seed)
        n_vert = int(sum(len(np.asarray(o.exterior.coords)) - 1 for o in pmap.obstacles))
        pts = pmap.sample_free(2 * n_queries, seed=seed + 1)
        queries = list(zip(pts[:n_queries], pts[n_queries:]))
        vg, t_build = _timed(polyplan.VisibilityGraph, pmap)
        ours = [vg.query(s, t) for s, t in queries]
        q_ours = statistics.median(r.stats.time_s for r in ours)
        rows.append({"obstacles": n_obs, "vertices": n_vert, "planner": "polyplan",
                     "build_s": t_build, "query_ms": 1e3 * q_ours, "build_x": 1.0,
                     "query_x": 1.0, "max_rel_diff": 0.0})
        for peer in peers:
            if peer == "pyvisgraph" and n_vert > pyvisgraph_max:
                rows.append({"obstacles": n_obs, "vertices": n_vert, "planner": peer,
                             "skipped": f"over --pyvisgraph-max {pyvisgraph_max}"})
                continue
            try:
                inst, t_peer = _timed(PEERS[peer], pmap)
            except ImportError:
                rows.append({"obstacles": n_obs, "vertices": n_vert, "planner": peer,
                             "skipped": "not installed (pip install '.[bench]')"})
                continue
            times, diffs = [], []
            for (s, t), mine in zip(queries, ours):
                length, dt = _timed(inst.query, s, t)
                times.append(dt)
                diffs.append(abs(length - mine.length) / max(mine.length, 1e-12))
            q_peer = statistics.median(times)
            rows.append({"obstacles": n_obs, "vertices": n_vert, "planner": peer,
                         "build_s": t_peer, "query_ms": 1e3 * q_peer,
                         "build_x": t_peer / t_build, "query_x": q_peer / q_ours,
                         "max_rel_diff": max(diffs)})
    return rows


def print_table(rows: list[dict]) -> None:
    head = (f"{'obstacles':>9} {'vertices':>8} {'planner':<20} {'build s':>9} "
            f"{'query ms':>9} {'build x':>8} {'query x':>8} {'max rel diff':>12}")
    print(head)
    print("-" * len(head))
    for r in rows:
        if "skipped" in r:
            print(f"{r['obstacles']:>9} {r['vertices']:>8} {r['planner']:<20} "
                  f"skipped: {r['skipped']}")
            continue
        print(f"{r['obstacles']:>9} {r['vertices']:>8} {r['planner']:<20} "
              f"{r['build_s']:>9.3f} {r['query_ms']:>9.3f} {r['build_x']:>8.1f} "
              f"{r['query_x']:>8.1f} {r['max_rel_diff']:>12.1e}")
    print("build x / query x: the peer's time divided by polyplan's (higher = polyplan faster)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=list(DEFAULT_SIZES),
                    help="obstacle counts of the random worlds")
    ap.add_argument("--queries", type=int, default=20)
    ap.add_argument("--peers", nargs="*", default=list(PEERS), choices=list(PEERS))
    ap.add_argument("--pyvisgraph-max", type=int, default=2000,
                    help="skip pyvisgraph above this many vertices (it is pure Python)")
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args(argv)
    # Compile (or load from the numba cache) before anything is timed.
    warm = polyplan.random_world(3, seed=0)
    polyplan.VisibilityGraph(warm).query(*warm.sample_free(2, seed=0))
    for peer in args.peers:  # peers compile with numba too
        try:
            PEERS[peer](warm).query(*warm.sample_free(2, seed=0))
        except ImportError:
            pass
    rows = run(args.sizes, args.queries, args.peers, args.pyvisgraph_max, args.seed)
    print_table(rows)
    worst = max((r.get("max_rel_diff", 0.0) for r in rows), default=0.0)
    if worst > 1e-9:
        print(f"LENGTH MISMATCH: largest relative difference {worst:.2e} > 1e-9")
        return 1
    print("all lengths agree to 1e-9 relative")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
