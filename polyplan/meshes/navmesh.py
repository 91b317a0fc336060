"""Navigation meshes: the free space as convex cells that share edges (portals).

A :class:`NavMesh` holds a vertex table, convex cells given as counter-clockwise lists of
vertex ids, and for each cell edge the neighbouring cell across it (``-1`` for a wall). Cells
meet edge to edge: two neighbours share both end points of their common edge (there are no
T-junctions), so an edge is a portal exactly when its reversed copy belongs to another cell.

This module holds the structure, point location, the checks and the conversions. The cells
come from the builders of :mod:`polyplan.meshes.builders` (:meth:`NavMesh.triangulated`,
:meth:`NavMesh.merged`, :meth:`NavMesh.trapezoidal`) or from files, read and written by the
codecs :mod:`polyplan.io.polyanya_mesh` (Polyanya's format v2) and :mod:`polyplan.io.obj`
(Wavefront OBJ, one polygon face per cell).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from functools import cached_property
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import shapely
from shapely.geometry import Polygon

from polyplan.core import check_choice, check_flag, check_number, option_error
from polyplan.errors import InvalidMapError, InvalidQueryError
from polyplan.io.files import PathLike, where, write_bytes
from polyplan.io.obj import decode_obj, encode_obj
from polyplan.io.polyanya_mesh import decode_polyanya_mesh, encode_polyanya_mesh
from polyplan.maps.polygon_map import EPS, PolygonMap
from polyplan.meshes.builders import cross, merge, trapezoids, triangulate
from polyplan.meshes.point_location import Locator, build_locator, locate_points

__all__ = ["NavMesh"]


class _CellError(InvalidMapError):
    """A cell that cannot be part of a mesh; ``cell`` tells a file reader which record, and
    ``other`` the cell it overlaps (if that is the problem)."""

    def __init__(self, cell: int, problem: str, other: int | None = None) -> None:
        super().__init__(f"cell {cell} {problem}")
        self.cell = cell
        self.other = other


def _points(points: Any) -> np.ndarray:
    """Query points as a contiguous float array of shape (N, 2)."""
    if isinstance(points, np.ndarray) and points.dtype == np.float64 and points.ndim == 2 \
            and points.flags.c_contiguous:
        return points
    return np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 2))


def _vertex_table(vertices: Any) -> np.ndarray:
    try:
        v = np.array(vertices, dtype=float)
    except (TypeError, ValueError):
        v = None
    if v is None or (v.size and (v.ndim != 2 or v.shape[1] != 2)) or not np.isfinite(v).all():
        raise InvalidMapError(f"vertices must be (x, y) pairs of finite numbers, got "
                              f"{vertices!r:.80}")
    v = v.reshape(-1, 2)
    v.setflags(write=False)
    return v


def _cell_table(cells: Any, nv: int) -> tuple[np.ndarray, np.ndarray]:
    """All cells' vertex ids in one array, and where each cell starts in it."""
    arrays = []
    if isinstance(cells, str | bytes | dict) or not isinstance(cells, Iterable):
        raise InvalidMapError(f"cells must be a list of cells (lists of vertex ids), got "
                              f"{cells!r:.80}")
    for c, cell in enumerate(cells):
        a = np.asarray(cell).reshape(-1)
        if a.dtype.kind not in "iu":
            raise _CellError(c, f"must list vertex ids (whole numbers), got {cell!r:.80}")
        if len(a) < 3:
            raise _CellError(c, f"has {len(a)} vertices {a.tolist()}; a cell needs at least 3")
        arrays.append(a.astype(np.int64, copy=False))
    flat = np.concatenate(arrays) if arrays else np.empty(0, np.int64)
    start = np.zeros(len(arrays) + 1, np.int64)
    np.cumsum([len(a) for a in arrays], out=start[1:])
    bad = np.flatnonzero((flat < 0) | (flat >= nv))
    if len(bad):
        c = int(np.searchsorted(start, bad[0], side="right")) - 1
        raise _CellError(c, f"refers to vertex {int(flat[bad[0]])}, but there are {nv} "
                            "vertices")
    return flat, start


