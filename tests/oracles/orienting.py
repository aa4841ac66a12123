"""Test oracles, written independently of the search and of the fence mechanics.

:func:`push_function` is Goldberg's frictionless push function (μ = 0), from
first principles: a fence with unit normal ``n`` (pointing into the part)
pushes the hull vertex nearest to it; the contact force is along ``n`` through
that vertex, so the part turns in the sense of the moment ``c × n`` about the
CM, until an edge lies flush; a flush edge is stable iff the foot of the
perpendicular from the CM lies inside it (the radius function has a local
minimum there); otherwise the part keeps turning in the same sense. The
support distribution does not enter (Mason's voting theorem at μ = 0 gives
the sense from the line of force alone).

:func:`bfs_orienting` is an exhaustive breadth-first search over *sets* of
orientations, composing push functions, for the fewest fences that leave one
orientation up to symmetry — the optimum the A* planner must match at μ = 0.

References
----------
K. Y. Goldberg, "Orienting polygonal parts without sensors", Algorithmica 10, 1993.
M. A. Peshkin, A. C. Sanderson, "Planning robotic manipulation strategies for
workpieces that slide", IEEE J. Robotics and Automation 4(5), 1988.
"""
from __future__ import annotations

import math
from collections import deque
from collections.abc import Hashable, Sequence

import numpy as np
import shapely

TWO_PI = 2.0 * math.pi

__all__ = ["hull_edges", "stable_flush_orientations", "push_function", "bfs_orienting"]


