"""Simulator benchmarks: instantaneous solves, fence and point pushes, whole-plan verification.

Targets (2-core machine): >= 10^4 instantaneous solves per second for 8-point
supports (vectorised); verifying a 5-step plan with 1000 trials <= 60 s
(two worker processes); the same verification with 1 and 2 workers for the
scaling; ``sensorless verify SCENARIO --trials 100`` of every shipped scenario
<= 60 s (a fresh process, as the user runs it: planning, the adversarial
policies and the trials; its CPU time, children included, and the load are in
the note).

A verification batch costs a fixed part (the integration runs as many steps as
its slowest world needs, each a handful of vectorised solves whose overhead
hardly depends on the number of worlds) plus a small part per trial, so one
large batch per worker is cheapest; with few trials the fixed part dominates
and a second worker gains little (on this plan about 6 s fixed and 14 ms per
trial of CPU time per worker).
"""
from __future__ import annotations

import json
import math
import os
import resource
import subprocess
import sys
from functools import cache
from pathlib import Path

import numpy as np

from bench._harness import Benchmark


def _worlds(N, k=8, seed=0):
    from simulator.sampling import sample_supports

    rng = np.random.default_rng(seed)
    W, P = sample_supports(rng, 1.0, N, k, "mixed")
    ang = rng.uniform(0.2, math.pi - 0.2, N)
    c = 1.1 * np.stack([-np.cos(ang), -np.sin(ang)], 1)
    n = np.tile([1.0, 0.0], (N, 1))
    return W, P, c, n, n.copy(), rng.uniform(0, 1, N)


@cache
def five_step_plan() -> str:
    """Five push-aside strokes, each pushing the washer across the previous stroke's lane."""
    import shapely

    from planner.api import Plan, PlanStep
    from primitives.contract import Belief
    from primitives.disk.push_aside import PushAside
    from primitives.geometry import Disk

    b0 = Belief.make(Disk(1.0), shapely.box(-0.5, 0.3, 0.5, 0.7), mu_c=0.25)
    steps, b = [], b0
    direction = 0.0
    for i in range(5):
        x0, y0, x1, y1 = b.positions.bounds
        yc = 0.5 * (y0 + y1)
        lane = yc - 0.4 if i % 2 == 0 else yc + 0.4
        if i == 0:
            lane = 0.0
        start = (x0 - 4.0, lane) if direction == 0.0 else (x1 + 4.0, lane)
        prim = PushAside(start, direction, (x1 - x0) + 14.0)
        out = prim.apply(b)
        if not out.success:
            raise RuntimeError(f"stroke {i}: {out.message}")
        steps.append(PlanStep(object=0, family=prim.family, params=prim.params(), pusher_path=out.pusher_path,
                              transit=None, transit_length=0.0, cost=1.0, belief=out.belief, bounds=out.bounds,
                              message=out.message, travel=out.cost))
        b = out.belief
        direction = math.pi - direction
    plan = Plan(success=True, status="success", message="", steps=steps, cost=5.0, objective="steps",
                travel=sum(s.travel for s in steps), initial=(b0,), final=(b,))
    return plan.to_json()


SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


class _VerifyCommand:
    """``sensorless verify SCENARIO --trials N --json`` in a fresh process; fails unless every trial is verified.
    After a run, ``bench.note`` holds its CPU time (user + system, children included) and the load."""

    def __init__(self, scenario: Path, trials: int):
        self.scenario, self.trials, self.bench = scenario, trials, None

    def __call__(self):
        r0, load = resource.getrusage(resource.RUSAGE_CHILDREN), os.getloadavg()[0]
        p = subprocess.run([sys.executable, "-m", "planner.cli", "verify", str(self.scenario), "--trials",
                            str(self.trials), "--seed", "0", "--json"], capture_output=True, text=True, check=False)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
        rep = json.loads(p.stdout) if p.stdout.strip() else {}
        if p.returncode != 0 or not rep.get("success"):
            raise RuntimeError(f"{self.scenario.name}: exit {p.returncode}, {rep.get('message')}: {p.stderr[-300:]}")
        if self.bench is not None:
            self.bench.note = (f"target <= 60 s; CPU {cpu:.1f} s; load {load:.1f}; "
                               f"{rep['trials']} trials verified, 0 violations")


def verify_scenario_benchmarks(trials: int = 100) -> list:
    """One row per shipped scenario: the whole ``verify`` command with ``trials`` trials."""
    rows = []
    for sc in sorted(SCENARIOS.glob("*.toml")):
        fn = _VerifyCommand(sc, trials)
        fn.bench = Benchmark(f"verify {sc.stem}: {trials} trials (command)", fn, target_s=60.0, repeat=1,
                             warmup=False, note="target <= 60 s")
        rows.append(fn.bench)
    return rows


def benchmarks():
    from simulator.integrate import simulate_fence, simulate_point
    from simulator.quasistatic import solve_motion
    from simulator.replay import verify_plan
    from simulator.sampling import sample_supports

    big = _worlds(10_000)
    big64 = _worlds(2_000, k=64, seed=1)
    rect = np.array([(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)])
    Wf, Pf = sample_supports(np.random.default_rng(2), rect, 500, 8, "mixed")
    muf = np.random.default_rng(3).uniform(0, 0.2, 500)
    Wp, Pp = sample_supports(np.random.default_rng(4), 1.0, 500, 8, "mixed")
    mup = np.random.default_rng(5).uniform(0, 0.3, 500)
    y = math.sin(0.6)
    return [
        Benchmark("simulator: 10^4 instantaneous solves (k=8)", lambda: solve_motion(*big), target_s=1.0,
                  note="target >= 10^4 solves/s"),
        Benchmark("simulator: 2000 instantaneous solves (k=64)", lambda: solve_motion(*big64), repeat=3),
        Benchmark("simulator: 500 fence alignments (rectangle, quadrature)",
                  lambda: simulate_fence(rect, 0.3, math.pi / 2, Wf, Pf, muf), repeat=2),
        Benchmark("simulator: 500 push-aside encounters (beta=0.6)",
                  lambda: simulate_point(1.0, [(-3, y), (8, y)], np.zeros((500, 2)), 0.0, Wp, Pp, mup,
                                         stop_after_first=True), repeat=1),
        Benchmark("verify: 5-step plan, 200 trials, 1 worker",
                  lambda: verify_plan(five_step_plan(), trials=200, seed=0, workers=1), repeat=1,
                  setup=five_step_plan),
        Benchmark("verify: 5-step plan, 200 trials, 2 workers",
                  lambda: verify_plan(five_step_plan(), trials=200, seed=0, workers=2), repeat=1,
                  setup=five_step_plan),
        Benchmark("verify: 5-step plan, 1000 trials, 2 workers",
                  lambda: verify_plan(five_step_plan(), trials=1000, seed=0, workers=2), target_s=60.0, repeat=1,
                  setup=five_step_plan, warmup=False, note="target <= 60 s"),
        Benchmark("verify: 5-step plan, 1000 trials, 1 worker",
                  lambda: verify_plan(five_step_plan(), trials=1000, seed=0, workers=1), repeat=1,
                  setup=five_step_plan, warmup=False, note="scaling: compare with 2 workers"),
        *verify_scenario_benchmarks(),
    ]
