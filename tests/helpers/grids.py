"""Small grids drawn as text, shared by the grid planners' tests."""

from __future__ import annotations

import numpy as np

from gridbridge import OccupancyGrid

#: A wall one cell thick with a one-cell gap in it.
WALL_WITH_GAP = """
    .....#.....
    .....#.....
    .....#.....
    ...........
    .....#.....
    .....#.....
"""

#: A winding corridor one cell wide.
CORRIDOR = """
    .#.......
    .#.#####.
    .#.#...#.
    .#.#.#.#.
    ...#.#...
    ####.####
    .........
"""

#: Two blocked cells touching at a corner: no rule lets a path squeeze between them.
DOUBLE_CORNER = """
    .....
    ..#..
    ...#.
    .....
"""


def grid_from(text: str, **kwargs) -> OccupancyGrid:
    """A grid from rows of ``.`` (free) and ``#`` (blocked); the first text row is row 0;
    ``kwargs`` go to :class:`~gridbridge.OccupancyGrid` (resolution, origin)."""
    rows = [r.strip() for r in text.strip().splitlines()]
    return OccupancyGrid(np.array([[ch == "#" for ch in r] for r in rows], bool), **kwargs)


def perfect_maze(cells: int, seed: int, *, size: int | None = None,
                 loops: float = 0.0) -> np.ndarray:
    """The blocked cells of a perfect maze of ``cells`` x ``cells`` rooms one grid cell wide,
    walls one cell thick (recursive backtracker), on a ``size`` square grid (default
    ``2 * cells + 1``, walls all round), with a share ``loops`` of the remaining walls between
    rooms opened (0: every pair of rooms joined by exactly one way)."""
    size = 2 * cells + 1 if size is None else size
    blocked = np.ones((size, size), bool)
    rng = np.random.default_rng(seed)
    seen = np.zeros((cells, cells), bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    blocked[1, 1] = False
    while stack:
        i, j = stack[-1]
        nbrs = [(a, b) for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1))
                if 0 <= a < cells and 0 <= b < cells and not seen[a, b]]
        if not nbrs:
            stack.pop()
            continue
        a, b = nbrs[int(rng.integers(len(nbrs)))]
        seen[a, b] = True
        blocked[2 * a + 1, 2 * b + 1] = False
        blocked[i + a + 1, j + b + 1] = False  # the wall cell between the two rooms
        stack.append((a, b))
    if loops:
        walls = [(r, c) for r in range(1, 2 * cells) for c in range(1, 2 * cells)
                 if blocked[r, c] and r % 2 != c % 2]
        for k in rng.choice(len(walls), size=int(loops * len(walls)), replace=False):
            blocked[walls[k]] = False
    return blocked
