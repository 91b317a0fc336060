"""Polygon maps: the free space of a planar world as exact shapely geometry.

A :class:`PolygonMap` is built once from an outer boundary and obstacles, validated and
normalised, and then never changes. Every planner in :mod:`polyplan` takes one.

Free space is **closed**: a path may touch an obstacle's edge or vertex, never its interior.

Precision. Every predicate compares distances with one tolerance, ``EPS`` times the map's
extent, so the map keeps nothing the tolerance cannot resolve: a part of the free space
narrower than :data:`MIN_FEATURE` tolerances (a gap between two obstacles, a crack into one)
is removed with a :class:`SliverWarning`, and coordinates so far from the origin that floats
are spaced more than a quarter of the tolerance apart get a :class:`PrecisionWarning`.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence, Sized
from functools import cached_property
from pathlib import Path
from typing import Any

import numba as nb
import numpy as np
import shapely
from shapely.geometry import LinearRing, MultiPolygon, Polygon, box
from shapely.geometry.base import BaseGeometry

from polyplan.core.validation import check_int, check_number, check_points, check_xy
from polyplan.errors import InvalidMapError, InvalidOptionError, InvalidQueryError
from polyplan.io.geojson import read_geojson, write_geojson
from polyplan.io.wkt import read_wkt
from polyplan.kernels.arrays import grown
from polyplan.kernels.segments import clamped_cell
from polyplan.kernels.visibility import RingArrays
from polyplan.maps.segment_index import SegmentIndex

__all__ = ["PolygonMap", "EPS", "MIN_FEATURE", "WELD", "SliverWarning", "PrecisionWarning"]

#: Relative tolerance of every geometric predicate: a point closer than ``EPS * extent`` to a
#: line counts as on it, where ``extent`` is the larger side of the map's bounding box.
EPS = 1e-9

#: Obstacles that touch at a single point leave a zero-width gap that the closed free space
#: would let a path squeeze through; a square of this half-size, relative to the map's
#: extent, welds them together (vectorised grids weld diagonal pinches the same way).
WELD = 1e-6

#: Narrowest part of the free space a map keeps, and shortest edge, in tolerances
#: (``EPS * extent``). Narrower gaps and cracks are removed: the predicates call a point
#: within one tolerance of a line "on it", so in a corridor a few tolerances wide a segment
#: may be on both walls at once. In fuzzing, gaps of 0.3 to 1.5 tolerances and zigzags of
#: edges up to 5 tolerances long (where two obstacles overlap by a hair) made the exact
#: planners disagree by up to 30 % or a mesh fail to build; 10 leaves a margin.
MIN_FEATURE = 10.0

# Longest ring chain (in vertices) that the notch search follows from a gap; longer
# notches are long cracks, which the opening finds.
_NOTCH_VERTICES = 256

# Coordinates whose float spacing exceeds this fraction of the tolerance cannot place a point
# within the tolerance of a line (the input is rounded by half a spacing).
_SPACING_FRACTION = 0.25


class SliverWarning(UserWarning):
    """:class:`PolygonMap` removed parts of the free space narrower than :data:`MIN_FEATURE`
    tolerances (the message names each one, its width and where it is).

    Examples
    --------
    A crack 1e-10 wide into a box is filled:

    >>> import warnings
    >>> box_with_crack = [(4, 4), (6, 4), (6, 5), (4.5, 5 + 5e-11), (6, 5 + 1e-10), (6, 6),
    ...                   (4, 6)]
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     pmap = PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)], [box_with_crack])
    >>> [w.category.__name__ for w in caught]
    ['SliverWarning']
    >>> pmap.obstacles[0].area
    4.0
    """


class GeographicWarning(UserWarning):
    """A GeoJSON map's coordinates look like longitude and latitude: every coordinate within
    +-180 and +-90, the extent under 5 degrees and under a twentieth of the coordinates'
    size (a floor plan somewhere on Earth, not a local metric frame near its origin).
    Lengths, radii and resolutions would then be in degrees, which are not even the same
    unit on both axes; project the map to metres first (e.g. with pyproj or geopandas'
    ``to_crs``, to the local UTM zone).

    Examples
    --------
    >>> import warnings
    >>> gj = {"type": "Polygon", "coordinates": [[[-122.4194, 37.7749], [-122.4190, 37.7749],
    ...                                           [-122.4190, 37.7752], [-122.4194, 37.7752]]]}
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     plan = PolygonMap.from_geojson(gj)
    >>> [w.category.__name__ for w in caught]
    ['GeographicWarning']
    """


def _warn_if_geographic(pmap: PolygonMap) -> None:
    xmin, ymin, xmax, ymax = pmap.bounds
    size = max(abs(xmin), abs(xmax), abs(ymin), abs(ymax))
    extent = max(xmax - xmin, ymax - ymin)
    if (-180 <= xmin and xmax <= 180 and -90 <= ymin and ymax <= 90 and extent < 5
            and extent < size / 20):
        label = f" {pmap.name!r}" if pmap.name else ""
        warnings.warn(GeographicWarning(
            f"PolygonMap{label}: the coordinates (x {xmin:.6g} to {xmax:.6g}, y {ymin:.6g} to "
            f"{ymax:.6g}) look like longitude and latitude, so lengths and radii will be in "
            "degrees; project the map to metres first (pyproj, or geopandas' to_crs with the "
            "local UTM zone)"), stacklevel=3)


class PrecisionWarning(UserWarning):
    """The coordinates of a :class:`PolygonMap` lie so far from the origin that floats are
    spaced more than a quarter of the map's tolerance apart there.

    Examples
    --------
    A unit square at 1e12, where floats are 1.2e-4 apart and the tolerance is 1e-9:

    >>> import warnings
    >>> o = 1e12
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     far = PolygonMap([(o, o), (o + 1, o), (o + 1, o + 1), (o, o + 1)])
    >>> [w.category.__name__ for w in caught]
    ['PrecisionWarning']
    """


def _as_ring(coords: Any, what: str) -> np.ndarray:
    """Coordinates of one ring as an (N, 2) float array without the closing duplicate."""
    if isinstance(coords, Polygon):
        coords = np.asarray(coords.exterior.coords)
    try:
        pts = np.asarray(coords, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidMapError(
            f"{what} must be a sequence of (x, y) pairs, got {coords!r:.80}; pass a list of "
            "coordinate pairs or a shapely Polygon"
        ) from exc
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InvalidMapError(
            f"{what} must have shape (N, 2), got shape {pts.shape}; pass a list of (x, y) pairs"
        )
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise InvalidMapError(
            f"{what} has a non-finite coordinate at vertex {k}: {tuple(pts[k])}; "
            "every coordinate must be a finite number"
        )
    if len(pts) and np.array_equal(pts[0], pts[-1]):
        pts = pts[:-1]
    keep = np.ones(len(pts), dtype=bool)
    if len(pts) > 1:
        keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)
    pts = pts[keep]
    # Three pairwise different leading points settle it without sorting the whole ring.
    head = pts[:3]
    quick = len(pts) >= 3 and (head[0] != head[1]).any() and (head[1] != head[2]).any() \
        and (head[0] != head[2]).any()
    distinct = 3 if quick else len(np.unique(pts, axis=0))
    if distinct < 3:
        raise InvalidMapError(
            f"{what} has fewer than 3 distinct vertices ({distinct} given); a ring needs at "
            "least 3"
        )
    return pts


def _check_valid(poly: Polygon, what: str) -> None:
    if not shapely.is_valid(poly):
        reason = shapely.is_valid_reason(poly)
        raise InvalidMapError(
            f"{what} is not a valid polygon: {reason}; fix the ring so that its edges do not "
            "cross or overlap (shapely.make_valid can repair it)"
        )


def _polygons_of(geom: Any) -> list[Polygon]:
    """The non-empty polygons of a polygonal or mixed geometry."""
    if geom is None or geom.is_empty:
        return []
    if isinstance(geom, Polygon):
        return [geom]
    out: list[Polygon] = []
    for part in getattr(geom, "geoms", []):
        out.extend(_polygons_of(part))
    return [p for p in out if p.area > 0]


def _as_multipolygon(geom: Any) -> MultiPolygon:
    return MultiPolygon(_polygons_of(geom))


class PolygonMap:
    """The free space of a planar world: a boundary minus polygonal obstacles.

    The map validates its input once (on by default), normalises ring orientation (exteriors
    counter-clockwise, holes clockwise, so free space lies to the left of every edge), merges
    overlapping or touching obstacles, clips obstacles to the boundary, welds obstacles that
    touch at a single point (so that no path squeezes through a zero-width gap), and drops
    repeated and collinear vertices. It is immutable afterwards.

    Nothing narrower than :data:`MIN_FEATURE` tolerances (``MIN_FEATURE * EPS * extent``)
    stays, because the predicates could not resolve it and the exact planners would then
    disagree: a gap that narrow between obstacles (or an obstacle and the boundary) is
    closed, a crack that narrow into an obstacle is filled, each with a
    :class:`SliverWarning` that names it, its width and where it is; the ends of an edge
    shorter than that are merged. Every other vertex stays as it was. Obstacles thinner
    than that are kept: no segment crosses one, however thin.

    Parameters
    ----------
    boundary : sequence of (x, y) or shapely Polygon
        The outer boundary ring. Holes of a Polygon given here become obstacles.
    obstacles : iterable of (sequence of (x, y) or shapely Polygon/MultiPolygon), optional
        Obstacle rings, in any orientation, possibly overlapping each other or the boundary.
    name : str, optional
        A label used in plots and tables.
    validate : bool, default True
        Check every ring with ``shapely.is_valid_reason`` and raise :class:`InvalidMapError`
        naming the ring. Turn off only for geometry that is known to be valid.

    Raises
    ------
    InvalidMapError
        For a self-intersecting ring, fewer than 3 distinct vertices, non-finite coordinates,
        an empty boundary, obstacles that leave no free space, or a part of the free space
        narrower than ``MIN_FEATURE`` tolerances that cannot be removed (the message names
        it and its width).

    Warns
    -----
    SliverWarning
        When parts of the free space narrower than ``MIN_FEATURE`` tolerances were removed.
    PrecisionWarning
        When the coordinates lie so far from the origin that floats there are spaced more
        than a quarter of the tolerance apart (``np.spacing(max |coordinate|)``): rounding
        the input then moves points by a sizeable part of the tolerance. Subtract an origin
        near the map from the coordinates.

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.PolygonMap(
    ...     [(0, 0), (10, 0), (10, 10), (0, 10)],
    ...     [[(4, 4), (6, 4), (6, 6), (4, 6)]],
    ... )
    >>> pmap.bounds
    (0.0, 0.0, 10.0, 10.0)
    >>> pmap.contains([(5, 5), (4, 5), (1, 1)]).tolist()
    [False, True, True]

    Two walls 1e-8 apart (the tolerance of this 10-unit map) leave a corridor that no
    predicate can resolve: it is closed, with a warning.

    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     walls = polyplan.PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)],
    ...                                 [[(4, 0), (6, 0), (6, 5), (4, 5)],
    ...                                  [(4, 5 + 1e-8), (6, 5 + 1e-8), (6, 10), (4, 10)]])
    >>> message = str(caught[0].message)
    >>> "a gap 1e-08 wide between obstacle 0 and obstacle 1 at (4, 5.000000005)" in message
    True
    >>> len(walls.components), len(walls.obstacles)
    (2, 1)
    """

    def __init__(
        self,
        boundary: Sequence[Sequence[float]] | Polygon,
        obstacles: Iterable[Any] = (),
        *,
        name: str = "",
        validate: bool = True,
    ) -> None:
        holes: list[Any] = []
        if isinstance(boundary, BaseGeometry) and not isinstance(boundary, Polygon):
            raise InvalidMapError(
                f"boundary must be one Polygon or a ring of (x, y) pairs, got a "
                f"{boundary.geom_type}; for several free regions use "
                "PolygonMap.from_free_space"
            )
        if obstacles is None:
            obstacles = ()
        elif isinstance(obstacles, BaseGeometry):
            obstacles = _polygons_of(obstacles)
        if isinstance(boundary, Polygon):
            if boundary.is_empty:
                raise InvalidMapError("boundary is empty; give at least 3 (x, y) vertices")
            holes = [np.asarray(r.coords) for r in boundary.interiors]
            boundary = np.asarray(boundary.exterior.coords)
        if boundary is None or (isinstance(boundary, Sized) and len(boundary) == 0):
            raise InvalidMapError("boundary is empty; give at least 3 (x, y) vertices")
        if not isinstance(obstacles, Iterable) or isinstance(obstacles, str | bytes):
            raise InvalidMapError(
                f"obstacles must be a list of polygons (rings of (x, y) pairs or shapely "
                f"Polygons), got {obstacles!r:.60}; pass obstacles=[] for none")
        ring = _as_ring(boundary, "boundary")
        xy_min, xy_max = ring.min(axis=0), ring.max(axis=0)
        with np.errstate(over="ignore"):
            span = float(np.max(xy_max - xy_min))
        if not math.isfinite(span):
            raise InvalidMapError(
                f"the boundary spans from {tuple(xy_min.tolist())} to "
                f"{tuple(xy_max.tolist())}, beyond the range of floats; scale the map "
                "(metres or kilometres, say) and subtract an origin near it")
        outer = Polygon(ring)
        if validate:
            _check_valid(outer, "boundary")
        parts: list[Polygon] = []
        owners: list[int] = []  # input index of each part, to name it in messages
        for i, obs in enumerate(list(holes) + list(obstacles)):
            what = f"obstacle {i}"
            polys = obs.geoms if isinstance(obs, MultiPolygon) else [obs]
            for poly in polys:
                if isinstance(poly, Polygon):
                    if poly.is_empty:
                        continue
                    poly = Polygon(
                        _as_ring(poly.exterior.coords, what),
                        [_as_ring(r.coords, f"{what} (hole)") for r in poly.interiors],
                    )
                else:
                    poly = Polygon(_as_ring(poly, what))
                if validate:
                    _check_valid(poly, what)
                parts.append(poly)
                owners.append(i)
        self._init_from(outer, parts, owners, name)

    # -- construction -------------------------------------------------------------------

    def _init_from(self, outer: Polygon, parts: list[Polygon], owners: list[int],
                   name: str) -> None:
        xmin, ymin, xmax, ymax = outer.bounds
        extent = max(xmax - xmin, ymax - ymin)
        _warn_if_imprecise(outer.bounds, extent, name)
        # Obstacles strictly inside the boundary that touch no other obstacle are holes as
        # they are; only the rest go through the overlay operations, which would otherwise
        # cost seconds on the ten thousand obstacles of a vectorised grid map.
        alone = _separate_holes(outer, parts)
        rest = [p for p, a in zip(parts, alone) if not a]
        blocked = shapely.union_all(rest) if rest else Polygon()
        blocked = shapely.intersection(blocked, outer)
        free = shapely.difference(outer, blocked) if not blocked.is_empty else outer
        if alone.any():
            free = _add_holes(free, [p for p, a in zip(parts, alone) if a])
        free = self._normalised(free, extent)
        if free.is_empty:
            raise InvalidMapError(
                "the obstacles cover the whole boundary, so no free space is left; "
                "remove or shrink obstacles"
            )
        free = self._without_slivers(free, extent, _Sites(outer, parts, owners), name)
        if not shapely.is_valid(free):
            raise InvalidMapError(
                f"the free space is not valid after merging obstacles: "
                f"{shapely.is_valid_reason(free)}; check the obstacles for slivers"
            )
        object.__setattr__(self, "_boundary", outer)
        object.__setattr__(self, "_obstacles", tuple(_polygons_of(outer.difference(free))))
        object.__setattr__(self, "_free", free)
        object.__setattr__(self, "name", name)
        shapely.prepare(free)

    @classmethod
    def _normalised(cls, free: Any, extent: float) -> MultiPolygon:
        free = cls._weld_pinches(free, extent)
        # Collinear and near-repeated vertices would only add zero-length work to every
        # predicate; simplifying within the tolerance keeps the topology.
        free = shapely.simplify(free, EPS * extent, preserve_topology=True)
        free = _clean_rings(_as_multipolygon(free), MIN_FEATURE * EPS * extent, EPS * extent)
        return shapely.orient_polygons(free)

    @classmethod
    def _without_slivers(cls, free: MultiPolygon, extent: float, sites: _Sites,
                         name: str) -> MultiPolygon:
        """The free space without its parts narrower than ``MIN_FEATURE`` tolerances, with a
        :class:`SliverWarning` naming them; :class:`InvalidMapError` if some stay."""
        width = MIN_FEATURE * EPS * extent
        gaps, rings = _narrow_gaps(free, width)
        if not len(gaps):
            return free
        tol = EPS * extent
        found: list[np.ndarray] = []
        # Closing a gap can leave a smaller one where two zigzags of overlapping obstacles
        # met; a few rounds settle every case seen.
        for _ in range(4):
            patch, pieces = _sliver_patch(gaps, rings, free, width, tol)
            if not len(found):
                found = _narrowest_per_piece(gaps, pieces, width)
            # The patch's caps end a hair off the walls they meet; snapped to the vertices
            # there, the new corners are vertices of the input again.
            patched = shapely.difference(free, patch)
            snapped = shapely.snap(patched, free, tol)
            free = cls._normalised(snapped if shapely.is_valid(snapped) else patched, extent)
            if free.is_empty:
                raise InvalidMapError(
                    f"the whole free space is narrower than {width:.3g} ({MIN_FEATURE:g} "
                    f"times the map's tolerance); make the free space wider or the map smaller"
                )
            gaps, rings = _narrow_gaps(free, width)
            if not len(gaps):
                break
        else:
            raise InvalidMapError(
                f"the free space has {sites.describe(gaps[0])}, narrower than {width:.3g} "
                f"({MIN_FEATURE:g} times the map's tolerance, EPS x extent), and it cannot "
                f"be removed; widen it to at least {width:.3g} or close it"
            )
        shown = "; ".join(sites.describe(g) for g in found[:3])
        more = f"; and {len(found) - 3} more" if len(found) > 3 else ""
        label = f" {name!r}" if name else ""
        warnings.warn(SliverWarning(
            f"PolygonMap{label}: removed {len(found)} part(s) of the free space narrower "
            f"than {width:.3g} ({MIN_FEATURE:g} times the map's tolerance, EPS x extent), "
            f"which the exact planners cannot resolve: {shown}{more}. To keep such a "
            f"passage, widen it to at least {width:.3g}; to close it without this warning, "
            "close it in the input (let the obstacles overlap, fill the crack)"),
            stacklevel=4)
        return free

    @staticmethod
    def _weld_pinches(free: Any, extent: float) -> Any:
        for _ in range(3):
            coords = []
            for poly in _polygons_of(free):
                for ring in [poly.exterior, *poly.interiors]:
                    coords.append(np.asarray(ring.coords)[:-1])
            if not coords:
                return free
            allc = np.concatenate(coords)
            uniq, counts = np.unique(allc, axis=0, return_counts=True)
            pinches = uniq[counts > 1]
            if len(pinches) == 0:
                return free
            d = WELD * extent
            welds = shapely.box(pinches[:, 0] - d, pinches[:, 1] - d, pinches[:, 0] + d,
                                pinches[:, 1] + d)
            free = shapely.difference(free, shapely.union_all(welds))
        return free

    @classmethod
    def from_free_space(cls, free: Polygon | MultiPolygon, *, name: str = "") -> PolygonMap:
        """A map whose free space is the given polygonal geometry.

        The boundary becomes the bounding box of ``free`` and everything else in it an
        obstacle, so several free components are allowed.

        Parameters
        ----------
        free : shapely Polygon or MultiPolygon
            The free space.
        name : str, optional
            A label.

        Examples
        --------
        >>> from shapely.geometry import box
        >>> pmap = PolygonMap.from_free_space(box(0, 0, 4, 4).difference(box(1, 1, 2, 2)))
        >>> len(pmap.obstacles)
        1
        """
        polys = _polygons_of(free)
        if not polys:
            raise InvalidMapError("the free space is empty; nothing to plan in")
        geom = MultiPolygon(polys)
        if not shapely.is_valid(geom):
            raise InvalidMapError(
                f"the free space is not a valid polygon: {shapely.is_valid_reason(geom)}; "
                "repair it with shapely.make_valid"
            )
        outer = box(*geom.bounds)
        return cls(outer, [outer.difference(geom)], name=name)

    @classmethod
    def from_geojson(cls, source: str | Path | dict, *, name: str = "",
                     role: str | None = None) -> PolygonMap:
        """Read a map from GeoJSON (the format: :mod:`polyplan.io.geojson`).

        Parameters
        ----------
        source : path or dict
            A file path, a JSON string, or a parsed GeoJSON object. Accepted: a Polygon (or a
            Feature holding one) whose exterior is the boundary and whose holes are obstacles,
            a MultiPolygon of free space, or a FeatureCollection whose features carry
            ``properties.role`` ``"boundary"`` (exactly one) or ``"obstacle"``.
        name : str, optional
            A label; defaults to ``properties.name`` of the collection or the file stem.
        role : {None, "free", "obstacles"}, default None
            For files without ``properties.role`` (IMDF floor plans, plain footprints):
            ``"free"`` makes the union of the polygons the free space, ``"obstacles"``
            makes them obstacles inside their bounding box (see
            :func:`polyplan.io.geojson.read_geojson`).

        Raises
        ------
        InvalidMapError
            For a file that cannot be read or parsed (naming the file and the line), or
            geometry that is no valid map.
        InvalidOptionError
            For another ``role``.

        Warns
        -----
        GeographicWarning
            When the coordinates look like longitude and latitude (GeoJSON's own frame, RFC
            7946): lengths and radii would be in degrees.

        Examples
        --------
        >>> gj = {"type": "Polygon", "coordinates": [[[0, 0], [4, 0], [4, 4], [0, 4]],
        ...                                          [[1, 1], [2, 1], [2, 2], [1, 2]]]}
        >>> PolygonMap.from_geojson(gj).obstacles[0].area
        1.0
        """
        m = read_geojson(source, name=name, role=role)
        pmap = (cls.from_free_space(m.free, name=m.name) if m.free is not None
                else cls(m.boundary, m.obstacles, name=m.name))
        _warn_if_geographic(pmap)
        return pmap

    @classmethod
    def from_wkt(cls, source: str | Path, *, name: str = "") -> PolygonMap:
        """Read a map from WKT: a POLYGON whose holes are the obstacles (or a MULTIPOLYGON of
        free space), given as text or as a path to a file holding it.

        Examples
        --------
        >>> pmap = PolygonMap.from_wkt("POLYGON ((0 0, 4 0, 4 4, 0 4, 0 0))")
        >>> pmap.bounds
        (0.0, 0.0, 4.0, 4.0)
        """
        geom, label, stem = read_wkt(source)
        if isinstance(geom, Polygon):
            return cls(geom, name=name or stem)
        if isinstance(geom, MultiPolygon):
            return cls.from_free_space(geom, name=name or stem)
        raise InvalidMapError(
            f"{label}: WKT geometry of type {geom.geom_type} cannot be a map; use a POLYGON "
            "with holes"
        )

    def to_geojson(self) -> dict:
        """The map as a GeoJSON FeatureCollection (one boundary feature, one per obstacle).

        ``PolygonMap.from_geojson(pmap.to_geojson())`` gives the same free space.
        """
        return write_geojson(self._boundary, self._obstacles, self.name)

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError(f"PolygonMap is immutable; cannot set {key!r}")

    def __delattr__(self, key: str) -> None:
        raise AttributeError(f"PolygonMap is immutable; cannot delete {key!r}")

    def __repr__(self) -> str:
        label = f"{self.name!r}, " if self.name else ""
        return (f"PolygonMap({label}{len(self._obstacles)} obstacles, "
                f"{len(self.vertices)} vertices, bounds={self.bounds})")

    # -- geometry -----------------------------------------------------------------------

    @property
    def free_space(self) -> MultiPolygon:
        """The closed free space as a shapely MultiPolygon (prepared; exteriors CCW)."""
        return self._free

    @property
    def boundary(self) -> Polygon:
        """The outer boundary polygon as given (before obstacles were removed)."""
        return self._boundary

    @property
    def obstacles(self) -> tuple[Polygon, ...]:
        """Merged obstacles, clipped to the boundary; the indices used in error messages."""
        return self._obstacles

    @cached_property
    def components(self) -> tuple[Polygon, ...]:
        """The connected components of the free space."""
        return tuple(self._free.geoms)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the boundary."""
        return tuple(float(v) for v in self._boundary.bounds)

    @cached_property
    def tolerance(self) -> float:
        """Absolute tolerance of the geometric predicates: ``EPS`` times the map's extent."""
        xmin, ymin, xmax, ymax = self.bounds
        return EPS * max(xmax - xmin, ymax - ymin)

    @cached_property
    def _rings(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        out = _ring_arrays(self._free)
        for a in out:
            a.setflags(write=False)
        return out

    @property
    def vertices(self) -> np.ndarray:
        """All vertices of the free space's rings, ndarray of shape (V, 2), read-only.

        Rings are oriented so that free space lies to the left of each edge
        ``vertices[i] -> vertices[vertex_next[i]]``.
        """
        return self._rings[0]

    @property
    def vertex_prev(self) -> np.ndarray:
        """Index of the previous vertex on the same ring, int array of shape (V,)."""
        return self._rings[1]

    @property
    def vertex_next(self) -> np.ndarray:
        """Index of the next vertex on the same ring, int array of shape (V,)."""
        return self._rings[2]

    @property
    def vertex_ring(self) -> np.ndarray:
        """Ring number of each vertex (rings of ``free_space`` in order), shape (V,)."""
        return self._rings[3]

    @cached_property
    def convex(self) -> np.ndarray:
        """Bool array (V,): the vertex is a corner that points into free space.

        These are the vertices where the free angle exceeds 180°: convex corners of
        obstacles and reflex corners of the boundary. Shortest paths bend only there.
        """
        v, p, n = self.vertices, self.vertices[self.vertex_prev], self.vertices[self.vertex_next]
        a, b = v - p, n - v
        cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
        # Free space is on the left, so a right turn (negative cross) opens towards it.
        out = cross < 0
        out.setflags(write=False)
        return out

    @cached_property
    def segment_index(self) -> SegmentIndex:
        """The :class:`~polyplan.maps.SegmentIndex` of the free space's edges (built on first
        use); the compiled predicates take its ``arrays``."""
        return SegmentIndex(self.vertices, self.vertex_prev, self.vertex_next, self.tolerance)

    @cached_property
    def ring_arrays(self) -> RingArrays:
        """The ring vertices as the visibility kernels take them
        (:class:`~polyplan.kernels.visibility.RingArrays`)."""
        return RingArrays(np.ascontiguousarray(self.vertices, dtype=float),
                          np.ascontiguousarray(self.vertex_prev, dtype=np.int64),
                          np.ascontiguousarray(self.vertex_next, dtype=np.int64))

    # -- vectorised queries ---------------------------------------------------------------

    def contains(self, points: Any) -> np.ndarray:
        """Which points lie in the closed free space (boundary included, to the map's
        ``tolerance``).

        Parameters
        ----------
        points : array_like of shape (N, 2) or (2,)

        Returns
        -------
        ndarray of bool, shape (N,)
        """
        pts = check_points(points, "points")
        inside = shapely.intersects_xy(self._free, pts[:, 0], pts[:, 1])
        if not inside.all():
            # A point an ulp outside an edge (an interpolated edge point, a translated map) is
            # on the edge for every predicate of the toolkit, so it is in free space here too.
            out = ~inside
            inside[out] = shapely.dwithin(self._free, shapely.points(pts[out]), self.tolerance)
        return inside

    def segments_free(self, a: Any, b: Any) -> np.ndarray:
        """Which segments ``a[i] -> b[i]`` stay in the closed free space.

        A segment is free when it does not meet the interior of any obstacle (touching an
        edge or a vertex, or running along an edge, is allowed) and does not leave the
        boundary.

        Parameters
        ----------
        a, b : array_like of shape (N, 2) or (2,)
            Segment end points.

        Returns
        -------
        ndarray of bool, shape (N,)

        Examples
        --------
        >>> import polyplan
        >>> pmap = polyplan.PolygonMap([(0, 0), (4, 0), (4, 4), (0, 4)],
        ...                            [[(1, 1), (2, 1), (2, 2), (1, 2)]])
        >>> pmap.segments_free([(0, 0), (0, 1)], [(3, 3), (3, 1)]).tolist()
        [False, True]
        """
        pa, pb = check_points(a, "a"), check_points(b, "b")
        if len(pa) != len(pb):
            raise InvalidQueryError(
                f"a and b must hold the same number of points, got {len(pa)} and {len(pb)}"
            )
        ok = self.contains(pa) & self.contains(pb)
        if ok.any():
            ok[ok] = self.segment_index.free(pa[ok], pb[ok])
        return ok

    def sample_free(self, n: int, *, seed: int | np.random.Generator | None = None) -> np.ndarray:
        """Uniform random points in the interior of the free space.

        Parameters
        ----------
        n : int
            Number of points.
        seed : int or numpy Generator, optional
            For reproducible samples.

        Returns
        -------
        ndarray of shape (n, 2)
        """
        n = check_int("n", n, minimum=0)
        rng = np.random.default_rng(seed)
        xmin, ymin, xmax, ymax = self.bounds
        frac = self._free.area / max((xmax - xmin) * (ymax - ymin), 1e-300)
        out = np.empty((0, 2))
        while len(out) < n:
            m = int((n - len(out)) / max(frac, 1e-3) * 1.2) + 8
            cand = np.column_stack([rng.uniform(xmin, xmax, m), rng.uniform(ymin, ymax, m)])
            out = np.vstack([out, cand[shapely.contains_xy(self._free, cand[:, 0], cand[:, 1])]])
        return out[:n]

    def describe_point(self, point: Any) -> str:
        """Where a point lies: ``"in free space"``, ``"inside obstacle 3"`` or
        ``"outside the boundary"``."""
        p = check_points(point, "point")[0]
        if self.contains(p)[0]:
            return "in free space"
        pt = shapely.Point(p)
        for i, obs in enumerate(self._obstacles):
            if obs.contains(pt):
                return f"inside obstacle {i}"
        return "outside the boundary"

    def check_point(self, point: Any, role: str = "point") -> np.ndarray:
        """Validate a query point and return it as a float array of shape (2,).

        Raises
        ------
        InvalidQueryError
            When the point is not two finite numbers or lies outside the closed free space;
            the message names the ``role``, the point and where it lies.
        """
        p = check_xy(point, role)
        # The common case, a free point, costs one prepared-geometry test.
        if shapely.intersects_xy(self._free, p[0], p[1]):
            return p
        source = getattr(self, "_inflated_from", None)
        if source is not None and source[0].contains(p)[0]:
            world, radius = source
            gap, what = world.clearance_at(p)
            raise InvalidQueryError(
                f"{role} ({float(p[0])!r}, {float(p[1])!r}) is {gap:.3g} from {what}, closer "
                f"than robot_radius {radius:g}; pick a point at least {radius:g} from every "
                "obstacle and the boundary")
        where = self.describe_point(p)
        if where != "in free space":
            raise InvalidQueryError(
                f"{role} ({float(p[0])!r}, {float(p[1])!r}) lies {where}; "
                "pick a point in free space"
            )
        return p

    def clearance_at(self, point: Any) -> tuple[float, str]:
        """The distance from a point to the nearest obstacle or the boundary, and which
        it is (``"obstacle 3"``, ``"the boundary"``).

        Examples
        --------
        >>> pmap = PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)], [[(4, 4), (6, 4), (6, 6)]])
        >>> pmap.clearance_at((5, 2))
        (2.0, 'the boundary')
        >>> pmap.clearance_at((5, 3.5))
        (0.5, 'obstacle 0')
        """
        p = check_points(point, "point")[0]
        pt = shapely.Point(p)
        best = (float(self._boundary.exterior.distance(pt)), "the boundary")
        if self._obstacles:
            gaps = shapely.distance(np.array(self._obstacles, dtype=object), pt)
            k = int(np.argmin(gaps))
            if gaps[k] < best[0]:
                best = (float(gaps[k]), f"obstacle {k}")
        return best

    def inflate(self, radius: float, *, chord_tolerance: float | None = None) -> PolygonMap:
        """The configuration space of a disk robot of the given radius.

        Obstacles grow by ``radius`` and the boundary shrinks by it. Straight walls move by
        exactly the radius; the circular arcs round the corners that point into free space
        are approximated by polygons that *circumscribe* the true arcs and stay within
        ``chord_tolerance`` of them, so every path in the result keeps at least ``radius``
        from the original obstacles and gives up at most ``chord_tolerance`` of free space
        round a corner. The number of vertices per corner grows with
        ``sqrt(radius / chord_tolerance)``. Narrow passages close; the result may have
        several free components. A radius no larger than the map's ``tolerance`` returns
        the map itself.

        Parameters
        ----------
        radius : float
            Robot radius in map units, >= 0.
        chord_tolerance : float, optional
            How far the approximated arcs may lie outside the true ones, in map units;
            default ``1e-4`` of the map's extent.

        Raises
        ------
        InvalidOptionError
            For a negative or non-finite radius or tolerance, or a radius that leaves no
            free space.

        Examples
        --------
        >>> import polyplan
        >>> pmap = polyplan.PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)])
        >>> round(pmap.inflate(1.0).free_space.area, 2)
        64.0
        >>> office = polyplan.datasets.load("office")
        >>> len(office.vertices), len(office.inflate(0.05).vertices) <= 600
        (200, True)
        """
        radius = check_number("radius", radius, minimum=0)
        xmin, ymin, xmax, ymax = self.bounds
        tol = 1e-4 * max(xmax - xmin, ymax - ymin) if chord_tolerance is None else \
            check_number("chord_tolerance", chord_tolerance, above=0)
        if radius <= self.tolerance:
            # The predicates cannot tell obstacles grown by less than their tolerance from
            # the map itself (and GEOS returns nothing for a subnormal radius).
            return self
        # GEOS offsets straight walls exactly but puts its arc vertices on the arc, so its
        # chords cut inside it. Each arc is centred on a corner that points into free space;
        # removing, round every such corner, the fan of polylines that circumscribe its arc
        # (tangent to the circle of the radius, starting and ending on the two walls'
        # offsets) puts the arcs outside the true ones and leaves the walls straight.
        free = shapely.buffer(self._free, -radius, quad_segs=1, join_style="round")
        if not free.is_empty and self.convex.any():
            free = shapely.difference(free, shapely.union_all(self._arc_fans(radius, tol)))
        if free.is_empty:
            raise InvalidOptionError(
                f"radius {radius:g} leaves no free space in map {self.name or '(unnamed)'}; "
                "use a smaller robot radius"
            )
        out = PolygonMap.from_free_space(free, name=self.name)
        # Kept so that a query point in the margin is told how close it is, not that it lies
        # in an obstacle it is outside of.
        object.__setattr__(out, "_inflated_from", (self, float(radius)))
        return out

    def _arc_fans(self, radius: float, tol: float) -> np.ndarray:
        """Per corner pointing into free space, the polygon from the corner over the
        polyline that circumscribes its offset arc in ``k`` tangent pieces, ``k`` the
        fewest whose corners stand within ``tol`` of the arc (they stand
        ``r (1 / cos(phi / 2k) - 1)`` off it, for an arc of angle ``phi``)."""
        keep = self.convex
        v = self.vertices[keep]
        d1 = v - self.vertices[self.vertex_prev][keep]
        d2 = self.vertices[self.vertex_next][keep] - v
        # Free space is on the left: the walls' offsets lie along the left normals.
        a = np.arctan2(d1[:, 0], -d1[:, 1])
        turn = np.arctan2(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0],
                          (d1 * d2).sum(axis=1))  # negative: these corners turn right
        step = 2.0 * math.acos(radius / (radius + tol))
        k = np.maximum(1, np.ceil(np.abs(turn) / step)).astype(np.int64)
        fans = []
        for pieces in np.unique(k):
            sel = k == pieces
            i = np.arange(pieces + 1)
            theta = a[sel, None] + turn[sel, None] * (i / pieces)  # tangent directions
            mid = 0.5 * (theta[:, 1:] + theta[:, :-1])
            far = radius / np.cos(0.5 * np.abs(turn[sel, None]) / pieces)
            ring = np.concatenate([
                np.zeros((sel.sum(), 1, 2)),
                radius * np.stack([np.cos(theta[:, :1]), np.sin(theta[:, :1])], axis=-1),
                far[:, :, None] * np.stack([np.cos(mid), np.sin(mid)], axis=-1),
                radius * np.stack([np.cos(theta[:, -1:]), np.sin(theta[:, -1:])], axis=-1),
                np.zeros((sel.sum(), 1, 2))], axis=1)
            fans.append(shapely.polygons(v[sel, None, :] + ring))
        return np.concatenate(fans)


