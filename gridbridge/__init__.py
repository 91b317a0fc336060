"""gridbridge: occupancy grids from polygon maps and files, and the grid planners.

Grid planners take and return world points and answer with :class:`polyplan.PlanResult`
(a :class:`GridPlanResult` that also carries the cells), so they compare row by row with the
exact polygon planners; :func:`compare` does exactly that.

Examples
--------
>>> import polyplan, gridbridge
>>> grid = gridbridge.rasterize(polyplan.datasets.load("office"), 0.2)
>>> res = gridbridge.AStar(grid).query((2.0, 2.0), (27.0, 17.0))
>>> res.status, sorted(gridbridge.PLANNERS)[:3]
(<Status.SOLVED: 'solved'>, ['astar', 'bfs', 'dfs'])
"""

from __future__ import annotations

from .astar import AStar
from .compare import ComparisonRow, compare, comparison_table
from .dijkstra import Dijkstra
from .distance_transform import DistanceTransform
from .dstar_lite import DStarLite
from .formats import (
    Scenario,
    read_image,
    read_movingai,
    read_ros,
    read_scenarios,
    write_image,
    write_movingai,
    write_ros,
)
from .grid import OccupancyGrid
from .grid_planner import PLANNERS, CellPlan, FieldPlanner, GridPlanner, GridPlanResult, register
from .jps import JPS
from .lazy_theta_star import LazyThetaStar
from .line_of_sight import bresenham, line_of_sight, line_of_sight_many, supercover
from .lpa_star import LPAStar
from .moves import MovementRule
from .navigate import MapChange, Navigation, animate, navigate
from .rasterize import rasterize
from .realtime import LRTAStar, RealTimeRun, RTAAStar
from .simplify import simplify
from .theta_star import ThetaStar
from .uninformed_search import BreadthFirst, DepthFirst
from .vectorize import vectorize
from .wavefront import Wavefront

__all__ = [
    "BreadthFirst",
    "DepthFirst",
    "navigate",
    "animate",
    "RealTimeRun",
    "RTAAStar",
    "Navigation",
    "MapChange",
    "LRTAStar",
    "JPS",
    "PLANNERS",
    "AStar",
    "CellPlan",
    "FieldPlanner",
    "ComparisonRow",
    "DStarLite",
    "Dijkstra",
    "DistanceTransform",
    "GridPlanResult",
    "GridPlanner",
    "LPAStar",
    "LazyThetaStar",
    "MovementRule",
    "OccupancyGrid",
    "Scenario",
    "ThetaStar",
    "Wavefront",
    "bresenham",
    "compare",
    "comparison_table",
    "line_of_sight",
    "line_of_sight_many",
    "rasterize",
    "read_image",
    "read_movingai",
    "read_ros",
    "read_scenarios",
    "register",
    "simplify",
    "supercover",
    "vectorize",
    "write_image",
    "write_movingai",
    "write_ros",
]
