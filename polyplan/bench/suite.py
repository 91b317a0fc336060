"""The suite format: what a benchmark runs.

Minimal form::

    name = "example"
    seed = 7
    [queries]
    count = 20                      # seeded random free pairs per map
    [[maps]]
    name = "office"                 # a shipped map, or path = "file" (any readable format)
    [[maps]]
    random_world = { n = 50, seed = 3 }
    [[planners]]
    name = "visibility_graph"       # any registry name, with its options as keys
    [[planners]]
    name = "astar"
    resolution = 0.2                # grid planners on a polygon map: rasterised at this size

The full form adds, at the top: ``repetitions`` (default 1), ``time_limit`` (seconds per
query; a slower answer is a ``timeout``), ``baseline`` (the planner label the summary's
time ratios divide by; default the first), ``memory`` (true: measure each build's peak
memory with ``tracemalloc`` in a second, untimed build), ``clearance`` (true: each path's
smallest distance to the walls between its first and last turn, and its mean distance, as
columns).

In ``[queries]``: ``mix`` (weights of the kinds of random pair, ``{ random = 1, near = 1,
far = 1, in_sight = 1, out_of_sight = 1 }``), ``goals`` (instead: random starts sharing that
many goals), ``pairs`` (given queries, ``[[[sx, sy], [gx, gy]], ...]``), ``scen``, ``limit``
and ``sample`` (a Moving AI scenario file for every map, and its first ``limit`` or a seeded
``sample`` of its queries; ``top_fraction = 0.1`` keeps only the scenarios whose bucket is
at least 0.9 of the file's largest, the long queries, before ``limit`` and ``sample``),
``clear`` (random query ends at least this far from every wall, in map units: for planners
that keep a clearance).

In a ``[[maps]]`` table: ``label``, ``pairs``, ``scen``, ``limit``, ``sample``,
``top_fraction``, ``clear``, ``resolution`` (the cell size of an image map) and
``optimum = false`` (no visibility-graph reference on a map too large for it).

``[[peers]]`` tables name other projects' planners (:mod:`polyplan.bench.peers`) with their
options, like planners. ``[[navigators]]`` tables name :func:`gridbridge.navigate` runs
(``dstar_lite``, ``astar``, ``backward_astar``, ``rtaa``: sense, replan and move in unknown
terrain) with its options (``sensor_radius``, ``lookahead``, ...); a map may then be a
``random_grid = { n = 128, density = 0.2, seed = 1 }``. A planner, peer or navigator table
may also say ``maps`` (the labels of the maps it runs on), ``max_map_size`` (skipped on
larger maps) and ``max_queries`` (that many of
each map's queries, evenly spread over them, for a slow one). A grid planner, grid peer or
navigator on a polygon map takes ``resolution`` and ``robot_radius``; on a grid map
``robot_radius`` only.

A path may start with ``{benchmarks}/``: the external benchmark data folder
(``$POLYPLAN_BENCHMARKS``, else ``shared/benchmarks`` beside the suite file or the working
directory, or one of their parents), read in place and never copied. Relative paths are
relative to the suite file.

Every key is checked: an unknown one raises :class:`~polyplan.InvalidOptionError` naming
it and the table it is in.
"""

from __future__ import annotations

import hashlib
import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from polyplan.core import check_int, check_number, option_error
from polyplan.errors import InvalidMapError, InvalidOptionError

__all__ = ["Suite", "MapSpec", "PlannerSpec", "load_suite", "benchmark_data",
           "require_benchmark_data", "MIX_KINDS"]

#: The keys a grid planner or grid peer takes besides its constructor options.
GRID_KEYS = ("resolution", "robot_radius")

#: The kinds of random query pair (see :func:`polyplan.bench.queries.sample_queries`).
MIX_KINDS = ("random", "near", "far", "in_sight", "out_of_sight")

_TOP = ("name", "seed", "repetitions", "time_limit", "baseline", "memory", "clearance",
        "queries", "maps", "planners", "peers", "navigators")
