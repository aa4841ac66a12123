"""Benchmarks of the exact disk COR engine (primitives.mechanics.locus, primitives.mechanics.sketch).

Every call builds a fresh object with slightly different parameters, so the
pure-function caches do not hide the work.
"""
from __future__ import annotations

import itertools
import math

import numpy as np

from bench._harness import Benchmark


def benchmarks():
    from primitives.geometry import Disk
    from primitives.mechanics.locus.disk import DiskLocus
    from primitives.mechanics.sketch.factory import cor_sketch

    counter = itertools.count()
    pts = np.random.default_rng(0).uniform(-2.5, 2.5, (100_000, 2))
    loc = DiskLocus((0.5, 0.3), (0.0, -1.0), Disk(1.0))

    def boundary():
        k = next(counter) % 100_000
        DiskLocus((0.5 + 1e-6 * k, 0.3), (0.0, -1.0), Disk(1.0)).boundary(256)

    def membership():
        loc.contains(pts)

    def sketch_stick():
        k = next(counter) % 100_000
        b = 1.0 + 1e-6 * k
        sk = cor_sketch((-math.cos(b), math.sin(b)), math.pi / 2 - b, 0.3)
        return sk.stick

    def sketch_fence():
        k = next(counter) % 100_000
        sk = cor_sketch((-0.62 + 1e-7 * k, 0.36), 1.58, (0.25, 0.5))
        return sk.stick

    def line_intervals():
        k = next(counter) % 100_000
        loc.line_intervals((-0.3 + 1e-7 * k, -5.0), (0.0, 1.0))

    def extreme_linear():
        k = next(counter) % 100_000
        b = 0.8 + 1e-6 * k
        sk = cor_sketch((-math.cos(b), math.sin(b)), math.pi / 2 - b, (0.1, 0.3))
        return sk.extreme_linear((0.0, -1.0))

    def extreme_rate():
        k = next(counter) % 100_000
        c = np.array([-0.65 + 1e-7 * k, 0.67])
        al = 1.15
        sk = cor_sketch(c, al, (0.15, 0.3))
        ah = sk.alpha_hat
        return sk.extreme(lambda P: -((c[None, :] - P) @ ah) / math.sin(al))

    return [
        Benchmark("cor: disk locus boundary, 256 points", boundary, target_s=2e-3, repeat=20),
        Benchmark("cor: disk locus, 1e5 membership tests", membership, target_s=20e-3, repeat=10),
        Benchmark("cor: disk sketch, exact sticking endpoints (push-aside, mu<=0.3)", sketch_stick,
                  target_s=5e-3, repeat=20, note="endpoints to 1e-12 relative"),
        Benchmark("cor: disk sketch, exact sticking endpoints (kind D, mu in [0.25,0.5])", sketch_fence,
                  target_s=5e-3, repeat=20),
        Benchmark("cor: disk locus, exact line intervals", line_intervals, repeat=20),
        Benchmark("cor: sketch extreme_linear (fresh sketch)", extreme_linear, repeat=5),
        Benchmark("cor: sketch extreme, fence advance rate (fresh sketch)", extreme_rate, repeat=5),
    ]
