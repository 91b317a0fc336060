"""The shadow-casting scan: it never leaves out a corner that is seen, reports few that are
not, keeps to its bounds on ``f``, and grows its scratch when it runs out of room.

"Seen" is the exact segment predicate of the segment index (itself checked against shapely
in the visibility-graph tests), "tangent" the shared tangent test: the scan's promise is
stated in their terms, so it is checked by brute force over every candidate.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from helpers.benchdata import load_grid, requires_benchmarks
from helpers.corpus import get_map

import polyplan
from polyplan import PolygonMap
from polyplan.kernels.geometry import tangent_at
from polyplan.kernels.shadow_scan import (
    MARGIN_TOLERANCES,
    Corners,
    ScanScratch,
    View,
    grown_scan,
    new_scan,
    scan,
    scan_cells,
)

MAPS = ["random_12_2", "random_20_4", "random_30_6", "shipped_office", "u_obstacle",
        "collinear", "hole_touching_boundary", "touching_vertex"]


@functools.cache
def vectorised(name: str) -> PolygonMap:
    from gridbridge import vectorize

    return vectorize(load_grid(name))


def the_map(name: str) -> PolygonMap:
    return vectorised(name.removeprefix("movingai_")) if name.startswith("movingai_") \
        else get_map(name)


def run(pmap: PolygonMap, view: View, candidates: np.ndarray, bitangent: bool = True,
        sc: ScanScratch | None = None, after: int = -1) -> tuple[set[int], float, int]:
    """The scan's report (vertex ids, -1 for the goal), its next bound, and how often the
    scratch had to grow."""
    cells = scan_cells(pmap.ring_arrays.vertices, candidates.astype(np.int64),
                       pmap.segment_index.arrays)
    sc = new_scan() if sc is None else sc
    grew = 0
    while True:
        n, nxt = scan(view, pmap.ring_arrays, Corners(np.ascontiguousarray(pmap.convex)), cells,
                      pmap.segment_index.arrays, MARGIN_TOLERANCES * pmap.tolerance, sc,
                      bitangent, after)
        if n >= 0:
            return {int(c) for c in sc.out[:n]}, nxt, grew
        sc = grown_scan(sc)
        grew += 1


def tangent(pmap: PolygonMap, o, c: int) -> bool:
    """Whether the line from point ``o`` to vertex ``c`` is tangent at ``c``."""
    v, p, n = pmap.vertices, pmap.vertex_prev, pmap.vertex_next
    return tangent_at(float(o[0]), float(o[1]), *v[c], *v[p[c]], *v[n[c]], pmap.tolerance)


def seen(pmap: PolygonMap, o, ids: np.ndarray) -> np.ndarray:
    """Ids among ``ids`` whose vertex the point ``o`` sees (exact predicate)."""
    v = pmap.vertices[ids]
    return ids[pmap.segment_index.free(np.broadcast_to(o, v.shape), v)]


def point_view(o) -> View:
    """A point's unbounded view with no goal (the goal is the point itself)."""
    x, y = float(o[0]), float(o[1])
    return View(x, y, -1, x, y, x, y, 0.0, -np.inf, np.inf)


def corner_view(pmap: PolygonMap, c: int) -> View:
    x, y = (float(a) for a in pmap.vertices[c])
    return View(x, y, c, x, y, x, y, 0.0, -np.inf, np.inf)


@pytest.mark.parametrize("name", MAPS)
def test_point_scans_report_every_seen_tangent_corner(name):
    pmap = the_map(name)
    corners = np.flatnonzero(pmap.convex)
    wanted = reported = 0
    for o in pmap.sample_free(25, seed=4):
        got, nxt, _ = run(pmap, point_view(o), corners)
        got.discard(-1)
        want = {int(c) for c in seen(pmap, o, corners) if tangent(pmap, o, c)}
        assert want <= got, f"from {o.tolist()} missed {sorted(want - got)}"
        assert all(tangent(pmap, o, c) for c in got)
        assert nxt == math.inf  # nothing lies beyond an unbounded view
        wanted += len(want)
        reported += len(got)
    assert wanted > 0 and reported <= 1.5 * wanted + 10


@pytest.mark.parametrize("name", MAPS + [
    pytest.param("movingai_random-32-32-10", marks=requires_benchmarks)])
def test_corner_scans_report_every_seen_bitangent_corner(name):
    pmap = the_map(name)
    corners = np.flatnonzero(pmap.convex)
    v = pmap.vertices
    wanted = reported = 0
    for c in corners:
        got, _, _ = run(pmap, corner_view(pmap, int(c)), corners)
        got.discard(-1)
        want = {int(d) for d in seen(pmap, v[c], corners[corners != c])
                if tangent(pmap, v[c], d) and tangent(pmap, v[d], c)}
        assert want <= got, f"from corner {v[c].tolist()} missed {sorted(want - got)}"
        assert c not in got
        assert all(tangent(pmap, v[c], d) and tangent(pmap, v[d], c) for d in got)
        wanted += len(want)
        reported += len(got)
    assert wanted > 0 and reported <= 1.5 * wanted + 10


@pytest.mark.parametrize("name", ["random_12_2", "random_20_4", "shipped_office", "collinear",
                                  "hole_touching_boundary"])
