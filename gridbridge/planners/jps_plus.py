"""JPS+: jump point search over precomputed jump distances, with optional goal bounding.

JPS+ (Harabor & Grastien, ICAPS'14; Rabin, Game AI Pro 2, 2015) moves the scanning of
:class:`~gridbridge.JPS` into the build. For every free cell and each of the 8 directions
the build stores one signed number, the *jump distance*:

* ``+d``: a jump from the cell in that direction stops at a jump point ``d`` steps away;
* ``-d`` (or ``0``): there is no jump point that way, and the wall is ``d`` steps away.

A straight jump point is a cell with a forced neighbour when entered in that direction,
and a diagonal jump stops at the first cell from which one of the two straight jumps along
the diagonal's parts reaches a straight jump point: the no-corner-cutting rules of
:mod:`gridbridge.planners.jps`, evaluated on the same move table. Each direction's table is
one raster pass in which a cell's entry follows from its neighbour's, so the build costs a
few operations per cell and direction. A query expands a node by reading its row of the
table (16 bytes, copied next to the node's search state so that both come in one cache
line) and the move table's bits of the node and of the cell behind it (for the
forced neighbours), never scanning the grid; the records of all its jump points are
prefetched (:func:`polyplan.kernels.memory.prefetch`) before the first is read.

The goal is not a jump point, so a query tests it at each jump (the *target in range*
rule): a straight jump reaches the goal when it lies on the ray no farther than the jump
distance (or the wall); a diagonal jump whose quadrant holds the goal, and whose reach
covers ``m = min(|d_row|, |d_col|)`` steps, stops after ``m`` steps in the goal's row or
column, from where a straight jump can reach it. The paths found are JPS's: optimal,
through the same kind of jump points, with every step between them in ``cells``.

Goal bounding (Rabin & Sturtevant, AAAI'16) stores, per cell ``u`` and first move ``k``,
the bounding box of the cells that optimal paths from ``u`` starting with ``k`` reach. A
query skips a jump from ``u`` in direction ``k`` whenever the goal lies outside that box.
The boxes come from one search per free cell, a *canonical Dijkstra* (Sturtevant & Rabin,
IJCAI'16): a flood from ``u`` that follows exactly the moves the query follows (the same
jump-distance table and successor rule) and stops a scan at the first cell known to be
cheaper. Ties are where care is needed: a cell reached at equal cost through different
first moves keeps all of them, and a jump point reached at equal cost from several
directions goes on in all of their successor directions. Every optimal path the query can
follow from ``u`` is then inside the box of its first move, whichever tie the query's heap
breaks, so the pruning is sound; keeping only the first label found, as a plain Dijkstra
tree would, gives wrong lengths on some random grids. The build is O(n^2) in the free
cells ``n`` (about a second on a 64 x 64 map, half a minute on the 256 x 256 street map of
the Moving AI set), so it is refused above ``max_bounding_cells`` free cells (default
65,536, a full 256 x 256 map) unless that limit is raised.

The tables are a snapshot of the map: an edited grid needs a new planner.
"""

from __future__ import annotations

import functools
import time
from typing import Any, ClassVar

import numba as nb
import numpy as np

from gridbridge.grid import OccupancyGrid
from gridbridge.moves import SQRT2, octile, unravel_cells
from gridbridge.planners.base import GROW_CODE, CellPlan, GridPlanner, ScratchPool, register
from gridbridge.planners.jps import COL_PART, DIRECTION_OF, ROW_PART
from polyplan.core import (
    BUDGET_CODE,
    NO_PATH_CODE,
    SOLVED_CODE,
    check_flag,
    check_int,
    option_error,
)
from polyplan.kernels.heap import heap_new, heap_pop, heap_push, heap_room
from polyplan.kernels.memory import prefetch

__all__ = ["JPSPlus", "DEFAULT_MAX_BOUNDING_CELLS"]

#: Free cells above which ``goal_bounding=True`` is refused unless ``max_bounding_cells``
#: is raised: a full 256 x 256 map (one canonical Dijkstra per free cell, O(n^2) in all).
DEFAULT_MAX_BOUNDING_CELLS = 256 * 256

# Costs are sums of 1s and sqrt(2)s in different orders along different paths; distinct
# optimal costs on any grid these tables fit differ by far more than this.
_EPS = 1e-9
#: The incoming "direction" of the start node: every allowed move is a successor.
_START = 8


