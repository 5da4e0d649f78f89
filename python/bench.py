"""gridnav from Python against pyastar2d and PyPI's pathfinding, on the same queries.

    pip install ./python pyastar2d pathfinding
    python python/bench.py [--movingai DIR] [--ros DIR] [--queries N] [--slow-queries N]

Not a test: it times. Each library runs under the move rule it supports, and costs are compared
where the rules coincide:

- gridnav "unit" (every move 1, obstacles blocked, diagonals past a corner allowed) against
  pyastar2d with allow_diagonal=True (every move costs the weight of the cell entered, 1 here);
- gridnav JPS ("octile", no corner cutting: the Moving AI rule; costs in metres) against
  pathfinding's A* with DiagonalMovement.only_when_no_obstacle (1 and sqrt 2 per move, in cells),
  and against the Moving AI scenario's optimal length.

Queries: Moving AI maps take every k-th line of the map's .scen (k spreading N over its buckets);
ROS maps take N seeded random pairs of free cells, with the cells within 0.22 m of an obstacle
blocked. pathfinding, pure Python, runs on the first --slow-queries of them. Times are per query,
each library in its own pass over its queries; "overhead" is gridnav's time per call from Python
less its search time measured inside Rust (`PlanResult.search_s`), over the search time.
"""

from __future__ import annotations

import argparse
import math
import pathlib
import random
import statistics
import time
from typing import Any, Callable, Optional

import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
# Run as `python python/bench.py`, this folder comes first on the path, and with it the package's
# sources without their compiled core: import the installed package instead.
sys.path = [p for p in sys.path if pathlib.Path(p or ".").resolve() != HERE]
import gridnav  # noqa: E402

SHARED = HERE.parent.parent / "shared" / "bench"


