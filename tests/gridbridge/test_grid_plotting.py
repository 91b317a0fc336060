"""gridbridge.plot and the notebook pictures of maps, meshes and grids."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import gridbridge  # noqa: E402
import polyplan  # noqa: E402
from polyplan import InvalidOptionError  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def arena():
    """A 2 x 2 m free patch with a wall in a 6 x 6 m blocked square, origin (-3, -3)."""
    blocked = np.ones((60, 60), bool)
    blocked[20:40, 20:40] = False
    blocked[25:35, 30] = True
    return gridbridge.OccupancyGrid(blocked, resolution=0.1, origin=(-3.0, -3.0))


def test_plot_draws_in_world_coordinates_zoomed_to_the_free_cells(arena):
    res = gridbridge.AStar(arena).query((-0.8, 0.0), (0.8, 0.0))
    field = gridbridge.DistanceTransform(arena).field((0.8, 0.0))
    ax = gridbridge.plot(arena, res, field=field, visited=True)
    try:
        # The path, its two end markers, the grid, the field and the visited cells.
        assert len(ax.lines) == 1 and len(ax.collections) == 2 and len(ax.images) == 3
        np.testing.assert_array_equal(ax.lines[0].get_xydata(), res.path)
        assert ax.images[0].get_extent() == [-3.0, 3.0, -3.0, 3.0]
        x0, x1 = ax.get_xlim()
        y0, y1 = ax.get_ylim()
        # Free cells span -1..1 m; the view adds about a cell, not the 6 m square.
        assert -1.3 < x0 < -1.0 and 1.0 < x1 < 1.3 and -1.3 < y0 < -1.0 and 1.0 < y1 < 1.3
        assert ax.get_title() == f"astar: {res.length:.4g}"
        assert len(ax.figure.axes) == 2  # the colour bar
    finally:
        plt.close(ax.figure)


def test_moving_ai_orientation_puts_row_0_on_top(arena):
    ax = gridbridge.plot(arena, movingai=True)
    try:
        y0, y1 = ax.get_ylim()
        assert y0 > y1
    finally:
        plt.close(ax.figure)


def test_plot_checks_its_arguments(arena):
    for kw, word in (({"field": np.zeros((3, 3))}, "field"), ({"visited": "yes"}, "visited")):
        with pytest.raises(InvalidOptionError, match=word):
            gridbridge.plot(arena, **kw)
    with pytest.raises(InvalidOptionError, match="OccupancyGrid"):
        gridbridge.plot(polyplan.datasets.load("office"))
    with pytest.raises(InvalidOptionError, match="result"):
        gridbridge.plot(arena, "path")


def test_maps_meshes_and_grids_show_themselves_in_notebooks(arena):
    office = polyplan.datasets.load("office")
    before = plt.get_fignums()
    for obj in (office, polyplan.NavMesh.triangulated(office), arena):
        assert obj._repr_png_().startswith(PNG)
    assert plt.get_fignums() == before  # no pyplot figure is left open


def test_polyplan_plot_zooms_to_the_free_space(arena):
    pmap = gridbridge.vectorize(arena)
    ax = polyplan.plot(pmap)
    try:
        x0, x1 = ax.get_xlim()
        assert -1.2 < x0 < -1.0 and 1.0 < x1 < 1.2  # not the 6 m blocked square
    finally:
        plt.close(ax.figure)
