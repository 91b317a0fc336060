"""Navigation-mesh planning: A* to a channel of cells, then the funnel algorithm.

Query. A* runs on the portal graph of a :class:`~polyplan.meshes.navmesh.NavMesh`
(:mod:`~polyplan.meshes.portal_graph`: a node at each portal's midpoint, here joined to every
other portal of its cells; start and goal joined to the portals of their cells). The portals
it crosses form a *channel*, a sleeve of convex cells from the start's to the goal's, and the
funnel algorithm (Lee and Preparata 1984; the "simple stupid funnel" of Recast/Detour) pulls
the string taut inside it: the result is the shortest path *within that channel*. Midpoint A*
may pick a channel that does not hold the shortest path, so the planner is not optimal
(Detour #239, #302); on maps where only one channel exists, such as a corridor with bends, it
is.

Funnel details. Portals are given as (left, right) as seen by a walker going through them.
Collinear points count as inside the funnel (``>= 0`` on the right, ``<= 0`` on the left in
the usual cross-product sign, the negative of Detour's ``dtTriArea2D``), and a portal end that
coincides with the apex (within the mesh's tolerance) tightens its side instead of restarting
at the other side, which would loop or detour. A start (or goal) on a portal of the channel's
end skips that portal: seen edge-on it would open the funnel to a half-plane, where the
cross products no longer tell left from right.
"""

from __future__ import annotations

import math
import time
from typing import Any, ClassVar

import numba as nb
import numpy as np

from polyplan.core import BuildStats, Plan, Status
from polyplan.errors import InvalidQueryError
from polyplan.kernels.arrays import append
from polyplan.maps import PolygonMap
from polyplan.meshes.mesh_planner import MeshPlanner
from polyplan.meshes.navmesh import NavMesh
from polyplan.meshes.portal_graph import PortalGraph, canonical
from polyplan.planning import register
from polyplan.planning.roadmap import make_roadmap

__all__ = ["Funnel", "funnel"]


@nb.njit(cache=True, inline="always")
def _cross(ox, oy, ax, ay, bx, by):
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


@nb.njit(cache=True, inline="always")
def _near_segment(px, py, ax, ay, bx, by, tol):
    """Whether point p lies within ``tol`` of the segment ab."""
    ex, ey = bx - ax, by - ay
    d2 = ex * ex + ey * ey
    u = ((px - ax) * ex + (py - ay) * ey) / d2 if d2 > 0.0 else 0.0
    u = min(1.0, max(0.0, u))
    return math.hypot(px - ax - u * ex, py - ay - u * ey) <= tol


