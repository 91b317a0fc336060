"""Minimal Construct's slowest query over the longest scenarios of the 512² Moving AI maps.

Issue 11 asks that no query of Minimal Construct on the vectorised 512 x 512 Moving AI maps
take a second. The ``large_maps.toml`` suite samples 20 scenarios per map, spread over the
buckets; the longest scenarios are where Minimal Construct works hardest (its time grows
with the number of corners whose ``f`` lies under the optimum), so this script answers the
``--count`` longest scenarios of each map (by optimal octile length) and prints the slowest
query's wall time, after one warm-up query per map (compiled kernels loaded, not compiled,
in the timed runs). Every answer is checked to be solved and no longer than the scenario's
octile length (an upper bound of the any-angle optimum).

Needs ``../shared/benchmarks`` (or ``$POLYPLAN_BENCHMARKS``). Run (about a minute)::

    python benchmarks/minimal_construct_longest.py --count 40
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import gridbridge
import polyplan
from gridbridge.bridge.worlds import polygon_map_of, read_world
from polyplan.bench.suite import require_benchmark_data

MAPS = ("maze/maze512-1-0.map", "random/random512-10-0.map", "room/8room_000.map",
        "bg512/AR0011SR.map")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=40, help="longest scenarios per map")
    args = ap.parse_args()
    data = require_benchmark_data(Path(__file__).resolve().parent)
    for name in MAPS:
        path = data / "movingai" / name
        pmap, _ = polygon_map_of(read_world(path))
        scens = sorted(gridbridge.read_scenarios(f"{path}.scen"), key=lambda q: q.optimal_length)
        mc = polyplan.MinimalConstruct(pmap)
        mc.query(scens[0].start_point, scens[0].goal_point)
        slowest, at = 0.0, 0.0
        for q in scens[-args.count:]:
            t0 = time.perf_counter()
            res = mc.query(q.start_point, q.goal_point)
            took = time.perf_counter() - t0
            if not res.ok or res.length > q.optimal_length * (1 + 1e-9):
                print(f"{name}: wrong answer {res.status.value} {res.length}", file=sys.stderr)
                return 1
            if took > slowest:
                slowest, at = took, q.optimal_length
        print(f"{name.split('/')[-1]:22s} {args.count} longest scenarios: slowest query "
              f"{slowest:.3f} s (octile length {at:.0f}), {len(pmap.vertices)} map vertices",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
