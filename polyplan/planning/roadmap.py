"""The shared graph layer: roadmap conventions, a CSR view, query overlays and compiled search.

Every roadmap in the toolkit is an undirected :class:`networkx.Graph` with integer node ids
``0..n-1``, node attribute ``"pos"`` = ``(x, y)``, edge attribute ``"weight"`` = Euclidean
length of the edge, and optional node attribute ``"kind"`` (one of :data:`KINDS`). It is frozen
after the build, so notebooks can draw it and benchmarks can count it without fear of changing
it.

Searches run on a :class:`RoadmapArrays` CSR view of that graph. A query attaches its start and
goal in an :class:`Overlay`: a few extra nodes and edges kept beside the base arrays, so the
graph is never copied or mutated. networkx remains the oracle in the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import networkx as nx
import numpy as np

from polyplan.core.result import GROW_CODE, Status
from polyplan.kernels.csr import best_first, csr_from_edges, search_capacity
from polyplan.kernels.paths import trace_parents

__all__ = [
    "KINDS",
    "make_roadmap",
    "check_roadmap",
    "RoadmapArrays",
    "Overlay",
    "SearchOutcome",
    "search",
    "distances_from",
]

#: Allowed values of the node attribute ``"kind"``.
KINDS = ("vertex", "voronoi", "centroid", "portal", "sample")


def make_roadmap(
    positions: np.ndarray,
    edges: np.ndarray,
    *,
    kind: str | np.ndarray | None = "vertex",
    attrs: dict[str, np.ndarray] | None = None,
) -> nx.Graph:
    """Build a frozen roadmap from node positions and an edge list.

    Parameters
    ----------
    positions : ndarray of shape (n, 2)
        Node positions; node ``i`` is at ``positions[i]``.
    edges : int ndarray of shape (m, 2)
        Undirected edges; weights are their Euclidean lengths.
    kind : str or array of str, optional
        The ``"kind"`` attribute of all nodes, or one per node.
    attrs : dict of name -> array of shape (n,), optional
        More node attributes.

    Returns
    -------
    networkx.Graph
        Frozen.

    Examples
    --------
    >>> g = make_roadmap(np.array([[0.0, 0.0], [3.0, 4.0]]), np.array([[0, 1]]))
    >>> g.edges[0, 1]["weight"], nx.is_frozen(g)
    (5.0, True)
    """
    pos = np.asarray(positions, dtype=float).reshape(-1, 2)
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    g = nx.Graph()
    kinds = [kind] * len(pos) if kind is None or isinstance(kind, str) else list(kind)
    bad = sorted({k for k in kinds if k is not None and k not in KINDS})
    if bad or len(kinds) != len(pos):
        raise ValueError(
            f"kind must be one of {KINDS} (one value, or one per node), got {bad or kind!r}"
        )
    for i, (x, y) in enumerate(pos.tolist()):
        data = {"pos": (x, y)}
        if kinds[i] is not None:
            data["kind"] = kinds[i]
        if attrs:
            for key, vals in attrs.items():
                data[key] = vals[i].item() if hasattr(vals[i], "item") else vals[i]
        g.add_node(i, **data)
    if len(e):
        w = np.hypot(*(pos[e[:, 0]] - pos[e[:, 1]]).T)
        g.add_weighted_edges_from(zip(e[:, 0].tolist(), e[:, 1].tolist(), w.tolist(), strict=True))
    return nx.freeze(g)


def check_roadmap(graph: nx.Graph, *, rtol: float = 1e-9) -> None:
    """Check that a graph follows the roadmap conventions; raise ``ValueError`` if not.

    Checked: undirected, integer node ids ``0..n-1``, every node has a ``"pos"`` pair, every
    ``"kind"`` is in :data:`KINDS`, and every ``"weight"`` equals the Euclidean distance
    between its end points to ``rtol``.
    """
    if graph.is_directed():
        raise ValueError("a roadmap must be an undirected networkx.Graph")
    n = graph.number_of_nodes()
    if set(graph.nodes) != set(range(n)):
        raise ValueError("roadmap node ids must be the integers 0..n-1")
    for u, data in graph.nodes(data=True):
        pos = data.get("pos")
        if pos is None or len(pos) != 2:
            raise ValueError(f"node {u} has no 'pos' = (x, y) attribute")
        if "kind" in data and data["kind"] not in KINDS:
            raise ValueError(f"node {u} has kind {data['kind']!r}; allowed: {KINDS}")
    for u, v, w in graph.edges(data="weight"):
        (x0, y0), (x1, y1) = graph.nodes[u]["pos"], graph.nodes[v]["pos"]
        d = math.hypot(x1 - x0, y1 - y0)
        if w is None or abs(w - d) > rtol * max(1.0, d):
            raise ValueError(f"edge ({u}, {v}) has weight {w!r}, but its length is {d!r}")


class RoadmapArrays(NamedTuple):
    """CSR view of a roadmap: what the compiled searches run on
    (:func:`polyplan.kernels.csr.best_first`).

    Attributes
    ----------
    indptr : int64 ndarray of shape (n + 1,)
    indices : int64 ndarray of shape (2m,)
    weights : float ndarray of shape (2m,)
    pos : float ndarray of shape (n, 2)
    """

    indptr: np.ndarray
    indices: np.ndarray
    weights: np.ndarray
    pos: np.ndarray

    @property
    def n(self) -> int:
        """Number of nodes."""
        return len(self.pos)

    @classmethod
    def from_graph(cls, graph: nx.Graph) -> RoadmapArrays:
        """The CSR view of a roadmap that follows the conventions."""
        n = graph.number_of_nodes()
        pos = np.array([graph.nodes[i]["pos"] for i in range(n)], dtype=float).reshape(n, 2)
        if graph.number_of_edges():
            u, v, w = (np.array(a) for a in zip(*graph.edges(data="weight"), strict=True))
        else:
            u = v = np.empty(0, np.int64)
            w = np.empty(0)
        return cls.from_edges(pos, np.column_stack([u, v]), w)

    @classmethod
    def from_edges(cls, pos: np.ndarray, edges: np.ndarray,
                   weights: np.ndarray | None = None) -> RoadmapArrays:
        """The CSR view from an undirected edge list (each edge given once); weights default
        to the Euclidean lengths."""
        pos = np.ascontiguousarray(pos, dtype=float).reshape(-1, 2)
        e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
        if weights is None:
            weights = np.hypot(*(pos[e[:, 0]] - pos[e[:, 1]]).T) if len(e) else np.empty(0)
        arrays = cls(*csr_from_edges(len(pos), e[:, 0], e[:, 1], weights), pos)
        for a in arrays:
            a.setflags(write=False)
        return arrays

    def with_weights(self, weights: np.ndarray) -> RoadmapArrays:
        """The same graph with other weights (one per CSR entry, ``inf`` hides an edge)."""
        # A read-only view, like the other arrays: the compiled search then has one
        # signature for every roadmap (a writable array would compile it again, 5 s).
        w = np.asarray(weights, dtype=float).view()
        w.setflags(write=False)
        return RoadmapArrays(self.indptr, self.indices, w, self.pos)


class Overlay:
    """Extra nodes and edges for one query, kept beside a base roadmap.

    Overlay node ``k`` gets id ``base.n + k``. Edges join overlay nodes to base nodes or to
    each other; their weights are Euclidean unless given (an arc is not its chord). The base
    arrays are never copied or changed.

    Parameters
    ----------
    base : RoadmapArrays
    points : array_like of shape (k, 2)
        Positions of the overlay nodes (typically start and goal).

    Examples
    --------
    >>> base = RoadmapArrays.from_graph(make_roadmap(np.array([[1.0, 1.0]]), np.empty((0, 2))))
    >>> ov = Overlay(base, [(0.0, 1.0), (2.0, 1.0)])
    >>> ov.link(0, [0]); ov.link(1, [0])
    >>> out = search(base, ov.node(0), ov.node(1), overlay=ov)
    >>> out.nodes, out.cost
    ([1, 0, 2], 2.0)
    """

    def __init__(self, base: RoadmapArrays, points) -> None:
        self.base = base
        self.pos = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
        self._src: list[np.ndarray] = []
        self._dst: list[np.ndarray] = []
        self._w: list[np.ndarray] = []

    def node(self, k: int) -> int:
        """Graph id of overlay node ``k``."""
        return self.base.n + k

    def link(self, k: int, nodes, weights=None) -> None:
        """Join overlay node ``k`` to the given graph ids (base or overlay), at Euclidean
        weights unless ``weights`` are given."""
        dst = np.asarray(nodes, dtype=np.int64).reshape(-1)
        src = np.full(len(dst), self.node(k), np.int64)
        if weights is None:  # the usual case, without link_pairs' conversions
            self._src.append(src)
            self._dst.append(dst)
            self._w.append(np.full(len(dst), np.nan))
        else:
            self.link_pairs(src, dst, weights)

    def link_pairs(self, src, dst, weights=None) -> None:
        """Join graph ids ``src[i]`` and ``dst[i]`` (at Euclidean weights unless given)."""
        src = np.asarray(src, dtype=np.int64).reshape(-1)
        dst = np.asarray(dst, dtype=np.int64).reshape(-1)
        # NaN marks a Euclidean weight: all of them are measured at once in arrays().
        w = np.full(len(src), np.nan) if weights is None else \
            np.broadcast_to(np.asarray(weights, dtype=float), src.shape)
        self._src.append(src)
        self._dst.append(dst)
        self._w.append(w)

    def position(self, ids) -> np.ndarray:
        """Positions of graph ids, base or overlay, shape (len(ids), 2)."""
        ids = np.asarray(ids, dtype=np.int64)
        out = np.empty((len(ids), 2))
        is_base = ids < self.base.n
        out[is_base] = self.base.pos[ids[is_base]]
        out[~is_base] = self.pos[ids[~is_base] - self.base.n]
        return out

    def arrays(self) -> RoadmapArrays:
        """The overlay edges as CSR arrays over all ``n + k`` ids, with ``pos`` holding the
        overlay nodes' positions."""
        total = self.base.n + len(self.pos)
        if self._src:
            src, dst, w = (np.concatenate(a) for a in (self._src, self._dst, self._w))
            euclid = np.isnan(w)
            if euclid.all():  # the usual case: no weight was given
                d = self.position(src) - self.position(dst)
                w = np.hypot(d[:, 0], d[:, 1])
            elif euclid.any():
                d = self.position(src[euclid]) - self.position(dst[euclid])
                w[euclid] = np.hypot(d[:, 0], d[:, 1])
        else:
            src = dst = np.empty(0, np.int64)
            w = np.empty(0)
        return RoadmapArrays(*csr_from_edges(total, src, dst, w), self.pos)


