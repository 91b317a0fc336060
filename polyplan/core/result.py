"""The result type shared by every planner, polygon or grid.

A planner answers every query with a :class:`PlanResult` in world coordinates, so two planners
can be compared row by row. An unreachable goal is a status, not an exception.
"""

from __future__ import annotations

import enum
import math
import time
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar

import numpy as np

from polyplan.errors import NoPathError

__all__ = ["Status", "SearchStats", "BuildStats", "PlanResult", "path_length", "SOLVED_CODE",
           "NO_PATH_CODE", "BUDGET_CODE", "GROW_CODE"]

#: The status codes compiled kernels return (they cannot return an enum); the one table
#: between them and :class:`Status` is :meth:`Status.from_code` / :attr:`Status.code`.
SOLVED_CODE, NO_PATH_CODE, BUDGET_CODE = 0, 1, 2
#: What a compiled search returns when a buffer it was given (its open list) ran out of room:
#: its caller gives it a larger one and runs it again. Never a query's status.
GROW_CODE = 3


class Status(enum.Enum):
    """How a query ended.

    Examples
    --------
    >>> Status.from_code(NO_PATH_CODE), Status.BUDGET_EXHAUSTED.code
    (<Status.NO_PATH: 'no_path'>, 2)
    """

    SOLVED = "solved"
    NO_PATH = "no_path"
    BUDGET_EXHAUSTED = "budget_exhausted"

    def __str__(self) -> str:
        return self.value

    @classmethod
    def from_code(cls, code: int) -> Status:
        """The status of a kernel's code (:data:`SOLVED_CODE`, :data:`NO_PATH_CODE`,
        :data:`BUDGET_CODE`)."""
        return _BY_CODE[int(code)]

    @property
    def code(self) -> int:
        """The kernel code of this status."""
        return _BY_CODE.index(self)


_BY_CODE = (Status.SOLVED, Status.NO_PATH, Status.BUDGET_EXHAUSTED)


@dataclass(frozen=True)
class SearchStats:
    """Counters of one query.

    Attributes
    ----------
    expansions : int
        Nodes taken off the open list and closed.
    generated : int
        Nodes pushed onto the open list (including re-pushes).
    time_s : float
        Wall time of the whole query in seconds (attachment of start and goal included).
    extra : dict
        Planner-specific counters, e.g. ``{"visibility_checks": 812}``.
    """

    expansions: int = 0
    generated: int = 0
    time_s: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """All counters in one flat dictionary (``extra`` merged in)."""
        out: dict[str, Any] = {
            "expansions": self.expansions,
            "generated": self.generated,
            "time_s": self.time_s,
        }
        out.update(self.extra)
        return out


@dataclass(frozen=True)
class BuildStats:
    """What the constructor of a planner cost and built.

    Attributes
    ----------
    time_s : float
        Wall time of the build in seconds.
    nodes, edges : int
        Size of the roadmap built (0 for planners without one).
    extra : dict
        Planner-specific counters, e.g. candidate pairs tested.
    """

    time_s: float = 0.0
    nodes: int = 0
    edges: int = 0
    extra: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def since(cls, t0: float, *, nodes: int = 0, edges: int = 0, **extra: Any) -> BuildStats:
        """The stats of a build that started at ``time.perf_counter()`` value ``t0``."""
        return cls(time.perf_counter() - t0, int(nodes), int(edges), extra)

    def as_dict(self) -> dict[str, Any]:
        """All counters in one flat dictionary (``extra`` merged in)."""
        out: dict[str, Any] = {"time_s": self.time_s, "nodes": self.nodes, "edges": self.edges}
        out.update(self.extra)
        return out


def frozen_points(values: Any, dims: int, name: str, dtype: type = np.float64) -> np.ndarray:
    """``values`` as a read-only ``(N, dims)`` array: kept when it already is one that owns
    its memory (a planner's own), else copied, so a result never aliases the caller's data.

    Raises
    ------
    ValueError
        For any other shape (a flat list is not reshaped into points: an ``(N, 3)`` path
        given to a 2-D result would silently become other points).
    """
    if isinstance(values, np.ndarray) and values.dtype == dtype and values.ndim == 2 \
            and values.shape[1] == dims:
        if values.base is None and not values.flags.writeable:
            return values
        arr = values.copy()  # the right shape already: a plain copy, a third of np.array's
        arr.setflags(write=False)
        return arr
    arr = np.array(values, dtype=dtype)
    if arr.size == 0:
        arr = arr.reshape(0, dims)
    elif arr.ndim != 2 or arr.shape[1] != dims:
        raise ValueError(f"{name} must be an (N, {dims}) array, got shape {arr.shape}")
    arr.setflags(write=False)
    return arr


