"""Benchmarks for the fence orientation map and the FencePush primitive.

* ``fence_push_map`` for a random 20-vertex part, cold (caches cleared), friction interval
  [0.1, 0.4] on a 60° fence (target 50 ms). Push distances are lazy and not included.
* the same at μ = 0 on a perpendicular fence.
* ``image`` of 50 arcs through a warm map (no target).
* the map's push distance over one narrow arc at μ = 0 (dominated by ``fence_alignment``; no target).
* ``FencePush.apply`` on a disk belief (no alignment phase; no target).
"""
from __future__ import annotations

import math

import numpy as np

from bench._harness import Benchmark


def _part(n=20, seed=0):
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * math.pi, n))
    r = rng.uniform(0.6, 1.0, n)
    return np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)


def benchmarks():
    import shapely

    from primitives.arcs import ArcSet
    from primitives.contract import Belief
    from primitives.fence.geometry import _build
    from primitives.fence.push import FencePush
    from primitives.fence.push_map import _cached_map, fence_push_map
    from primitives.geometry import Disk

    part = _part()
    ang = np.arange(20) * 2 * math.pi / 20 + np.random.default_rng(1).uniform(-0.05, 0.05, 20)
    convex20 = np.stack([np.cos(ang), 0.7 * np.sin(ang)], axis=1)   # all 20 vertices on the hull

    def cold(alpha, mu, p=part):
        def run():
            _cached_map.cache_clear()
            _build.cache_clear()
            fence_push_map(p, alpha, mu)
        return run

    warm = fence_push_map(part, math.radians(60), (0.1, 0.4))
    arcs = [ArcSet.from_arcs([(s, s + 0.3)]) for s in np.linspace(0, 2 * math.pi, 50)]

    def images():
        for a in arcs:
            warm.image(a)

    rect = np.array([(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)])

    counter = iter(range(10 ** 6))

    def distance():
        # a fresh worst start on every call, so no cache helps
        m = fence_push_map(rect, math.pi / 2, 0.0)
        hi = 0.3 + 1e-4 * next(counter)
        m.max_push_distance(ArcSet.from_arcs([(0.1, hi)]))

    disk_belief = Belief.make(Disk(1.0), shapely.box(0, 0, 4, 2), mu_c=0.3)
    push = FencePush(direction=0.4, angle=math.radians(70))

    def disk_apply():
        push.apply(disk_belief)

    return [
        Benchmark("fence_push_map 20-gon, 60 deg, mu in [0.1, 0.4] (cold)", cold(math.radians(60), (0.1, 0.4)),
                  target_s=0.050, note="orientation map only; distances lazy"),
        Benchmark("fence_push_map 20-gon, 90 deg, mu = 0 (cold)", cold(math.pi / 2, 0.0), target_s=0.050),
        Benchmark("fence_push_map convex 20-gon (20 hull edges), 60 deg, mu in [0.1, 0.4] (cold)",
                  cold(math.radians(60), (0.1, 0.4), convex20), target_s=0.050),
        Benchmark("FencePushMap.image x50 arcs (warm map)", images),
        Benchmark("max_push_distance, rectangle, one fresh arc, mu = 0", distance, repeat=3,
                  note="one fence_alignment call dominates"),
        Benchmark("FencePush.apply disk belief", disk_apply),
    ]
