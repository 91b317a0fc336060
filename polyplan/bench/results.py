"""Writing a run: ``results.csv``, ``results.json`` (rows and provenance) and a summary."""

from __future__ import annotations

import csv
import json
import math
import os
import platform
import statistics
import sys
import time
from collections.abc import Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

from polyplan.bench.run import COLUMNS

__all__ = ["write_results", "summary", "provenance"]

_PACKAGES = ("polyplan", "numpy", "scipy", "shapely", "networkx", "numba", "matplotlib")


def provenance(suite: Any, seed: int) -> dict[str, Any]:
    """Versions, Python, CPU, seed, suite hash and date of a run."""
    versions = {}
    for name in _PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {"suite": suite.name, "suite_file": suite.source, "suite_sha256": suite.digest,
            "seed": seed, "python": sys.version.split()[0], "platform": platform.platform(),
            "cpu": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
            "versions": versions, "date": time.strftime("%Y-%m-%dT%H:%M:%S%z")}


def _quantile(xs: Sequence[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(math.ceil(q * len(xs))) - 1)] if xs else math.nan


def summary(rows: Sequence[dict[str, Any]]) -> str:
    """Per map and planner: success rate, median and p95 query ms, median length ratio,
    build s, and the median time over the first planner's on that map."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["map"], r["planner"]), []).append(r)
    base: dict[str, float] = {}
    lines = [f"{'map':<24} {'planner':<20} {'solved':>7} {'median ms':>10} {'p95 ms':>8} "
             f"{'ratio':>7} {'build s':>8} {'x first':>8}"]
    lines.append("-" * len(lines[0]))
    for (m, p), rs in groups.items():
        ok = [r for r in rs if r["status"] == "solved"]
        times = [1e3 * r["query_s"] for r in rs]
        med = statistics.median(times)
        base.setdefault(m, med)
        ratio = statistics.median(r["ratio"] for r in ok) if ok else math.inf
        lines.append(f"{m:<24} {p:<20} {len(ok):>3}/{len(rs):<3} {med:>10.3f} "
                     f"{_quantile(times, 0.95):>8.3f} {ratio:>7.4f} {rs[0]['build_s']:>8.3f} "
                     f"{med / base[m]:>8.2f}")
    return "\n".join(lines)


def write_results(rows: Sequence[dict[str, Any]], meta: dict[str, Any], out: str | Path) -> Path:
    """Write ``results.csv``, ``results.json`` and ``summary.txt`` into ``out`` (made if
    needed); returns the folder."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "results.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow(r)
    # JSON has no infinity: an unsolved row's length and ratio are null.
    clean = [{k: None if isinstance(v, float) and not math.isfinite(v) else v
              for k, v in r.items()} for r in rows]
    with open(out / "results.json", "w") as fh:
        json.dump({"meta": meta, "rows": clean}, fh, indent=1)
    (out / "summary.txt").write_text(summary(rows) + "\n")
    return out
