"""Any map file as a *world*, and any planner set on any world.

A world is what a map file holds: a :class:`~polyplan.PolygonMap` (GeoJSON, WKT), a
:class:`~polyplan.NavMesh` (Polyanya ``.mesh``, Wavefront ``.obj``) or an
:class:`~gridbridge.OccupancyGrid` (Moving AI ``.map``, ROS ``map.yaml``, images). Every
planner of both registries can run on every world: a polygon planner on a grid plans on the
grid's vectorised free space, a grid planner on a polygon map on its raster, and a mesh
planner on a mesh file keeps that mesh. The CLI and the bench harness both set planners this
way, so a suite and ``polyplan plan`` agree on what a planner was given.

Examples
--------
>>> import polyplan
>>> from gridbridge.bridge.worlds import planner_setting
>>> from gridbridge.bridge.registries import planner_class
>>> pmap = polyplan.datasets.load("office")
>>> s = planner_setting(planner_class("astar"), pmap, resolution=0.5)
>>> type(s.space).__name__, s.check_map is pmap
('OccupancyGrid', True)
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

from gridbridge.bridge.rasterize import rasterize
from gridbridge.bridge.vectorize import vectorize
from gridbridge.grid import OccupancyGrid, read_image, read_movingai, read_ros
from gridbridge.planners.base import GridPlanner
from polyplan.errors import InvalidOptionError
from polyplan.maps import PolygonMap
from polyplan.meshes.navmesh import NavMesh

__all__ = ["SUFFIXES", "FORMATS", "Setting", "read_world", "polygon_map_of",
           "planner_setting"]

#: What each map file ending is read as.
SUFFIXES = {".geojson": "geojson", ".json": "geojson", ".wkt": "wkt", ".mesh": "mesh",
            ".obj": "obj", ".map": "movingai", ".yaml": "ros", ".yml": "ros",
            ".png": "image", ".pgm": "image", ".bmp": "image", ".tif": "image",
            ".tiff": "image", ".jpg": "image", ".jpeg": "image"}

#: The formats in words, for messages.
FORMATS = "a .geojson/.json/.wkt, .mesh/.obj, .map, map.yaml or image file"


def read_world(path: str | Path, *, resolution: float | None = None) -> Any:
    """The world a map file holds: a PolygonMap, a NavMesh or an OccupancyGrid.

    Raises
    ------
    InvalidOptionError
        For an ending that names no format, or an image without ``resolution`` (its cell
        size in map units).
    InvalidMapError
        From the readers, for a file that cannot be read or parsed (naming file and line).
    """
    path = Path(path)
    kind = SUFFIXES.get(path.suffix.lower())
    if kind is None:
        raise InvalidOptionError(f"cannot tell the format of map file {str(path)!r}; give "
                                 f"{FORMATS}")
    # A Path (not a str) tells the readers that this is a file, never inline text.
    if kind == "wkt":
        return PolygonMap.from_wkt(path)
    if kind == "geojson":
        return PolygonMap.from_geojson(path)
    if kind == "mesh":
        return NavMesh.from_polyanya(path)
    if kind == "obj":
        return NavMesh.from_obj(path)
    if kind == "movingai":
        return read_movingai(path)
    if kind == "ros":
        return read_ros(path)
    if resolution is None:
        raise InvalidOptionError(f"image map {str(path)!r} needs a resolution, the cell size "
                                 "in map units")
    return read_image(path, resolution=resolution)


def polygon_map_of(world: Any) -> tuple[PolygonMap, NavMesh | None]:
    """The polygon map of a world, and its mesh when the world is a mesh (else None)."""
    if isinstance(world, PolygonMap):
        return world, None
    if isinstance(world, NavMesh):
        return world.to_pmap(), world
    if isinstance(world, OccupancyGrid):
        return vectorize(world), None
    raise InvalidOptionError(f"a world is a PolygonMap, NavMesh or OccupancyGrid, got "
                             f"{type(world).__name__}")


@dataclass
class Setting:
    """What a planner is built on: ``build(space, **options)`` makes it; every path it
    returns must stay in ``check_map``, the free space it was given as a polygon map (made
    on first use: a caller that only plans never pays for vectorising or inflating it)."""

    space: Any
    build: Callable[..., Any]
    free: Callable[[], PolygonMap]

    @cached_property
    def check_map(self) -> PolygonMap:
        return self.free()


def planner_setting(cls: type, world: Any, *, robot_radius: float = 0.0,
                    resolution: float | None = None,
                    check_map: PolygonMap | None = None) -> Setting:
    """Set planner class ``cls`` on ``world`` for a disk robot of ``robot_radius``.

    A grid planner gets the grid (inflated by the radius) or, on a polygon map or mesh, its
    conservative raster at ``resolution``; a polygon planner gets the polygon map (of the
    grid or the mesh, inflated by the radius); a mesh planner on a mesh world keeps the
    mesh unless the radius changes the free space. ``check_map`` may pass the world's
    polygon map when the caller already has it (vectorising a large grid is not free).

    Raises
    ------
    InvalidOptionError
        For a grid planner on a polygon map or mesh without ``resolution``.
    """
    if issubclass(cls, GridPlanner):
        if isinstance(world, OccupancyGrid):
            grid = world.inflate(robot_radius) if robot_radius else world
            if check_map is not None and not robot_radius:
                return Setting(grid, cls, lambda: check_map)
            return Setting(grid, cls, lambda: vectorize(grid))
        if resolution is None:
            raise InvalidOptionError(f"grid planner {cls.name!r} on a polygon map needs a "
                                     "resolution, the cell size in map units")
        pmap = check_map if check_map is not None else polygon_map_of(world)[0]
        grid = rasterize(pmap, resolution, robot_radius=robot_radius)
        # A conservative raster's free cells lie inside the grown map's free space.
        return Setting(grid, cls,
                       (lambda: pmap.inflate(robot_radius)) if robot_radius else (lambda: pmap))
    if check_map is not None and not isinstance(world, NavMesh):
        pmap, mesh = check_map, None
    else:
        pmap, mesh = polygon_map_of(world)
    if robot_radius:
        pmap, mesh = pmap.inflate(robot_radius), None
    if mesh is not None and "mesh" in inspect.signature(cls).parameters:
        return Setting(pmap, lambda m, **options: cls(m, mesh=mesh, **options), lambda: pmap)
    return Setting(pmap, cls, lambda: pmap)
