"""The COR sketch with contact friction for a polygonal support region (section 3).

Same frame and consistency rule as :mod:`primitives.mechanics.sketch` (read its
module docstring): the CM is the origin, the pusher moves along +x, the pushed
edge makes the angle ``alpha`` with +x, ``phi0 = alpha - pi/2`` is the
frictionless force direction and ``nu = atan(mu)`` (eq. 3). A COR ``r`` is
possible iff its kinematic sense ``s`` (the sign of ``omega`` fixed by the
pusher's normal velocity) equals the rotation sense of {COR}_f for some
admissible force ``f`` at ``c``, where ``f`` ranges over

* the whole cone ``[phi0 - nu_max, phi0 + nu_max]`` when ``r`` is on the
  sticking line ``x = c_x`` (stick);
* the cone edge ``phi0 - nu``, ``nu`` in ``[nu_min, nu_max]``, when ``r``
  slips up, and ``phi0 + nu`` when it slips down.

Here the support distributions live on a polygon ``S`` (the part's
footprint) instead of a disk. For a fixed ``r`` the set of force directions
making ``r`` a COR of sense ``s`` is an angular interval, two linear-fractional
LPs (:func:`primitives.mechanics.locus.force_interval.force_interval_lp`); ``r`` is in the sketch iff
that interval meets the admissible arc of ``r``'s mode. The signed depth of
the best admissible force inside the interval (:meth:`PolygonCORSketch.margin`)
is the membership test.

Because every distribution on ``S`` is a distribution on the disk of radius
``a = circumradius(S)`` about the CM, the polygon sketch is contained in the
disk sketch (:class:`primitives.mechanics.sketch.disk.CORSketch`, built alongside as
:attr:`PolygonCORSketch.disk`), which serves both as the search guide and as
a hard cap: a reported maximum is never above the disk sketch's (padded)
maximum, and a minimum never below its minimum.

Method and error direction
--------------------------
The search below was the first method; it now lives in the tests as the
reference of the shipped path (``tests/oracles/polygon_sketch_reference.py``):

* Sticking endpoints: exact LP membership on the sticking line, scanned from
  the disk sketch's endpoint inward (12 points), the outermost
  transition bisected to ``tol * a`` and the reported end rounded **outward**
  to the outside end of the bracket; then pushed outward further while a 4x
  larger LP column pool still proves membership (the LP errs inward). A
  component narrower than the scan spacing could be missed.
* Slipping extremes of ``fn``: the disk sketch's slipping boundary samples are
  binned by polar angle; the best sample of each of the ``n_rays`` best bins
  defines a ray from the CM, along which the outermost LP-feasible point of the
  polygon sketch is found (scan + bisection, outward-rounded as above, plus the
  4x-pool check). The value is padded **outward** by the bisection bracket and by
  an angular-sampling estimate (half the largest drop from the best ray to
  its angular neighbours), then capped by the disk sketch's padded extreme.
  The sampling of rays is an estimate, not a proof: a narrow part of the
  polygon sketch between rays could be missed, so ``direction`` is
  ``UNKNOWN`` like the disk sketch's, with the cap making the result never
  worse than the disk bound.
* The shipped path (the fast one): the force intervals come from the five-row
  simplex of :mod:`primitives.lp.small` on the same pool (plus a fan around
  the previous support), warm-started from the previous solve (column
  generation if it fails; same inward error direction). Lines are searched
  by safeguarded Newton steps on the margin, whose derivative comes from the
  LP duals (a Newton root that lands outside is retried 0.9 of the way, then
  bisected; a steepening margin is treated as a square-root end, Newton on
  ``m^2``); the sticking ends and the best ray get the 4x-pool outward step
  as above, and are rounded at least ``tol * a`` beyond the last proven
  point. Slipping extremes: the ``min(n_rays, 3)`` best bins, then
  ``n_refine + 2`` steps of refinement in the polar angle by Brent's rule
  (parabolic steps where they shrink the bracket fast enough, golden-section
  steps otherwise: the best angle can sit at a kink), each ray guessed from
  its neighbour's polygon/disk radius ratio; the same outward padding (bracket, half the drop to the nearest rays on
  each side) and the same disk cap. A slipping mode is skipped when the disk
  sketch's padded extreme over that mode alone (computed as
  :meth:`primitives.mechanics.sketch.disk.CORSketch.extreme` computes its slipping
  candidates) is not above a proven value from the other parts, and its ray
  search stops once a proven value reaches that cap: the polygon's part of a
  mode lies inside the disk's part of the same mode (the mode is kinematic).
  The sticking ends depend on the friction interval only through
  ``nu_max``; sketches that share it (the quadrature's interval sketch and
  the sketch at its upper end) share one computation (module cache).
  ``tests/primitives/test_cor_sketch_polygon.py`` checks that the fast padded extremes
  reach every proven value of the reference search and that its sticking ends contain the
  reference's proven ends.
* :attr:`rotation_sense` and :attr:`translation_mode` are the disk sketch's:
  translation depends only on the force line through the CM (not on the
  support), and the disk's set of possible senses contains the polygon's
  (conservative: "either" may be reported where the polygon is "cw").

Cost: about 40-60 interval solves per sketch with its sticking ends and both linear
extremes on the fast path (200-700 membership LPs on the reference search); the measurements
and the comparison of the two paths are in ``docs/findings.md`` ("Polygon-support sketch: cost and tightness").

References
----------
M. A. Peshkin and A. C. Sanderson, "The Motion of a Pushed, Sliding Object,
Part 2: Contact Friction", CMU-RI-TR-86-7, 1986, sections 2-3 (eqs. 1-3),
figures 3-2 to 3-6.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from functools import cached_property

import numpy as np

from ...contract import ErrorDirection
from ...errors import InputError
from ...geometry import Disk, as_support, check_finite, check_mu, check_point, circumradius
from ...lp import highs
from ...lp.small import SmallLPFailure
from ...lp.small import interval as _small_interval
from ..locus.force_interval import DEFAULT_N_POOL, ForceInterval, _force_interval
from ..locus.membership import LPSettings
from ..locus.polygon import PolygonLocus
from ..support import _polygon_samples, inside_support
from .base import SketchExtreme
from .disk import CORSketch

__all__ = ["PolygonCORSketch"]

_TWO_PI = 2.0 * math.pi


class _Cache(dict):
    """A dict with ``cache_clear`` (so that cold benchmarks clear it like the modules' lru caches)."""

    def cache_clear(self):
        self.clear()


_STICK_CACHE = _Cache()
del _Cache  # only the instance is a module-level object with ``cache_clear``
"""Sticking ends shared by sketches that differ only in ``nu_min`` (see :attr:`PolygonCORSketch._stick_ends`)."""


def _wrap(x: float) -> float:
    return (x + math.pi) % _TWO_PI - math.pi


def _angular_drop(found, th: float, val: float, ang, v, nb: int) -> float:
    """Angular-sampling pad of a slipping extreme found on the ray at ``th``: half the largest drop to
    the nearest evaluated ray on either side (``found`` rows ``(value, ..., theta, ...)``, value first,
    angle fourth, the best first), never beyond the disk sketch's best boundary sample ``v`` (at polar
    angles ``ang``) in that angular window (``nb`` bins)."""
    drop = 0.0
    win = _TWO_PI / nb
    for side in (-1.0, 1.0):
        nbr = [(abs(_wrap(t[3] - th)), t[0]) for t in found[1:] if side * _wrap(t[3] - th) > 0]
        if nbr:
            dth, gv = min(nbr)
            if dth <= 3 * _TWO_PI / nb:
                drop = max(drop, 0.5 * (val - gv))
                win = max(win, dth)
    near = np.abs(np.vectorize(_wrap)(ang - th)) <= win
    vwin = float(np.max(v[near])) if np.any(near) else math.inf
    return min(drop, max(vwin - val, 0.0))


def _angle_step(found, h: float, prev_step: float):
    """The next polar-angle offset from the best ray ``found[0]`` (Brent's rule), or None to stop.

    ``found``: ``(value, ..., angle, ...)`` tuples, best first. A parabola through the best ray and
    its nearest evaluated neighbours where it is concave and shrinks the bracket fast enough, else a
    golden-section step into the larger side; a step of ``h`` outward where no neighbour brackets
    the best angle within ``2 h``. Returns ``(dx, new h)``.
    """
    th, fb = found[0][3], found[0][0]
    left = [(_wrap(t[3] - th), t[0]) for t in found[1:] if _wrap(t[3] - th) < 0]
    right = [(_wrap(t[3] - th), t[0]) for t in found[1:] if _wrap(t[3] - th) > 0]
    if not left or max(left)[0] < -2 * h:
        return -h, h
    if not right or min(right)[0] > 2 * h:
        return h, h
    (x0, f0), (x2, f2) = max(left), min(right)
    if max(-x0, x2) < 1e-7:
        return None
    dx = 0.381966 * (x2 if x2 > -x0 else x0)  # golden section into the larger side
    den = x0 * (fb - f2) - x2 * (fb - f0)
    if den < 0:
        xv = 0.5 * (x0 * x0 * (fb - f2) - x2 * x2 * (fb - f0)) / den
        if not (0.05 * x0 < xv < 0.05 * x2 or not (0.9 * x0 < xv < 0.9 * x2) or abs(xv) >= 0.5 * prev_step):
            dx = xv
    return dx, max(0.5 * min(-x0, x2), 1e-7)


class PolygonCORSketch:
    """The COR sketch of a push with contact friction on a polygonal support (immutable).

    Parameters
    ----------
    contact : (2,) array_like
        Contact point ``c`` relative to the CM (sketch frame, pusher along +x).
    edge_angle : float
        ``alpha`` in ``(0, pi)``.
    mu_c : float or (float, float)
        Pusher-part friction (``m`` means ``[0, m]``).
    support : shapely Polygon or (n, 2) array_like
        The support region, containing the CM (origin).
    n_rays : int
        Rays searched per slipping extreme (at most 3 are used: the best bins of the disk sketch).
    tol : float
        Bisection tolerance relative to the circumradius.
    n_pool : int
        LP column pool (:func:`primitives.mechanics.locus.force_interval.force_interval_lp`).
    n_refine : int
        Rounds of angular refinement around the best ray (``n_refine + 2`` single rays by
        Brent's rule).

    Raises
    ------
    InputError
        Bad contact, edge angle, friction or polygon (``support``: a disk is
        refused, use :class:`primitives.mechanics.sketch.disk.CORSketch`).

    Members used by the fence bound: :attr:`rotation_sense`,
    :attr:`translation_possible`, :attr:`stick`, :meth:`extreme`,
    :meth:`extreme_linear`; also :meth:`contains`, :meth:`margin`,
    :attr:`stick_intervals`, :attr:`modes`, :attr:`disk`.

    Example
    -------
    >>> import math
    >>> sk = PolygonCORSketch((-1.0, -0.5), math.pi / 2, 0.2, [(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)])
    >>> e = sk.extreme_linear((0.0, 1.0))
    >>> e.value <= sk.disk.extreme_linear((0.0, 1.0)).bound
    True
    """

    def __init__(self, contact, edge_angle, mu_c, support, n_rays: int = 10,
                 tol: float = 1e-6, n_pool: int = DEFAULT_N_POOL, n_refine: int = 6):
        c = check_point(contact, "contact")
        al = check_finite(edge_angle, "edge_angle")
        if not (0.0 < al < math.pi):
            raise InputError("edge_angle", f"must lie in (0, pi), got {al}")
        mu = check_mu(mu_c)
        if isinstance(support, Disk):
            raise InputError("support", "PolygonCORSketch needs a polygon; use CORSketch for a disk")
        poly = as_support(support, "support")
        a = circumradius(poly)
        st = object.__setattr__
        st(self, "disk", CORSketch(c, al, mu, Disk(a)))
        st(self, "contact", c)
        st(self, "edge_angle", al)
        st(self, "mu", mu)
        st(self, "nu", self.disk.nu)
        st(self, "support", poly)
        st(self, "alpha_hat", self.disk.alpha_hat)
        st(self, "n_hat", self.disk.n_hat)
        st(self, "phi0", self.disk.phi0)
        st(self, "n_rays", int(n_rays))
        st(self, "tol", float(tol))
        st(self, "n_pool", int(n_pool))
        st(self, "n_refine", int(n_refine))
        st(self, "n_rays_fast", max(1, min(int(n_rays), 3)))
        st(self, "n_refine_fast", max(0, int(n_refine) + 2))
        st(self, "_memo", {})
        st(self, "_ext_memo", {})
        st(self, "n_lp", 0)
        st(self, "_warm", {})
        st(self, "_disk_best", {})
        st(self, "_coords", np.asarray(poly.exterior.coords, dtype=float)[:-1].copy())

    def __setattr__(self, name, value):
        raise AttributeError("PolygonCORSketch is immutable")

    # ------------------------------------------------------------ basics
    @property
    def radius(self) -> float:
        """Circumradius ``a`` of the support about the CM (the disk sketch's radius)."""
        return self.disk.radius

    @property
    def scale(self) -> float:
        return self.disk.scale

    @property
    def friction_cone(self) -> tuple[float, float]:
        return self.disk.friction_cone

    @property
    def sticking_line_x(self) -> float:
        return float(self.contact[0])

    def kinematics(self, points):
        """Kinematic ``(sense, mode)`` of CORs (support-independent; see :meth:`CORSketch.kinematics`)."""
        return self.disk.kinematics(points)

    # ------------------------------------------------------------ membership
    def margin(self, r, pool_factor: int = 1, want: int | None = None) -> float:
        """Signed depth of the admissible arc of ``r``'s mode in the LP force interval at ``r``:
        ``max`` over admissible ``phi`` of ``min(phi - lo, hi - phi)``.

        ``>= 0``: ``r`` is a proven COR of the sketch (the LP interval is a subset
        of the true one); negative: not proven (``-pi`` when the kinematic
        sense is undefined, the LP is infeasible, ``r`` is at the contact, or
        ``want`` is given and differs from ``r``'s mode: 0 stick, +1 up, -1 down).
        """
        r = np.asarray(r, dtype=float).reshape(2)
        key = (float(r[0]), float(r[1]), int(pool_factor))
        memo = self._memo
        if key in memo:
            return memo[key]
        s, mode = self.kinematics(r[None, :])
        s, mode = int(s[0]), int(mode[0])
        if want is not None and mode != want:
            return -math.pi
        if s == 0 or float(np.hypot(*(r - self.contact))) <= 1e-9 * self.scale:
            memo[key] = -math.pi
            return -math.pi
        lo_a, hi_a = self.disk._arcs(np.array([mode]))
        lo_a, hi_a = float(lo_a[0]), float(hi_a[0])
        try:
            fi = self._margin_interval(r, s, self.n_pool * int(pool_factor))
        except InputError:
            memo[key] = -math.pi
            return -math.pi
        object.__setattr__(self, "n_lp", self.n_lp + 2)
        if not fi.feasible:
            m = -math.pi
        else:
            lo, hi = fi.lo - fi.mid, fi.hi - fi.mid
            dA = _wrap(lo_a - fi.mid)
            w = hi_a - lo_a
            # depth of the best admissible force inside the interval: max over phi in the arc of
            # min(phi - lo, hi - phi) (continuous, informative also for a single-direction arc)
            mid = 0.5 * (lo + hi)
            m = -math.inf
            for k in (-_TWO_PI, 0.0, _TWO_PI):
                ph = min(max(mid, dA + k), dA + k + w)
                m = max(m, min(ph - lo, hi - ph))
        if len(memo) > 20000:
            memo.clear()
        memo[key] = m
        return m

    def margin_d(self, r, dr, want: int | None = None) -> tuple[float, float | None]:
        """:meth:`margin` at ``r`` and its derivative along ``dr`` (envelope theorem on the LP duals;
        None where not available: ``-pi`` margins, unbounded ends, the fallback solver)."""
        r = np.asarray(r, dtype=float).reshape(2)
        dr = np.asarray(dr, dtype=float).reshape(2)
        s, mode = self.kinematics(r[None, :])
        s, mode = int(s[0]), int(mode[0])
        if (want is not None and mode != want) or s == 0 or \
                float(np.hypot(*(r - self.contact))) <= 1e-9 * self.scale:
            return -math.pi, None
        lo_a, hi_a = self.disk._arcs(np.array([mode]))
        lo_a, hi_a = float(lo_a[0]), float(hi_a[0])
        try:
            fi, der = self._interval(r, s, self.n_pool, dr=dr)
        except InputError:
            return -math.pi, None
        object.__setattr__(self, "n_lp", self.n_lp + 2)
        if not fi.feasible:
            return -math.pi, None
        lo, hi = fi.lo - fi.mid, fi.hi - fi.mid
        dA = _wrap(lo_a - fi.mid)
        w = hi_a - lo_a
        mid = 0.5 * (lo + hi)
        best = (-math.inf, None)
        for k in (-_TWO_PI, 0.0, _TWO_PI):
            ph = min(max(mid, dA + k), dA + k + w)
            m = min(ph - lo, hi - ph)
            if m > best[0]:
                interior = dA + k < mid < dA + k + w
                best = (m, ("mid" if interior else ("lo" if ph - lo <= hi - ph else "hi")))
        m, which = best
        key = (float(r[0]), float(r[1]), 1)
        self._memo[key] = m
        if der is None:
            return m, None
        dlo, dhi = der
        if which == "mid":
            dm = None if dlo is None or dhi is None else 0.5 * (dhi - dlo)
        elif which == "lo":
            dm = None if dlo is None else -dlo
        else:
            dm = dhi
        return m, dm

    def _margin_interval(self, r: np.ndarray, s: int, n_pool: int):
        """The force interval :meth:`margin` tests (:meth:`_interval`; the test reference overrides it)."""
        return self._interval(r, s, n_pool)

    def _interval(self, r: np.ndarray, s: int, n_pool: int, dr=None):
        """The force interval at ``r`` (sense ``s``) by the dense five-row simplex
        (:mod:`primitives.lp.small`), warm-started from the previous solve of the same sense and pool;
        the column-generation LP of :mod:`primitives.mechanics.locus.membership` if that fails. Same pool, same error
        direction (inward) as :func:`primitives.mechanics.locus.force_interval.force_interval_lp`."""
        c = self.contact
        if float(np.hypot(*(c - r))) <= 1e-12 * self.radius:
            raise InputError("r", "the COR must not be at the contact point")
        d = c - r
        mid = math.atan2(s * d[0], -s * d[1])
        key = (s, n_pool)
        w = _polygon_samples(self._coords, r, n_pool)
        warm = self._warm.get(key)
        if warm is not None:
            # points of dS near the previous support (as the column generation's hints do)
            hw = [warm[k]["w"] for k in (-1, 1) if k in warm and "w" in warm[k] and len(warm[k]["w"])]
            if hw:
                w = np.vstack([w, self._fan(np.vstack(hw))])
        w = w[np.hypot(w[:, 0] - r[0], w[:, 1] - r[1]) > 1e-12 * self.radius]
        try:
            vals, infos = _small_interval(c, r, s, w, inside_support(self.support, r), warm=warm, dr=dr)
        except SmallLPFailure:
            fi = _force_interval(c, self.support, r, s, LPSettings(), (-1, 1), highs.available(), n_pool)
            return fi if dr is None else (fi, None)
        if vals[-1] is None:
            fi = ForceInterval(r, s, math.nan, math.nan, False, mid, "no force direction makes r a COR")
            return fi if dr is None else (fi, None)
        self._warm[key] = infos
        fi = ForceInterval(r, s, mid + vals[-1], mid + vals[1], True, mid, "")
        if dr is None:
            return fi
        # d mid / dt: the angle of perp(c - r) turns with c - r
        dmid = float(d[0] * (-dr[1]) - d[1] * (-dr[0])) / float(d @ d)
        der = tuple(None if "deriv" not in infos[k] else dmid + infos[k]["deriv"] for k in (-1, 1))
        return fi, der

    def _fan(self, pts: np.ndarray) -> np.ndarray:
        """Points of the boundary at offsets +-2^-6, 2^-9, 2^-12 of the perimeter around each of ``pts``
        (on the boundary): :func:`primitives.mechanics.locus.membership._boundary_fan` with the polygon's edges cached."""
        geo = self.__dict__.get("_fan_geo")
        if geo is None:
            V = np.vstack([self._coords, self._coords[:1]])
            E = np.diff(V, axis=0)
            L = np.hypot(E[:, 0], E[:, 1])
            cum = np.concatenate([[0.0], np.cumsum(L)])
            offs = np.array([sg * 0.5 ** k for k in range(6, 14, 3) for sg in (-1, 1)])
            geo = (V, E, L, cum, offs)
            object.__setattr__(self, "_fan_geo", geo)
        V, E, L, cum, offs = geo
        per = cum[-1]
        rel = pts[:, None, :] - V[None, :-1, :]
        tt = np.clip(np.einsum("pei,ei->pe", rel, E) / (L * L)[None, :], 0.0, 1.0)
        proj = V[None, :-1, :] + tt[..., None] * E[None, :, :]
        dist = np.hypot(proj[..., 0] - pts[:, None, 0], proj[..., 1] - pts[:, None, 1])
        e = np.argmin(dist, axis=1)
        s0 = cum[e] + tt[np.arange(len(pts)), e] * L[e]
        sq = np.mod(s0[:, None] + per * offs[None, :], per).ravel()
        k = np.clip(np.searchsorted(cum, sq, side="right") - 1, 0, len(L) - 1)
        return V[k] + ((sq - cum[k]) / L[k])[:, None] * E[k]

    def contains(self, points):
        """LP membership (a True is a proof up to rounding; errs inward). Vectorised by a loop."""
        p = np.asarray(points, dtype=float)
        single = p.ndim == 1
        res = np.array([self.margin(q) >= 0 for q in p.reshape(-1, 2)], dtype=bool)
        return bool(res[0]) if single else res

    def _outermost_fast(self, point_at, t_top: float, want: int | None = None, guess: float | None = None):
        """Largest ``t`` in ``(0, t_top]`` with ``point_at(t)`` in the sketch: ``(t_in, t_out)`` with
        ``t_in`` proven inside and ``t_out >= t_in`` outward-rounded, or None (the reference search's
        scan and bisection, except the 4x-pool step, see :meth:`_push_out`, with fewer LP solves): ``t_top`` first, then inward from ``guess`` (default
        ``0.98 t_top``) by doubling steps down to ``t_top / 8``, then Illinois on the margin."""
        m_top = self.margin(point_at(t_top), want=want)
        if m_top >= 0:
            return t_top, t_top
        t_out, m_out = t_top, m_top
        t = 0.98 * t_top if guess is None or not (0.0 < guess < t_top) else float(guess)
        step = max(t_top - t, 0.02 * t_top)
        t_in = None
        while True:
            m = self.margin(point_at(t), want=want)
            if m >= 0:
                t_in, m_in = t, m
                break
            t_out, m_out = t, m
            if t <= t_top / 8 * (1 + 1e-12):
                return None
            t = max(t - step, t_top / 8)
            step *= 2
        return self._illinois(point_at, want, t_in, m_in, t_out, m_out)

    def _illinois(self, point_at, want, t_in: float, m_in: float, t_out: float, m_out: float):
        """Shrink a bracket (inside ``t_in``, outside ``t_out``) of the sketch's boundary along a line to
        ``tol * a``: Illinois (regula falsi) on the continuous margin, bisection where it is -pi (mode
        change, LP infeasible). Returns ``(t_in, t_out)``."""
        tol = self.tol * self.radius / max(self._speed(point_at), 1e-300)
        last = 0
        for _ in range(60):
            if abs(t_out - t_in) <= tol:
                break
            if m_out > -math.pi and m_in - m_out > 0:
                tm = t_in + (t_out - t_in) * m_in / (m_in - m_out)
                g = min(0.45 * tol, 0.5 * abs(t_out - t_in))
                lo_t, hi_t = sorted((t_in + math.copysign(g, t_out - t_in), t_out - math.copysign(g, t_out - t_in)))
                tm = min(max(tm, lo_t), hi_t)
            else:
                tm = 0.5 * (t_in + t_out)
            m = self.margin(point_at(tm), want=want)
            if m >= 0:
                t_in, m_in = tm, m
                if last == 1:
                    m_out *= 0.5
                last = 1
            else:
                t_out, m_out = tm, m
                if last == -1 and m > -math.pi:
                    m_in *= 0.5
                last = -1
        return t_in, t_out

    def _newton_line(self, p0, d, t_top: float, want: int | None = None, guess: float | None = None):
        """Outermost-boundary search along ``r(t) = p0 + t d``, ``t`` in ``(0, t_top]``, by safeguarded
        Newton steps on the margin (derivative from the LP duals), as :meth:`_outermost_fast` returns:
        ``(t_in, t_out)`` with ``t_in`` proven (``t_out`` a non-member, or the linear model's boundary
        within ``tol`` beyond ``t_in``), or None; falls back to :meth:`_outermost_fast`.

        From the outermost proven point the Newton root (aimed ``tol/2`` inside) is tried; when it
        lands outside (the LP becomes infeasible there, or the margin is convex), 0.9 of the way to
        it, then bisection."""
        p0 = np.asarray(p0, dtype=float)
        d = np.asarray(d, dtype=float)
        sp = float(np.hypot(*d))
        tol = self.tol * self.radius / max(sp, 1e-300)
        t_in = m_in = dm_in = None
        t_out, out_known, top_done = t_top, False, False
        t = 0.98 * t_top if guess is None or not (0.0 < guess < t_top) else float(guess)
        step = 0.02 * t_top
        fails = 0
        kappa = 1.0
        for _ in range(40):
            m, dm = self.margin_d(p0 + t * d, d, want)
            top_done = top_done or t >= t_top
            if m >= 0:
                if t >= t_top:
                    return t_top, t_top
                if t_in is None or t > t_in:
                    if dm_in is not None and dm is not None and dm < 0 and dm_in < 0:
                        # the slope steepening outward: a square-root-like end, Newton on m^2 (half step)
                        kappa = 0.5 if dm < 1.3 * dm_in else 1.0
                    t_in, m_in, dm_in = t, m, dm
                if dm is not None and dm < 0 and m / -dm <= tol:
                    return t, min(t_out, t + tol)
                fails = 0
            else:
                if not out_known or t < t_out:
                    t_out, out_known = t, True
                if t_in is not None:
                    fails += 1
            if t_in is not None and out_known and t_out - t_in <= tol:
                return t_in, t_out
            if t_in is None:
                # nothing proven yet: Newton from this (outside) point if the margin is informative,
                # else step inward with doubling steps
                if m > -math.pi and dm is not None and dm < 0:
                    t_new = t + m / -dm - 0.5 * tol
                    t_new = min(t_new, t - 0.5 * tol)
                else:
                    t_new = t - step
                    step *= 2
                if t <= t_top / 8 * (1 + 1e-12):
                    break
                t_new = max(t_new, t_top / 8)
            else:
                pred = math.inf
                if dm_in is not None and dm_in < 0:
                    pred = t_in + kappa * m_in / -dm_in - 0.5 * tol
                if pred < t_out and fails == 0:
                    t_new = max(pred, t_in + 0.25 * tol)
                elif fails <= 1:
                    t_new = t_in + (0.9 if kappa == 1.0 else 0.5) * (t_out - t_in)
                else:
                    t_new = 0.5 * (t_in + t_out)
                if t_new >= t_top:
                    t_new = t_top if not top_done else 0.5 * (t_in + t_out)
            t = t_new
        return self._outermost_fast(lambda tt: p0 + tt * d, t_top, want=want,
                                    guess=t_in if t_in is not None else None)

    def _push_out(self, point_at, t_in: float, t_out: float, t_top: float, want: int | None = None,
                  beyond: bool = True):
        """The LP errs inward: step outward from ``t_out`` while a 4x column pool still proves membership;
        returns the new ``(t_in, t_out)``. With ``beyond`` (the fast path) the rounded end is at least
        ``tol * radius`` beyond the last proven point (the widest final bracket of the legacy search),
        within ``t_top``; without (the test reference's search) it rounds to the first unproven step."""
        step = max(t_out - t_in, 1e-6 * t_top)
        t = t_out
        for _ in range(4):
            if t > t_top or self.margin(point_at(t), pool_factor=4, want=want) < 0:
                break
            t_in, t = t, t + step
            step *= 2
        tol = self.tol * self.radius / max(self._speed(point_at), 1e-300) if beyond else 0.0
        return t_in, max(min(max(t, t_in + tol), t_top), t_in)

    @staticmethod
    def _speed(point_at) -> float:
        return float(np.hypot(*(point_at(1.0) - point_at(0.0))))

    # ------------------------------------------------------------ sticking locus
    @cached_property
    def _stick_ends(self):
        """((y_low_in, y_low_out), (y_high_in, y_high_out)) or None; ``_out`` are outward-rounded.

        The sticking locus depends on the friction interval only through ``nu_max`` (the whole cone is
        admissible on the line), so sketches that differ only in ``nu_min`` (the quadrature's interval
        sketch and the sketch at its upper end) share the result (a module-level cache of the same
        computation)."""
        div = self.disk.stick_intervals
        if not div:
            return None
        key = (type(self), tuple(self.contact.tolist()), self.edge_angle, float(self.nu[1]), tuple(div),
               self._coords.tobytes(), self.n_pool, self.tol, getattr(self, "n_stick", None))
        hit = _STICK_CACHE.get(key)
        if hit is None:
            hit = self._stick_ends_compute(div)
            if len(_STICK_CACHE) > 256:
                _STICK_CACHE.clear()
            _STICK_CACHE[key] = hit
        return hit

    def _stick_ends_compute(self, div):
        cx, cy = self.sticking_line_x, float(self.contact[1])
        big = 1e3 * self.scale
        lo_d, hi_d = max(div[0][0], cy - big), min(div[-1][1], cy + big)

        def end(y_from, y_to):
            # scan from the disk's end y_to towards its other end y_from (t = 0, excluded)
            span = y_to - y_from

            def at(t):
                return np.array([cx, y_from + t * span])

            res = self._stick_end(at, np.array([cx, y_from]), np.array([0.0, span]))
            if res is None:
                return None
            return (y_from + res[0] * span, y_from + res[1] * span)

        low = end(hi_d, lo_d)
        if low is None:
            return None
        high = end(lo_d, hi_d)
        if high is None:  # pragma: no cover - the scan from the other end found a proven COR
            high = (low[0], low[0])
        # infinite disk ends stay infinite (nothing proven beyond the search range)
        if not math.isfinite(div[0][0]) and low[0] <= cy - 0.999 * big:
            low = (low[0], -math.inf)
        if not math.isfinite(div[-1][1]) and high[0] >= cy + 0.999 * big:
            high = (high[0], math.inf)
        return low, high

    def _stick_end(self, at, p0: np.ndarray, d: np.ndarray):
        """Outermost proven point of the sticking line ``at(t) = p0 + t d``, ``t`` in ``(0, 1]``:
        ``(t_in, t_out)`` as :meth:`_outermost_fast`, or None."""
        res = self._newton_line(p0, d, 1.0, want=0)
        if res is not None and res[0] < 1.0:
            res = self._push_out(at, res[0], res[1], 1.0, want=0)
        return res

    @property
    def stick(self) -> tuple[float, float] | None:
        """Sticking-locus endpoints ``(y_low, y_high)`` rounded outward (within the disk's), or None."""
        e = self._stick_ends
        if e is None:
            return None
        d = self.disk.stick
        return (max(e[0][1], d[0]), min(e[1][1], d[1]))

    @property
    def stick_intervals(self) -> tuple[tuple[float, float], ...]:
        """The hull of the sticking locus as one interval (a superset: gaps are not resolved)."""
        s = self.stick
        return () if s is None else (s,)

    # ------------------------------------------------------------ translation and sense
    @property
    def translation_mode(self):
        return self.disk.translation_mode

    @property
    def translation_possible(self) -> bool:
        return self.disk.translation_possible

    @property
    def translation_direction(self):
        return self.disk.translation_direction

    @property
    def rotation_sense(self) -> str:
        """The disk sketch's rotation sense (its possible senses contain the polygon's)."""
        return self.disk.rotation_sense

    @cached_property
    def modes(self) -> dict[str, str]:
        """Modes found possible (a slipping mode counts when its ray search finds a proven COR)."""
        have = {"stick": self.stick is not None or self.translation_mode == "stick"}
        for up, name in ((True, "slip_up"), (False, "slip_down")):
            found = self._slip_extreme(lambda P: -np.hypot(P[:, 0], P[:, 1]), up) is not None
            have[name] = found or self.translation_mode == name
        n = sum(have.values())
        return {k: ("impossible" if not v else ("certain" if n == 1 else "possible")) for k, v in have.items()}

    # ------------------------------------------------------------ drawing and summaries
    kind = None
    """Figure 3-6's classification is a construction on disk loci; not defined here (None)."""
    mirrored = False
    ccw = False

    @property
    def stick_tipline_low(self) -> float:
        """The paper's tip line is a disk construction (section 3.5): NaN for a polygon support."""
        return math.nan

    def locus(self, phi: float):
        """The elementary locus {COR}_phi on the polygon (:class:`primitives.mechanics.locus.polygon.PolygonLocus`)."""
        return PolygonLocus(self.contact, (math.cos(phi), math.sin(phi)), self.support, n_rays=32)

    @cached_property
    def locus_up(self):
        """{COR}_{alpha - nu_max} on the polygon (slip up)."""
        return self.locus(self.phi0 - self.nu[1])

    @cached_property
    def locus_down(self):
        """{COR}_{alpha + nu_max} on the polygon (slip down)."""
        return self.locus(self.phi0 + self.nu[1])

    def _slip_drawing(self, up: bool):
        L = self.locus_up if up else self.locus_down
        if L.unbounded:
            from shapely.geometry import Polygon as _P

            return _P()
        return L.polygon.intersection(self.disk._zone(L.sense, up))

    @cached_property
    def slip_up(self):
        """For drawing: {COR}_{alpha-nu_max} on the polygon within its slip-up zone (the cone edge only,
        not the union over nu; inner approximation)."""
        return self._slip_drawing(True)

    @cached_property
    def slip_down(self):
        """For drawing: {COR}_{alpha+nu_max} on the polygon within its slip-down zone (inner approximation)."""
        return self._slip_drawing(False)

    def plot(self, ax=None, path=None):
        """Draw the sketch (matplotlib): support polygon, edge loci, slip regions, sticking locus."""
        import matplotlib.pyplot as plt

        own = ax is None
        if own:
            fig, ax = plt.subplots(figsize=(5, 5))
        ax.plot(*np.asarray(self.support.exterior.coords).T, "k-", lw=0.5)
        for L, col in ((self.locus_up, "tab:red"), (self.locus_down, "tab:blue")):
            if not L.unbounded:
                b = L.boundary(L.n_rays)
                ax.plot(*np.vstack([b, b[:1]]).T, color=col, lw=0.8)
        for g, col in ((self.slip_up, "tab:red"), (self.slip_down, "tab:blue")):
            for q in getattr(g, "geoms", [g]):
                if not q.is_empty and q.geom_type == "Polygon":
                    ax.fill(*np.asarray(q.exterior.coords).T, color=col, alpha=0.3)
        st = self.stick
        if st is not None:
            a = self.radius
            ax.plot([self.sticking_line_x] * 2, [max(st[0], -10 * a), min(st[1], 10 * a)], "k-", lw=3)
        ax.plot(*self.contact, "ko")
        ax.set_aspect("equal")
        if own and path is not None:
            fig.savefig(path)
            plt.close(fig)
        return ax

    # ------------------------------------------------------------ extremes
    def _disk_slip_cap(self, g: Callable, up: bool) -> float:
        """Padded max of ``g`` over the disk sketch's slipping part of one mode (-inf if empty), computed
        as :meth:`primitives.mechanics.sketch.disk.CORSketch.extreme` computes its slipping candidates (boundary samples,
        zoom refinement, the refinement's last gain x10): the polygon's part of that mode lies inside."""
        d = self.disk
        pts, nus, _, hns, has = d._slip_samples(up)
        if len(pts) == 0:
            return -math.inf
        v = np.asarray(g(pts), dtype=float)
        v = np.where(np.isfinite(v), v, -np.inf)
        i = int(np.argmax(v))
        best = float(v[i])
        if not math.isfinite(best):
            return -math.inf
        ref = d._refine_slip(g, up, pts[i], float(nus[i]), float(hns[i]), float(has[i]))
        err = 0.0
        if ref is not None:
            best = max(best, ref[0])
            err = ref[2]
        self._disk_best[up] = best
        return best + max(10.0 * err, 1e-12 * max(1.0, abs(best)))

    def _slip_extreme(self, g: Callable, up: bool, linear: bool = False):
        """(value, point, pad) of the max of ``g`` over the polygon's slipping locus, or None
        (:meth:`_slip_extreme_fast`; the test reference overrides it with its ray search)."""
        return self._slip_extreme_fast(g, up, linear)

    def _slip_extreme_fast(self, g: Callable, up: bool, linear: bool = False, floor: float = -math.inf,
                           cap: float | None = None):
        """(value, point, pad) of the max of ``g`` over the polygon's slipping locus, or None (fast path).

        The rays of the reference search (best disk samples per angular bin), but only the
        ``n_rays_fast`` best bins and ``n_refine_fast`` refinement rounds; a ray's search starts at the
        disk sketch's outermost point on it, guessed inward by the polygon/disk radius ratio of the
        previous ray; the search stops early when a proven value reaches the disk's padded cap
        of the mode; the 4x-pool outward step is applied to the best ray. ``floor``: an incumbent
        from other parts; rays (for linear ``g``) that cannot beat it are skipped."""
        got = self._disk_slip_values(g, up)
        if got is None:
            return None
        pts, v = got
        want = 1 if up else -1
        ang = np.arctan2(pts[:, 1], pts[:, 0])
        nb = 48
        b = np.floor((ang + math.pi) / _TWO_PI * nb).astype(int) % nb
        fin = np.nonzero(np.isfinite(v))[0]
        # best sample of each bin, bins by decreasing value
        o = fin[np.lexsort((-v[fin], b[fin]))]
        first = np.ones(len(o), dtype=bool)
        first[1:] = b[o][1:] != b[o][:-1]
        order = o[first][np.argsort(-v[o[first]], kind="stable")][: self.n_rays_fast]
        if cap is None:
            cap = self._disk_slip_cap(g, up)
        rmax = 1.05 * float(np.max(np.hypot(pts[:, 0], pts[:, 1])))
        found = []
        ratio = [None]

        def ray(theta, t_top=None, p=None):
            u = np.array([math.cos(theta), math.sin(theta)])
            if p is None:
                # the disk sketch's outermost point of the mode on the ray: 200 samples, then 32 in the
                # cell beyond the last one inside (as fine as 6400 samples); t_top is the first sample out
                def last_in(ts):
                    P = ts[:, None] * u[None, :]
                    _, km = self.kinematics(P)
                    ind = np.nonzero(self.disk.contains(P) & (km == want))[0]
                    return None if len(ind) == 0 else int(ind[-1])

                ts = np.linspace(rmax / 200, rmax, 200)
                i = last_in(ts)
                if i is None:
                    return None
                if i + 1 < len(ts):
                    tf = np.linspace(ts[i], ts[i + 1], 33)[1:]
                    j = last_in(tf)
                    t_top = float(tf[0] if j is None else tf[min(j + 1, len(tf) - 1)])
                else:
                    t_top = float(ts[-1])
            else:
                t_top = float(np.hypot(*p))
            guess = None if ratio[0] is None else min(ratio[0] * 1.001, 0.999) * t_top
            res = self._newton_line(np.zeros(2), u, t_top, want=want, guess=guess)
            if res is None:
                return None
            ratio[0] = res[0] / t_top
            gi = float(g((res[0] * u)[None, :])[0])
            go = float(g((res[1] * u)[None, :])[0])
            if not math.isfinite(gi):
                return None
            return gi, res[0] * u, abs(go - gi) if math.isfinite(go) else 0.0, float(theta), t_top, u, res

        def done():
            return bool(found) and found[0][0] >= cap - self.tol * self.radius

        for i in order:
            inc = max([t[0] for t in found] + [floor])
            if linear and math.isfinite(inc) and max(v[i], 0.0) <= inc:
                continue
            r = ray(float(ang[i]), p=pts[i])
            if r is not None:
                found.append(r)
                found.sort(key=lambda t: -t[0])
            if done():
                break
        if not found:
            return None
        # local refinement in the polar angle (Brent's rule): a parabola through the best ray and its
        # nearest evaluated neighbours where it is concave and shrinks the bracket fast enough, else a
        # golden-section step into the larger side (the best angle can sit at a kink of the outermost
        # value, where parabolas alone converge slowly); a half step outward where no neighbour brackets
        th = found[0][3]
        h = 0.5 * min([abs(_wrap(t[3] - th)) for t in found[1:]] + [_TWO_PI / nb])
        failed = set()
        prev_step = math.inf
        for _ in range(self.n_refine_fast):
            if done():
                break
            th = found[0][3]
            step = _angle_step(found, h, prev_step)
            if step is None:
                break
            dx, h = step
            prev_step = abs(dx)
            nxt = th + dx
            key = round(float(nxt), 12)
            if key in failed or min(abs(_wrap(nxt - t[3])) for t in found) < 1e-9:
                break
            r = ray(float(nxt))
            if r is None:
                failed.add(key)
                h *= 0.5
                continue
            found.append(r)
            found.sort(key=lambda t: -t[0])
        val, q, pad_b, th, t_top, u, (t_in, t_out) = found[0]
        # the LP errs inward: step outward with the 4x pool on the best ray
        if t_in < t_top:
            ti, to = self._push_out(lambda t: t * u, t_in, t_out, t_top, want=want)
            gi = float(g((ti * u)[None, :])[0])
            go = float(g((to * u)[None, :])[0])
            if math.isfinite(gi) and gi >= val:
                val, q = gi, ti * u
                pad_b = abs(go - gi) if math.isfinite(go) else 0.0
        drop = _angular_drop(found, th, val, ang, v, nb)
        if done():
            # the search stopped at the disk's cap of the mode: the pad reaches it
            drop = max(drop, cap - val - pad_b)
        return val, q, pad_b + drop

    def _disk_slip_values(self, g: Callable, up: bool):
        """The disk sketch's slipping boundary samples of the mode and ``g`` on them (``-inf`` where not
        finite), the guide of the ray searches; None when no sample has a finite value."""
        pts, _, _, _, _ = self.disk._slip_samples(up)
        if len(pts) == 0:
            return None
        v = np.asarray(g(pts), dtype=float)
        v = np.where(np.isfinite(v), v, -np.inf)
        if not np.any(np.isfinite(v)):
            return None
        return pts, v

    accepts_slip_beyond = True
    """:meth:`extreme` and :meth:`extreme_linear` take ``slip_beyond``."""

    def extreme(self, fn: Callable, maximize: bool = True, linear: bool = False,
                slip_beyond: float | None = None) -> SketchExtreme:
        """The possible COR maximising (or minimising) a vectorised ``fn((n,2)) -> (n,)``.

        Sticking part: the hull of the sticking endpoints (a superset, sampled
        at 33 points including the outward-rounded ends); slipping parts: the
        ray search of the module docstring. ``linear=True`` declares ``fn``
        homogeneous-linear along rays from the CM (``fn(t r) = t fn(r)``, as
        for ``w . r``) so that rays which cannot beat the incumbent are
        skipped. ``error`` pads the value outward (bisection bracket, angular
        sampling); the result is capped by the disk
        sketch's padded extreme (the polygon's sketch is inside the disk's).

        ``slip_beyond`` (a value of ``fn``) asks only whether a slipping COR does better than it:
        the sticking part is skipped (the caller has a sketch whose sticking part contains this
        one's, e.g. that of a wider friction interval) and so is every mode whose disk cap does not
        beat it; mode ``"none"`` with a NaN value when nothing does.
        """
        sgn = 1.0 if maximize else -1.0

        def g(P):
            return sgn * np.asarray(fn(np.asarray(P, dtype=float).reshape(-1, 2)), dtype=float)

        cands = []
        st = self.stick if slip_beyond is None else None
        floor0 = -math.inf if slip_beyond is None else sgn * float(slip_beyond)
        if st is not None:
            lo, hi = st
            big = 1e12 * self.scale
            ys = np.linspace(lo if math.isfinite(lo) else -big, hi if math.isfinite(hi) else big, 33)
            P = np.stack([np.full_like(ys, self.sticking_line_x), ys], 1)
            v = g(P)
            v = np.where(np.isfinite(v), v, -np.inf)
            i = int(np.argmax(v))
            if np.isfinite(v[i]):
                cands.append((float(v[i]), P[i], "stick", 1e-12 * max(1.0, abs(float(v[i])))))
        self._disk_best.clear()
        self._slip_candidates(g, linear, cands, floor0)
        if self.translation_possible:
            V = self.translation_direction
            perp = np.array([-V[1], V[0]])
            big = 1e12 * self.scale
            for side in (1.0, -1.0):
                vv = float(g((side * big * perp)[None, :])[0])
                if np.isfinite(vv):
                    cands.append((vv, np.array([math.inf, math.inf]) * side * perp, "translation", 0.0))
        if not cands:
            return SketchExtreme(math.nan, np.array([math.nan, math.nan]), "none", 0.0, ErrorDirection.EXACT)
        best = max(cands, key=lambda t: t[0])
        val, pt, mode, _ = best
        err = max(t[0] + t[3] for t in cands) - val
        # cap by the disk sketch (a superset): its padded extreme bounds ours. The cap only lowers the
        # result; it cannot bind when the result is below a value the disk's extreme attains (its refined
        # slipping candidates, computed above on the fast path): then it is not computed.
        floor_d = max(self._disk_best.values(), default=-math.inf)
        self._disk_best.clear()
        de = None if val + err <= floor_d else self.disk.extreme(fn, maximize=maximize)
        if de is not None and math.isfinite(de.value):
            cap = sgn * de.value + de.error
            if val + err > cap:
                err = max(cap - val, 0.0)
                val = min(val, cap)
        return SketchExtreme(sgn * val, np.asarray(pt, dtype=float), mode, err, ErrorDirection.UNKNOWN)

    def _slip_candidates(self, g: Callable, linear: bool, cands: list, floor0: float) -> None:
        """Append the slipping modes' ``(value, point, mode, pad)`` to ``cands``: the modes by decreasing
        disk cap, skipping a mode whose cap is not above a proven value (it cannot win)."""
        caps = sorted(((self._disk_slip_cap(g, up), up) for up in (True, False)), key=lambda t: -t[0])
        for cap, up in caps:
            inc = max([t[0] for t in cands] + [floor0])
            if not math.isfinite(cap) or cap <= inc:
                continue
            r = self._slip_extreme_fast(g, up, linear, floor=inc, cap=cap)
            if r is not None:
                cands.append((r[0], r[1], "slip_up" if up else "slip_down", r[2]))

    def extreme_linear(self, w, maximize: bool = True, slip_beyond: float | None = None) -> SketchExtreme:
        """Extreme of ``w . r`` over the sketch (``+-inf`` when unbounded in that direction; cached).

        ``slip_beyond``: only slipping CORs doing better than this value (see :meth:`extreme`)."""
        w = check_point(w, "w")
        key = (float(w[0]), float(w[1]), bool(maximize), None if slip_beyond is None else float(slip_beyond))
        if key in self._ext_memo:
            return self._ext_memo[key]
        sgn = 1.0 if maximize else -1.0
        ws = sgn * w
        st = self.stick
        out = None
        if st is not None and ((not math.isfinite(st[1]) and ws[1] > 0) or (not math.isfinite(st[0]) and ws[1] < 0)):
            out = SketchExtreme(sgn * math.inf, np.array([self.sticking_line_x, math.copysign(math.inf, ws[1])]),
                                "stick", 0.0, ErrorDirection.EXACT)
        elif self.translation_possible:
            V = self.translation_direction
            if abs(float(ws @ np.array([-V[1], V[0]]))) > 0:
                out = SketchExtreme(sgn * math.inf, np.array([math.inf, math.inf]), "translation", 0.0,
                                    ErrorDirection.EXACT)
        if out is None:
            out = self.extreme(lambda P: P @ w, maximize=maximize, linear=True, slip_beyond=slip_beyond)
        self._ext_memo[key] = out
        return out