def _ring_arrays(free: MultiPolygon) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Vertices of every ring of ``free`` (exterior, then holes, polygon by polygon), with
    ring predecessor, successor and ring number of each."""
    rings = shapely.get_rings(shapely.get_parts(free))
    coords, ring = shapely.get_coordinates(rings, return_index=True)
    # Each ring repeats its first vertex at its end.
    last = np.ones(len(ring), bool)
    last[:-1] = ring[1:] != ring[:-1]
    pts, ring = coords[~last], ring[~last].astype(np.int64)
    start = np.searchsorted(ring, np.arange(len(rings) + 1))
    size = np.diff(start)[ring]
    idx = np.arange(len(pts)) - start[ring]
    prev = start[ring] + (idx - 1) % size
    nxt = start[ring] + (idx + 1) % size
    return pts, prev.astype(np.int64), nxt.astype(np.int64), ring


def _clean_rings(free: MultiPolygon, width: float, tol: float) -> MultiPolygon:
    """``free`` with the ends of every edge shorter than ``width`` merged and every vertex
    within ``tol`` of the line through its neighbours dropped (a ring that collapses, an
    obstacle or a free pocket smaller than that, goes).

    The topology-preserving simplifier keeps such vertices where they bevel a corner (as
    where two obstacles overlap by a hair) and at the start of a ring, and then the
    planners disagree about paths round them (a bevel 0.6 tolerances long: paths 18 %
    apart). Either change moves the boundary by less than the width; a map without such
    vertices is returned as it is.
    """
    if free.is_empty:
        return free
    V, prev, nxt, ring = _ring_arrays(free)
    bad = (np.hypot(*(V[nxt] - V).T) < width) | (_chord_distance(V[prev], V, V[nxt]) < tol)
    if not bad.any():
        return free
    bad_rings = set(np.unique(ring[bad]).tolist())
    polys, r = [], 0
    for poly in free.geoms:
        rings: list[LinearRing | None] = []
        for lr in [poly.exterior, *poly.interiors]:
            c = np.asarray(lr.coords)[:-1]
            rings.append(_cleaned_ring(c, width, tol) if r in bad_rings else lr)
            r += 1
        # A collapsed exterior takes its component with it; a collapsed hole just goes.
        if rings[0] is not None:
            polys.append(Polygon(rings[0], [h for h in rings[1:] if h is not None]))
    cleaned = MultiPolygon([p for p in polys if p.area > 0])
    return cleaned if shapely.is_valid(cleaned) and not cleaned.is_empty else free


def _chord_distance(a: np.ndarray, v: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point ``v`` from the line through ``a`` and ``b`` (to ``a`` when they
    coincide); arrays of shape (N, 2)."""
    ab = b - a
    L = np.hypot(ab[:, 0], ab[:, 1])
    cross = np.abs(ab[:, 0] * (v[:, 1] - a[:, 1]) - ab[:, 1] * (v[:, 0] - a[:, 0]))
    return np.where(L > 0, cross / np.where(L > 0, L, 1.0), np.hypot(*(v - a).T))


