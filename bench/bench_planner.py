"""Planner benchmarks: what a user waits for (a whole ``plan()`` or a ``sensorless plan`` process).

* *Orient random polygons* (Goldberg's classic sensorless orienting setting): 20 seeded polygons
  with 3-16 vertices, convex and not, from any orientation to one orientation up to symmetry;
  table fences at 90° every 5° (72 directions) or conveyor fences at 5°, ..., 90° (18 angles,
  alternating sides); μ_c = 0 and μ_c = [0, 0.2]. Per mode: the orientation search alone and the
  whole ``plan()`` (the search, the replay with the full guaranteed outcomes and the transits), the
  median and the maximum per part, each from empty fence caches; the plan lengths against the
  independent breadth-first oracle of the tests (``BENCH_ORACLE=0`` skips it: it takes minutes).
  Measured (2 cores, load 6-8, so CPU times are the figures to compare): conveyor μ_c = 0,
  search CPU median 24 ms, ``plan()`` CPU median 0.66 s and max 2.1 s (targets 0.5 s and 2 s: not
  met; the replay's push-distance quadratures and drift bound dominate, and part 15's first plan
  fails its replay on a quadrature that does not converge, see docs/findings.md); conveyor
  μ_c = [0, 0.2], every part decided within the 120 s limit (15 plans, 5 proven without one), plan()
  CPU median 8.2 s, max 27.9 s (before the closed-form divergence test of the push distances:
  18/20 decided, median 9.0 s, max 41.4 s).
* Processes: ``sensorless plan`` on a random polygon, and the README's main job.
* Scenarios: whole plans of shipped scenarios; every shipped fence scenario with the disk and with
  the footprint support (on 1 and 2 processes), each ``plan()`` in a fresh process (import excluded).
* Search-only rows (replay excluded), kept for comparison with earlier measurements: they time
  A* on the conveyor previews alone.
"""
from __future__ import annotations

import collections
import importlib.util
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import shapely

from bench._harness import Benchmark, Row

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


# ---------------------------------------------------------------------- orient random polygons
N_PARTS = 20
_TABLE_DIRS = 72
_CONVEYOR_ANGLES = 18
_EXCLUDE_DEG = 1e-4            # degrees, at mu = 0 (the setting of issue 13)
_EXCLUDE_DEG_FRICTION = 1e-3   # with a friction interval (the hex nut's setting): nearer the equilibria the
                               # push-distance integral over the interval's sketch does not converge


def random_polygon(seed: int):
    """A seeded random polygon, CM at the origin: 3-16 vertices at sorted random angles (no two within
    15% of the mean spacing), convex (on an ellipse with a random aspect) or star-shaped and not convex
    (random radii in [0.4, 1], at least 0.02 of hull area missing). Returns ``(polygon, convex)``."""
    rng = np.random.default_rng(1000 + seed)
    n = int(rng.integers(3, 17))
    convex = bool(rng.integers(0, 2)) or n == 3
    for _ in range(1000):
        t = np.sort(rng.uniform(0, 2 * math.pi, n))
        if np.diff(np.append(t, t[0] + 2 * math.pi)).min() < 0.15 * 2 * math.pi / n:
            continue
        r = np.ones(n) if convex else rng.uniform(0.4, 1.0, n)
        sx = rng.uniform(0.5, 1.5) if convex else 1.0
        p = shapely.Polygon(np.c_[sx * r * np.cos(t), r * np.sin(t)])
        if not p.is_valid or p.area < 0.2 or (not convex and p.convex_hull.area - p.area < 0.02):
            continue
        c = p.centroid
        p = shapely.affinity.translate(p, -c.x, -c.y)
        if p.covers(shapely.Point(0, 0)):
            return p, convex
    raise RuntimeError("no polygon")  # pragma: no cover


def _orient_query(part, mode: str, mu, conveyor_angles=None):
    """The classic sensorless orienting query: any start orientation, one orientation (up to symmetry)
    at the end; table fences at 90° every 5° on a 2000 x 2000 table, or conveyor fences at 5°, 10°, ...,
    90° on alternating sides; unstable equilibria of the first fence excluded (1e-4°; 1e-3° with a
    friction interval)."""
    from planner.api import PlanQuery
    from planner.families import get_family
    from planner.query import detect_symmetry
    from planner.search import ActionFamily, Goal, SearchLimits, SearchSettings
    from planner.workspace import Workspace
    from primitives import ArcSet, Belief

    ex = math.radians(_EXCLUDE_DEG if mu == 0.0 else _EXCLUDE_DEG_FRICTION)
    if mode == "table":
        params = (("directions", [2 * math.pi * i / _TABLE_DIRS for i in range(_TABLE_DIRS)]),
                  ("fence_angles", [math.pi / 2]), ("exclude_equilibria", ex))
        ws = Workspace(bounds=(-1000.0, -1000.0, 1000.0, 1000.0))
    else:
        angles = conveyor_angles or [math.radians(5.0 * (i + 1)) for i in range(_CONVEYOR_ANGLES)]
        params = (("angles", angles), ("alternate", True), ("exclude_equilibria", ex))
        ws = Workspace()
    b = Belief.make(part, shapely.Point(0, 0), ArcSet.full(), mu_c=mu, symmetry=detect_symmetry(part))
    fam = ActionFamily("fence_push", get_family("fence_push"), params)
    settings = SearchSettings(workspace=ws, limits=SearchLimits(max_nodes=10 ** 6, max_time=120.0, max_depth=20))
    return PlanQuery(objects=(b,), goal=Goal(unique_orientation=math.radians(1e-6)), families=(fam,),
                     settings=settings, name=f"random polygon, {mode}")


