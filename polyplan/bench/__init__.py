"""``polyplan bench``: one comparative benchmark harness (work in progress, issue 13).

A *suite* (a TOML file, :mod:`~polyplan.bench.suite`) names maps, planners from both
registries with their options, and queries; :func:`~polyplan.bench.run.run_suite` builds
each planner once per map, warms it up, answers every query, validates every path and
returns one row per (map, planner, query, repetition); :mod:`~polyplan.bench.results`
writes them as CSV, JSON and a terminal summary.

This subpackage joins polyplan and gridbridge (grid planners run on rasterised maps), so it
sits just below the CLI in the layering, the only other place that imports both.
"""

from __future__ import annotations

from polyplan.bench.results import summary, write_results
from polyplan.bench.run import run_suite
from polyplan.bench.suite import Suite, load_suite

__all__ = ["Suite", "load_suite", "run_suite", "summary", "write_results"]