def _cleaned_ring(c: np.ndarray, width: float, tol: float) -> LinearRing | None:
    """A ring's vertices without those closer than ``width`` to the last one kept (also
    across the ring's start) and, one at a time, the flattest within ``tol`` of the line
    through its neighbours; ``None`` when fewer than 3 stay."""
    keep = [0]
    for k in range(1, len(c)):
        if math.dist(c[k], c[keep[-1]]) >= width:
            keep.append(k)
    while len(keep) > 1 and math.dist(c[keep[-1]], c[keep[0]]) < width:
        keep.pop()
    c = c[keep]
    while len(c) >= 3:
        d = _chord_distance(np.roll(c, 1, axis=0), c, np.roll(c, -1, axis=0))
        k = int(np.argmin(d))
        if d[k] >= tol:
            break
        c = np.delete(c, k, axis=0)
    return LinearRing(c) if len(c) >= 3 else None


def _warn_if_imprecise(bounds: tuple[float, ...], extent: float, name: str) -> None:
    big = max(abs(float(b)) for b in bounds)
    tol = EPS * extent
    spacing = float(np.spacing(big))
    if spacing > _SPACING_FRACTION * tol:
        label = f" {name!r}" if name else ""
        warnings.warn(PrecisionWarning(
            f"PolygonMap{label}: coordinates reach {big:.6g}, where floats are {spacing:.3g} "
            f"apart: more than {_SPACING_FRACTION:g} of the map's tolerance {tol:.3g} (EPS x "
            f"extent {extent:.6g}), so rounding the input alone moves points by a sizeable "
            "part of the tolerance and the predicates lose their meaning; subtract an "
            "origin near the map (its lower-left corner, say) from every coordinate"),
            stacklevel=4)


