"""The tasks of a run: every planner built once per map, warmed up, every path validated.

A run is a list of *tasks*, one per (map, planner): :func:`prepare_map` reads a map and
draws its queries with their reference lengths once; :func:`run_task` builds one planner on
it, warms it up and answers every query, returning its rows
(:func:`polyplan.bench.run.run_suite` runs them here or on Dask).
"""

from __future__ import annotations

import inspect
import json
import math
import time
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import shapely

import gridbridge
import polyplan
from gridbridge.bridge.registries import planner_class, warm_up
from gridbridge.bridge.worlds import planner_setting, polygon_map_of, read_world
from gridbridge.replanning.navigate import NAV_PLANNERS
from polyplan import datasets
from polyplan.bench.peers import PeerUnavailable, peer_class
from polyplan.bench.queries import Query, sample_queries, split_counts
from polyplan.bench.suite import MapSpec, PlannerSpec, grid_options
from polyplan.core import Status, check_choice, check_number, path_length
from polyplan.errors import InvalidOptionError, InvalidQueryError, PolyplanError
from polyplan.maps import PolygonMap
from polyplan.testing import assert_path_valid

__all__ = ["prepare_map", "run_task", "load_map", "progress_bar", "Prepared", "COLUMNS",
           "TIME_COLUMNS"]

#: The columns of every row, in the order of ``results.csv``.
COLUMNS = ("map", "planner", "options", "query", "kind", "repetition", "status", "length",
           "optimum", "reference", "ratio", "expansions", "generated", "counters", "map_size",
           "clearance", "mean_clearance", "build_s", "build_mb", "compile_s", "first_query_s",
           "query_s", "note")

#: The columns that hold times (they differ between runs; everything else must not).
TIME_COLUMNS = ("build_s", "compile_s", "first_query_s", "query_s")

#: Consecutive timeouts after which a planner's remaining queries on a map are skipped.
TIMEOUTS_BEFORE_SKIP = 3


def random_grid(n: int, density: float, seed: int) -> gridbridge.OccupancyGrid:
    """An ``n`` x ``n`` grid whose cells are blocked independently with probability
    ``density`` (seeded)."""
    rng = np.random.default_rng(seed)
    return gridbridge.OccupancyGrid(rng.random((n, n)) < density)


def load_map(spec: MapSpec) -> Any:
    """The world a suite entry names: a PolygonMap, a NavMesh or an OccupancyGrid."""
    if spec.kind == "random_grid":
        v = spec.value
        return random_grid(v["n"], v["density"], v["seed"])
    if spec.kind == "random_world":
        v = spec.value
        return polyplan.random_world(v["n"], seed=v.get("seed", 0), size=v.get("size", 100.0))
    if spec.kind == "file":
        return read_world(spec.value, resolution=spec.resolution)
    return datasets.load(spec.value)


_NO_VISITED = np.empty((0, 2), np.int64)


def _kept(got: tuple) -> tuple:
    """An answer as kept until the checks after the timed loop: without a grid result's
    expanded cells, which the checks do not read and which take up to megabytes per query
    (hundreds of queries of a 512 x 512 map would otherwise stay in memory at once)."""
    status, res, *rest = got
    visited = getattr(res, "visited", None)
    if visited is not None and len(visited):
        res = replace(res, visited=_NO_VISITED)
    return (status, res, *rest)


@dataclass
class Prepared:
    """One map ready for its tasks: the world, its polygon map (made when first asked for:
    vectorising a large grid is not free, and a navigation needs none), the queries with
    their reference lengths, and its size (polygon vertices, or free cells of a grid)."""

    label: str
    world: Any
    polygon: PolygonMap | None
    queries: list[Query]
    size: int
    reference: str = ""
    missing: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def pmap(self) -> PolygonMap:
        if self.polygon is None:
            self.polygon = polygon_map_of(self.world)[0]
        return self.polygon