def hull_edges(part) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hull vertices (CCW, collinear removed), each edge's outward normal angle, and stability.

    Edge ``j`` runs from vertex ``j`` to ``j + 1``. It is *stable* when the
    foot of the perpendicular from the CM (origin) lies strictly inside it.
    """
    hull = shapely.convex_hull(part)
    v = np.asarray(hull.exterior.coords)[:-1]
    if not hull.exterior.is_ccw:
        v = v[::-1]
    # drop collinear vertices
    keep = []
    n = len(v)
    for i in range(n):
        a, b, c = v[i - 1], v[i], v[(i + 1) % n]
        if abs((b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])) > 1e-12 * max(1.0, np.abs(v).max()) ** 2:
            keep.append(i)
    v = v[keep]
    e = np.roll(v, -1, axis=0) - v
    normal = np.arctan2(-e[:, 0], e[:, 1])  # outward normal of a CCW edge: rotate the edge by -90°
    t = -np.einsum("ij,ij->i", v, e) / np.einsum("ij,ij->i", e, e)  # foot parameter of the CM on each edge line
    stable = (t > 1e-12) & (t < 1 - 1e-12)
    return v, normal, stable


def _wrap(x: float) -> float:
    return x % TWO_PI


def stable_flush_orientations(part, fence_normal: float) -> list[float]:
    """World orientations in which a stable edge lies flush against a fence of normal angle ``fence_normal``."""
    _, normal, stable = hull_edges(part)
    # edge j flush: its outward normal (rotated by θ) points against the fence normal
    return sorted(_wrap(fence_normal + math.pi - nu) for nu, s in zip(normal, stable) if s)


def push_function(part, theta: float, fence_normal: float, max_turn: int = 4) -> float | None:
    """Final orientation of ``part`` (at orientation ``theta``) pushed by a frictionless fence.

    Parameters
    ----------
    part : shapely Polygon
        The part, CM at the origin.
    theta : float
        Initial orientation (radians, world frame).
    fence_normal : float
        World angle of the fence's unit normal, pointing from the fence into the part.

    Returns
    -------
    float or None
        The final orientation in [0, 2π), or ``None`` if ``theta`` is an
        equilibrium that is not stable (the CM exactly on the line of force
        through a vertex) — a measure-zero set the oracle avoids.
    """
    v, normal, stable = hull_edges(part)
    n = len(v)
    # work in the fence frame: fence normal along +x; part orientation t
    t = _wrap(theta - fence_normal)
    c, s = math.cos(t), math.sin(t)
    x = v[:, 0] * c - v[:, 1] * s
    k = int(np.argmin(x))
    flush_t = np.array([_wrap(math.pi - nu) for nu in normal])  # t at which edge j is flush
    # exactly flush already?
    for j in (k - 1) % n, k:
        if abs(((t - flush_t[j] + math.pi) % TWO_PI) - math.pi) < 1e-12:
            if stable[j]:
                return _wrap(flush_t[j] + fence_normal)
    y = v[k, 0] * s + v[k, 1] * c
    if abs(y) < 1e-12:
        return None
    sense = 1 if y < 0 else -1  # moment of the force (+x) at c about the CM: c × x̂ = -c_y
    turned = 0
    while turned <= max_turn * n:
        # the edge that becomes flush next: CCW rotation brings edge k (from k to k+1) ... test both
        cands = [(k - 1) % n, k]
        best, best_d = None, math.inf
        for j in cands:
            d = ((flush_t[j] - t) * sense) % TWO_PI
            if 1e-13 < d < best_d:
                best, best_d = j, d
        j = best
        t = flush_t[j]
        if stable[j]:
            return _wrap(t + fence_normal)
        # unstable: keep turning in the same sense about the edge's other vertex
        k = (j + 1) % n if k == j else j
        turned += 1
    raise RuntimeError("push function did not converge")  # pragma: no cover


def _key(theta: float, period: float) -> float:
    r = round(_wrap(theta) % period, 9)
    return 0.0 if abs(r - period) < 1e-9 else r


class _Pushes:
    """:func:`push_function` of one part, memoised on the fence-frame orientation (the push
    depends on ``theta - fence_normal`` only)."""

    def __init__(self, part):
        self.part = part
        self.memo: dict[float, float | None] = {}

    def __call__(self, theta: float, normal: float) -> float | None:
        t = round(_wrap(theta - normal), 12)
        if t not in self.memo:
            self.memo[t] = push_function(self.part, t, 0.0)
        r = self.memo[t]
        return None if r is None else _wrap(r + normal)


def _canonical(state: frozenset, period: float, step: float | None):
    """The state itself, or (``step``: the actions are invariant under rotation by ``step``) a name
    of its class under rotations by multiples of ``step`` modulo ``period``: the smallest, over the
    state's points ``p`` taken as the anchor, of ``(p mod step, the cyclic gaps from p on)`` (two
    states are rotations of each other by a multiple of ``step`` iff they share a name)."""
    if step is None:
        return state
    pts = sorted(state)
    n = len(pts)
    best = None
    for i in range(n):
        gaps = tuple(round(((pts[(i + j + 1) % n] - pts[(i + j) % n]) % period) or (period if n == 1 else 0.0), 7)
                     for j in range(n))
        off = round(pts[i] % step, 7)
        if abs(off - round(step, 7)) < 1e-7:
            off = 0.0
        name = (off, gaps)
        if best is None or name < best:
            best = name
    return ("rot", best)


def bfs_orienting(part, actions: Sequence[tuple[float, Hashable]], symmetry: int = 1,
                  alternate: bool = False, max_depth: int = 12, rotation: float | None = None) -> int | None:
    """Fewest frictionless fence pushes leaving one orientation (up to symmetry), from any orientation.

    Parameters
    ----------
    part : shapely Polygon
        CM at the origin.
    actions : sequence of (fence_normal, side)
        The available fences: their normal's world angle, and a side label.
    symmetry : int
        Orientations equal modulo ``2π/symmetry`` count as one.
    alternate : bool
        Consecutive fences must have different side labels (conveyor fences
        alternate sides of the belt).
    max_depth : int
    rotation : float, optional
        Radians: the fence normals are every ``rotation`` (a divisor of 2π) around the circle,
        with no side labels. Then a set of orientations and its rotation by ``rotation`` need
        the same number of pushes, and states are identified up to rotations by multiples of
        the step ``g`` that divides both ``rotation`` and the symmetry period (checked by
        brute force over all ``period / g`` rotations). Default: no identification.

    Returns
    -------
    int or None
        The optimal number of fences, or None if none within ``max_depth``.

    Notes
    -----
    The first fence maps the full circle of orientations onto the set of its
    stable flush orientations (every stable edge's flush orientation is its
    own image, and nothing else is an image). From then on a state is a finite
    set of orientations, mapped pointwise by :func:`push_function`.
    """
    period = TWO_PI / symmetry
    push = _Pushes(part)
    step = None
    if rotation is not None:
        if alternate or any(side is not None for _, side in actions):
            raise ValueError("rotations apply to fences without sides")
        k_dir = int(round(TWO_PI / rotation))
        lcm = k_dir * symmetry // math.gcd(k_dir, symmetry)
        step = TWO_PI / lcm
        if step >= period - 1e-12:
            step = None

    def done(st):
        return len(st) <= 1

    start = ("any", None)
    seen = {("any", None)}
    q = deque([(start, 0)])
    while q:
        (state, last), d = q.popleft()
        if state != "any" and done(state):
            return d
        if d >= max_depth:
            continue
        for normal, side in actions:
            if alternate and last is not None and side == last:
                continue
            if state == "any":
                img = frozenset(_key(t, period) for t in stable_flush_orientations(part, normal))
            else:
                outs = [push(t, normal) for t in state]
                if any(o is None for o in outs):
                    continue
                img = frozenset(_key(o, period) for o in outs)
            # re-expand representatives: the set of actual orientations is the classes' members
            name = (_canonical(frozenset(img), period, step), side if alternate else None)
            if name not in seen:
                seen.add(name)
                q.append(((frozenset(img), side if alternate else None), d + 1))
    return None
