"""Polygon against grid: the same query on the exact map and on its rasterisations.

:func:`compare` answers one query with the exact polygon planner and with grid planners on
grids of several resolutions, and reports each length as a ratio to the exact optimum, which
is the whole point of the bridge: how much do resolution, connectivity and any-angle search
cost in path length, and what do they save in time?
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import polyplan
from gridbridge.bridge.rasterize import rasterize
from gridbridge.bridge.registries import warm_up
from gridbridge.grid import OccupancyGrid
from gridbridge.planners.base import PLANNERS
from polyplan.core import check_number
from polyplan.core.result import PlanResult
from polyplan.errors import InvalidQueryError
from polyplan.maps.polygon_map import PolygonMap
from polyplan.planning.base import check_map

__all__ = ["ComparisonRow", "compare", "comparison_table", "DEFAULT_GRID_PLANNERS"]

#: The grid planners :func:`compare` runs by default.
DEFAULT_GRID_PLANNERS = ("distance_transform", "astar", "jps", "theta_star", "lazy_theta_star")


@dataclass(frozen=True)
class ComparisonRow:
    """One planner on one map representation.

    Attributes
    ----------
    planner : str
        Registry name (polygon or grid).
    resolution : float or None
        Cell size of the grid; ``None`` for the exact polygon planner.
    status : str
        ``"solved"``, ``"no_path"``, ``"budget_exhausted"``, or ``"invalid_query"`` when the
        start or goal falls in a blocked cell of that grid (see ``note``).
    length : float
        World path length (``inf`` unless solved).
    ratio : float
        ``length`` divided by the exact polygon optimum (``inf`` unless both are solved).
    expansions : int
    query_s : float
        Query time in seconds.
    build_s : float
        Time to rasterise the map (grid rows) plus the planner's constructor.
    note : str
        Why a row has no result, if it has none.
    result : PlanResult or None
        The result itself (for plotting); not part of :meth:`as_dict`.
    """

    planner: str
    resolution: float | None
    status: str
    length: float
    ratio: float
    expansions: int
    query_s: float
    build_s: float
    note: str = ""
    result: PlanResult | None = field(default=None, repr=False, compare=False)

    def as_dict(self) -> dict[str, Any]:
        """The row as a plain dictionary (without ``result``)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "result"}


def _row(name: str, res: float | None, result: PlanResult | None, exact: float,
         query_s: float, build_s: float, note: str = "") -> ComparisonRow:
    if result is None:
        return ComparisonRow(name, res, "invalid_query", math.inf, math.inf, 0, 0.0, build_s,
                             note)
    ratio = result.length / exact if result.ok and math.isfinite(exact) and exact > 0 else (
        1.0 if result.ok and exact == 0 else math.inf)
    return ComparisonRow(name, res, str(result.status), result.length, ratio,
                         result.stats.expansions, query_s, build_s, note, result)


def compare(
    pmap: PolygonMap,
    start: Any,
    goal: Any,
    *,
    resolutions: Sequence[float] = (0.3, 0.1),
    robot_radius: float = 0.0,
    planners: Sequence[str] = DEFAULT_GRID_PLANNERS,
    mode: str = "conservative",
    polygon_planner: str = "visibility_graph",
) -> list[ComparisonRow]:
    """Run one query exactly and on grids, and compare the lengths.

    Parameters
    ----------
    pmap : PolygonMap
    start, goal : (x, y)
        World points in the free space of ``pmap`` (inflated by ``robot_radius``).
    resolutions : sequence of float, default (0.3, 0.1)
        Cell sizes of the grids, in map units.
    robot_radius : float, default 0.0
        Plan for a disk robot: the polygon planner runs on ``pmap.inflate(robot_radius)`` and
        the grids are rasterised from that same configuration space.
    planners : sequence of str
        Names from :data:`gridbridge.PLANNERS`.
    mode : {"conservative", "center"}
        Rasterisation rule (see :func:`gridbridge.rasterize`).
    polygon_planner : str, default "visibility_graph"
        The exact reference, from :data:`polyplan.PLANNERS`.

    Returns
    -------
    list of ComparisonRow
        The polygon planner first, then one row per (resolution, grid planner).

    Examples
    --------
    >>> import polyplan, gridbridge
    >>> pmap = polyplan.datasets.load("office")
    >>> rows = gridbridge.compare(pmap, (2.0, 2.0), (27.0, 17.0), resolutions=(0.3,),
    ...                           planners=("astar",))
    >>> [(r.planner, r.status) for r in rows]
    [('visibility_graph', 'solved'), ('astar', 'solved')]
    >>> rows[1].ratio >= 1.0
    True
    """
    classes = [PLANNERS.resolve(p) for p in planners]
    exact_cls = polyplan.PLANNERS.resolve(polygon_planner)
    res_list = [check_number("resolution", r, above=0, fix="give map units per cell")
                for r in resolutions]
    check_map(pmap)  # before inflate, so that a grid is told to be vectorised
    cspace = pmap.inflate(robot_radius) if robot_radius else pmap
    warm_up([exact_cls, *classes])
    t0 = time.perf_counter()
    exact_planner = exact_cls(cspace)
    t1 = time.perf_counter()
    exact = exact_planner.query(start, goal)
    t2 = time.perf_counter()
    rows = [_row(polygon_planner, None, exact, exact.length, t2 - t1, t1 - t0)]
    for res in res_list:
        t0 = time.perf_counter()
        grid = rasterize(cspace, res, mode=mode)
        raster_s = time.perf_counter() - t0
        for name, cls in zip(planners, classes):
            t0 = time.perf_counter()
            planner = cls(grid)
            t1 = time.perf_counter()
            try:
                out = planner.query(start, goal)
            except InvalidQueryError as exc:
                rows.append(_row(name, res, None, exact.length, 0.0, raster_s + t1 - t0,
                                 str(exc)))
                continue
            t2 = time.perf_counter()
            rows.append(_row(name, res, out, exact.length, t2 - t1, raster_s + t1 - t0))
    return rows