@nb.njit(cache=True, inline="always")
def _has(bits, k):
    return (bits >> k) & 1


@nb.njit(cache=True)
def successors(masks, offsets, drs, dcs, u, came):
    """The directions (a bit mask) a node ``u`` entered moving in direction ``came`` goes
    on in: JPS's natural and forced neighbours, read off the move table; every allowed
    move from the start (``came == 8``)."""
    bits = masks[u]
    if came == _START:
        return bits
    if came >= 4:
        return bits & ((1 << came) | (1 << ROW_PART[came]) | (1 << COL_PART[came]))
    behind = masks[u - offsets[came]]
    out = bits & (1 << came)
    for side in ((came + 1) & 3, (came + 3) & 3):
        if _has(bits, side) and not _has(behind, side):
            out |= 1 << side
            diag = DIRECTION_OF[(drs[came] + drs[side] + 1) * 3 + (dcs[came] + dcs[side] + 1)]
            out |= bits & (1 << diag)
    return out


@nb.njit(cache=True)
def fill_jump_tables(masks, rows, cols, offsets, drs, dcs, jump):
    """Fill ``jump`` (shape (rows * cols, 8)) with the signed jump distances.

    Each direction is one raster pass ordered so that a cell's neighbour in that direction
    comes first; the straight directions go first because a diagonal entry reads the
    straight entries of the next diagonal cell.
    """
    for k in range(8):
        dr = drs[k]
        dc = dcs[k]
        off = offsets[k]
        for ii in range(rows):
            r = rows - 1 - ii if dr > 0 else ii
            for jj in range(cols):
                c = cols - 1 - jj if dc > 0 else jj
                u = r * cols + c
                bits = masks[u]
                if not _has(bits, k):
                    jump[u, k] = 0
                    continue
                v = u + off
                if k < 4:
                    # v is a jump point when a side step is open from v but not from u (the
                    # cell behind it): see gridbridge.planners.jps.
                    here = masks[v]
                    a = (k + 1) & 3
                    b = (k + 3) & 3
                    if (_has(here, a) and not _has(bits, a)) or \
                            (_has(here, b) and not _has(bits, b)):
                        jump[u, k] = 1
                        continue
                elif jump[v, ROW_PART[k]] > 0 or jump[v, COL_PART[k]] > 0:
                    jump[u, k] = 1
                    continue
                nxt = jump[v, k]
                jump[u, k] = nxt + 1 if nxt > 0 else nxt - 1


#: One query's record of a cell: cost so far, parent, a stamp ``state * 16 + came``
#: (``state`` ``2 e`` open or ``2 e + 1`` closed in query ``e``; ``came`` the direction the
#: node was entered in, 8 for the start), and a copy of the cell's row of the jump table. A
#: search over precomputed jumps spends its time waiting for memory, not computing: the
#: first touch of a cell (a successor's record) and its jump row (when it is expanded) were
#: two cache misses on two 4 MB arrays at 512 x 512; side by side in 32 bytes they are one.
NODE = np.dtype([("g", np.float64), ("stamp", np.int32), ("parent", np.int32),
                 ("jump", np.int16, (8,))], align=True)


def _node_dtype(jump: np.ndarray) -> np.dtype:
    """:data:`NODE`, with the jump row in the jump table's integer type (int32 on grids
    too wide for int16)."""
    if jump.dtype == np.int16:
        return NODE
    return np.dtype([("g", np.float64), ("stamp", np.int32), ("parent", np.int32),
                     ("jump", jump.dtype, (8,))], align=True)


@nb.njit(cache=True, inline="always")
def _passes_through(masks, offsets, drs, dcs, v, k):
    """Whether node ``v``, entered moving in direction ``k``, is an *intermediate* node: one
    with at most one way on (a turn or dead end of a corridor), which a jump may expand as
    soon as it reaches it instead of queueing it (see :func:`jps_plus_search`).

    Expanding diagonally entered nodes early too (Harabor and Grastien, ICAPS'14) was
    measured and left out: on random512-10-0 it raised the expansions by 60 % (the straight
    jumps of nodes the search would never have taken) for no fewer heap pops that mattered.
    """
    dirs = successors(masks, offsets, drs, dcs, v, k)
    return dirs & (dirs - 1) == 0


