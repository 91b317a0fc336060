"""polyplan: exact path planning on polygon maps.

Polygon maps (shapely), one result type, one planner protocol and registry, a shared
networkx graph layer, and the planners that work on polygon maps directly.

Examples
--------
>>> import polyplan
>>> pmap = polyplan.datasets.load("office")
>>> res = polyplan.shortest_path(pmap, (2.0, 2.0), (27.0, 17.0))
>>> res.status
<Status.SOLVED: 'solved'>
"""

from __future__ import annotations

from . import datasets, goal_field, roadmap
from .cell_decomposition import CellDecomposition
from .clearance import ClearancePlanner
from .errors import InvalidMapError, InvalidQueryError, NoPathError, PolyplanError
from .funnel import Funnel
from .goal_field import GoalField
from .minimal_construct import MinimalConstruct
from .navmesh import NavMesh
from .plotting import plot
from .polyanya import Polyanya
from .polygon_map import EPS, PolygonMap
from .random_world import random_world
from .registry import PLANNERS, Planner, register, shortest_path
from .result import BuildStats, PlanResult, SearchStats, Status, path_length
from .visibility_graph import VisibilityGraph
from .voronoi_roadmap import VoronoiRoadmap

__version__ = "0.1.0"

__all__ = [
    "EPS",
    "PLANNERS",
    "BuildStats",
    "CellDecomposition",
    "ClearancePlanner",
    "Funnel",
    "GoalField",
    "InvalidMapError",
    "InvalidQueryError",
    "MinimalConstruct",
    "NavMesh",
    "NoPathError",
    "PlanResult",
    "Polyanya",
    "Planner",
    "PolygonMap",
    "PolyplanError",
    "SearchStats",
    "Status",
    "VisibilityGraph",
    "VoronoiRoadmap",
    "datasets",
    "goal_field",
    "path_length",
    "plot",
    "random_world",
    "register",
    "roadmap",
    "shortest_path",
]