@nb.njit(cache=True)
def _pull(sx, sy, tx, ty, gates, tol):
    """The funnel over ``gates`` (K, 2, 2) of (left, right) ends, compiled: the path's
    points, shape (N, 2). See :func:`funnel`."""
    # An end on a portal (within tol) sees that portal edge-on: the funnel from it would open
    # to 180 degrees, where the cross products cannot tell the two sides apart (the far end
    # of the portal then passes for a corner). The end lies in the cell past the portal as
    # well, so the channel may start (or stop) there.
    first, stop = 0, gates.shape[0]
    while first < stop and _near_segment(sx, sy, gates[first, 0, 0], gates[first, 0, 1],
                                         gates[first, 1, 0], gates[first, 1, 1], tol):
        first += 1
    while stop > first and _near_segment(tx, ty, gates[stop - 1, 0, 0], gates[stop - 1, 0, 1],
                                         gates[stop - 1, 1, 0], gates[stop - 1, 1, 1], tol):
        stop -= 1
    n = stop - first + 2
    # Point i of the funnel's input: the start (i = 0), the gates, the goal (i = n - 1).
    lx = np.empty(n)
    ly = np.empty(n)
    rx = np.empty(n)
    ry = np.empty(n)
    lx[0] = rx[0] = sx
    ly[0] = ry[0] = sy
    lx[n - 1] = rx[n - 1] = tx
    ly[n - 1] = ry[n - 1] = ty
    for k in range(first, stop):
        i = k - first + 1
        lx[i], ly[i] = gates[k, 0, 0], gates[k, 0, 1]
        rx[i], ry[i] = gates[k, 1, 0], gates[k, 1, 1]
    tol2 = tol * tol
    # The corners, as 2 * i + side (0 left, 1 right) of input point i: at most one per
    # restart, and the guard bounds the restarts on degenerate input.
    corners = np.zeros(n + 1, np.int64)
    m = 1
    ax, ay = sx, sy
    lpx, lpy, rpx, rpy = sx, sy, sx, sy
    apex_i = left_i = right_i = 0
    i = 1
    guard = 4 * n * n + 16
    while i < n and guard > 0:
        guard -= 1
        # Right side: tighten, or the right side crosses the left and the left is the corner.
        if _cross(ax, ay, rpx, rpy, rx[i], ry[i]) >= 0.0:
            if ((ax - rpx) ** 2 + (ay - rpy) ** 2 <= tol2
                    or (ax - rx[i]) ** 2 + (ay - ry[i]) ** 2 <= tol2
                    or _cross(ax, ay, lpx, lpy, rx[i], ry[i]) < 0.0):
                rpx, rpy, right_i = rx[i], ry[i], i
            else:
                corners = append(corners, m, 2 * left_i)
                m += 1
                ax, ay, apex_i = lpx, lpy, left_i
                rpx, rpy = lpx, lpy
                right_i = apex_i
                i = apex_i + 1
                continue
        if _cross(ax, ay, lpx, lpy, lx[i], ly[i]) <= 0.0:
            if ((ax - lpx) ** 2 + (ay - lpy) ** 2 <= tol2
                    or (ax - lx[i]) ** 2 + (ay - ly[i]) ** 2 <= tol2
                    or _cross(ax, ay, rpx, rpy, lx[i], ly[i]) > 0.0):
                lpx, lpy, left_i = lx[i], ly[i], i
            else:
                corners = append(corners, m, 2 * right_i + 1)
                m += 1
                ax, ay, apex_i = rpx, rpy, right_i
                lpx, lpy = rpx, rpy
                left_i = apex_i
                i = apex_i + 1
                continue
        i += 1
    # Repeated corners (within tol) count once, and a last corner on the goal is the goal.
    out = np.empty((m + 1, 2))
    out[0, 0], out[0, 1] = sx, sy
    k = 1
    for j in range(1, m):
        c = corners[j] >> 1
        px, py = (rx[c], ry[c]) if corners[j] & 1 else (lx[c], ly[c])
        if (px - out[k - 1, 0]) ** 2 + (py - out[k - 1, 1]) ** 2 > tol2:
            out[k, 0], out[k, 1] = px, py
            k += 1
    if k > 1 and (out[k - 1, 0] - tx) ** 2 + (out[k - 1, 1] - ty) ** 2 <= tol2:
        k -= 1
    out[k, 0], out[k, 1] = tx, ty
    return out[:k + 1].copy()


def funnel(start: Any, goal: Any, portals: Any, *, tol: float = 0.0) -> np.ndarray:
    """The shortest path from ``start`` to ``goal`` through a sequence of portals.

    Parameters
    ----------
    start, goal : (x, y)
    portals : array_like of shape (K, 2, 2)
        Portal ``k`` is ``(left, right)``: its end points as seen walking from start to
        goal. Consecutive portals must bound one convex cell (a channel of a mesh).
    tol : float, default 0.0
        Points closer than this are one point (duplicate apexes, repeated path points), and
        leading portals within this distance of ``start`` (trailing ones of ``goal``) are
        passed through: the end lies on them.

    Returns
    -------
    ndarray of shape (N, 2)
        Start, the channel corners the path bends at, goal.

    Examples
    --------
    A corridor bending around the corner (1, 1): portals (left, right) of two cells.

    >>> funnel((0.5, 0.0), (2.0, 1.5), [((0.0, 1.0), (1.0, 1.0)), ((1.0, 2.0), (1.0, 1.0))])
    array([[0.5, 0. ],
           [1. , 1. ],
           [2. , 1.5]])
    """
    gates = np.ascontiguousarray(np.asarray(portals, dtype=float).reshape(-1, 2, 2))
    return _pull(float(start[0]), float(start[1]), float(goal[0]), float(goal[1]), gates,
                 float(tol))


