"""Navigation meshes and the planners on them.

* :class:`NavMesh` (:mod:`~polyplan.meshes.navmesh`): convex cells sharing edges (portals),
  point location, checks and conversions; its files are read and written by the codecs
  :mod:`polyplan.io.polyanya_mesh` and :mod:`polyplan.io.obj`;
* :mod:`~polyplan.meshes.builders`: the cells of a map (constrained Delaunay triangles,
  Hertel--Mehlhorn merging, vertical trapezoids), as plain data;
* :mod:`~polyplan.meshes.analysis`: the fans, corners, walls and dead ends of a mesh, as the
  flat tables Polyanya's compiled search reads;
* :mod:`~polyplan.meshes.portal_graph`: the graph on a mesh's portals and its search between
  two points, shared by the two planners below that run A* on it;
* :class:`~polyplan.meshes.mesh_planner.MeshPlanner`: their base, which lets the mesh
  locate (and so check) a query's ends;
* :class:`CellDecomposition`: the textbook roadmap of cell centroids and portal midpoints;
* :class:`Funnel`: A* to a channel of cells, then the funnel algorithm;
* :class:`Polyanya`: optimal any-angle search on the mesh;
* :class:`MeshRefinement`: the lectures' fast approximation: the best corner of the start's
  cell by a goal's precomputed distances, refined by ray shooting (it reads a
  :class:`~polyplan.GoalField`, so this subpackage sits above the roadmaps).
"""

from __future__ import annotations

from polyplan.meshes.cell_decomposition import CellDecomposition
from polyplan.meshes.funnel import Funnel
from polyplan.meshes.mesh_refinement import MeshRefinement
from polyplan.meshes.navmesh import NavMesh
from polyplan.meshes.polyanya import Polyanya

__all__ = ["CellDecomposition", "Funnel", "MeshRefinement", "NavMesh", "Polyanya"]