def _adjacency(v: np.ndarray, flat: np.ndarray, start: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """The cells' vertex ids counter-clockwise, and the cell across each cell edge (-1 for a
    wall), both read-only and in the layout of :func:`_cell_table`. Whole arrays at once: a
    Polyanya mesh has tens of thousands of cells."""
    n_cells, nv = len(start) - 1, len(v)
    cell_of = np.repeat(np.arange(n_cells), np.diff(start))
    nxt = np.arange(1, len(flat) + 1)
    nxt[start[1:] - 1] = start[:-1]  # the last vertex of a cell is followed by its first
    if n_cells:
        # Relative to each cell's first vertex: in absolute coordinates the shoelace terms
        # of a map at x = 1e8 are 1e16 and their rounding exceeds a small cell's area.
        first = start[cell_of]
        x, y = v[flat, 0] - v[flat[first], 0], v[flat, 1] - v[flat[first], 1]
        area2 = np.add.reduceat(x * y[nxt] - x[nxt] * y, start[:-1])
        cw = area2[cell_of] < 0
        if cw.any():  # reverse the clockwise cells
            slot = np.arange(len(flat))
            flat = flat[np.where(cw, start[cell_of] + start[cell_of + 1] - 1 - slot, slot)]
    pairs = np.sort(cell_of * nv + flat)
    twice = np.flatnonzero(pairs[1:] == pairs[:-1])
    if len(twice):
        raise _CellError(int(pairs[twice[0]] // nv),
                         f"lists vertex {int(pairs[twice[0]] % nv)} twice")
    # Each edge a -> b as one number: cells that overlap share one, and the cell across a
    # portal is the one that holds its reverse b -> a.
    a, b = flat, flat[nxt]
    key = a * nv + b
    order = np.argsort(key, kind="stable")
    ordered = key[order]
    twice = order[1:][ordered[1:] == ordered[:-1]]
    if len(twice):
        e = int(twice.min())
        first = int(np.flatnonzero(key == key[e])[0])
        raise _CellError(int(cell_of[e]), f"holds the edge ({int(a[e])}, {int(b[e])}) of cell "
                                           f"{int(cell_of[first])} too; cells must not overlap",
                         other=int(cell_of[first]))
    across = np.full(len(flat), -1, np.int64)
    if len(flat):
        at = np.minimum(np.searchsorted(ordered, b * nv + a), len(flat) - 1)
        found = ordered[at] == b * nv + a
        across[found] = cell_of[order[at[found]]]
    flat.setflags(write=False)  # a new array (see _cell_table), not the caller's
    across.setflags(write=False)
    return flat, across


def _slots(sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For cells of the given sizes laid out one after another: where each starts, the cell
    of each slot, and the next slot around its cell."""
    start = np.zeros(len(sizes) + 1, np.int64)
    np.cumsum(sizes, out=start[1:])
    cell_of = np.repeat(np.arange(len(sizes)), sizes)
    nxt = np.arange(1, int(start[-1]) + 1)
    nxt[start[1:][sizes > 0] - 1] = start[:-1][sizes > 0]
    return start, cell_of, nxt


class _Repaired(NamedTuple):
    """A mesh file's cells after :func:`_repair`."""

    vertices: np.ndarray
    cells: list[list[int]]
    source: list[int]  # the file's polygon of each cell
    changed: list[bool]  # whether the repair changed the cell (beyond its orientation)
    flipped: list[bool]  # whether the cell was given clockwise (and is reversed)


def _repair(vertices: np.ndarray, cells: Sequence[Sequence[int]], tol: float) -> _Repaired:
    """The cells of a mesh that another tool exported, with what rounding broke mended
    (see :meth:`NavMesh.from_polyanya`)."""
    # Vertices at one point are one vertex: the rounding of a writer can make them so.
    xy = np.asarray(vertices, dtype=float).reshape(-1, 2)
    _, first, inverse, counts = np.unique(xy, axis=0, return_index=True, return_inverse=True,
                                          return_counts=True)
    inverse = inverse.reshape(-1)
    rank = np.empty(len(first), np.int64)
    rank[np.argsort(first)] = np.arange(len(first))
    table = xy[np.sort(first)]
    sizes = np.array([len(c) for c in cells], np.int64)
    given = np.fromiter((i for c in cells for i in c), np.int64, count=int(sizes.sum()))
    flat = rank[inverse][given]
    start, cell_of, nxt = _slots(sizes)
    same = flat == flat[nxt]  # a zero-length edge: its first end goes
    changed = np.zeros(len(cells), bool)
    changed[cell_of[same | (counts[inverse][given] > 1)]] = True
    flat, cell_of = flat[~same], cell_of[~same]
    sizes = np.bincount(cell_of, minlength=len(cells))
    start, _, nxt = _slots(sizes)
    # Width of each cell: the farthest distance of a vertex from the line of its longest
    # edge (all of a sliver lies on that line).
    p = table[flat]
    d = p[nxt] - p
    length = np.hypot(d[:, 0], d[:, 1])
    nonempty = sizes > 0
    longest = np.zeros(len(cells))
    longest[nonempty] = np.maximum.reduceat(length, start[:-1][nonempty])
    is_longest = length == longest[cell_of]
    at = np.flatnonzero(is_longest)
    at = at[np.unique(cell_of[at], return_index=True)[1]]  # the first longest edge per cell
    base = np.zeros((len(cells), 2))
    along = np.zeros((len(cells), 2))
    base[cell_of[at]], along[cell_of[at]] = p[at], d[at]
    rel = p - base[cell_of]
    off = np.abs(along[cell_of, 0] * rel[:, 1] - along[cell_of, 1] * rel[:, 0])
    width = np.zeros(len(cells))
    np.maximum.at(width, cell_of, off / np.where(longest[cell_of] > 0, longest[cell_of], 1.0))
    sliver = (sizes < 3) | (width <= tol) | (longest == 0)
    # The orientation of the rest: clockwise cells (the whole file, or one) are reversed.
    area2 = np.zeros(len(cells))
    np.add.at(area2, cell_of, rel[:, 0] * rel[nxt, 1] - rel[nxt, 0] * rel[:, 1])
    rings = np.split(flat, start[1:-1]) if len(cells) else []
    kept = np.flatnonzero(~sliver)
    flipped = area2[kept] < 0
    out = [(rings[c][::-1] if f else rings[c]).tolist()
           for c, f in zip(kept.tolist(), flipped.tolist(), strict=True)]
    changed = changed[kept].tolist()
    if sliver.any():
        _zip_across(table, out, changed, [rings[c].tolist() for c in np.flatnonzero(sliver)],
                    tol)
    return _Repaired(table, out, kept.tolist(), changed, flipped.tolist())


def _zip_across(table: np.ndarray, cells: list[list[int]], changed: list[bool],
                slivers: list[list[int]], tol: float) -> None:
    """Insert the vertices of dropped slivers into the cell edges they lie on, in place, so
    that the cells on the two sides of a sliver meet edge to edge again.

    Only edges that lost their neighbour can need it: those whose reverse no cell holds and
    whose two ends are vertices of slivers. Each takes the vertices of the slivers at its
    ends (and of the slivers joined to those) that lie within ``tol`` of it, strictly
    between its ends, and are corners of some cell, in their order along it. Such a vertex
    is moved onto the edge (by at most ``tol``, in ``table``): left where rounding put it,
    it would make the cell it joins concave, or overlap it.
    """
    # Slivers that share a vertex form one group: a chain of them lines one seam.
    group: dict[int, int] = {}
    members: dict[int, set[int]] = {}
    for g, sliver in enumerate(slivers):
        joined = {group[v] for v in sliver if v in group} | {g}
        keep = min(joined)
        verts = set(sliver)
        for h in joined:
            verts |= members.pop(h, set())
        members[keep] = verts
        for v in verts:
            group[v] = keep
    used = {v for cell in cells for v in cell}
    edges = {(a, b) for cell in cells for a, b in zip(cell, cell[1:] + cell[:1], strict=True)}
    moved: set[int] = set()
    for c, cell in enumerate(cells):
        out = []
        for a, b in zip(cell, cell[1:] + cell[:1], strict=True):
            out.append(a)
            if (b, a) in edges or a not in group or b not in group:
                continue
            pa, ab = table[a], table[b] - table[a]
            length = math.hypot(ab[0], ab[1])
            near = []
            for v in members[group[a]] | members[group[b]]:
                if v not in used or v in cell:
                    continue
                rel = table[v] - pa
                t = float(rel @ ab) / length  # the distance along the edge
                gap = abs(float(ab[0] * rel[1] - ab[1] * rel[0])) / length
                if gap <= tol and tol < t < length - tol:
                    near.append((t, v))
            for t, v in sorted(near):
                out.append(v)
                if v not in moved:
                    table[v] = pa + ab * (t / length)
                    moved.add(v)
            changed[c] = changed[c] or bool(near)
        cells[c] = out


def _width(points: np.ndarray) -> float:
    """How far the points of a cell lie from the line of its longest edge, at most."""
    d = np.roll(points, -1, axis=0) - points
    k = int(np.argmax(np.hypot(d[:, 0], d[:, 1])))
    length = math.hypot(d[k, 0], d[k, 1])
    if length == 0:
        return 0.0
    rel = points - points[k]
    return float(np.max(np.abs(d[k, 0] * rel[:, 1] - d[k, 1] * rel[:, 0])) / length)


def _check_neighbours(path: PathLike, data: Any, mesh: NavMesh, pairs: Sequence[tuple[int, int]],
                      source: Sequence[int] | None = None) -> None:
    """Raise InvalidMapError where the neighbour list of a file's polygon ``c`` disagrees
    with the shared edges of the cell ``k`` built from it, for each pair ``(k, c)``;
    ``source[k]`` is the file's polygon of cell ``k`` (``k`` itself by default)."""
    for k, c in pairs:
        found = mesh.neighbours[k].tolist()
        if source is not None:
            found = [source[f] if f >= 0 else -1 for f in found]
        given = data.neighbours[c]
        if found != given:
            # In the file's order: p_i across the edge that ends at vertex i.
            listed = " ".join(map(str, given[-1:] + given[:-1]))
            shared = " ".join(map(str, found[-1:] + found[:-1]))
            raise InvalidMapError(
                f"{where(path, data.lines[c])}: polygon {c} lists the neighbours {listed}, "
                f"but its shared edges give {shared}")


def _first_reflex(mesh: NavMesh) -> tuple[int, int, float] | None:
    """The first cell vertex where a cell is not convex as :meth:`NavMesh.validate` judges
    it (the sine of the turn below -1e-9), as ``(cell, vertex id, depth)``, the depth being
    its distance from the line of its neighbours; None when every cell is convex."""
    if not mesh.n_cells:
        return None
    sizes = np.array([len(c) for c in mesh.cells], np.int64)
    start, cell_of, nxt = _slots(sizes)
    prv = np.empty_like(nxt)
    prv[nxt] = np.arange(len(nxt))
    flat = np.concatenate(mesh.cells)
    p = mesh.vertices[flat]
    a, b = p - p[prv], p[nxt] - p
    turn = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    scale = np.maximum(np.hypot(a[:, 0], a[:, 1]) * np.hypot(b[:, 0], b[:, 1]), 1e-300)
    bad = np.flatnonzero(turn / scale < -1e-9)
    if not len(bad):
        return None
    e = int(bad[0])
    chord = p[nxt[e]] - p[prv[e]]
    return int(cell_of[e]), int(flat[e]), float(-turn[e] / np.hypot(*chord))


def _walkable(vertices: np.ndarray, faces: Sequence[Sequence[int]], axis: int,
              max_slope: float) -> np.ndarray:
    """Which faces have a normal within ``max_slope`` degrees of the ``axis`` (0, 1, 2),
    either way up. The normal is Newell's, the sum of the edges' cross products, which is
    exact for planar polygons and a fair average for the slightly warped faces of exports.
    """
    # 1e-9 keeps a face exactly at the limit (a 45-degree ramp at max_slope 45) walkable.
    cos_limit = math.cos(math.radians(max_slope)) - 1e-9
    keep = np.zeros(len(faces), bool)
    for k, face in enumerate(faces):
        p = vertices[np.asarray(face)]
        p = p - p[0]
        n = np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0)
        norm = float(np.linalg.norm(n))
        keep[k] = norm > 0 and abs(n[axis]) >= cos_limit * norm
    return keep


class NavMesh:

    """Convex cells of a free space, with their adjacency.

    Parameters
    ----------
    vertices : array_like of shape (V, 2)
        The vertex table, in map units.
    cells : sequence of sequences of int
        Each cell's vertex ids, counter-clockwise (cells given clockwise are reversed).
    name : str, optional
        A label, passed on to :meth:`to_pmap`.

    Attributes
    ----------
    vertices : ndarray of shape (V, 2)
        Read-only.
    cells : tuple of int ndarrays
        ``cells[c]`` lists the vertex ids of cell ``c`` counter-clockwise.
    neighbours : tuple of int ndarrays
        ``neighbours[c][i]`` is the cell across the edge ``cells[c][i] -> cells[c][i + 1]``
        (wrapping around), or -1 where that edge is a wall.

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.datasets.load("office")
    >>> mesh = NavMesh.merged(NavMesh.triangulated(pmap))
    >>> mesh.n_cells < NavMesh.triangulated(pmap).n_cells
    True
    >>> bool(abs(mesh.area - pmap.free_space.area) < 1e-9 * pmap.free_space.area)
    True
    >>> int(mesh.locate([(2.0, 2.0)])[0]) >= 0
    True
    """

    def __init__(self, vertices: Any, cells: Sequence[Sequence[int]], *, name: str = "") -> None:
        v = _vertex_table(vertices)
        flat, start = _cell_table(cells, len(v))
        flat, across = _adjacency(v, flat, start)
        self.vertices = v
        self._flat, self._start = flat, start  # the cells as one table, for vector lookups
        self.cells = tuple(np.split(flat, start[1:-1])) if len(start) > 1 else ()
        self.neighbours = tuple(np.split(across, start[1:-1])) if len(start) > 1 else ()
        self.name = name

    # -- basic properties -----------------------------------------------------------------

    def __repr__(self) -> str:
        return f"NavMesh({self.n_cells} cells, {len(self.vertices)} vertices)"

    @property
    def n_cells(self) -> int:
        """Number of cells."""
        return len(self.cells)

    @cached_property
    def polygons(self) -> np.ndarray:
        """The cells as shapely Polygons, object ndarray of shape (n_cells,)."""
        polys = np.array([Polygon(self.vertices[c]) for c in self.cells], dtype=object)
        shapely.prepare(polys)
        return polys

    @property
    def area(self) -> float:
        """Total area of the cells."""
        return float(shapely.area(self.polygons).sum())

    @cached_property
    def centroids(self) -> np.ndarray:
        """Area centroids of the cells, ndarray of shape (n_cells, 2)."""
        out = shapely.get_coordinates(shapely.centroid(self.polygons))
        out.setflags(write=False)
        return out

    @cached_property
    def portals(self) -> np.ndarray:
        """Every portal once: int ndarray of shape (P, 4) of rows ``(cell, edge, other, _)``.

        Row ``(c, i, d, j)``: edge ``i`` of cell ``c`` is edge ``j`` of cell ``d`` (``c < d``).
        """
        rows = []
        for c, nb in enumerate(self.neighbours):
            for i, d in enumerate(nb.tolist()):
                if d > c:
                    a, b = self.edge(c, i)
                    j = self._edge_index(d, b, a)
                    rows.append((c, i, d, j))
        out = np.array(rows, dtype=np.int64).reshape(-1, 4)
        out.setflags(write=False)
        return out

    def portal_ends(self) -> np.ndarray:
        """The vertex ids ``(a, b)`` of every portal, in the order of :attr:`portals` (the
        edge ``a -> b`` of the lower cell): int ndarray of shape (P, 2)."""
        c, i = self.portals[:, 0], self.portals[:, 1]
        lo = self._start[c]
        n = self._start[c + 1] - lo
        return np.stack([self._flat[lo + i], self._flat[lo + (i + 1) % n]], axis=1)

    def portal_midpoints(self) -> np.ndarray:
        """The midpoint of every portal, in the order of :attr:`portals`: ndarray of shape
        (P, 2).

        Examples
        --------
        >>> mesh = NavMesh([(0, 0), (2, 0), (2, 2), (0, 2)], [[0, 1, 2], [0, 2, 3]])
        >>> mesh.portal_midpoints().tolist()
        [[1.0, 1.0]]
        """
        ends = self.portal_ends()
        return 0.5 * (self.vertices[ends[:, 0]] + self.vertices[ends[:, 1]])

    @cached_property
    def _portal_table(self) -> tuple[np.ndarray, np.ndarray]:
        """The portals of every cell in one array, cell by cell and increasing within a
        cell, and how many each cell has."""
        k = np.arange(len(self.portals), dtype=np.int64)
        owner = np.concatenate([self.portals[:, 0], self.portals[:, 2]])
        ids = np.concatenate([k, k])
        return ids[np.lexsort((ids, owner))], np.bincount(owner, minlength=self.n_cells)

    def cell_portals(self) -> list[np.ndarray]:
        """The portals of each cell, as increasing row numbers of :attr:`portals`."""
        ids, counts = self._portal_table
        return np.split(ids, np.cumsum(counts)[:-1]) if self.n_cells else []

    def portal_pairs(self) -> np.ndarray:
        """Every two portals of one cell: int ndarray of shape (M, 3) of rows ``(cell, p, q)``
        with ``p < q`` row numbers of :attr:`portals` (the edges of a portal graph).

        Examples
        --------
        >>> mesh = NavMesh([(0, 0), (2, 0), (2, 2), (0, 2), (1, 3)],
        ...                [[0, 1, 2], [0, 2, 3], [3, 2, 4]])
        >>> mesh.portal_pairs().tolist()
        [[1, 0, 1]]
        """
        ids, counts = self._portal_table
        first = np.concatenate([[0], np.cumsum(counts)[:-1]])
        rows = [np.empty((0, 3), np.int64)]
        # Cells with the same number of portals at once: their portal lists are the rows of
        # one matrix, and its column pairs are the cells' portal pairs.
        for n in np.unique(counts[counts > 1]).tolist():
            cells = np.flatnonzero(counts == n)
            table = ids[first[cells][:, None] + np.arange(n)]
            i, j = np.triu_indices(n, 1)
            rows.append(np.stack([np.repeat(cells, len(i)), table[:, i].ravel(),
                                  table[:, j].ravel()], axis=1))
        out = np.concatenate(rows)
        return out[np.lexsort((out[:, 2], out[:, 1], out[:, 0]))]

    def _edge_index(self, c: int, a: int, b: int) -> int:
        cell = self.cells[c]
        for i in range(len(cell)):
            if cell[i] == a and cell[(i + 1) % len(cell)] == b:
                return i
        raise KeyError((c, a, b))

    def edge(self, cell: int, i: int) -> tuple[int, int]:
        """Vertex ids ``(a, b)`` of edge ``i`` of a cell (counter-clockwise in the cell)."""
        c = self.cells[cell]
        return int(c[i]), int(c[(i + 1) % len(c)])

    # -- point location -------------------------------------------------------------------

    @cached_property
    def locator(self) -> Locator:
        """The compiled point-location structure (:mod:`~polyplan.meshes.point_location`), built
        on first use."""
        return build_locator(self.vertices, self._flat, self._start, self.tolerance)

    @cached_property
    def tolerance(self) -> float:
        """Absolute tolerance of point location: ``EPS`` times the mesh's extent."""
        if not len(self.vertices):
            return EPS
        ext = float(np.max(np.ptp(self.vertices, axis=0)))
        return EPS * max(ext, 1.0)

    def locate(self, points: Any) -> np.ndarray:
        """The cell holding each point, -1 outside the mesh.

        A point on an edge or a vertex shared by several cells goes to the one with the
        smallest index; a point within ``tolerance`` of a cell counts as on it.

        Parameters
        ----------
        points : array_like of shape (N, 2) or (2,)

        Returns
        -------
        int ndarray of shape (N,)

        Examples
        --------
        >>> import polyplan
        >>> mesh = NavMesh.triangulated(polyplan.datasets.load("office"))
        >>> mesh.locate([(2.0, 2.0), (-5.0, 0.0)]).tolist()[1]
        -1
        """
        return locate_points(self.locator, _points(points))[0]

    def locate_all(self, points: Any) -> tuple[np.ndarray, list[list[int]]]:
        """Like :meth:`locate`, plus the list of every cell holding each point."""
        best, ptr, hits = locate_points(self.locator, _points(points))
        found = hits.tolist()
        bounds = ptr.tolist()
        return best, [found[a:b] for a, b in zip(bounds[:-1], bounds[1:])]

    def locate_ends(self, start: np.ndarray, goal: np.ndarray, pmap: PolygonMap | None = None
                    ) -> tuple[list[int], list[list[int]]]:
        """The cells of a query's start and goal (:meth:`locate_all`).

        The cells cover the map's closed free space to its tolerance, so a mesh planner
        needs no other test of its query points: with ``pmap``, an end in no cell is checked
        against the map, whose message says where it lies (inside obstacle 3, ...).

        Returns
        -------
        cells : [int, int]
            The cell of each end with the smallest index.
        hits : [list of int, list of int]
            Every cell holding each end.

        Raises
        ------
        InvalidQueryError
            When an end lies in no cell: outside the map's free space (named by ``pmap``),
            or in it but where the mesh does not cover it.
        """
        cells, hits = self.locate_all([start, goal])
        for role, p, c in zip(("start", "goal"), (start, goal), cells.tolist(), strict=True):
            if c < 0:
                if pmap is not None:
                    pmap.check_point(p, role)
                raise InvalidQueryError(f"{role} lies in free space but in no cell of the "
                                        "mesh; is the mesh built for this map?")
        return cells.tolist(), hits

    # -- checks ---------------------------------------------------------------------------

    def validate(self) -> None:
        """Check the mesh; raise :class:`~polyplan.InvalidMapError` naming the first problem.

        Checked: every cell is convex and counter-clockwise (collinear vertices allowed; the
        sine of a turn may be -1e-9), has positive area, the adjacency is symmetric, and
        every portal is an edge of both cells with the same two end points.

        Examples
        --------
        >>> NavMesh([(0, 0), (2, 0), (1, 0.5), (1, 2)], [[0, 1, 2, 3]]).validate()
        Traceback (most recent call last):
        ...
        polyplan.errors.InvalidMapError: cell 0 is not convex at vertex 2
        """
        v = self.vertices
        for ci, c in enumerate(self.cells):
            p = v[c]
            n = len(c)
            for k in range(n):
                cr = cross(p[k - 1], p[k], p[(k + 1) % n])
                scale = max(math.dist(p[k - 1], p[k]) * math.dist(p[k], p[(k + 1) % n]), 1e-300)
                if cr / scale < -1e-9:
                    raise InvalidMapError(f"cell {ci} is not convex at vertex {int(c[k])}")
            if self.polygons[ci].area <= 0:
                raise InvalidMapError(f"cell {ci} has no area")
            for i, d in enumerate(self.neighbours[ci].tolist()):
                if d < 0:
                    continue
                a, b = self.edge(ci, i)
                try:
                    j = self._edge_index(d, b, a)
                except KeyError:
                    raise InvalidMapError(f"portal {i} of cell {ci} is not an edge of cell "
                                          f"{d}") from None
                if self.neighbours[d][j] != ci:
                    raise InvalidMapError(f"adjacency of cells {ci} and {d} is not symmetric")

    # -- constructors ---------------------------------------------------------------------

    def prepare(self) -> NavMesh:
        """Build the table that point location reads (the bucket grid of
        :mod:`polyplan.meshes.point_location`) now rather than on first use; returns the
        mesh. A planner calls it in its constructor, so that no query builds anything."""
        _ = self.locator
        return self

    @classmethod
    def for_planner(cls, pmap: PolygonMap, mesh: NavMesh | None) -> NavMesh:
        """The mesh a mesh-based planner runs on, prepared (:meth:`prepare`): ``mesh``
        itself, checked, or by default the merged constrained Delaunay triangulation of
        ``pmap``.

        Raises
        ------
        InvalidMapError
            When ``mesh`` does not cover ``pmap``'s free space: the total area of its cells,
            or the bounding box of its vertices, differs from the free space's by more than
            the tolerance (the larger of the map's and the mesh's, :attr:`tolerance`; for
            the area, a band that wide along the free space's boundary). A planner on a
            mesh of another map would return paths through obstacles.

        Examples
        --------
        >>> import polyplan
        >>> pmap = polyplan.datasets.load("office")
        >>> square = polyplan.PolygonMap([(0, 0), (30, 0), (30, 20), (0, 20)])
        >>> NavMesh.for_planner(pmap, NavMesh.from_pmap(square))
        Traceback (most recent call last):
        ...
        polyplan.errors.InvalidMapError: the mesh NavMesh(1 cells, 4 vertices) does not cover ...
        """
        if mesh is None:
            return cls.from_pmap(pmap).prepare()
        if not isinstance(mesh, NavMesh):
            raise option_error("mesh", "a polyplan.NavMesh or None", mesh,
                               "build one with NavMesh.from_pmap(pmap)")
        mesh.prepare()
        mesh._check_covers(pmap)
        return mesh

    def _check_covers(self, pmap: PolygonMap) -> None:
        """Raise :class:`~polyplan.InvalidMapError` unless the cells cover ``pmap``'s free
        space, judged by area and bounds (:meth:`for_planner`). Both are sums and extremes
        the mesh has at hand, so the check costs far less than the planner's build; an
        overlay of the cells on the free space would cost more than the build itself."""
        free = pmap.free_space
        tol = max(pmap.tolerance, self.tolerance)
        fix = ("build the mesh from this map (NavMesh.from_pmap(pmap)), or the map from the "
               "mesh (mesh.to_pmap())")
        head = f"the mesh {self!r} does not cover the free space of {pmap!r}"
        # Rounding the boundary by up to tol moves the area by up to tol per unit of
        # boundary length; the relative term covers the rounding of the sums themselves.
        area, want = self.area, float(free.area)
        slack = tol * float(free.length) + EPS * want
        if not abs(area - want) <= slack:
            raise InvalidMapError(f"{head}: its cells' area is {area:.9g}, the free space's "
                                  f"{want:.9g} (tolerance {slack:.3g}); {fix}")
        # The cells' vertices: a table may hold vertices that no cell uses.
        used = self.vertices[np.concatenate(self.cells)] if self.n_cells else self.vertices
        got = tuple(used.min(axis=0).tolist() + used.max(axis=0).tolist()) if len(used) else ()
        bounds = tuple(float(b) for b in free.bounds)
        if len(got) != 4 or max(abs(a - b) for a, b in zip(got, bounds)) > tol:
            shown = ", ".join(f"{b:.9g}" for b in got)
            raise InvalidMapError(f"{head}: its cells span ({shown}), the free space "
                                  f"({', '.join(f'{b:.9g}' for b in bounds)}) (tolerance "
                                  f"{tol:.3g}); {fix}")

    @classmethod
    def triangulated(cls, pmap: PolygonMap) -> NavMesh:
        """Constrained Delaunay triangulation of the free space, one triangle per cell
        (:func:`polyplan.meshes.builders.triangulate`).

        Examples
        --------
        >>> import polyplan
        >>> mesh = NavMesh.triangulated(polyplan.datasets.load("office"))
        >>> {len(c) for c in mesh.cells}
        {3}
        """
        verts, cells = triangulate(pmap)
        return cls(verts, cells, name=pmap.name)

    @classmethod
    def merged(cls, mesh: NavMesh) -> NavMesh:
        """Hertel--Mehlhorn merging of a mesh's cells into larger convex cells
        (:func:`polyplan.meshes.builders.merge`).

        Examples
        --------
        >>> import polyplan
        >>> tri = NavMesh.triangulated(polyplan.datasets.load("office"))
        >>> NavMesh.merged(tri).n_cells < tri.n_cells
        True
        """
        return cls(mesh.vertices, merge(mesh.vertices, mesh.cells), name=mesh.name)

    @classmethod
    def trapezoidal(cls, pmap: PolygonMap) -> NavMesh:
        """Vertical trapezoidal decomposition of the free space
        (:func:`polyplan.meshes.builders.trapezoids`).

        Every cell has vertical left and right sides (a side may shrink to a point) and
        straight top and bottom edges; vertices of neighbours on a shared vertical line are
        inserted into the sides, so cells meet edge to edge.

        Examples
        --------
        >>> import polyplan
        >>> mesh = NavMesh.trapezoidal(polyplan.datasets.load("office"))
        >>> mesh.n_cells > 0
        True
        """
        verts, cells = trapezoids(pmap)
        return cls(verts, cells, name=pmap.name)

    @classmethod
    def from_pmap(cls, pmap: PolygonMap) -> NavMesh:
        """The default mesh of a map: the merged constrained Delaunay triangulation."""
        return cls.merged(cls.triangulated(pmap))

    # -- conversions ----------------------------------------------------------------------

    def to_pmap(self) -> PolygonMap:
        """The free space covered by the cells, as a :class:`~polyplan.PolygonMap`.

        Examples
        --------
        >>> import polyplan
        >>> pmap = polyplan.datasets.load("office")
        >>> back = NavMesh.triangulated(pmap).to_pmap()
        >>> bool(abs(back.free_space.area - pmap.free_space.area) < 1e-9)
        True
        """
        free = shapely.union_all(self.polygons)
        return PolygonMap.from_free_space(free, name=self.name)

    def triangles(self) -> np.ndarray:
        """Fan triangulation of every cell: int ndarray of shape (T, 3) of vertex ids.

        Vertices where a cell does not turn (collinear, such as the wall points of
        trapezoids, or within :attr:`tolerance` of the line through their neighbours) are
        left out of its triangles, so no triangle has zero area, and none is turned over by
        the rounding of a vertex that lies on a straight side; a cell of n corners gives
        n - 2 triangles.

        Examples
        --------
        >>> mesh = NavMesh([(0, 0), (1, 0), (2, 1e-12), (2, 1), (0, 1)], [[0, 1, 2, 3, 4]])
        >>> mesh.triangles().tolist()
        [[0, 2, 3], [0, 3, 4]]
        """
        out = []
        v = self.vertices
        tol = self.tolerance
        for c in self.cells:
            c = c.tolist()
            n = len(c)
            # |cross| / |next - prev| is the distance of the vertex from its neighbours' line.
            corners = [c[k] for k in range(n)
                       if abs(cross(v[c[k - 1]], v[c[k]], v[c[(k + 1) % n]]))
                       > tol * math.dist(v[c[k - 1]], v[c[(k + 1) % n]])]
            out.extend((corners[0], corners[k], corners[k + 1])
                       for k in range(1, len(corners) - 1))
        return np.asarray(out, dtype=np.int64).reshape(-1, 3)

    @classmethod
    def _from_faces(cls, vertices: Any, faces: Sequence[Sequence[int]], name: str, *,
                    path: PathLike | None = None, lines: Sequence[int] | None = None
                    ) -> NavMesh:
        """Cells from polygon faces over vertices in 3-D lying in a plane z = const.

        z is dropped and vertices at the same (x, y) are merged (in the order they first
        occur, so a file without duplicates keeps its vertex ids); a face's repeated
        consecutive vertices are merged, and faces of no area are dropped. A face that
        cannot be a cell raises :class:`~polyplan.InvalidMapError` naming ``path`` and the
        face's line (from ``lines``).
        """
        xy = np.asarray(vertices, dtype=float).reshape(len(vertices), -1)[:, :2]
        _, first, inverse = np.unique(xy, axis=0, return_index=True, return_inverse=True)
        rank = np.empty(len(first), np.int64)
        rank[np.argsort(first)] = np.arange(len(first))
        table = xy[np.sort(first)]
        # Whole arrays at once, as in _adjacency: an exported mesh has tens of thousands of
        # faces.
        if isinstance(faces, np.ndarray) and faces.ndim == 2:  # trimesh's triangles
            sizes = np.full(len(faces), faces.shape[1], np.int64)
            given = faces.reshape(-1).astype(np.int64)
        else:
            sizes = np.array([len(f) for f in faces], np.int64)
            given = np.fromiter((i for f in faces for i in f), np.int64, count=int(sizes.sum()))
        flat = rank[inverse.reshape(-1)][given]
        _, face_of, nxt = _slots(sizes)
        keep_slot = flat != flat[nxt]
        flat, face_of = flat[keep_slot], face_of[keep_slot]
        sizes = np.bincount(face_of, minlength=len(sizes))
        start, _, nxt = _slots(sizes)
        # The area relative to a corner (see _adjacency).
        first_of = np.repeat(start[:-1], sizes)
        p = table[flat] - table[flat[first_of]]
        area2 = np.zeros(len(sizes))
        np.add.at(area2, face_of, p[:, 0] * p[nxt, 1] - p[nxt, 0] * p[:, 1])
        origin = np.flatnonzero((sizes >= 3) & (area2 != 0)).tolist()  # the face of each cell
        rings = np.split(flat, start[1:-1]) if len(sizes) else []
        keep = [rings[f] for f in origin]
        try:
            return cls(table, keep, name=name)
        except _CellError as exc:
            if path is None:
                raise
            f = origin[exc.cell]
            line = lines[f] if lines is not None else None
            raise InvalidMapError(f"{where(path, line)}: face {f}: {exc}") from None

    def to_trimesh(self):
        """A :class:`trimesh.Trimesh` view: the vertices at z = 0, cells fan-triangulated.

        Built with ``process=False`` so vertex ids stay those of the mesh.

        Examples
        --------
        >>> import polyplan
        >>> tm = NavMesh.triangulated(polyplan.datasets.load("office")).to_trimesh()
        >>> float(tm.vertices[:, 2].max())
        0.0
        """
        import trimesh

        v3 = np.column_stack([self.vertices, np.zeros(len(self.vertices))])
        return trimesh.Trimesh(vertices=v3, faces=self.triangles(), process=False)

    @classmethod
    def from_trimesh(cls, tm: Any, *, name: str = "") -> NavMesh:
        """A mesh from a :class:`trimesh.Trimesh` lying in a plane z = const.

        Every face becomes a triangle cell (duplicate vertices are merged first, and
        zero-area faces dropped); use :meth:`merged` for larger cells.
        """
        return cls._from_faces(tm.vertices, tm.faces, name)

    def to_obj(self, path: PathLike) -> None:
        """Write the mesh as Wavefront OBJ (z = 0), one polygon face per cell
        (:func:`polyplan.io.obj.encode_obj`); :meth:`from_obj` reads back the same mesh.

        Examples
        --------
        >>> import tempfile, pathlib, polyplan
        >>> mesh = NavMesh.merged(NavMesh.triangulated(polyplan.datasets.load("office")))
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "office.obj"
        >>> mesh.to_obj(path)
        >>> back = NavMesh.from_obj(path)
        >>> back.n_cells == mesh.n_cells, bool((back.vertices == mesh.vertices).all())
        (True, True)
        """
        comment = (f"navigation mesh {self.name or ''}: {len(self.vertices)} vertices, "
                   f"{self.n_cells} convex cells (faces), counter-clockwise, z = 0")
        write_bytes(path, encode_obj(self.vertices, self.cells, comment=comment), "OBJ mesh")

    @classmethod
    def from_obj(cls, path: PathLike, *, up: str = "z", max_slope: float | None = None
                 ) -> NavMesh:
        """Read an OBJ mesh as a navigation mesh: one cell per face, as the file lists it,
        projected to the ground plane.

        With ``up="z"`` the ground plane is (x, y); game and Recast/Detour meshes are Y-up,
        read with ``up="y"``: the ground plane is then (x, -z), which keeps a face that is
        counter-clockwise seen from above counter-clockwise on the map. With ``max_slope``
        only the walkable faces are kept, those whose normal lies within ``max_slope``
        degrees of the up axis (either way up, since OBJ windings vary): walls and steep
        slopes go. Vertices at the same ground point are merged, and faces of no area
        dropped (:meth:`from_trimesh` does the same); faces given clockwise are reversed.
        Faces must be convex for the planners (:meth:`validate` checks); use :meth:`merged`
        on a triangle mesh for larger cells. Walkable faces above one another (a bridge, a
        second storey) cannot share one ground plane: split such meshes by level first.

        Parameters
        ----------
        path : str or Path
        up : {"z", "y"}, default "z"
            The up axis of the file.
        max_slope : float, optional
            Steepest walkable face, in degrees in [0, 90] (Recast's default is 45); by
            default every face is kept.

        Raises
        ------
        InvalidMapError
            For a malformed file (:func:`polyplan.io.obj.decode_obj`) or a face that cannot
            be a cell (one that repeats a vertex, or holds an edge of another face in the
            same direction), naming the file and the line; also when no face is walkable.
        InvalidOptionError
            For another ``up`` or a ``max_slope`` outside [0, 90].

        Examples
        --------
        >>> import tempfile, pathlib
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "square.obj"
        >>> _ = path.write_text("v 0 0 0\\nv 1 0 0\\nv 1 1 0\\nv 0 1 0\\nf 1 2 3 4\\n")
        >>> NavMesh.from_obj(path)
        NavMesh(1 cells, 4 vertices)
        """
        up = check_choice("up", up, ("z", "y"))
        if max_slope is not None:
            max_slope = check_number("max_slope", max_slope, minimum=0)
            if max_slope > 90:
                raise option_error("max_slope", "an angle in degrees in [0, 90]", max_slope)
        data = decode_obj(path)
        v = data.vertices
        ground = v[:, :2] if up == "z" else np.column_stack([v[:, 0], -v[:, 2]])
        faces, lines = data.faces, data.lines
        if max_slope is not None and faces:
            keep = _walkable(v, faces, 2 if up == "z" else 1, max_slope)
            faces = [f for f, k in zip(faces, keep, strict=True) if k]
            lines = [n for n, k in zip(lines, keep, strict=True) if k]
            if not faces:
                raise InvalidMapError(f"{where(path)}: no face is within max_slope "
                                      f"{max_slope:g} degrees of the {up} axis; is up={up!r} "
                                      "the file's up axis?")
        return cls._from_faces(ground, faces, Path(path).stem, path=path, lines=lines)

    @classmethod
    def from_polyanya(cls, path: PathLike, *, repair: bool = False,
                      tolerance: float | None = None) -> NavMesh:
        """Read a Polyanya mesh file, format version 2 (:mod:`polyplan.io.polyanya_mesh`).

        The vertex records' polygon lists are checked but not used: the adjacency is rebuilt
        from the cells, and checked against the file's neighbour lists.

        Meshes that other tools export can carry the marks of rounding: vertices written
        to the same point, and slivers (cells of no width, often turned clockwise by the
        rounding, so that they overlap their neighbours). As written they are rejected;
        with ``repair=True`` they are mended:

        * vertices at the same point become one vertex, and a cell's repeated consecutive
          vertex one corner;
        * a *sliver*, a cell whose vertices all lie within ``tolerance`` of the line of its
          longest edge, is dropped; those of its vertices that other cells use are inserted
          into the edges of the cells across it that they lie on (within ``tolerance``),
          and moved onto them, so that the cells on its two sides meet edge to edge (a
          vertex on a straight side is allowed). Vertices move by at most ``tolerance``;
        * a cell given clockwise is reversed (as without repair);
        * the neighbour lists are checked only for the cells that the repair left as they
          were (the others name cells that are gone);
        * every cell must then be convex (as :meth:`validate` judges it).

        Parameters
        ----------
        path : str or Path
        repair : bool, default False
            Mend the rounding marks above instead of rejecting the file.
        tolerance : float, optional
            With ``repair``: the width below which a cell is a sliver, in map units. By
            default the mesh's own :attr:`tolerance` (``EPS`` times its extent); a file
            whose writer rounded to ``d`` decimals needs about ``10 ** -d``.

        Returns
        -------
        NavMesh

        Raises
        ------
        InvalidMapError
            When the file is malformed (:func:`~polyplan.io.polyanya_mesh.decode_polyanya_mesh`),
            a polygon cannot be a cell (an edge shared in the same direction, a vertex listed
            twice), or its neighbour list disagrees with the shared edges; with ``repair``
            also when a polygon still overlaps another after the repair (with its width, to
            compare with ``tolerance``) or is not convex. The message names the file and the
            line of the polygon.
        InvalidOptionError
            When ``repair`` is not a bool, or ``tolerance`` is not a number > 0 (or is given
            without ``repair``).

        Examples
        --------
        >>> import tempfile, pathlib
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "square.mesh"
        >>> _ = path.write_text("mesh 2\\n4 1\\n0 0 1 0\\n1 0 1 0\\n1 1 1 0\\n0 1 1 0\\n"
        ...                     "4 0 1 2 3 -1 -1 0 -1\\n")
        >>> NavMesh.from_polyanya(path)
        Traceback (most recent call last):
        ...
        polyplan.errors.InvalidMapError: ...square.mesh line 7: polygon 0 lists the neighbours
        -1 -1 0 -1, but its shared edges give -1 -1 -1 -1

        Two squares with a sliver between them: the triangle (1, 0), (1, 0.5), (1, 1) has
        no area, and the rounding of its middle vertex to x = 1 - 1e-13 turns it clockwise,
        so that it overlaps the left square. Repaired, the sliver is gone and its middle
        vertex lies on the left square's side, which meets the two cells on the right.

        >>> _ = path.write_text("mesh 2\\n7 4\\n0 0 0\\n1 0 0\\n2 0 0\\n2 1 0\\n1 1 0\\n"
        ...                     "0 1 0\\n0.9999999999999 0.5 0\\n"
        ...                     "4 0 1 4 5 -1 -1 1 -1\\n3 1 6 4 0 2 3\\n"
        ...                     "3 1 2 6 1 -1 3\\n4 6 2 3 4 1 2 -1 -1\\n")
        >>> NavMesh.from_polyanya(path)
        Traceback (most recent call last):
        ...
        polyplan.errors.InvalidMapError: ...square.mesh line 11: cell 1 holds the edge (1, 4)
        of cell 0 too; cells must not overlap
        >>> mesh = NavMesh.from_polyanya(path, repair=True)
        >>> mesh.n_cells, mesh.cells[0].tolist(), mesh.neighbours[0].tolist()
        (3, [0, 1, 6, 4, 5], [-1, 1, 2, -1, -1])
        """
        repair = check_flag("repair", repair)
        if tolerance is not None:
            if not repair:
                raise option_error("tolerance", "None without repair=True", tolerance,
                                   "pass repair=True to mend slivers narrower than it")
            tolerance = check_number("tolerance", tolerance, above=0,
                                     fix="give the width below which a cell is a sliver")
        data = decode_polyanya_mesh(path)
        name = Path(path).stem
        if not repair:
            try:
                mesh = cls(data.vertices, data.cells, name=name)
            except _CellError as exc:
                raise InvalidMapError(f"{where(path, data.lines[exc.cell])}: {exc}") from None
            # A clockwise polygon was reversed, and its neighbours with it.
            _check_neighbours(path, data, mesh, [(c, c) for c in range(mesh.n_cells)
                                                 if mesh.cells[c].tolist() == data.cells[c]])
            return mesh
        if tolerance is None:
            ext = float(np.max(np.ptp(data.vertices, axis=0))) if len(data.vertices) else 0.0
            tolerance = EPS * max(ext, 1.0)  # as NavMesh.tolerance
        fixed = _repair(data.vertices, data.cells, tolerance)
        try:
            mesh = cls(fixed.vertices, fixed.cells, name=name)
        except _CellError as exc:
            c = fixed.source[exc.cell]
            if exc.other is None:
                raise InvalidMapError(f"{where(path, data.lines[c])}: polygon {c}: {exc}"
                                      ) from None
            # Of the two, the narrower is the one rounding may have turned over.
            pair = sorted((_width(fixed.vertices[fixed.cells[k]]), fixed.source[k])
                          for k in (exc.cell, exc.other))
            (w, c), (_, d) = pair
            raise InvalidMapError(
                f"{where(path, data.lines[c])}: polygon {c} overlaps polygon {d} (they hold "
                f"one edge in the same direction); it is {w:.3g} wide, not narrower than the "
                f"tolerance {tolerance:g}, so it is no sliver that repair=True drops; pass "
                "the tolerance the file was rounded to") from None
        new = np.full(len(data.cells), -1, np.int64)
        new[fixed.source] = np.arange(len(fixed.source))
        # Cells the repair left alone keep their neighbours, unless one of them is gone.
        _check_neighbours(path, data, mesh, [
            (k, c) for k, c in enumerate(fixed.source)
            if not (fixed.changed[k] or fixed.flipped[k])
            and all(g < 0 or new[g] >= 0 for g in data.neighbours[c])], fixed.source)
        bad = _first_reflex(mesh)
        if bad is not None:
            k, v, depth = bad
            c = fixed.source[k]
            raise InvalidMapError(
                f"{where(path, data.lines[c])}: polygon {c} is not convex at vertex {v} (it "
                f"lies {depth:.3g} inside the line of its neighbours); repair=True mends "
                "only slivers, and the planners need convex cells: split the polygon")
        return mesh

    def to_polyanya(self, path: PathLike) -> None:
        """Write the mesh as a Polyanya mesh file, format version 2
        (:func:`polyplan.io.polyanya_mesh.encode_polyanya_mesh`).

        Each vertex lists the cells around it counter-clockwise, with -1 where an
        obstacle (or the outside) lies between two of them.
        """
        data = encode_polyanya_mesh(self.vertices, self.cells, self.neighbours)
        write_bytes(path, data, "Polyanya mesh")
