"""Exact Euclidean shortest paths among polygonal obstacles: the visibility graph.

The shortest path in a polygonal domain is a polyline whose interior vertices are corners of
the free space that point into it (LaValle, *Planning Algorithms*, §6.2.4). The visibility
graph joins every pair of such corners that see each other; a query attaches start and goal
to the corners they see and runs A*.

Build. With ``reduced=True`` (the default) only corners that point into free space are
nodes, and a pair becomes an edge only when it is *bitangent*: at each end the two ring
neighbours lie on one side of the line, so the line touches and does not enter the obstacle
there. A shortest path never uses any other edge, so the lengths are those of the full
graph, with far fewer edges. ``reduced=False`` gives the full graph of every mutually
visible vertex pair, for teaching and comparison. Each node's row of edges comes from one
shadow-casting scan from it over the map's edge grid (:mod:`polyplan.kernels.shadow_scan`,
the scan Minimal Construct joins its nodes by), which lists the nodes it may see at a cost
bounded by what it sees; each is then confirmed by the exact segment predicate of
:mod:`polyplan.kernels.segments` (a walk of the same grid that stops at the first blocking
edge). The edges are those of testing every (bitangent) pair, without testing them all:
on Polyanya's aurora map (17,608 corners) 375,000 tests instead of 41 million.

Query. Start and goal are checked (``InvalidQueryError`` outside free space), joined directly
when they see each other, and otherwise attached by one visibility test per candidate corner
(O(n) tests, each short thanks to the grid); the graph is never copied.
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

import numpy as np

from polyplan.core import BuildStats, Plan, Status, check_flag
from polyplan.kernels.segments import segment_blocked
from polyplan.kernels.shadow_scan import MARGIN_TOLERANCES
from polyplan.kernels.visibility import visible_from, visible_pairs
from polyplan.maps import PolygonMap
from polyplan.planning import PolygonPlanner, register
from polyplan.planning.roadmap import Overlay, RoadmapArrays, make_roadmap, search

__all__ = ["VisibilityGraph"]


@register
class VisibilityGraph(PolygonPlanner):
    """Exact shortest paths on a polygon map via its (reduced) visibility graph.

    Parameters
    ----------
    pmap : PolygonMap
        The map; it is not copied.
    reduced : bool, default True
        Keep only corners that point into free space and bitangent edges (same lengths as
        the full graph, far fewer edges); ``False`` builds the full visibility graph.

    Attributes
    ----------
    graph : networkx.Graph
        Frozen roadmap: node ``"pos"``, ``"kind"`` = ``"vertex"``, ``"vertex"`` = index into
        ``pmap.vertices``; edge ``"weight"`` = length.
    build_stats : BuildStats
        Build time, graph size, and ``pairs_tested`` (segment tests made: the pairs the
        scans reported, a few more than the edges).

    Notes
    -----
    ``query(...).stats.extra`` holds ``visibility_checks`` (segment tests made by the query),
    ``start_links`` and ``goal_links`` (graph nodes the two ends were joined to);
    ``max_expansions`` bounds the A* expansions.

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.datasets.load("office")
    >>> vg = polyplan.VisibilityGraph(pmap)
    >>> res = vg.query((2.0, 2.0), (27.0, 17.0))
    >>> res.status, round(res.length, 3) == round(vg.query((27.0, 17.0), (2.0, 2.0)).length, 3)
    (<Status.SOLVED: 'solved'>, True)
    """

    name: ClassVar[str] = "visibility_graph"
    optimal: ClassVar[bool] = True
    any_angle: ClassVar[bool] = True
    incremental: ClassVar[bool] = False

    def __init__(self, pmap: PolygonMap, *, reduced: bool = True) -> None:
        super().__init__(pmap)
        self.reduced = check_flag("reduced", reduced)
        t0 = time.perf_counter()
        rings = pmap.ring_arrays
        nodes = np.flatnonzero(pmap.convex) if self.reduced else np.arange(len(rings.vertices))
        #: Vertex ids of the graph's nodes, in node order.
        self.nodes = nodes.astype(np.int64)
        self.nodes.setflags(write=False)
        is_corner = np.ascontiguousarray(pmap.convex, dtype=np.bool_)
        edges, tests = visible_pairs(self.nodes, rings, self.reduced, pmap.segment_index.arrays,
                                     is_corner, MARGIN_TOLERANCES * pmap.tolerance)
        pos = rings.vertices[self.nodes]
        self.graph = make_roadmap(pos, edges, kind="vertex", attrs={"vertex": self.nodes})
        #: The CSR view of :attr:`graph` that the search runs on.
        self.arrays = RoadmapArrays.from_edges(pos, edges)
        self.build_stats = BuildStats.since(t0, nodes=len(self.nodes), edges=len(edges),
                                            pairs_tested=int(tests), reduced=self.reduced)

    def __repr__(self) -> str:
        return (f"VisibilityGraph({self.pmap!r}, reduced={self.reduced}) with "
                f"{self.build_stats.nodes} nodes, {self.build_stats.edges} edges")

    def visible_nodes(self, point: Any) -> np.ndarray:
        """Ids of the graph nodes a free-space point is joined to by a query.

        With ``reduced=True`` these are the visible corners whose line to the point is
        tangent there.
        """
        p = self.pmap.check_point(point, "point")
        return self._visible(p)[0]

    def _visible(self, p: np.ndarray) -> tuple[np.ndarray, int]:
        return visible_from(float(p[0]), float(p[1]), self.nodes, self.pmap.ring_arrays,
                            self.reduced, self.pmap.segment_index.arrays)

    def _plan(self, s: np.ndarray, t: np.ndarray, budget: int) -> Plan:
        if not segment_blocked(self.pmap.segment_index.arrays, s[0], s[1], t[0], t[1]):
            return Plan.straight(s, t, visibility_checks=1)
        seen_s, n_s = self._visible(s)
        seen_t, n_t = self._visible(t)
        overlay = Overlay(self.arrays, [s, t])
        overlay.link(0, seen_s)
        overlay.link(1, seen_t)
        out = search(self.arrays, overlay.node(0), overlay.node(1), overlay=overlay,
                     max_expansions=budget)
        extra = {"visibility_checks": 1 + int(n_s) + int(n_t), "start_links": len(seen_s),
                 "goal_links": len(seen_t)}
        path = overlay.position(out.nodes) if out.status is Status.SOLVED else None
        return Plan(out.status, path, out.expansions, out.generated, extra)
