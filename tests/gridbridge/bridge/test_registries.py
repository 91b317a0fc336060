"""The joint registry lookup and the warm-up that compiles kernels before anything is timed."""

from __future__ import annotations

import pytest

import polyplan
from gridbridge.bridge import registries
from gridbridge.bridge.registries import planner_class, warm_up
from polyplan import InvalidOptionError


def test_planner_class_finds_both_registries_and_names_them_when_it_fails():
    assert planner_class("astar").name == "astar"
    assert planner_class("polyanya") is polyplan.Polyanya
    with pytest.raises(InvalidOptionError, match="polygon maps.*grids"):
        planner_class("no_such_planner")


@pytest.fixture
def fresh(monkeypatch):
    """No class warmed yet in this process, and a record of the child processes asked for."""
    calls = []
    monkeypatch.setattr(registries, "_FIRST", {})
    monkeypatch.setattr(registries, "_warm_in_children",
                        lambda names, workers: calls.append((names, workers)))
    return calls


def test_a_cold_cache_hands_the_rest_to_child_processes(fresh, monkeypatch):
    monkeypatch.setattr(registries, "_COLD_S", -1.0)  # every first query counts as compiling
    # A* probes the cache wherever it stands; the slowest compiles go first, and the two
    # planners that share the shadow scan go to one child.
    names = ("jps", "minimal_construct", "astar", "dijkstra", "hpa_star", "visibility_graph")
    classes = [planner_class(n) for n in names]
    out = warm_up(classes, workers=2)
    assert fresh == [([("visibility_graph", "minimal_construct"), ("hpa_star",), ("jps",),
                       ("dijkstra",)], 2)]
    assert set(out) == set(classes) and all(s >= 0.0 for s in out.values())


def test_without_astar_the_first_class_probes(fresh, monkeypatch):
    monkeypatch.setattr(registries, "_COLD_S", -1.0)
    classes = [planner_class(n) for n in ("jps", "dijkstra", "bfs")]
    warm_up(classes, workers=3)
    assert fresh == [([("dijkstra",), ("bfs",)], 2)]


def test_a_warm_cache_or_one_worker_compiles_nothing_elsewhere(fresh, monkeypatch):
    classes = [planner_class(n) for n in ("astar", "jps")]
    monkeypatch.setattr(registries, "_COLD_S", float("inf"))
    warm_up(classes, workers=4)
    assert fresh == []
    monkeypatch.setattr(registries, "_FIRST", {})
    monkeypatch.setattr(registries, "_COLD_S", -1.0)
    warm_up(classes, workers=1)
    assert fresh == []


def test_child_processes_really_run():
    # Spawned children import both packages and warm their classes (from the cache here).
    assert registries._warm_in_children([("astar",), ("visibility_graph", "funnel")], 2)
    assert not registries._warm_in_children([("no_such_planner",)], 2)
