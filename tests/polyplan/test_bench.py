"""The bench harness (work in progress, issue 13): the issue's minimal suite form."""

from __future__ import annotations

import csv
import json

import pytest

from polyplan import InvalidMapError, InvalidOptionError
from polyplan.bench import load_suite, run_suite
from polyplan.bench.run import COLUMNS
from polyplan.cli import main

MINIMAL = """
name = "example"
seed = 7
[queries]
count = 4
[[maps]]
name = "office"
[[maps]]
random_world = { n = 20, seed = 3 }
[[planners]]
name = "visibility_graph"
[[planners]]
name = "astar"
resolution = 0.2
"""


def test_the_minimal_suite_runs_and_every_row_is_checked(tmp_path):
    rows = run_suite(load_suite(MINIMAL))
    assert len(rows) == 2 * 2 * 4
    assert all(set(r) == set(COLUMNS) for r in rows)
    exact = [r for r in rows if r["planner"] == "visibility_graph"]
    assert all(r["status"] == "solved" and r["ratio"] == pytest.approx(1.0, abs=1e-12)
               for r in exact)
    grid = [r for r in rows if r["planner"] == "astar" and r["status"] == "solved"]
    # A conservative raster's path is a valid path of the map: never shorter than exact.
    assert grid and all(r["ratio"] >= 1.0 - 1e-9 for r in grid)
    assert all(r["compile_s"] >= 0 and r["build_s"] >= 0 and r["query_s"] > 0 for r in rows)


def test_cli_writes_csv_json_and_summary(tmp_path, capsys):
    suite = tmp_path / "s.toml"
    suite.write_text(MINIMAL)
    out = tmp_path / "out"
    rc = main(["bench", str(suite), "--out", str(out), "--queries", "2", "--only",
               "visibility_graph"])
    assert rc == 0
    with open(out / "results.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 * 2 and {r["planner"] for r in rows} == {"visibility_graph"}
    data = json.loads((out / "results.json").read_text())
    assert data["meta"]["suite_sha256"] and data["meta"]["versions"]["numpy"]
    assert len(data["rows"]) == 4
    assert "visibility_graph" in (out / "summary.txt").read_text()
    assert "visibility_graph" in capsys.readouterr().out


@pytest.mark.parametrize(("text", "word"), [
    ('[[maps]]\nname = "office"\n', "at least one [[planners]]"),
    ('[[planners]]\nname = "astar"\n', "at least one [[maps]]"),
    ('colour = 1\n[[maps]]\nname = "office"\n[[planners]]\nname = "astar"\n',
     "unknown key 'colour'"),
    ('[[maps]]\nname = "office"\npath = "x.wkt"\n[[planners]]\nname = "astar"\n',
     "exactly one of"),
    ('[queries]\ncount = 0\n[[maps]]\nname = "office"\n[[planners]]\nname = "astar"\n',
     "queries.count"),
])
def test_bad_suites_name_the_key(text, word):
    with pytest.raises(InvalidOptionError, match=word.replace("[", r"\[").replace("]", r"\]")):
        load_suite(text)


def test_unreadable_suites_are_map_errors(tmp_path):
    with pytest.raises(InvalidMapError, match="not a TOML suite"):
        load_suite("name = \n")
    with pytest.raises(InvalidMapError, match="cannot read suite file"):
        load_suite(tmp_path / "nope.toml")


def test_a_grid_planner_without_resolution_is_refused():
    suite = load_suite('[queries]\ncount = 1\n[[maps]]\nname = "office"\n'
                       '[[planners]]\nname = "astar"\n')
    with pytest.raises(InvalidOptionError, match="needs resolution"):
        run_suite(suite)
