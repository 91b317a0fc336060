"""Inflation for a disk robot, on polygon maps and on grids.

* ``PolygonMap.inflate``: vertices before and after, and the visibility-graph build on the
  result (the target: the shipped office at r = 5 cm in at most 600 vertices);
* ``OccupancyGrid.inflate`` against scipy's exact EDT of the same grid, side by side in one
  process (min of 3 each; the target: at most 3x the EDT's time at any radius).

Run::

    python benchmarks/inflation.py
"""

from __future__ import annotations

import time

from scipy import ndimage

import gridbridge
import polyplan


def _best(fn, *args, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - t0)
    return min(times)


def polygon_rows() -> None:
    print(f"{'map':<10} {'radius':>6} {'vertices':>9} {'grown':>7} {'inflate s':>10} "
          f"{'VG build s':>11}")
    for name in ("office", "cluttered"):
        pmap = polyplan.datasets.load(name)
        for r in (0.05, 0.2, 1.0):
            grown = pmap.inflate(r)
            t_inflate = _best(pmap.inflate, r)
            t_vg = _best(polyplan.VisibilityGraph, grown)
            print(f"{name:<10} {r:>6} {len(pmap.vertices):>9} {len(grown.vertices):>7} "
                  f"{t_inflate:>10.3f} {t_vg:>11.3f}")
    n = len(polyplan.datasets.load("office").inflate(0.05).vertices)
    print(f"target office at r = 0.05: {n} vertices ({'met' if n <= 600 else 'NOT met'}: "
          "<= 600)")


def grid_rows() -> None:
    print(f"\n{'map':<10} {'cells':>12} {'radius':>6} {'inflate s':>10} {'EDT s':>8} "
          f"{'ratio':>6}")
    worst = 0.0
    for name, res in (("cluttered", 0.05), ("office", 0.02)):
        grid = gridbridge.rasterize(polyplan.datasets.load(name), res)
        for r in (0.5, 2.0, 4.0):
            a = _best(grid.inflate, r)
            b = _best(ndimage.distance_transform_edt, ~grid.blocked)
            worst = max(worst, a / b)
            print(f"{name:<10} {str(grid.shape):>12} {r:>6} {a:>10.3f} {b:>8.3f} {a / b:>6.2f}")
    print(f"target OccupancyGrid.inflate <= 3x scipy's EDT: worst {worst:.2f}x "
          f"({'met' if worst <= 3 else 'NOT met'})")


if __name__ == "__main__":
    polygon_rows()
    grid_rows()