@nb.njit(cache=True)
def _close_pairs(seg, prev, nxt):
    """Every vertex and edge of the rings closer than ``seg.tol`` that are not neighbours:
    rows ``(vx, vy, fx, fy, distance, v, e)`` with ``f`` the nearest point of edge ``e``
    (the edge from vertex ``e`` to ``nxt[e]``).

    Edges that share a vertex with the vertex's own two edges are left out: their distance
    says how short those edges are or how sharp a corner is, not how wide the free space is.
    The distance between two segments is that of an end point of one of them, so the
    vertex-edge pairs see every pair of edges closer than the width.
    """
    E = seg.edges
    grid = seg.grid
    x0, y0, cw, ch = grid[0], grid[1], grid[2], grid[3]
    nx, ny = int(grid[4]), int(grid[5])
    width = seg.tol
    out = np.empty((16, 7))
    m = 0
    for v in range(E.shape[0]):
        px, py = E[v, 0], E[v, 1]
        # Edges are bucketed with their boxes grown by the width: the vertex's own cell
        # holds every edge closer than that.
        ix = clamped_cell(px, x0, cw, nx)
        iy = clamped_cell(py, y0, ch, ny)
        k = iy * nx + ix
        for q in range(seg.start[k], seg.start[k + 1]):
            e = seg.items[q]
            if e == v or e == prev[v] or e == nxt[v] or nxt[e] == prev[v]:
                continue
            ax, ay, bx, by = E[e, 0], E[e, 1], E[e, 2], E[e, 3]
            ex, ey = bx - ax, by - ay
            L2 = ex * ex + ey * ey
            t = 0.0
            if L2 > 0.0:
                t = min(max(((px - ax) * ex + (py - ay) * ey) / L2, 0.0), 1.0)
            fx, fy = ax + t * ex, ay + t * ey
            d = math.hypot(px - fx, py - fy)
            if d >= width:
                continue
            if m == out.shape[0]:
                out = grown(out, 2 * m, m)
            out[m, 0], out[m, 1], out[m, 2], out[m, 3], out[m, 4] = px, py, fx, fy, d
            out[m, 5], out[m, 6] = v, e
            m += 1
    return out[:m]


