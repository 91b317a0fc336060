"""A run's files: ``results.csv``, ``results.json`` (rows and provenance), ``summary.txt``
and the plots.

The JSON file is the stored run: :func:`read_results` loads it back, and ``polyplan bench
report RESULTS.json [--against OLD.json]`` regenerates the summary and the plots
(:mod:`polyplan.bench.plots`) from it, and compares it with an earlier run.
"""

from __future__ import annotations

import csv
import json
import math
import os
import platform
import sys
import time
from collections.abc import Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

from polyplan.bench.plots import write_plots
from polyplan.bench.tables import summary
from polyplan.bench.tasks import COLUMNS
from polyplan.errors import InvalidMapError

__all__ = ["write_results", "read_results", "provenance"]

_PACKAGES = ("polyplan", "numpy", "scipy", "shapely", "networkx", "numba", "matplotlib",
             "trimesh", "tqdm", "dask", "distributed", "extremitypathfinder", "pyvisgraph",
             "w9-pathfinding", "pathfinding", "ompl")


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def provenance(suite: Any, seed: int, **extra: Any) -> dict[str, Any]:
    """Versions, Python, CPU, seed, suite hash and date of a run (``extra`` added)."""
    versions = {}
    for name in _PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {"suite": suite.name, "suite_file": suite.source, "suite_sha256": suite.digest,
            "seed": seed, "baseline": suite.baseline, "python": sys.version.split()[0],
            "platform": platform.platform(), "cpu": _cpu_model(), "cpus": os.cpu_count(),
            "versions": versions, "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"), **extra}


def _plain(v: Any) -> Any:
    # JSON has no infinity or nan: they are stored as strings and read back as floats.
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    return v


def write_results(rows: Sequence[dict[str, Any]], meta: dict[str, Any], out: str | Path, *,
                  plots: bool = True) -> Path:
    """Write ``results.csv``, ``results.json``, ``summary.txt`` and (with ``plots``) the PNG
    plots into ``out`` (made if needed); returns the folder."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "results.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow(r)
    with open(out / "results.json", "w") as fh:
        json.dump({"meta": meta, "rows": [{k: _plain(v) for k, v in r.items()} for r in rows]},
                  fh, indent=1)
    (out / "summary.txt").write_text(summary(rows, meta.get("baseline", "")) + "\n")
    if plots:
        write_plots(rows, out)
    return out


def read_results(path: str | Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """``(meta, rows)`` of a stored run (a ``results.json``, or the folder holding one).

    Raises
    ------
    InvalidMapError
        For a file that cannot be read or is not a run's JSON (naming it).
    """
    path = Path(path)
    if path.is_dir():
        path = path / "results.json"
    try:
        data = json.loads(path.read_text())
        meta, raw = data["meta"], data["rows"]
    except OSError as exc:
        raise InvalidMapError(f"cannot read results {str(path)!r}: {exc.strerror or exc}") \
            from None
    except (ValueError, KeyError, TypeError):
        raise InvalidMapError(f"{str(path)!r} is not a results.json written by polyplan bench "
                              "(it needs 'meta' and 'rows')") from None
    special = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}
    rows = [{k: special.get(v, v) if isinstance(v, str) else v for k, v in r.items()}
            for r in raw]
    return meta, rows
