"""One planner protocol, and the query template every planner of both packages follows.

A planner is built once, ``cls(map, *, option=...)`` (all precomputation in the
constructor, options keyword-only), and answers ``query(start, goal, *, max_expansions=None)``
with a :class:`~polyplan.PlanResult` in world coordinates. A query never changes the planner
(bar a per-goal cache, :class:`~polyplan.core.cache.GoalCache`), so it is safe to call again
and to share.

:class:`PlannerBase` holds that query once: check the budget and the two points, run the
planner's own search (``_plan``), and turn what it found into the result with the query's
time. The map-specific bases fill in the two ends: :class:`polyplan.PolygonPlanner` for
polygon maps, :class:`gridbridge.GridPlanner` for occupancy grids.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from polyplan.core.result import BuildStats, PlanResult, Status
from polyplan.core.validation import check_budget

__all__ = ["Planner", "PlannerBase", "Plan"]


@runtime_checkable
class Planner(Protocol):
    """What every planner looks like.

    Capability flags decide which contract assertions the test suite applies: ``optimal``
    planners must match the visibility graph's length to 1e-9, all others must never be
    shorter than it; ``any_angle`` planners reach a goal in sight by the straight segment;
    ``incremental`` planners may keep search state between calls; ``complete`` planners find
    a path whenever their representation of the map holds one (a potential field, which can
    stop in a local minimum, is not).
    """

    name: ClassVar[str]
    optimal: ClassVar[bool]
    any_angle: ClassVar[bool]
    incremental: ClassVar[bool]
    complete: ClassVar[bool]
    build_stats: BuildStats

    def query(self, start: Any, goal: Any, *, max_expansions: int | None = None) -> PlanResult:
        """Plan from ``start`` to ``goal`` (world points)."""
        ...


@dataclass
class Plan:
    """What a polygon planner's ``_plan`` found, before the query's time and result type.

    Attributes
    ----------
    status : Status
    path : ndarray of shape (N, 2) or None
        World points, start first; the base puts the exact query points at both ends.
    expansions, generated : int
        The search's counters.
    extra : dict
        Planner-specific counters for :attr:`~polyplan.SearchStats.extra`.
    length : float or None
        Set only by :meth:`from_kernel`: the length of a finished ``path``, which the result
        then takes as it is.
    """

    status: Status
    path: np.ndarray | None = None
    expansions: int = 0
    generated: int = 0
    extra: dict[str, Any] = field(default_factory=dict)
    length: float | None = None

    @classmethod
    def from_kernel(cls, path: np.ndarray, length: float, expansions: int, generated: int,
                    extra: dict[str, Any]) -> Plan:
        """A solved plan whose path a compiled kernel finished for this query.

        ``path`` must be the kernel's own new float64 array of shape (N, 2), N >= 2, that
        nothing else refers to, already starting at the exact start and ending at the exact
        goal, and ``length`` its length: the result keeps both as they are (no copy, no
        re-measuring), which on a query of a few microseconds is much of the cost.
        """
        return cls(Status.SOLVED, path, expansions, generated, extra, float(length))

    @classmethod
    def straight(cls, start: np.ndarray, goal: np.ndarray, **extra: Any) -> Plan:
        """The straight segment: a goal in sight, or start == goal."""
        return cls(Status.SOLVED, np.array([start, goal], dtype=float), extra=extra)


class PlannerBase:
    """The query template: validate -> ``_plan`` -> finish.

    Subclasses set the class attributes and implement three hooks:

    * ``_check_ends(start, goal)``: validate the query points against the map (raising
      :class:`~polyplan.InvalidQueryError`) and return them in the form ``_plan`` takes;
    * ``_plan(s, t, budget, **options)``: the search itself, with ``budget`` the expansion
      limit (-1 for none);
    * ``_finish(plan, s, t, elapsed)``: the result, with the query's wall time.

    A planner with query options beyond the budget (``Polyanya(...).query(trace=True)``)
    validates them in its own ``query`` and passes them through :meth:`_query`.
    """

    name: ClassVar[str] = ""
    optimal: ClassVar[bool] = False
    any_angle: ClassVar[bool] = False
    incremental: ClassVar[bool] = False
    #: Whether ``query(t, s)`` gives the length of ``query(s, t)``: true of every optimal
    #: planner and of the approximate ones that search both ways alike; false of one that
    #: works from precomputed distances to the goal.
    symmetric: ClassVar[bool] = True
    #: Whether it finds a path whenever its representation of the map (the polygon map or
    #: the grid it was built on) holds one; an incomplete planner (a potential field, a
    #: sampled roadmap) may answer NO_PATH where a path exists.
    complete: ClassVar[bool] = True
    build_stats: BuildStats

    def query(self, start: Any, goal: Any, *, max_expansions: int | None = None) -> PlanResult:
        """Plan from world point ``start`` to world point ``goal``.

        Parameters
        ----------
        start, goal : (x, y)
            Points in the map's free space.
        max_expansions : int, optional
            Stop with ``Status.BUDGET_EXHAUSTED`` after this many expansions (what an
            expansion is depends on the planner; its documentation says).

        Returns
        -------
        PlanResult
            ``SOLVED`` with a path from the exact start to the exact goal, ``NO_PATH`` when
            the goal cannot be reached, or ``BUDGET_EXHAUSTED``.

        Raises
        ------
        InvalidQueryError
            When start or goal lies outside the free space (the message names the point and
            where it lies) or ``max_expansions`` is not a positive integer.
        """
        return self._query(start, goal, max_expansions)

    def _query(self, start: Any, goal: Any, max_expansions: Any, **options: Any) -> PlanResult:
        t0 = time.perf_counter()
        budget = check_budget(max_expansions)
        s, t = self._check_ends(start, goal)
        plan = self._plan(s, t, budget, **options)
        return self._finish(plan, s, t, time.perf_counter() - t0)

    def _check_ends(self, start: Any, goal: Any) -> tuple[Any, Any]:
        raise NotImplementedError

    def _plan(self, s: Any, t: Any, budget: int, **options: Any) -> Any:
        raise NotImplementedError

    def _finish(self, plan: Any, s: Any, t: Any, elapsed: float) -> PlanResult:
        raise NotImplementedError