def _narrow_gaps(free: MultiPolygon, width: float) -> tuple[np.ndarray, tuple]:
    """Places where the free space is narrower than ``width``: rows
    ``(vx, vy, fx, fy, d, v, e)`` of a ring vertex ``v`` and the nearest point ``f`` of an
    edge ``e``, ``d`` away across free space, narrowest first; and the ring arrays they
    index. Obstacles narrower than the width are not listed: a segment cannot cross one
    however thin (it crosses both of its edges), so the planners agree there."""
    if free.is_empty:
        return np.empty((0, 7)), ()
    rings = _ring_arrays(free)
    V, prev, nxt, _ = rings
    pairs = _close_pairs(SegmentIndex(V, prev, nxt, width).arrays, prev, nxt)
    if len(pairs):
        # Across free space or across an obstacle: the middle of the short segment tells.
        mid = (pairs[:, :2] + pairs[:, 2:4]) / 2
        pairs = pairs[shapely.contains_xy(free, mid[:, 0], mid[:, 1])]
    return pairs[np.argsort(pairs[:, 4], kind="stable")], rings


def _notches(gaps: np.ndarray, rings: tuple, free: MultiPolygon,
             width: float) -> list[Polygon]:
    """The free notches closed off by gaps across one ring: of the two parts of the ring
    between the gap's ends, the one that bounds, with the gap, a thin region of free space
    (twice its area over its perimeter below the width). Catches the notches too short or
    too wide-mouthed for the opening, such as the few-vertex zigzags where two obstacles
    overlap by a hair."""
    V, prev, nxt, ring = rings
    out = []
    for row in gaps:
        v, e = int(row[5]), int(row[6])
        if ring[v] != ring[e]:
            continue
        f = row[2:4]
        for first, last in ((v, e), (nxt[e], v)):
            chain = [first]
            while chain[-1] != last and len(chain) <= _NOTCH_VERTICES:
                chain.append(int(nxt[chain[-1]]))
            if chain[-1] != last:
                continue
            poly = Polygon(np.vstack([V[chain], f]))
            if not poly.is_valid or poly.area <= 0 or 2 * poly.area > width * poly.length:
                continue
            if shapely.difference(poly, free).area <= 1e-9 * poly.area:
                out.append(poly)
                break
    return out


