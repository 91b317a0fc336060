"""The movement rule: the only copy, shared by every grid planner, line of sight and field.

A rule is 4- or 8-connectivity plus the corner policy. Straight steps cost 1 cell and
diagonal steps sqrt(2) cells. Without corner cutting (the default, and the rule the Moving AI
optimal lengths assume) a diagonal step needs both orthogonal neighbours free; with it, one.

Everything that asks "may I step from this cell in this direction" asks it here:

* :func:`step_allowed` decides one step on a blocked array;
* :func:`move_masks` evaluates it once per cell and direction and stores the answers as one
  bit per direction in a byte per cell, and :func:`refresh_masks` re-evaluates the cells
  around edited ones (:func:`block_cells`): the search loops then test a bit instead of
  re-reading up to three cells with bounds checks, which halves the time per expansion on
  the 512 x 512 Moving AI maps. Bit ``k`` stands for direction ``k`` of
  :meth:`MovementRule.steps`, and cells are flat indices ``row * cols + col``, so the
  neighbour in direction ``k`` is ``u + offsets[k]``; a set bit also guarantees that the
  neighbour is inside the grid. :class:`MoveTable` holds one grid's table.
* :func:`heuristic` is the consistent distance estimate of a rule: octile for 8-connected
  steps (with or without corner cutting the steps still cost 1 and sqrt(2)), Manhattan for
  4-connected ones, or zero.

Examples
--------
>>> import numpy as np

From cell (0, 0) of a 2 x 2 grid whose cell (0, 1) is blocked, the diagonal to (1, 1) passes
the blocked corner:

>>> blocked = np.array([[0, 1], [0, 0]], bool)
>>> steps = MovementRule().steps()
>>> table = MoveTable(blocked, MovementRule())
>>> [(dr, dc) for k, (dr, dc, _) in enumerate(steps) if table.masks[0] >> k & 1]
[(1, 0)]
>>> table = MoveTable(blocked, MovementRule(corner_cutting=True))
>>> [(dr, dc) for k, (dr, dc, _) in enumerate(steps) if table.masks[0] >> k & 1]
[(1, 0), (1, 1)]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from polyplan.core import check_flag, option_error

__all__ = ["MovementRule", "MoveTable", "SQRT2", "step_allowed", "octile", "heuristic",
           "heuristic_field", "H_ZERO", "H_MANHATTAN", "H_OCTILE", "move_masks",
           "refresh_masks", "block_cells", "flat_to_cells", "unravel_cells"]

SQRT2 = math.sqrt(2.0)

#: Heuristic codes of :func:`heuristic` (compiled kernels take ints, not names).
H_ZERO, H_MANHATTAN, H_OCTILE = 0, 1, 2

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
        if not isinstance(self.connectivity, int | np.integer) or isinstance(
                self.connectivity, bool) or self.connectivity not in (4, 8):
            raise option_error("connectivity", "4 or 8", self.connectivity)
        object.__setattr__(self, "corner_cutting",
                           check_flag("corner_cutting", self.corner_cutting))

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

    @property
    def heuristic_code(self) -> int:
        """The consistent heuristic of the rule: :data:`H_OCTILE` or :data:`H_MANHATTAN`."""
        return H_OCTILE if self.connectivity == 8 else H_MANHATTAN

    def edges(self, blocked: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every allowed step between free cells once, as flat cell ids ``(src, dst)``
        (``row * cols + col``) and costs in cells: the grid's graph, for a sparse solver
        such as ``scipy.sparse.csgraph`` (both directions of a step are allowed alike).

        Examples
        --------
        >>> src, dst, cost = MovementRule().edges(np.zeros((2, 2), bool))
        >>> sorted(zip(src.tolist(), dst.tolist()))
        [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
        """
        free = ~np.asarray(blocked, dtype=bool)
        rows, cols = free.shape
        ids = np.arange(rows * cols, dtype=np.int64).reshape(rows, cols)
        src, dst, cost = [], [], []
        for dr, dc, w in self.steps():
            if dr < 0 or (dr == 0 and dc < 0):
                continue  # the reverse step covers this pair
            r0, r1 = 0, rows - dr
            c0, c1 = max(0, -dc), cols - max(0, dc)
            ok = free[r0:r1, c0:c1] & free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
            if dr and dc:
                a, b = free[r0 + dr:r1 + dr, c0:c1], free[r0:r1, c0 + dc:c1 + dc]
                ok &= (a | b) if self.corner_cutting else (a & b)
            here = ids[r0:r1, c0:c1][ok]
            src.append(here)
            dst.append(here + dr * cols + dc)
            cost.append(np.full(len(here), w))
        return np.concatenate(src), np.concatenate(dst), np.concatenate(cost)

    def allows(self, blocked: np.ndarray, cell: tuple[int, int],
               other: tuple[int, int]) -> bool:
        """Whether the single step ``cell -> other`` (neighbours, ``cell`` free) is allowed."""
        dr, dc = int(other[0]) - int(cell[0]), int(other[1]) - int(cell[1])
        if (dr, dc) not in [(a, b) for a, b, _ in self.steps()]:
            return False
        return bool(step_allowed(blocked, int(cell[0]), int(cell[1]), dr, dc,
                                 self.corner_cutting))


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


@nb.njit(cache=True, inline="always")
def heuristic(r0, c0, r1, c1, mode):
    """The distance estimate ``mode`` (:data:`H_OCTILE`, :data:`H_MANHATTAN`,
    :data:`H_ZERO`) between two cells, in cells."""
    if mode == H_OCTILE:
        return octile(r0, c0, r1, c1)
    if mode == H_MANHATTAN:
        return float(abs(r1 - r0) + abs(c1 - c0))
    return 0.0


