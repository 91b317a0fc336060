"""The textbook cell-decomposition roadmap over trapezoids (or triangles).

Exact cell decomposition (LaValle, *Planning Algorithms*, §6.2.2): the free space as cells,
here the vertical trapezoids of :func:`polyplan.meshes.builders.trapezoids` or the
constrained Delaunay triangles. The roadmap (:class:`CellDecomposition`): a node at every
cell's centroid and every portal's midpoint, joined within each cell; queries attach start
and goal to the centroid and portal midpoints of their cells. Its paths are valid but not
shortest. A* runs on an equivalent, smaller graph: the portal midpoints alone, two midpoints
of a cell joined by the detour through its centroid, which gives the same paths with about
half the expansions.
"""

from __future__ import annotations

import time
from typing import ClassVar

import numpy as np

from polyplan.core import BuildStats, Plan, Status, check_choice
from polyplan.maps import PolygonMap
from polyplan.meshes.mesh_planner import MeshPlanner
from polyplan.meshes.navmesh import NavMesh
from polyplan.meshes.portal_graph import PortalGraph, canonical
from polyplan.planning import register
from polyplan.planning.roadmap import make_roadmap

__all__ = ["CellDecomposition"]

KINDS = ("trapezoidal", "triangulated")


@register
class CellDecomposition(MeshPlanner):
    """The textbook cell-decomposition roadmap: cell centroids and portal midpoints.

    Parameters
    ----------
    pmap : PolygonMap
    kind : {"trapezoidal", "triangulated"}, default "trapezoidal"
        The decomposition: vertical trapezoids, or the constrained Delaunay triangulation.

    Attributes
    ----------
    mesh : NavMesh
        The cells.
    graph : networkx.Graph
        Frozen roadmap: nodes ``0..n_cells-1`` are centroids (``"kind"`` = ``"centroid"``,
        ``"cell"`` = cell id), the rest portal midpoints (``"portal"``); an edge joins each
        centroid to the midpoints of its cell's portals. Queries return its shortest
        paths (found by A* on the portal midpoints, with each centroid folded into the
        edges between its cell's portals).
    build_stats : BuildStats
        ``nodes`` and ``edges`` count ``graph``; ``extra["search_edges"]`` the edges of the
        folded graph A* runs on.

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.datasets.load("office")
    >>> cd = CellDecomposition(pmap)
    >>> res = cd.query((2.0, 2.0), (27.0, 17.0))
    >>> vg = polyplan.VisibilityGraph(pmap).query((2.0, 2.0), (27.0, 17.0))
    >>> res.status, bool(res.length >= vg.length)
    (<Status.SOLVED: 'solved'>, True)
    """

    name: ClassVar[str] = "cell_decomposition"
    optimal: ClassVar[bool] = False
    any_angle: ClassVar[bool] = False
    incremental: ClassVar[bool] = False

    def __init__(self, pmap: PolygonMap, *, kind: str = "trapezoidal") -> None:
        super().__init__(pmap)
        self.kind = check_choice("kind", kind, KINDS)
        t0 = time.perf_counter()
        self.mesh = (NavMesh.trapezoidal(pmap) if kind == "trapezoidal"
                     else NavMesh.triangulated(pmap)).prepare()
        mesh = self.mesh
        portals = mesh.portals
        nc = mesh.n_cells
        mids, cell_portals = mesh.portal_midpoints(), mesh.cell_portals()
        edges = np.array([(c, nc + k) for k, (c, _, d, _) in enumerate(portals.tolist())
                          for c in (c, d)], dtype=np.int64).reshape(-1, 2)
        pos = np.concatenate([np.asarray(mesh.centroids).reshape(-1, 2), mids])
        kinds = np.array(["centroid"] * nc + ["portal"] * len(portals), dtype=object)
        cell_attr = np.concatenate([np.arange(nc), -np.ones(len(portals), np.int64)])
        self.graph = make_roadmap(pos, edges, kind=kinds, attrs={"cell": cell_attr})
        # The search runs on the portal midpoints alone. A centroid only ever joins portal
        # midpoints of its cell (and a query's end, which reaches those midpoints directly at
        # no more cost), so folding each centroid into edges midpoint -> centroid -> midpoint
        # leaves every roadmap path and its length unchanged, while the search expands about
        # half the nodes. A detour is never shorter than the straight line between its ends,
        # so A*'s Euclidean heuristic stays admissible. The centroid each folded edge passes
        # is put back in the path.
        cen = np.asarray(mesh.centroids, dtype=float).reshape(-1, 2)
        fold: dict[tuple[int, int], tuple[float, int]] = {}
        for c, ks in enumerate(cell_portals):
            ks = ks.tolist()
            d = np.hypot(*(mids[ks] - cen[c]).T).tolist() if ks else []
            for x in range(len(ks)):
                for y in range(x + 1, len(ks)):
                    key, w = (ks[x], ks[y]), d[x] + d[y]
                    # Two collinear portals on one wall can join the same two cells: keep
                    # the shorter detour.
                    if key not in fold or w < fold[key][0]:
                        fold[key] = (w, c)
        pairs = np.array(list(fold), dtype=np.int64).reshape(-1, 2)
        self._via = {key: c for key, (_, c) in fold.items()}
        self._portals = PortalGraph(mids, cell_portals, pairs,
                                    np.array([w for w, _ in fold.values()], dtype=float))
        # Plain float pairs: a path is a few dozen points, built faster from lists than by
        # numpy fancy indexing.
        self._centroid_xy = [tuple(p) for p in cen.tolist()]
        self._mid_xy = [tuple(p) for p in mids.tolist()]
        self.build_stats = BuildStats.since(t0, nodes=len(pos), edges=len(edges), cells=nc,
                                            portals=len(portals), kind=kind,
                                            search_edges=len(pairs))

    def __repr__(self) -> str:
        return f"CellDecomposition({self.pmap!r}, kind={self.kind!r}) with {self.mesh!r}"

    def _plan(self, s: np.ndarray, t: np.ndarray, budget: int) -> Plan:
        (cs, ct), _ = self.mesh.locate_ends(s, t, self.pmap)
        a, b, ca, cb, flip = canonical(s, t, cs, ct)
        out = self._portals.search(a, b, ca, cb, budget)
        extra = {"start_cell": cs, "goal_cell": ct}
        if out.status is not Status.SOLVED:
            return Plan(out.status, None, out.expansions, out.generated, extra)
        # Between two portal midpoints the roadmap path passes the centroid it was folded
        # from: put those centroids back.
        mid = out.nodes[1:-1]
        pts = [(0.0, 0.0)]
        for i, p in enumerate(mid):
            if i:
                q = mid[i - 1]
                pts.append(self._centroid_xy[self._via[(q, p) if q < p else (p, q)]])
            pts.append(self._mid_xy[p])
        pts.append((0.0, 0.0))
        return Plan(Status.SOLVED, np.array(pts[::-1] if flip else pts), out.expansions,
                    out.generated, extra)
