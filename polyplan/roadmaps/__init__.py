"""Planners on roadmaps: graphs of points of the free space joined by free segments.

* :class:`VisibilityGraph`: the (reduced) visibility graph, exact;
* :class:`MinimalConstruct`: A* that discovers the visibility graph while it searches, exact;
* :class:`GoalField`: exact paths to a goal from any start, its field cached; with
  :func:`shortest_path_map`;
* :class:`VoronoiRoadmap`: maximum-clearance paths along the generalised Voronoi diagram;
* :class:`ClearancePlanner`: shortest paths that keep a clearance, with exact arcs;
* :class:`PRM`: probabilistic roadmaps (PRM, PRM*, Lazy PRM) of seeded free samples.
"""

from __future__ import annotations

# isort: off
# The visibility graph registers first: it is the reference the others are measured against.
from polyplan.roadmaps.visibility_graph import VisibilityGraph
from polyplan.roadmaps import goal_field
from polyplan.roadmaps.clearance import ClearancePlanner
from polyplan.roadmaps.goal_field import GoalField, shortest_path_map
from polyplan.roadmaps.minimal_construct import MinimalConstruct
from polyplan.roadmaps.voronoi_roadmap import VoronoiRoadmap
from polyplan.roadmaps.prm import PRM
# isort: on

__all__ = ["PRM", "ClearancePlanner", "GoalField", "MinimalConstruct", "VisibilityGraph",
           "VoronoiRoadmap", "goal_field", "shortest_path_map"]
