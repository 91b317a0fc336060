"""The plots of a run, as PNG files (matplotlib, without pyplot state):

* ``time_vs_ratio.png``: each planner's median query time against its median length ratio
  to the reference, per map (bars: the 25-75 % range of the times) - the trade-off between
  speed and path quality in one picture;
* ``time_vs_size.png``: median query time against map size (polygon vertices or free
  cells), one line per planner - how cost grows with the work;
* ``query_times.png``: box plots of every query's time per planner, one panel per map.

Examples
--------
>>> import tempfile, polyplan
>>> from polyplan.bench import load_suite, run_suite
>>> rows = run_suite(load_suite('[queries]\\ncount = 3\\n[[maps]]\\nname = "office"\\n'
...                             '[[planners]]\\nname = "polyanya"\\n'))
>>> sorted(p.name for p in write_plots(rows, tempfile.mkdtemp()))
['query_times.png', 'time_vs_ratio.png', 'time_vs_size.png']
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from polyplan.bench.tables import groups
from polyplan.core.drawing import colours

__all__ = ["write_plots"]

_MARKERS = "osD^v<>pP*hX"


def _figure(figsize: tuple[float, float]):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def write_plots(rows: Sequence[dict[str, Any]], out: str | Path, *,
                dpi: float = 100.0) -> list[Path]:
    """Write the three plots of a run into ``out``; returns their paths."""
    out = Path(out)
    g = {k: v for k, v in groups(rows).items() if "skipped" not in v and v["times_ms"]}
    maps = list(dict.fromkeys(m for m, _ in g))
    planners = list(dict.fromkeys(p for _, p in g))
    colour = dict(zip(planners, colours(len(planners))))
    marker = {m: _MARKERS[i % len(_MARKERS)] for i, m in enumerate(maps)}
    written = []

    fig = _figure((9.0, 4.5))
    ax = fig.add_subplot()
    for (m, p), v in g.items():
        lo, hi = np.percentile(v["times_ms"], [25, 75])
        y = v["median_ratio"] if math.isfinite(v["median_ratio"]) else np.nan
        ax.errorbar(v["median_ms"], y, xerr=[[v["median_ms"] - lo], [hi - v["median_ms"]]],
                    fmt=marker[m], color=colour[p], capsize=2, ms=7)
    ax.set_xscale("log")
    ax.set_xlabel("median query time (ms, log)")
    ax.set_ylabel("median length / reference")
    _legends(ax, planners, colour, maps, marker)
    written.append(out / "time_vs_ratio.png")
    fig.savefig(written[-1], dpi=dpi)

    fig = _figure((9.0, 4.5))
    ax = fig.add_subplot()
    for p in planners:
        pts = sorted((v["size"], v["median_ms"]) for (m, q), v in g.items() if q == p)
        ax.plot(*zip(*pts), "-o", color=colour[p], label=p)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("map size (polygon vertices or free cells, log)")
    ax.set_ylabel("median query time (ms, log)")
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.02, 1.0))
    written.append(out / "time_vs_size.png")
    fig.savefig(written[-1], dpi=dpi)

    cols = min(3, len(maps))
    nrows = math.ceil(len(maps) / cols)
    fig = _figure((max(4.0, 0.55 * len(planners) + 1.5) * cols, 3.6 * nrows))
    for i, m in enumerate(maps):
        ax = fig.add_subplot(nrows, cols, i + 1)
        here = [p for p in planners if (m, p) in g]
        box = ax.boxplot([g[m, p]["times_ms"] for p in here], patch_artist=True, widths=0.6,
                         flierprops={"markersize": 2})
        for patch, p in zip(box["boxes"], here):
            patch.set_facecolor(colour[p])
            patch.set_alpha(0.6)
        ax.set_xticks(range(1, len(here) + 1), here, fontsize="small", rotation=35,
                      ha="right")
        ax.set_yscale("log")
        ax.set_title(m, fontsize="medium")
        ax.set_ylabel("query time (ms, log)")
    written.append(out / "query_times.png")
    fig.savefig(written[-1], dpi=dpi)
    return written


def _legends(ax, planners, colour, maps, marker) -> None:
    from matplotlib.lines import Line2D

    first = ax.legend(handles=[Line2D([], [], color=colour[p], marker="o", ls="", label=p)
                               for p in planners], fontsize="small", loc="upper left",
                      bbox_to_anchor=(1.02, 1.0), title="planner")
    ax.add_artist(first)
    if len(maps) > 1:
        ax.legend(handles=[Line2D([], [], color="k", marker=marker[m], ls="", label=m)
                           for m in maps], fontsize="small", loc="lower left",
                  bbox_to_anchor=(1.02, 0.0), title="map")
