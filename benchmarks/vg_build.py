"""Visibility graph build: time, peak memory and size, current module against a baseline.

Builds :class:`polyplan.VisibilityGraph` (``reduced=True``) on Polyanya's aurora mesh
(35,192 vertices) and two vectorised Moving AI maps (brc202d, AR0011SR), after a warm-up
build on a shipped map so that compiled kernels are loaded, not compiled, in the timed runs.
Per map and module it prints

* ``wall s`` and ``cpu s``: the constructor's wall and process CPU time (best of
  ``--repeat``; on a shared machine CPU time is the steadier of the two);
* ``peak MB``: the peak of traced allocations during one more build (``tracemalloc``: the
  Python heap, the networkx graph and numba's arrays), measured apart from the timed runs
  because tracing slows the networkx part;
* ``edges`` and ``tests``: the graph's edges and the segment tests the build made.

With ``--baseline DIR`` (a folder holding an older ``visibility_graph.py`` and, if it
differs, its ``visibility.py`` kernel module) the baseline builds the same maps in the same
process, interleaved with the current module; the script checks that both give the same
edges and prints the ratios old / new. The baseline's memory is measured only with
``--baseline-memory`` (on aurora the old build takes about 40 s).

Run (under a minute without a baseline, about two with one)::

    python benchmarks/vg_build.py
    python benchmarks/vg_build.py --baseline /tmp/vgb/orig
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

import polyplan
from polyplan import VisibilityGraph
from polyplan.bench.suite import require_benchmark_data

MAPS = {
    "aurora": "meshes/polyanya_v2/aurora.mesh",
    "brc202d": "movingai/dao/brc202d.map",
    "AR0011SR": "movingai/bg512/AR0011SR.map",
}


def load_baseline(folder: str) -> type:
    """The planner class of an older ``visibility_graph.py`` in ``folder``, importable beside
    the current one; an older ``visibility.py`` there stands in for the kernel module while
    it is imported.

    Both classes register under one name, so the current one steps aside while the copy's
    decorator runs and takes its place again afterwards.
    """
    base = Path(folder)
    if not (base / "visibility_graph.py").is_file():
        raise SystemExit(f"--baseline {folder!r} holds no visibility_graph.py")
    registry = polyplan.PLANNERS
    current = registry.unregister(VisibilityGraph.name)
    kernel_name = "polyplan.kernels.visibility"
    kernel = sys.modules[kernel_name]
    try:
        if (base / "visibility.py").is_file():
            sys.modules[kernel_name] = _load("vg_build_baseline_visibility",
                                             base / "visibility.py")
        module = _load("vg_build_baseline_graph", base / "visibility_graph.py")
    finally:
        sys.modules[kernel_name] = kernel
        if VisibilityGraph.name in registry:
            registry.unregister(VisibilityGraph.name)
        registry.register(current)
    return module.VisibilityGraph


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise SystemExit(f"{path} is not a Python module")
    module = importlib.util.module_from_spec(spec)
    # numba's cache finds a compiled function's module again by its name.
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def load_map(name: str, data: Path) -> polyplan.PolygonMap:
    from gridbridge.bridge.worlds import polygon_map_of, read_world

    pmap = polygon_map_of(read_world(data / MAPS[name]))[0]
    # Built once on first use: outside the timings.
    _ = pmap.segment_index, pmap.ring_arrays, pmap.convex
    return pmap


def timed(cls: type, pmap: polyplan.PolygonMap) -> tuple[float, float, VisibilityGraph]:
    w, c = time.perf_counter(), time.process_time()
    vg = cls(pmap)
    return time.perf_counter() - w, time.process_time() - c, vg


def peak_mb(cls: type, pmap: polyplan.PolygonMap) -> float:
    tracemalloc.start()
    try:
        cls(pmap)
        return tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


def edges_of(vg: VisibilityGraph) -> np.ndarray:
    return np.sort(np.array(vg.graph.edges, dtype=np.int64).reshape(-1, 2), axis=1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--baseline", help="folder with an older visibility_graph.py (and "
                                       "visibility.py)")
    ap.add_argument("--baseline-memory", action="store_true",
                    help="also measure the baseline's peak memory (one more slow build)")
    ap.add_argument("--maps", nargs="+", default=list(MAPS), choices=list(MAPS))
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    data = require_benchmark_data(Path(__file__).resolve().parent)
    impls = {"new": VisibilityGraph}
    if args.baseline:
        impls["old"] = load_baseline(args.baseline)
    warm = polyplan.datasets.load("office")
    for cls in impls.values():
        cls(warm)

    print(f"{'map':9s} {'vertices':>8s} {'corners':>7s} {'module':6s} {'wall s':>7s} "
          f"{'cpu s':>7s} {'peak MB':>8s} {'edges':>8s} {'tests':>10s}")
    ratios = []
    for name in args.maps:
        pmap = load_map(name, data)
        best: dict[str, list[float]] = {k: [np.inf, np.inf] for k in impls}
        graphs: dict[str, VisibilityGraph] = {}
        for _ in range(args.repeat):
            for key, cls in impls.items():
                wall, cpu, vg = timed(cls, pmap)
                best[key] = [min(best[key][0], wall), min(best[key][1], cpu)]
                graphs[key] = vg
        mem = {key: peak_mb(cls, pmap) for key, cls in impls.items()
               if key == "new" or args.baseline_memory}
        for key, vg in graphs.items():
            st = vg.build_stats
            mb = f"{mem[key]:8.1f}" if key in mem else f"{'-':>8s}"
            print(f"{name:9s} {len(pmap.vertices):8d} {int(pmap.convex.sum()):7d} {key:6s} "
                  f"{best[key][0]:7.2f} {best[key][1]:7.2f} {mb} {st.edges:8d} "
                  f"{st.extra['pairs_tested']:10d}", flush=True)
        if "old" in graphs:
            same = np.array_equal(edges_of(graphs["old"]), edges_of(graphs["new"]))
            ratios.append((name, best["old"][0] / best["new"][0],
                           best["old"][1] / best["new"][1],
                           mem["old"] / mem["new"] if "old" in mem else None, same))
    if ratios:
        print(f"\n{'map':9s} {'wall old/new':>12s} {'cpu old/new':>12s} {'MB old/new':>11s} "
              f"{'same edges':>10s}")
        for name, rw, rc, rm, same in ratios:
            mb = f"{rm:11.2f}" if rm is not None else f"{'-':>11s}"
            print(f"{name:9s} {rw:12.2f} {rc:12.2f} {mb} {str(same):>10s}")


if __name__ == "__main__":
    main()
