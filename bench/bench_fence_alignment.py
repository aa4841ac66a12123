"""Benchmarks for the guaranteed fence-alignment distance (primitives.fence.alignment).

Every "cold" call first clears the caches of the alignment module and of the COR
sketch/locus modules (disk and polygon), so the time is that of a fresh computation.
"""
from __future__ import annotations

import importlib
import math

from bench._harness import Benchmark

RECT = [(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)]
HEPTAGON = [(math.cos(t) * (1.0 + 0.25 * math.sin(3 * t)), math.sin(t) * (1.0 + 0.25 * math.sin(3 * t)))
            for t in [2 * math.pi * k / 7 for k in range(7)]]


def _fa():
    return importlib.import_module("primitives.fence.alignment")


def _cold(part, orientation, alpha, mu, support="disk"):
    def run():
        fa = _fa()
        for name in ("primitives.fence.alignment", "primitives.mechanics.sketch", "primitives.mechanics.locus", "primitives.mechanics.sketch.polygon"):
            mod = importlib.import_module(name)
            for obj in list(vars(mod).values()):
                if not isinstance(obj, type) and callable(getattr(obj, "cache_clear", None)):
                    obj.cache_clear()
        return fa.fence_alignment(part, orientation, alpha, mu, support=support)
    return run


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
    if _polygon_sketch_available():
        out.append(Benchmark("fence_alignment footprint: 2x1 rectangle, 60 deg fence, mu [0, 0.25]",
                             _cold(RECT, rect_theta, math.radians(60), 0.25, "footprint"), target_s=2.0, repeat=1,
                             note="LP-based polygon-support sketch at each quadrature node"))
    return out
