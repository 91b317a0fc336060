"""Navigation-mesh planners against the visibility graph, and a Polyanya mesh.

Part 1, polygon maps: random worlds (``polyplan.random_world`` with 50 and 200 obstacles) and
the shipped ``cluttered`` map. Every planner answers the same seeded queries, in one process:

* ``visibility_graph``: ``VisibilityGraph(pmap)``, the exact reference lengths;
* ``goal_field``: ``GoalField(pmap)``; for each of a few seeded goals, the field build (the
  first query to the goal) and then the median query over many seeded starts to that goal;
* ``funnel``: ``Funnel(pmap)`` (merged constrained Delaunay mesh, A* over portals, funnel);
* ``cell_decomposition``: ``CellDecomposition(pmap)`` (trapezoids, centroid/midpoint roadmap);
* ``polyanya``: ``polyplan.Polyanya(pmap)`` on the same default mesh
  as ``funnel``;
* ``extremitypathfinder`` (if installed): ``PolygonEnvironment``, reduced visibility graph.

Printed per map and planner: build time, median query time (wall clock around ``query``),
the query time relative to the visibility graph's, and the mean and max ratio of path length
to the visibility graph's shortest length (1.0 = optimal). Issue targets: ``funnel`` and
``cell_decomposition`` median queries under 1 ms on ``cluttered``.

Part 2, the Polyanya mesh ``aurora.mesh`` (34,707 vertices, from the shared benchmark data;
skipped with a message if absent; ``--aurora-mesh aurora-merged.mesh`` for its merged cells):
``NavMesh.from_polyanya`` load time, ``mesh.to_pmap()`` time, ``Funnel(pmap, mesh=mesh)`` (and
``Polyanya``) build and median query over a seeded sample of ``aurora.scen``
start/goal points (taken as given, the integer x/y of the cells, in the grid frame the mesh was
built in). The scenario lengths are octile grid lengths, an upper bound of the shortest
any-angle length: the ratio of Polyanya's length to them is printed with the number of queries
above it (0 expected), and the issue target, Polyanya's median query under 20 ms. A
``VisibilityGraph`` on ``mesh.to_pmap()`` is built in a child process and kept only if it
finishes within ``--vg-timeout`` seconds (else reported as skipped); when built, it answers the
same queries, giving the length ratios to the shortest length.

Run::

    python benchmarks/navmesh.py
    python benchmarks/navmesh.py --sizes 50 --queries 20 --no-aurora
    python benchmarks/navmesh.py --no-maps --aurora-queries 200 --vg-timeout 5
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import statistics
import time
from pathlib import Path

import numpy as np
from peers import ExtremityPeer

import polyplan

DEFAULT_SIZES = (50, 200)
MESH_DIR = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "meshes" / "polyanya_v2"


def _timed(fn, *args, **kw):
    t0 = time.perf_counter()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t0


def _maps(sizes, seed):
    for n in sizes:
        yield f"random_world({n})", polyplan.random_world(n, seed=seed)
    yield "cluttered", polyplan.datasets.load("cluttered")


def _row(map_name, n_vert, planner, build_s, times, ref_q, ratios=None, note=""):
    q = statistics.median(times)
    return {"map": map_name, "vertices": n_vert, "planner": planner, "build_s": build_s,
            "query_ms": 1e3 * q, "query_x": q / ref_q if ref_q else float("nan"),
            "mean_ratio": float(np.mean(ratios)) if ratios is not None else None,
            "max_ratio": float(np.max(ratios)) if ratios is not None else None, "note": note}


def run_maps(sizes, n_queries: int, n_goals: int, n_starts: int, seed: int) -> list[dict]:
    rows = []
    for name, pmap in _maps(sizes, seed):
        n_vert = len(pmap.vertices)
        pts = pmap.sample_free(2 * n_queries, seed=seed + 1)
        queries = list(zip(pts[:n_queries], pts[n_queries:], strict=True))

        vg, vg_build = _timed(polyplan.VisibilityGraph, pmap)
        ref, vg_times = [], []
        for s, t in queries:
            r, dt = _timed(vg.query, s, t)
            ref.append(r.length)
            vg_times.append(dt)
        ref_q = statistics.median(vg_times)
        rows.append(_row(name, n_vert, "visibility_graph", vg_build, vg_times, ref_q,
                         np.ones(len(ref))))

        # GoalField: a few goals, many starts per goal; lengths checked against the VG.
        gf, gf_build = _timed(polyplan.GoalField, pmap, cache_size=max(n_goals, 1))
        goals = pmap.sample_free(n_goals, seed=seed + 2)
        starts = pmap.sample_free(n_starts, seed=seed + 3)
        field_times, gf_times, gf_ratios = [], [], []
        for g in goals:
            first, _ = _timed(gf.query, starts[0], g)
            field_times.append(first.stats.extra["field_time_s"])
            for k, s in enumerate(starts[1:]):
                r, dt = _timed(gf.query, s, g)
                gf_times.append(dt)
                if k < 20:  # spot-check exactness against the visibility graph
                    gf_ratios.append(r.length / max(vg.query(s, g).length, 1e-12))
        # Ratio of GoalField's query to a VG query on the same start/goal kind.
        rows.append(_row(name, n_vert, "goal_field", gf_build, gf_times, ref_q, gf_ratios,
                         note=f"field {1e3 * statistics.median(field_times):.2f} ms/goal "
                              f"(median of {n_goals}), {n_starts - 1} starts/goal"))

        for cls in (polyplan.Funnel, polyplan.CellDecomposition, polyplan.Polyanya):
            inst, build = _timed(cls, pmap)
            times, ratios = [], []
            for (s, t), best in zip(queries, ref, strict=True):
                r, dt = _timed(inst.query, s, t)
                times.append(dt)
                ratios.append(r.length / max(best, 1e-12))
            rows.append(_row(name, n_vert, cls.name, build, times, ref_q, ratios,
                             note=f"{inst.mesh.n_cells} cells"))

        try:
            peer, build = _timed(ExtremityPeer, pmap)
        except ImportError:
            rows.append({"map": name, "vertices": n_vert, "planner": "extremitypathfinder",
                         "skipped": "not installed (pip install '.[bench]')"})
            continue
        times, ratios = [], []
        for (s, t), best in zip(queries, ref, strict=True):
            length, dt = _timed(peer.query, s, t)
            times.append(dt)
            ratios.append(length / max(best, 1e-12))
        rows.append(_row(name, n_vert, "extremitypathfinder", build, times, ref_q, ratios))
    return rows


def print_table(rows: list[dict]) -> None:
    head = (f"{'map':<18} {'verts':>6} {'planner':<20} {'build s':>8} {'query ms':>9} "
            f"{'q / VG':>7} {'len mean':>9} {'len max':>8}  note")
    print(head)
    print("-" * len(head))
    last = None
    for r in rows:
        if last is not None and r["map"] != last:
            print()
        last = r["map"]
        if "skipped" in r:
            print(f"{r['map']:<18} {r['vertices']:>6} {r['planner']:<20} skipped: {r['skipped']}")
            continue
        mean = f"{r['mean_ratio']:>9.4f}" if r["mean_ratio"] is not None else f"{'':>9}"
        mx = f"{r['max_ratio']:>8.4f}" if r["max_ratio"] is not None else f"{'':>8}"
        print(f"{r['map']:<18} {r['vertices']:>6} {r['planner']:<20} {r['build_s']:>8.3f} "
              f"{r['query_ms']:>9.3f} {r['query_x']:>7.2f} {mean} {mx}  {r['note']}")
    print("q / VG: median query time over the visibility graph's (lower = faster); "
          "len mean/max: path length over the visibility graph's shortest length")


def check_targets(rows: list[dict]) -> None:
    print("\nissue targets (cluttered map, median query < 1 ms):")
    for r in rows:
        if r["map"] == "cluttered" and r["planner"] in ("funnel", "cell_decomposition"):
            ok = "met" if r["query_ms"] < 1.0 else "NOT met"
            print(f"  {r['planner']:<20} {r['query_ms']:.3f} ms  {ok}")


def _vg_child(pmap, queries, conn) -> None:
    t0 = time.perf_counter()
    vg = polyplan.VisibilityGraph(pmap)
    conn.send((time.perf_counter() - t0, vg.build_stats.nodes, vg.build_stats.edges))
    out = []
    for s, t in queries:
        r, dt = _timed(vg.query, s, t)
        out.append((r.length, dt))
    conn.send(out)


def run_aurora(n_queries: int, vg_timeout: float, seed: int,
               mesh_name: str = "aurora.mesh") -> None:
    mesh_path, scen_path = MESH_DIR / mesh_name, MESH_DIR / "aurora.scen"
    print(f"\nPolyanya mesh {mesh_path}")
    if not mesh_path.exists() or not scen_path.exists():
        print("  skipped: aurora.mesh / aurora.scen not found (see shared/benchmarks/README.md)")
        return
    mesh, t_load = _timed(polyplan.NavMesh.from_polyanya, mesh_path)
    print(f"  NavMesh.from_polyanya: {t_load:.2f} s  ({mesh})")
    pmap, t_pmap = _timed(mesh.to_pmap)
    print(f"  mesh.to_pmap():        {t_pmap:.2f} s  ({pmap})")
    fun, t_fun = _timed(polyplan.Funnel, pmap, mesh=mesh)
    print(f"  Funnel(pmap, mesh):    {t_fun:.2f} s  ({fun.build_stats.nodes} portals)")
    # Scenario points are grid x/y, the frame the mesh was built in.
    lines = scen_path.read_text().splitlines()[1:]
    scen = [((float(f[4]), float(f[5])), (float(f[6]), float(f[7])))
            for f in (ln.split("\t") for ln in lines if ln.strip())]
    rng = np.random.default_rng(seed)
    pick = rng.choice(len(scen), size=min(n_queries, len(scen)), replace=False)
    pya, t_pya = _timed(polyplan.Polyanya, pmap, mesh=mesh)
    print(f"  Polyanya(pmap, mesh):  {t_pya:.2f} s")
    times, octile_ratio, outside, asked, lengths = [], [], 0, [], []
    pya_times, pya_lengths, pya_octile, pya_exp = [], [], [], []
    for i in pick.tolist():
        s, t = scen[i]
        if (mesh.locate([s, t]) < 0).any():
            outside += 1
            continue
        r, dt = _timed(fun.query, s, t)
        times.append(dt)
        asked.append((s, t))
        lengths.append(r.length)
        octile = float(lines[i].split("\t")[8])
        r2, dt2 = _timed(pya.query, s, t)
        pya_times.append(dt2)
        pya_lengths.append(r2.length)
        pya_exp.append(r2.stats.expansions)
        if octile > 0:
            pya_octile.append(r2.length / octile)
        if r.length > 0 and octile > 0:
            octile_ratio.append(r.length / octile)
    print(f"  Funnel query:          median {1e3 * statistics.median(times):.3f} ms, "
          f"max {1e3 * max(times):.3f} ms over {len(times)} aurora.scen queries"
          + (f" ({outside} with an end outside the mesh, skipped)" if outside else ""))
    print(f"  funnel length / scen octile length: mean {np.mean(octile_ratio):.4f}, "
          f"max {np.max(octile_ratio):.4f} (the octile grid length is an upper bound of the "
          "Euclidean shortest length, not the optimum)")
    ratio = np.asarray(lengths) / np.maximum(pya_lengths, 1e-12)
    q_pya = 1e3 * statistics.median(pya_times)
    print(f"  Polyanya query:        median {q_pya:.3f} ms, "
          f"max {1e3 * max(pya_times):.3f} ms, median "
          f"{statistics.median(pya_exp):.0f} expansions; funnel length / polyanya "
          f"length: mean {ratio.mean():.4f}, max {ratio.max():.4f}")
    # Scenario lengths are printed to 6 significant digits (README: relative 1e-5).
    over = sum(r > 1 + 1e-5 for r in pya_octile)
    print(f"  polyanya length / scen octile length: mean {np.mean(pya_octile):.4f}, "
          f"max {np.max(pya_octile):.6f} ({over} above the octile upper bound)")
    ok = "met" if q_pya < 20.0 else "NOT met"
    print(f"  issue target (Polyanya median query on aurora < 20 ms): {q_pya:.3f} ms  {ok}")
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_vg_child, args=(pmap, asked, send), daemon=True)
    proc.start()
    if recv.poll(vg_timeout):
        t_vg, nodes, edges = recv.recv()
        print(f"  VisibilityGraph(mesh.to_pmap()): built in {t_vg:.1f} s "
              f"({nodes} nodes, {edges} edges)")
        if recv.poll(max(vg_timeout, 60.0)):
            ref = recv.recv()
            ratio = [f / max(b, 1e-12) for f, (b, _) in zip(lengths, ref, strict=True)]
            q_vg = statistics.median(d for _, d in ref)
            print(f"  VisibilityGraph query: median {1e3 * q_vg:.3f} ms; "
                  f"funnel length / VG length: mean {np.mean(ratio):.4f}, "
                  f"max {np.max(ratio):.4f}")
            if pya is not None:
                r2 = [f / max(b, 1e-12) for f, (b, _) in zip(pya_lengths, ref, strict=True)]
                print(f"  polyanya length / VG length: mean {np.mean(r2):.6f}, "
                      f"min {np.min(r2):.6f}, max {np.max(r2):.6f}")
        else:
            print("  VisibilityGraph queries: skipped, not done in time")
    else:
        print(f"  VisibilityGraph(mesh.to_pmap()): skipped, not built within {vg_timeout:.0f} s")
    if proc.is_alive():
        proc.kill()
    proc.join()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=list(DEFAULT_SIZES),
                    help="obstacle counts of the random worlds")
    ap.add_argument("--queries", type=int, default=50, help="start/goal pairs per map")
    ap.add_argument("--goals", type=int, default=3, help="GoalField goals per map")
    ap.add_argument("--starts", type=int, default=201, help="GoalField starts per goal")
    ap.add_argument("--aurora-queries", type=int, default=200)
    ap.add_argument("--vg-timeout", type=float, default=60.0,
                    help="seconds allowed for the VisibilityGraph build on aurora")
    ap.add_argument("--aurora-mesh", default="aurora.mesh",
                    choices=["aurora.mesh", "aurora-merged.mesh"],
                    help="the aurora mesh: as built from the grid, or with its cells merged")
    ap.add_argument("--no-aurora", action="store_true")
    ap.add_argument("--no-maps", action="store_true",
                    help="skip part 1 (random worlds and cluttered): aurora only")
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args(argv)
    # Compile (or load from the numba cache) before anything is timed.
    warm = polyplan.random_world(3, seed=0)
    s, t = warm.sample_free(2, seed=0)
    for cls in (polyplan.VisibilityGraph, polyplan.GoalField, polyplan.Funnel,
                polyplan.CellDecomposition, polyplan.Polyanya):
        cls(warm).query(s, t)
    try:
        ExtremityPeer(warm).query(s, t)
    except ImportError:
        pass
    if not args.no_maps:
        rows = run_maps(args.sizes, args.queries, args.goals, args.starts, args.seed)
        print_table(rows)
        check_targets(rows)
    if not args.no_aurora:
        run_aurora(args.aurora_queries, args.vg_timeout, args.seed, args.aurora_mesh)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
