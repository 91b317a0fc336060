"""Reproducible random polygon maps for tests, benchmarks and notebooks."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely
from shapely.geometry import Polygon

from polyplan.core.validation import check_int, check_number
from polyplan.errors import InvalidOptionError
from polyplan.maps.polygon_map import PolygonMap

__all__ = ["random_world", "WORLD_KINDS"]

#: Obstacle shapes :func:`random_world` can draw.
WORLD_KINDS = ("convex", "star", "box")


def _shape(kind: str, rng: np.random.Generator, cx: float, cy: float, r: float) -> Polygon:
    if kind == "box":
        w, h = rng.uniform(0.4, 1.0, 2) * r
        a = rng.uniform(0, math.pi)
        pts = np.array([[-w, -h], [w, -h], [w, h], [-w, h]])
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        pts = pts @ rot.T
    elif kind == "convex":
        k = int(rng.integers(5, 11))
        ang = np.sort(rng.uniform(0, 2 * math.pi, k))
        rad = r * rng.uniform(0.6, 1.0, k)
        pts = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
        pts = np.asarray(shapely.convex_hull(shapely.multipoints(pts)).exterior.coords)[:-1]
    else:  # star: alternate long and short rays, a simple polygon with reflex corners
        k = int(rng.integers(4, 8))
        ang = np.linspace(0, 2 * math.pi, 2 * k, endpoint=False) + rng.uniform(0, math.pi)
        ang += rng.uniform(-0.25, 0.25, 2 * k) * (math.pi / k)
        rad = np.where(np.arange(2 * k) % 2 == 0, 1.0, rng.uniform(0.3, 0.55)) * r
        rad = rad * rng.uniform(0.8, 1.0, 2 * k)
        pts = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    return Polygon(pts + [cx, cy])


def random_world(
    n_obstacles: int,
    *,
    seed: int,
    size: float = 100.0,
    coverage: float = 0.25,
    kinds: Sequence[str] = ("convex", "star"),
) -> PolygonMap:
    """A square world of side ``size`` with ``n_obstacles`` random, disjoint obstacles.

    Obstacles are drawn at uniform random positions with a common radius chosen so that they
    cover about ``coverage`` of the world; an obstacle that would overlap or touch one already
    placed (or the border) is redrawn, so every obstacle stays a separate hole.

    Parameters
    ----------
    n_obstacles : int
        Number of obstacles (>= 0).
    seed : int
        Seed of the random generator: the same arguments always give the same map.
    size : float, default 100.0
        Side of the square world, in map units.
    coverage : float, default 0.25
        Target fraction of the area covered by obstacles, in (0, 0.5]; approximate, and
        lower for very few obstacles (they must fit side by side).
    kinds : sequence of str, default ("convex", "star")
        Obstacle shapes drawn in turn, from :data:`WORLD_KINDS`.

    Returns
    -------
    PolygonMap
        Named ``"random_world(n, seed=...)"``.

    Raises
    ------
    InvalidOptionError
        For an out-of-range argument, or when the obstacles cannot be placed.

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.random_world(20, seed=1)
    >>> len(pmap.obstacles)
    20
    """
    n_obstacles = check_int("n_obstacles", n_obstacles, minimum=0)
    seed = check_int("seed", seed, minimum=0, fix="give a whole number, such as seed=1")
    # Below about 1e-150 the squared distances of the placement test underflow to zero.
    # Below about 1e-150 the squared distances of the placement test underflow to zero; above
    # 1e100 the areas overflow.
    size = check_number("size", size, minimum=1e-100, maximum=1e100,
                        fix="give the world's side in map units, from 1e-100 to 1e100")
    if not isinstance(coverage, int | float) or not 0 < coverage <= 0.5:
        raise InvalidOptionError(f"coverage must be in (0, 0.5], got {coverage!r}")
    kinds = tuple(kinds)
    bad = [k for k in kinds if k not in WORLD_KINDS]
    if not kinds or bad:
        raise InvalidOptionError(
            f"kinds {bad or kinds!r} not allowed; choose from {WORLD_KINDS}"
        )
    rng = np.random.default_rng(seed)
    placed: list[Polygon] = []
    if n_obstacles:
        # A regular shape of circumradius r covers roughly 1.6 r^2 (stars less, hulls more).
        # Few obstacles at a high coverage would not fit side by side, so r is capped.
        r = min(math.sqrt(coverage * size * size / (n_obstacles * 1.6)),
                size / (2.0 * math.sqrt(n_obstacles) + 2.0))
        margin = 0.02 * size
        inner = shapely.box(margin, margin, size - margin, size - margin)
        centres: list[tuple[float, float]] = []
        stuck = restarts = 0
        while len(placed) < n_obstacles:
            if stuck > 1000:
                # Random sequential placement can jam; start over from the current rng state.
                restarts += 1
                if restarts > 20:
                    raise InvalidOptionError(
                        f"could not place {n_obstacles} obstacles at coverage {coverage}; "
                        "lower n_obstacles or coverage"
                    )
                placed.clear()
                centres.clear()
                stuck = 0
            stuck += 1
            cx, cy = rng.uniform(0, size, 2)
            poly = _shape(kinds[len(placed) % len(kinds)], rng, cx, cy, r)
            if not poly.is_valid or not inner.contains(poly):
                continue
            grown = poly.buffer(0.01 * r)
            # Only obstacles whose centres are within two radii can touch this one.
            near = [q for q, (qx, qy) in zip(placed, centres, strict=True)
                    if (qx - cx) ** 2 + (qy - cy) ** 2 < (2.05 * r) ** 2]
            if any(grown.intersects(q) for q in near):
                continue
            placed.append(poly)
            centres.append((cx, cy))
            stuck = 0
    world = [(0.0, 0.0), (size, 0.0), (size, size), (0.0, size)]
    return PolygonMap(world, placed, name=f"random_world({n_obstacles}, seed={seed})")
