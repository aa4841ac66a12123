"""Planner benchmarks: conveyor orienting search, washer localization, scaling, one CLI process.

The orienting benchmarks time the belief-space search on the fence family's
previews (the exact orientation map); the replay of the found plan with the
full guaranteed outcomes (sketch-integrated push distances) is timed
separately ("orient rectangle, full plan").
"""
from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import shapely

from bench._harness import Benchmark

ROOT = Path(__file__).resolve().parent.parent


def _part(n: int, seed: int = 0):
    """An irregular convex n-gon: points at sorted random angles on an ellipse (2 x 1), CM at the origin."""
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * math.pi, n))
    # keep angles apart so no vertex is nearly collinear with its neighbours
    t = np.linspace(0, 2 * math.pi, n, endpoint=False) + rng.uniform(-0.3, 0.3, n) * (math.pi / n)
    p = shapely.Polygon(np.c_[2.0 * np.cos(t), 1.0 * np.sin(t)])
    c = p.centroid
    return shapely.affinity.translate(p, -c.x, -c.y)


def _orient_problem(n: int, n_angles: int):
    from planner.families import get_family
    from planner.search import ActionFamily, Goal, SearchLimits, SearchProblem, SearchSettings
    from primitives import ArcSet, Belief

    part = _part(n)
    b0 = Belief.make(part, shapely.Point(0, 0), ArcSet.full(), mu_c=0.0, symmetry=1)
    angles = [math.radians(90.0 * (i + 1) / n_angles) for i in range(n_angles)]
    fam = ActionFamily("fence_push", get_family("fence_push"),
                       (("angles", angles), ("alternate", True), ("exclude_equilibria", 1e-6)))
    return SearchProblem(b0, goal=Goal(unique_orientation=1e-6), families=(fam,), replay=False, settings=SearchSettings(limits=SearchLimits(max_nodes=200000, max_time=600, max_depth=20)))


def _search(n: int, n_angles: int, must_succeed: bool = True):
    from planner.search import astar_beliefs

    prob = _orient_problem(n, n_angles)

    def run():
        r = astar_beliefs(prob)
        assert r.success or not must_succeed, r.message
        return r

    return run


def _search_cold(n: int, n_angles: int):
    """As :func:`_search`, but every call starts with empty fence-map and preview caches (a fresh process)."""
    from primitives.fence import clear_caches

    run = _search(n, n_angles)

    def cold():
        clear_caches()
        return run()

    return cold


def _scenario(name: str):
    from planner.api import load_scenario, plan

    q = load_scenario(ROOT / "scenarios" / f"{name}.toml")

    def run():
        p = plan(q)
        assert p.success, p.message
        return p

    return run


def _cli_fence_align(*extra):
    def run():
        env = dict(os.environ, MPLBACKEND="Agg")
        subprocess.run([sys.executable, "-m", "planner.cli", "plan", str(ROOT / "scenarios" / "fence_align.toml"),
                        *extra], check=True, capture_output=True, env=env, cwd=ROOT)
    return run


def benchmarks():
    out = [
        Benchmark("planner: orient 12-gon, 72 fence angles (search)", _search(12, 72), target_s=0.5, repeat=3,
                  note="A* on the fence previews, mu=0, 144 candidates per node; replay excluded"),
        Benchmark("planner: orient 12-gon, 72 fence angles (search, cold caches)", _search_cold(12, 72), target_s=0.5,
                  repeat=3, note="the same as one query in a fresh process: fence maps and preview memo tables "
                                 "built inside the timing (144 maps)"),
        Benchmark("planner: orient rectangle, full plan", _scenario("fence_orient_rectangle"), repeat=1,
                  note="search + replay with sketch-integrated push distances (disk support)"),
        Benchmark("planner: washer localization with obstacles", _scenario("washer_localize"), target_s=3.0,
                  repeat=1, note="spiral herd + 2 fence pushes, transits among 2 obstacles"),
    ]
    for n in (4, 8, 16, 32, 64):
        out.append(Benchmark(f"planner: orient {n}-gon, 12 angles (search)", _search(n, 12, False), repeat=3,
                             note="scaling with part complexity (plan or exhausted search)"))
    for k in (6, 12, 24, 48, 72):
        out.append(Benchmark(f"planner: orient 12-gon, {k} angles (search)", _search(12, k, False), repeat=3,
                             note="scaling with the number of candidate angles (plan or exhausted search)"))
    out.append(Benchmark("planner: sensorless plan fence_align.toml (process)", _cli_fence_align(), target_s=1.5,
                         repeat=2, note="whole process, import included; five alignment numbers, "
                              "footprint nodes over the CPUs available (--workers default)"))
    out.append(Benchmark("planner: sensorless plan fence_align.toml --workers 1 (process)",
                         _cli_fence_align("--workers", "1"), repeat=2, note="the same on one core"))
    return out