def prepare_map(spec: MapSpec, *, count: int, mix: dict[str, float], seed: int,
                goals: int | None = None) -> Prepared:
    """Read a map and draw its queries: the scenario's (the first ``limit``, or a
    ``sample`` drawn with ``seed``), or ``count`` seeded random pairs of ``mix``. The
    reference length of each is the scenario's optimum on a grid, else the visibility
    graph's (unless the map says ``optimum = false``)."""
    if spec.missing:
        return Prepared(spec.label, None, None, [], 0, missing=spec.missing)  # type: ignore
    world = load_map(spec)
    if isinstance(world, gridbridge.OccupancyGrid):
        pmap, size = None, int(np.count_nonzero(world.free))
    else:
        pmap = polygon_map_of(world)[0]
        size = len(pmap.vertices)
    if spec.kind == "random_grid":
        return _grid_queries(spec, world, count, mix, seed, size)
    if pmap is None and (spec.scen is None or spec.optimum):
        pmap = polygon_map_of(world)[0]
    if spec.scen is not None:
        scens = gridbridge.read_scenarios(spec.scen)
        if spec.top_fraction is not None and scens:
            top = max(s.bucket for s in scens)
            scens = [s for s in scens if s.bucket >= (1.0 - spec.top_fraction) * top]
        scens = scens[:spec.limit]
        if spec.sample is not None and spec.sample < len(scens):
            pick = np.random.default_rng(seed).choice(len(scens), spec.sample, replace=False)
            scens = [scens[i] for i in sorted(pick)]
        if isinstance(world, gridbridge.OccupancyGrid):
            # Exact for the grid's 8-connected rule, in map units.
            queries = [Query(_point(world, sc.start_cell), _point(world, sc.goal_cell), "scen",
                             sc.optimal_length * world.resolution) for sc in scens]
            return Prepared(spec.label, world, pmap, queries, size, "scenario")
        # On a polygon map or mesh the scenario's octile length only bounds the any-angle
        # optimum from above: the visibility graph gives the exact one where asked.
        queries = [Query(sc.start_point, sc.goal_point, "scen", sc.optimal_length)
                   for sc in scens]
        reference = "scenario (octile, an upper bound)"
    elif spec.pairs:
        queries = [Query(s, t, "given") for s, t in spec.pairs]
        reference = "none"
    else:
        queries = sample_queries(pmap, count, mix, seed=seed, goals=goals, clear=spec.clear)
        reference = "none"
    if not spec.optimum:
        if spec.scen is None:
            queries = [q._replace(optimum=math.nan) for q in queries]
        return Prepared(spec.label, world, pmap, queries, size, reference)
    exact = polyplan.VisibilityGraph(pmap)
    queries = [q._replace(optimum=exact.query(q.start, q.goal).length) for q in queries]
    return Prepared(spec.label, world, pmap, queries, size, "visibility_graph")


