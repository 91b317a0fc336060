"""Drawing a recorded navigation: an animation, or a strip of frames where no writer exists.

:func:`animate` reads only the :class:`~gridbridge.Navigation` record that
``navigate(..., record=True)`` returns, so it sits above the replanning layer and nothing
below it imports matplotlib.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> import numpy as np
>>> from gridbridge import OccupancyGrid, navigate
>>> nav = navigate(OccupancyGrid(np.zeros((3, 6), bool)), (0.5, 0.5), (5.5, 2.5), record=True)
>>> import pathlib, tempfile
>>> out = pathlib.Path(tempfile.mkdtemp()) / "run.strip"
>>> anim, saved = animate(nav, path=out, max_strip=3)  # no writer for .strip: a PNG strip
>>> anim, saved.name, saved.exists()
(None, 'run.png', True)

Without ``path`` it returns the animation, to show with ``plt.show()`` or in a notebook.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from gridbridge.grid import OccupancyGrid
from gridbridge.replanning.navigate import Navigation
from polyplan.core import check_int, check_number, check_pair, option_error

__all__ = ["animate"]


def animate(nav: Navigation, *, true_grid: OccupancyGrid | None = None, path: Any = None,
            fps: int = 8, every: int = 1, max_strip: int = 8,
            figsize: tuple[float, float] | None = None,
            dpi: float = 100.0) -> tuple[Any, Path | None]:
    """Animate a recorded navigation (``navigate(..., record=True)``).

    Each frame shows the robot's known map (blocked cells black; with ``true_grid`` the
    still-unknown obstacles light grey), the values of its planner (D* Lite ``g``, A*
    ``g``, RTAA* ``h``) as a colour map, the current plan and the trajectory so far.

    Parameters
    ----------
    nav : Navigation
        A run recorded with ``record=True``.
    true_grid : OccupancyGrid, optional
        The true world, to show the obstacles the robot has not seen yet.
    path : str or Path, optional
        Save the animation: ``.gif`` with the Pillow writer, ``.mp4`` with ffmpeg, when that
        writer exists; otherwise (or for any other suffix) a strip of up to ``max_strip``
        frames is saved as a PNG next to it (suffix ``.png``).
    fps : int, default 8
        Frames per second of the animation.
    every : int, default 1
        Use every ``every``-th frame.
    max_strip : int, default 8
        Frames in a strip.
    figsize : (width, height), optional
        Inches of the animation's figure (of each panel of a strip); by default 5 wide and
        as high as the grid's aspect asks.
    dpi : float, default 100
        Dots per inch of the saved animation or strip.

    Returns
    -------
    (FuncAnimation or None, saved path or None)
        The animation, unless only a strip was saved (then None: an animation that is
        never shown or saved would only make matplotlib warn).

    Raises
    ------
    InvalidOptionError
        For a navigation recorded without frames, or a bad count.
    """
    import matplotlib.pyplot as plt
    from matplotlib import animation

    if not isinstance(nav, Navigation) or not nav.frames:
        raise option_error("nav", "a Navigation recorded with record=True",
                           nav if not isinstance(nav, Navigation)
                           else f"a {nav.planner} run without frames")
    fps = check_int("fps", fps, minimum=1)
    every = check_int("every", every, minimum=1)
    max_strip = check_int("max_strip", max_strip, minimum=1)
    dpi = check_number("dpi", dpi, above=0)
    frames = nav.frames[::every]
    grid = nav.known
    x0, y0, x1, y1 = grid.bounds
    extent = (x0, x1, y0, y1)
    if figsize is None:
        figsize = (5.0, 5.0 * (y1 - y0) / max(x1 - x0, 1e-9) + 0.4)
    else:
        figsize = check_pair("figsize", figsize)

    def draw(ax, i):
        fr = frames[i]
        ax.clear()
        vals = np.where(np.isfinite(fr.values), fr.values, np.nan) * grid.resolution
        ax.imshow(vals, origin="lower", extent=extent, cmap="viridis", alpha=0.6,
                  interpolation="nearest")
        if true_grid is not None:
            hidden = true_grid.blocked & ~fr.known
            ax.imshow(np.ma.masked_where(~hidden, hidden), origin="lower", extent=extent,
                      cmap="Greys", vmin=0, vmax=4, interpolation="nearest")
        ax.imshow(np.ma.masked_where(~fr.known, fr.known), origin="lower", extent=extent,
                  cmap="Greys", vmin=0, vmax=1, interpolation="nearest")
        if len(fr.plan):
            p = grid.cell_to_world(fr.plan)
            ax.plot(p[:, 0], p[:, 1], "-", color="tab:red", lw=1.5)
        tr = nav.trajectory[:fr.moves + 1]
        ax.plot(tr[:, 0], tr[:, 1], "-", color="white", lw=1.5)
        rx, ry = grid.cell_to_world(fr.cell)
        ax.plot([rx], [ry], "o", color="tab:orange", ms=6)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.set_title(f"{nav.planner}: step {i * every}")

    writer = None
    if path is not None:
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix == ".gif" and animation.writers.is_available("pillow"):
            writer = animation.PillowWriter(fps=fps)
        elif suffix == ".mp4" and animation.writers.is_available("ffmpeg"):
            writer = animation.FFMpegWriter(fps=fps)
        if writer is None:
            saved = path.with_suffix(".png")
            pick = np.unique(np.linspace(0, len(frames) - 1, min(max_strip, len(frames)))
                             .round().astype(int))
            fig, axes = plt.subplots(1, len(pick), squeeze=False,
                                     figsize=(figsize[0] * len(pick), figsize[1]))
            for ax, i in zip(axes[0], pick):
                draw(ax, i)
            fig.tight_layout()
            fig.savefig(saved, dpi=dpi)
            plt.close(fig)
            return None, saved
    fig, ax = plt.subplots(figsize=figsize, dpi=dpi)
    anim = animation.FuncAnimation(fig, lambda i: draw(ax, i), frames=len(frames),
                                   interval=1000 / fps)
    if writer is None:
        return anim, None
    anim.save(path, writer=writer, dpi=dpi)
    return anim, path
