"""Lazy Theta*: Theta* that checks line of sight only when a cell is expanded.

[Nash, Koenig, Tovey, AAAI'10.] When a cell ``v`` is generated from the expanded cell ``u``
it is simply *assumed* to see ``parent(u)``. Only when ``v`` itself comes off the open list
is that assumption checked; if it fails, ``v``'s parent and g are reset to the best of its
closed neighbours (one of which generated it, so one always exists) before it is expanded.
Most generated cells are never expanded, so far fewer line-of-sight tests are made than by
Theta*, for paths of nearly the same length (the paper reports a length ratio of about 1.002
with a third of the checks).

The search kernel is :func:`gridbridge.planners.any_angle.any_angle_search`, shared with
:class:`~gridbridge.ThetaStar` and run with the lazy flag; this module only names the planner.

Examples
--------
>>> import numpy as np
>>> from gridbridge import OccupancyGrid, ThetaStar
>>> wall = OccupancyGrid(np.array([[0, 0, 0, 0, 0, 0],
...                                [0, 1, 1, 1, 1, 0],
...                                [0, 0, 0, 0, 0, 0]], bool))
>>> lazy = LazyThetaStar(wall).query((0.5, 0.5), (5.5, 2.5))
>>> eager = ThetaStar(wall).query((0.5, 0.5), (5.5, 2.5))
>>> lazy.length == eager.length, lazy.stats.extra, eager.stats.extra["los_checks"]
(True, {'los_checks': 6, 'repairs': 1}, 7)
"""

from __future__ import annotations

from typing import ClassVar

from gridbridge.grid import OccupancyGrid
from gridbridge.planners.any_angle import AnyAnglePlanner
from gridbridge.planners.base import register
from polyplan.core import check_flag

__all__ = ["LazyThetaStar"]


@register
class LazyThetaStar(AnyAnglePlanner):
    """Lazy Theta*: any-angle A* that defers line of sight to expansion time.

    Parameters
    ----------
    grid : OccupancyGrid
    connectivity : {4, 8}, default 8
        The neighbours searched and repaired through; see
        :class:`~gridbridge.ThetaStar` for what 4 means here.
    corner_cutting : bool, default False
        The corner policy of both the steps and the line of sight.
    requeue : bool, default False
        What to do with a cell whose line-of-sight check fails on expansion. ``False`` is
        the published algorithm: repair its parent and g and expand it at once. It came off
        the open list with an optimistic key, though, so it may be closed before cheaper
        cells, and the path can then be longer than the grid optimum of the movement rule
        (rarely, but by more than 10 % on small mazes). ``True`` puts the repaired cell back
        on the open list with its true key when its g rose, which restores the bound
        ``cost <= grid optimum`` that Theta* has, for a few more heap operations (the
        requeued cell's new parent is a neighbour it can step to, so it is not checked
        again).

    Notes
    -----
    Results as for :class:`~gridbridge.ThetaStar`. ``stats.extra["los_checks"]``
    counts the deferred checks (one per expanded cell whose parent is not known to be in
    sight), ``stats.extra["repairs"]`` the checks that failed.

    Examples
    --------
    >>> import numpy as np
    >>> from gridbridge import OccupancyGrid
    >>> grid = OccupancyGrid(np.zeros((3, 5), bool))
    >>> res = LazyThetaStar(grid).query((0.5, 0.5), (4.5, 2.5))
    >>> res.cells.tolist(), res.planner
    ([[0, 0], [2, 4]], 'lazy_theta_star')
    """

    name: ClassVar[str] = "lazy_theta_star"
    lazy: ClassVar[bool] = True

    def __init__(self, grid: OccupancyGrid, *, connectivity: int = 8,
                 corner_cutting: bool = False, requeue: bool = False) -> None:
        self._requeue = check_flag("requeue", requeue)
        super().__init__(grid, connectivity=connectivity, corner_cutting=corner_cutting)

    def __repr__(self) -> str:
        return super().__repr__()[:-1] + f", requeue={self._requeue})"

    @property
    def requeue(self) -> bool:
        """Whether a cell whose g rises in its repair goes back to the open list."""
        return self._requeue