@nb.njit(cache=True, nogil=True)
def jps_plus_search(masks, cols, offsets, drs, dcs, source, target, max_exp, boxes,
                    bounded, nodes, epoch, order, stack, stack_g, heap):
    """A* over jump points read from the tables, from flat cell ``source`` to ``target``.

    With ``bounded`` a jump from ``u`` in direction ``k`` is skipped unless the goal lies in
    ``boxes[u, k]`` (``row_min, row_max, col_min, col_max``). ``nodes`` (:data:`NODE`
    records, one per cell) hold the search's state where their stamp belongs to this query
    (``epoch[0]``, incremented here), so nothing of the grid's size is allocated or cleared;
    ``order`` (the expansion order), ``stack``, ``stack_g`` and ``heap`` are the caller's
    buffers too (a :class:`_QueryState`), so that no buffer is reassigned in the loop (see
    :class:`~gridbridge.planners.base.SearchScratch`).

    Two kinds of successor bypass the open list, which is where the time of a search over
    precomputed jumps goes:

    * an *intermediate* node (:func:`_passes_through`) is expanded at once, with the cost
      it was reached at, and stays open: it may be reached more cheaply later, and is then
      expanded again. Expanding a node early only generates real paths early, so every
      node is still closed with its optimal cost; the open list receives its successors
      instead of it (in a maze, most jump points are corridor turns with one way on);
    * a successor whose ``f`` equals that of the node taken from the heap is closed and
      expanded next (it is as good as the heap's best: ``f`` never decreases along a path
      under the consistent octile heuristic); toward an open goal most successors are.

    Both wait on ``stack`` (the flat cell times 2, plus 1 for an early expansion) with the
    cost they were pushed at in ``stack_g``, so an entry overtaken by a cheaper one is
    skipped.

    Returns
    -------
    code, cost, cells, jumps, visited, n_expanded, generated, pruned
        ``cells`` is every cell of the path and ``jumps`` its nodes (int arrays (K, 2) and
        (J, 2) of ``(row, col)``, start first, empty unless solved); ``visited`` holds the
        expanded nodes in order (an intermediate node once per expansion). ``code`` is
        :data:`~gridbridge.planners.base.GROW_CODE` when ``order``, ``stack`` or ``heap``
        ran out of room (grow them and search again).
    """
    e = epoch[0] + 1
    if 2 * e + 1 >= 2**26:
        for i in range(nodes.shape[0]):  # the stamps wrapped: start from a clean slate
            nodes[i].stamp = 0
        e = 1
    epoch[0] = e
    is_open = np.int32(2 * e)
    is_closed = np.int32(2 * e + 1)
    room_order = order.shape[0]
    room_stack = stack.shape[0]
    room_heap = heap.shape[0]
    depth = 0
    tr = target // cols
    tc = target - tr * cols
    nodes[source].g = 0.0
    nodes[source].parent = -1
    nodes[source].stamp = is_open * 16 + _START
    size = heap_push(heap, 0, 0.0, 0.0, source)
    fu = 0.0
    generated = 1
    expanded = 0
    pruned = 0
    status = NO_PATH_CODE
    while size > 0 or depth > 0:
        if depth > 0:
            depth -= 1
            entry = stack[depth]
            u = entry >> 1
            gu = nodes[u].g
            if gu < stack_g[depth]:
                continue  # overtaken: a cheaper entry for u was (or will be) handled
            st = nodes[u].stamp
            if st >> 4 == is_closed:
                continue
            came = st & 15
            if entry & 1 == 0:
                nodes[u].stamp = is_closed * 16 + came
        else:
            u, gh, size = heap_pop(heap, size)
            st = nodes[u].stamp
            if st >> 4 == is_closed:
                continue
            gu = nodes[u].g
            if gu < gh:
                continue  # a stale entry: u was expanded early at a lower cost since
            ru = u // cols
            fu = gu + octile(ru, u - ru * cols, tr, tc)
            came = st & 15
            nodes[u].stamp = is_closed * 16 + came
        if expanded == room_order:
            status = GROW_CODE
            break
        order[expanded] = u
        expanded += 1
        if u == target:
            status = SOLVED_CODE
            break
        if max_exp >= 0 and expanded >= max_exp:
            status = BUDGET_CODE
            break
        ru = u // cols
        cu = u - ru * cols
        dirs = successors(masks, offsets, drs, dcs, u, came)
        # The successors' records lie in as many cache lines, each likely a miss: ask for
        # all of them before reading the first, so that the misses overlap.
        for k in range(8):
            if _has(dirs, k):
                d = np.int64(nodes[u].jump[k])
                if d > 0:
                    prefetch(nodes, u + d * offsets[k])
        for k in range(8):
            if not _has(dirs, k):
                continue
            if bounded and (tr < boxes[u, k, 0] or tr > boxes[u, k, 1]
                            or tc < boxes[u, k, 2] or tc > boxes[u, k, 3]):
                pruned += 1
                continue
            d = np.int64(nodes[u].jump[k])
            reach = d if d > 0 else -d
            er = (tr - ru) * drs[k]  # how far the goal lies along each part of the move
            ec = (tc - cu) * dcs[k]
            steps = 0
            if k < 4:
                # The goal on the ray, no farther than the jump point or the wall.
                if drs[k] == 0:
                    if tr == ru and 0 < ec <= reach:
                        steps = ec
                elif tc == cu and 0 < er <= reach:
                    steps = er
            elif er > 0 and ec > 0:
                # The goal in the move's quadrant: stop in its row or column.
                m = min(er, ec)
                if m <= reach:
                    steps = m
            if steps == 0:
                if d <= 0:
                    continue
                steps = d
            v = u + steps * offsets[k]
            sv = nodes[v].stamp >> 4
            if sv == is_closed:
                continue
            gv = gu + steps * (1.0 if k < 4 else SQRT2)
            if sv != is_open or gv < nodes[v].g:
                nodes[v].g = gv
                nodes[v].parent = u
                nodes[v].stamp = is_open * 16 + k
                generated += 1
                if v != target and _passes_through(masks, offsets, drs, dcs, v, k):
                    if depth == room_stack:
                        status = GROW_CODE
                        break
                    stack[depth] = 2 * v + 1
                    stack_g[depth] = gv
                    depth += 1
                    continue
                rv = v // cols
                fv = gv + octile(rv, v - rv * cols, tr, tc)
                if fv <= fu + 1e-12 * (abs(fu) + abs(fv) + 1.0):
                    if depth == room_stack:
                        status = GROW_CODE
                        break
                    stack[depth] = 2 * v
                    stack_g[depth] = gv
                    depth += 1
                else:
                    if size == room_heap:
                        status = GROW_CODE
                        break
                    size = heap_push(heap, size, fv, gv, v)
        if status == GROW_CODE:
            break
    visited = unravel_cells(order[:expanded], cols)
    if status != SOLVED_CODE:
        none = np.empty((0, 2), np.int64)
        return status, np.inf, none, none, visited, expanded, generated, pruned
    count = 1
    cells = 1
    v = target
    while v != source:
        p = np.int64(nodes[v].parent)
        dv = v // cols - p // cols
        dh = v % cols - p % cols
        cells += max(abs(dv), abs(dh))
        v = p
        count += 1
    jumps = np.empty(count, np.int64)
    path = np.empty(cells, np.int64)
    v = target
    j = cells - 1
    for i in range(count - 1, -1, -1):
        jumps[i] = v
        if i == 0:
            path[0] = v
            break
        # The cells between a node and its parent lie on one straight or diagonal line.
        p = np.int64(nodes[v].parent)
        dv = v // cols - p // cols
        dh = v % cols - p % cols
        n_steps = max(abs(dv), abs(dh))
        step = (1 if dv > 0 else -1 if dv < 0 else 0) * cols + \
            (1 if dh > 0 else -1 if dh < 0 else 0)
        for t in range(n_steps):
            path[j] = v - t * step
            j -= 1
        v = p
    return (status, nodes[target].g, unravel_cells(path, cols), unravel_cells(jumps, cols),
            visited, expanded, generated, pruned)