@dataclass(frozen=True)
class SearchOutcome:
    """What a roadmap search found.

    Attributes
    ----------
    status : Status
    nodes : list of int
        Graph ids from source to target (empty unless solved).
    cost : float
        Path cost (``inf`` unless solved).
    expansions, generated : int
        Nodes closed and nodes pushed.
    """

    status: Status
    nodes: list[int]
    cost: float
    expansions: int
    generated: int


def _extra(base: RoadmapArrays, overlay: Overlay | None) -> RoadmapArrays:
    if overlay is None:
        return RoadmapArrays(np.zeros(base.n + 1, np.int64), np.empty(0, np.int64),
                             np.empty(0), np.empty((0, 2)))
    return overlay.arrays()


def _best_first(base: RoadmapArrays, extra: RoadmapArrays, source: int, target: int,
                use_h: bool, max_exp: int) -> tuple:
    """:func:`~polyplan.kernels.csr.best_first`, run again on a larger open list until it
    has room enough (rare: it starts with room for every node once)."""
    capacity = search_capacity(base, extra)
    while True:
        out = best_first(base, extra, source, target, use_h, max_exp, capacity)
        if out[4] != GROW_CODE:
            return out
        capacity *= 4


def search(
    base: RoadmapArrays,
    source: int,
    target: int,
    *,
    overlay: Overlay | None = None,
    heuristic: bool = True,
    max_expansions: int | None = None,
) -> SearchOutcome:
    """Shortest path between two ids of a roadmap (plus overlay): A* or Dijkstra.

    Parameters
    ----------
    base : RoadmapArrays
    source, target : int
        Graph ids (overlay ids are ``base.n + k``).
    overlay : Overlay, optional
        Query-specific nodes and edges.
    heuristic : bool, default True
        A* with the Euclidean distance to the target (admissible because edge weights are
        at least the Euclidean lengths); ``False`` gives Dijkstra.
    max_expansions : int, optional
        Stop with ``Status.BUDGET_EXHAUSTED`` after this many expansions (None or -1: no
        budget).

    Returns
    -------
    SearchOutcome
    """
    g, parent, exp, gen, code = _best_first(base, _extra(base, overlay), int(source),
                                            int(target), bool(heuristic),
                                            -1 if max_expansions is None else
                                            int(max_expansions))
    status = Status.from_code(code)
    if status is not Status.SOLVED:
        return SearchOutcome(status, [], math.inf, int(exp), int(gen))
    nodes = trace_parents(parent, int(target)).tolist()
    return SearchOutcome(Status.SOLVED, nodes, float(g[target]), int(exp), int(gen))


def distances_from(base: RoadmapArrays, source: int, *,
                   overlay: Overlay | None = None) -> np.ndarray:
    """Dijkstra distances from ``source`` to every id (``inf`` where unreachable).

    Returns
    -------
    ndarray of shape (n + k,)
    """
    g, _, _, _, _ = _best_first(base, _extra(base, overlay), int(source), -1, False, -1)
    return g
