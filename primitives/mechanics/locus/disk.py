"""The frictionless COR locus {COR}_f: every centre of rotation a pushed part may have.

A unit force ``f`` is applied at the contact point ``c`` (both in the part
frame, CM at the origin). The part is supported on a region ``S`` by an
unknown non-negative load distribution ``p`` whose centroid is the CM. A COR
``r`` with rotation sense ``s`` (+1 counter-clockwise) is possible when some
admissible ``p`` balances the push quasi-statically (Coulomb friction with the
table)::

    (f, c x f) * lam = integral p(w) (v(w), w x v(w)) dw,  lam > 0,
    v(w) = s perp(w - r) / |w - r|.

Moments about ``r`` give ``(c - r) x f = lam s integral p |w - r|``: the sense
is forced, ``s = sign((c - r) x f)``, and the whole locus lies on the CM's side
of the force line, with sense ``sign(c x f)``.

Disk support: closed form
-------------------------
For a disk of radius ``a`` write, in the frame of the force line ``L``,
``x = r . f`` (along ``L``), ``n`` the unit normal of ``L`` pointing from the CM
towards ``L``, ``d = c . n > 0`` the distance of ``L`` from the CM,
``y = r . n``, ``t = -y`` and ``rho = |r|``. Then ``r`` is in {COR}_f iff

* inside the disk (``rho <= a``; extreme supports: a COR point mass with
  saturated static friction plus the rim point ``-a r / rho``)::

      (x^2 + d^2) (a + rho) <= 2 a d (d - y)                         (I)

  which is the factored form of ``((a + rho) rho / (d - y) + y)^2 + x^2 <= a^2``
  (the two differ by the factor ``(a + rho)``, see ``tests/primitives/test_cor_locus_disk.py``);
* outside the disk (``rho >= a``; extreme supports: two antipodal rim points)::

      t >= d   and   t (x^2 + d^2) <= a^2 d                          (W)

  the region under the branch ``t >= d`` of a witch of Agnesi.

Along every ray from the CM each of (I) and (W) is a single cubic with exactly
one positive root (Descartes' rule of signs), so the locus is star-shaped about
the CM and its boundary is computed ray by ray without iteration failure. The
tip (farthest COR) is at ``t = a^2/d`` when ``d < a`` -- this is eq. 1,
``r_tip = a^2 / (alpha . c)`` -- and on the support circle (distance ``a``) when
``d >= a``, where eq. 1 no longer applies. The radius of curvature of the
boundary at the tip is ``d^3 / (2 a^2) = a^4 / (2 r_tip^3)``, half the
large-``r_tip`` limit of eq. 2 as printed (see :func:`primitives.mechanics.paper.tip_curvature`).

The closed form was checked against an independent LP over rim samples plus
a COR point mass and against random 2-/3-point and COR-mass supports replayed
through the balance equations (``tests/primitives/test_cor_locus_disk.py``).

Polygonal support regions are handled by :class:`primitives.mechanics.locus.polygon.PolygonLocus`,
which implements the same :class:`CORLocus` interface.

References
----------
M. A. Peshkin and A. C. Sanderson, "The Motion of a Pushed, Sliding Object,
Part 2: Contact Friction", CMU-RI-TR-86-7, 1986, section 2 (eqs. 1-2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from numpy.polynomial import polynomial as P
from shapely.geometry import Polygon

from ...errors import InputError
from ...geometry import Disk, check_point, cross, perp
from ..kernels import compiled as _kernels
from ..support import SupportCertificate
from .base import CORLocus, LocusExtreme, _apply
from .certificate import support_for_lp

__all__ = ["DiskLocus", "disk_locus_margin", "radial_distance", "radial_distance_reference"]

_EPS = np.finfo(float).eps


# ----------------------------------------------------------------- results


# ----------------------------------------------------------------- interface


# ----------------------------------------------------------------- disk closed form
def disk_locus_margin(x, y, d, a):
    """Signed membership margin of the disk closed form in the force-line frame.

    ``<= 0`` exactly on the locus; continuous. ``x, y`` are arrays (``y`` towards
    the force line), ``d > 0`` the force line's distance from the CM, ``a`` the radius.
    """
    rho = np.hypot(x, y)
    x2d2 = x * x + d * d
    g_in = x2d2 * (a + rho) - 2.0 * a * d * (d - y)
    m_in = np.maximum(g_in, a * a * (rho - a))
    t = -y
    m_out = np.maximum(np.maximum(a * a * (a - rho), a * a * (d - t)), t * x2d2 - a * a * d)
    return np.minimum(m_in, m_out)


def _newton_desc(fun, x0, maxit=80):
    """Vectorised Newton iteration for convex increasing functions started right of the root.

    From an upper bound the iterates decrease monotonically to the root (convexity), so
    the loop stops when every step is below 4 ulp.
    """
    x = np.array(x0, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        for _ in range(maxit):
            h, dh = fun(x)
            step = h / dh
            step[~np.isfinite(step)] = 0.0
            x -= step
            if (np.abs(step) <= 4 * _EPS * np.abs(x) + 1e-300).all():
                break
    return x


def radial_distance(S, d, a):
    """Boundary distance of the disk locus along rays with ``S = u . n`` (vectorised; ``d`` may be an array).

    See :func:`radial_distance_reference` (the definition); this runs the compiled
    elementwise loop of :mod:`primitives.mechanics._kernels` when it is built (equal to a
    few ulp: each element's Newton iteration stops on its own step).
    """
    if _kernels is None:
        return radial_distance_reference(S, d, a)
    S = np.asarray(S, dtype=float)
    S_, d_ = np.broadcast_arrays(S, np.asarray(d, dtype=float))
    out = np.empty(S_.shape)
    _kernels.radial_distance(np.ascontiguousarray(S_).reshape(-1), np.ascontiguousarray(d_).reshape(-1),
                             float(a), out.reshape(-1))
    return out


def radial_distance_reference(S, d, a):
    """Boundary distance of the disk locus along rays with ``S = u . n`` (numpy reference).

    Inner curve: the positive root of ``C^2 R^3 + a C^2 R^2 + (d^2 + 2 S a d) R - a d^2``
    (``C^2 = 1 - S^2``) when it is below ``a``; otherwise the root of the witch cubic
    ``|S| C^2 R^3 + |S| d^2 R - a^2 d`` when ``t >= d`` holds on the circle, else ``a``.
    Each cubic has exactly one positive root and is convex for ``R > 0``, so Newton's
    method started from an upper bound converges monotonically.
    """
    S = np.clip(np.asarray(S, dtype=float), -1.0, 1.0)
    d = np.broadcast_to(np.asarray(d, dtype=float), S.shape)
    C2 = np.maximum(1.0 - S * S, 0.0)
    k1 = d * d + 2.0 * S * a * d
    h_a = 2.0 * C2 * a ** 3 + k1 * a - a * d * d
    inner = h_a > 0
    R = np.full(S.shape, float(a))
    if np.any(inner):
        c2, kk, dd = C2[inner], k1[inner], d[inner]
        with np.errstate(divide="ignore", invalid="ignore"):
            ub = np.where(kk > 0, a * dd * dd / np.where(kk > 0, kk, 1.0), a)
        x0 = np.minimum(a, ub)

        def fin(r):
            return (c2 * r ** 3 + a * c2 * r * r + kk * r - a * dd * dd,
                    3 * c2 * r * r + 2 * a * c2 * r + kk)
        R[inner] = _newton_desc(fin, x0)
    witch = (~inner) & (-S * a >= d) & (d > 0)
    if np.any(witch):
        ss, c2, dd = -S[witch], C2[witch], d[witch]
        h_at_a = ss * c2 * a ** 3 + ss * dd * dd * a - a * a * dd
        ok = h_at_a <= 0
        ub1 = a * a / (dd * ss)
        with np.errstate(divide="ignore", invalid="ignore"):
            ub2 = np.where(c2 > 0, np.cbrt(a * a * dd / np.where(c2 > 0, ss * c2, 1.0)), np.inf)
        x0 = np.minimum(ub1, ub2)

        def fw(r):
            return ss * c2 * r ** 3 + ss * dd * dd * r - a * a * dd, 3 * ss * c2 * r * r + ss * dd * dd
        rw = _newton_desc(fw, x0)
        R[witch] = np.where(ok, np.maximum(rw, a), a)
    return R


@dataclass(frozen=True)
class _DiskFrame:
    f: np.ndarray   # unit force direction (local +x)
    n: np.ndarray   # unit normal of the force line, from the CM towards it (local +y)
    d: float        # distance of the force line from the CM
    a: float        # disk radius


class DiskLocus(CORLocus):
    """Exact {COR}_f for a disk support region of radius ``a`` (closed form, see module docstring).

    Parameters
    ----------
    contact : (2,) array_like
        Contact point ``c`` (not the CM).
    force_dir : (2,) array_like
        Force direction (normalised; must be non-zero).
    support : Disk

    Examples
    --------
    >>> loc = DiskLocus((0.0, -0.5), (1.0, 0.0), Disk(1.0))   # force line y = -0.5
    >>> (np.round(loc.tip, 12) + 0.0).tolist()                # a^2/d = 2 above the CM (eq. 1)
    [0.0, 2.0]
    >>> loc.sense                                             # c x f = 0.5 > 0: counter-clockwise
    1
    >>> loc.contains([[0.0, 1.9], [0.0, 2.1]]).tolist()
    [True, False]

    References
    ----------
    Peshkin & Sanderson, Part 2, section 2, eqs. 1-2; ``cor-locus-notes.md``.
    """

    def __init__(self, contact, force_dir, support: Disk = Disk(1.0)):
        c = check_point(contact, "contact")
        f = check_point(force_dir, "force_dir")
        nf = float(np.hypot(*f))
        if nf == 0.0:
            raise InputError("force_dir", "must be non-zero")
        f = f / nf
        if not isinstance(support, Disk):
            raise InputError("support", "DiskLocus needs a Disk; use cor_locus() for polygons")
        a = float(support.radius)
        if float(np.hypot(*c)) <= 1e-15 * a:
            raise InputError("contact", "the contact point must not be at the centre of mass")
        m = float(cross(f, c))  # perp(f) . c
        s = 0 if m == 0 else (1 if m > 0 else -1)
        n = perp(f) * (s if s != 0 else 1)
        d = abs(m)
        if d <= 1e-13 * max(a, float(np.hypot(*c))):
            d = 0.0
        object.__setattr__(self, "contact", c)
        object.__setattr__(self, "force_dir", f)
        object.__setattr__(self, "support", support)
        object.__setattr__(self, "_fr", _DiskFrame(f, n, d, a))

    def __setattr__(self, name, value):
        raise AttributeError("DiskLocus is immutable")

    def __repr__(self):
        return (f"DiskLocus(contact={self.contact.tolist()}, force_dir={self.force_dir.tolist()}, "
                f"support=Disk({self._fr.a}))")

    def __eq__(self, other):
        return (isinstance(other, DiskLocus) and np.array_equal(self.contact, other.contact)
                and np.array_equal(self.force_dir, other.force_dir) and self.support == other.support)

    def __hash__(self):
        return hash((tuple(self.contact), tuple(self.force_dir), self.support))

    # ------------------------------------------------------------ basics
    @property
    def d(self) -> float:
        """Distance from the CM to the force line."""
        return self._fr.d

    @property
    def radius(self) -> float:
        return self._fr.a

    @property
    def unbounded(self) -> bool:
        """True when the force line passes through the CM: pure translation (COR at infinity)."""
        return self._fr.d == 0.0

    @property
    def sense(self) -> int:
        """Rotation sense of every COR of the locus, ``sign(c x f)`` (0 if the force line hits the CM)."""
        if self.unbounded:
            return 0
        m = float(cross(self.contact, self.force_dir))
        return 1 if m > 0 else -1

    @property
    def axis(self) -> np.ndarray:
        """Unit vector from the CM towards the tip (``-n``, normal to the force line)."""
        return -self._fr.n

    def to_local(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Force-line frame coordinates ``(x, y)`` of (n, 2) points."""
        p = np.asarray(points, dtype=float)
        return p @ self._fr.f, p @ self._fr.n

    @cached_property
    def tip(self) -> np.ndarray:
        """Farthest COR from the CM: ``a^2/d`` along the axis for ``d < a`` (eq. 1), ``a`` for ``d >= a``."""
        fr = self._fr
        if self.unbounded:
            return np.array([math.inf, math.inf])
        dist = fr.a * fr.a / fr.d if fr.d < fr.a else fr.a
        return -dist * fr.n

    @property
    def tip_distance(self) -> float:
        fr = self._fr
        if self.unbounded:
            return math.inf
        return fr.a * fr.a / fr.d if fr.d < fr.a else fr.a

    @property
    def tip_curvature_radius(self) -> float:
        """Radius of curvature of the boundary at the tip: ``d^3/(2 a^2)`` for ``d < a`` (witch), ``a`` beyond."""
        fr = self._fr
        if self.unbounded:
            return math.inf
        return fr.d ** 3 / (2 * fr.a ** 2) if fr.d < fr.a else fr.a

    # ------------------------------------------------------------ membership
    def margin(self, points) -> np.ndarray:
        """Continuous signed margin (``<= 0`` inside) of (n, 2) points."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        x, y = self.to_local(p)
        fr = self._fr
        if self.unbounded:
            # degenerate locus: the axis through the CM normal to the force line
            return np.abs(x) - 0.0
        return disk_locus_margin(x, y, fr.d, fr.a)

    def contains(self, points):
        """Exact membership (vectorised over (n, 2); a (2,) point gives a bool).

        For a force line through the CM (``unbounded``) the finite part of the
        locus degenerates to the line through the CM normal to the force.
        """
        arr = np.asarray(points, dtype=float)
        single = arr.ndim == 1
        p = arr.reshape(-1, 2)
        fr = self._fr
        x = p @ fr.f
        y = p @ fr.n
        if self.unbounded:
            res = np.abs(x) <= 1e-12 * fr.a
        else:
            d, a = fr.d, fr.a
            xx = x * x
            rho2 = xx + y * y
            x2d2 = xx + d * d
            inside_disk = rho2 <= a * a
            inner = inside_disk & (x2d2 * (a + np.sqrt(rho2)) <= (2.0 * a * d) * (d - y))
            outer = ~inside_disk & (y <= -d) & (y * x2d2 >= -(a * a * d))
            res = inner | outer
        return bool(res[0]) if single else res

    # ------------------------------------------------------------ boundary
    def radial(self, directions) -> np.ndarray:
        """Boundary distance ``R(u)`` from the CM along unit (n, 2) directions ``u`` (star-shaped locus).

        Inner curve: root of ``C^2 R^3 + a C^2 R^2 + (d^2 + 2 S a d) R - a d^2`` (``S = u . n``,
        ``C^2 = 1 - S^2``) when it is below ``a``; otherwise the witch root of
        ``|S| C^2 R^3 + |S| d^2 R - a^2 d`` when ``t >= d`` holds on the circle, else ``a``.
        """
        u = np.asarray(directions, dtype=float).reshape(-1, 2)
        fr = self._fr
        if self.unbounded:
            return np.where(np.abs(u @ fr.f) <= 1e-15, math.inf, 0.0)
        return radial_distance(u @ fr.n, fr.d, fr.a)

    def _polar(self, angles) -> np.ndarray:
        ang = np.asarray(angles, dtype=float)
        u = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
        return u * self.radial(u)[:, None]

    def boundary(self, n: int = 256) -> np.ndarray:
        """``n`` boundary points, counter-clockwise, spaced roughly evenly by arc length.

        Every point is on the exact boundary (to rounding); the chord polygon
        lies inside the locus where the boundary is convex and outside where
        it is concave.
        """
        n = int(n)
        if n < 3:
            raise InputError("n", f"need at least 3 boundary points, got {n}")
        if self.unbounded:
            fr = self._fr
            L = 1e3 * fr.a
            s = np.linspace(-L, L, n)
            w = 1e-9 * fr.a
            half = n // 2
            pts = np.concatenate([np.outer(s[:half], fr.n) + w * fr.f, np.outer(s[half:][::-1], fr.n) - w * fr.f])
            return pts
        return _disk_boundary(self._fr.f[0], self._fr.f[1], self._fr.n[0], self._fr.n[1],
                              self._fr.d, self._fr.a, n).copy()

    @cached_property
    def polygon(self) -> Polygon:
        return Polygon(self.boundary(256))

    # ------------------------------------------------------------ lines
    def line_intervals(self, point, direction) -> list[tuple[float, float]]:
        """Exact parameter intervals where ``point + t direction`` lies in the locus.

        Breakpoints are the real roots of the boundary polynomials restricted
        to the line (circle: degree 2; ``t = d``: 1; witch: 3; inner curve
        squared: 6), classified by exact membership between them and polished
        with Brent's method on the continuous margin (relative error ~1e-15).
        """
        p0 = check_point(point, "point")
        u = check_point(direction, "direction")
        if not np.any(u):
            raise InputError("direction", "must be non-zero")
        fr = self._fr
        if self.unbounded:
            ux = float(u @ fr.f)
            x0 = float(p0 @ fr.f)
            if ux == 0.0:
                return [(-math.inf, math.inf)] if abs(x0) <= 1e-12 * fr.a else []
            t = -x0 / ux
            return [(t, t)]
        return list(_disk_line_intervals(float(p0 @ fr.f), float(p0 @ fr.n), float(u @ fr.f), float(u @ fr.n),
                                         fr.d, fr.a))

    # ------------------------------------------------------------ optimisation
    def maximize(self, fn_or_weights, n: int = 512) -> LocusExtreme:
        """Maximum of ``w . r`` (weights) or of a vectorised ``fn`` over the locus, and its argmax.

        The maximum of a linear (or any boundary-attained) function is on the
        boundary: ``n`` boundary samples locate it, Brent's method on the polar
        angle refines it (to ~1e-12 in angle, i.e. value error ~1e-20 at a smooth
        maximum; at a corner the sample bracket contains the corner).
        """
        if self.unbounded:
            w = None if callable(fn_or_weights) else check_point(fn_or_weights, "weights")
            if w is not None:
                if abs(float(w @ self._fr.n)) > 0:
                    return LocusExtreme(math.inf, np.array([math.inf, math.inf]))
                return LocusExtreme(0.0, np.zeros(2))
            return LocusExtreme(math.inf, np.array([math.inf, math.inf]))
        ang = np.linspace(0.0, 2 * math.pi, int(n), endpoint=False)
        pts = self._polar(ang)
        vals = _apply(fn_or_weights, pts)
        i = int(np.argmax(vals))
        h = 2 * math.pi / n

        def neg(th):
            p = self._polar(np.array([th]))
            return -float(_apply(fn_or_weights, p)[0])

        from scipy.optimize import minimize_scalar  # imported when needed: it is slow to import

        res = minimize_scalar(neg, bounds=(ang[i] - h, ang[i] + h), method="bounded",
                              options={"xatol": 1e-13})
        best_v, best_p = float(vals[i]), pts[i].copy()
        if -res.fun > best_v:
            best_v, best_p = -float(res.fun), self._polar(np.array([res.x]))[0]
        # the tip is a frequent maximiser: check it exactly
        tv = float(_apply(fn_or_weights, self.tip[None, :])[0])
        if tv > best_v:
            best_v, best_p = tv, self.tip.copy()
        return LocusExtreme(best_v, best_p)

    # ------------------------------------------------------------ certificates
    def support_for(self, r) -> SupportCertificate:
        """A support distribution making ``r`` the COR.

        Uses :func:`~primitives.mechanics.locus.certificate.support_for_lp`.

        Raises
        ------
        InputError
            If ``r`` is not in the locus (or too close to its boundary to certify).
        """
        r = check_point(r, "r")
        if not self.contains(r):
            raise InputError("r", f"{r.tolist()} is not in the COR locus")
        return support_for_lp(self, r)


@lru_cache(maxsize=4096)
def _disk_boundary(fx, fy, nx, ny, d, a, n):
    loc_f = np.array([fx, fy])
    loc_n = np.array([nx, ny])
    tmp = DiskLocus.__new__(DiskLocus)
    object.__setattr__(tmp, "_fr", _DiskFrame(loc_f, loc_n, d, a))
    # dense polar sample, then equal arc-length resampling in the angle
    m = max(4 * n, 512)
    phi_tip = math.atan2(-ny, -nx)
    ang = phi_tip + np.linspace(-math.pi, math.pi, m + 1)
    pts = tmp._polar(ang)
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    # blend arc length with angle so that near-CM parts keep some resolution
    s = s / s[-1] + (ang - ang[0]) / (2 * math.pi) * 0.25
    s = s / s[-1]
    target = np.linspace(0.0, 1.0, n, endpoint=False)
    ang_t = np.interp(target, s, ang)
    out = tmp._polar(ang_t)
    out.setflags(write=False)
    return out


@lru_cache(maxsize=8192)
def _disk_line_intervals(x0, y0, ux, uy, d, a):
    X = np.array([x0, ux])
    Y = np.array([y0, uy])
    X2 = P.polymul(X, X)
    Q = P.polyadd(X2, P.polymul(Y, Y))
    X2d2 = P.polyadd(X2, [d * d])
    polys = [
        P.polysub(Q, [a * a]),                                    # circle
        P.polyadd(Y, [d]),                                        # t = d
        P.polysub(P.polymul(-Y, X2d2), [a * a * d]),              # witch
    ]
    K = P.polysub(P.polymul([2 * a * d], P.polysub([d], Y)), P.polymul([a], X2d2))
    polys.append(P.polysub(P.polymul(P.polymul(X2d2, X2d2), Q), P.polymul(K, K)))  # inner curve, squared
    scale = max(a, math.hypot(x0, y0), a * a / d) / max(math.hypot(ux, uy), 1e-300)
    cands = []
    for c in polys:
        c = np.trim_zeros(np.asarray(c, dtype=float), "b")
        if len(c) < 2 or not np.any(c[1:]):
            continue
        rts = P.polyroots(c)
        re = rts.real[np.abs(rts.imag) <= 1e-6 * (np.abs(rts.real) + scale)]
        cands.extend(re.tolist())
    if not cands:
        return ()
    cands = np.unique(np.asarray(cands))
    span = max(scale, float(np.max(np.abs(cands))))
    edges = np.concatenate([[cands[0] - span], cands, [cands[-1] + span]])
    mids = 0.5 * (edges[:-1] + edges[1:])

    def marg(t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return disk_locus_margin(x0 + t * ux, y0 + t * uy, d, a)

    inside = marg(mids) <= 0
    cand_inside = marg(cands) <= 0
    out = []
    i = 0
    ncell = len(mids)
    while i < ncell:
        if not inside[i]:
            # isolated touching point (tangency) at a candidate between two outside cells
            if i < len(cands) and i + 1 < ncell and not inside[i + 1] and cand_inside[i]:
                t = float(cands[i])
                out.append((t, t))
            i += 1
            continue
        j = i
        while j + 1 < ncell and inside[j + 1]:
            j += 1
        # cell i..j inside; boundaries at cands[i-1] (between mids[i-1], mids[i]) and cands[j]
        from scipy.optimize import brentq

        f = lambda t: float(marg(t)[0])  # noqa: E731
        t0 = brentq(f, mids[i - 1], mids[i], xtol=1e-15 * span, rtol=4 * _EPS) if i > 0 else -math.inf
        t1 = brentq(f, mids[j], mids[j + 1], xtol=1e-15 * span, rtol=4 * _EPS) if j + 1 < ncell else math.inf
        out.append((t0, t1))
        i = j + 1
    return tuple(out)


# ----------------------------------------------------------------- factory