def _sliver_patch(gaps: np.ndarray, rings: tuple, free: MultiPolygon, width: float,
                  tol: float) -> tuple[Any, list[Polygon]]:
    """What to cut from the free space to close its gaps, and the pieces it covers.

    An opening (erosion, then dilation by a little over half the width) finds the
    slivers: the parts the erosion wipes out. Mitre joins put the corners back where they
    were, so a closed corridor ends flush with its walls, except corners sharper than the
    limits (60° for obstacle corners, 11° for corners of the free space), bevelled within
    a few widths. The opening carries the rounding of two offsets everywhere, so only its
    pieces at the gaps are used, which keeps every other vertex of the map as it was:
    those within a quarter of a gap's width of the gap's middle (the opening also leaves
    crumbs an ulp thin along walls, which start at the gap's ends, half its width away).
    A crumb may still join a sliver to a far corner, so each piece is eroded by a tenth
    of its narrowest gap, which wipes out the crumbs but not the sliver, and grown back
    by that plus half a tolerance: enough to cover the walls' rounding, while its caps at
    open ends stay within the tolerance that simplifying takes back. Notches across one
    ring that the opening keeps (:func:`_notches`) are added whole.
    """
    # A tenth over half the width: a gap just under the width must vanish in the erosion.
    d = 0.55 * width
    eroded = shapely.buffer(free, -d, join_style="mitre", mitre_limit=2.0)
    opened = shapely.buffer(eroded, d, join_style="mitre", mitre_limit=10.0)
    pieces = _polygons_of(shapely.difference(free, opened))
    parts, found = [], {}
    if pieces:
        tree = shapely.STRtree(np.array(pieces, dtype=object))
        mids = shapely.points((gaps[:, :2] + gaps[:, 2:4]) / 2)
        narrowest: dict[int, float] = {}
        for mid, g in zip(mids, gaps[:, 4].tolist()):
            near = 0.25 * g + 1e-6 * tol
            for k in tree.query(mid, predicate="dwithin", distance=near).tolist():
                narrowest[k] = min(narrowest.get(k, math.inf), g)
        mid_tree = shapely.STRtree(mids)
        for k, g in narrowest.items():
            near = 0.35 * g + 1e-6 * tol
            close = mids[mid_tree.query(pieces[k], predicate="dwithin", distance=near)]
            for core in _polygons_of(shapely.buffer(pieces[k], -0.1 * g, join_style="mitre")):
                if shapely.dwithin(core, close, near).any():
                    parts.append(shapely.buffer(core, 0.1 * g + 0.5 * tol, quad_segs=2))
                    found[k] = pieces[k]
    notches = _notches(gaps, rings, free, width)
    parts += [shapely.buffer(n, 0.5 * tol, quad_segs=2) for n in notches]
    return (shapely.union_all(parts) if parts else Polygon()), [*found.values(), *notches]


