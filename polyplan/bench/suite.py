"""The suite format: what a benchmark runs.

Minimal form::

    name = "example"
    seed = 7
    repetitions = 1
    [queries]
    count = 20                      # seeded random free pairs per map
    [[maps]]
    name = "office"                 # a shipped map, or path = "file" (GeoJSON/WKT)
    [[maps]]
    random_world = { n = 50, seed = 3 }
    [[planners]]
    name = "visibility_graph"       # any registry name, with its options as keys
    [[planners]]
    name = "astar"
    resolution = 0.2                # grid planners on a polygon map: rasterised at this size

Every key is checked: an unknown one raises :class:`~polyplan.InvalidOptionError` naming
it and the table it is in.
"""

from __future__ import annotations

import hashlib
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from polyplan.core import check_int, check_number, option_error
from polyplan.errors import InvalidMapError, InvalidOptionError

__all__ = ["Suite", "MapSpec", "PlannerSpec", "load_suite"]

#: The keys a grid planner takes besides its constructor options.
GRID_KEYS = ("resolution", "robot_radius")


@dataclass(frozen=True)
class MapSpec:
    """One map of a suite: ``kind`` is ``"shipped"``, ``"file"`` or ``"random_world"``."""

    kind: str
    value: Any
    label: str


@dataclass(frozen=True)
class PlannerSpec:
    """One planner of a suite: its registry name, its options and its label in the rows."""

    name: str
    options: dict[str, Any]
    label: str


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
    extra: dict[str, Any] = field(default_factory=dict)


def _check_keys(table: dict, allowed: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in allowed:
            raise InvalidOptionError(f"{where}: unknown key {key!r}; the keys are "
                                     f"{', '.join(allowed)}")


def _map_spec(i: int, table: Any, base: Path | None) -> MapSpec:
    where = f"maps[{i}]"
    if not isinstance(table, dict):
        raise option_error(where, "a table such as { name = \"office\" }", table)
    _check_keys(table, ("name", "path", "random_world", "label"), where)
    kinds = [k for k in ("name", "path", "random_world") if k in table]
    if len(kinds) != 1:
        raise InvalidOptionError(f"{where} must have exactly one of name, path, random_world; "
                                 f"got {kinds or 'none'}")
    kind = kinds[0]
    value = table[kind]
    if kind == "random_world":
        if not isinstance(value, dict):
            raise option_error(f"{where}.random_world", "a table such as { n = 50, seed = 3 }",
                               value)
        _check_keys(value, ("n", "seed", "size"), f"{where}.random_world")
        n = check_int(f"{where}.random_world.n", value.get("n"), minimum=0)
        seed = check_int(f"{where}.random_world.seed", value.get("seed", 0), minimum=0)
        label = table.get("label", f"random_world({n}, seed={seed})")
        return MapSpec("random_world", dict(value), str(label))
    if kind == "path":
        path = Path(value)
        if base is not None and not path.is_absolute():
            path = base / path
        return MapSpec("file", path, str(table.get("label", path.stem)))
    return MapSpec("shipped", str(value), str(table.get("label", value)))


def _planner_spec(i: int, table: Any) -> PlannerSpec:
    where = f"planners[{i}]"
    if not isinstance(table, dict) or "name" not in table:
        raise option_error(where, "a table with a name, such as { name = \"astar\" }", table)
    options = {k: v for k, v in table.items() if k not in ("name", "label")}
    return PlannerSpec(str(table["name"]), options, str(table.get("label", table["name"])))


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
    _check_keys(data, ("name", "seed", "repetitions", "queries", "maps", "planners"), label)
    queries = data.get("queries", {})
    if not isinstance(queries, dict):
        raise option_error("queries", "a table such as [queries] count = 20", queries)
    _check_keys(queries, ("count",), "queries")
    maps = data.get("maps")
    planners = data.get("planners")
    if not isinstance(maps, list) or not maps:
        raise InvalidOptionError(f"{label}: a suite needs at least one [[maps]] table")
    if not isinstance(planners, list) or not planners:
        raise InvalidOptionError(f"{label}: a suite needs at least one [[planners]] table")
    return Suite(
        name=str(data.get("name", Path(label).stem)),
        seed=check_int("seed", data.get("seed", 0), minimum=0),
        repetitions=check_int("repetitions", data.get("repetitions", 1), minimum=1),
        query_count=check_int("queries.count", queries.get("count", 20), minimum=1),
        maps=tuple(_map_spec(i, m, base) for i, m in enumerate(maps)),
        planners=tuple(_planner_spec(i, p) for i, p in enumerate(planners)),
        digest=hashlib.sha256(raw).hexdigest()[:16] if raw else "",
        source=label,
    )


def grid_options(spec: PlannerSpec) -> tuple[float | None, float, dict[str, Any]]:
    """A grid planner's ``(resolution, robot_radius, constructor options)``."""
    res = spec.options.get("resolution")
    res = None if res is None else check_number(f"{spec.label}.resolution", res, above=0)
    radius = check_number(f"{spec.label}.robot_radius", spec.options.get("robot_radius", 0.0),
                          minimum=0)
    return res, radius, {k: v for k, v in spec.options.items() if k not in GRID_KEYS}