# -- goal bounding: one canonical Dijkstra per free cell --------------------------------------

#: A cell's state in a canonical Dijkstra: cost, first moves (bit ``k``: an optimal path
#: starts with move ``k``), and per direction the first moves of the scans that passed it
#: at that cost (byte ``k`` of ``scanned``), so a scan another one already made is not
#: repeated.
CELL = np.dtype([("dist", np.float64), ("scanned", np.uint64), ("label", np.uint8)],
                align=True)
#: A jump point's state: cost, first moves, the directions it was entered in at that cost,
#: and whether it was expanded.
JUMP = np.dtype([("g", np.float64), ("label", np.uint8), ("came", np.uint8),
                 ("closed", np.uint8)], align=True)


@nb.njit(cache=True, inline="always")
def _arrive(cells, x, k, gx, lab):
    """Record a scan in direction ``k`` reaching cell ``x`` at cost ``gx`` with first moves
    ``lab``; False when the scan can stop here: ``x`` is known to be cheaper (nothing it
    would write further on survives), or a scan in direction ``k`` passed ``x`` at the same
    cost with these first moves already (it wrote everything this one would)."""
    dist = cells[x].dist
    if gx < dist - _EPS:
        cells[x].dist = gx
        cells[x].label = lab
        cells[x].scanned = np.uint64(lab) << np.uint64(8 * k)
        return True
    if gx > dist + _EPS:
        return False
    cells[x].label |= lab
    shift = np.uint64(8 * k)
    seen = (cells[x].scanned >> shift) & np.uint64(0xFF)
    if seen | np.uint64(lab) == seen:
        return False
    cells[x].scanned |= np.uint64(lab) << shift
    return True