def _oracle():
    """The independent breadth-first oracle of the tests (``tests/oracles/orienting.py``)."""
    path = ROOT / "tests" / "oracles" / "orienting.py"
    spec = importlib.util.spec_from_file_location("_bench_orienting_oracle", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _oracle_length(oracle, part, mode: str, symmetry: int):
    if mode == "table":
        acts = [(2 * math.pi * i / _TABLE_DIRS, None) for i in range(_TABLE_DIRS)]
        return oracle.bfs_orienting(part, acts, symmetry=symmetry, max_depth=20, rotation=2 * math.pi / _TABLE_DIRS)
    acts = []
    for i in range(_CONVEYOR_ANGLES):
        g = math.radians(5.0 * (i + 1))
        for side, a in (("left", math.pi - g), ("right", g)):
            acts.append((math.atan2(-math.cos(a), math.sin(a)) + math.pi, side))
    return oracle.bfs_orienting(part, acts, symmetry=symmetry, alternate=True, max_depth=20)


def _timed(fn):
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


def _orient_family(mode: str, mu):
    """Rows for one mode and friction: per part the orientation search alone (``orient_search``) and
    the whole ``plan()`` (search, replay with the full guaranteed outcomes, transits), each from
    empty fence caches (as in a fresh process); and the plan lengths against the oracle (μ = 0)."""

    def run():
        from planner.api import plan
        from planner.search import SearchProblem
        from planner.search.orienting import orient_search
        from primitives.fence import clear_caches

        # warm-up on a part outside the family: imports, rate tables, first-call costs
        wq = _orient_query(random_polygon(N_PARTS + 7)[0], mode, mu)
        plan(wq)
        check = os.environ.get("BENCH_ORACLE", "1") != "0" and mu == 0.0
        oracle = _oracle() if check else None
        ts, tsc, tp, tpc, lengths, found, equal = [], [], [], [], [], 0, 0
        statuses, suffice, suffice_planned = [], 0, 0
        for i in range(N_PARTS):
            part, _ = random_polygon(i)
            q = _orient_query(part, mode, mu)
            prob = SearchProblem(q.objects[0], q.goal, q.families, q.settings)
            clear_caches()
            r, w, c = _timed(lambda prob=prob: orient_search(prob))
            ts.append(w)
            tsc.append(c)
            clear_caches()
            p, w, c = _timed(lambda q=q: plan(q))
            tp.append(w)
            tpc.append(c)
            found += bool(p.success)
            lengths.append(len(p.steps) if p.success else None)
            statuses.append(p.status.value)
            if mu != 0.0:
                # the criterion: a part that 90° fences alone can orient gets a plan (in table mode every
                # fence is at 90°, so the query itself decides it; on the conveyor, a query with 90° fences only)
                p90 = p if mode == "table" else plan(_orient_query(part, mode, mu, [math.pi / 2]))
                suffice += bool(p90.success)
                suffice_planned += bool(p90.success and p.success)
            if check:
                want = _oracle_length(oracle, part, mode, q.objects[0].symmetry)
                equal += (want is None and not p.success) or (p.success and len(p.steps) == want)
        label = f"orient random polygons, {mode} " + (f"{_TABLE_DIRS} directions" if mode == "table" else
                                                      f"{_CONVEYOR_ANGLES} angles") + f", mu={_mu_text(mu)}"
        if mu != 0.0:
            label += f" (exclude {_EXCLUDE_DEG_FRICTION:g}°)"
        med = statistics.median
        timed = mu == 0.0      # the time targets are stated at mu = 0
        ended = collections.Counter(statuses)
        rows = [
            Row(f"planner: {label}: orientation search per part, median", med(ts), 0.025 if timed else None,
                f"CPU median {med(tsc) * 1e3:.3g} ms; maps built inside the timing"),
            Row(f"planner: {label}: orientation search per part, max", max(ts), None,
                f"CPU max {max(tsc) * 1e3:.3g} ms"),
            Row(f"planner: {label}: whole plan() per part, median", med(tp), 0.5 if timed else None,
                f"CPU median {med(tpc):.3g} s; search + replay with guaranteed outcomes + transits"),
            Row(f"planner: {label}: whole plan() per part, max", max(tp), 2.0 if timed else None,
                f"CPU max {max(tpc):.3g} s"),
            Row(f"planner: {label}: parts planned", f"{found}/{N_PARTS}", f"{N_PARTS}/{N_PARTS}" if mu == 0 else None,
                "plan lengths " + " ".join("-" if x is None else str(x) for x in lengths) + "; ended "
                + ", ".join(f"{k} {v}" for k, v in sorted(ended.items())), met=found == N_PARTS if mu == 0 else None),
        ]
        if mu != 0.0:
            rows.append(Row(f"planner: {label}: parts 90° fences can orient, planned", f"{suffice_planned}/{suffice}",
                            f"{suffice}/{suffice}", "no_plan = every reachable belief explored" if mode == "table" else
                            "a query with 90° fences only decides whether they suffice", met=suffice_planned == suffice))
        if check:
            rows.append(Row(f"planner: {label}: plan length = breadth-first oracle", f"{equal}/{N_PARTS}",
                            f"{N_PARTS}/{N_PARTS}", "tests/oracles/orienting.py (independent of the mechanics)",
                            met=equal == N_PARTS))
        return rows

    return run


def _mu_text(mu) -> str:
    return f"[{mu[0]:g}, {mu[1]:g}]" if isinstance(mu, tuple) else f"{mu:g}"


def _process_random_polygon():
    """``sensorless plan`` on a scenario file of one random polygon (table mode, 72 directions)."""
    tmp = Path(tempfile.mkdtemp(prefix="bench_orient_"))
    part, _ = random_polygon(3)
    coords = [[round(x, 12), round(y, 12)] for x, y in part.exterior.coords[:-1]]
    dirs = ", ".join(str(5 * i) for i in range(_TABLE_DIRS))
    f = tmp / "orient.toml"
    f.write_text(f"""schema_version = 1
name = "random polygon, table fences"
mu_c = 0.0
[part]
polygon = {coords}
[initial]
positions = {{ point = [0, 0] }}
orientations = "any"
[goal]
orientations = "unique"
[workspace]
bounds = [-1000, -1000, 1000, 1000]
[primitives.fence_push]
directions = [{dirs}]
fence_angles = [90]
exclude_equilibria = {_EXCLUDE_DEG}
[search]
max_depth = 20
""")

    def run():
        env = dict(os.environ, MPLBACKEND="Agg")
        subprocess.run([sys.executable, "-m", "planner.cli", "plan", str(f)], check=True, capture_output=True, env=env,
                       cwd=ROOT)
    return run


def _readme_main_job():
    """The README's main job: ``sensorless plan scenarios/fence_orient_lbracket.toml --plot out/plan.png``."""
    out = Path(tempfile.mkdtemp(prefix="bench_readme_")) / "plan.png"

    def run():
        env = dict(os.environ, MPLBACKEND="Agg")
        subprocess.run([sys.executable, "-m", "planner.cli", "plan", "scenarios/fence_orient_lbracket.toml", "--plot",
                        str(out)], check=True, capture_output=True, env=env, cwd=ROOT)
    return run


FENCE_SCENARIOS = ("fence_orient_lbracket", "fence_orient_rectangle", "fence_orient_7gon", "fence_align", "box_align",
                   "bracket_table")

_ONE_PLAN = r"""
import dataclasses, json, os, sys, time
from planner.api import load_scenario, plan
path, support, workers = sys.argv[1], sys.argv[2], int(sys.argv[3])
q = load_scenario(path)
fams = tuple(dataclasses.replace(f, params=tuple({**f.kwargs, "support": support}.items()))
             if f.name == "fence_push" else f for f in q.families)
q = dataclasses.replace(q, families=fams, report={})
t0, c0, k0 = time.perf_counter(), time.process_time(), os.times()
p = plan(q, workers=workers)
k1 = os.times()
fences = [s for s in p.steps if s.family == "fence_push"]
print(json.dumps(dict(success=p.success, wall=time.perf_counter() - t0, cpu=time.process_time() - c0,
                      children=(k1.children_user + k1.children_system) - (k0.children_user + k0.children_system),
                      lengths=[s.detail["fence_length"] for s in fences], travel=sum(s.travel for s in fences))))
"""


def _plan_in_process(name: str, support: str, workers: int) -> dict:
    """``plan()`` of a shipped scenario with the fence support replaced, timed inside a fresh process
    (every cache empty, import excluded): wall, CPU of the process and of its forked workers."""
    import json

    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-c", _ONE_PLAN, str(ROOT / "scenarios" / f"{name}.toml"), support,
                        str(workers)], check=True, capture_output=True, text=True, env=env, cwd=ROOT)
    return json.loads(r.stdout.strip().splitlines()[-1])