def _narrowest_per_piece(gaps: np.ndarray, pieces: list[Polygon],
                         width: float) -> list[np.ndarray]:
    """The narrowest gap at each removed piece (a corridor has a gap at each of its
    corners; it is one feature), narrowest first."""
    if not pieces:
        return [gaps[0]]
    mid = (gaps[:, :2] + gaps[:, 2:4]) / 2
    gi, pi = shapely.STRtree(np.array(pieces, dtype=object)).query(
        shapely.points(mid), predicate="dwithin", distance=width)
    best: dict[int, int] = {}
    for g, p in zip(gi.tolist(), pi.tolist()):
        if p not in best or gaps[g, 4] < gaps[best[p], 4]:
            best[p] = g
    rows = sorted(best.values(), key=lambda g: gaps[g, 4])
    return [gaps[g] for g in rows] or [gaps[0]]


class _Sites:
    """Names of the input rings near a point, for messages about the map's geometry."""

    def __init__(self, outer: Polygon, parts: list[Polygon], owners: list[int]) -> None:
        self._outer = outer.exterior
        self._parts = parts
        self._owners = owners

    @cached_property
    def _tree(self) -> shapely.STRtree | None:
        # Built on the first message only: most maps have nothing to name.
        return shapely.STRtree(np.array(self._parts, dtype=object)) if self._parts else None

    def near(self, x: float, y: float, r: float) -> list[str]:
        pt = shapely.Point(x, y)
        names = ["the boundary"] if self._outer.distance(pt) <= r else []
        if self._tree is not None:
            hit = self._tree.query(pt, predicate="dwithin", distance=r)
            names += [f"obstacle {k}" for k in sorted({self._owners[i] for i in hit})]
        return names

    def describe(self, gap: np.ndarray) -> str:
        vx, vy, fx, fy, d = (float(v) for v in gap[:5])
        # Half the gap reaches the ring each end lies on, not the one across.
        r = 0.45 * d + 1e-12 * max(abs(vx), abs(vy), 1.0)
        names = sorted(set(self.near(vx, vy, r) + self.near(fx, fy, r)),
                       key=lambda n: (n != "the boundary", len(n), n))
        where = f"at ({(vx + fx) / 2:.12g}, {(vy + fy) / 2:.12g})"
        if len(names) >= 2:
            return f"a gap {d:.3g} wide between {names[0]} and {names[1]} {where}"
        if names:
            return f"a crack {d:.3g} wide in {names[0]} {where}"
        return f"a gap {d:.3g} wide {where}"


