"""Finite unions of closed arcs on the circle (sets of orientations).

An :class:`ArcSet` is an immutable value object. Angles are radians,
counter-clockwise positive, and are taken modulo 2π.
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from .errors import InputError

TWO_PI = 2.0 * math.pi

__all__ = ["ArcSet", "TWO_PI", "wrap"]


def wrap(theta):
    """Wrap angles to [0, 2π), vectorised."""
    return np.mod(theta, TWO_PI)


@dataclass(frozen=True)
class ArcSet:
    """A finite union of closed arcs ``[start, start + length]`` on the circle.

    Arcs are stored normalised: starts in [0, 2π), sorted, disjoint and merged.
    A single arc of length ≥ 2π is the full circle.

    Examples
    --------
    >>> a = ArcSet.from_arcs([(0.0, 1.0), (0.5, 2.0)])
    >>> a.arcs
    ((0.0, 2.0),)
    >>> bool(a.contains(1.5)), bool(a.contains(3.0))
    (True, False)
    >>> ArcSet.full().measure == 2 * math.pi
    True
    """

    arcs: tuple[tuple[float, float], ...] = ()

    # ------------------------------------------------------------------ build
    @staticmethod
    def empty() -> ArcSet:
        return ArcSet(())

    @staticmethod
    def full() -> ArcSet:
        return ArcSet(((0.0, TWO_PI),))

    @staticmethod
    def point(theta: float) -> ArcSet:
        return ArcSet.from_arcs([(theta, theta)])

    @staticmethod
    def from_arcs(pairs: Iterable[tuple[float, float]]) -> ArcSet:
        """Build from ``(start, end)`` pairs, each running counter-clockwise from start to end."""
        items = []
        for lo, hi in pairs:
            lo = float(lo)
            hi = float(hi)
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise InputError("orientations", f"arc bounds must be finite, got {(lo, hi)}")
            length = hi - lo
            if length < 0:
                raise InputError("orientations", f"arc end {hi} precedes start {lo}")
            items.append((lo, length))
        return ArcSet._normalise(items)

    @staticmethod
    def _normalise(items) -> ArcSet:
        segs = []
        for lo, length in items:
            if length >= TWO_PI - 1e-12:
                return ArcSet.full()
            s = float(lo % TWO_PI)
            e = s + length
            if e > TWO_PI:
                segs.append((s, TWO_PI))
                segs.append((0.0, e - TWO_PI))
            else:
                segs.append((s, e))
        if not segs:
            return ArcSet(())
        segs.sort()
        merged = [list(segs[0])]
        for s, e in segs[1:]:
            if s <= merged[-1][1] + 1e-12:
                merged[-1][1] = max(merged[-1][1], e)
            else:
                merged.append([s, e])
        # join across 2π
        if len(merged) > 1 and merged[0][0] <= 1e-12 and merged[-1][1] >= TWO_PI - 1e-12:
            first = merged.pop(0)
            merged[-1][1] = TWO_PI + first[1]
        if len(merged) == 1 and merged[0][1] - merged[0][0] >= TWO_PI - 1e-12:
            return ArcSet.full()
        return ArcSet(tuple((float(s), float(e - s)) for s, e in merged))

    # -------------------------------------------------------------- queries
    @property
    def is_empty(self) -> bool:
        return not self.arcs

    @property
    def is_full(self) -> bool:
        return len(self.arcs) == 1 and self.arcs[0][1] >= TWO_PI - 1e-12

    @property
    def measure(self) -> float:
        return float(sum(length for _, length in self.arcs))

    def intervals(self):
        """The arcs as ``(start, end)`` pairs with ``end = start + length``."""
        return [(s, s + length) for s, length in self.arcs]

    def contains(self, theta, tol: float = 1e-12):
        """Vectorised membership test for angles ``theta``."""
        th = wrap(np.asarray(theta, dtype=float))
        out = np.zeros(th.shape, dtype=bool)
        for s, length in self.arcs:
            out |= wrap(th - s + tol) <= length + 2 * tol
        return out

    def covers(self, other: ArcSet, tol: float = 1e-9) -> bool:
        """True if every orientation in ``other`` is in ``self``."""
        if other.is_empty:
            return True
        if self.is_full:
            return True
        for s, length in other.arcs:
            ok = False
            for t, m in self.arcs:
                d = (s - t + tol) % TWO_PI
                if d <= m + 2 * tol and d + length <= m + 2 * tol:
                    ok = True
                    break
            if not ok:
                return False
        return True

    # ----------------------------------------------------------- operations
    def union(self, other: ArcSet) -> ArcSet:
        return ArcSet._normalise(list(self.arcs) + list(other.arcs))

    def shift(self, delta: float) -> ArcSet:
        return ArcSet._normalise([(s + delta, m) for s, m in self.arcs])

    def expand(self, eps: float) -> ArcSet:
        """Grow every arc by ``eps`` on both ends (eps ≥ 0)."""
        return ArcSet._normalise([(s - eps, m + 2 * eps) for s, m in self.arcs])

    def modulo(self, period: float) -> ArcSet:
        """Fold the set onto one period ``2π/k`` and repeat it k times (symmetry classes).

        The result contains every orientation equivalent, under rotation by
        multiples of ``period``, to one in ``self``.
        """
        k = int(round(TWO_PI / period))
        if k <= 1:
            return self
        if abs(k * period - TWO_PI) > 1e-9:
            raise InputError("period", f"must divide 2π, got {period}")
        items = [(s + j * period, m) for s, m in self.arcs for j in range(k)]
        return ArcSet._normalise(items)

    def to_list(self):
        """JSON-friendly ``[[start, end], ...]``."""
        return [[s, s + m] for s, m in self.arcs]

    @staticmethod
    def from_list(data) -> ArcSet:
        return ArcSet.from_arcs([(a, b) for a, b in data])
