"""Movement rules shared by every grid planner, line-of-sight test and distance field.

A rule is 4- or 8-connectivity plus the corner policy. Straight steps cost 1 cell and
diagonal steps sqrt(2) cells. Without corner cutting (the default, and the rule the Moving AI
optimal lengths assume) a diagonal step needs both orthogonal neighbours free.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from polyplan.errors import InvalidQueryError

__all__ = ["MovementRule", "SQRT2", "step_allowed", "octile"]

SQRT2 = math.sqrt(2.0)

_ORTHOGONAL = ((0, 1), (1, 0), (0, -1), (-1, 0))
_DIAGONAL = ((1, 1), (1, -1), (-1, -1), (-1, 1))


@dataclass(frozen=True)
class MovementRule:
    """Which steps a grid agent may take.

    Parameters
    ----------
    connectivity : {4, 8}, default 8
        Orthogonal steps only, or orthogonal and diagonal steps.
    corner_cutting : bool, default False
        Allow a diagonal step past a blocked orthogonal neighbour (never past two).

    Examples
    --------
    >>> MovementRule().steps()[:2]
    [(0, 1, 1.0), (1, 0, 1.0)]
    >>> len(MovementRule(connectivity=4).steps())
    4
    """

    connectivity: int = 8
    corner_cutting: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.connectivity, bool) or self.connectivity not in (4, 8):
            raise InvalidQueryError(
                f"connectivity must be 4 or 8, got {self.connectivity!r}"
            )
        if not isinstance(self.corner_cutting, bool | np.bool_):
            raise InvalidQueryError(
                f"corner_cutting must be True or False, got {self.corner_cutting!r}"
            )

    def steps(self) -> list[tuple[int, int, float]]:
        """``(d_row, d_col, cost in cells)`` of every allowed step direction."""
        out = [(dr, dc, 1.0) for dr, dc in _ORTHOGONAL]
        if self.connectivity == 8:
            out += [(dr, dc, SQRT2) for dr, dc in _DIAGONAL]
        return out

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The steps as arrays ``(d_row, d_col, cost)`` for compiled kernels."""
        s = self.steps()
        return (np.array([a for a, _, _ in s], np.int64), np.array([b for _, b, _ in s], np.int64),
                np.array([c for _, _, c in s], np.float64))


@nb.njit(cache=True, inline="always")
def step_allowed(blocked, r, c, dr, dc, corner_cutting):
    """Whether the step (r, c) -> (r + dr, c + dc) is allowed (the source is assumed free)."""
    rows, cols = blocked.shape
    r2, c2 = r + dr, c + dc
    if r2 < 0 or r2 >= rows or c2 < 0 or c2 >= cols or blocked[r2, c2]:
        return False
    if dr != 0 and dc != 0:
        a = blocked[r + dr, c]
        b = blocked[r, c + dc]
        if corner_cutting:
            return not (a and b)
        return not (a or b)
    return True


@nb.njit(cache=True, inline="always")
def octile(r0, c0, r1, c1):
    """Octile distance in cells: consistent for unit orthogonal and sqrt(2) diagonal steps."""
    dr = abs(r1 - r0)
    dc = abs(c1 - c0)
    if dr > dc:
        return dc * 1.4142135623730951 + (dr - dc)
    return dr * 1.4142135623730951 + (dc - dr)