@nb.njit(cache=True)
def heuristic_field(rows, cols, goal, mode):
    """:func:`heuristic` from every flat cell to flat cell ``goal``: float array (rows * cols,)."""
    out = np.empty(rows * cols)
    gr = goal // cols
    gc = goal - gr * cols
    for r in range(rows):
        for c in range(cols):
            out[r * cols + c] = heuristic(r, c, gr, gc, mode)
    return out


@nb.njit(cache=True)
def _mask_of(blocked, r, c, drs, dcs, corner_cutting):
    if blocked[r, c]:
        return 0
    bits = 0
    for k in range(drs.shape[0]):
        if step_allowed(blocked, r, c, drs[k], dcs[k], corner_cutting):
            bits |= 1 << k
    return bits


@nb.njit(cache=True)
def move_masks(blocked, drs, dcs, corner_cutting):
    """Per flat cell, a byte whose bit ``k`` says that step ``(drs[k], dcs[k])`` is allowed
    from that cell (0 for blocked cells)."""
    rows, cols = blocked.shape
    out = np.zeros(rows * cols, np.uint8)
    for r in range(rows):
        for c in range(cols):
            out[r * cols + c] = _mask_of(blocked, r, c, drs, dcs, corner_cutting)
    return out


@nb.njit(cache=True)
def refresh_masks(masks, blocked, cells, drs, dcs, corner_cutting):
    """Recompute ``masks[u]`` for the flat cells ``cells`` after ``blocked`` was edited.

    A step's admissibility depends only on cells of its source's 3x3 block, so after an edit
    the cells to refresh are :func:`block_cells` of the edited ones.
    """
    cols = blocked.shape[1]
    for i in range(cells.shape[0]):
        u = cells[i]
        r = u // cols
        masks[u] = _mask_of(blocked, r, u - r * cols, drs, dcs, corner_cutting)


@nb.njit(cache=True)
def block_cells(changed, rows, cols):
    """The flat cells of the 3x3 blocks around the flat cells ``changed``, each once, in the
    order first met."""
    # Neighbouring blocks overlap. An open-addressing set of the cells met so far (at most
    # half full) finds the repeats in O(k): a per-cell mark would cost a pass over the whole
    # grid, and numpy's unique a sort, whose first compilation took 2-3 s of every first
    # navigation.
    n = 9 * changed.shape[0]
    cap = 16
    while cap < 2 * n:
        cap *= 2
    seen = np.full(cap, -1, np.int64)
    out = np.empty(n, np.int64)
    k = 0
    for i in range(changed.shape[0]):
        r0 = changed[i] // cols
        c0 = changed[i] - r0 * cols
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                r = r0 + dr
                c = c0 + dc
                if 0 <= r < rows and 0 <= c < cols:
                    x = r * cols + c
                    h = (x * 2654435761) & (cap - 1)
                    while seen[h] != -1 and seen[h] != x:
                        h = (h + 1) & (cap - 1)
                    if seen[h] == -1:
                        seen[h] = x
                        out[k] = x
                        k += 1
    return out[:k]


class MoveTable:
    """The move table of one grid and rule: what a planner builds once and every query
    reads.

    Attributes
    ----------
    masks : uint8 ndarray of shape (rows * cols,)
        Bit ``k`` of ``masks[u]``: the step in direction ``k`` is allowed from cell ``u``.
        Read-only unless built with ``writable=True`` (a planner whose map changes).
    offsets : int64 ndarray of shape (K,)
        Flat index change of direction ``k`` (``d_row * cols + d_col``).
    costs : float ndarray of shape (K,)
        Step cost of direction ``k`` in cells.
    drs, dcs : int64 ndarray of shape (K,)
        The directions themselves.
    """

    def __init__(self, blocked: np.ndarray, rule: MovementRule, *,
                 writable: bool = False) -> None:
        rows, cols = blocked.shape
        self.rule = rule
        self.drs, self.dcs, self.costs = rule.arrays()
        self.offsets = self.drs * cols + self.dcs
        self.cols = cols
        self.masks = move_masks(blocked, self.drs, self.dcs, rule.corner_cutting)
        for a in (self.drs, self.dcs, self.costs, self.offsets):
            a.setflags(write=False)
        if not writable:
            self.masks.setflags(write=False)

    def refresh(self, blocked: np.ndarray, changed: np.ndarray) -> None:
        """Re-evaluate the masks around the flat cells ``changed`` after ``blocked`` (the
        same grid, edited in place) changed there."""
        rows = blocked.shape[0]
        refresh_masks(self.masks, blocked, block_cells(changed, rows, self.cols), self.drs,
                      self.dcs, self.rule.corner_cutting)


@nb.njit(cache=True)
def unravel_cells(flat, cols):
    """Flat cell indices (int array (N,)) as ``(row, col)`` rows (int64 array (N, 2)): the
    compiled core of :func:`flat_to_cells`, for kernels that hand back finished cells."""
    out = np.empty((flat.shape[0], 2), np.int64)
    for i in range(flat.shape[0]):
        r = flat[i] // cols
        out[i, 0] = r
        out[i, 1] = flat[i] - r * cols
    return out


def flat_to_cells(flat: np.ndarray, cols: int) -> np.ndarray:
    """Flat cell indices as an int array (N, 2) of ``(row, col)``."""
    flat = np.ascontiguousarray(flat, dtype=np.int64).reshape(-1)
    if cols == 0 or len(flat) == 0:
        return np.empty((0, 2), np.int64)
    return unravel_cells(flat, cols)