@nb.njit(cache=True)
def _channel_walk(portal_cells, portal_ends, ids, first_cell, last_cell, n_cells):
    """The cells a portal sequence walks through and the (left, right) vertex ids of the
    portals it crosses; the index in ``ids`` of a portal that does not fit, or -1."""
    k = ids.shape[0]
    walk = np.empty(k + 1, np.int64)
    ends = np.empty((k, 2), np.int64)
    walk[0] = first_cell
    m = 0  # portals kept
    # The cell between two consecutive portals is the one they share; a portal whose
    # cells before and after are the same is touched (a tie of A*), not crossed.
    for n in range(k):
        p = ids[n]
        c, d = portal_cells[p, 0], portal_cells[p, 1]
        cur = walk[m]
        if n + 1 < k:
            e, f = portal_cells[ids[n + 1], 0], portal_cells[ids[n + 1], 1]
            if (c == e and d == f) or (c == f and d == e):
                nxt = d if cur == c else c
            elif c == e or c == f:
                nxt = c
            elif d == e or d == f:
                nxt = d
            else:
                nxt = -1
        else:
            nxt = last_cell
        if nxt == cur:
            continue
        if not ((cur == c and nxt == d) or (cur == d and nxt == c)):
            return walk[:1].copy(), ends[:0].copy(), n
        # Edge a -> b is counter-clockwise in c: leaving c, b is on the left.
        a, b = portal_ends[p, 0], portal_ends[p, 1]
        if cur == c:
            ends[m, 0], ends[m, 1] = b, a
        else:
            ends[m, 0], ends[m, 1] = a, b
        m += 1
        walk[m] = nxt
    # Cut loops (a cell entered twice): the channel must be a sleeve.
    where = np.full(n_cells, -1, np.int64)
    where[walk[0]] = 0
    kept = 0
    for j in range(1, m + 1):
        cell = walk[j]
        if where[cell] >= 0:
            back = where[cell]
            for gone in range(back + 1, kept + 1):
                where[walk[gone]] = -1
            kept = back
        else:
            kept += 1
            walk[kept] = cell
            ends[kept - 1, 0], ends[kept - 1, 1] = ends[j - 1, 0], ends[j - 1, 1]
            where[cell] = kept
    return walk[:kept + 1].copy(), ends[:kept].copy(), -1


