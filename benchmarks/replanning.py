"""Navigation in unknown terrain: D* Lite against repeated A* from scratch.

A robot starts with the free-space assumption (an all-free map), senses the cells within
``--radius`` cells of itself, replans and moves one cell per step
(:func:`gridbridge.replanning.navigate.navigate`). D* Lite repairs its search after every sensed
change; repeated A* plans from scratch whenever its current path is blocked on the robot's
map (and keeps the path otherwise). Same maps, same start/goal pairs, same sensor, same
movement rule (8-connected, no corner cutting).

Maps: the 512x512 Moving AI maps and the 256x256 Berlin street map
(``../shared/benchmarks/movingai`` or ``$POLYPLAN_BENCHMARKS``; skipped when absent) and
seeded random maps of 128², 256², 512² (``--density`` blocked). Per map size it prints
the medians over the queries of

* total expansions and total planning time of each planner, and their ratios
  (A* / D* Lite);
* D* Lite's per-replan time at the steps where sensing changed the map (a local change),

* D* Lite's largest single replan (``D*max``, expansions): most of its work is one or two
  big repairs,
* repeated *backward* A* (``bA*exp``; from the goal to the robot, D* Lite's own search done
  from scratch) and the ratios of its expansions and time to D* Lite's: what the reuse of
  earlier searches saves, apart from the choice of search direction,

and checks the targets: at 256² and above, D* Lite expands >= 5x fewer cells and takes >= 3x
less time than repeated A*; the per-replan time after a local change is < 1 ms on 512².

What the numbers mean. Under the free-space assumption almost all of the map is free and
unknown, so a forward A* from the robot is nearly a straight walk: with its ties broken
towards larger ``g`` it expands little more than the path's cells per replan (plus the local
detour), and it replans only when its path is blocked. D* Lite searches backwards from the
goal with the heuristic aimed at the robot: its first search fills the region of
(near-)equal ``k1`` between goal and robot, and a detour ``d`` discovered next to the robot
makes every cell with ``g + h < f* + d`` along the whole way part of the repair, a band of
width about ``sqrt(length * d)``. So on open random maps D* Lite's total is one or two such
regions (``D*max``), repeated A*'s total is about replans times the path length, and the
ratio grows only slowly with the map size; where A*'s heuristic is poor (mazes, rooms, long
detours around learned walls) A* floods large areas per replan and D* Lite wins by one to
two orders of magnitude. (An earlier A* compared ``f`` exactly in its open list; rounding
then defeated its larger-``g`` tie-break, it filled the equal-``f`` regions too, and D* Lite
looked 5-30x better on the 512² maps. With ``f`` equal within rounding, the honest picture is
the one this script prints: D* Lite wins on the maze and ties or loses elsewhere.)

Run::

    python benchmarks/replanning.py
    python benchmarks/replanning.py --queries 2 --sizes 128 256 --no-movingai
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

import numpy as np

import gridbridge
from gridbridge import navigate
from polyplan.bench.suite import benchmark_data

MOVINGAI = {
    "random512-10-0": "random/random512-10-0.map",
    "maze512-1-0": "maze/maze512-1-0.map",
    "8room_000": "room/8room_000.map",
    "AR0011SR": "bg512/AR0011SR.map",
    "Berlin_1_256": "street/Berlin_1_256.map",  # a 256x256 city map, for the 256 group
}


def random_map(n: int, density: float, seed: int) -> gridbridge.OccupancyGrid:
    rng = np.random.default_rng(seed)
    return gridbridge.OccupancyGrid(rng.random((n, n)) < density)


def pick_queries(grid: gridbridge.OccupancyGrid, k: int, seed: int):
    """k start/goal world points in the largest free component, at least half the grid's
    side apart (octile)."""
    labels, n = grid.free_components()
    if n == 0:
        return []
    big = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    cells = np.argwhere(labels == big)
    rng = np.random.default_rng(seed)
    side = max(grid.shape)
    out = []
    for _ in range(1000 * k):
        if len(out) == k:
            break
        a, b = cells[rng.integers(len(cells), size=2)]
        if np.abs(a - b).max() >= side // 2:
            out.append((tuple(grid.cell_to_world(a)), tuple(grid.cell_to_world(b))))
    return out


def navigate_timed(grid, s, t, planner, radius, repeats):
    """One navigation, repeated: the runs are deterministic (same trajectory), and each
    step's planning time is the minimum over the repeats, which filters out the
    scheduler's preemptions on a busy machine."""
    best = None
    times = None
    for _ in range(repeats):
        nav = navigate(grid, s, t, planner=planner, sensor_radius=radius * grid.resolution)
        assert nav.reached, (planner, s, t, nav.status)
        if best is None:
            best, times = nav, nav.replan_times.copy()
        else:
            assert np.array_equal(nav.cells, best.cells)
            times = np.minimum(times, nav.replan_times)
    return best, times