_MAP = ("name", "path", "random_world", "random_grid", "label", "scen", "limit", "sample",
        "top_fraction", "clear", "pairs", "resolution", "optimum")

#: The keys of a planner or peer table that the harness reads (the rest are its options).
HARNESS_KEYS = ("name", "label", "max_map_size", "max_queries", "maps")


def benchmark_data(near: Path | None = None) -> Path | None:
    """The external benchmark data folder: ``$POLYPLAN_BENCHMARKS``, else the first
    ``shared/benchmarks`` found beside ``near``, the working directory or a parent of
    either; None when there is none."""
    env = os.environ.get("POLYPLAN_BENCHMARKS")
    if env:
        return Path(env)
    for start in (near, Path.cwd()):
        if start is None:
            continue
        start = start.resolve()
        for folder in (start, *start.parents):
            candidate = folder / "shared" / "benchmarks"
            if candidate.is_dir():
                return candidate
    return None


#: Why a suite or script cannot find the external benchmark data, and what to do.
_NO_DATA = ("the benchmark data folder was not found (set POLYPLAN_BENCHMARKS or put "
            "shared/benchmarks beside the checkout)")


def require_benchmark_data(near: Path | None = None) -> Path:
    """:func:`benchmark_data`, for a benchmark script that cannot run without it: exits
    (``SystemExit`` with the message saying how to point to the data) when there is none."""
    data = benchmark_data(near)
    if data is None:
        raise SystemExit(_NO_DATA)
    return data


@dataclass(frozen=True)
class MapSpec:
    """One map of a suite: ``kind`` is ``"shipped"``, ``"file"`` or ``"random_world"``;
    ``scen`` its scenario file, ``top_fraction`` its longest scenarios only (buckets in the
    top fraction of the file's range), ``limit`` how many of its first queries, ``sample``
    how many of them drawn at random (seeded); ``resolution`` an image's cell size;
    ``optimum`` whether the visibility graph gives the reference lengths; ``clear`` how far
    from every wall random query ends lie; ``missing`` why
    the map cannot be read (its data folder is absent), else empty."""

    kind: str
    value: Any
    label: str
    scen: Path | None = None
    limit: int | None = None
    sample: int | None = None
    top_fraction: float | None = None
    pairs: tuple[tuple[tuple[float, float], tuple[float, float]], ...] = ()
    resolution: float | None = None
    optimum: bool = True
    clear: float = 0.0
    missing: str = ""


@dataclass(frozen=True)
class PlannerSpec:
    """One planner (or, with ``peer``, one peer) of a suite: its name, options and label;
    ``maps`` runs it on those map labels only, ``max_map_size`` skips it on larger maps
    (polygon vertices or free cells) and
    ``max_queries`` answers that many of each map's queries, evenly spread over them (for
    a slow peer: scenario files list their queries from short to long)."""

    name: str
    options: dict[str, Any]
    label: str
    peer: bool = False
    navigator: bool = False
    max_map_size: int | None = None
    max_queries: int | None = None
    maps: tuple[str, ...] | None = None

    def runs_on(self, label: str) -> bool:
        """Whether it runs on the map labelled ``label`` (a suite's ``maps`` choice: on the
        others it writes no rows)."""
        return self.maps is None or label in self.maps

    def picks(self, n: int) -> list[int]:
        """The indices of the queries it answers, of ``n``."""
        if self.max_queries is None or self.max_queries >= n:
            return list(range(n))
        return sorted({round(i * (n - 1) / max(1, self.max_queries - 1))
                       for i in range(self.max_queries)})


@dataclass(frozen=True)
class Suite:
    """A parsed suite (see the module)."""

    name: str
    seed: int
    repetitions: int
    query_count: int
    maps: tuple[MapSpec, ...]
    planners: tuple[PlannerSpec, ...]
    digest: str = ""
    source: str = ""
    time_limit: float = math.inf
    baseline: str = ""
    memory: bool = False
    clearance: bool = False
    goals: int | None = None
    mix: dict[str, float] = field(default_factory=lambda: {"random": 1.0})
    extra: dict[str, Any] = field(default_factory=dict)