#: The longest note :func:`comparison_table` prints in full.
NOTE_WIDTH = 60


def _short(note: str) -> str:
    note = " ".join(note.split())
    return note if len(note) <= NOTE_WIDTH else note[:NOTE_WIDTH - 3].rstrip() + "..."


def comparison_table(rows: Sequence[ComparisonRow]) -> str:
    """The rows as an aligned text table (what ``polyplan demo`` prints).

    A row without a result (``invalid_query``, ``no_path``, ...) says why in a last
    ``note`` column, shortened to :data:`NOTE_WIDTH` characters; the column is left out
    when every row has a result.

    Examples
    --------
    >>> row = ComparisonRow("astar", 0.1, "solved", 33.1, 1.0139, 812, 0.0021, 0.05)
    >>> print(comparison_table([row]))  # doctest: +NORMALIZE_WHITESPACE
    planner  resolution  status  length   ratio   expansions  query ms  build ms
    -------  ----------  ------  -------  ------  ----------  --------  --------
    astar    0.1         solved  33.1000  1.0139  812         2.10      50.00
    >>> bad = ComparisonRow("jps", 0.5, "invalid_query", math.inf, math.inf, 0, 0.0, 0.01,
    ...                     note="start in blocked cell (0, 2)")
    >>> print(comparison_table([row, bad]))  # doctest: +NORMALIZE_WHITESPACE +ELLIPSIS
    planner  resolution  status         length   ratio   expansions  query ms  build ms  note
    -------  ----------  -------------  -------  ------  ----------  --------  --------  ---...
    astar    0.1         solved         33.1000  1.0139  812         2.10      50.00
    jps      0.5         invalid_query  -        -       0           0.00      10.00  start in ...
    """
    header = ["planner", "resolution", "status", "length", "ratio", "expansions", "query ms",
              "build ms"]
    notes = any(r.note and r.status != "solved" for r in rows)
    if notes:
        header.append("note")
    body = []
    for r in rows:
        body.append([
            r.planner,
            "exact" if r.resolution is None else f"{r.resolution:g}",
            r.status,
            f"{r.length:.4f}" if math.isfinite(r.length) else "-",
            f"{r.ratio:.4f}" if math.isfinite(r.ratio) else "-",
            str(r.expansions),
            f"{1e3 * r.query_s:.2f}",
            f"{1e3 * r.build_s:.2f}",
        ] + ([_short(r.note) if r.status != "solved" else ""] if notes else []))
    widths = [max(len(h), *(len(b[i]) for b in body)) if body else len(h)
              for i, h in enumerate(header)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths)).rstrip(),
             "  ".join("-" * w for w in widths)]
    lines += ["  ".join(c.ljust(w) for c, w in zip(b, widths)).rstrip() for b in body]
    return "\n".join(lines)


def _nice_resolution(extent: float) -> float:
    """The largest 1, 2 or 5 times a power of ten that gives at least 200 cells across."""
    target = extent / 200.0
    power = 10.0 ** math.floor(math.log10(target))
    return max(m * power for m in (1.0, 2.0, 5.0) if m * power <= target)


def demo_grid(pmap: PolygonMap) -> OccupancyGrid:
    """The grid of ``polyplan demo``: the conservative rasterisation of ``pmap`` at about
    1/200 of the map's extent (1, 2 or 5 times a power of ten).

    Examples
    --------
    >>> import polyplan
    >>> demo_grid(polyplan.datasets.load("office")).resolution
    0.1
    """
    xmin, ymin, xmax, ymax = pmap.bounds
    return rasterize(pmap, _nice_resolution(max(xmax - xmin, ymax - ymin)))


def demo_rows(pmap: PolygonMap, start: Any, goal: Any) -> list[ComparisonRow]:
    """The grid planners' rows of ``polyplan demo``: every registered grid planner on
    :func:`demo_grid`, warmed up first (compiled kernels), so no row counts compilation.

    A planner whose start or goal falls in a blocked cell of that grid keeps its row, with
    ``result`` None and the reason in ``note``.
    """
    res = demo_grid(pmap).resolution
    warm_up()
    rows = compare(pmap, start, goal, resolutions=(res,), planners=tuple(PLANNERS))
    return [r for r in rows if r.resolution is not None]
