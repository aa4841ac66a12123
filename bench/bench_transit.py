"""Benchmarks for transit motions (:mod:`planner.transit`).

A 20 x 20 table with 10 non-overlapping regular-polygon obstacles and a pusher
of radius 0.3; 20 seeded start/goal pairs whose straight segment is blocked
(so OMPL runs on every query). Each benchmark row times all 20 queries; its
note gives the median and maximum time per query. The rows vary the vertex
count of every obstacle (4, 16, 64, 256) to show how the cost scales with it,
and compare RRTConnect with BITstar.

Run ``python -m bench transit`` for the table or ``python -m bench.bench_transit``
for a per-query breakdown.
"""
from __future__ import annotations

import statistics
import time
from functools import cache

import numpy as np
import shapely

from bench._harness import Benchmark

TABLE = (0.0, 0.0, 20.0, 20.0)
PUSHER_RADIUS = 0.3
N_OBSTACLES = 10
N_QUERIES = 20


def _regular_polygon(cx, cy, radius, n, phase):
    t = phase + 2 * np.pi * np.arange(n) / n
    return shapely.Polygon(np.c_[cx + radius * np.cos(t), cy + radius * np.sin(t)])


@cache
def table(n_vertices: int, seed: int = 0):
    """10 obstacles (regular ``n_vertices``-gons, radii 1-2.2) and 20 blocked start/goal pairs."""
    from planner.transit import TransitProblem

    rng = np.random.default_rng(seed)
    centres, radii = [], []
    while len(centres) < N_OBSTACLES:  # rejection sampling: keep 0.8 of space between obstacles
        c, rad = rng.uniform(3, 17, 2), rng.uniform(1.0, 2.2)
        if all(np.hypot(*(c - c2)) > rad + r2 + 0.8 for c2, r2 in zip(centres, radii)):
            centres.append(c)
            radii.append(rad)
    phases = rng.uniform(0, 2 * np.pi, N_OBSTACLES)
    obstacles = tuple(_regular_polygon(c[0], c[1], rad, n_vertices, ph)
                      for c, rad, ph in zip(centres, radii, phases))
    problem = TransitProblem(bounds=TABLE, obstacles=obstacles, pusher_radius=PUSHER_RADIUS)
    pairs = []
    while len(pairs) < N_QUERIES:
        s, g = rng.uniform(0.5, 19.5, 2), rng.uniform(0.5, 19.5, 2)
        if problem.is_valid_xy(*s) and problem.is_valid_xy(*g) and not problem.segment_valid(s, g):
            pairs.append((tuple(s), tuple(g)))
    return problem, tuple(pairs)


def run_queries(n_vertices: int, planner: str = "RRTConnect", time_limit: float = 1.0):
    """Plan every query on a fresh problem (so nothing is cached); return per-query seconds and results."""
    from planner.transit import TransitProblem, plan_transit

    base, pairs = table(n_vertices)
    times, results = [], []
    for k, (s, g) in enumerate(pairs):
        problem = TransitProblem(base.bounds, base.obstacles, base.keep_out, base.pusher_radius)
        t0 = time.perf_counter()
        res = plan_transit(problem, s, g, seed=k, time_limit=time_limit, planner=planner)
        times.append(time.perf_counter() - t0)
        results.append(res)
    return times, results


def _summary(times, results) -> str:
    ok = sum(r.success for r in results)
    return (f"per query: median {statistics.median(times) * 1e3:.3g} ms, max {max(times) * 1e3:.3g} ms; "
            f"{ok}/{len(results)} ok")


def _case(n_vertices: int, planner: str, target_s: float) -> Benchmark:
    b = Benchmark(name=f"transit {N_OBSTACLES} obstacles x {n_vertices} vertices, {N_QUERIES} queries, {planner}",
                  fn=lambda: None, target_s=target_s, repeat=3,
                  setup=lambda: table(n_vertices))

    def fn():
        times, results = run_queries(n_vertices, planner)
        b.note = _summary(times, results)

    b.fn = fn
    return b


def benchmarks() -> list[Benchmark]:
    # target: 25 ms per query on average on a 2-core machine (20 queries per call)
    return [_case(n, "RRTConnect", 0.5) for n in (4, 16, 64, 256)] + [_case(16, "BITstar", 0.5)]


def main() -> None:  # pragma: no cover - manual report
    print(f"{'vertices':>8} {'planner':>10} {'median ms':>10} {'max ms':>8} {'ok':>5} {'mean segs':>9}")
    for planner in ("RRTConnect", "BITstar"):
        for n in (4, 16, 64, 256):
            times, results = run_queries(n, planner)
            segs = np.mean([len(r.path.coords) - 1 for r in results if r.success])
            print(f"{n:>8} {planner:>10} {statistics.median(times) * 1e3:>10.3g} {max(times) * 1e3:>8.3g} "
                  f"{sum(r.success for r in results):>2}/{len(results)} {segs:>9.2f}")


if __name__ == "__main__":  # pragma: no cover
    main()
