"""Drawing occupancy grids, grid paths, the cells a search visited and cost fields.

:func:`plot` draws the way robotics people draw a grid (free white, blocked grey, in world
coordinates, so ``origin`` and ``resolution`` are honoured) in the style of
:func:`polyplan.plot` (:mod:`polyplan.core.drawing`), so a map and its raster read the same
side by side. matplotlib is imported inside the functions; nothing calls ``plt.show()``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gridbridge.grid import OccupancyGrid
from polyplan.core import PlanResult, Status, check_flag, check_type, option_error
from polyplan.core.drawing import BLOCKED, END_MARKERS, FREE, colours, png_bytes

__all__ = ["plot", "grid_png"]


def _free_window(grid: OccupancyGrid) -> tuple[float, float, float, float]:
    """World bounds of the free cells plus one cell (the whole grid when none is free)."""
    free = np.argwhere(grid.free)
    if not len(free):
        return grid.bounds
    lo = grid.cell_to_world(free.min(axis=0)) - 1.5 * grid.resolution
    hi = grid.cell_to_world(free.max(axis=0)) + 1.5 * grid.resolution
    x0, y0, x1, y1 = grid.bounds
    return (max(x0, min(lo[0], hi[0])), max(y0, min(lo[1], hi[1])),
            min(x1, max(lo[0], hi[0])), min(y1, max(lo[1], hi[1])))


def plot(grid: OccupancyGrid, result: PlanResult | None = None, *, field: Any = None,
         visited: bool = False, ax: Any = None, movingai: bool = False,
         title: str | None = None) -> Any:
    """Draw an occupancy grid, optionally a path, the cells a search visited, or a field.

    Parameters
    ----------
    grid : OccupancyGrid
    result : PlanResult, optional
        A query's result: its path (world points) is drawn with the start (circle) and goal
        (star) markers of :func:`polyplan.plot`.
    field : float array of shape ``grid.shape``, optional
        Values per cell (a cost-to-goal field, ``planner.field(goal)``), drawn as a colour
        map with a colour bar; ``inf`` and NaN cells are left out.
    visited : bool, default False
        Shade the cells the search expanded (``result.visited`` of a grid planner's result).
    ax : matplotlib Axes, optional
        Where to draw; by default a new pyplot figure sized to the free cells.
    movingai : bool, default False
        Row 0 on top, as Moving AI and image files show their maps (the y axis grows down).
    title : str, optional
        Axes title; defaults to ``"<planner>: <length>"`` of the result, else none.

    Returns
    -------
    matplotlib.axes.Axes
        The view is zoomed to the free cells (a robot's arena is a small patch in a wide
        blocked square).

    Raises
    ------
    InvalidOptionError
        For a non-grid, a non-result, or a field of another shape.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np
    >>> from gridbridge import AStar, OccupancyGrid
    >>> grid = OccupancyGrid(np.array([[0, 0, 0, 0], [0, 1, 1, 0], [0, 0, 0, 0]], bool))
    >>> res = AStar(grid).query((0.5, 0.5), (3.5, 2.5))
    >>> ax = plot(grid, res, visited=True)
    >>> len(ax.lines), ax.get_title().startswith("astar")
    (1, True)
    """
    from matplotlib.colors import ListedColormap

    check_type("grid", grid, OccupancyGrid, "a gridbridge.OccupancyGrid",
               "read one with OccupancyGrid.from_movingai/from_ros/from_image or rasterize a "
               "PolygonMap")
    if result is not None:
        check_type("result", result, PlanResult, "a PlanResult (the return value of query)")
    check_flag("visited", visited)
    check_flag("movingai", movingai)
    x0, y0, x1, y1 = grid.bounds
    extent = (x0, x1, y0, y1)
    view = _free_window(grid)
    if ax is None:
        import matplotlib.pyplot as plt

        w, h = view[2] - view[0], view[3] - view[1]
        _, ax = plt.subplots(figsize=(6.0, max(2.0, min(9.0, 6.0 * h / max(w, 1e-300)))),
                             layout="tight")
    cells = ListedColormap([FREE, BLOCKED])
    ax.imshow(grid.blocked.astype(np.uint8), origin="lower", extent=extent, cmap=cells,
              vmin=0, vmax=1, interpolation="nearest", zorder=0)
    if field is not None:
        values = np.asarray(field, dtype=float)
        if values.shape != grid.shape:
            raise option_error("field", f"an array of the grid's shape {grid.shape}",
                               f"shape {values.shape}")
        shown = np.ma.masked_invalid(values)
        image = ax.imshow(shown, origin="lower", extent=extent, cmap="viridis", alpha=0.8,
                          interpolation="nearest", zorder=1)
        ax.figure.colorbar(image, ax=ax, shrink=0.8, label="field")
    if visited and result is not None and len(getattr(result, "visited", ())):
        seen = np.zeros(grid.shape, bool)
        v = np.asarray(result.visited)
        seen[v[:, 0], v[:, 1]] = True
        ax.imshow(np.ma.masked_where(~seen, seen.astype(np.uint8)), origin="lower",
                  extent=extent, cmap=ListedColormap(["#9ecae1"]), alpha=0.6,
                  interpolation="nearest", zorder=1)
    if result is not None and result.status is Status.SOLVED and len(result.path):
        (colour,) = colours(1)
        ax.plot(result.path[:, 0], result.path[:, 1], color=colour, lw=2.0, zorder=3,
                solid_capstyle="round")
        for (_, marker, size, face), p in zip(END_MARKERS, (result.path[0], result.path[-1])):
            ax.scatter([p[0]], [p[1]], s=size, marker=marker, facecolor=face,
                       edgecolor="black", linewidths=1.2, zorder=4)
    ax.set_xlim(view[0], view[2])
    ax.set_ylim((view[3], view[1]) if movingai else (view[1], view[3]))
    ax.set_aspect("equal")
    if title is None and result is not None:
        title = (f"{result.planner}: {result.length:.4g}" if result.status is Status.SOLVED
                 else f"{result.planner}: {result.status.value.replace('_', ' ')}")
    if title:
        ax.set_title(title)
    return ax


def grid_png(grid: OccupancyGrid) -> bytes:
    """A PNG of the grid (what a notebook shows: ``OccupancyGrid._repr_png_``).

    Examples
    --------
    >>> import numpy as np
    >>> OccupancyGrid(np.eye(4, dtype=bool))._repr_png_()[:4] == b"\\x89PNG"
    True
    """
    x0, y0, x1, y1 = _free_window(grid)
    aspect = (y1 - y0) / max(x1 - x0, 1e-300)
    return png_bytes(lambda ax: plot(grid, ax=ax, title=f"{grid.shape[0]} x {grid.shape[1]} "
                                     f"cells of {grid.resolution:g}"),
                     (5.0, max(1.5, min(7.0, 5.0 * aspect))))