@nb.njit(cache=True)
def _scan_straight(jump, offsets, w, k, g0, lab, cells, jps, heap, size):
    """Label the cells of the straight jump from ``w`` in direction ``k`` (``w`` reached at
    cost ``g0`` with first moves ``lab``) and open the jump point it ends at."""
    d = np.int64(jump[w, k])
    steps = d if d > 0 else -d
    off = offsets[k]
    x = w
    for i in range(1, steps + 1):
        x += off
        if not _arrive(cells, x, k, g0 + i, lab):
            return heap, size
    if d > 0 and not jps[x].closed:
        gx = g0 + d
        if gx < jps[x].g - _EPS:
            jps[x].g = gx
            jps[x].label = lab
            jps[x].came = 1 << k
            heap = heap_room(heap, size)
            size = heap_push(heap, size, gx, gx, x)
        elif gx <= jps[x].g + _EPS:
            jps[x].label |= lab
            jps[x].came |= 1 << k
    return heap, size


@nb.njit(cache=True)
def _scan(jump, masks, offsets, w, k, g0, lab, cells, jps, heap, size):
    if k < 4:
        return _scan_straight(jump, offsets, w, k, g0, lab, cells, jps, heap, size)
    # A diagonal does not stop where a straight scan meets a jump point (as a query's jump
    # does): the straight scans open those jump points themselves, so the flood goes on.
    kr = ROW_PART[k]
    kc = COL_PART[k]
    off = offsets[k]
    x = w
    i = 0
    while _has(masks[x], k):
        x += off
        i += 1
        gx = g0 + i * SQRT2
        if not _arrive(cells, x, k, gx, lab):
            break
        heap, size = _scan_straight(jump, offsets, x, kr, gx, lab, cells, jps, heap, size)
        heap, size = _scan_straight(jump, offsets, x, kc, gx, lab, cells, jps, heap, size)
    return heap, size


@nb.njit(cache=True)
def canonical_flood(jump, masks, offsets, drs, dcs, source, cells, jps, heap):
    """The canonical Dijkstra from flat cell ``source``: ``cells`` (:data:`CELL` records)
    get every cell's cost (``inf`` where not reached) and optimal first moves; ``jps``
    (:data:`JUMP` records) is scratch. Both are overwritten. Returns the heap (it may have
    grown) and the number of jump points expanded."""
    for x in range(cells.shape[0]):
        cells[x].dist = np.inf
        cells[x].label = 0
        jps[x].g = np.inf
        jps[x].closed = 0
    cells[source].dist = 0.0
    jps[source].closed = 1
    size = 0
    for k in range(8):
        if _has(masks[source], k):
            heap, size = _scan(jump, masks, offsets, source, k, 0.0, np.uint8(1 << k), cells,
                               jps, heap, size)
    expanded = 0
    while size > 0:
        v, gv, size = heap_pop(heap, size)
        if jps[v].closed:
            continue
        jps[v].closed = 1
        if gv > cells[v].dist + _EPS:
            continue  # a path that does not stop at v reaches it more cheaply
        expanded += 1
        dirs = 0
        came = jps[v].came
        for d in range(8):
            if _has(came, d):
                dirs |= successors(masks, offsets, drs, dcs, v, d)
        lab = jps[v].label
        for k in range(8):
            if _has(dirs, k):
                heap, size = _scan(jump, masks, offsets, v, k, gv, lab, cells, jps, heap, size)
    return heap, expanded


