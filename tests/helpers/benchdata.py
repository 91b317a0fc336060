"""The Moving AI benchmark files for tests: where they are, and how exact their lengths are.

The files live outside the repository, in ``../shared/benchmarks`` next to the checkout (or
wherever the environment variable ``POLYPLAN_BENCHMARKS`` points); they are never copied
into it. Tests that read them carry :data:`requires_benchmarks`, so they skip cleanly where
the folder is absent::

    from helpers.benchdata import load_grid, load_scenarios, requires_benchmarks, tolerance

    @requires_benchmarks
    def test_astar_on_arena():
        grid = load_grid("arena")
        for s in load_scenarios("arena")[:20]:
            res = AStar(grid).query(s.start_point, s.goal_point)
            assert abs(res.cost - s.optimal_length) <= tolerance("arena", s.optimal_length)

See ``../shared/benchmarks/README.md`` for the formats and how the lengths were checked.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import pytest

from polyplan.bench.suite import benchmark_data

#: The benchmark folder (holding ``movingai/``).
BENCH = benchmark_data(Path(__file__).resolve().parent) or \
    Path(__file__).resolve().parents[2].parent / "shared" / "benchmarks"

#: The Polyanya meshes (and their scenarios) of the benchmark folder.
MESHES = BENCH / "meshes" / "polyanya_v2"

requires_benchmarks = pytest.mark.skipif(
    not BENCH.is_dir(),
    reason="../shared/benchmarks (Moving AI data) not found; it is present in CI",
)

#: Map name -> (.map file, .scen file), relative to ``BENCH / "movingai"``.
FILES: dict[str, tuple[str, str]] = {
    "arena": ("dao/arena.map", "dao/arena.map.scen"),
    "arena2": ("dao/arena2.map", "dao/arena2.map.scen"),
    "brc202d": ("dao/brc202d.map", "dao/brc202d.map.scen"),
    "Berlin_1_256": ("street/Berlin_1_256.map", "street/Berlin_1_256.map.scen"),
    "maze512-1-0": ("maze/maze512-1-0.map", "maze/maze512-1-0.map.scen"),
    "random512-10-0": ("random/random512-10-0.map", "random/random512-10-0.map.scen"),
    "8room_000": ("room/8room_000.map", "room/8room_000.map.scen"),
    "AR0011SR": ("bg512/AR0011SR.map", "bg512/AR0011SR.map.scen"),
    "IceFloes": ("sc1/IceFloes.map", "sc1/IceFloes.map.scen"),
    "room-32-32-4": ("mapf/room-32-32-4.map", "mapf/room-32-32-4-random-1.scen"),
    "random-32-32-10": ("mapf/random-32-32-10.map", "mapf/random-32-32-10-random-1.scen"),
    "random-64-64-10": ("mapf/random-64-64-10.map", "mapf/random-64-64-10-random-1.scen"),
}

#: Maps of at most 64 x 64 cells: cheap enough for any test.
SMALL_MAPS = ["arena", "room-32-32-4", "random-32-32-10", "random-64-64-10"]

#: The other maps (209 x 281 up to 530 x 481), for sampled queries or benchmarks.
LARGE_MAPS = ["arena2", "Berlin_1_256", "IceFloes", "brc202d", "maze512-1-0", "random512-10-0",
              "8room_000", "AR0011SR"]

#: Every map, small first.
ALL_MAPS = SMALL_MAPS + LARGE_MAPS

#: Maps whose scenario file is of the older generation (lengths with 6 significant digits).
OLD_STYLE = frozenset({"arena", "brc202d", "IceFloes"})


def _name(name: str | os.PathLike) -> str:
    """``"arena"`` from ``"arena"``, ``"arena.map"``, ``".../arena.map.scen"`` or
    ``".../room-32-32-4-random-1.scen"``."""
    base = Path(name).name
    for suffix in (".scen", ".map"):
        base = base.removesuffix(suffix)
    if base not in FILES:
        base = base.removesuffix("-random-1")
    if base not in FILES:
        raise KeyError(f"no Moving AI benchmark named {str(name)!r}; known: {', '.join(FILES)}")
    return base


def map_path(name: str) -> Path:
    """The ``.map`` file of a benchmark map, e.g. ``map_path("arena")``."""
    return BENCH / "movingai" / FILES[_name(name)][0]


def scen_path(name: str) -> Path:
    """The ``.scen`` file of a benchmark map, e.g. ``scen_path("room-32-32-4")``."""
    return BENCH / "movingai" / FILES[_name(name)][1]


@functools.cache
def load_grid(name: str):
    """The benchmark map as an :class:`~gridbridge.OccupancyGrid` (read once per session)."""
    from gridbridge import read_movingai

    return read_movingai(map_path(name))


@functools.cache
def load_scenarios(name: str) -> tuple:
    """The benchmark's scenarios as a tuple of :class:`~gridbridge.io.formats.Scenario`."""
    from gridbridge import read_scenarios

    return tuple(read_scenarios(scen_path(name)))


def tolerance(scen_file: str | os.PathLike, length: float) -> float:
    """How far a correct optimal length may be from the one printed in a ``.scen`` file.

    The README's recommendation: ``1e-6 + 3e-10 * length`` absolute for the current files
    (8 decimals, generated with sqrt 2 truncated to 1.414213562, so biased low by up to
    3.7e-10 per diagonal), and ``1e-5 * length`` (relative) for the older files of arena,
    brc202d and IceFloes (6 significant digits).

    Parameters
    ----------
    scen_file : str or Path
        A map name (``"arena"``) or the scenario file's name or path.
    length : float
        The optimal length printed in the file.
    """
    if _name(scen_file) in OLD_STYLE:
        return 1e-5 * abs(length)
    return 1e-6 + 3e-10 * abs(length)
