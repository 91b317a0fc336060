"""One planner protocol and one registry, shared by the CLI, the benchmarks and the tests."""

from __future__ import annotations

from typing import Any, ClassVar, Protocol, runtime_checkable

from .errors import InvalidQueryError
from .polygon_map import PolygonMap
from .result import BuildStats, PlanResult

__all__ = ["Planner", "PLANNERS", "register", "shortest_path"]


@runtime_checkable
class Planner(Protocol):
    """What every polygon-map planner looks like.

    The constructor ``cls(pmap, *, option=...)`` does all precomputation (options are
    keyword-only); :meth:`query` never changes the planner, so it is safe to call again.

    Capability flags decide which contract assertions the test suite applies: ``optimal``
    planners must match the visibility graph's length to 1e-9, all others must never be
    shorter than it.
    """

    name: ClassVar[str]
    optimal: ClassVar[bool]
    any_angle: ClassVar[bool]
    incremental: ClassVar[bool]
    build_stats: BuildStats

    def query(self, start: Any, goal: Any, *, max_expansions: int | None = None) -> PlanResult:
        """Plan from ``start`` to ``goal`` (world points)."""
        ...


#: Registry name -> planner class. Every class is constructed as ``cls(pmap)``.
PLANNERS: dict[str, type] = {}


def register(cls: type) -> type:
    """Class decorator: add a planner class to :data:`PLANNERS` under ``cls.name``."""
    for flag in ("name", "optimal", "any_angle", "incremental"):
        if not hasattr(cls, flag):
            raise TypeError(f"planner class {cls.__name__} lacks the class attribute {flag!r}")
    if cls.name in PLANNERS and PLANNERS[cls.name] is not cls:
        raise ValueError(f"a planner named {cls.name!r} is registered already")
    PLANNERS[cls.name] = cls
    return cls


def shortest_path(
    pmap: PolygonMap,
    start: Any,
    goal: Any,
    *,
    planner: str = "visibility_graph",
    robot_radius: float = 0.0,
) -> PlanResult:
    """Build a planner and answer one query: the friendly one-shot layer.

    Parameters
    ----------
    pmap : PolygonMap
    start, goal : (x, y)
    planner : str, default "visibility_graph"
        A name from :data:`PLANNERS`.
    robot_radius : float, default 0.0
        Plan for a disk robot of this radius (on ``pmap.inflate(robot_radius)``).

    Returns
    -------
    PlanResult

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)],
    ...                            [[(4, 0), (6, 0), (6, 8), (4, 8)]])
    >>> res = polyplan.shortest_path(pmap, (1, 1), (9, 1))
    >>> res.path.tolist()
    [[1.0, 1.0], [4.0, 8.0], [6.0, 8.0], [9.0, 1.0]]
    """
    if planner not in PLANNERS:
        raise InvalidQueryError(
            f"unknown planner {planner!r}; choose one of {sorted(PLANNERS)}"
        )
    if not isinstance(pmap, PolygonMap):
        raise InvalidQueryError(
            f"pmap must be a polyplan.PolygonMap, got {type(pmap).__name__}; build one with "
            "PolygonMap(boundary, obstacles) or polyplan.datasets.load(name)"
        )
    if robot_radius:
        pmap = pmap.inflate(robot_radius)
    return PLANNERS[planner](pmap).query(start, goal)
