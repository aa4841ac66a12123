"""Tiny benchmark harness: each ``bench/bench_*.py`` exposes ``benchmarks()``.

``benchmarks()`` returns a list of :class:`Benchmark`. ``python -m bench``
imports every module, times each case (best of ``repeat`` runs after a warm-up
call, unless ``warmup=False``) and prints one table with the target beside the measurement.
A benchmark with ``rows=True`` runs once and reports its own rows (:class:`Row`: e.g. the
median and the maximum over a family of cases), which the table prints instead.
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
    rows: bool = False    # fn runs once and returns a list of Row


@dataclass
class Row:
    """One line of a benchmark that reports its own measurements (seconds, or a text such as "20/20")."""

    name: str
    measured: float | str
    target: float | str | None = None
    note: str = ""
    met: bool | None = None


def measure(b: Benchmark):
    """Best wall time of ``b`` (seconds), or its own rows (``b.rows``)."""
    if b.rows:
        if b.setup is not None:
            b.setup()
        return b.fn()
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