@nb.njit(cache=True)
def fill_goal_bounds(jump, masks, rows, cols, offsets, drs, dcs, boxes):
    """Fill ``boxes`` (shape (rows * cols, 8, 4): ``row_min, row_max, col_min, col_max``)
    with the bounding box of the cells each cell's optimal canonical paths reach through
    each first move; an empty box has ``row_min > row_max``. Returns the jump points
    expanded over all floods."""
    n = rows * cols
    cells = np.empty(n, CELL)
    jps = np.empty(n, JUMP)
    row_or = np.empty(rows, np.uint8)
    col_or = np.empty(cols, np.uint8)
    heap = heap_new(1024)
    total = 0
    for u in range(n):
        for k in range(8):
            boxes[u, k, 0] = rows
            boxes[u, k, 1] = -1
            boxes[u, k, 2] = cols
            boxes[u, k, 3] = -1
        if masks[u] == 0:
            continue
        heap, expanded = canonical_flood(jump, masks, offsets, drs, dcs, u, cells, jps, heap)
        total += expanded
        # A box's rows are the rows holding a cell with its bit, its columns likewise: two
        # ORs per cell instead of a test per cell and bit.
        row_or[:] = 0
        col_or[:] = 0
        for r in range(rows):
            base = r * cols
            for c in range(cols):
                lab = cells[base + c].label
                row_or[r] |= lab
                col_or[c] |= lab
        for r in range(rows):
            lab = row_or[r]
            for k in range(8):
                if _has(lab, k):
                    if r < boxes[u, k, 0]:
                        boxes[u, k, 0] = r
                    boxes[u, k, 1] = r
        for c in range(cols):
            lab = col_or[c]
            for k in range(8):
                if _has(lab, k):
                    if c < boxes[u, k, 2]:
                        boxes[u, k, 2] = c
                    boxes[u, k, 3] = c
    return total


def _index_dtype(grid: OccupancyGrid) -> type:
    """The smallest signed integer type that holds every row and column index (and jump
    distance) of the grid, with room for the empty-box markers."""
    return np.int16 if max(grid.shape) < np.iinfo(np.int16).max else np.int32


