"""Tiny benchmark harness: each ``bench/bench_*.py`` exposes ``benchmarks()``.

``benchmarks()`` returns a list of :class:`Benchmark`. ``python -m bench``
imports every module, times each case (best of ``repeat`` runs after a warm-up
call, unless ``warmup=False``) and prints one table with the target beside the measurement.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass


@dataclass
class Benchmark:
    name: str
    fn: Callable[[], object]
    target_s: float | None = None  # the target on a 2-core machine, seconds per call
    repeat: int = 5
    note: str = ""
    setup: Callable[[], object] | None = None
    warmup: bool = True   # False for long rows whose cost is not caches or imports


def measure(b: Benchmark) -> float:
    if b.setup is not None:
        b.setup()
    if b.warmup:
        b.fn()  # warm-up (caches, imports)
    best = float("inf")
    for _ in range(b.repeat):
        t0 = time.perf_counter()
        b.fn()
        best = min(best, time.perf_counter() - t0)
    return best
