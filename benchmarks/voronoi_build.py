"""Voronoi roadmap build: time, size and path clearance, current module against a baseline.

For every shipped map and ``random_world(200, seed=7)`` the script builds
:class:`polyplan.VoronoiRoadmap` (best of ``--repeat`` builds, after a warm-up build on a
small map, so compiled kernels are loaded, not compiled, in the timed runs) and answers the
same seeded queries whose ends do not see each other (``--queries`` per map; a query in sight
is a straight segment for any roadmap, so it tells nothing). Per map and module it prints

* ``build s``: the constructor's wall time, ``nodes`` and ``samples`` (boundary samples);
* ``bottleneck``: median and smallest ``stats.extra["min_clearance"]`` over the queries (the
  smallest clearance along the whole returned path);
* ``roadmap``: the same for ``stats.extra["roadmap_clearance"]`` (the path between the two
  retraction points, where the roadmap decides);
* ``length``: the median path length, and ``fail``: the queries not solved.

With ``--baseline PATH`` (a copy of an older ``voronoi_roadmap.py``) both modules run side by
side in one process, and a second table gives per-query ratios new / old (median and
smallest) of the bottleneck and roadmap clearance and of the length, the build speed-up, and
``new fails``: queries the baseline solves and the current module does not.

Run (about a minute on two cores with a baseline)::

    python benchmarks/voronoi_build.py
    python benchmarks/voronoi_build.py --baseline /tmp/orig_voronoi_roadmap.py --repeat 3
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import polyplan
from polyplan import VoronoiRoadmap


def load_baseline(path: str) -> type:
    """The planner class of another copy of the module, importable beside the current one.

    Both copies register under one name, so the current class steps aside while the copy's
    decorator runs and takes its place again afterwards.
    """
    registry = polyplan.PLANNERS
    current = registry.unregister(VoronoiRoadmap.name)
    try:
        spec = importlib.util.spec_from_file_location("voronoi_roadmap_baseline", path)
        if spec is None or spec.loader is None:
            raise SystemExit(f"--baseline {path!r} is not a Python module")
        module = importlib.util.module_from_spec(spec)
        # numba's cache finds a compiled function's module again by its name.
        sys.modules[spec.name] = module
        spec.loader.exec_module(module)
    finally:
        if VoronoiRoadmap.name in registry:
            registry.unregister(VoronoiRoadmap.name)
        registry.register(current)
    return module.VoronoiRoadmap


def maps() -> list[polyplan.PolygonMap]:
    out = [polyplan.datasets.load(name) for name in polyplan.datasets.names()]
    out.append(polyplan.random_world(200, seed=7))
    return out


def out_of_sight_queries(pmap: polyplan.PolygonMap, count: int, seed: int
                         ) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The first ``count`` seeded pairs of free points that do not see each other."""
    rng = np.random.default_rng(seed)
    found: list = []
    for _ in range(50):
        pts = pmap.sample_free(8 * count, seed=rng)
        a, b = pts[0::2], pts[1::2]
        hidden = ~pmap.segments_free(a, b)
        found += [(tuple(map(float, p)), tuple(map(float, q)))
                  for p, q in zip(a[hidden], b[hidden], strict=True)]
        if len(found) >= count:
            break
    return found[:count]


def run(cls: type, pmap: polyplan.PolygonMap, queries: list, repeat: int) -> dict:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        vr = cls(pmap)
        best = min(best, time.perf_counter() - t0)
    results = [vr.query(s, t) for s, t in queries]
    nan = float("nan")
    return {
        "build": best,
        "nodes": vr.build_stats.nodes,
        "samples": vr.build_stats.extra["samples"],
        "ok": np.array([r.ok for r in results]),
        "bottleneck": np.array([r.stats.extra["min_clearance"] if r.ok else nan
                                for r in results]),
        "roadmap": np.array([r.stats.extra["roadmap_clearance"] if r.ok else nan
                             for r in results]),
        "length": np.array([r.length if r.ok else nan for r in results]),
    }


def _med_min(x: np.ndarray) -> str:
    x = x[np.isfinite(x)]
    return f"{np.median(x):.4f} / {x.min():.4f}" if len(x) else "-"


def _ratio(new: np.ndarray, old: np.ndarray) -> str:
    both = np.isfinite(new) & np.isfinite(old) & (old > 0)
    if not both.any():
        return "-"
    r = new[both] / old[both]
    return f"{np.median(r):.4f} / {r.min():.4f}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", help="path of another voronoi_roadmap.py to compare with")
    ap.add_argument("--queries", type=int, default=50, help="queries per map (default 50)")
    ap.add_argument("--seed", type=int, default=7, help="query seed (default 7)")
    ap.add_argument("--repeat", type=int, default=1, help="builds per map, best kept")
    ap.add_argument("--maps", nargs="*", help="only these map names")
    args = ap.parse_args(argv)

    planners = {"new": VoronoiRoadmap}
    if args.baseline:
        planners = {"old": load_baseline(str(Path(args.baseline))), **planners}
    warm = polyplan.PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)],
                               [[(4, 4), (6, 4), (6, 6), (4, 6)]])
    for cls in planners.values():
        cls(warm).query((1, 1), (9, 9))

    rows, ratios = [], []
    for pmap in maps():
        if args.maps and pmap.name not in args.maps:
            continue
        queries = out_of_sight_queries(pmap, args.queries, args.seed)
        out = {key: run(cls, pmap, queries, args.repeat) for key, cls in planners.items()}
        for key, r in out.items():
            rows.append(f"| {pmap.name} | {key} | {r['build']:.3f} | {r['nodes']} | "
                        f"{r['samples']} | {_med_min(r['bottleneck'])} | "
                        f"{_med_min(r['roadmap'])} | "
                        f"{statistics.median(r['length'][r['ok']]):.3f} | "
                        f"{int((~r['ok']).sum())}/{len(queries)} |")
        if "old" in out:
            old, new = out["old"], out["new"]
            ratios.append(f"| {pmap.name} | {old['build'] / new['build']:.1f} | "
                          f"{_ratio(new['bottleneck'], old['bottleneck'])} | "
                          f"{_ratio(new['roadmap'], old['roadmap'])} | "
                          f"{_ratio(new['length'], old['length'])} | "
                          f"{int((old['ok'] & ~new['ok']).sum())} |")

    print(f"{args.queries} out-of-sight queries per map (seed {args.seed}); build: best of "
          f"{args.repeat}; clearance and length columns are median / smallest.\n")
    print("| map | module | build s | nodes | samples | bottleneck | roadmap | length | fail |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    print("\n".join(rows))
    if ratios:
        print("\nPer-query ratios new / old (median / smallest):\n")
        print("| map | build speed-up | bottleneck | roadmap | length | new fails |")
        print("|---|---:|---:|---:|---:|---:|")
        print("\n".join(ratios))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