@register
class JPSPlus(GridPlanner):
    """JPS+: JPS's optimal paths from precomputed jump distances, optionally goal-bounded.

    Only for the Moving AI rule: 8-connectivity without corner cutting, as
    :class:`~gridbridge.JPS` (see the module docstring for the tables and the query).

    Parameters
    ----------
    grid : OccupancyGrid
        The map. The tables are built from it once; edit the grid and build a new planner.
    goal_bounding : bool, default False
        Also precompute the goal-bounding boxes (per cell and first move), one search per
        free cell: O(n^2) build time in the free cells ``n``, 64 bytes per cell.
    max_bounding_cells : int, default 65536
        The most free cells ``goal_bounding=True`` accepts (a full 256 x 256 map, about a
        minute on one core; the build time grows with the square). Raise it to build a
        larger map anyway.
    connectivity : {8}, default 8
    corner_cutting : {False}, default False
        The tables follow JPS's pruning rules without corner cutting; other rules are
        refused.

    Raises
    ------
    InvalidOptionError
        For ``connectivity=4``, ``corner_cutting=True``, a ``goal_bounding`` that is not a
        bool, a bad ``max_bounding_cells``, or goal bounding on a grid with more free cells
        than ``max_bounding_cells`` (the message names both numbers and the fix).

    Attributes
    ----------
    jump_distances : int ndarray of shape (rows, cols, 8)
    bounding_boxes : int ndarray of shape (rows, cols, 8, 4) or None

    Notes
    -----
    Results follow :class:`~gridbridge.JPS`: ``cells`` is the full cell path between the
    jump points (every step an allowed move), ``stats.extra["jump_points"]`` the nodes of
    the path (int array (J, 2), start and goal cells included; a node where a diagonal jump
    stopped in the goal's row or column counts as one), ``visited`` and
    ``stats.expansions`` the expanded nodes, ``stats.extra["pruned"]`` (with goal bounding)
    the jumps it skipped. The cost is optimal, as A*'s; the path may be another of the
    equally short ones.

    ``build_stats.extra`` holds ``jump_table_s`` and ``jump_table_bytes_per_cell``, with
    goal bounding ``bounding_s``, ``bounding_bytes_per_cell``, ``bounding_searches`` (one
    per free cell) and ``bounding_expansions``, and ``bytes_per_cell``: those tables plus
    one query's per-cell state (40 bytes: a 32-byte node record holding a copy of the
    cell's jump row, and a place in the expansion order), which the planner keeps between
    queries instead of allocating it for each (a query on another thread meanwhile takes one
    of its own).

    A query expands *intermediate* nodes (entered along a corridor with at most one way on)
    as soon as a jump reaches them instead of queueing them, so ``stats.expansions`` may
    count such a node more than once (once per cost it was reached at).

    Examples
    --------
    >>> import numpy as np
    >>> from gridbridge import OccupancyGrid
    >>> from gridbridge.planners.jps_plus import JPSPlus
    >>> grid = OccupancyGrid(np.array([[0, 0, 0, 0, 0],
    ...                                [0, 1, 1, 1, 0],
    ...                                [0, 0, 1, 0, 0]], bool))
    >>> res = JPSPlus(grid).query((0.5, 2.5), (3.5, 2.5))
    >>> res.cost, res.stats.extra["jump_points"].tolist()
    (9.0, [[2, 0], [0, 0], [0, 4], [2, 4], [2, 3]])
    >>> int(JPSPlus(grid).jump_distances[2, 0, 3])  # north from (2, 0): a jump point at (0, 0)
    2
    >>> bounded = JPSPlus(grid, goal_bounding=True)
    >>> bounded.query((0.5, 2.5), (3.5, 2.5)).cost
    9.0
    >>> bounded.bounding_boxes[2, 0, 3].tolist()  # going north from (2, 0) reaches rows 0-2
    [0, 2, 0, 4]
    """

    name: ClassVar[str] = "jps_plus"
    optimal: ClassVar[bool] = True
    any_angle: ClassVar[bool] = False
    incremental: ClassVar[bool] = False

    def __init__(self, grid: OccupancyGrid, *, goal_bounding: bool = False,
                 max_bounding_cells: int = DEFAULT_MAX_BOUNDING_CELLS, connectivity: int = 8,
                 corner_cutting: bool = False) -> None:
        self.goal_bounding = check_flag("goal_bounding", goal_bounding)
        self.max_bounding_cells = check_int(
            "max_bounding_cells", max_bounding_cells, minimum=1,
            fix="give the most free cells goal bounding may precompute")
        super().__init__(grid, connectivity=connectivity, corner_cutting=corner_cutting)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.grid!r}, goal_bounding={self.goal_bounding})"

    def _build(self) -> None:
        if self.rule.connectivity != 8:
            raise option_error("connectivity", "8 for JPS+ (it prunes diagonal symmetries)",
                               self.rule.connectivity, "use AStar for 4-connected grids")
        if self.rule.corner_cutting:
            raise option_error("corner_cutting",
                               "False for JPS+ (its tables follow the no-corner-cutting "
                               "pruning rules)", True, "use AStar to cut corners")
        rows, cols = self.grid.shape
        free = int(np.count_nonzero(~self.grid.blocked))
        if self.goal_bounding and free > self.max_bounding_cells:
            raise option_error(
                "goal_bounding",
                f"False on a grid with more than max_bounding_cells={self.max_bounding_cells}"
                " free cells (its build runs one search per free cell, O(n^2))", True,
                f"this {rows} x {cols} grid has {free} free cells; pass "
                f"max_bounding_cells={free} to build it anyway (expect minutes), or leave "
                "goal_bounding off")
        super()._build()
        m = self._moves
        dtype = _index_dtype(self.grid)
        t0 = time.perf_counter()
        self._jump = np.empty((rows * cols, 8), dtype)
        fill_jump_tables(m.masks, rows, cols, m.offsets, m.drs, m.dcs, self._jump)
        extra: dict[str, Any] = {"jump_table_s": time.perf_counter() - t0,
                                 "jump_table_bytes_per_cell": self._jump.itemsize * 8,
                                 "goal_bounding": self.goal_bounding}
        if self.goal_bounding:
            t0 = time.perf_counter()
            self._boxes = np.empty((rows * cols, 8, 4), dtype)
            work = fill_goal_bounds(self._jump, m.masks, rows, cols, m.offsets, m.drs, m.dcs,
                                    self._boxes)
            extra.update(bounding_s=time.perf_counter() - t0,
                         bounding_bytes_per_cell=self._boxes.itemsize * 32,
                         bounding_searches=free, bounding_expansions=int(work))
        else:
            self._boxes = np.zeros((1, 8, 4), dtype)  # never read
        self._jump.setflags(write=False)
        self._boxes.setflags(write=False)
        # One query's state, made here so that the build's memory counts it; a query on
        # another thread meanwhile takes one of its own from the pool.
        self._scratch = ScratchPool(functools.partial(_QueryState, self._jump), rows * cols)
        self._scratch.give(_QueryState(self._jump, rows * cols))
        node_bytes = _node_dtype(self._jump).itemsize
        extra["bytes_per_cell"] = (extra["jump_table_bytes_per_cell"] + node_bytes + 8
                                   + extra.get("bounding_bytes_per_cell", 0))
        self._extra = extra

    def _build_extra(self) -> dict[str, Any]:
        return dict(self._extra)

    @property
    def jump_distances(self) -> np.ndarray:
        """The jump distances, a read-only int array of shape (rows, cols, 8): entry
        ``[r, c, k]`` for direction ``k`` of :meth:`gridbridge.MovementRule.steps` (E, S,
        W, N, SE, SW, NW, NE in (row, col) terms: S is row + 1), positive the steps to a
        jump point, otherwise minus the steps to the wall."""
        rows, cols = self.grid.shape
        return self._jump.reshape(rows, cols, 8)

    @property
    def bounding_boxes(self) -> np.ndarray | None:
        """The goal-bounding boxes, a read-only int array of shape (rows, cols, 8, 4):
        ``[r, c, k]`` is ``(row_min, row_max, col_min, col_max)`` of the cells that optimal
        paths from ``(r, c)`` starting with move ``k`` reach (empty when ``row_min >
        row_max``); None without goal bounding."""
        if not self.goal_bounding:
            return None
        rows, cols = self.grid.shape
        return self._boxes.reshape(rows, cols, 8, 4)

    def _plan_cells(self, start: tuple[int, int], goal: tuple[int, int],
                    max_expansions: int) -> CellPlan:
        m = self._moves
        cols = m.cols
        source, target = start[0] * cols + start[1], goal[0] * cols + goal[1]
        state = self._scratch.take()
        try:
            while True:
                status, cost, cells, jumps, visited, expanded, generated, pruned = \
                    jps_plus_search(m.masks, cols, m.offsets, m.drs, m.dcs,
                                    source, target, max_expansions, self._boxes,
                                    self.goal_bounding, state.nodes, state.epoch,
                                    state.order, state.stack, state.stack_g, state.heap)
                if status != GROW_CODE:
                    break
                state.grow(expanded)
        finally:
            self._scratch.give(state)
        extra: dict[str, Any] = {"pruned": int(pruned)} if self.goal_bounding else {}
        if status == SOLVED_CODE:
            jumps.setflags(write=False)
            extra["jump_points"] = jumps
        return CellPlan.from_kernel(status, cells, cost, visited, expanded, generated, extra)


