"""HPA*: hierarchical path-finding A* on an occupancy grid [Botea, Muller, Schaeffer 2004].

The grid is cut into square *clusters* of ``cluster_size`` cells (the last row and column of
clusters may be smaller). The build finds, on every border between two neighbouring
clusters, the *entrances*: the maximal runs of border rows (or columns) where the cells on
both sides are free. An entrance shorter than 6 cells gets one *transition* (a pair of
facing cells, one on each side) in its middle, a longer one one at each end (the paper's
threshold) and, between them, as few more as keep consecutive transitions at most
:data:`SPACING` (8) cells apart, evenly spread. The paper's two per entrance suit its
clusters of 10; along the borders of larger clusters an open entrance is up to a cluster's
side long, and a path that crosses it far from both ends would drag up to half of it aside
(on the game map AR0011SR, clusters of 32 with two transitions per entrance were 1.1 %
above the optimum on average, with the spacing 0.05 %). The transition cells are the
nodes of the *abstract graph*; each transition is an edge of cost 1 between its two cells
(an *inter* edge), and the nodes of one cluster are joined by *intra* edges whose costs are
their exact shortest distances inside the cluster,
under the same movement rule as everything else (:class:`~gridbridge.moves.MovementRule`:
octile steps, no corner cutting by default). The in-cluster distances come from the compiled
Dijkstra of :func:`gridbridge.planners.best_first.best_first`, run on the cluster's own move
table (a step that would leave the cluster is not in it); the build keeps the shortest path
behind each distance too (local cells, int32), so that a query refines an intra edge by
copying it instead of searching again. An intra edge that runs through another node of its
cluster at no extra cost is left out (the two shorter edges carry the same distance), which
on open ground removes most of them.

Diagonal steps across cluster corners: at every point where four clusters meet, the two
diagonal steps between diagonally opposite clusters are inter edges of cost sqrt(2) too,
whenever the rule allows them. Without them nothing is lost in reachability (a diagonal step
that the rule allows has a free orthogonal neighbour on its side, through which two
orthogonal steps cross the same borders, and every cell of an entrance is joined to its
transitions inside its cluster), but every route through a corner would pay 2 instead of
sqrt(2); the tests check that HPA* finds a path exactly when A* does, under every rule.

Levels (``levels``, the paper's multi-level HPA*): a cluster of level 2 is a block of
:data:`GROUP` x :data:`GROUP` clusters of level 1, one of level 3 such a block of level-2
clusters, and so on. The nodes of level l are the nodes of level l - 1 on its clusters'
borders (the ends of the inter edges between two of its clusters), its inter edges are those
edges, and its intra edges the shortest distances between its nodes in the graph of level
l - 1 restricted to their cluster, found by Dijkstra at build time with the chains of lower
nodes behind them. A path between two clusters of level l crosses their border at such an
edge, so the distances between nodes of level l are those of the level below: the levels
make the abstract search smaller and the paths no longer. At clusters of 10 the search over
level 1 is what a query costs (on the long scenarios of the 512 x 512 Moving AI maps it
closes up to 23,000 of the maze's 26,000 nodes); two levels answer 1.6 to 2.7 times faster;
a third level gained on the maze and lost on random clutter, where its lifts (below) cost
more than they save.

A query inserts the start and the goal without changing the planner: a Dijkstra inside the
start's cluster gives its distances to that cluster's nodes (and to the goal, when it lies in
the same cluster), likewise for the goal, and these edges are passed to the search beside
the abstract graph's CSR arrays, which are never copied or changed. With more levels, each
end is then lifted level by level: a Dijkstra in its cluster of level l over the graph of
level l - 1, from its distances to the nodes below, gives its distances to the nodes of
level l (and the start-goal distance inside a shared cluster). Then:

1. abstract A* on the top level from start to goal, with the rule's grid distance (octile,
   or Manhattan under 4-connectivity) to the goal cell as the heuristic (consistent, since
   every edge costs at least the grid distance of its ends), raised where the *landmark*
   bound is larger: the graph distances from a few top-level nodes, computed by the build,
   bound every node's distance to the goal from below by the triangle inequality (ALT,
   Goldberg and Harrelson 2005; ``landmarks``, :meth:`HPAStar._landmarks`). The grid
   distance alone is loose where the abstract path drags along entrances; with 8
   landmarks a query made 1.8-6.8 times fewer expansions on the long scenarios of the
   512 x 512 Moving AI maps, and the queries were 1.5-4 times faster
   (``benchmarks/suites/hpa_star.toml``, with and without them).
   (:func:`polyplan.kernels.csr.best_first` would run the same search with the Euclidean
   distance, a weaker bound here: on the four 512 x 512 Moving AI maps it expanded up to
   1.6 times as many abstract nodes and took 1.8 to 2.3 times as long, overlay
   construction not counted.)
2. refinement: level by level down, each intra edge becomes the chain of lower nodes stored
   for it and each edge from the start or to the goal the chain of its lift; on level 1
   each intra edge becomes the path stored for it by the build (of exactly the edge's
   cost), an edge from the start or to the goal the A* path inside their cluster, each
   inter edge its single step;
3. smoothing (``smooth=True``): from each anchor cell of the path, a far later path cell
   that a *shortest grid path* reaches, one as short as the rule's grid distance between
   the two cells (octile, or Manhattan under 4-connectivity), replaces the stretch between
   them (:func:`_shortest_cells` finds such a path, if one is free, in one pass over the
   parallelogram of cells that such paths can visit; the candidates are found by doubling
   the distance along the path, then bisecting). No path between the two cells is
   shorter, so smoothing never makes a path longer. On maps of random clutter this finds
   far longer shortcuts than straight segments in line of sight, the old rule: a free
   staircase of straight and diagonal steps exists far more often than a free straight
   line (clusters of 16 on the long scenarios of random512-10-0: 1.3 % above the optimum
   on average, against 1.7 % with line-of-sight shortcuts).

Smoothing therefore keeps HPA* an ordinary grid planner: the smoothed path is a chain of cell
steps the movement rule allows, and its ``cost`` is the sum of those steps, comparable with
A*'s and never below it. It is not an any-angle path (Theta* returns those).

HPA* is not optimal: the abstract path must cross every border at a transition, so it drags
towards the entrances at every border it crosses, the more often the smaller the clusters
(and the more on maps of random clutter, where entrances are short and many).
``stats.extra["unsmoothed_cost"]`` is the refined path's cost before smoothing (the
abstract path's cost), so one query gives both ratios to the optimum.

Map edits: :meth:`HPAStar.update_cells` re-runs the entrance scan of the borders and corners
around the edited cells' clusters and the in-cluster searches of the clusters whose cells or
transitions changed, then re-assembles the abstract graph's arrays (linear in the graph's
size, no search); on each upper level the same for the clusters that hold an edited cluster
or one of its neighbours.

Examples
--------
>>> import numpy as np
>>> from gridbridge import AStar, OccupancyGrid
>>> blocked = np.zeros((20, 20), bool)
>>> blocked[2:18, 9] = True                      # a wall with gaps at both ends
>>> grid = OccupancyGrid(blocked)
>>> start, goal = (1.5, 10.5), (18.5, 10.5)
>>> res = HPAStar(grid, cluster_size=5).query(start, goal)
>>> res.status.value, round(res.cost, 4), round(AStar(grid).query(start, goal).cost, 4)
('solved', 24.2132, 24.2132)
>>> round(res.stats.extra["unsmoothed_cost"], 4)
24.799
"""

from __future__ import annotations

import math
import time
from typing import Any, ClassVar

import networkx as nx
import numba as nb
import numpy as np

from gridbridge.grid import OccupancyGrid
from gridbridge.moves import (
    H_MANHATTAN,
    H_OCTILE,
    H_ZERO,
    SQRT2,
    flat_to_cells,
    heuristic,
    move_masks,
    step_allowed,
)
from gridbridge.planners.base import CellPlan, GridPlanner, register
from gridbridge.planners.best_first import best_first as grid_best_first
from polyplan.core import BUDGET_CODE, NO_PATH_CODE, SOLVED_CODE, Status, check_flag, check_int
from polyplan.core.result import BuildStats
from polyplan.kernels.arrays import grown as _grown
from polyplan.kernels.arrays import put
from polyplan.kernels.csr import csr_from_edges
from polyplan.kernels.heap import heap_new, heap_pop, heap_push, heap_room
from polyplan.kernels.paths import trace_parents

__all__ = ["HPAStar"]

#: Entrances at least this long get transitions at their ends (the paper's threshold),
#: shorter ones one in the middle.
TWO_TRANSITIONS = 6

#: Between the ends of a long entrance, transitions are spread evenly at most this many cells
#: apart, so that no crossing of a long entrance drags more than half of it aside.
SPACING = 8

#: A cluster of level l + 1 is GROUP x GROUP clusters of level l.
GROUP = 5

#: Landmarks of the top level's search heuristic by default (see :meth:`HPAStar._landmarks`).
LANDMARKS = 8

_NO_CELLS = np.empty((0, 2), np.int64)
#: -1 ("no target", "no budget") and the zero heuristic as numpy integers: numba specialises
#: a called kernel on each pattern of literal Python constants among its arguments, so a
#: literal here would compile the grid search once more (4 s) for the same types.
_NONE = np.int64(-1)
_H_ZERO = np.int64(H_ZERO)
_NO_IDS = np.empty(0, np.int64)
_NO_W = np.empty(0, np.float64)


# -- the cluster layout ---------------------------------------------------------------------
#
# Cluster k = ci * nC + cj covers rows [ci S, (ci + 1) S) and columns [cj S, (cj + 1) S),
# cut at the grid's edge. The *groups* of inter edges, each depending only on the cells next
# to one border or corner, are numbered: vertical borders (between (ci, cj) and (ci, cj + 1))
# first, then horizontal borders (between (ci, cj) and (ci + 1, cj)), then the corner points
# where (ci, cj), (ci, cj + 1), (ci + 1, cj) and (ci + 1, cj + 1) meet.


@nb.njit(cache=True, inline="always")
def _layout(rows, cols, size):
    n_r = (rows + size - 1) // size
    n_c = (cols + size - 1) // size
    n_v = n_r * (n_c - 1) if n_c > 0 else 0
    n_h = (n_r - 1) * n_c if n_r > 0 else 0
    n_k = (n_r - 1) * (n_c - 1) if n_r > 0 and n_c > 0 else 0
    return n_r, n_c, n_v, n_h, n_k


