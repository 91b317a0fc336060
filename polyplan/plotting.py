"""Drawing polygon maps, roadmaps and planned paths with matplotlib.

matplotlib is imported inside :func:`plot`, so ``import polyplan`` stays cheap and never picks
a GUI backend; nothing here calls ``plt.show()``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from polyplan.core.drawing import BLOCKED, EDGE, END_MARKERS, FREE, ROADMAP, colours, png_bytes
from polyplan.core.result import PlanResult, Status
from polyplan.core.validation import check_choice, check_type
from polyplan.errors import InvalidOptionError
from polyplan.maps.polygon_map import PolygonMap

if TYPE_CHECKING:
    import networkx as nx
    from matplotlib.axes import Axes

__all__ = ["plot", "map_png", "mesh_png"]


# Optimal planners return the same path, so equal paths would hide each other: earlier
# results are drawn wider and underneath, later ones narrower on top.
_WIDEST, _NARROWEST = 4.5, 1.5


def _polygons(geom: Any) -> list[Polygon]:
    if geom is None or geom.is_empty:
        return []
    if isinstance(geom, Polygon):
        return [geom]
    out: list[Polygon] = []
    for part in getattr(geom, "geoms", ()):
        out.extend(_polygons(part))
    return out


def _geometry_path(geom: Any):
    """One matplotlib Path for all polygons of ``geom``, holes included.

    Exteriors are made counter-clockwise and holes clockwise, so the holes stay empty under
    both the non-zero and the even-odd fill rule.
    """
    from matplotlib.path import Path

    verts, codes = [], []
    for poly in _polygons(geom):
        poly = orient(poly, 1.0)
        for ring in [poly.exterior, *poly.interiors]:
            xy = np.asarray(ring.coords, dtype=float)
            if len(xy) < 4:
                continue
            c = np.full(len(xy), Path.LINETO, dtype=Path.code_type)
            c[0], c[-1] = Path.MOVETO, Path.CLOSEPOLY
            verts.append(xy)
            codes.append(c)
    if not verts:
        return None
    return Path(np.concatenate(verts), np.concatenate(codes))


def _add_geometry(ax: Axes, geom: Any, **style: Any) -> None:
    from matplotlib.patches import PathPatch

    path = _geometry_path(geom)
    if path is not None:
        ax.add_patch(PathPatch(path, **style))


def _roadmap_segments(roadmap: nx.Graph) -> np.ndarray:
    try:
        pos = {n: d["pos"] for n, d in roadmap.nodes(data=True)}
    except KeyError:
        raise InvalidOptionError(
            "roadmap has a node without the attribute 'pos'; give a roadmap built by a "
            "polyplan planner (planner.graph), whose nodes carry pos=(x, y)"
        ) from None
    except AttributeError:
        raise InvalidOptionError(
            f"roadmap must be a networkx graph, got {type(roadmap).__name__}; pass "
            "planner.graph"
        ) from None
    segs = np.array([(pos[u], pos[v]) for u, v in roadmap.edges()], dtype=float)
    return segs.reshape(-1, 2, 2)


def _legend_label(res: PlanResult, label: str) -> str:
    if res.status is Status.SOLVED:
        return f"{label}: {res.length:.6g}"
    if res.status is Status.NO_PATH:
        return f"{label}: no path"
    return f"{label}: no path ({res.status.value.replace('_', ' ')})"


def _view(pmap: PolygonMap, results: Sequence[PlanResult] = ()) -> tuple[float, ...]:
    """The drawn window: the bounds of the free space and of the paths, padded by 3 %."""
    parts = [pmap.free_space] + [shapely.MultiPoint(r.path) for r in results
                                 if r.status is Status.SOLVED and len(r.path)]
    xmin, ymin, xmax, ymax = shapely.total_bounds(parts)
    if not np.isfinite([xmin, ymin, xmax, ymax]).all():
        xmin, ymin, xmax, ymax = pmap.bounds
    pad = 0.03 * max(xmax - xmin, ymax - ymin, 1e-12)
    return (xmin - pad, ymin - pad, xmax + pad, ymax + pad)


def _default_figsize(pmap: PolygonMap, legend_chars: int = 30) -> tuple[float, float]:
    """Figure size in inches for a map with a legend of this many characters to its right."""
    xmin, ymin, xmax, ymax = _view(pmap)
    aspect = (ymax - ymin) / max(xmax - xmin, 1e-300)
    # Very tall or flat maps are clamped to a sane shape; the legend's width is estimated
    # from its longest label (layout engines do not make room for a legend outside the axes
    # once the equal aspect has shrunk them).
    height = float(np.clip(7.0 * aspect, 3.0, 9.0))
    width = height / max(aspect, 1e-300) if aspect > 1 else 7.0
    legend = 0.6 + 0.075 * legend_chars if legend_chars else 0.0
    return float(np.clip(width, 3.0, 7.0)) + legend + 0.8, height + 0.7


def plot(
    pmap: PolygonMap,
    *results: PlanResult,
    roadmap: nx.Graph | None = None,
    ax: Axes | None = None,
    show_vertices: bool = False,
    labels: Sequence[str] | None = None,
    title: str | None = None,
    legend: str | None = None,
) -> Axes:
    """Draw a polygon map, optionally a roadmap, and the paths of planner results.

    Free space is white; obstacles and the area outside the boundary are grey. Each result
    gets a coloured polyline with markers at its start (circle) and goal (star) and a legend
    entry ``"planner: length"``; a result without a path gets the entry
    ``"planner: no path"`` only. The legend sits outside the map, to its right.

    Parameters
    ----------
    pmap : PolygonMap
        The map to draw.
    *results : PlanResult
        Results to draw, in order; later paths are drawn narrower and on top, so paths that
        coincide stay visible.
    roadmap : networkx.Graph, optional
        A roadmap following the graph convention of :mod:`polyplan.planning.roadmap` (node
        attribute ``"pos"``), e.g. ``planner.graph``; drawn as thin light lines under the
        paths.
    ax : matplotlib Axes, optional
        Where to draw; by default a new figure (from ``matplotlib.pyplot``) sized to the map.
    show_vertices : bool, default False
        Mark every vertex of the free space's rings.
    labels : sequence of str, optional
        Legend names, one per result, instead of the planners' registry names (useful when
        one planner is run with different options).
    title : str, optional
        Axes title; defaults to ``pmap.name``. Pass ``""`` for none.
    legend : {"right", "below", "inside", "none"}, optional
        Where the legend goes: outside the map to its right, under it in columns (for
        panels side by side, where a legend on the right would cover the next panel), in
        the map's emptiest corner, or nowhere. By default "right" on a figure of its own
        and "below" on an ``ax`` the caller laid out. Outside legends are part of the axes' layout
        box, so ``layout="constrained"`` or ``bbox_inches="tight"`` keep them in the figure.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on, with equal aspect. ``ax.lines`` holds one line per solved result.

    Raises
    ------
    InvalidOptionError
        When ``pmap`` is not a PolygonMap, a result is not a PlanResult, ``labels`` has the
        wrong length, or ``roadmap`` lacks node positions.

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.datasets.load("office")
    >>> vg = polyplan.VisibilityGraph(pmap)
    >>> res = vg.query((2.0, 2.0), (27.0, 17.0))
    >>> ax = polyplan.plot(pmap, res, roadmap=vg.graph)
    >>> len(ax.lines), ax.get_legend().get_texts()[0].get_text().startswith("visibility_graph")
    (1, True)
    >>> ax.figure.savefig("office.png")  # doctest: +SKIP
    """
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    check_type("pmap", pmap, PolygonMap, "a polyplan.PolygonMap")
    if legend is None:
        legend = "right" if ax is None else "below"
    check_choice("legend", legend, ("right", "below", "inside", "none"))
    for i, res in enumerate(results):
        if not isinstance(res, PlanResult):
            raise InvalidOptionError(
                f"result {i} must be a polyplan.PlanResult, got {type(res).__name__}; pass "
                "the return values of planner.query(...)"
            )
    if labels is None:
        names = [res.planner for res in results]
    else:
        names = [str(s) for s in labels]
        if len(names) != len(results):
            raise InvalidOptionError(
                f"labels has {len(names)} entries for {len(results)} results; give one "
                "label per result"
            )

    result_texts = [_legend_label(res, name) for res, name in zip(results, names, strict=True)]
    if ax is None:
        import matplotlib.pyplot as plt

        chars = max((len(t) for t in result_texts), default=0)
        _, ax = plt.subplots(figsize=_default_figsize(pmap, chars), layout="tight")

    xmin, ymin, xmax, ymax = pmap.bounds
    pad = 0.03 * max(xmax - xmin, ymax - ymin)
    frame = shapely.box(xmin - pad, ymin - pad, xmax + pad, ymax + pad)
    # The view is the free space (and the paths), not the boundary: a vectorised robot map
    # is a small free patch in a wide blocked square.
    view = _view(pmap, results)
    _add_geometry(ax, frame.difference(pmap.boundary), facecolor=BLOCKED, edgecolor="none",
                  zorder=0)
    _add_geometry(ax, pmap.free_space, facecolor=FREE, edgecolor="none", zorder=0)
    _add_geometry(ax, shapely.MultiPolygon(list(pmap.obstacles)), facecolor=BLOCKED,
                  edgecolor=EDGE, linewidth=0.8, zorder=1)
    _add_geometry(ax, pmap.boundary, facecolor="none", edgecolor=EDGE, linewidth=1.0,
                  zorder=1)

    if roadmap is not None:
        segs = _roadmap_segments(roadmap)
        if len(segs):
            # A dense roadmap drawn opaque hides the map under it; fade it with its size.
            alpha = float(np.clip(0.7 * np.sqrt(600 / len(segs)), 0.08, 0.7))
            ax.add_collection(LineCollection(segs, colors=ROADMAP, linewidths=0.5,
                                             alpha=alpha, zorder=2))
    if show_vertices and len(pmap.vertices):
        v = pmap.vertices
        ax.scatter(v[:, 0], v[:, 1], s=6, color=EDGE, linewidths=0, zorder=3)

    cmap = colours(len(results))
    handles: list[Any] = []
    texts: list[str] = []
    solved = [res for res in results if res.status is Status.SOLVED]
    widths = np.linspace(_WIDEST, _NARROWEST, len(solved)) if len(solved) > 1 else [2.5]
    k = 0
    for i, (res, text) in enumerate(zip(results, result_texts, strict=True)):
        colour = cmap[i]
        if res.status is Status.SOLVED:
            (line,) = ax.plot(res.path[:, 0], res.path[:, 1], color=colour, lw=widths[k],
                              solid_capstyle="round", solid_joinstyle="round", alpha=0.9,
                              zorder=4 + k)
            handles.append(line)
            k += 1
        else:
            # A handle that is never added to the axes: the legend lists the failure
            # without drawing anything on the map.
            handles.append(Line2D([], [], color=colour, lw=2.0, ls=":"))
        texts.append(text)

    ends = {}
    for res in solved:
        ends.setdefault(("start", *res.path[0]), res.path[0])
        ends.setdefault(("goal", *res.path[-1]), res.path[-1])
    marker_z = 5 + len(solved)
    for role, marker, size, face in END_MARKERS:
        pts = np.array([p for key, p in ends.items() if key[0] == role]).reshape(-1, 2)
        if len(pts):
            ax.scatter(pts[:, 0], pts[:, 1], s=size, marker=marker, facecolor=face,
                       edgecolor="black", linewidths=1.2, zorder=marker_z)
            handles.append(Line2D([], [], ls="none", marker=marker, markersize=size ** 0.5,
                                  markerfacecolor=face, markeredgecolor="black"))
            texts.append(role)

    ax.set_xlim(view[0], view[2])
    ax.set_ylim(view[1], view[3])
    ax.set_aspect("equal")
    if title is None:
        title = pmap.name
    if title:
        ax.set_title(title)
    if handles and legend == "right":
        ax.legend(handles, texts, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                  borderaxespad=0.0, frameon=False, fontsize="small")
    elif handles and legend == "below":
        ax.legend(handles, texts, loc="upper center", bbox_to_anchor=(0.5, -0.04),
                  ncols=2, borderaxespad=0.0, frameon=False, fontsize="small")
    elif handles and legend == "inside":
        ax.legend(handles, texts, loc="best", framealpha=0.85, fontsize="small")
    return ax


def map_png(pmap: PolygonMap) -> bytes:
    """A PNG of the map (what a notebook shows for a :class:`PolygonMap`:
    ``PolygonMap._repr_png_``).

    Examples
    --------
    >>> import polyplan
    >>> polyplan.datasets.load("office")._repr_png_()[1:4] == b"PNG"
    True
    """
    w, h = _default_figsize(pmap, 0)
    return png_bytes(lambda ax: plot(pmap, ax=ax), (min(w, 6.0), min(h, 6.0)))


def mesh_png(mesh: Any) -> bytes:
    """A PNG of a navigation mesh: its map with every cell outlined (``NavMesh._repr_png_``).

    Examples
    --------
    >>> import polyplan
    >>> mesh = polyplan.NavMesh.triangulated(polyplan.datasets.load("office"))
    >>> mesh._repr_png_()[1:4] == b"PNG"
    True
    """
    from matplotlib.collections import PolyCollection

    pmap = mesh.to_pmap()

    def draw(ax: Axes) -> None:
        plot(pmap, ax=ax, title=f"{mesh.name or 'mesh'}: {mesh.n_cells} cells")
        ax.add_collection(PolyCollection([mesh.vertices[c] for c in mesh.cells],
                                         facecolors="none", edgecolors=ROADMAP,
                                         linewidths=0.4, zorder=2))

    w, h = _default_figsize(pmap, 0)
    return png_bytes(draw, (min(w, 6.0), min(h, 6.0)))