@register
class Funnel(MeshPlanner):
    """A* over the cells of a navigation mesh, then the funnel algorithm in the channel.

    Parameters
    ----------
    pmap : PolygonMap
    mesh : NavMesh, optional
        Cells covering ``pmap``'s free space; the default is
        ``NavMesh.merged(NavMesh.triangulated(pmap))``. A mesh whose area or bounds differ
        from the free space's raises :class:`~polyplan.InvalidMapError`
        (:meth:`NavMesh.for_planner`).

    Attributes
    ----------
    mesh : NavMesh
    graph : networkx.Graph
        Frozen portal graph: a node (``"kind"`` = ``"portal"``) at each portal midpoint,
        edges between the portals of each cell.
    build_stats : BuildStats

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.datasets.load("office")
    >>> fun = Funnel(pmap)
    >>> res = fun.query((2.0, 2.0), (27.0, 17.0))
    >>> best = polyplan.VisibilityGraph(pmap).query((2.0, 2.0), (27.0, 17.0))
    >>> res.status, bool(best.length <= res.length < 1.1 * best.length)
    (<Status.SOLVED: 'solved'>, True)
    """

    name: ClassVar[str] = "funnel"
    optimal: ClassVar[bool] = False
    any_angle: ClassVar[bool] = True
    incremental: ClassVar[bool] = False

    def __init__(self, pmap: PolygonMap, *, mesh: NavMesh | None = None) -> None:
        super().__init__(pmap)
        t0 = time.perf_counter()
        self.mesh = NavMesh.for_planner(pmap, mesh)
        m = self.mesh
        self._portal_cells = np.ascontiguousarray(m.portals[:, [0, 2]], dtype=np.int64)
        self._portal_ends = np.ascontiguousarray(m.portal_ends(), dtype=np.int64)
        mids, cell_portals = m.portal_midpoints(), m.cell_portals()
        edges = m.portal_pairs()[:, 1:]
        self.graph = make_roadmap(mids, edges, kind="portal")
        self._portals = PortalGraph(mids, cell_portals, edges)
        self.build_stats = BuildStats.since(t0, nodes=len(mids), edges=len(edges),
                                            cells=m.n_cells, portals=len(mids))

    def __repr__(self) -> str:
        return f"Funnel({self.pmap!r}) with {self.mesh!r}"

    def channel(self, cells: list[int], portal_ids: list[int]) -> tuple[list[int], np.ndarray]:
        """The cells a portal sequence walks through and its portals as (left, right).

        Portals touched but not crossed and loops (a cell entered twice), both possible
        on ties of A*, are cut out.

        Parameters
        ----------
        cells : [int, int]
            The cells of the walk's two ends.
        portal_ids : list of int
            The portals A* crossed from the first to the second, in order.

        Returns
        -------
        cells : list of int
        portals : ndarray of shape (K, 2, 2)
        """
        ids = np.asarray(portal_ids, dtype=np.int64).reshape(-1)
        walk, ends, bad = _channel_walk(self._portal_cells, self._portal_ends, ids,
                                        int(cells[0]), int(cells[1]), self.mesh.n_cells)
        if bad >= 0:
            raise InvalidQueryError(f"portal {ids[bad]} does not join the cells before and "
                                    "after it; give the portals A* crossed, in order")
        return walk.tolist(), self.mesh.vertices[ends]

    def _plan(self, s: np.ndarray, t: np.ndarray, budget: int) -> Plan:
        (cs, ct), _ = self.mesh.locate_ends(s, t, self.pmap)
        if self.pmap.segments_free(s, t)[0]:
            return Plan.straight(s, t, channel_cells=0)
        a, b, ca, cb, flip = canonical(s, t, cs, ct)
        out = self._portals.search(a, b, ca, cb, budget)
        extra: dict[str, Any] = {"start_cell": cs, "goal_cell": ct}
        if out.status is not Status.SOLVED:
            return Plan(out.status, None, out.expansions, out.generated, extra)
        walk, ports = self.channel([ca, cb], out.nodes[1:-1])
        path = funnel(a, b, ports, tol=self.mesh.tolerance)
        extra["channel_cells"] = len(walk)
        extra["midpoint_cost"] = out.cost
        return Plan(Status.SOLVED, path[::-1] if flip else path, out.expansions,
                    out.generated, extra)

    def channel_cells(self, start: Any, goal: Any) -> list[int]:
        """The cells of the channel a query from ``start`` to ``goal`` walks through ([] when
        the goal cannot be reached).

        Examples
        --------
        >>> import polyplan
        >>> fun = Funnel(polyplan.datasets.load("office"))
        >>> cells = fun.channel_cells((2.0, 2.0), (27.0, 17.0))
        >>> cells[0] == int(fun.mesh.locate([(2.0, 2.0)])[0])
        True
        """
        s, t = self._check_ends(start, goal)
        (cs, ct), _ = self.mesh.locate_ends(s, t, self.pmap)
        out = self._portals.search(s, t, cs, ct)
        if out.status is not Status.SOLVED:
            return []
        return self.channel([cs, ct], out.nodes[1:-1])[0]
