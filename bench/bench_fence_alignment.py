"""Benchmarks for the guaranteed fence-alignment distance (primitives.fence.alignment).

Every "cold" call first clears the caches of the alignment module and of the COR
sketch/locus modules (disk and polygon), so the time is that of a fresh computation.
"""
from __future__ import annotations

import importlib
import math

from bench._harness import Benchmark

RECT = [(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)]
SMALL_RECT = [(-0.1, -0.05), (0.1, -0.05), (0.1, 0.05), (-0.1, 0.05)]   # the 0.2 x 0.1 rectangle
LBRACKET = [(0, 0), (3, 0), (3, 0.8), (0.8, 0.8), (0.8, 2), (0, 2)]
HEPTAGON = [(math.cos(t) * (1.0 + 0.25 * math.sin(3 * t)), math.sin(t) * (1.0 + 0.25 * math.sin(3 * t)))
            for t in [2 * math.pi * k / 7 for k in range(7)]]


def _fa():
    return importlib.import_module("primitives.fence.alignment")


def _cold(part, orientation, alpha, mu, support="disk", workers=1, need_min=True):
    def run():
        fa = _fa()
        for name in ("primitives.fence.alignment", "primitives.mechanics.sketch", "primitives.mechanics.locus", "primitives.mechanics.sketch.polygon"):
            mod = importlib.import_module(name)
            for obj in list(vars(mod).values()):
                if not isinstance(obj, type) and callable(getattr(obj, "cache_clear", None)):
                    obj.cache_clear()
        return fa.fence_alignment(part, orientation, alpha, mu, support=support, workers=workers, need_min=need_min)
    return run


SPREAD = [
    # (label, part, orientation in degrees, fence angle in degrees, friction)
    ("0.2x0.1 rect 107 deg, 60 deg fence, mu<=0.25", SMALL_RECT, 107.0, 60.0, 0.25),
    ("0.2x0.1 rect 108.45 deg, 60 deg fence, mu<=0.25", SMALL_RECT, 108.45, 60.0, 0.25),
    ("0.2x0.1 rect 111 deg, 60 deg fence, mu<=0.25", SMALL_RECT, 111.0, 60.0, 0.25),
    ("0.2x0.1 rect 20 deg, 45 deg fence, mu<=0.2", SMALL_RECT, 20.0, 45.0, 0.2),
    ("0.2x0.1 rect 120 deg, 90 deg fence, mu in [0.1, 0.3]", SMALL_RECT, 120.0, 90.0, (0.1, 0.3)),
    ("2x1 rect -18.43 deg, 60 deg fence, mu<=0.25", RECT, math.degrees(-math.atan(1 / 3)), 60.0, 0.25),
    ("7-gon 74.5 deg, 75 deg fence, mu in [0.1, 0.4]", HEPTAGON, math.degrees(1.3), 75.0, (0.1, 0.4)),
    ("L-bracket 100 deg, 60 deg fence, mu<=0.25", LBRACKET, 100.0, 60.0, 0.25),
    ("L-bracket 200 deg, 120 deg fence, mu = 0.3 known", LBRACKET, 200.0, 120.0, (0.3, 0.3)),
]
"""The spread of the footprint and disk rows: the issue's three orientations and other parts, fence angles and
friction intervals (the footprint bound's cost varies several-fold with the orientation)."""


def _warm_imports():
    """One call of each support on another part, then the caches cleared: the rows time the computation
    in-process after import, the first call of a friction interval included."""
    _cold(HEPTAGON, 0.4, math.radians(80), 0.15, "footprint")()
    _cold(HEPTAGON, 0.4, math.radians(80), 0.15, "disk")()


def _spread(support, workers=1, need_min=True):
    return {label: _cold(part, math.radians(th), math.radians(al), mu, support, workers, need_min)
            for label, part, th, al, mu in SPREAD}


def _polygon_sketch_available() -> bool:
    try:
        from primitives.mechanics.sketch.factory import cor_sketch

        cor_sketch((-0.5, 0.4), 1.2, 0.2, [(-1, -1), (1, -1), (1, 1), (-1, 1)])
        return True
    except Exception:
        return False


def benchmarks():
    rect_theta = -math.atan(1 / 3)  # β from 45° to 56.6° on a 60° fence (the notes' example)
    out = [
        Benchmark("fence_alignment disk exact: 2x1 rectangle, 60 deg fence, mu [0, 0.25]",
                  _cold(RECT, rect_theta, math.radians(60), 0.25), target_s=0.020, repeat=2,
                  note="exact max+min over the disk-support sketch, G7-K15, rtol 1e-6, nodes batched"),
        Benchmark("fence_alignment disk exact: 7-gon, 75 deg fence, mu [0.1, 0.4]",
                  _cold(HEPTAGON, 1.3, math.radians(75), (0.1, 0.4)), target_s=0.020, repeat=2),
        Benchmark("fence_alignment disk exact: rectangle, 90 deg fence, mu = 0.5 known",
                  _cold(RECT, 0.5, math.pi / 2, (0.5, 0.5)), target_s=0.020, repeat=2,
                  note="known friction: one sketch per node"),
        Benchmark("fence_alignment disk, cached: notes' example again",
                  lambda: _fa().fence_alignment(RECT, rect_theta, math.radians(60), 0.25), target_s=0.020,
                  note="lru-cached repeat (what a push map pays for a repeated case)"),
    ]
    out.append(Benchmark(f"fence_alignment disk exact, spread of {len(SPREAD)} cases (cold, first call included)",
                         target_s=0.020, repeat=1, warmup=False, cases=_spread("disk"), setup=_warm_imports,
                         note="caches cleared before each call; no warm-up"))
    if _polygon_sketch_available():
        from primitives.numerics.parallel import available_workers

        nw = available_workers()
        out.append(Benchmark(f"fence_alignment footprint, spread of {len(SPREAD)} cases, 1 core", target_s=1.0,
                             repeat=1, warmup=False, cases=_spread("footprint"), setup=_warm_imports,
                             note="cold; tracked polygon-support sketch at each node"))
        if nw > 1:
            out.append(Benchmark(f"fence_alignment footprint, spread of {len(SPREAD)} cases, workers={nw}",
                                 target_s=1.0, repeat=1, warmup=False, cases=_spread("footprint", nw),
                                 note="cold; the maximum and the minimum integrated in two processes"))
        out.append(Benchmark(f"fence_alignment footprint maximum alone, spread of {len(SPREAD)} cases, 1 core",
                             target_s=1.0, repeat=1, warmup=False, cases=_spread("footprint", 1, False),
                             setup=_warm_imports, note="cold; need_min=False, what a plan's push distance asks for"))
        out.append(Benchmark("fence_alignment footprint: 2x1 rectangle, 60 deg fence, mu [0, 0.25]",
                             _cold(RECT, rect_theta, math.radians(60), 0.25, "footprint"), target_s=2.0, repeat=1,
                             note="LP-based polygon-support sketch at each quadrature node"))
    return out
