"""What every figure of both packages shares: the colours, the end markers, and rendering
to PNG bytes without pyplot.

:func:`polyplan.plot` and :func:`gridbridge.plot` draw free space white and obstacles grey,
paths in the tab10 colours, the start as a white circle and the goal as a yellow star, so
that a polygon map and its grid read the same side by side. Nothing here imports
matplotlib at import time.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from typing import Any

__all__ = ["FREE", "BLOCKED", "EDGE", "ROADMAP", "END_MARKERS", "colours", "png_bytes"]

FREE = "white"
BLOCKED = "#b4b4b4"
EDGE = "#5a5a5a"
ROADMAP = "#8fb0d3"

#: ``(role, marker, area in points^2, face colour)`` of the start and goal markers.
END_MARKERS = (("start", "o", 70, "white"), ("goal", "*", 200, "#ffd21f"))


def colours(n: int) -> list[Any]:
    """``n`` path colours: tab10, the most distinguishable palette, or tab20 beyond ten."""
    from matplotlib import colormaps

    cmap = colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


def png_bytes(draw: Callable[[Any], None], figsize: tuple[float, float],
              dpi: float = 80.0) -> bytes:
    """The PNG of a new figure on which ``draw(ax)`` has drawn: a bare Figure on the Agg
    canvas, so no pyplot state, GUI backend or open figure is left behind (what a
    notebook's ``_repr_png_`` needs).

    Examples
    --------
    >>> png = png_bytes(lambda ax: ax.plot([0, 1], [0, 1]), (2, 2))
    >>> png[:8] == b"\\x89PNG\\r\\n\\x1a\\n"
    True
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="tight")
    FigureCanvasAgg(fig)
    draw(fig.add_subplot())
    out = io.BytesIO()
    fig.savefig(out, format="png", dpi=dpi)
    return out.getvalue()
