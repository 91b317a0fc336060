"""The bridge between polygon maps and grids, both ways, and the comparison across it.

* :func:`rasterize`: a polygon map (grown by a robot radius) to an occupancy grid;
* :func:`vectorize`: an occupancy grid back to a polygon map;
* :func:`simplify`: a grid path shortened by ray shooting;
* :func:`compare` and :func:`comparison_table`: one query exactly and on grids;
* :mod:`~gridbridge.bridge.registries`: one planner lookup across both registries and the
  warm-up before anything is timed (used by the CLI and the bench harness too).
"""

from __future__ import annotations

from gridbridge.bridge.compare import ComparisonRow, compare, comparison_table
from gridbridge.bridge.rasterize import rasterize
from gridbridge.bridge.simplify import simplify
from gridbridge.bridge.vectorize import vectorize

__all__ = ["ComparisonRow", "compare", "comparison_table", "rasterize", "simplify",
           "vectorize"]
