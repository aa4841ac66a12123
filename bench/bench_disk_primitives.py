"""Benchmarks for the disk primitives (sections 5 and 6).

* ``critical_radius`` at one β, cold (fresh β, no cache): the exact r*(β) from the sketch (target 2 ms).
* the full too-slow spiral 100a -> 1.01 b_inf (target 1 s), warm tables.
* one push-aside bound at a fresh β (target 10 ms), warm tables.
* building the rate table for a new friction interval (no target; the one-off cost behind the warm numbers).
"""
from __future__ import annotations

import itertools

from bench._harness import Benchmark

_counter = itertools.count()


def _fresh_beta():
    # a new collision parameter on every call, so the lru caches do not help
    k = next(_counter)
    return 0.3 + 1.2 * ((k * 0.6180339887498949) % 1.0)


def benchmarks():
    from primitives.disk.herding import critical_radius, herding_radii, limiting_radius
    from primitives.disk.push_aside import push_aside_bounds
    from primitives.disk.rates import rate_table

    mu = 0.25

    def crit():
        critical_radius(_fresh_beta(), mu, 1.0)

    def spiral():
        herding_radii(mu, 1.0, 100.0, 1.01 * limiting_radius(mu, 1.0), kind="too_slow")

    def bound():
        push_aside_bounds(_fresh_beta(), mu, 1.0)

    def table():
        # a friction bound never used before: every node needs a fresh sketch
        t = rate_table(0.0, 0.3 + 1e-4 * next(_counter))
        t.integral("advance_max", 0.5)
        t.integral("advance_min", 0.5)

    return [
        Benchmark("disk: critical radius r*(beta), one beta (cold)", crit, 2e-3, repeat=20,
                  note="exact lower sticking end via cor_sketch, 1e-9"),
        Benchmark("disk: too-slow spiral 100a -> 1.01 b_inf", spiral, 1.0, repeat=3,
                  note="mu_c=0.25, warm d* table"),
        Benchmark("disk: one push-aside bound (fresh beta)", bound, 10e-3, repeat=20,
                  note="warm rate table"),
        Benchmark("disk: rate table for a new mu interval", table, None, repeat=1,
                  note="one-off per friction interval (advance rates, 120 nodes)"),
    ]