_FIELD_NAMES: dict[type, frozenset[str]] = {}


def unchecked(cls: type, values: dict[str, Any]) -> Any:
    """An instance of the frozen dataclass ``cls`` holding ``values`` (every field, by name)
    as they are: no ``__init__``, no ``__post_init__``, no copies.

    For a planner's own output on its hot path, where every value already is what
    ``__post_init__`` would make of it (read-only arrays of the right shape and dtype that
    nothing else refers to, a path of at least two points when solved): building a frozen
    result field by field and re-checking it costs more than a small compiled search. The
    instance is the ordinary public object (equality, repr, ``dataclasses.replace`` and
    pickling behave as usual).

    Raises
    ------
    TypeError
        When ``values`` does not name exactly the fields of ``cls``.
    """
    names = _FIELD_NAMES.get(cls)
    if names is None:
        names = _FIELD_NAMES.setdefault(cls, frozenset(f.name for f in fields(cls)))
    if values.keys() != names:
        raise TypeError(f"{cls.__name__} needs exactly the fields {sorted(names)}, got "
                        f"{sorted(values)}")
    obj = object.__new__(cls)
    obj.__dict__.update(values)
    return obj


def path_length(path: np.ndarray) -> float:
    """Euclidean length of a polyline.

    Parameters
    ----------
    path : ndarray of shape (N, 2)
        Points in world units.

    Returns
    -------
    float
        Sum of the segment lengths; 0.0 for fewer than two points.

    Examples
    --------
    >>> path_length(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]]))
    6.0
    """
    pts = np.asarray(path, dtype=float)
    if len(pts) < 2:
        return 0.0
    if len(pts) <= 32:
        # A few points: a loop over Python floats costs a fifth of three array operations,
        # and the paths of most exact planners have a handful of points.
        xy = pts.tolist()
        return float(sum(math.dist(a, b) for a, b in zip(xy[:-1], xy[1:])))
    d = pts[1:] - pts[:-1]
    return float(np.hypot(d[:, 0], d[:, 1]).sum())


@dataclass(frozen=True)
class PlanResult:
    """The answer to one query.

    Attributes
    ----------
    status : Status
        ``SOLVED``, ``NO_PATH`` or ``BUDGET_EXHAUSTED``.
    path : ndarray of shape (N, 2)
        Read-only world points, start first and goal last; N >= 2 when solved (start == goal
        gives two equal points), N == 0 otherwise.
    length : float
        Euclidean length of ``path``; ``inf`` when not solved.
    planner : str
        Registry name of the planner that answered.
    stats : SearchStats
        Counters of the query.

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)], [])
    >>> res = polyplan.shortest_path(pmap, (1, 1), (4, 5))
    >>> res.status, res.length
    (<Status.SOLVED: 'solved'>, 5.0)
    """

    status: Status
    path: np.ndarray
    length: float
    planner: str
    stats: SearchStats = field(default_factory=SearchStats)

    #: Coordinates per path point: 2 here; results of poses or 3-D points set 3.
    point_dims: ClassVar[int] = 2

    def __post_init__(self) -> None:
        object.__setattr__(self, "path", frozen_points(self.path, self.point_dims, "path"))
        if self.status is Status.SOLVED and len(self.path) < 2:
            raise ValueError(f"a solved {type(self).__name__} needs a path of at least 2 "
                             "points")

    @classmethod
    def solved(cls, path: np.ndarray, planner: str, stats: SearchStats) -> PlanResult:
        """A solved result whose length is measured from ``path`` itself."""
        pts = frozen_points(path, cls.point_dims, "path")
        return cls(Status.SOLVED, pts, path_length(pts), planner, stats)

    @classmethod
    def failed(cls, status: Status, planner: str, stats: SearchStats) -> PlanResult:
        """A result without a path (``NO_PATH`` or ``BUDGET_EXHAUSTED``)."""
        return cls(status, np.empty((0, cls.point_dims)), math.inf, planner, stats)

    @property
    def ok(self) -> bool:
        """True when ``status`` is ``SOLVED``."""
        return self.status is Status.SOLVED

    def raise_for_status(self) -> PlanResult:
        """Return ``self`` when solved, else raise :class:`~polyplan.NoPathError`."""
        if self.status is not Status.SOLVED:
            raise NoPathError(
                f"planner {self.planner!r} found no path (status {self.status.value}); "
                "check that start and goal lie in one free component, or raise the budget"
            )
        return self