@nb.njit(cache=True, inline="always")
def _cluster_of(u, cols, size, n_c):
    r = u // cols
    return (r // size) * n_c + (u - r * cols) // size


@nb.njit(cache=True, inline="always")
def _open(blocked, vertical, fixed, t):
    """Whether position ``t`` along a border is open: free cells on both sides (the border
    lies left of column ``fixed``, or above row ``fixed``)."""
    if vertical:
        return not blocked[t, fixed - 1] and not blocked[t, fixed]
    return not blocked[fixed - 1, t] and not blocked[fixed, t]


@nb.njit(cache=True, inline="always")
def _transition_count(length):
    """How many transitions an entrance of ``length`` cells gets: one below
    :data:`TWO_TRANSITIONS`, else its two ends and as few between as keep consecutive ones at
    most :data:`SPACING` cells apart."""
    if length < TWO_TRANSITIONS:
        return 1
    return 1 + max(1, (length - 1 + SPACING - 1) // SPACING)


@nb.njit(cache=True, inline="always")
def _transition_offset(length, count, j):
    """The offset along its entrance of transition ``j`` of ``count``: the middle cell for
    one, else evenly spread from the first cell to the last."""
    if count == 1:
        return (length - 1) // 2
    return (j * (length - 1) + (count - 1) // 2) // (count - 1)


@nb.njit(cache=True)
def _group_links(blocked, size, gids, diagonal, corner_cutting):
    """The inter edges and entrances of the groups ``gids``.

    Returns
    -------
    links : int64 (L, 2)
        Flat cell pairs, the first in the cluster of lower index.
    lptr : int64 (len(gids) + 1,)
        ``links[lptr[i]:lptr[i + 1]]`` belong to ``gids[i]``.
    runs : int64 (E, 4)
        Per entrance, the flat cells of its first and last cell on the first side, then on
        the second side (a corner step is an entrance of one cell).
    rptr : int64 (len(gids) + 1,)
    """
    rows, cols = blocked.shape
    n_r, n_c, n_v, n_h, _ = _layout(rows, cols, size)
    cap = gids.shape[0] * (size + 2)
    links = np.empty((cap, 2), np.int64)
    runs = np.empty((cap, 4), np.int64)
    lptr = np.zeros(gids.shape[0] + 1, np.int64)
    rptr = np.zeros(gids.shape[0] + 1, np.int64)
    nl = 0
    ne = 0
    for i in range(gids.shape[0]):
        gid = gids[i]
        if gid < n_v + n_h:
            if gid < n_v:
                ci = gid // (n_c - 1)
                cj = gid - ci * (n_c - 1)
                fixed = (cj + 1) * size  # the column right of the border
                lo = ci * size
                hi = min(lo + size, rows)
                vertical = True
            else:
                g = gid - n_v
                ci = g // n_c
                cj = g - ci * n_c
                fixed = (ci + 1) * size  # the row below the border
                lo = cj * size
                hi = min(lo + size, cols)
                vertical = False
            t = lo
            while t < hi:
                if not _open(blocked, vertical, fixed, t):
                    t += 1
                    continue
                start = t
                while t + 1 < hi and _open(blocked, vertical, fixed, t + 1):
                    t += 1
                end = t
                t += 1
                if vertical:
                    a0 = start * cols + fixed - 1
                    a1 = end * cols + fixed - 1
                    runs[ne, 0] = a0
                    runs[ne, 1] = a1
                    runs[ne, 2] = a0 + 1
                    runs[ne, 3] = a1 + 1
                else:
                    a0 = (fixed - 1) * cols + start
                    a1 = (fixed - 1) * cols + end
                    runs[ne, 0] = a0
                    runs[ne, 1] = a1
                    runs[ne, 2] = a0 + cols
                    runs[ne, 3] = a1 + cols
                ne += 1
                across = 1 if vertical else cols
                along = cols if vertical else 1
                length = end - start + 1
                count = _transition_count(length)
                for j in range(count):
                    a = a0 + _transition_offset(length, count, j) * along
                    links[nl, 0] = a
                    links[nl, 1] = a + across
                    nl += 1
        elif diagonal:
            g = gid - n_v - n_h
            ci = g // (n_c - 1)
            cj = g - ci * (n_c - 1)
            r = (ci + 1) * size  # the corner point lies between rows r - 1 and r
            c = (cj + 1) * size
            # (r - 1, c - 1) -> (r, c) and (r - 1, c) -> (r, c - 1), when the rule allows.
            for dc in (1, -1):
                c0 = c - 1 if dc == 1 else c
                if not blocked[r - 1, c0] and step_allowed(blocked, r - 1, c0, 1, dc,
                                                           corner_cutting):
                    a = (r - 1) * cols + c0
                    b = r * cols + c0 + dc
                    links[nl, 0] = a
                    links[nl, 1] = b
                    nl += 1
                    runs[ne, 0] = a
                    runs[ne, 1] = a
                    runs[ne, 2] = b
                    runs[ne, 3] = b
                    ne += 1
        lptr[i + 1] = nl
        rptr[i + 1] = ne
    return links[:nl].copy(), lptr, runs[:ne].copy(), rptr


@nb.njit(cache=True)
def _cluster_groups(k, n_r, n_c, n_v, n_h):
    """The ids of the groups of inter edges next to cluster ``k`` (up to 4 borders and 4
    corners)."""
    ci = k // n_c
    cj = k - ci * n_c
    out = np.empty(8, np.int64)
    m = 0
    if cj > 0:
        out[m] = ci * (n_c - 1) + cj - 1
        m += 1
    if cj < n_c - 1:
        out[m] = ci * (n_c - 1) + cj
        m += 1
    if ci > 0:
        out[m] = n_v + (ci - 1) * n_c + cj
        m += 1
    if ci < n_r - 1:
        out[m] = n_v + ci * n_c + cj
        m += 1
    for di in (-1, 0):
        for dj in (-1, 0):
            a = ci + di
            b = cj + dj
            if 0 <= a < n_r - 1 and 0 <= b < n_c - 1:
                out[m] = n_v + n_h + a * (n_c - 1) + b
                m += 1
    return out[:m]


@nb.njit(cache=True)
def _cluster_nodes(shape, size, clusters, links, lptr):
    """The abstract nodes of ``clusters``: sorted flat cells of their side of every inter
    edge next to them. ``links`` and ``lptr`` hold every group's edges (group id order)."""
    rows, cols = shape
    n_r, n_c, n_v, n_h, _ = _layout(rows, cols, size)
    cap = 0
    for i in range(clusters.shape[0]):
        gs = _cluster_groups(clusters[i], n_r, n_c, n_v, n_h)
        for g in gs:
            cap += lptr[g + 1] - lptr[g]
    out = np.empty(cap, np.int64)
    ptr = np.zeros(clusters.shape[0] + 1, np.int64)
    m = 0
    for i in range(clusters.shape[0]):
        k = clusters[i]
        lo = m
        for g in _cluster_groups(k, n_r, n_c, n_v, n_h):
            for q in range(lptr[g], lptr[g + 1]):
                for side in range(2):
                    u = links[q, side]
                    if _cluster_of(u, cols, size, n_c) == k:
                        out[m] = u
                        m += 1
        # A cell may end several entrances (a run's end at a cluster corner): one node.
        uniq = np.unique(out[lo:m])
        put(out, lo, uniq)
        m = lo + uniq.shape[0]
        ptr[i + 1] = m
    return out[:m].copy(), ptr


@nb.njit(cache=True, inline="always")
def _box(k, size, n_c, rows, cols):
    """``(row0, col0, height, width)`` of cluster ``k``."""
    ci = k // n_c
    r0 = ci * size
    c0 = (k - ci * n_c) * size
    return r0, c0, min(size, rows - r0), min(size, cols - c0)


@nb.njit(cache=True)
def _cluster_masks(blocked, size, clusters, table, start, drs, dcs, corner_cutting):
    """Write the move table of each cluster of ``clusters`` alone into
    ``table[start[k]:start[k + 1]]``, over local cells ``(r - row0) * width + (c - col0)``:
    a step that would leave the cluster is not in it, so a search on it stays inside."""
    rows, cols = blocked.shape
    n_c = (cols + size - 1) // size
    for k in clusters:
        r0, c0, h, w = _box(k, size, n_c, rows, cols)
        sub = np.ascontiguousarray(blocked[r0:r0 + h, c0:c0 + w])
        put(table, start[k], move_masks(sub, drs, dcs, corner_cutting))


@nb.njit(cache=True, inline="always")
def _local(u, cols, r0, c0, width):
    r = u // cols
    return (r - r0) * width + (u - r * cols - c0)


@nb.njit(cache=True, inline="always")
def _step_cost(u, v, cols):
    """The cost of the step between neighbouring flat cells ``u`` and ``v`` (decided on
    rows and columns: on a grid two columns wide a diagonal and a straight step can change
    the flat index alike)."""
    return SQRT2 if u // cols != v // cols and u % cols != v % cols else 1.0


@nb.njit(cache=True, inline="always")
def _room_for(paths, used, more):
    """``paths``, or a copy with twice the room needed, so that ``more`` items fit after the
    first ``used``."""
    if used + more > paths.shape[0]:
        return _grown(paths, 2 * (used + more), used)
    return paths


@nb.njit(cache=True)
def _open_block(paths, used, m):
    """Start the path block of a cluster with ``m`` nodes at ``paths[used]``: room for its
    header of ``m (m - 1) / 2 + 1`` pair offsets, the first one 0. Returns ``(paths, head,
    n_pairs)``; the block's paths start at ``head + n_pairs + 1``."""
    n_pairs = m * (m - 1) // 2
    paths = _room_for(paths, used, n_pairs + 1)
    paths[used] = 0
    return paths, used, n_pairs


@nb.njit(cache=True)
def _distance_blocks(nptr):
    """The pointers and storage of per-cluster m x m distance blocks for the clusters whose
    nodes are ``nptr`` (CSR pointers): ``(dptr, dist)``, ``dist`` uninitialised."""
    dptr = np.zeros(nptr.shape[0], np.int64)
    for i in range(nptr.shape[0] - 1):
        m = nptr[i + 1] - nptr[i]
        dptr[i + 1] = dptr[i] + m * m
    return dptr, np.empty(dptr[-1], np.float64)


@nb.njit(cache=True)
def _cluster_distances(shape, size, table, start, clusters, nodes, nptr, drs, dcs, costs):
    """Per cluster of ``clusters``, the in-cluster distances (cells) between its nodes
    ``nodes[nptr[i]:nptr[i + 1]]``, row-major m x m in ``dist[dptr[i]:dptr[i + 1]]`` (inf
    where the cluster does not join them), and the shortest paths behind them.

    The paths of cluster ``i`` are one int32 block ``paths[pptr[i]:pptr[i + 1]]``: a header
    of ``m (m - 1) / 2 + 1`` offsets, one per pair ``a < b`` of its nodes in row-major
    order (see :func:`_pair_index`), then the paths, each from node ``a`` to node ``b``
    (both included; empty where the cluster does not join them) as local cells
    ``row * width + col`` of the cluster's box, ``header[p]:header[p + 1]`` counted from
    the end of the header. Also returns the number of cells expanded."""
    rows, cols = shape
    n_c = (cols + size - 1) // size
    dptr, dist = _distance_blocks(nptr)
    pptr = np.zeros(clusters.shape[0] + 1, np.int64)
    paths = np.empty(1024, np.int32)
    used = 0
    work = 0
    for i in range(clusters.shape[0]):
        lo = nptr[i]
        m = nptr[i + 1] - lo
        paths, head, n_pairs = _open_block(paths, used, m)
        used = head + n_pairs + 1
        if m == 0:
            pptr[i + 1] = used
            continue
        k = clusters[i]
        r0, c0, _, width = _box(k, size, n_c, rows, cols)
        masks = table[start[k]:start[k + 1]]
        offsets = drs * width + dcs
        base = dptr[i]
        for a in range(m):
            dist[base + a * m + a] = 0.0
        p = 0
        for a in range(m - 1):
            src = _local(nodes[lo + a], cols, r0, c0, width)
            _, g, parent, _, expanded, _ = grid_best_first(masks, width, src, _NONE, offsets,
                                                           drs, dcs, costs, _H_ZERO, _NONE)
            work += expanded
            for b in range(a + 1, m):
                lb = _local(nodes[lo + b], cols, r0, c0, width)
                d = g[lb]
                dist[base + a * m + b] = d
                dist[base + b * m + a] = d
                if d < np.inf:
                    loc = trace_parents(parent, lb)
                    paths = _room_for(paths, used, loc.shape[0])
                    put(paths, used, loc)
                    used += loc.shape[0]
                p += 1
                paths[head + p] = used - head - n_pairs - 1
        pptr[i + 1] = used
    return dist, dptr, paths[:used].copy(), pptr, work


@nb.njit(cache=True, inline="always")
def _pair_index(a, b, m):
    """Position of the pair ``a < b`` among the ``m (m - 1) / 2`` pairs of ``m`` nodes, in
    row-major order."""
    return a * m - a * (a + 1) // 2 + b - a - 1


@nb.njit(cache=True, inline="always")
def _stored_path(paths, head, m, la, lb):
    """The stored path from node ``la`` to node ``lb`` (local numbers among the ``m`` nodes)
    of the cluster whose path block starts at ``paths[head]`` (see
    :func:`_cluster_distances`), a view, reversed when ``la > lb``."""
    p = _pair_index(min(la, lb), max(la, lb), m)
    data = head + m * (m - 1) // 2 + 1
    stored = paths[data + paths[head + p]:data + paths[head + p + 1]]
    return stored[::-1] if la > lb else stored


@nb.njit(cache=True)
def _assemble(node_cells, nptr, dist, dptr, links, cols):
    """The abstract graph's edge list, ids being positions in ``node_cells``: the intra edges
    of every cluster and the inter edges (``links``).

    An intra edge ``(a, c)`` is left out when some other node ``b`` of the cluster lies on a
    shortest in-cluster path between them (``d(a, b) + d(b, c) == d(a, c)`` within rounding):
    the two shorter edges carry the same distance, so no abstract distance changes, and on
    open ground most pairs are such, which would otherwise make every expansion relax them
    all. Induction on the length shows that every dropped edge is replaced by a path of kept
    edges (both parts are strictly shorter, as distinct cells are at least 1 apart).

    Returns ``(src, dst, weight, number of intra edges, number dropped)``.
    """
    n_clusters = nptr.shape[0] - 1
    cap = links.shape[0]
    for i in range(n_clusters):
        m = nptr[i + 1] - nptr[i]
        cap += m * (m - 1) // 2
    src = np.empty(cap, np.int64)
    dst = np.empty(cap, np.int64)
    w = np.empty(cap, np.float64)
    e = 0
    dropped = 0
    for i in range(n_clusters):
        lo = nptr[i]
        m = nptr[i + 1] - lo
        base = dptr[i]
        for a in range(m):
            for c in range(a + 1, m):
                d = dist[base + a * m + c]
                if not d < np.inf:
                    continue
                tol = 1e-9 * (1.0 + d)
                through = False
                for b in range(m):
                    if b != a and b != c and \
                            dist[base + a * m + b] + dist[base + b * m + c] <= d + tol:
                        through = True
                        break
                if through:
                    dropped += 1
                    continue
                src[e] = lo + a
                dst[e] = lo + c
                w[e] = d
                e += 1
    n_intra = e
    order = np.argsort(node_cells)
    ranked = node_cells[order]
    for q in range(links.shape[0]):
        src[e] = order[np.searchsorted(ranked, links[q, 0])]
        dst[e] = order[np.searchsorted(ranked, links[q, 1])]
        # Border links join cells one column or one row apart, corner links (r, c) and
        # (r + 1, c +- 1).
        w[e] = _step_cost(links[q, 0], links[q, 1], cols)
        e += 1
    return src[:e], dst[:e], w[:e], n_intra, dropped


# -- queries --------------------------------------------------------------------------------


@nb.njit(cache=True)
def _attach(shape, size, table, start, cell, other, nodes, drs, dcs, costs, max_exp):
    """Distances inside ``cell``'s cluster from flat ``cell`` to the cluster's ``nodes``
    and to flat ``other`` (inf unless ``other`` is in the same cluster and reached).
    Returns ``(code, distances to nodes, distance to other, cells expanded)``."""
    rows, cols = shape
    n_c = (cols + size - 1) // size
    k = _cluster_of(cell, cols, size, n_c)
    r0, c0, _, width = _box(k, size, n_c, rows, cols)
    code, g, _, _, expanded, _ = grid_best_first(
        table[start[k]:start[k + 1]], width, _local(cell, cols, r0, c0, width), _NONE,
        drs * width + dcs, drs, dcs, costs, _H_ZERO, max_exp)
    out = np.full(nodes.shape[0], np.inf)
    d_other = np.inf
    if code != SOLVED_CODE:
        return code, out, d_other, expanded
    for i in range(nodes.shape[0]):
        out[i] = g[_local(nodes[i], cols, r0, c0, width)]
    if _cluster_of(other, cols, size, n_c) == k:
        d_other = g[_local(other, cols, r0, c0, width)]
    return code, out, d_other, expanded


@nb.njit(cache=True)
def _abstract_search(indptr, indices, weights, node_r, node_c, s_ids, s_w, t_ids, t_w,
                     direct, tr, tc, hmode, landmarks, max_exp):
    """A* over the abstract graph (nodes at cells ``(node_r, node_c)``) with the start (id
    ``n``) and goal (id ``n + 1``, at cell ``(tr, tc)``) attached:
    the start's edges go to ``s_ids`` at ``s_w``, the goal's come from ``t_ids`` at ``t_w``,
    and ``direct`` (inf: none) joins the two. The heuristic is the larger of the rule's
    grid distance to the goal cell (octile or Manhattan, consistent because every edge
    costs at least the grid distance of its ends) and the landmark bound: with
    ``landmarks[v, i]`` the graph distance from landmark ``i`` to node ``v`` (inf where
    unreached; shape (n, 0) for none) and ``d_i`` that of the goal (through ``t_ids``),
    ``|d_i - landmarks[v, i]|`` (the triangle inequality; see :meth:`HPAStar._landmarks`).
    With ``hmode`` :data:`~gridbridge.moves.H_ZERO` and no landmarks it is Dijkstra; with
    no ``t_ids`` either it settles every node it reaches.

    Returns
    -------
    code, g, parent, order, expansions, generated
        ``order[:expansions]`` are the closed ids in order; ``g`` is inf where unreached.
    """
    n = node_r.shape[0]
    g = np.full(n + 2, np.inf)
    parent = np.full(n + 2, -1, np.int64)
    closed = np.zeros(n + 2, np.bool_)
    order = np.empty(n + 2, np.int64)
    to_goal = np.full(n, np.inf)
    for i in range(t_ids.shape[0]):
        to_goal[t_ids[i]] = t_w[i]
    n_lm = landmarks.shape[1]
    lm_goal = np.full(n_lm, np.inf)
    for i in range(t_ids.shape[0]):
        for j in range(n_lm):
            lm_goal[j] = min(lm_goal[j], landmarks[t_ids[i], j] + t_w[i])
    heap = heap_new(256)
    src = n
    g[src] = 0.0
    size = heap_push(heap, 0, 0.0, 0.0, src)
    generated = 1
    expansions = 0
    code = NO_PATH_CODE
    while size > 0:
        u, gu, size = heap_pop(heap, size)
        if closed[u] or gu > g[u]:
            continue  # a stale entry: lazy deletion instead of a decrease-key
        closed[u] = True
        order[expansions] = u
        expansions += 1
        if u == n + 1:
            code = SOLVED_CODE
            break
        if max_exp >= 0 and expansions >= max_exp:
            code = BUDGET_CODE
            break
        if u == src:
            lo, hi = 0, s_ids.shape[0]
        else:
            lo, hi = indptr[u], indptr[u + 1]
        for q in range(lo, hi + 1):
            if q == hi:
                # the extra edge to the goal: from a node next to it, or start to goal
                v = n + 1
                w = direct if u == src else to_goal[u]
                if not w < np.inf:
                    continue
            elif u == src:
                v = s_ids[q]
                w = s_w[q]
            else:
                v = indices[q]
                w = weights[q]
            if closed[v]:
                continue
            gv = gu + w
            if gv < g[v]:
                g[v] = gv
                parent[v] = u
                h = 0.0
                if v < n:
                    h = heuristic(node_r[v], node_c[v], tr, tc, hmode)
                    for j in range(n_lm):
                        # inf - inf is no bound: a landmark that reaches neither of the two
                        # (less a rounding margin: the distances are sums of many steps)
                        d = abs(lm_goal[j] - landmarks[v, j]) * (1.0 - 1e-11)
                        if d > h and d < np.inf:
                            h = d
                heap = heap_room(heap, size)
                size = heap_push(heap, size, gv + h, gv, v)
                generated += 1
    return code, g, parent, order, expansions, generated


@nb.njit(cache=True)
def _shortest_cells(blocked, r0, c0, r1, c1, connectivity, corner_cutting, reach):
    """Flat cells of a free path from cell ``(r0, c0)`` to cell ``(r1, c1)`` as short as the
    rule's grid distance between them (octile, or Manhattan under 4-connectivity), or an
    empty array when every such path is blocked.

    Such a path uses two kinds of step only. Under 8-connectivity: the straight step along
    the longer axis and the diagonal step towards the goal, so after ``t`` steps along the
    longer axis the path is ``m`` cells off it for some ``m`` in a band that narrows towards
    both ends (a parallelogram of cells); under 4-connectivity: the two straight steps
    towards the goal, anywhere in the bounding box. One pass over that region, in order of
    ``t``, marks the cells such a path reaches (a cell is reached from its predecessor
    along either kind of step, when the rule allows the step), and the path is read back
    from the goal cell. The work is the region's area, which is small for the nearly
    straight or nearly diagonal stretches that smoothing meets. ``reach`` is scratch space
    of at least ``(|r1 - r0| + 1) * (|c1 - c0| + 1)`` entries (every entry read is written
    first, so it needs no clearing)."""
    cols = blocked.shape[1]
    sr = 1 if r1 >= r0 else -1
    sc = 1 if c1 >= c0 else -1
    a = abs(r1 - r0)
    b = abs(c1 - c0)
    # t counts steps along the major axis (mr, mc), m the offset along the minor (nr, nc);
    # reach[t * w + m] says whether a shortest path reaches that cell.
    if b >= a:
        big, small, mr, mc, nr, nc = b, a, 0, sc, sr, 0
    else:
        big, small, mr, mc, nr, nc = a, b, sr, 0, 0, sc
    w = small + 1
    eight = connectivity == 8
    reach[0] = True
    prev_hi = 0
    for t in range(big + 1):
        if eight:
            lo = max(0, small - (big - t))
            hi = min(t, small)
        else:
            lo = 0
            hi = small
        found = t == 0
        for m in range(lo, hi + 1):
            if t == 0 and m == 0:
                continue
            r = r0 + t * mr + m * nr
            c = c0 + t * mc + m * nc
            ok = False
            if not blocked[r, c]:
                ok = t > 0 and m <= prev_hi and reach[(t - 1) * w + m]
                if not ok and m > 0:
                    if eight:
                        ok = t > 0 and reach[(t - 1) * w + m - 1] and step_allowed(
                            blocked, r - mr - nr, c - mc - nc, mr + nr, mc + nc,
                            corner_cutting)
                    else:
                        ok = reach[t * w + m - 1]
            reach[t * w + m] = ok
            found = found or ok
        if not found:
            return np.empty(0, np.int64)
        prev_hi = hi
    if not reach[big * w + small]:
        return np.empty(0, np.int64)
    n = big + 1 + (0 if eight else small)
    out = np.empty(n, np.int64)
    t = big
    m = small
    for i in range(n - 1, -1, -1):
        out[i] = (r0 + t * mr + m * nr) * cols + c0 + t * mc + m * nc
        if i == 0:
            break
        if t > 0 and m <= (min(t - 1, small) if eight else small) and reach[(t - 1) * w + m]:
            t -= 1
        elif eight:
            t -= 1
            m -= 1
        else:
            m -= 1
    return out


@nb.njit(cache=True)
def _refine(shape, size, table, start, ids, waypoints, nptr, paths, pptr, drs, dcs, costs,
            hmode):
    """The cell path through the abstract path ``ids`` (node ids; ``n`` and ``n + 1`` are
    the start and the goal) at flat cells ``waypoints``: an intra edge becomes the path
    the build stored for it (see :func:`_cluster_distances`), an edge from the start or to
    the goal the A* path inside their cluster, an inter edge its single step. Returns the
    flat cells and the cells expanded."""
    rows, cols = shape
    n_c = (cols + size - 1) // size
    n = nptr[-1]
    out = np.empty(16, np.int64)
    out[0] = waypoints[0]
    used = 1
    work = 0
    for i in range(waypoints.shape[0] - 1):
        a = waypoints[i]
        b = waypoints[i + 1]
        if a == b:
            continue
        k = _cluster_of(a, cols, size, n_c)
        if _cluster_of(b, cols, size, n_c) != k:
            piece = np.empty(1, np.int64)
            piece[0] = b
        else:
            r0, c0, _, width = _box(k, size, n_c, rows, cols)
            if ids[i] < n and ids[i + 1] < n:
                loc = _stored_path(paths, pptr[k], nptr[k + 1] - nptr[k], ids[i] - nptr[k],
                                   ids[i + 1] - nptr[k])
            else:
                _, _, parent, _, expanded, _ = grid_best_first(
                    table[start[k]:start[k + 1]], width, _local(a, cols, r0, c0, width),
                    _local(b, cols, r0, c0, width), drs * width + dcs, drs, dcs, costs, hmode,
                    _NONE)
                work += expanded
                loc = trace_parents(parent, _local(b, cols, r0, c0, width)).astype(np.int32)
            piece = np.empty(loc.shape[0] - 1, np.int64)
            for j in range(1, loc.shape[0]):
                lr = loc[j] // width
                piece[j - 1] = (r0 + lr) * cols + c0 + loc[j] - lr * width
        out = _room_for(out, used, piece.shape[0])
        put(out, used, piece)
        used += piece.shape[0]
    return out[:used].copy(), work


@nb.njit(cache=True)
def _smooth(blocked, path, connectivity, corner_cutting):
    """Shortcut a cell path (flat cells) by shortest grid paths; see the module docstring.
    Returns ``(cells, cost, checks, shortcuts)``: ``checks`` counts the calls of
    :func:`_shortest_cells`."""
    cols = blocked.shape[1]
    k = path.shape[0]
    hmode = H_OCTILE if connectivity == 8 else H_MANHATTAN
    prefix = np.zeros(k, np.float64)
    for i in range(1, k):
        prefix[i] = prefix[i - 1] + _step_cost(path[i - 1], path[i], cols)
    out = np.empty(k + 16, np.int64)
    out[0] = path[0]
    n = 1
    reach = np.empty(1024, np.bool_)
    cost = 0.0
    checks = 0
    shortcuts = 0
    i = 0
    while i < k - 1:
        ri = path[i] // cols
        ci = path[i] - ri * cols
        # The farthest later path cell joined to this one by a shortest grid path: found by
        # doubling the reach, then bisecting between the last success and the first
        # failure (success is not monotone along the path, so this finds a far one, not
        # always the farthest, with a logarithmic number of tests). Where the path itself
        # is already that short, it is the shortest path, and no search is needed.
        good = i + 1
        own = True  # whether the path's own cells join i to good
        cells = np.empty(0, np.int64)
        bad = k
        j = i + 2
        while j < k or bad - good > 1:
            if j >= k or j >= bad:
                j = (good + bad) // 2
                if j <= good:
                    break
            rj = path[j] // cols
            cj = path[j] - rj * cols
            d = heuristic(ri, ci, rj, cj, hmode)
            if prefix[j] - prefix[i] <= d + 1e-9 * (1.0 + d):
                ok = True
                got_own = True
                got = cells
            else:
                checks += 1
                need = (abs(rj - ri) + 1) * (abs(cj - ci) + 1)
                if need > reach.shape[0]:
                    reach = np.empty(2 * need, np.bool_)
                got = _shortest_cells(blocked, ri, ci, rj, cj, connectivity, corner_cutting,
                                      reach)
                ok = got.shape[0] > 0
                got_own = False
            if ok:
                good = j
                own = got_own
                cells = got
            else:
                bad = j
            if bad == k and j < k - 1:
                j = min(k - 1, i + 2 * (j - i))  # still doubling
            else:
                j = k  # bisect from here on
        if own:
            cells = path[i:good + 1]
        else:
            shortcuts += 1
        out = _room_for(out, n, cells.shape[0])
        put(out, n, cells[1:])
        n += cells.shape[0] - 1
        # A shortest grid path is never dearer than the stretch of path it replaces.
        for q in range(1, cells.shape[0]):
            cost += _step_cost(cells[q - 1], cells[q], cols)
        i = good
    return out[:n].copy(), cost, checks, shortcuts


# -- the upper levels -----------------------------------------------------------------------
#
# Level l >= 2 (the paper's multi-level HPA*) groups GROUP x GROUP clusters of level l - 1
# into one, of side ``cluster_size * GROUP ** (l - 1)`` cells. Its nodes are the nodes of
# level l - 1 on its borders: the ends of the inter edges (``_links``) that join two of its
# clusters; its intra edges are the shortest distances between them in the graph of level
# l - 1 restricted to the cluster, and its inter edges are those inter edges. A path between
# two of its clusters crosses their border at such an edge, so every distance between nodes
# of level l equals the one in the graph below: the upper levels make the search cheaper and
# the paths no longer.


@nb.njit(cache=True, inline="always")
def _owner(cell, cols, side, n_c):
    """The cluster, of side ``side`` cells and ``n_c`` to a row, of flat ``cell``."""
    r = cell // cols
    return (r // side) * n_c + (cell - r * cols) // side


@nb.njit(cache=True)
def _owners(cells, cols, side, n_c):
    out = np.empty(cells.shape[0], np.int64)
    for i in range(cells.shape[0]):
        out[i] = _owner(cells[i], cols, side, n_c)
    return out


@nb.njit(cache=True)
def _restricted(indptr, indices, weights, owner, k, seeds, seed_d, g, parent, max_exp):
    """Dijkstra on a lower level's graph, on its nodes of ``owner == k`` only, from the
    ``seeds`` at distances ``seed_d``. ``g`` (inf) and ``parent`` are written in place (a
    seed's parent is -1); returns ``(code, touched ids, expansions)``, so that the caller
    can reset the entries it reads."""
    heap = heap_new(64)
    touched = np.empty(16, np.int64)
    nt = 0
    size = 0
    for i in range(seeds.shape[0]):
        u = seeds[i]
        if seed_d[i] < g[u]:
            if g[u] == np.inf:
                touched = _room_for(touched, nt, 1)
                touched[nt] = u
                nt += 1
            g[u] = seed_d[i]
            parent[u] = -1
            heap = heap_room(heap, size)
            size = heap_push(heap, size, seed_d[i], seed_d[i], u)
    expansions = 0
    code = SOLVED_CODE
    while size > 0:
        u, gu, size = heap_pop(heap, size)
        if gu > g[u]:
            continue  # stale
        if max_exp >= 0 and expansions >= max_exp:
            code = BUDGET_CODE
            break
        expansions += 1
        for q in range(indptr[u], indptr[u + 1]):
            v = indices[q]
            if owner[v] != k:
                continue
            gv = gu + weights[q]
            if gv < g[v]:
                if g[v] == np.inf:
                    touched = _room_for(touched, nt, 1)
                    touched[nt] = v
                    nt += 1
                g[v] = gv
                parent[v] = u
                heap = heap_room(heap, size)
                size = heap_push(heap, size, gv, gv, v)
    return code, touched[:nt], expansions


@nb.njit(cache=True)
def _level_distances(indptr, indices, weights, owner, lower_cells, clusters, ids, nptr):
    """:func:`_cluster_distances` one level up: per cluster ``clusters[i]``, the distances
    between its nodes (lower ids ``ids[nptr[i]:nptr[i + 1]]``) in the lower graph restricted
    to the cluster, and the paths behind them as flat cells of lower nodes, in the same
    layout (int32, a header of pair offsets per cluster). Also returns the nodes
    expanded."""
    n = indptr.shape[0] - 1
    g = np.full(n, np.inf)
    parent = np.full(n, -1, np.int64)
    dptr, dist = _distance_blocks(nptr)
    pptr = np.zeros(clusters.shape[0] + 1, np.int64)
    paths = np.empty(1024, np.int32)
    used = 0
    work = 0
    one = np.zeros(1, np.float64)
    for i in range(clusters.shape[0]):
        lo = nptr[i]
        m = nptr[i + 1] - lo
        paths, head, n_pairs = _open_block(paths, used, m)
        used = head + n_pairs + 1
        base = dptr[i]
        for a in range(m):
            dist[base + a * m + a] = 0.0
        p = 0
        for a in range(m - 1):
            _, touched, expanded = _restricted(indptr, indices, weights, owner, clusters[i],
                                               ids[lo + a:lo + a + 1], one, g, parent, _NONE)
            work += expanded
            for b in range(a + 1, m):
                d = g[ids[lo + b]]
                dist[base + a * m + b] = d
                dist[base + b * m + a] = d
                if d < np.inf:
                    chain = trace_parents(parent, ids[lo + b])
                    paths = _room_for(paths, used, chain.shape[0])
                    for j in range(chain.shape[0]):
                        paths[used + j] = lower_cells[chain[j]]
                    used += chain.shape[0]
                p += 1
                paths[head + p] = used - head - n_pairs - 1
            for j in range(touched.shape[0]):
                g[touched[j]] = np.inf
                parent[touched[j]] = -1
        pptr[i + 1] = used
    return dist, dptr, paths[:used].copy(), pptr, work


@nb.njit(cache=True)
def _lift(indptr, indices, weights, owner, k, seeds, seed_d, targets, others, other_d,
          max_exp):
    """Insert an end one level up: from its edges to the lower ``seeds`` (at ``seed_d``),
    Dijkstra in its cluster ``k`` of the lower graph. Returns ``(code, distances to the
    lower ids targets, distance to the other end through the lower ids others (at
    other_d), the one of others it goes through (-1: none), parents, expansions)``."""
    n = indptr.shape[0] - 1
    g = np.full(n, np.inf)
    parent = np.full(n, -1, np.int64)
    code, _, expanded = _restricted(indptr, indices, weights, owner, k, seeds, seed_d, g,
                                    parent, max_exp)
    out = np.full(targets.shape[0], np.inf)
    best = np.inf
    via = -1
    if code == SOLVED_CODE:
        for i in range(targets.shape[0]):
            out[i] = g[targets[i]]
        for i in range(others.shape[0]):
            d = g[others[i]] + other_d[i]
            if d < best:
                best = d
                via = others[i]
    return code, out, best, via, parent, expanded


@nb.njit(cache=True, inline="always")
def _node_id(cell, node_cells, nptr, k):
    """The id of the node at flat ``cell`` among the sorted nodes of cluster ``k``."""
    lo = nptr[k]
    return lo + np.searchsorted(node_cells[lo:nptr[k + 1]], cell)


@nb.njit(cache=True)
def _descend(ids, node_cells, nptr, paths, pptr, cols, side, n_c, lower_cells, lower_nptr,
             lower_side, lower_n_c, s_parent, t_parent, via):
    """An abstract path of one level (node ids ``ids``; ``n`` and ``n + 1`` are the start
    and the goal) as one of the level below (its ids; start and goal likewise): an intra
    edge becomes its stored path, an inter edge its lower step, an edge from the start or to
    the goal the chain of :func:`_lift`'s parents, the start-goal edge the chain to ``via``
    (or the lower level's own start-goal edge when ``via`` is -1)."""
    n = nptr[-1]
    n_low = lower_nptr[-1]
    out = np.empty(64, np.int64)
    out[0] = n_low
    used = 1
    for i in range(ids.shape[0] - 1):
        u = ids[i]
        v = ids[i + 1]
        if u == n and v == n + 1:
            if via >= 0:
                piece = trace_parents(s_parent, via)
            else:
                piece = np.empty(0, np.int64)
        elif u == n:
            cv = node_cells[v]
            piece = trace_parents(s_parent, _node_id(cv, lower_cells, lower_nptr,
                                                     _owner(cv, cols, lower_side, lower_n_c)))
        elif v == n + 1:
            cu = node_cells[u]
            piece = trace_parents(t_parent, _node_id(cu, lower_cells, lower_nptr,
                                                     _owner(cu, cols, lower_side,
                                                            lower_n_c)))[::-1][1:].copy()
        else:
            cu = node_cells[u]
            cv = node_cells[v]
            k = _owner(cu, cols, side, n_c)
            if _owner(cv, cols, side, n_c) != k:
                cells = np.empty(1, np.int64)
                cells[0] = cv
            else:
                stored = _stored_path(paths, pptr[k], nptr[k + 1] - nptr[k], u - nptr[k],
                                      v - nptr[k])
                cells = stored[1:].astype(np.int64)
            piece = np.empty(cells.shape[0], np.int64)
            for j in range(cells.shape[0]):
                piece[j] = _node_id(cells[j], lower_cells, lower_nptr,
                                    _owner(cells[j], cols, lower_side, lower_n_c))
        if v == n + 1:
            extra = 1
        else:
            extra = 0
        out = _room_for(out, used, piece.shape[0] + extra)
        put(out, used, piece)
        used += piece.shape[0]
        if extra:
            out[used] = n_low + 1
            used += 1
    return out[:used].copy()


def _splice(flat: np.ndarray, ptr: np.ndarray, ids: np.ndarray, pieces: np.ndarray,
            pptr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``flat`` (segments ``flat[ptr[i]:ptr[i + 1]]``) with the segments of the sorted ids
    ``ids`` replaced by ``pieces[pptr[j]:pptr[j + 1]]``; returns the new flat array and
    pointers."""
    parts = []
    prev = 0
    for j, i in enumerate(ids.tolist()):
        parts.append(flat[ptr[prev]:ptr[i]])
        parts.append(pieces[pptr[j]:pptr[j + 1]])
        prev = i + 1
    parts.append(flat[ptr[prev]:])
    lengths = np.diff(ptr)
    lengths[ids] = np.diff(pptr)
    out = np.zeros(len(ptr), np.int64)
    np.cumsum(lengths, out=out[1:])
    return np.concatenate(parts), out


# -- the planner ----------------------------------------------------------------------------


@register
class HPAStar(GridPlanner):
    """HPA*: A* on an abstract graph of cluster entrances, refined and smoothed.

    See the module docstring for the algorithm. The build runs the entrance scan and one
    in-cluster Dijkstra per abstract node (compiled), keeping the distances and the paths
    between the nodes of each cluster; a query runs two in-cluster Dijkstras (start and
    goal), the abstract A*, an in-cluster A* for the edges from the start and to the goal
    (the intra edges' paths are copied), and the smoothing.

    Parameters
    ----------
    grid : OccupancyGrid
        The map.
    cluster_size : int, default 10
        Side of the square clusters of level 1 in cells (>= 2); 10 is the paper's. Larger
        clusters make an abstract graph of fewer nodes (with more edges each), and paths
        that cross fewer borders, so drag less towards the entrances; the build's time and
        memory grow with them (each cluster keeps the paths between its nodes), and so does
        the start and goal insertion (a Dijkstra over a cluster each). On the long scenarios
        of the four 512 x 512 Moving AI maps (random clutter, a maze, rooms, a game map),
        measured side by side with two levels, smoothed, mean ratio to the optimum: clusters
        of 10: 1.0157 on random512-10-0, 1.0094 on 8room_000, 1.0005 on AR0011SR, 1.0 on the
        maze; of 32 (within 1 % on all four, so choose 32 on maps of this size): 1.0071,
        1.0, 1.0005, 1.0, with queries faster too (fewer, larger
        clusters: the abstract search, which is most of a query, closes fewer nodes), at
        builds of up to 2.5 s. 8room_000's walls lie on every 64th cell, so clusters of 32
        (and 16) line up with them, a luck of that map: clusters of 30 gave 1.0031 there
        (1.0082 on random512-10-0, 1.0005 on AR0011SR).
    levels : int, default 2
        Number of abstraction levels (>= 1); level l + 1 groups :data:`GROUP` x
        :data:`GROUP` clusters of level l (see the module docstring). The abstract
        distances, so the paths, are the same for every value; the search is not. On the
        maps above with clusters of 10 (and two transitions per long entrance), measured
        side by side before the landmarks: one level 2.8-13x faster
        than A* in the median, two levels 5.6-20x (builds up to 1.1 s and 33 MB kept),
        three levels 3.5-27x (slower than two on random512-10-0, builds up to 2 s).
    smooth : bool, default True
        Shortcut the refined path by shortest grid paths between its cells (see the module
        docstring).
    landmarks : int, default 8
        Landmarks of the top level's ALT heuristic (0: the grid distance alone). The paths
        are the same for every value (up to ties); a query makes 1.8-6.8 times fewer
        expansions with 8 on the long scenarios of the 512 x 512 Moving AI maps at
        clusters of 10, and answers 1.5-4 times faster. Each landmark costs one
        Dijkstra over the top level in the build and in the first query after an edit
        (about 5 ms at clusters of 10 on 512 x 512, two levels) and one float per
        top-level node.
    connectivity : {4, 8}, default 8
    corner_cutting : bool, default False
        The movement rule (:class:`~gridbridge.moves.MovementRule`) of every step, of the
        in-cluster distances and of the smoothing's shortcuts.

    Attributes
    ----------
    grid : OccupancyGrid
        The current map (a new grid after :meth:`update_cells`).
    rule : MovementRule
    cluster_size : int
    levels : int
    smooth : bool
    landmarks : int

    Notes
    -----
    ``query`` returns a :class:`~gridbridge.GridPlanResult`: ``cells`` is a chain of allowed
    steps from the start cell to the goal cell, ``cost`` its length (map units, never below
    A*'s), ``visited`` the cells of the abstract nodes the abstract search reached.
    ``stats.expansions`` counts abstract nodes closed (by the top level's search and the
    lifts of the start and the goal) plus cells closed by the in-cluster searches;
    ``stats.extra`` holds ``unsmoothed_cost`` (map units), ``abstract_expansions``,
    ``cell_expansions``, ``abstract_path`` (nodes on the level-1 abstract path, start and
    goal included), ``shortcut_checks`` (shortest-grid-path tests) and ``shortcuts``
    (smoothing). ``max_expansions`` bounds the start and goal insertion (with its lifts)
    and the abstract search; the refinement that follows is bounded by the clusters (at
    most ``cluster_size ** 2`` cells for each of the edges from the start and to the goal).
    ``build_stats`` has ``nodes`` and ``edges`` of the level-1 abstract graph and, in
    ``extra``, ``clusters``, ``entrances``, ``transitions`` (inter edges), ``intra_edges``,
    ``dropped_intra_edges``, ``cluster_searches``, ``cells_expanded``, ``path_cells`` (the
    stored in-cluster paths' cells), ``upper_levels`` (per level above the first: its
    ``clusters``, ``nodes``, ``intra_edges``, ``transitions``, ``dropped_intra_edges`` and
    ``nodes_expanded``), ``landmarks`` (those of the top level's heuristic; at most its
    number of nodes) and ``bytes`` (the arrays kept for queries, every level).
    ``last_update["upper_clusters"]`` lists, per level above the first, the clusters whose
    distances an edit recomputed.

    Examples
    --------
    >>> import numpy as np
    >>> from gridbridge import AStar, OccupancyGrid
    >>> grid = OccupancyGrid(np.zeros((12, 12), bool))
    >>> hpa = HPAStar(grid, cluster_size=4)
    >>> extra = hpa.build_stats.extra
    >>> extra["clusters"], extra["entrances"], extra["transitions"], hpa.build_stats.nodes
    (9, 20, 20, 40)
    >>> res = hpa.query((0.5, 0.5), (11.5, 11.5))
    >>> round(res.cost, 6), len(res.cells)
    (15.556349, 12)

    Two cells on the diagonal are blocked: only the cluster holding them is rebuilt, and
    the new path is as short as A*'s on the edited grid:

    >>> hpa.update_cells([(5, 5), (6, 6)], blocked=True)
    >>> hpa.last_update["clusters"]
    1
    >>> round(hpa.query((0.5, 0.5), (11.5, 11.5)).cost, 6)
    16.727922
    >>> round(AStar(hpa.grid).query((0.5, 0.5), (11.5, 11.5)).cost, 6)
    16.727922
    """

    name: ClassVar[str] = "hpa_star"
    optimal: ClassVar[bool] = False
    any_angle: ClassVar[bool] = False
    incremental: ClassVar[bool] = False
    # The abstract search breaks ties its own way in each direction and the smoothing
    # walks from the start, so query(t, s) may be a little longer or shorter.
    symmetric: ClassVar[bool] = False

    def __init__(self, grid: OccupancyGrid, *, cluster_size: int = 10, levels: int = 2,
                 smooth: bool = True, landmarks: int = LANDMARKS, connectivity: int = 8,
                 corner_cutting: bool = False) -> None:
        self._size = check_int("cluster_size", cluster_size, minimum=2,
                               fix="give the side of a cluster in cells (default 10)")
        self._n_levels = check_int("levels", levels, minimum=1,
                                   fix="give the number of abstraction levels (default 2)")
        self._smooth = check_flag("smooth", smooth)
        self._n_landmarks = check_int("landmarks", landmarks, minimum=0,
                                      fix="give how many landmarks the abstract search "
                                          "uses (default 8; 0 for none)")
        super().__init__(grid, connectivity=connectivity, corner_cutting=corner_cutting)
        self.build_stats = BuildStats(self.build_stats.time_s, len(self._node_cells),
                                      len(self._csr[1]) // 2, self.build_stats.extra)

    def __repr__(self) -> str:
        return (super().__repr__()[:-1] + f", cluster_size={self._size}, "
                f"levels={self._n_levels}, smooth={self._smooth}, "
                f"landmarks={self._n_landmarks})")

    @property
    def cluster_size(self) -> int:
        """Side of the clusters in cells."""
        return self._size

    @property
    def levels(self) -> int:
        """Number of abstraction levels."""
        return self._n_levels

    @property
    def smooth(self) -> bool:
        """Whether refined paths are smoothed."""
        return self._smooth

    @property
    def landmarks(self) -> int:
        """Number of landmarks of the abstract search's heuristic."""
        return self._n_landmarks

    # -- the build ---------------------------------------------------------------------------
    #
    # What the build keeps, all flat arrays with pointers so that an edit can splice in the
    # pieces it recomputes: per group of inter edges its links and entrances
    # (``_links[_lptr[g]:_lptr[g + 1]]``, ``_runs`` / ``_rptr``); per cluster its move
    # table (``_table`` / ``_table_start``), its nodes (``_node_cells`` / ``_nptr``, sorted
    # within the cluster) and its m x m distance table (``_dist`` / ``_dptr``); and the
    # abstract graph assembled from them (``_csr``).

    def _build(self) -> None:
        self._blocked = np.array(self.grid.blocked, dtype=bool, copy=True)
        self._drs, self._dcs, self._costs = self.rule.arrays()
        rows, cols = self._blocked.shape
        size = self._size
        n_r, n_c, n_v, n_h, n_k = _layout(rows, cols, size)
        self._n_clusters = n_r * n_c
        self._links, self._lptr, self._runs, self._rptr = _group_links(
            self._blocked, size, np.arange(n_v + n_h + n_k, dtype=np.int64),
            self.rule.connectivity == 8, self.rule.corner_cutting)
        clusters = np.arange(self._n_clusters, dtype=np.int64)
        # Every cluster's own move table, stored once: the in-cluster searches of the build,
        # of the start and goal insertion and of the refinement all read it.
        heights = np.minimum(size, rows - size * (clusters // max(n_c, 1)))
        widths = np.minimum(size, cols - size * (clusters % max(n_c, 1)))
        self._table_start = np.zeros(self._n_clusters + 1, np.int64)
        np.cumsum(heights * widths, out=self._table_start[1:])
        self._table = np.zeros(self._table_start[-1], np.uint8)
        _cluster_masks(self._blocked, size, clusters, self._table, self._table_start,
                       self._drs, self._dcs, self.rule.corner_cutting)
        self._node_cells, self._nptr = _cluster_nodes(self._blocked.shape, size, clusters,
                                                      self._links, self._lptr)
        self._dist, self._dptr, self._paths, self._pptr, work = _cluster_distances(
            self._blocked.shape, size, self._table, self._table_start, clusters,
            self._node_cells, self._nptr, self._drs, self._dcs, self._costs)
        self._assemble()
        m = np.diff(self._nptr)
        self._build_counts = {"cluster_searches": int(np.maximum(m - 1, 0).sum()),
                              "cells_expanded": int(work)}
        #: The levels above the first, lowest first (see :meth:`_level`).
        self._up: list[dict[str, Any]] = []
        for _ in range(1, self._n_levels):
            self._up.append(self._level(len(self._up) + 2, None, None))
        self._lm = self._landmarks()
        self.last_update: dict[str, Any] = {}

    def _top(self) -> tuple[tuple, np.ndarray, np.ndarray, np.ndarray]:
        """The top level's CSR arrays, node rows, node columns and node cells."""
        if self._up:
            top = self._up[-1]
            return top["csr"], top["node_r"], top["node_c"], top["node_cells"]
        return self._csr, self._node_r, self._node_c, self._node_cells

    def _landmarks(self) -> np.ndarray:
        """Distances from ``landmarks`` nodes of the top level to all of its nodes (shape
        (nodes, landmarks), inf where unreached), for the ALT bound of the abstract search
        (Goldberg and Harrelson, SODA 2005).

        The abstract graph is undirected and the start and goal edges create no shortcut
        between its nodes (they are in-cluster distances, which the intra edges already
        bound), so for a landmark ``L`` and any node ``v``, ``|d(L, goal) - d(L, v)|`` is at
        most ``d(v, goal)``: a consistent lower bound, and the search's heuristic is the
        larger of it and the grid distance. The octile distance alone is loose where the
        abstract path drags along entrances (every edge costs more than its ends' grid
        distance): on the long scenarios of random512-10-0 at clusters of 10 a query made
        1.8 times fewer expansions with 8 landmarks, in the maze 6.8 times. Landmarks are
        picked farthest first: each the node farthest (in the graph) from those picked
        before, the first the farthest from node 0. One Dijkstra over the top level each,
        at build time and, after an edit, at the next query (so that a batch of edits pays
        once).
        """
        csr, node_r, node_c, _ = self._top()
        n = len(node_r)
        lm = np.full((n, min(self._n_landmarks, n)), np.inf)
        none, seed_w = np.empty((n, 0)), np.zeros(1)

        def distances(source: int) -> np.ndarray:
            g = _abstract_search(*csr, node_r, node_c, np.array([source], np.int64), seed_w,
                                 _NO_IDS, _NO_W, np.inf, _NONE, _NONE, _H_ZERO, none,
                                 _NONE)[1]
            return g[:n]

        if lm.shape[1] == 0:
            return lm
        # The reached node farthest from node 0 first, then each time the one farthest
        # from the landmarks so far (nodes no landmark reaches are skipped).
        near = distances(0)
        for j in range(lm.shape[1]):
            at = int(np.argmax(np.where(np.isfinite(near), near, -1.0)))
            lm[:, j] = distances(at)
            near = lm[:, j] if j == 0 else np.minimum(near, lm[:, j])
        return lm

    def _assemble(self) -> None:
        """The abstract graph's CSR arrays from the per-cluster and per-group pieces."""
        cols = self._blocked.shape[1]
        src, dst, w, n_intra, dropped = _assemble(self._node_cells, self._nptr, self._dist,
                                                  self._dptr, self._links, cols)
        #: The abstract graph as CSR arrays (indptr, indices, weights in cells).
        self._csr = csr_from_edges(len(self._node_cells), src, dst, w)
        self._n_intra = int(n_intra)
        self._n_inter = len(src) - int(n_intra)
        self._dropped = int(dropped)
        # The nodes' rows and columns, so that the search's heuristic divides nothing.
        self._node_r, self._node_c = np.divmod(self._node_cells, max(cols, 1))

    def _lower(self, level: int) -> dict[str, Any]:
        """The arrays of level ``level`` (1 is the first) that the level above reads."""
        if level >= 2:
            return self._up[level - 2]
        return {"side": self._size, "n_c": -(-self._blocked.shape[1] // self._size),
                "node_cells": self._node_cells, "nptr": self._nptr, "csr": self._csr}

    def _level(self, level: int, old: dict[str, Any] | None,
               redo: np.ndarray | None) -> dict[str, Any]:
        """The arrays of level ``level`` >= 2 from the level below: all of them, or, with
        ``old`` (the level before an edit), its nodes and graph anew and the distances of
        the clusters ``redo`` (sorted ids) only."""
        rows, cols = self._blocked.shape
        side = self._size * GROUP ** (level - 1)
        n_c = -(-cols // side)
        n_clusters = -(-rows // side) * n_c
        links = self._links
        cross = links[_owners(links[:, 0], cols, side, n_c)
                      != _owners(links[:, 1], cols, side, n_c)]
        cells = np.unique(cross.reshape(-1))
        own = _owners(cells, cols, side, n_c)
        order = np.lexsort((cells, own))
        node_cells = cells[order]
        nptr = np.zeros(n_clusters + 1, np.int64)
        np.cumsum(np.bincount(own, minlength=n_clusters), out=nptr[1:])
        lower = self._lower(level - 1)
        lower_cells = lower["node_cells"]
        ranked = np.argsort(lower_cells)
        ids = ranked[np.searchsorted(lower_cells[ranked], node_cells)].astype(np.int64)
        owner = _owners(lower_cells, cols, side, n_c)
        if old is None:
            clusters = np.arange(n_clusters, dtype=np.int64)
            sub, sub_ptr = ids, nptr
        else:
            clusters = redo
            counts = np.diff(nptr)[clusters]
            sub = np.concatenate([ids[nptr[k]:nptr[k + 1]] for k in clusters.tolist()]
                                 + [np.empty(0, np.int64)])
            sub_ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        dist, dptr, paths, pptr, work = _level_distances(*lower["csr"], owner, lower_cells,
                                                         clusters, sub, sub_ptr)
        if old is not None:
            dist, dptr = _splice(old["dist"], old["dptr"], clusters, dist, dptr)
            paths, pptr = _splice(old["paths"], old["pptr"], clusters, paths, pptr)
        src, dst, w, n_intra, dropped = _assemble(node_cells, nptr, dist, dptr, cross, cols)
        node_r, node_c = np.divmod(node_cells, max(cols, 1))
        return {"side": side, "n_c": n_c, "node_cells": node_cells, "nptr": nptr,
                "owner": owner, "ids": ids, "dist": dist, "dptr": dptr, "paths": paths,
                "pptr": pptr,
                "csr": csr_from_edges(len(node_cells), src, dst, w), "node_r": node_r,
                "node_c": node_c, "n_intra": int(n_intra), "n_inter": len(cross),
                "dropped": int(dropped), "work": int(work), "redone": len(clusters)}

    def _build_extra(self) -> dict[str, Any]:
        kept = (self._csr, self._node_cells, self._nptr, self._dist, self._dptr, self._paths,
                self._pptr, self._node_r, self._node_c,
                self._table, self._table_start, self._links, self._lptr, self._runs,
                self._rptr, self._blocked)
        n_pairs = np.diff(self._nptr) * (np.diff(self._nptr) - 1) // 2
        path_cells = len(self._paths) - int(n_pairs.sum()) - self._n_clusters
        size = sum(a.nbytes for a in kept[0]) + sum(a.nbytes for a in kept[1:]) + \
            self._lm.nbytes
        upper = []
        for up in self._up:
            size += sum(a.nbytes for a in up["csr"]) + sum(
                up[key].nbytes for key in ("node_cells", "nptr", "owner", "dist", "dptr",
                                           "paths", "pptr", "node_r", "node_c"))
            upper.append({"clusters": len(up["nptr"]) - 1, "nodes": len(up["node_cells"]),
                          "intra_edges": up["n_intra"], "transitions": up["n_inter"],
                          "dropped_intra_edges": up["dropped"], "nodes_expanded": up["work"]})
        return {"clusters": int(self._n_clusters), "entrances": len(self._runs),
                "transitions": self._n_inter, "intra_edges": self._n_intra,
                "dropped_intra_edges": self._dropped, **self._build_counts,
                "landmarks": int(self._lm.shape[1]),
                "path_cells": path_cells, "upper_levels": upper, "bytes": int(size)}

    # -- map edits ---------------------------------------------------------------------------

    def update_cells(self, cells: Any, blocked: bool) -> None:
        """Block or free cells ``(row, col)`` and rebuild the clusters they touch.

        The entrances of every border and corner next to an edited cell's cluster are
        scanned again, and the in-cluster distances are recomputed for the edited clusters
        and for their neighbours whose transitions changed; every other cluster keeps its
        tables. The abstract graph's arrays are then re-assembled (linear in their size, no
        search); the landmark distances are left to the next query (one Dijkstra over the
        top level per landmark, so a batch of edits pays them once). Afterwards the planner
        answers exactly as one freshly built on the edited map. ``grid`` becomes the
        edited grid; ``last_update`` says how many clusters and groups of inter edges were
        redone, and the time it took (the landmarks not included).

        Parameters
        ----------
        cells : array_like of int, shape (N, 2) or (2,)
            ``(row, col)`` of the cells.
        blocked : bool
            True blocks them, False frees them.

        Raises
        ------
        InvalidQueryError
            For a cell outside the grid or not an integer pair.
        InvalidOptionError
            When ``blocked`` is not a bool.
        """
        t0 = time.perf_counter()
        flag = check_flag("blocked", blocked)
        rc = self.grid.check_cells(cells, "cells")
        changed = rc[self._blocked[rc[:, 0], rc[:, 1]] != flag]
        if len(changed) == 0:
            self.last_update = {"clusters": 0, "groups": 0,
                                "upper_clusters": [0] * len(self._up),
                                "time_s": time.perf_counter() - t0}
            return
        self._blocked[changed[:, 0], changed[:, 1]] = flag
        self.grid = OccupancyGrid(self._blocked, resolution=self.grid.resolution,
                                  origin=self.grid.origin)
        rows, cols = self._blocked.shape
        size = self._size
        n_r, n_c, n_v, n_h, _ = _layout(rows, cols, size)
        edited = np.unique((changed[:, 0] // size) * n_c + changed[:, 1] // size)
        _cluster_masks(self._blocked, size, edited, self._table, self._table_start,
                       self._drs, self._dcs, self.rule.corner_cutting)
        # A cell's edit reaches the entrances of its cluster's borders and corners only.
        groups = np.unique(np.concatenate([_cluster_groups(k, n_r, n_c, n_v, n_h)
                                           for k in edited]))
        links, lptr, runs, rptr = _group_links(self._blocked, size, groups,
                                               self.rule.connectivity == 8,
                                               self.rule.corner_cutting)
        self._links, self._lptr = _splice(self._links, self._lptr, groups, links, lptr)
        self._runs, self._rptr = _splice(self._runs, self._rptr, groups, runs, rptr)
        # ... and those reach the nodes of the clusters around it.
        ci, cj = edited // n_c, edited % n_c
        near = {int(a * n_c + b) for i0, j0 in zip(ci, cj) for a in range(i0 - 1, i0 + 2)
                for b in range(j0 - 1, j0 + 2) if 0 <= a < n_r and 0 <= b < n_c}
        around = np.array(sorted(near), np.int64)
        nodes, nptr = _cluster_nodes(self._blocked.shape, size, around, self._links,
                                     self._lptr)
        own = set(edited.tolist())
        redo = [i for i, k in enumerate(around.tolist()) if k in own or not np.array_equal(
            nodes[nptr[i]:nptr[i + 1]], self._node_cells[self._nptr[k]:self._nptr[k + 1]])]
        pick = np.array(redo, np.int64)
        counts = np.diff(nptr)[pick] if len(pick) else np.empty(0, np.int64)
        rnodes = np.concatenate([nodes[nptr[i]:nptr[i + 1]] for i in redo]) if redo else \
            np.empty(0, np.int64)
        rptr_n = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        clusters = around[pick] if len(pick) else np.empty(0, np.int64)
        dist, dptr, paths, pptr, _ = _cluster_distances(
            self._blocked.shape, size, self._table, self._table_start, clusters, rnodes,
            rptr_n, self._drs, self._dcs, self._costs)
        self._node_cells, self._nptr = _splice(self._node_cells, self._nptr, clusters, rnodes,
                                               rptr_n)
        self._dist, self._dptr = _splice(self._dist, self._dptr, clusters, dist, dptr)
        self._paths, self._pptr = _splice(self._paths, self._pptr, clusters, paths, pptr)
        self._assemble()
        # Level l's graph inside a cluster changes only where a cluster or an inter edge below
        # did, all in ``around``: only the clusters of level l holding one of those redo
        # their distances (the nodes and the graph are re-assembled, linear, no search).
        redone = []
        for i, old in enumerate(self._up):
            per = old["side"] // self._size  # clusters of level 1 along its side
            k_up = np.unique(around // n_c // per * old["n_c"] + around % n_c // per)
            self._up[i] = self._level(i + 2, old, k_up)
            redone.append(len(k_up))
        self._lm = None  # stale: the next query recomputes it
        self.last_update = {"clusters": len(redo), "groups": len(groups),
                            "upper_clusters": redone, "time_s": time.perf_counter() - t0}

    # -- for drawing -------------------------------------------------------------------------

    def cluster_bounds(self) -> np.ndarray:
        """Int array (K, 4): ``(row0, col0, row1, col1)`` of each cluster, ends exclusive,
        in cluster order (row-major)."""
        rows, cols = self._blocked.shape
        n_r, n_c = -(-rows // self._size), -(-cols // self._size)
        ci, cj = np.divmod(np.arange(n_r * n_c), max(n_c, 1))
        r0, c0 = ci * self._size, cj * self._size
        return np.column_stack([r0, c0, np.minimum(r0 + self._size, rows),
                                np.minimum(c0 + self._size, cols)]).astype(np.int64)

    def entrances(self) -> np.ndarray:
        """Int array (E, 2, 2, 2): per entrance, ``[side][first, last]`` cells
        ``(row, col)``: the run of free cells along a border on each of its two sides (a
        diagonal step across a corner is an entrance of one cell)."""
        cols = self._blocked.shape[1]
        if cols == 0 or len(self._runs) == 0:
            return np.empty((0, 2, 2, 2), np.int64)
        return flat_to_cells(self._runs.reshape(-1), cols).reshape(-1, 2, 2, 2)

    def abstract_graph(self) -> nx.Graph:
        """The abstract graph as a frozen networkx graph: node ``i`` has ``"cell"`` (row,
        col), ``"pos"`` (the cell centre in world coordinates) and ``"cluster"``; edges have
        ``"weight"`` (the in-cluster path cost or the step cost, in map units, not the
        Euclidean length) and ``"kind"`` (``"intra"`` or ``"inter"``)."""
        cols = self._blocked.shape[1]
        graph = nx.Graph()
        n = len(self._node_cells)
        cells = flat_to_cells(self._node_cells, cols) if cols else _NO_CELLS
        pos = self.grid.cell_to_world(cells) if n else np.empty((0, 2))
        owner = np.repeat(np.arange(self._n_clusters), np.diff(self._nptr))
        for i in range(n):
            graph.add_node(i, cell=(int(cells[i, 0]), int(cells[i, 1])),
                           pos=(float(pos[i, 0]), float(pos[i, 1])), cluster=int(owner[i]))
        indptr, indices, weights = self._csr
        src = np.repeat(np.arange(n), np.diff(indptr))
        once = src < indices
        res = self.grid.resolution
        for u, v, w in zip(src[once].tolist(), indices[once].tolist(),
                           weights[once].tolist(), strict=True):
            graph.add_edge(u, v, weight=w * res,
                           kind="intra" if owner[u] == owner[v] else "inter")
        return nx.freeze(graph)

    # -- the query ---------------------------------------------------------------------------

    @staticmethod
    def _lower_ids(up: dict[str, Any], k: int) -> np.ndarray:
        """The lower-level ids of the nodes of cluster ``k`` of level ``up``."""
        return up["ids"][up["nptr"][k]:up["nptr"][k + 1]]

    def _plan_cells(self, start: tuple[int, int], goal: tuple[int, int],
                    max_expansions: int) -> CellPlan:
        cols = self._blocked.shape[1]
        s = start[0] * cols + start[1]
        t = goal[0] * cols + goal[1]
        if s == t:
            return CellPlan(Status.SOLVED, np.array([start], np.int64), 0.0, 0, 0,
                            np.array([start], np.int64),
                            {"unsmoothed_cost": 0.0, "abstract_expansions": 0,
                             "cell_expansions": 0, "abstract_path": 2, "shortcut_checks": 0,
                             "shortcuts": 0})
        size, n_c = self._size, -(-cols // self._size)
        ks = s // cols // size * n_c + (s % cols) // size
        kt = t // cols // size * n_c + (t % cols) // size
        budget = max_expansions
        work = 0
        ends = []
        for cell, other, k in ((s, t, ks), (t, s, kt)):
            code, d_nodes, d_other, exp = _attach(
                self._blocked.shape, size, self._table, self._table_start, cell, other,
                self._node_cells[self._nptr[k]:self._nptr[k + 1]], self._drs, self._dcs,
                self._costs, budget)
            work += int(exp)
            if code == BUDGET_CODE:
                return CellPlan(Status.BUDGET_EXHAUSTED, _NO_CELLS, math.inf, work, 0)
            if budget >= 0:
                budget -= int(exp)
                if budget <= 0:
                    return CellPlan(Status.BUDGET_EXHAUSTED, _NO_CELLS, math.inf, work, 0)
            ends.append((d_nodes, d_other, k))
        (d_s, direct, _), (d_t, _, _) = ends
        ok_s, ok_t = np.isfinite(d_s), np.isfinite(d_t)
        s_ids = np.arange(self._nptr[ks], self._nptr[ks + 1])[ok_s]
        t_ids = np.arange(self._nptr[kt], self._nptr[kt + 1])[ok_t]
        s_w, t_w = d_s[ok_s], d_t[ok_t]
        # Up the levels: each end's distances to the nodes of its cluster one level up,
        # from its distances to the nodes below (a Dijkstra in that cluster of the graph
        # below), and the start-goal distance inside the cluster when both share it.
        lifts = []
        a_exp = 0
        for i, up in enumerate(self._up):
            lower_csr = self._lower(i + 1)["csr"]
            side, n_c2, nptr = up["side"], up["n_c"], up["nptr"]
            kup_s, kup_t = _owner(s, cols, side, n_c2), _owner(t, cols, side, n_c2)
            got = []
            for k, ids, w, others, other_w in ((kup_s, s_ids, s_w, t_ids, t_w),
                                               (kup_t, t_ids, t_w, _NO_IDS, _NO_W)):
                if k != kup_t:
                    others, other_w = _NO_IDS, _NO_W
                targets = self._lower_ids(up, k)
                code, d, best, via, parent, exp = _lift(
                    *lower_csr, up["owner"], k, ids, w, targets, others, other_w,
                    budget)
                a_exp += int(exp)
                if code == BUDGET_CODE or (budget >= 0 and budget - int(exp) <= 0):
                    return CellPlan(Status.BUDGET_EXHAUSTED, _NO_CELLS, math.inf,
                                    work + a_exp, 0)
                if budget >= 0:
                    budget -= int(exp)
                got.append((d, best, via, parent, k))
            (d_s, best, via, s_parent, kup_s), (d_t, _, _, t_parent, kup_t) = got
            if not best < direct:
                via = -1
            direct = min(direct, best)
            ok_s, ok_t = np.isfinite(d_s), np.isfinite(d_t)
            s_ids = np.arange(nptr[kup_s], nptr[kup_s + 1])[ok_s]
            t_ids = np.arange(nptr[kup_t], nptr[kup_t + 1])[ok_t]
            s_w, t_w = d_s[ok_s], d_t[ok_t]
            lifts.append((s_parent, t_parent, via))
        csr, node_r, node_c, top_cells = self._top()
        n = len(node_r)
        if self._lm is None:
            self._lm = self._landmarks()
        code, g, parent, order, top_exp, a_gen = _abstract_search(
            *csr, node_r, node_c, s_ids, s_w, t_ids, t_w, direct, goal[0], goal[1],
            self.rule.heuristic_code, self._lm, budget)
        a_exp += int(top_exp)
        closed = order[:top_exp]
        visited = flat_to_cells(top_cells[closed[closed < n]], cols)
        counters = {"abstract_expansions": a_exp}
        if code != SOLVED_CODE:
            status = Status.BUDGET_EXHAUSTED if code == BUDGET_CODE else Status.NO_PATH
            return CellPlan(status, _NO_CELLS, math.inf, work + a_exp, int(a_gen),
                            visited, {**counters, "cell_expansions": work})
        ids = trace_parents(parent, n + 1)
        unsmoothed = float(g[n + 1])
        # ... and down again: each level's path becomes one of the level below.
        for i in range(len(self._up) - 1, -1, -1):
            up, low = self._up[i], self._lower(i + 1)
            s_parent, t_parent, via = lifts[i]
            ids = _descend(ids, up["node_cells"], up["nptr"], up["paths"], up["pptr"], cols,
                           up["side"], up["n_c"], low["node_cells"], low["nptr"], low["side"],
                           low["n_c"], s_parent, t_parent, via)
        n = len(self._node_cells)
        waypoints = np.where(ids == n, s, t)
        inner = ids < n
        waypoints[inner] = self._node_cells[ids[inner]]
        cells, r_exp = _refine(self._blocked.shape, size, self._table, self._table_start,
                               ids, waypoints, self._nptr, self._paths, self._pptr, self._drs,
                               self._dcs, self._costs, self.rule.heuristic_code)
        work += int(r_exp)
        cost, checks, shortcuts = unsmoothed, 0, 0
        if self._smooth and len(cells) > 2:
            cells, cost, checks, shortcuts = _smooth(self._blocked, cells,
                                                     self.rule.connectivity,
                                                     self.rule.corner_cutting)
        counters.update(unsmoothed_cost=unsmoothed * self.grid.resolution,
                        cell_expansions=work, abstract_path=len(ids),
                        shortcut_checks=int(checks), shortcuts=int(shortcuts))
        return CellPlan(Status.SOLVED, flat_to_cells(cells, cols), float(cost),
                        work + a_exp, int(a_gen), visited, counters)
