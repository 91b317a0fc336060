"""D* Lite against repeated backward and forward A* in unknown terrain (issue 14's row).

Three seeded 512 x 512 random grids (density 0.2), start and goal the cells of the largest
free component nearest two opposite corners, sensor radius 2 cells, free-space assumption.
Each planner drives every map ``--repeat`` times; the best run's summed planning time
(``Navigation.total_time``, compilation apart) is kept. Prints per map and in total the time
and expansion ratios of each A* navigator to D* Lite, measured side by side in one process.

    python benchmarks/dstar_lite_navigation.py --repeat 3
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy import ndimage

import gridbridge

PLANNERS = ("dstar_lite", "backward_astar", "astar")


def world(seed: int, n: int = 512, density: float = 0.2):
    """A seeded random grid and the corner-most ends of its largest free component."""
    blocked = np.random.default_rng(seed).random((n, n)) < density
    # 4-connected components are the 8-connected ones when corners may not be cut.
    labels, _ = ndimage.label(~blocked)
    big = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    rr, cc = np.nonzero(labels == big)
    s, g = np.argmin(rr + cc), np.argmax(rr + cc)
    grid = gridbridge.OccupancyGrid(blocked)
    return grid, grid.cell_to_world((rr[s], cc[s])), grid.cell_to_world((rr[g], cc[g]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    maps = [world(seed) for seed in (1, 2, 3)]
    totals = {p: 0.0 for p in PLANNERS}
    for i, (grid, s, g) in enumerate(maps, 1):
        best = {}
        for _ in range(args.repeat):
            for p in PLANNERS:
                nav = gridbridge.navigate(grid, s, g, planner=p, sensor_radius=2.0)
                if p not in best or nav.total_time < best[p].total_time:
                    best[p] = nav
        d = best["dstar_lite"]
        for p in PLANNERS:
            nav = best[p]
            totals[p] += nav.total_time
            print(f"map {i} {p:15s} {nav.status.value:7s} expanded {nav.total_expanded:8d} "
                  f"plan ms {1e3 * nav.total_time:8.2f}  time x dstar_lite "
                  f"{nav.total_time / d.total_time:5.2f}  expansions x dstar_lite "
                  f"{nav.total_expanded / d.total_expanded:5.2f}")
    for p in PLANNERS[1:]:
        print(f"total {p} / dstar_lite time: {totals[p] / totals['dstar_lite']:.2f}")


if __name__ == "__main__":
    main()
