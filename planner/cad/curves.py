"""Outline pieces (segments, elliptic arcs, Bézier curves), their conservative flattening and exact area integrals.

A closed outline read from a DXF or SVG file is a chain of *pieces*. Each
piece is flattened to chords, and each curved chord comes with a convex
*container*: a polygon that contains both the piece of curve over that chord
and the chord itself.

* Arcs (circular or elliptic, ``c + u cos θ + v sin θ``): the triangle of
  the chord and the two end tangents, whose apex is
  ``c + (u cos m + v sin m)/cos h`` (``m`` the mid parameter, ``h`` half the
  sweep, ``h ≤ π/4``). It is the affine image of the tangent triangle of a
  unit-circle arc, which contains that arc.
* Bézier curves (SVG quadratic and cubic, the spans of a DXF spline): the
  convex hull of the control points (the convex hull property), after
  de Casteljau subdivision until every control point lies within half the
  tolerance of the chord.

From the chord polygon ``P`` and the union ``C`` of the containers of one
closed outline ``S``::

    inner = P \\ C  ⊆  S  ⊆  P ∪ C = outer

Proof: ``∂S − ∂P`` is the sum of the closed cycles "piece, then its chord
backwards"; a point of ``S \\ P`` (or ``P \\ S``) has winding number 1 (or
−1) about that sum, so it lies inside one of the cycles, and each cycle lies
in its convex container. Every point of ``∂outer`` and ``∂inner`` lies
within the chord tolerance of ``∂S`` and vice versa:

* arcs: the apex is ``|u cos m + v sin m|·(1/cos h − 1) ≤ σ·(1/cos h − 1)``
  from the curve (σ the larger singular value of ``[u v]``), and the
  sub-arcs are chosen so that this is at most the tolerance; the chord's
  sagitta ``σ(1 − cos h)`` is smaller;
* Bézier pieces: the hull lies within tol/2 of the chord and the chord
  within tol/2 of the curve.

Convex arcs of the outline thus become *tangent* polygons in ``outer``
(every facet touches the curve) and chords in ``inner``; concave arcs the
other way round.

Area and first moments come from Green's theorem,
``A = ½∮(x dy − y dx)``, ``∫∫x dA = ½∮x² dy``, ``∫∫y dA = −½∮y² dx``,
integrated on each piece with 16-point Gauss–Legendre quadrature: exact
(to rounding) for segments and for Bézier pieces up to degree 10, and for
arcs, split into sub-arcs of at most 90°, the quadrature error of a
trigonometric polynomial of degree 3 is far below rounding.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Segment", "EllipticArc", "Bezier", "Loop", "bulge_arc", "flatness_steps"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_GL_X = 0.5 * (_GL_X + 1.0)   # nodes on [0, 1]
_GL_W = 0.5 * _GL_W


def _affine(A, b, p):
    return np.asarray(p, dtype=float) @ np.asarray(A, dtype=float).T + np.asarray(b, dtype=float)


def _moments(x, y, dx, dy, w):
    """(A, Mx, My) contributions of one parametrised piece from quadrature samples."""
    return (0.5 * float(np.sum(w * (x * dy - y * dx))), 0.5 * float(np.sum(w * x * x * dy)),
            -0.5 * float(np.sum(w * y * y * dx)))


@dataclass(frozen=True)
class Segment:
    """A straight segment from ``p0`` to ``p1``."""

    p0: tuple[float, float]
    p1: tuple[float, float]

    @property
    def start(self):
        return np.asarray(self.p0, dtype=float)

    @property
    def end(self):
        return np.asarray(self.p1, dtype=float)

    curved = False

    def transformed(self, A, b) -> Segment:
        return Segment(tuple(_affine(A, b, self.p0)), tuple(_affine(A, b, self.p1)))

    def reversed(self) -> Segment:
        return Segment(self.p1, self.p0)

    def flatten(self, tol: float):
        """``(points after the start, containers)``: the end point, no container."""
        return [self.end], []

    def moments(self):
        (x0, y0), (x1, y1) = self.p0, self.p1
        # exact: A = ½(x0 y1 − x1 y0); Mx = ½∫x² dy; My = −½∫y² dx along the segment
        a = 0.5 * (x0 * y1 - x1 * y0)
        mx = 0.5 * (y1 - y0) * (x0 * x0 + x0 * x1 + x1 * x1) / 3.0
        my = -0.5 * (x1 - x0) * (y0 * y0 + y0 * y1 + y1 * y1) / 3.0
        return a, mx, my

    def extent(self):
        return np.array([self.p0, self.p1], dtype=float)


@dataclass(frozen=True)
class EllipticArc:
    """``c + u cos θ + v sin θ`` for θ from ``t0`` to ``t1`` (either sense; a circle has ``u ⊥ v``, ``|u| = |v|``)."""

    c: tuple[float, float]
    u: tuple[float, float]
    v: tuple[float, float]
    t0: float
    t1: float

    curved = True

    def point(self, t):
        t = np.asarray(t, dtype=float)
        c, u, v = (np.asarray(a, dtype=float) for a in (self.c, self.u, self.v))
        return c + np.multiply.outer(np.cos(t), u) + np.multiply.outer(np.sin(t), v)

    @property
    def start(self):
        return self.point(self.t0)

    @property
    def end(self):
        return self.point(self.t1)

    def transformed(self, A, b) -> EllipticArc:
        A = np.asarray(A, dtype=float)
        return EllipticArc(tuple(_affine(A, b, self.c)), tuple(A @ np.asarray(self.u)), tuple(A @ np.asarray(self.v)),
                           self.t0, self.t1)

    def reversed(self) -> EllipticArc:
        return EllipticArc(self.c, self.u, self.v, self.t1, self.t0)

    def sigma(self) -> float:
        """Largest singular value of ``[u v]`` (the largest radius)."""
        return float(np.linalg.svd(np.column_stack([self.u, self.v]), compute_uv=False)[0])

    def steps(self, tol: float) -> int:
        """Sub-arcs so that each tangent-triangle apex lies within ``tol`` of the curve (and h ≤ π/4)."""
        sweep = abs(self.t1 - self.t0)
        s = self.sigma()
        h = math.pi / 4
        if s > 0:
            h = min(h, math.acos(1.0 / (1.0 + tol / s)))
        return max(1, math.ceil(sweep / (2 * h) * (1 + 1e-12)))

    def flatten(self, tol: float):
        n = self.steps(tol)
        ts = np.linspace(self.t0, self.t1, n + 1)
        pts = self.point(ts)
        h = 0.5 * abs(self.t1 - self.t0) / n
        c, u, v = (np.asarray(a, dtype=float) for a in (self.c, self.u, self.v))
        conts = []
        for a, b, pa, pb in zip(ts[:-1], ts[1:], pts[:-1], pts[1:]):
            m = 0.5 * (a + b)
            apex = c + (u * math.cos(m) + v * math.sin(m)) / math.cos(h)
            conts.append(np.array([pa, apex, pb]))
        return list(pts[1:]), conts

    def moments(self):
        c, u, v = (np.asarray(a, dtype=float) for a in (self.c, self.u, self.v))
        sweep = self.t1 - self.t0
        n = max(1, math.ceil(abs(sweep) / (math.pi / 2)))
        out = np.zeros(3)
        for k in range(n):
            a = self.t0 + sweep * k / n
            dt = sweep / n
            t = a + dt * _GL_X
            ct, st = np.cos(t), np.sin(t)
            x = c[0] + u[0] * ct + v[0] * st
            y = c[1] + u[1] * ct + v[1] * st
            dx = (-u[0] * st + v[0] * ct) * dt
            dy = (-u[1] * st + v[1] * ct) * dt
            out += _moments(x, y, dx, dy, _GL_W)
        return tuple(float(z) for z in out)

    def extent(self):
        n = max(8, math.ceil(abs(self.t1 - self.t0) / 0.05))
        return self.point(np.linspace(self.t0, self.t1, n + 1))


def bulge_arc(p0, p1, bulge: float):
    """The DXF polyline arc from ``p0`` to ``p1`` with ``bulge = tan(θ/4)`` (θ the signed included angle,
    counter-clockwise positive), as an :class:`EllipticArc`; a :class:`Segment` for bulge 0.

    Examples
    --------
    >>> a = bulge_arc((1, 0), (-1, 0), 1.0)    # a counter-clockwise half circle through (0, 1)
    >>> [round(float(z), 12) + 0.0 for z in a.point(0.5 * (a.t0 + a.t1))]
    [0.0, 1.0]
    """
    p0 = np.asarray(p0, dtype=float)
    p1 = np.asarray(p1, dtype=float)
    if bulge == 0.0:
        return Segment(tuple(p0), tuple(p1))
    d = p1 - p0
    L = float(np.hypot(*d))
    if L == 0.0:
        return None
    theta = 4.0 * math.atan(bulge)
    nrm = np.array([-d[1], d[0]]) / L                 # left normal of the chord
    center = 0.5 * (p0 + p1) + nrm * (0.5 * L) * (1.0 - bulge * bulge) / (2.0 * bulge)
    r = float(np.hypot(*(p0 - center)))
    a0 = math.atan2(p0[1] - center[1], p0[0] - center[0])
    return EllipticArc(tuple(center), (r, 0.0), (0.0, r), a0, a0 + theta)


def _casteljau(ctrl: np.ndarray, t: float = 0.5):
    left, right = [ctrl[0]], [ctrl[-1]]
    pts = ctrl
    while len(pts) > 1:
        pts = (1 - t) * pts[:-1] + t * pts[1:]
        left.append(pts[0])
        right.append(pts[-1])
    return np.array(left), np.array(right[::-1])


def _dist_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    L2 = float(d @ d)
    if L2 == 0.0:
        return np.hypot(*(p - a).T)
    s = np.clip(((p - a) @ d) / L2, 0.0, 1.0)
    q = a + np.multiply.outer(s, d)
    return np.hypot(*(p - q).T)


def flatness_steps(ctrl, tol: float, max_depth: int = 30):
    """De Casteljau halving of a Bézier curve until every control point of each piece lies within
    ``tol/2`` of its chord: the list of ``(t0, t1, control points)``."""
    out = []
    stack = [(0.0, 1.0, np.asarray(ctrl, dtype=float), 0)]
    while stack:
        a, b, c, depth = stack.pop()
        if depth >= max_depth or float(np.max(_dist_to_segment(c, c[0], c[-1]))) <= 0.5 * tol:
            out.append((a, b, c))
            continue
        left, right = _casteljau(c)
        m = 0.5 * (a + b)
        stack.append((m, b, right, depth + 1))
        stack.append((a, m, left, depth + 1))
    return out


@dataclass(frozen=True)
class Bezier:
    """A Bézier curve of any degree by its control points."""

    ctrl: tuple[tuple[float, float], ...]

    curved = True

    @property
    def start(self):
        return np.asarray(self.ctrl[0], dtype=float)

    @property
    def end(self):
        return np.asarray(self.ctrl[-1], dtype=float)

    def transformed(self, A, b) -> Bezier:
        return Bezier(tuple(tuple(p) for p in _affine(A, b, self.ctrl)))

    def reversed(self) -> Bezier:
        return Bezier(tuple(self.ctrl[::-1]))

    def point(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        c = np.asarray(self.ctrl, dtype=float)
        n = len(c) - 1
        k = np.arange(n + 1)
        binom = np.array([math.comb(n, i) for i in k], dtype=float)
        B = binom * np.power.outer(t, k) * np.power.outer(1 - t, n - k)
        return B @ c

    def _deriv(self, t):
        c = np.asarray(self.ctrl, dtype=float)
        n = len(c) - 1
        if n == 0:
            return np.zeros((len(np.atleast_1d(t)), 2))
        return n * Bezier(tuple(map(tuple, c[1:] - c[:-1]))).point(t)

    def flatten(self, tol: float):
        pieces = flatness_steps(self.ctrl, tol)
        pts = [p[2][-1] for p in pieces]
        conts = [p[2] for p in pieces if len(p[2]) > 2]
        return pts, conts

    def moments(self):
        # x² y' has degree 3n − 1: the 16-point rule is exact for n ≤ 10
        p = self.point(_GL_X)
        d = self._deriv(_GL_X)
        return _moments(p[:, 0], p[:, 1], d[:, 0], d[:, 1], _GL_W)

    def extent(self):
        return self.point(np.linspace(0.0, 1.0, 65))


Piece = Segment | EllipticArc | Bezier


@dataclass(frozen=True)
class Loop:
    """A closed chain of pieces (each starts where the previous ends), with where it came from."""

    pieces: tuple
    origin: str = ""

    def transformed(self, A, b) -> Loop:
        return Loop(tuple(p.transformed(A, b) for p in self.pieces), self.origin)

    @property
    def n_curved(self) -> int:
        return sum(1 for p in self.pieces if p.curved)

    def moments(self):
        """Signed ``(A, ∫∫x dA, ∫∫y dA)`` (positive for a counter-clockwise loop)."""
        tot = np.zeros(3)
        for p in self.pieces:
            tot += p.moments()
        return tuple(float(z) for z in tot)

    def flatten(self, tol: float):
        """``(chord vertices, containers)``: the chord polygon's vertices (not repeated at the end) and
        the convex containers of the curved pieces' chords."""
        pts = [self.pieces[0].start]
        conts = []
        for p in self.pieces:
            q, c = p.flatten(tol)
            pts.extend(q)
            conts.extend(c)
        pts = np.array(pts)
        # pieces meet to rounding (an arc's end computed from its angle): drop such repeated points
        eps = 1e-12 * (1.0 + float(np.max(np.abs(pts))))
        keep = np.ones(len(pts), dtype=bool)
        keep[1:] = np.hypot(*(pts[1:] - pts[:-1]).T) > eps
        pts = pts[keep]
        if len(pts) > 1 and float(np.hypot(*(pts[-1] - pts[0]))) <= eps:
            pts = pts[:-1]
        return pts, conts

    def extent(self):
        return np.vstack([p.extent() for p in self.pieces])