def test_unfiltered_scans_report_every_seen_vertex(name):
    """With ``bitangent=False`` over all vertices: every vertex a vertex sees."""
    pmap = the_map(name)
    v = pmap.vertices
    everything = np.arange(len(v))
    not_tangent = 0
    for c in everything:
        got, _, _ = run(pmap, corner_view(pmap, int(c)), everything, bitangent=False)
        got.discard(-1)
        want = set(seen(pmap, v[c], everything[everything != c]).tolist())
        assert want <= got, f"from vertex {v[c].tolist()} missed {sorted(want - got)}"
        not_tangent += sum(not (tangent(pmap, v[c], d) and tangent(pmap, v[d], c)) for d in got)
    assert not_tangent > 0  # the tangent filter is really off


@pytest.mark.parametrize("name", ["random_20_4", "random_30_6", "shipped_office"])
def test_bounded_scans_keep_to_their_f_window(name):
    """A view from ``o`` at cost ``g`` towards goal ``t`` reports exactly what it must of the
    corners whose ``f = g + |oc| + |ct|`` lies in ``(done, upto]``, and its next bound is a
    lower bound of what lies beyond."""
    pmap = the_map(name)
    corners = np.flatnonzero(pmap.convex)
    v = pmap.vertices
    pts = pmap.sample_free(16, seed=8)
    checked = 0
    for o, t in zip(pts[0::2], pts[1::2]):
        vis = [int(c) for c in seen(pmap, o, corners) if tangent(pmap, o, c)]
        f = {c: 1.5 + math.dist(o, v[c]) + math.dist(v[c], t) for c in vis}
        if len(f) < 4:
            continue
        fs = sorted(f.values())
        # Bounds halfway between two corners' f: rounding decides no corner's side.
        q, h = len(fs) // 4, len(fs) // 2
        done, upto = (fs[q] + fs[q + 1]) / 2, (fs[h] + fs[h + 1]) / 2
        view = View(float(o[0]), float(o[1]), -1, float(o[0]), float(o[1]), float(t[0]),
                    float(t[1]), 1.5, done, upto)
        got, nxt, _ = run(pmap, view, corners)
        goal_seen = bool(pmap.segment_index.free(o[None], t[None])[0])
        goal_f = 1.5 + math.dist(o, t)
        if goal_seen and goal_f > done:
            assert -1 in got  # the goal is reported when seen, whatever its f
        got.discard(-1)
        want = {c for c, fc in f.items() if done < fc <= upto}
        assert want <= got
        for c in got:
            fc = 1.5 + math.dist(o, v[c]) + math.dist(v[c], t)
            assert done < fc <= upto
        beyond = [fc for fc in f.values() if fc > upto]
        assert upto < nxt <= min(beyond, default=math.inf)
        checked += 1
    assert checked >= 4


@pytest.mark.parametrize("bitangent", [True, False])
def test_after_keeps_only_the_later_candidates(bitangent):
    pmap = the_map("random_20_4")
    candidates = np.flatnonzero(pmap.convex) if bitangent else np.arange(len(pmap.vertices))
    kept = 0
    for c in candidates:
        every, _, _ = run(pmap, corner_view(pmap, int(c)), candidates, bitangent)
        later, _, _ = run(pmap, corner_view(pmap, int(c)), candidates, bitangent, after=int(c))
        every.discard(-1)
        later.discard(-1)
        assert later == {d for d in every if d > c}
        kept += len(later)
    assert kept > 0


def test_full_scratch_makes_the_scan_ask_for_more_room():
    """Fresh scratch is small: a scan from open ground on a large map runs out of room, asks
    for more (-1) and, rerun on the grown copies, reports what a roomy scratch reports."""
    pmap = polyplan.datasets.load("large")
    corners = np.flatnonzero(pmap.convex)
    roomy = new_scan()
    for _ in range(4):
        roomy = grown_scan(roomy)
    for o in pmap.sample_free(3, seed=1):
        got, _, grew = run(pmap, point_view(o), corners)
        want, _, again = run(pmap, point_view(o), corners, sc=roomy)
        assert grew > 0 and again == 0
        assert got == want and len(want) > 8


@pytest.mark.parametrize("name", ["random_30_6", "shipped_office"])
def test_scan_cells_bucket_the_candidates_and_sum_them_up_the_pyramid(name):
    pmap = the_map(name)
    seg = pmap.segment_index.arrays
    corners = np.flatnonzero(pmap.convex).astype(np.int64)
    cells = scan_cells(pmap.vertices, corners, seg)
    x0, y0, cw, ch, nx, ny = seg.grid
    nx, ny = int(nx), int(ny)
    v = pmap.vertices[corners]
    ix = np.clip(np.floor((v[:, 0] - x0) / cw).astype(int), 0, nx - 1)
    iy = np.clip(np.floor((v[:, 1] - y0) / ch).astype(int), 0, ny - 1)
    want = np.bincount(iy * nx + ix, minlength=nx * ny)
    assert (np.diff(cells.ptr) == want).all()
    assert sorted(cells.corners.tolist()) == sorted(corners.tolist())
    for k in range(nx * ny):
        inside = cells.corners[cells.ptr[k]:cells.ptr[k + 1]]
        assert set(inside.tolist()) == set(corners[iy * nx + ix == k].tolist())
    total = int(seg.start[-1]) + len(corners)
    levels = len(cells.off) - 1
    for lv in range(levels):
        assert cells.blocks[cells.off[lv]:cells.off[lv + 1]].sum() == total
    assert cells.off[levels] - cells.off[levels - 1] == 1  # one block on top