def _check_keys(table: dict, allowed: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in allowed:
            raise InvalidOptionError(f"{where}: unknown key {key!r}; the keys are "
                                     f"{', '.join(allowed)}")


def _path(value: Any, where: str, base: Path | None) -> tuple[Path, str]:
    """A suite path, with ``{benchmarks}`` expanded; and why it is missing, if it is."""
    if not isinstance(value, str) or not value:
        raise option_error(where, "a file path (a string)", value)
    missing = ""
    placeholder = "{benchmarks}" in value
    if placeholder:
        data = benchmark_data(base)
        if data is None:
            missing = _NO_DATA
            data = Path("shared") / "benchmarks"
        value = value.replace("{benchmarks}", str(data))
    path = Path(value)
    if base is not None and not path.is_absolute():
        path = base / path
    if not path.exists():
        if not placeholder:
            raise InvalidMapError(f"{where}: {str(path)!r} does not exist")
        missing = missing or f"{str(path)!r} is not in the benchmark data folder"
    return path, missing


def _map_spec(i: int, table: Any, base: Path | None, queries: dict) -> MapSpec:
    where = f"maps[{i}]"
    if not isinstance(table, dict):
        raise option_error(where, "a table such as { name = \"office\" }", table)
    _check_keys(table, _MAP, where)
    kinds = [k for k in ("name", "path", "random_world", "random_grid") if k in table]
    if len(kinds) != 1:
        raise InvalidOptionError(f"{where} must have exactly one of name, path, random_world, "
                                 f"random_grid; got {kinds or 'none'}")
    kind = kinds[0]
    value = table[kind]
    scen, missing = None, ""
    scen_value = table.get("scen", queries.get("scen"))
    if scen_value is not None:
        scen, missing = _path(scen_value, f"{where}.scen", base)
    limit = table.get("limit", queries.get("limit"))
    limit = None if limit is None else check_int(f"{where}.limit", limit, minimum=1)
    sample = table.get("sample", queries.get("sample"))
    sample = None if sample is None else check_int(f"{where}.sample", sample, minimum=1)
    top = table.get("top_fraction", queries.get("top_fraction"))
    if top is not None:
        top = check_number(f"{where}.top_fraction", top, above=0)
        if top > 1:
            raise option_error(f"{where}.top_fraction", "a fraction in (0, 1]", top)
    pairs = _pairs(f"{where}.pairs", table["pairs"]) if "pairs" in table else \
        _pairs("queries.pairs", queries["pairs"]) if "pairs" in queries else ()
    if pairs and scen is not None:
        raise InvalidOptionError(f"{where}: give either pairs or scen, not both")
    if (limit is not None or sample is not None or top is not None) and scen is None:
        raise InvalidOptionError(f"{where}: limit, sample and top_fraction choose scenario "
                                 "queries; give scen = \"file.scen\" too (or use [queries] "
                                 "count)")
    resolution = table.get("resolution")
    if resolution is not None:
        resolution = check_number(f"{where}.resolution", resolution, above=0)
    optimum = table.get("optimum", True)
    if not isinstance(optimum, bool):
        raise option_error(f"{where}.optimum", "true or false", optimum)
    clear = check_number(f"{where}.clear", table.get("clear", queries.get("clear", 0.0)),
                         minimum=0)
    if clear and (pairs or scen is not None):
        raise InvalidOptionError(f"{where}: clear chooses random queries; it does not apply "
                                 "to given pairs or a scenario file")
    common = dict(scen=scen, limit=limit, sample=sample, top_fraction=top, pairs=pairs,
                  resolution=resolution, optimum=optimum, clear=clear)
    if kind == "random_grid":
        if not isinstance(value, dict):
            raise option_error(f"{where}.random_grid",
                               "a table such as { n = 128, density = 0.2, seed = 1 }", value)
        _check_keys(value, ("n", "density", "seed"), f"{where}.random_grid")
        n = check_int(f"{where}.random_grid.n", value.get("n"), minimum=2)
        density = check_number(f"{where}.random_grid.density", value.get("density", 0.2),
                               minimum=0, maximum=0.9)
        seed = check_int(f"{where}.random_grid.seed", value.get("seed", 0), minimum=0)
        label = table.get("label", f"random_grid({n}, {density:g}, seed={seed})")
        return MapSpec("random_grid", {"n": n, "density": density, "seed": seed}, str(label),
                       missing=missing, **common)
    if kind == "random_world":
        if not isinstance(value, dict):
            raise option_error(f"{where}.random_world", "a table such as { n = 50, seed = 3 }",
                               value)
        _check_keys(value, ("n", "seed", "size"), f"{where}.random_world")
        n = check_int(f"{where}.random_world.n", value.get("n"), minimum=0)
        seed = check_int(f"{where}.random_world.seed", value.get("seed", 0), minimum=0)
        label = table.get("label", f"random_world({n}, seed={seed})")
        return MapSpec("random_world", dict(value), str(label), missing=missing, **common)
    if kind == "path":
        path, why = _path(value, f"{where}.path", base)
        return MapSpec("file", path, str(table.get("label", path.stem)),
                       missing=why or missing, **common)
    return MapSpec("shipped", str(value), str(table.get("label", value)), missing=missing,
                   **common)


def _pairs(where: str, value: Any) -> tuple:
    """Given queries: ``[[[sx, sy], [gx, gy]], ...]``."""
    if not isinstance(value, list) or not value:
        raise option_error(where, "a list of [[sx, sy], [gx, gy]] pairs", value)
    out = []
    for i, pair in enumerate(value):
        ends = []
        for p in pair if isinstance(pair, list) and len(pair) == 2 else [None]:
            if not (isinstance(p, list) and len(p) == 2 and all(
                    isinstance(c, int | float) and math.isfinite(c) for c in p)):
                raise option_error(f"{where}[{i}]", "a pair [[sx, sy], [gx, gy]] of finite "
                                   "numbers", pair)
            ends.append((float(p[0]), float(p[1])))
        out.append(tuple(ends))
    return tuple(out)


def _planner_spec(i: int, table: Any, peer: bool, navigator: bool = False) -> PlannerSpec:
    where = f"{'peers' if peer else 'navigators' if navigator else 'planners'}[{i}]"
    if not isinstance(table, dict) or "name" not in table:
        raise option_error(where, "a table with a name, such as { name = \"astar\" }", table)
    options = {k: v for k, v in table.items() if k not in HARNESS_KEYS}
    limits: dict[str, Any] = {k: check_int(f"{where}.{k}", table[k], minimum=1)
                              for k in ("max_map_size", "max_queries") if k in table}
    if "maps" in table:
        names = table["maps"]
        if not isinstance(names, list) or not all(isinstance(x, str) for x in names):
            raise option_error(f"{where}.maps", "a list of map labels", names)
        limits["maps"] = tuple(names)
    return PlannerSpec(str(table["name"]), options, str(table.get("label", table["name"])),
                       peer=peer, navigator=navigator, **limits)


def _mix(value: Any) -> dict[str, float]:
    if not isinstance(value, dict) or not value:
        raise option_error("queries.mix", "a table of weights such as { random = 1, near = 1 }",
                           value)
    _check_keys(value, MIX_KINDS, "queries.mix")
    mix = {k: check_number(f"queries.mix.{k}", w, minimum=0) for k, w in value.items()}
    if not sum(mix.values()) > 0:
        raise InvalidOptionError("queries.mix: give at least one weight > 0")
    return mix


def load_suite(source: str | Path | dict) -> Suite:
    """Parse a suite from a TOML file, TOML text or a dict.

    Raises
    ------
    InvalidMapError
        For a file that cannot be read or is not TOML (naming the file and the line).
    InvalidOptionError
        For a key or value that is not part of the format (naming it).

    Examples
    --------
    >>> s = load_suite('name = "x"\\n[queries]\\ncount = 3\\n[[maps]]\\nname = "office"\\n'
    ...                '[[planners]]\\nname = "visibility_graph"\\n')
    >>> s.name, s.query_count, [m.label for m in s.maps], [p.name for p in s.planners]
    ('x', 3, ['office'], ['visibility_graph'])
    """
    base = None
    label = "suite"
    if isinstance(source, dict):
        data, raw = source, b""
    else:
        text = str(source)
        if isinstance(source, Path) or ("\n" not in text and text.endswith(".toml")):
            path = Path(text)
            try:
                raw = path.read_bytes()
            except OSError as exc:
                raise InvalidMapError(f"cannot read suite file {text}: "
                                      f"{exc.strerror or exc}") from None
            base, label = path.parent, str(path)
        else:
            raw = text.encode()
        try:
            data = tomllib.loads(raw.decode("utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise InvalidMapError(f"{label}: not a TOML suite: {exc}") from None
    _check_keys(data, _TOP, label)
    queries = data.get("queries", {})
    if not isinstance(queries, dict):
        raise option_error("queries", "a table such as [queries] count = 20", queries)
    _check_keys(queries, ("count", "mix", "goals", "scen", "limit", "sample", "top_fraction",
                          "pairs", "clear"), "queries")
    maps = data.get("maps")
    planners = data.get("planners", [])
    peers = data.get("peers", [])
    navigators = data.get("navigators", [])
    if not isinstance(maps, list) or not maps:
        raise InvalidOptionError(f"{label}: a suite needs at least one [[maps]] table")
    if not all(isinstance(x, list) for x in (planners, peers, navigators)) or \
            not planners + peers + navigators:
        raise InvalidOptionError(f"{label}: a suite needs at least one [[planners]] table")
    specs = tuple(_planner_spec(i, p, False) for i, p in enumerate(planners)) + \
        tuple(_planner_spec(i, p, True) for i, p in enumerate(peers)) + \
        tuple(_planner_spec(i, p, False, True) for i, p in enumerate(navigators))
    labels = [p.label for p in specs]
    for lab in labels:
        if labels.count(lab) > 1:
            raise InvalidOptionError(f"{label}: two planners are labelled {lab!r}; give each "
                                     "a distinct label = \"...\"")
    baseline = data.get("baseline", labels[0])
    if baseline not in labels:
        raise InvalidOptionError(f"baseline {baseline!r} is not a planner of the suite; the "
                                 f"planners are {', '.join(labels)}")
    flags = {}
    for key in ("memory", "clearance"):
        flags[key] = data.get(key, False)
        if not isinstance(flags[key], bool):
            raise option_error(key, "true or false", flags[key])
    time_limit = data.get("time_limit")
    time_limit = math.inf if time_limit is None else check_number("time_limit", time_limit,
                                                                   above=0)
    return Suite(
        name=str(data.get("name", Path(label).stem)),
        seed=check_int("seed", data.get("seed", 0), minimum=0),
        repetitions=check_int("repetitions", data.get("repetitions", 1), minimum=1),
        query_count=check_int("queries.count", queries.get("count", 20), minimum=1),
        maps=tuple(_map_spec(i, m, base, queries) for i, m in enumerate(maps)),
        planners=specs,
        digest=hashlib.sha256(raw).hexdigest()[:16] if raw else "",
        source=label,
        time_limit=time_limit,
        baseline=str(baseline),
        memory=flags["memory"],
        clearance=flags["clearance"],
        mix=_mix(queries["mix"]) if "mix" in queries else {"random": 1.0},
        goals=None if "goals" not in queries else check_int("queries.goals", queries["goals"],
                                                            minimum=1),
    )


def grid_options(spec: PlannerSpec) -> tuple[float | None, float, dict[str, Any]]:
    """A grid planner's ``(resolution, robot_radius, constructor options)``."""
    res = spec.options.get("resolution")
    res = None if res is None else check_number(f"{spec.label}.resolution", res, above=0)
    radius = check_number(f"{spec.label}.robot_radius", spec.options.get("robot_radius", 0.0),
                          minimum=0)
    return res, radius, {k: v for k, v in spec.options.items() if k not in GRID_KEYS}