def _separate_holes(outer: Polygon, parts: list[Polygon]) -> np.ndarray:
    """Bool array: the obstacle is a simple polygon strictly inside the boundary that
    neither overlaps nor touches another obstacle."""
    if not parts:
        return np.zeros(0, bool)
    arr = np.array(parts, dtype=object)
    ok = shapely.contains_properly(outer, arr) & (shapely.get_num_interior_rings(arr) == 0)
    a, b = shapely.STRtree(arr).query(arr, predicate="intersects")
    ok[a[a != b]] = False
    return ok


def _add_holes(free: Any, holes: list[Polygon]) -> Any:
    """Cut holes that lie strictly inside the free space and touch nothing into it."""
    comps = _polygons_of(free)
    inner = shapely.get_point(shapely.get_exterior_ring(np.array(holes, dtype=object)), 0)
    which, hole_idx = shapely.STRtree(np.array(comps, dtype=object)).query(
        inner, predicate="within")[::-1]
    out = []
    for k, comp in enumerate(comps):
        mine = [holes[i].exterior.coords for i in hole_idx[which == k]]
        out.append(Polygon(comp.exterior.coords, [r.coords for r in comp.interiors] + mine)
                   if mine else comp)
    return MultiPolygon(out) if len(out) > 1 else out[0]
