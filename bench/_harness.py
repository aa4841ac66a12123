"""Tiny benchmark harness: each ``bench/bench_*.py`` exposes ``benchmarks()``.

``benchmarks()`` returns a list of :class:`Benchmark`. ``python -m bench``
imports every module, times each case (best of ``repeat`` runs after a warm-up
call, unless ``warmup=False``) and prints one table with the target beside the measurement:
the wall time and the CPU time of this process (``time.process_time``; forked workers
are not counted). A row with ``cases`` (a spread: one callable per case) times every case
that way and reports the worst case against the target, the median in the note.
A benchmark with ``rows=True`` runs once and reports its own rows (:class:`Row`: e.g. the
median and the maximum over a family of cases), which the table prints instead.
"""
from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass
class Benchmark:
    name: str
    fn: Callable[[], object] | None = None
    target_s: float | None = None  # the target on a 2-core machine, seconds per call
    repeat: int = 5
    note: str = ""
    setup: Callable[[], object] | None = None
    warmup: bool = True   # False for long rows whose cost is not caches or imports
    rows: bool = False    # fn runs once and returns a list of Row
    cases: dict[str, Callable[[], object]] = field(default_factory=dict)  # a spread: label -> callable


@dataclass
class Row:
    """One line of a benchmark that reports its own measurements (seconds, or a text such as "20/20")."""

    name: str
    measured: float | str
    target: float | str | None = None
    note: str = ""
    met: bool | None = None


@dataclass(frozen=True)
class Timing:
    """Wall and CPU seconds of one row (the worst case of a spread), with the spread's median and worst label."""

    wall: float
    cpu: float
    median_wall: float | None = None
    worst: str = ""


def _best(fn, repeat: int, warmup: bool) -> tuple[float, float]:
    if warmup:
        fn()  # warm-up (caches, imports)
    best, cpu = float("inf"), float("inf")
    for _ in range(repeat):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        wall = time.perf_counter() - t0
        if wall < best:
            best, cpu = wall, time.process_time() - c0
    return best, cpu


def measure(b: Benchmark):
    """:class:`Timing` of ``b`` (the worst case of its ``cases``), or its own rows (``b.rows``)."""
    if b.setup is not None:
        b.setup()
    if b.rows:
        return b.fn()
    if not b.cases:
        return Timing(*_best(b.fn, b.repeat, b.warmup))
    got = {label: _best(fn, b.repeat, b.warmup) for label, fn in b.cases.items()}
    worst = max(got, key=lambda k: got[k][0])
    return Timing(got[worst][0], got[worst][1], statistics.median(w for w, _ in got.values()), worst)