def run_query(grid, s, t, radius, repeats=3, backward=True):
    d, d_times = navigate_timed(grid, s, t, "dstar_lite", radius, repeats)
    a, a_times = navigate_timed(grid, s, t, "astar", radius, repeats)
    if backward:
        b, b_times = navigate_timed(grid, s, t, "backward_astar", radius, repeats)
    else:  # not measured: reported as nan
        b, b_times = None, np.array([np.nan])
    local = d_times[1:][d.sensed[1:] > 0]
    return {
        "d_exp": d.total_expanded, "a_exp": a.total_expanded,
        "b_exp": b.total_expanded if b is not None else np.nan,
        "d_time": float(d_times.sum()), "a_time": float(a_times.sum()),
        "b_time": float(b_times.sum()),
        "d_local_ms": float(np.median(local)) * 1e3 if len(local) else 0.0,
        "d_cost": d.cost, "a_cost": a.cost,
        "a_replans": int(a.replanned.sum()), "steps": d.steps,
        "d_max": int(d.expanded.max()) if len(d.expanded) else 0,
    }


def warm_up():
    g = random_map(32, 0.2, 0)
    for s, t in pick_queries(g, 1, 0):
        run_query(g, s, t, 2)


def summarise(label: str, rows: list[dict]) -> dict:
    med = {k: statistics.median(r[k] for r in rows) for k in rows[0]}
    exp_ratio = statistics.median(r["a_exp"] / max(r["d_exp"], 1) for r in rows)
    time_ratio = statistics.median(r["a_time"] / max(r["d_time"], 1e-12) for r in rows)
    b_exp_ratio = statistics.median(r["b_exp"] / max(r["d_exp"], 1) for r in rows)
    b_time_ratio = statistics.median(r["b_time"] / max(r["d_time"], 1e-12) for r in rows)
    print(f"{label:<16} {len(rows):>3} {med['steps']:>6.0f} {med['a_replans']:>7.0f} "
          f"{med['d_exp']:>10.0f} {med['a_exp']:>11.0f} {exp_ratio:>6.1f}x "
          f"{med['d_time'] * 1e3:>8.1f} {med['a_time'] * 1e3:>9.1f} {time_ratio:>6.1f}x "
          f"{med['d_local_ms']:>8.3f} {med['d_max']:>7.0f} {med['b_exp']:>11.0f} "
          f"{b_exp_ratio:>6.1f}x {b_time_ratio:>6.1f}x")
    return {"exp_ratio": exp_ratio, "time_ratio": time_ratio, "local_ms": med["d_local_ms"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", type=int, default=[128, 256, 512])
    ap.add_argument("--maps", nargs="+", default=list(MOVINGAI), choices=list(MOVINGAI))
    ap.add_argument("--no-movingai", action="store_true")
    ap.add_argument("--queries", type=int, default=3, help="start/goal pairs per map")
    ap.add_argument("--random-maps", type=int, default=2, help="random maps per size")
    ap.add_argument("--density", type=float, default=0.2)
    ap.add_argument("--radius", type=float, default=2.0, help="sensor radius in cells")
    ap.add_argument("--repeats", type=int, default=3,
                    help="runs per navigation; per-step time = min over the runs")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--no-backward", action="store_true",
                    help="skip repeated backward A* (tens of minutes on the maze and room maps)")
    args = ap.parse_args(argv)

    warm_up()
    print(f"{'map':<16} {'q':>3} {'steps':>6} {'A*repl':>7} {'D*exp':>10} {'A*exp':>11} "
          f"{'ratio':>7} {'D*ms':>8} {'A*ms':>9} {'ratio':>7} {'D*loc ms':>8} {'D*max':>7} "
          f"{'bA*exp':>11} {'ratio':>7} {'t-ratio':>7}")
    results: dict[str, dict] = {}
    groups: dict[int, list[dict]] = {}
    for n in args.sizes:
        rows = []
        for m in range(args.random_maps):
            grid = random_map(n, args.density, args.seed + 100 * m + n)
            for s, t in pick_queries(grid, args.queries, args.seed + m):
                rows.append(run_query(grid, s, t, args.radius, args.repeats,
                                      not args.no_backward))
        results[f"random{n}"] = summarise(f"random{n}", rows)
        groups.setdefault(n, []).extend(rows)
    data = benchmark_data(Path(__file__).parent)
    root = (data if data is not None else Path("shared/benchmarks")) / "movingai"
    if not args.no_movingai:
        if not root.is_dir():
            print(f"(Moving AI maps not found under {root}; skipped)")
        for name in args.maps if root.is_dir() else []:
            grid = gridbridge.read_movingai(root / MOVINGAI[name])
            rows = [run_query(grid, s, t, args.radius, args.repeats, not args.no_backward)
                    for s, t in pick_queries(grid, args.queries, args.seed)]
            results[name] = summarise(name, rows)
            groups.setdefault(max(grid.shape), []).extend(rows)

    print("\nTargets (medians per size, all maps of that size):")
    ok = True
    for n in sorted(groups):
        s = summarise(f"all {n}x{n}", groups[n])
        if n < 256:
            continue
        checks = [("expansions >= 5x fewer", s["exp_ratio"] >= 5.0),
                  ("time >= 3x less", s["time_ratio"] >= 3.0)]
        if n >= 512:
            checks.append(("local replan < 1 ms", s["local_ms"] < 1.0))
        for what, passed in checks:
            ok &= passed
            print(f"  {n}x{n}: {what}: {'PASS' if passed else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