class _QueryState:
    """One query's per-cell records (:data:`NODE`, the jump rows copied in once) and its
    stamp counter, kept between queries in the planner's
    :class:`~gridbridge.planners.base.ScratchPool`, with the search's buffers (expansion
    order, stack, open list): allocating and filling 32 bytes per cell for every query costs
    more than a whole JPS+ search on a 512 x 512 map, and the stamps make clearing
    unnecessary. The buffers
    are never grown inside the search (see :class:`~gridbridge.planners.base.SearchScratch`
    for why): a query that fills one stops, :meth:`grow` doubles it, and the query runs
    again."""

    __slots__ = ("nodes", "epoch", "order", "stack", "stack_g", "heap")

    def __init__(self, jump: np.ndarray, n: int) -> None:
        self.nodes = np.zeros(n, _node_dtype(jump))
        self.nodes["jump"] = jump
        self.epoch = np.zeros(1, np.int64)
        self.order = np.empty(max(n, 1), np.int64)
        self.stack = np.empty(256, np.int64)
        self.stack_g = np.empty(256, np.float64)
        self.heap = np.empty((1024, 3), np.float64)

    def grow(self, expanded: int) -> None:
        """Twice the room in ``stack`` and ``heap``, and in ``order`` when the query had
        filled it with ``expanded`` nodes (only intermediate nodes expanded again and again
        can do that), for a query that ran out of room and starts again."""
        if expanded >= len(self.order):
            self.order = np.empty(2 * len(self.order), np.int64)
        self.stack = np.empty(2 * len(self.stack), np.int64)
        self.stack_g = np.empty(len(self.stack), np.float64)
        self.heap = np.empty((2 * len(self.heap), 3), np.float64)
