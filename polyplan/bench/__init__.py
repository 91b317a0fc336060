"""``polyplan bench``: one comparative benchmark harness.

A *suite* (a TOML file, :mod:`~polyplan.bench.suite`) names maps, planners from both
registries and other projects' planners (:mod:`~polyplan.bench.peers`) with their options,
and queries (:mod:`~polyplan.bench.queries`); :func:`~polyplan.bench.run.run_suite` builds
each planner once per map, warms it up, answers every query, validates every path and
returns one row per (map, planner, query, repetition), in this process or on a Dask
cluster (:mod:`~polyplan.bench.cluster`); :mod:`~polyplan.bench.results` writes them as
CSV and JSON with their provenance, :mod:`~polyplan.bench.tables` sums them up and
:mod:`~polyplan.bench.plots` draws them.

This subpackage joins polyplan and gridbridge (grid planners run on rasterised maps), so it
sits just below the CLI in the layering, the only other place that imports both.

Examples
--------
>>> from polyplan.bench import load_suite, run_suite, summary
>>> rows = run_suite(load_suite('[queries]\\ncount = 3\\n[[maps]]\\nname = "office"\\n'
...                             '[[planners]]\\nname = "visibility_graph"\\n'
...                             '[[planners]]\\nname = "funnel"\\n'))
>>> [line.split()[:3] for line in summary(rows).splitlines()[2:]]
[['office', 'visibility_graph', '3/3'], ['office', 'funnel', '3/3']]
"""

from __future__ import annotations

from polyplan.bench.queries import sample_queries
from polyplan.bench.results import provenance, read_results, write_results
from polyplan.bench.run import run_suite
from polyplan.bench.suite import Suite, load_suite
from polyplan.bench.tables import markdown, regression, summary

__all__ = ["Suite", "load_suite", "run_suite", "sample_queries", "summary", "markdown",
           "regression",
           "write_results", "read_results", "provenance"]
