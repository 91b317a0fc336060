"""Other projects' polygon planners behind one small interface, for the benchmarks.

Each peer is built from a :class:`polyplan.PolygonMap` with one free component and answers
``query(s, t)`` with the length of its path (``inf`` when it finds none). Imported by
``polygon_peers.py`` and ``navmesh.py`` (run as scripts from this folder).
"""

from __future__ import annotations

import numpy as np

import polyplan


def rings(pmap: polyplan.PolygonMap) -> tuple[np.ndarray, list[np.ndarray]]:
    """Boundary (CCW) and holes (CW) without closing points, as the peers want them."""
    (poly,) = pmap.components  # random worlds have one free component
    outer = np.asarray(poly.exterior.coords)[:-1]
    holes = [np.asarray(r.coords)[:-1] for r in poly.interiors]
    return outer, holes


class ExtremityPeer:
    name = "extremitypathfinder"

    def __init__(self, pmap: polyplan.PolygonMap) -> None:
        from extremitypathfinder import PolygonEnvironment

        outer, holes = rings(pmap)
        self.env = PolygonEnvironment()
        # store() also prepares the graph in this version.
        self.env.store(outer.tolist(), [h.tolist() for h in holes], validate=False)

    def query(self, s, t) -> float:
        _, length = self.env.find_shortest_path(tuple(s), tuple(t), verify=False)
        return float("inf") if length is None else float(length)


class PyvisgraphPeer:
    name = "pyvisgraph"

    def __init__(self, pmap: polyplan.PolygonMap) -> None:
        import pyvisgraph as vg

        _, holes = rings(pmap)
        self.vg = vg
        self.graph = vg.VisGraph()
        # Obstacles lie strictly inside a convex box, so the unbounded plane gives the same
        # shortest paths as the bounded map.
        self.graph.build([[vg.Point(*p) for p in h] for h in holes], status=False)

    def query(self, s, t) -> float:
        path = self.graph.shortest_path(self.vg.Point(*s), self.vg.Point(*t))
        pts = np.array([[p.x, p.y] for p in path])
        return polyplan.path_length(pts)


PEERS = {"extremitypathfinder": ExtremityPeer, "pyvisgraph": PyvisgraphPeer}