def _grid_queries(spec: MapSpec, grid: Any, count: int, mix: dict[str, float], seed: int,
                  size: int) -> Prepared:
    """Queries of a random grid: given pairs, or seeded pairs of free cell centres in its
    largest free component (``far``: at least half the grid's side apart in either axis);
    the reference is the exact 8-connected length (A* on the grid)."""
    if spec.pairs:
        queries = [Query(s, t, "given") for s, t in spec.pairs]
    else:
        bad = [k for k in mix if k not in ("random", "far")]
        if bad:
            raise InvalidOptionError(f"map {spec.label!r}: a random grid's queries are "
                                     f"random or far pairs, not {', '.join(bad)}")
        labels, n = grid.free_components()
        if n == 0:
            raise InvalidOptionError(f"map {spec.label!r} has no free cell")
        big = int(np.argmax(np.bincount(labels.ravel())[1:])) + 1
        cells = np.argwhere(labels == big)
        rng = np.random.default_rng(seed)
        side = max(grid.shape)
        queries = []
        for kind, k in split_counts(count, mix).items():
            got = 0
            for _ in range(1000 * max(k, 1)):
                if got == k:
                    break
                a, b = cells[rng.integers(len(cells), size=2)]
                if (a == b).all() or (kind == "far" and np.abs(a - b).max() < side // 2):
                    continue
                queries.append(Query(_point(grid, tuple(a)), _point(grid, tuple(b)), kind))
                got += 1
    if not spec.optimum:
        return Prepared(spec.label, grid, None, queries, size, "none")
    astar = gridbridge.AStar(grid)
    queries = [q._replace(optimum=astar.query(q.start, q.goal).length) for q in queries]
    return Prepared(spec.label, grid, None, queries, size, "grid A* (8-connected)")


def _point(grid: Any, cell: tuple[int, int]) -> tuple[float, float]:
    x, y = grid.cell_to_world(cell)
    return float(x), float(y)


def _peer_space(cls: type, spec: PlannerSpec, prepared: Prepared) -> tuple[Any, PolygonMap,
                                                                           dict[str, Any]]:
    """What a peer is built on, the polygon map its paths must stay in, its own options."""
    world = prepared.world
    if cls.kind == "grid":
        res, radius, opts = grid_options(spec)
        s = planner_setting(gridbridge.AStar, world, robot_radius=radius, resolution=res,
                            check_map=prepared.pmap)
        return s.space, s.check_map, opts
    return prepared.pmap, prepared.pmap, dict(spec.options)


def _builder(spec: PlannerSpec, prepared: Prepared) -> tuple[Callable[[], Any], PolygonMap,
                                                             float, float, Callable]:
    """``(build, check_map, compile_s, setup_s, answer)``: ``build()`` makes the planner
    (``setup_s`` is the time spent before it, rasterising or inflating the map), ``answer``
    turns ``(planner, s, t)`` into ``(status, path, length, expansions, generated,
    counters)``."""
    if spec.peer:
        cls = peer_class(spec.name)
        t0 = time.perf_counter()
        space, check, opts = _peer_space(cls, spec, prepared)
        setup_s = time.perf_counter() - t0

        def peer_answer(p, s, t):
            a = p.query(s, t)
            if a.path is None:
                return "no_path", None, math.inf, a.expansions, 0, dict(a.extra or {})
            return "solved", a.path, path_length(a.path), a.expansions, 0, a.extra or {}

        return (lambda: cls(space, **opts)), check, 0.0, setup_s, peer_answer
    cls = planner_class(spec.name)
    compile_s = warm_up([cls])[cls]
    if issubclass(cls, gridbridge.GridPlanner):
        res, radius, opts = grid_options(spec)
    else:
        res, radius, opts = None, 0.0, dict(spec.options)
        if "robot_radius" in opts:
            radius = grid_options(spec)[1]
            del opts["robot_radius"]
    params = inspect.signature(cls).parameters
    unknown = [k for k in opts if k not in params or k in ("pmap", "grid")]
    if unknown:
        allowed = [k for k, p in params.items() if p.kind is p.KEYWORD_ONLY]
        raise InvalidOptionError(f"planner {spec.label!r}: unknown option {unknown[0]!r}; "
                                 f"{cls.name} takes {', '.join(allowed) or 'no options'}"
                                 f"{' (and resolution, robot_radius)' if res is not None else ''}")
    t0 = time.perf_counter()
    setting = planner_setting(cls, prepared.world, robot_radius=radius, resolution=res,
                              check_map=prepared.pmap)
    setup_s = time.perf_counter() - t0

    def answer(p, s, t):
        r = p.query(s, t)
        # The counters are filtered when the row is written, after the clock stops.
        status = "solved" if r.status is Status.SOLVED else str(r.status)
        return status, r, r.length, r.stats.expansions, r.stats.generated, r.stats.extra

    return ((lambda: setting.build(setting.space, **opts)), setting.check_map, compile_s,
            setup_s, answer)


def _row(prepared: Prepared, spec: PlannerSpec, k: int, rep: int, status: str,
         length: float = math.inf, **values: Any) -> dict[str, Any]:
    q = prepared.queries[k] if k >= 0 else None
    optimum = q.optimum if q is not None else math.nan
    finite = math.isfinite(length) and math.isfinite(optimum) and optimum > 0
    row = {"map": prepared.label, "planner": spec.label,
           "options": json.dumps(spec.options, sort_keys=True), "query": k,
           "kind": q.kind if q is not None else "", "repetition": rep, "status": status,
           "length": length, "optimum": optimum, "reference": prepared.reference,
           "ratio": length / optimum if finite else (1.0 if length == optimum == 0 else
                                                    math.inf),
           "expansions": 0, "generated": 0, "counters": "{}", "map_size": prepared.size,
           "clearance": math.nan, "mean_clearance": math.nan,
           "build_s": math.nan, "build_mb": math.nan, "compile_s": math.nan,
           "first_query_s": math.nan, "query_s": math.nan, "note": ""}
    row.update(values)
    return row


def _clearances(walls: Any, path: np.ndarray) -> tuple[float, float]:
    """The smallest distance to the walls along the path from its first turn to its last
    (the ends and their segments are the query's, alike for every planner; ``nan`` for a
    straight path), and the mean over 200 points evenly spaced along all of it."""
    line = shapely.linestrings(path)
    pts = shapely.line_interpolate_point(line, np.linspace(0.0, 1.0, 200), normalized=True)
    inner = path[1:-1]
    if len(inner) == 0:
        smallest = math.nan
    else:
        geom = shapely.linestrings(inner) if len(inner) > 1 else shapely.points(inner[0])
        smallest = float(shapely.distance(geom, walls))
    return smallest, float(shapely.distance(pts, walls).mean())


def _peak_mb(build: Callable[[], Any]) -> float:
    tracemalloc.start()
    try:
        build()
        return tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()


#: The options of a navigator besides those of :func:`gridbridge.navigate`
#: (``sensor_cells``: the sensor radius in cells, for suites whose maps differ in cell size).
_NAV_KEYS = ("resolution", "robot_radius", "sensor_cells")


def _trajectory_fault(grid: Any, cells: np.ndarray, rule: Any) -> str:
    """Why a navigation's cell sequence is not a valid move sequence on ``grid`` (every
    cell free, every step one allowed move of ``rule``), or "" when it is."""
    blocked = grid.blocked
    if len(cells) and blocked[cells[:, 0], cells[:, 1]].any():
        return "the trajectory enters a blocked cell"
    steps = np.diff(cells, axis=0)
    if len(steps) and (np.abs(steps).max() > 1 or (steps == 0).all(axis=1).any()):
        return "the trajectory jumps or stands still between steps"
    diag = np.flatnonzero((steps != 0).all(axis=1))
    if len(diag) and rule.connectivity == 4:
        return "the trajectory moves diagonally under 4-connectivity"
    if len(diag):
        a = cells[diag]
        side1 = blocked[a[:, 0] + steps[diag, 0], a[:, 1]]
        side2 = blocked[a[:, 0], a[:, 1] + steps[diag, 1]]
        cut = (side1 & side2) if rule.corner_cutting else (side1 | side2)
        if cut.any():
            return "the trajectory cuts a blocked corner"
    return ""


def _navigation_rows(prepared: Prepared, spec: PlannerSpec, repetitions: int,
                     time_limit: float, tick: Callable[[int], None] | None
                     ) -> list[dict[str, Any]]:
    """A navigator's rows: one :func:`gridbridge.navigate` run per query and repetition,
    from the cell of the start to the cell of the goal (their centres), on the map's grid
    (its raster at ``resolution`` on a polygon map). ``length`` is the distance driven,
    ``query_s`` the planning time of the run (compilation apart, in ``compile_s``),
    ``expansions`` its total; the trajectory is checked move by move on the grid."""
    opts = {k: v for k, v in spec.options.items() if k not in _NAV_KEYS}
    res, radius, _ = grid_options(spec)
    check_choice(f"navigator {spec.label!r}", spec.name, NAV_PLANNERS)
    t0 = time.perf_counter()
    world = prepared.world
    try:
        if isinstance(world, gridbridge.OccupancyGrid):
            # Moves are checked on the grid itself: no polygon map is needed.
            grid = world.inflate(radius) if radius else world
        else:
            grid = planner_setting(gridbridge.AStar, world, robot_radius=radius,
                                   resolution=res, check_map=prepared.pmap).space
    except PolyplanError as exc:
        return [_row(prepared, spec, -1, 0, "build_error", note=" ".join(str(exc).split()))]
    if "sensor_cells" in spec.options:
        opts["sensor_radius"] = grid.resolution * check_number(
            f"navigator {spec.label!r}: sensor_cells", spec.options["sensor_cells"], minimum=1)
    rule = gridbridge.MovementRule(connectivity=opts.get("connectivity", 8),
                                   corner_cutting=opts.get("corner_cutting", False))
    common: dict[str, Any] = {"build_s": time.perf_counter() - t0, "compile_s": 0.0}
    rows: list[dict[str, Any]] = []
    first = True
    for k in spec.picks(len(prepared.queries)):
        q = prepared.queries[k]
        for rep in range(repetitions):
            try:
                ends = [grid.cell_to_world(grid.check_point(p, role)[1])
                        for p, role in ((q.start, "start"), (q.goal, "goal"))]
                nav = gridbridge.navigate(grid, ends[0], ends[1], planner=spec.name, **opts)
            except InvalidQueryError as exc:
                rows.append(_row(prepared, spec, k, rep, "invalid_query", **common,
                                 note=" ".join(str(exc).split())))
                continue
            if first:
                common["compile_s"], first = nav.compile_s, False
            query_s = float(nav.replan_times.sum())
            status, length, note = str(nav.status), math.inf, ""
            if nav.reached:
                note = _trajectory_fault(grid, nav.cells, rule)
                if note:
                    status = "invalid_path"
                else:
                    status, length = "solved", path_length(nav.trajectory)
            if query_s > time_limit:
                status, length, note = "timeout", math.inf, f"over {time_limit:g} s"
            counters = {"steps": int(len(nav.cells) - 1), "replans": int(nav.replanned.sum()),
                        "updated": int(nav.updated.sum()),
                        "max_step_ms": float(1e3 * nav.replan_times.max())
                        if len(nav.replan_times) else 0.0}
            rows.append(_row(prepared, spec, k, rep, status, length, **common,
                             expansions=int(nav.expanded.sum()),
                             counters=json.dumps(counters, sort_keys=True), query_s=query_s,
                             note=note))
        if tick is not None:
            tick(repetitions)
    return rows


def run_task(prepared: Prepared, spec: PlannerSpec, *, repetitions: int = 1,
             time_limit: float = math.inf, memory: bool = False, clearance: bool = False,
             tick: Callable[[int], None] | None = None) -> list[dict[str, Any]]:
    """One planner on one prepared map: build, warm up, answer every query; its rows
    (none on a map the planner's ``maps`` leaves out).

    A map whose data is missing, a peer that is not installed or a planner that cannot
    be built on the map gives one row with status ``skipped`` or ``build_error`` and the
    reason as ``note``. A query's error is status ``invalid_query``; a path that fails
    :func:`polyplan.testing.assert_path_valid` is ``invalid_path`` and an answer slower
    than ``time_limit`` is ``timeout``: none of them counts as solved. After
    :data:`TIMEOUTS_BEFORE_SKIP` timeouts in a row the remaining queries are ``skipped``.
    """
    if not spec.runs_on(prepared.label):
        return []
    if prepared.missing:
        return [_row(prepared, spec, -1, 0, "skipped", note=prepared.missing)]
    if spec.max_map_size is not None and prepared.size > spec.max_map_size:
        return [_row(prepared, spec, -1, 0, "skipped",
                     note=f"map size {prepared.size} over max_map_size {spec.max_map_size}")]
    if spec.navigator:
        return _navigation_rows(prepared, spec, repetitions, time_limit, tick)
    try:
        build, check, compile_s, setup_s, answer = _builder(spec, prepared)
    except PeerUnavailable as exc:
        return [_row(prepared, spec, -1, 0, "skipped", note=exc.reason)]
    t0 = time.perf_counter()
    try:
        planner = build()
    except InvalidOptionError:
        raise
    except (PolyplanError, MemoryError) as exc:
        return [_row(prepared, spec, -1, 0, "build_error",
                     note=" ".join(str(exc).split()) or type(exc).__name__)]
    # The build time counts rasterising or inflating the map: it is part of what the
    # planner costs on this map.
    build_s = setup_s + time.perf_counter() - t0
    build_mb = _peak_mb(build) if memory else math.nan
    common = {"build_s": build_s, "build_mb": build_mb, "compile_s": compile_s}
    rows: list[dict[str, Any]] = []
    if not prepared.queries:
        return rows
    # The first query on the real map fills what is filled lazily (indexes, the kernels
    # of a size not met before): recorded apart, never in a timed query. It runs the first
    # query backwards, so that no per-goal cache (a field planner's) serves a timed one.
    q0 = prepared.queries[0]
    t0 = time.perf_counter()
    try:
        answer(planner, q0.goal, q0.start)
    except InvalidQueryError:
        pass  # the timed loop records it
    common["first_query_s"] = time.perf_counter() - t0
    walls = prepared.pmap.free_space.boundary if clearance else None
    # Every query is answered and timed first, its path checked only after the last: the
    # checks (GEOS on the whole map) between timed queries would evict the caches a query
    # runs on, and add the same ~20 us to every query of every planner.
    timeouts = 0
    answers: list[tuple[int, int, Any]] = []
    for k in spec.picks(len(prepared.queries)):
        q = prepared.queries[k]
        for rep in range(repetitions):
            if timeouts >= TIMEOUTS_BEFORE_SKIP:
                answers.append((k, rep, None))
                continue
            t0 = time.perf_counter()
            try:
                got = answer(planner, q.start, q.goal)
            except InvalidQueryError as exc:
                answers.append((k, rep, (exc, time.perf_counter() - t0)))
                continue
            query_s = time.perf_counter() - t0
            timeouts = timeouts + 1 if query_s > time_limit else 0
            answers.append((k, rep, (_kept(got), query_s)))
        if tick is not None:
            tick(repetitions)
    for k, rep, done in answers:
        q = prepared.queries[k]
        if done is None:
            rows.append(_row(prepared, spec, k, rep, "skipped", **common,
                             note=f"{TIMEOUTS_BEFORE_SKIP} timeouts in a row"))
            continue
        got, query_s = done
        if isinstance(got, InvalidQueryError):
            rows.append(_row(prepared, spec, k, rep, "invalid_query", **common,
                             query_s=query_s, note=" ".join(str(got).split())))
            continue
        status, path, length, expansions, generated, extra = got
        counters = {c: v for c, v in extra.items() if isinstance(v, int | float | bool | str)}
        note = ""
        if query_s > time_limit:
            status, length, note = "timeout", math.inf, f"over {time_limit:g} s"
        elif status == "solved":
            try:
                assert_path_valid(check, path, q.start, q.goal)
            except AssertionError as exc:
                status, note = "invalid_path", str(exc).splitlines()[0]
        measured = {}
        if walls is not None and status == "solved":
            pts = path.path if hasattr(path, "path") else path
            measured["clearance"], measured["mean_clearance"] = _clearances(walls, pts)
        rows.append(_row(prepared, spec, k, rep, status, length, **common, **measured,
                         expansions=int(expansions), generated=int(generated),
                         counters=json.dumps(counters, sort_keys=True),
                         query_s=query_s, note=note))
    return rows


def progress_bar(total: int, enabled: bool, unit: str = "query"):
    """A tqdm bar (terminal or notebook) of ``total`` steps, or None when not ``enabled``
    or tqdm is not installed (it comes with the ``bench`` extra)."""
    if not enabled:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm(total=total, unit=unit, dynamic_ncols=True)