def movingai_queries(map_path: pathlib.Path, n: int) -> list[tuple[tuple[int, int], tuple[int, int], float]]:
    """(start, goal, optimal length) in gridnav's cells (rows from the bottom)."""
    scen = map_path.with_name(map_path.name + ".scen")
    lines = [line.split("\t") for line in scen.read_text().splitlines()[1:] if line.strip()]
    step = max(1, len(lines) // n)
    out = []
    for f in lines[::step][:n]:
        height = int(f[3])
        sx, sy, gx, gy = (int(v) for v in f[4:8])
        out.append(((sx, height - 1 - sy), (gx, height - 1 - gy), float(f[8])))
    return out


def random_queries(blocked: np.ndarray, n: int, seed: int) -> list[tuple[tuple[int, int], tuple[int, int], float]]:
    rng = random.Random(seed)
    free = np.argwhere(~blocked)  # (j, i)
    out = []
    for _ in range(n):
        (j0, i0), (j1, i1) = free[rng.randrange(len(free))], free[rng.randrange(len(free))]
        out.append(((int(i0), int(j0)), (int(i1), int(j1)), math.nan))
    return out


def timed(run: Callable[[], Any], repeat: int = 1) -> tuple[Any, float]:
    t = time.perf_counter()
    for _ in range(repeat):
        value = run()
    return value, (time.perf_counter() - t) / repeat


def path_cost(cells: np.ndarray, diagonal: float) -> float:
    steps = np.abs(np.diff(cells, axis=0)).sum(axis=1)
    return float((steps == 1).sum() + diagonal * (steps == 2).sum())


def bench_map(name: str, grid: gridnav.Grid, queries: list[Any], slow: int) -> dict[str, Any]:
    blocked = grid.obstacles()
    row: dict[str, Any] = {"map": name, "cells": blocked.size, "queries": len(queries)}

    # gridnav, unit model (pyastar2d's rule), and JPS (pathfinding's and Moving AI's).
    unit = gridnav.Planner(cost="unit", obstacles="blocked")
    jps = gridnav.Planner(cost="octile", corner_cutting=False, algorithm="jps")
    results = {}
    for label, planner in (("unit", unit), ("jps", jps)):
        planner.plan(grid, queries[0][0], queries[0][1])  # warm: the search state is sized once
        t0 = time.perf_counter()
        rs = [planner.plan(grid, s, g) for s, g, _ in queries]
        wall = (time.perf_counter() - t0) / len(queries)
        search = sum(r.search_s for r in rs) / len(queries)
        results[label] = rs
        row[f"gridnav_{label}_us"] = 1e6 * wall
        row[f"gridnav_{label}_overhead"] = (wall - search) / search if search > 0 else math.nan
    # Against the Moving AI scenario's optimal lengths.
    optimal = [(r.cost, opt) for r, (_, _, opt) in zip(results["jps"], queries) if not math.isnan(opt)]
    row["jps_vs_scen_mismatches"] = sum(1 for c, o in optimal if abs(c - o) > 1e-3 * max(1.0, o))

    # pyastar2d: float32 weights, inf where blocked; (row, col) from the top as numpy indexes.
    try:
        import pyastar2d  # type: ignore[import-untyped]
    except ImportError:
        row["pyastar2d_us"] = None
    else:
        weights = np.where(blocked, np.inf, 1.0).astype(np.float32)
        pyastar2d.astar_path(weights, (queries[0][0][1], queries[0][0][0]), (queries[0][1][1], queries[0][1][0]), allow_diagonal=True)
        t0 = time.perf_counter()
        paths = [
            pyastar2d.astar_path(weights, (s[1], s[0]), (g[1], g[0]), allow_diagonal=True)
            for s, g, _ in queries
        ]
        row["pyastar2d_us"] = 1e6 * (time.perf_counter() - t0) / len(queries)
        mismatches = 0
        for p, r in zip(paths, results["unit"]):
            if (p is None) != (not r.found) or (p is not None and len(p) - 1 != round(r.cost)):
                mismatches += 1
        row["pyastar2d_mismatches"] = mismatches

    # pathfinding (pure Python) on the first `slow` queries.
    try:
        from pathfinding.core.diagonal_movement import DiagonalMovement  # type: ignore[import-untyped]
        from pathfinding.core.grid import Grid as PfGrid  # type: ignore[import-untyped]
        from pathfinding.finder.a_star import AStarFinder  # type: ignore[import-untyped]
    except ImportError:
        row["pathfinding_us"] = None
    else:
        matrix = np.where(blocked, 0, 1).tolist()  # [j][i], j from the bottom: any order works
        pf = PfGrid(matrix=matrix)
        finder = AStarFinder(diagonal_movement=DiagonalMovement.only_when_no_obstacle)
        some = queries[:slow]
        t0 = time.perf_counter()
        pf_paths = []
        for s, g, _ in some:
            pf.cleanup()
            path, _ = finder.find_path(pf.node(s[0], s[1]), pf.node(g[0], g[1]), pf)
            pf_paths.append(path)
        row["pathfinding_us"] = 1e6 * (time.perf_counter() - t0) / len(some)
        # gridnav's JPS on the same subsample, in its own pass.
        t0 = time.perf_counter()
        for s, g, _ in some:
            jps.plan(grid, s, g)
        row["gridnav_jps_subsample_us"] = 1e6 * (time.perf_counter() - t0) / len(some)
        mismatches = 0
        for path, r in zip(pf_paths, results["jps"][:slow]):
            cells = np.array([(n.x, n.y) for n in path]) if path else None
            if (cells is None) != (not r.found) or (
                cells is not None
                and abs(path_cost(cells, math.sqrt(2)) * grid.resolution - r.cost) > 1e-6 * max(1.0, r.cost)
            ):
                mismatches += 1
        row["pathfinding_mismatches"] = mismatches
    return row


def fmt(v: Optional[float], digits: int = 1) -> str:
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--movingai", type=pathlib.Path, default=SHARED / "movingai")
    ap.add_argument("--ros", type=pathlib.Path, default=SHARED / "ros")
    ap.add_argument("--queries", type=int, default=100)
    ap.add_argument("--slow-queries", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rows = []
    maps = sorted(a.movingai.glob("*.map")) if a.movingai.is_dir() else []
    yamls = sorted(a.ros.glob("*.yaml")) if a.ros.is_dir() else []
    if not maps and not yamls:
        raise SystemExit(f"no maps: {a.movingai} and {a.ros} are absent or empty (they live in ../shared/bench)")
    for m in maps:
        grid = gridnav.load_map(m)
        rows.append(bench_map(m.stem, grid, movingai_queries(m, a.queries), a.slow_queries))
        print(rows[-1], flush=True)
    for y in yamls:
        grid = gridnav.load_map(y, robot_radius=0.22)
        rows.append(bench_map(y.stem, grid, random_queries(grid.obstacles(), a.queries, a.seed), a.slow_queries))
        print(rows[-1], flush=True)
    print()
    print("| map | cells | gridnav unit µs | pyastar2d µs | pyastar2d / gridnav | gridnav JPS µs | pathfinding µs (n) | pathfinding / gridnav JPS | call overhead (unit, JPS) | mismatches (pyastar2d, pathfinding, scen) |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
    for r in rows:
        pa = r.get("pyastar2d_us")
        pf = r.get("pathfinding_us")
        print(
            f"| {r['map']} | {r['cells']} | {fmt(r['gridnav_unit_us'])} | {fmt(pa)} | "
            f"{fmt(pa / r['gridnav_unit_us'] if pa else None, 2)} | {fmt(r['gridnav_jps_us'])} | "
            f"{fmt(pf, 0)} ({a.slow_queries}) | {fmt(pf / r['gridnav_jps_subsample_us'] if pf else None, 0)} | "
            f"{100 * r['gridnav_unit_overhead']:.1f} %, {100 * r['gridnav_jps_overhead']:.1f} % | "
            f"{r.get('pyastar2d_mismatches', '–')}, {r.get('pathfinding_mismatches', '–')}, {r['jps_vs_scen_mismatches']} |"
        )
    ratios = [r["pyastar2d_us"] / r["gridnav_unit_us"] for r in rows if r.get("pyastar2d_us")]
    if ratios:
        print(f"\npyastar2d / gridnav: median {statistics.median(ratios):.2f}, min {min(ratios):.2f}")


if __name__ == "__main__":
    main()
