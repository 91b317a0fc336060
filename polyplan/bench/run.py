"""Running a suite: every planner built once per map, warmed up, every path validated."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

import gridbridge
import polyplan
from gridbridge.bridge.registries import planner_class, warm_up
from polyplan import datasets
from polyplan.bench.suite import MapSpec, PlannerSpec, Suite, grid_options
from polyplan.errors import InvalidOptionError, InvalidQueryError
from polyplan.maps import PolygonMap
from polyplan.testing import assert_path_valid

__all__ = ["run_suite", "load_map", "COLUMNS"]

#: The columns of every row, in the order of ``results.csv``.
COLUMNS = ("map", "planner", "query", "repetition", "status", "length", "optimum", "ratio",
           "expansions", "build_s", "compile_s", "query_s", "note")

def load_map(spec: MapSpec) -> PolygonMap:
    """The polygon map a suite entry names."""
    if spec.kind == "random_world":
        v = spec.value
        return polyplan.random_world(v["n"], seed=v.get("seed", 0), size=v.get("size", 100.0))
    if spec.kind == "file":
        suffix = spec.value.suffix.lower()
        if suffix == ".wkt":
            return PolygonMap.from_wkt(spec.value)
        if suffix in (".geojson", ".json"):
            return PolygonMap.from_geojson(spec.value)
        raise InvalidOptionError(f"map file {str(spec.value)!r}: give a .geojson, .json or "
                                 ".wkt file")
    return datasets.load(spec.value)


def _build(spec: PlannerSpec, cls: type, pmap: PolygonMap) -> tuple[Any, PolygonMap, float]:
    """The planner on ``pmap`` (rasterised for a grid planner), the polygon map its paths
    must stay in, and the build time (rasterisation included)."""
    t0 = time.perf_counter()
    if issubclass(cls, gridbridge.GridPlanner):
        res, radius, opts = grid_options(spec)
        if res is None:
            raise InvalidOptionError(f"planner {spec.label!r}: a grid planner on a polygon map "
                                     "needs resolution = <cell size>")
        planner = cls(gridbridge.rasterize(pmap, res, robot_radius=radius), **opts)
        space = pmap.inflate(radius) if radius else pmap
    else:
        planner = cls(pmap, **spec.options)
        space = pmap
    return planner, space, time.perf_counter() - t0


def _row(map_label, spec, k, rep, status, length, optimum, expansions, build_s, compile_s,
         query_s, note=""):
    ratio = length / optimum if math.isfinite(length) and optimum and math.isfinite(optimum) \
        else math.inf
    return {"map": map_label, "planner": spec.label, "query": k, "repetition": rep,
            "status": status, "length": length, "optimum": optimum, "ratio": ratio,
            "expansions": expansions, "build_s": build_s, "compile_s": compile_s,
            "query_s": query_s, "note": note}


def run_suite(suite: Suite, *, only: Sequence[str] | None = None, queries: int | None = None,
              seed: int | None = None,
              progress: Callable[[str], None] | None = None) -> list[dict[str, Any]]:
    """Run a suite; one row per (map, planner, query, repetition) with :data:`COLUMNS`.

    Queries are seeded random pairs of free points of each map (``seed`` + the map's
    index); the optimum of each is the visibility graph's length. A planner's error on a
    query is a row with status ``invalid_query`` and the message as ``note``; a path that
    fails :func:`polyplan.testing.assert_path_valid` is status ``invalid_path``, never
    counted as solved.

    Examples
    --------
    >>> from polyplan.bench import load_suite
    >>> s = load_suite('[queries]\\ncount = 2\\n[[maps]]\\nname = "office"\\n'
    ...                '[[planners]]\\nname = "polyanya"\\n')
    >>> rows = run_suite(s)
    >>> [(r["planner"], r["status"], round(r["ratio"], 9)) for r in rows]
    [('polyanya', 'solved', 1.0), ('polyanya', 'solved', 1.0)]
    """
    count = suite.query_count if queries is None else queries
    base_seed = suite.seed if seed is None else seed
    specs = [p for p in suite.planners if only is None or p.label in only or p.name in only]
    rows: list[dict[str, Any]] = []
    compiled: dict[type, float] = {}
    for m, mspec in enumerate(suite.maps):
        pmap = load_map(mspec)
        pts = pmap.sample_free(2 * count, seed=base_seed + m)
        pairs = list(zip(pts[:count], pts[count:]))
        reference = polyplan.VisibilityGraph(pmap)
        optimum = [reference.query(s, t).length for s, t in pairs]
        for spec in specs:
            cls = planner_class(spec.name)
            compiled.update(warm_up([cls]))
            planner, space, build_s = _build(spec, cls, pmap)
            if progress is not None:
                progress(f"{mspec.label}: {spec.label}")
            for k, (s, t) in enumerate(pairs):
                for rep in range(suite.repetitions):
                    t0 = time.perf_counter()
                    try:
                        res = planner.query(s, t)
                    except InvalidQueryError as exc:
                        rows.append(_row(mspec.label, spec, k, rep, "invalid_query", math.inf,
                                         optimum[k], 0, build_s, compiled[cls],
                                         time.perf_counter() - t0, str(exc)))
                        continue
                    query_s = time.perf_counter() - t0
                    status, note = str(res.status), ""
                    if res.ok:
                        try:
                            assert_path_valid(space, res, s, t)
                        except AssertionError as exc:
                            status, note = "invalid_path", str(exc).splitlines()[0]
                    rows.append(_row(mspec.label, spec, k, rep, status, res.length,
                                     optimum[k], res.stats.expansions, build_s, compiled[cls],
                                     query_s, note))
    return rows
