"""GeoJSON polygon maps: the codec behind ``PolygonMap.from_geojson`` and ``to_geojson``.

Two shapes of file are maps:

* a Polygon (or a Feature holding one) whose exterior is the boundary and whose holes are
  the obstacles; a MultiPolygon is the free space itself;
* a FeatureCollection whose features carry ``properties.role``: exactly one ``"boundary"``
  and any number of ``"obstacle"``;
* any file without roles (indoor floor plans such as IMDF, plain footprints), read with
  ``role="free"`` (the union of its polygons is the free space) or ``role="obstacles"``
  (its polygons are obstacles inside their bounding box); points and lines are skipped.

:func:`read_geojson` turns a file, a JSON string or a parsed object into
:class:`GeoJSONMap` (shapely geometry and a name); the map type builds itself from that.
Every problem raises :class:`~polyplan.InvalidMapError` naming the file and the line (for a
feature, the line its object starts on).
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any, NamedTuple

import shapely
from shapely.geometry import MultiPolygon, Polygon, mapping, shape

from polyplan.errors import InvalidMapError, InvalidOptionError
from polyplan.io.files import read_text, where

__all__ = ["ROLES", "GeoJSONMap", "read_geojson", "write_geojson"]

#: The values of ``role`` for files without ``properties.role``.
ROLES = ("free", "obstacles")

_NO_ROLE_FIX = ("or read a file without roles with role='free' (its polygons are the free "
                "space) or role='obstacles' (its polygons are obstacles in their bounding box)")


class GeoJSONMap(NamedTuple):
    """What a GeoJSON map holds: either ``boundary`` (with ``obstacles``) or ``free``."""

    boundary: Polygon | None
    obstacles: list[Any]
    free: MultiPolygon | None
    name: str


def _load(source: str | Path | dict) -> tuple[Any, str, str, str]:
    """The parsed JSON, the label for messages (the file, or what was given), the file's
    stem (the default name) and the raw text (for line numbers)."""
    if isinstance(source, dict):
        return source, "GeoJSON object", "", ""
    text = str(source)
    if isinstance(source, Path) or not text.lstrip().startswith(("{", "[")):
        path, raw = read_text(Path(text), "GeoJSON map file")
        label, stem = str(path), path.stem
    else:
        raw, label, stem = text, "GeoJSON text", ""
    try:
        return json.loads(raw), label, stem, raw
    except json.JSONDecodeError as exc:
        raise InvalidMapError(
            f"{where(label, exc.lineno)}: not valid JSON: {exc.msg} (column {exc.colno})"
        ) from exc
    except RecursionError as exc:
        raise InvalidMapError(
            f"{label}: JSON nested too deeply to read; a GeoJSON map nests a few levels "
            "(collection, feature, geometry, rings, points)") from exc


def _feature_lines(raw: str, count: int) -> list[int] | None:
    """The line each of the ``count`` features of a FeatureCollection starts on, read from
    the text (None where it cannot be told: a parsed object, or an unusual layout)."""
    if not raw:
        return None
    m = re.search(r'"features"\s*:\s*\[', raw)
    if m is None:
        return None
    decoder = json.JSONDecoder()
    pos, lines = m.end(), []
    for _ in range(count):
        while pos < len(raw) and raw[pos] in " \t\r\n,":
            pos += 1
        try:
            _, end = decoder.raw_decode(raw, pos)
        except json.JSONDecodeError:
            return None
        lines.append(raw.count("\n", 0, pos) + 1)
        pos = end
    return lines


def _shape(geom: Any, what: str) -> Any:
    if not isinstance(geom, dict):
        raise InvalidMapError(f"{what} is missing or not a GeoJSON geometry object")
    try:
        return shape(geom)
    except (AttributeError, KeyError, TypeError, ValueError, IndexError, RecursionError,
            shapely.errors.ShapelyError) as exc:
        raise InvalidMapError(f"{what} is not a GeoJSON geometry: {exc}; a geometry's type "
                              "is Polygon, MultiPolygon, ... with coordinates nested to "
                              "match") from exc


def _collection(data: dict, label: str, raw: str) -> tuple[Polygon, list[Any]]:
    feats = data.get("features")
    if not isinstance(feats, list):
        raise InvalidMapError(
            f"{label}: the FeatureCollection's 'features' must be a list of GeoJSON features"
        )
    lines = _feature_lines(raw, len(feats)) or [None] * len(feats)
    boundary, obstacles = None, []
    for k, (feat, line) in enumerate(zip(feats, lines)):
        at = f"{where(label, line)}: feature {k}"
        props = feat.get("properties") if isinstance(feat, dict) else None
        if not isinstance(feat, dict) or not isinstance(props or {}, dict):
            raise InvalidMapError(
                f"{at} must be an object whose 'properties' object holds its role "
                "('boundary' or 'obstacle')"
            )
        role = (props or {}).get("role")
        geom = _shape(feat.get("geometry"), at)
        if role == "boundary":
            if boundary is not None:
                raise InvalidMapError(
                    f"{at} is a second boundary; a map has exactly one feature with role "
                    "'boundary'"
                )
            if not isinstance(geom, Polygon):
                raise InvalidMapError(
                    f"{at}: the boundary must be a Polygon, got {geom.geom_type}; use one "
                    "Polygon for the outer boundary"
                )
            boundary = geom
        elif role == "obstacle":
            obstacles.append(geom)
        else:
            raise InvalidMapError(
                f"{at} has role {role!r}; give each feature properties.role 'boundary' or "
                f"'obstacle', {_NO_ROLE_FIX}"
            )
    if boundary is None:
        raise InvalidMapError(
            f"{label}: the FeatureCollection has no feature with role 'boundary'; add one, "
            f"{_NO_ROLE_FIX}"
        )
    return boundary, obstacles


def _polygons(data: dict, label: str, raw: str) -> list[Any]:
    """Every polygon of a GeoJSON object, whatever the roles (points and lines skipped)."""
    kind = data.get("type")
    if kind == "FeatureCollection":
        feats = data.get("features")
        if not isinstance(feats, list):
            raise InvalidMapError(f"{label}: the FeatureCollection's 'features' must be a "
                                  "list of GeoJSON features")
        lines = _feature_lines(raw, len(feats)) or [None] * len(feats)
        geoms = []
        for k, (feat, line) in enumerate(zip(feats, lines)):
            at = f"{where(label, line)}: feature {k}"
            if not isinstance(feat, dict):
                raise InvalidMapError(f"{at} must be a GeoJSON Feature object")
            if feat.get("geometry") is not None:  # IMDF features may have none
                geoms.append(_shape(feat.get("geometry"), at))
    else:
        geoms = [_shape(data.get("geometry") if kind == "Feature" else data,
                        f"{label}: the geometry")]
    polys = [g for g in shapely.get_parts(geoms) if g.geom_type in ("Polygon", "MultiPolygon")]
    polys = [q for g in polys for q in shapely.get_parts(g) if not q.is_empty]
    if not polys:
        raise InvalidMapError(f"{label}: holds no Polygon or MultiPolygon to make a map of")
    return polys


def _name_of(value: Any) -> str:
    """A map name from a ``name`` property: a string, or the first string of a
    translations object (IMDF's ``{"en": "Office"}``); anything else gives no name."""
    if isinstance(value, str):
        return value
    if isinstance(value, dict):
        return next((v for v in value.values() if isinstance(v, str)), "")
    return ""


def read_geojson(source: str | Path | dict, *, name: str = "", role: str | None = None
                 ) -> GeoJSONMap:
    """The map a GeoJSON source holds.

    Parameters
    ----------
    source : path, JSON text or dict
        A file path, a JSON string, or a parsed GeoJSON object.
    name : str, optional
        The map's label; defaults to the top-level ``name``, ``properties.name`` (the first
        string of a translations object), or the file stem.
    role : {None, "free", "obstacles"}, default None
        None reads the roles from the file (see the module). For a file without them,
        ``"free"`` makes the union of its polygons the free space and ``"obstacles"`` makes
        its polygons obstacles inside their common bounding box; ``properties.role`` is
        then ignored and points and lines are skipped.

    Returns
    -------
    GeoJSONMap

    Raises
    ------
    InvalidMapError
        For unreadable or invalid JSON, a geometry that is no map, or features without
        roles; the message names the file and the line.

    Examples
    --------
    >>> gj = {"type": "Polygon", "coordinates": [[[0, 0], [4, 0], [4, 4], [0, 4]],
    ...                                          [[1, 1], [2, 1], [2, 2], [1, 2]]]}
    >>> m = read_geojson(gj)
    >>> m.boundary.area, m.obstacles, m.free
    (15.0, [], None)
    >>> rooms = {"type": "FeatureCollection", "features": [
    ...     {"type": "Feature", "properties": {"category": "room"}, "geometry": {
    ...         "type": "Polygon", "coordinates": [[[0, 0], [3, 0], [3, 2], [0, 2]]]}},
    ...     {"type": "Feature", "properties": {"category": "room"}, "geometry": {
    ...         "type": "Polygon", "coordinates": [[[3, 0], [5, 0], [5, 2], [3, 2]]]}}]}
    >>> read_geojson(rooms, role="free").free.area
    10.0
    """
    if role is not None and role not in ROLES:
        raise InvalidOptionError(f"role must be None, 'free' or 'obstacles', got {role!r}")
    data, label, stem, raw = _load(source)
    if not isinstance(data, dict):
        raise InvalidMapError(
            f"{label} holds a JSON {type(data).__name__}, not a GeoJSON object; give a "
            "Polygon or a FeatureCollection"
        )
    props = data.get("properties")
    name = name or _name_of(data.get("name")) or (
        _name_of(props.get("name")) if isinstance(props, dict) else "") or stem
    if role is not None:
        polys = _polygons(data, label, raw)
        if role == "free":
            free = shapely.union_all(polys)
            return GeoJSONMap(None, [], MultiPolygon(list(shapely.get_parts(free))), name)
        box = shapely.box(*shapely.total_bounds(polys))
        return GeoJSONMap(box, polys, None, name)
    kind = data.get("type")
    if kind == "FeatureCollection":
        boundary, obstacles = _collection(data, label, raw)
        return GeoJSONMap(boundary, obstacles, None, name)
    geom = _shape(data.get("geometry") if kind == "Feature" else data, f"{label}: the geometry")
    if isinstance(geom, Polygon):
        return GeoJSONMap(geom, [], None, name)
    if isinstance(geom, MultiPolygon):
        return GeoJSONMap(None, [], geom, name)
    raise InvalidMapError(
        f"{label}: GeoJSON geometry of type {geom.geom_type} cannot be a map; use a Polygon "
        "with holes or a FeatureCollection with boundary/obstacle roles"
    )


def write_geojson(boundary: Polygon, obstacles: Any, name: str) -> dict:
    """A FeatureCollection with one ``"boundary"`` feature and one ``"obstacle"`` feature
    per obstacle: what :func:`read_geojson` reads back."""
    feats = [{"type": "Feature", "properties": {"role": "boundary"},
              "geometry": mapping(boundary)}]
    feats += [{"type": "Feature", "properties": {"role": "obstacle"},
               "geometry": mapping(o)} for o in obstacles]
    return {"type": "FeatureCollection", "name": name, "features": feats}