def _footprint_scenarios():
    """Rows: every shipped fence scenario planned with the disk support and with the footprint support
    (1 and 2 processes), each ``plan()`` in a fresh process; the fence lengths disk -> footprint."""

    def run():
        rows = []
        for name in FENCE_SCENARIOS:
            d = _plan_in_process(name, "disk", 1)
            f1 = _plan_in_process(name, "footprint", 1)
            f2 = _plan_in_process(name, "footprint", 2)
            ok = d["success"] and f1["success"] and f2["success"]
            lens = ", ".join(f"{a:.4g}->{b:.4g}" for a, b in zip(d["lengths"], f1["lengths"]))
            rows.append(Row(f"planner: {name}, footprint support, whole plan(), 1 process", f1["wall"], None,
                            f"CPU {f1['cpu']:.3g} s; disk support {d['wall']:.3g} s (CPU {d['cpu']:.3g} s); "
                            f"fence lengths disk->footprint {lens}; travel {d['travel']:.4g}->{f1['travel']:.4g}"
                            + ("" if ok else "; NOT PLANNED")))
            rows.append(Row(f"planner: {name}, footprint support, whole plan(), 2 processes", f2["wall"], None,
                            f"CPU {f2['cpu']:.3g} s + workers {f2['children']:.3g} s; the same plan: "
                            f"{f2['lengths'] == f1['lengths']}"))
        return rows

    return run


def benchmarks():
    out = [Benchmark("planner: shipped fence scenarios, disk and footprint support", _footprint_scenarios(),
                     rows=True)]
    for mode in ("table", "conveyor"):
        for mu in (0.0, (0.0, 0.2)):
            out.append(Benchmark(f"planner: orient random polygons, {mode}, mu={_mu_text(mu)}",
                                 _orient_family(mode, mu), rows=True))
    out += [
        Benchmark("planner: sensorless plan, random polygon, table 72 directions (process)", _process_random_polygon(),
                  target_s=1.5, repeat=2, note="whole process, import included"),
        Benchmark("planner: README main job, sensorless plan fence_orient_lbracket.toml --plot (process)",
                  _readme_main_job(), target_s=3.0, repeat=2, note="whole process with the figure"),
        Benchmark("planner: box_align, whole plan (goal point solved)", _scenario("box_align"), repeat=2,
                  note="table fences, travels solved for the goal point"),
        Benchmark("planner: washer among four boxes, whole plan", _scenario("washer_boxes"), repeat=2,
                  note="spiral herd + two goal-solved fences, transits around the boxes"),
    ]
    out += [
        Benchmark("planner: orient 12-gon, 72 fence angles (A* on previews only)", _search(12, 72), target_s=0.5,
                  repeat=3, note="A* on the fence previews, mu=0, 144 candidates per node; replay excluded"),
        Benchmark("planner: orient 12-gon, 72 fence angles (A* on previews only, cold caches)", _search_cold(12, 72),
                  target_s=0.5, repeat=3, note="the same as one query in a fresh process: fence maps and preview "
                                               "memo tables built inside the timing (144 maps)"),
        Benchmark("planner: orient rectangle, full plan", _scenario("fence_orient_rectangle"), repeat=1,
                  note="search + replay with sketch-integrated push distances (disk support)"),
        Benchmark("planner: washer localization with obstacles", _scenario("washer_localize"), target_s=3.0,
                  repeat=1, note="spiral herd + 2 fence pushes, transits among 2 obstacles"),
    ]
    for n in (4, 8, 16, 32, 64):
        out.append(Benchmark(f"planner: orient {n}-gon, 12 angles (A* search only)", _search(n, 12, False), repeat=3,
                             note="scaling with part complexity (plan or exhausted search)"))
    for k in (6, 12, 24, 48, 72):
        out.append(Benchmark(f"planner: orient 12-gon, {k} angles (A* search only)", _search(12, k, False), repeat=3,
                             note="scaling with the number of candidate angles (plan or exhausted search)"))
    out.append(Benchmark("planner: sensorless plan fence_align.toml (process)", _cli_fence_align(), target_s=1.5,
                         repeat=2, note="whole process, import included; five alignment numbers, "
                              "footprint nodes over the CPUs available (--workers default)"))
    out.append(Benchmark("planner: sensorless plan fence_align.toml --workers 1 (process)",
                         _cli_fence_align("--workers", "1"), repeat=2, note="the same on one core"))
    return out
