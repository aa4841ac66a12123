"""The frictionless COR locus {COR}_f for a polygonal support region.

The support region is the part's own footprint ``S`` (a simple polygon
containing the CM), which is tighter than the circumscribed disk used by the
paper (Part 2, section 2): every distribution on ``S`` is a distribution on
the disk, so {COR}_f(S) is a subset of {COR}_f(disk), whose tip is at
``a^2/d`` (eq. 1) for ``d <= a`` and at ``a`` beyond (``cor-locus-notes.md``).

Method
------
The locus is found by **radial root finding** from the CM, which is an
interior point of every locus whose support contains the CM in its interior
(a uniform ring load gives any moment, a COR point mass at the CM any force).
Along each ray ``r(t) = t u`` the signed angular margin

    h(t) = distance of the force angle inside the interval of force
           directions for which r(t) is a COR          (cor_lp.force_interval_lp)

is continuous, positive inside and negative outside. Each end of the interval
is one LP over a dense pool of boundary samples (plus a fan of points around
the previous solve's support) with the COR-mass friction priced exactly,
solved by the five-row simplex of :mod:`primitives.lp.small` warm-started
from the previous solve's basis (column generation through HiGHS,
:func:`primitives.mechanics.locus.force_interval.interval_end_cg`, when it fails). On a
polygon support both ends come at once from the simplex's compiled port
:class:`primitives.lp._tableau.PolygonLP` (exact pricing along the edges, end
to end in C), the per-end driver where it fails or is not built (the
reference its test compares, ``_USE_POLYGON_LP``). The margin's derivative along
the ray comes free from the LP duals
(envelope theorem), so the root is found by a safeguarded **Newton** iteration
(about five LP solves per ray; the Illinois/bisection iteration is the
fallback). A quarter of the rays are at uniform angles; the others are
placed at equal arc length along that first ring (and started from its
radii), so the tip region is resolved. Every reported vertex is a point where the LP
found a support distribution with the force at least ``MARGIN_EPS`` inside
the compatible interval: a proven COR (error inward only), certifiable on
its own by :meth:`PolygonLocus.support_for`.

Error statement
---------------
* Root finding: the LP boundary lies within ``tol`` (linear model of the
  margin) outside each vertex, plus the ``MARGIN_EPS`` shift (~1e-6 a).
* Discretisation: the LP errs inward (finite candidate pool, ``O(N^-2)``).
  :attr:`PolygonLocus.error` estimates it by recomputing every 8th ray with a
  doubled pool; with ``delta`` the largest change, the remaining error is
  ``(4/3) delta`` by Richardson extrapolation;
  ``error = (4/3) delta + tol + chord`` with ``chord`` the sagitta of the
  boundary polygon estimated from consecutive vertex triples (this term
  dominates at sharp tips). :meth:`PolygonLocus.outer` pads the boundary
  polygon by ``2 * error`` -- twice the estimate. It is an estimate derived
  from convergence, not a proof.
* Shape: the locus is assumed **star-shaped about the CM** (true for the disk
  closed form; checked on the tested polygons by LP membership of inner
  points). For a locus that is not star-shaped the radial boundary would
  miss the shadowed parts.

Cost: about 0.1 s of CPU for a 128-point boundary of a square support with
the compiled PolygonLP (~650 interval solves; about 0.17 s with the per-end
driver, 1.2-1.5 s with column generation for every solve). The two solvers agree to the root-finding
tolerance plus their stopping rules (``tests/primitives/test_polygon_locus.py``).

References
----------
M. A. Peshkin and A. C. Sanderson, "The Motion of a Pushed, Sliding Object,
Part 2: Contact Friction", CMU-RI-TR-86-7, 1986 (section 2, eqs. 1-2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

from ...errors import InputError
from ...geometry import Disk, check_point, circumradius, cross, perp
from ...lp import highs
from ...lp.small import SmallLPFailure
from ...lp.small import compiled as _compiled
from ...lp.small import interval_end as _interval_end_small
from ..support import _scale_of, _support_from_key, boundary_samples, inside_support, support_key
from .base import CORLocus as _Base
from .base import LocusExtreme as _LocusExtreme
from .base import _apply
from .certificate import support_for_lp
from .force_interval import CGFailure, _boundary_fan, _interval_lp, interval_end_cg
from .membership import LPSettings, _validate, lp_contains_many

__all__ = ["PolygonLocus", "LocusBoundary", "LocusExtreme"]

_USE_SMALL = True
"""Solve the interval ends with :mod:`primitives.lp.small` (the column-generation LP when it fails)."""
_USE_POLYGON_LP = True
"""On a polygon support, both interval ends of a COR from the compiled :class:`primitives.lp._tableau.PolygonLP`
(the same five-row simplex with exact edge pricing, end to end in C, warm-started from its previous
solve) when the extension is built; :func:`primitives.lp.small.interval_end` where it fails, and always
when False (the reference path the tests compare)."""
_SMALL_FAILED = object()
_LPFailure = RuntimeError if _compiled is None else _compiled.LPFailure
_FAN_KS = range(6, 14, 3)
"""Offsets 2^-6, 2^-9, 2^-12 of the perimeter around the previous support (the warm start's hints)."""

DEFAULT_TOL = 1e-5
"""Root-finding tolerance, relative to the support's circumradius."""
MARGIN_EPS = 2e-6
"""Vertices are placed where the force angle is at least this far (radians) inside the
interval of compatible forces, so that each one can be certified independently (from a
coarser column pool, :func:`primitives.mechanics.locus.certificate.support_for_lp`); the cost is an inward
shift of about ``MARGIN_EPS / |d margin / dr|``, a few 1e-6 of the part size."""


@dataclass(frozen=True)
class LocusBoundary:
    """A computed locus boundary.

    Attributes
    ----------
    points : (n, 2) ndarray
        Counter-clockwise ring (not closed); every vertex is a proven COR.
    radii : (n,) ndarray
        Distance of each vertex from the CM along its ray.
    angles : (n,) ndarray
        Ray angles.
    clipped : (n,) bool ndarray
        Rays that reached the search radius without leaving the locus.
    """

    points: np.ndarray
    radii: np.ndarray
    angles: np.ndarray
    clipped: np.ndarray


@dataclass(frozen=True)
class LocusExtreme(_LocusExtreme):
    """Result of :meth:`PolygonLocus.maximize`: ``value`` at the proven COR ``point``.

    Unpacks as ``value, point``. ``error`` bounds how far the true locus may
    extend beyond the computed one (:attr:`PolygonLocus.error`): for
    ``w . r`` the true maximum is at most ``value + error * |w|``.
    """

    error: float = 0.0


@lru_cache(maxsize=512)
def _vertices(skey) -> np.ndarray:
    """The support polygon's vertices (counter-clockwise, not closed) for exact boundary pricing."""
    return np.ascontiguousarray(np.asarray(_support_from_key(skey).exterior.coords, dtype=float)[:-1])


# ------------------------------------------------------------- ray solver
def _margin(c, f, phi_f, skey, r, settings, side=None, state=None, u=None):
    """Signed angular margin of the force angle inside the force interval at ``r``.

    ``side`` -1/+1 measures against one end only (one LP); None uses both
    (two LPs) and also returns the binding end. ``state`` (a dict) carries the
    support points of the last solution of each end, used as column-generation
    hints for the next, nearby ``r``. With ``u`` given, the derivative of the
    margin along ``u`` is returned too (envelope theorem), else None.

    Returns
    -------
    (margin, side, derivative)
    """
    support = _support_from_key(skey)
    m = float(cross(c - r, f))
    if m == 0.0:
        return -math.pi, side or -1, None
    sense = 1 if m > 0 else -1
    sides = (-1, 1) if side is None else (side,)
    d = c - r
    mid = math.atan2(*(sense * perp(d))[::-1])
    dmid = None if u is None else float(cross(d, -u)) / float(d @ d)
    ends = {}
    ders = {}
    w_pool = None
    inside = None
    fast = _polygon_ends_memo(c, r, sense, skey, support, state) if _USE_SMALL and _USE_POLYGON_LP \
        else _SMALL_FAILED
    if fast is None:
        return -math.pi, side or -1, None
    for which in sides:
        der = None
        val = _SMALL_FAILED
        if fast is not _SMALL_FAILED:
            val, g = fast[0 if which < 0 else 1], fast[2 if which < 0 else 3]
            der = None if (g is None or u is None) else float(g[0] * u[0] + g[1] * u[1])
        elif _USE_SMALL:
            # the five-row simplex (primitives.lp.small) pricing the polygon's boundary exactly along its
            # edges, warm-started from the last solve of this end
            key = ("small", sense, which)
            warm = None if state is None else state.get(key)
            polygon = skey[0] == "polygon"
            if w_pool is None:
                inside = inside_support(support, r)
                if polygon:
                    V = _vertices(skey)
                    w_pool = V[np.hypot(V[:, 0] - r[0], V[:, 1] - r[1]) > 1e-12 * _scale_of(support)]
                else:
                    w_pool = boundary_samples(support, r, settings.n_pool)
            w_use = w_pool
            if not polygon and warm is not None and len(warm["w"]):
                # points of dS near the previous support (as the column generation's hints do)
                fan = _boundary_fan(support, warm["w"], _FAN_KS)
                fan = fan[np.hypot(fan[:, 0] - r[0], fan[:, 1] - r[1]) > 1e-9 * _scale_of(support)]
                w_use = np.vstack([w_pool, fan])
            try:
                val, info = _interval_end_small(c, r, sense, which, w_use, inside, warm=warm, dr=u,
                                                edges=_vertices(skey) if polygon else None)
                if state is not None and "w" in info:
                    state[key] = info
                der = info.get("deriv")
            except SmallLPFailure:
                val = _SMALL_FAILED
        if val is not _SMALL_FAILED:
            pass
        elif highs.available():
            out = []
            dl = [] if u is not None else None
            hint = None if state is None else state.get((sense, which))
            try:
                val = interval_end_cg(c, support, r, sense, which, settings.n_pool, hint=hint, out=out, dr=u, deriv=dl)
            except CGFailure:
                val, _ = _interval_lp(c, support, r, sense, settings.doubled().doubled(), which)
            if state is not None and out:
                state[(sense, which)] = (out[0], out[1])
            if dl:
                der = dl[0]
        else:  # pragma: no cover - dense LP fallback
            val, _ = _interval_lp(c, support, r, sense, settings, which)
        if val is None:
            return -math.pi, side or -1, None
        ends[which] = val
        ders[which] = None if (der is None or dmid is None) else which * (dmid + der)
    dphi = (phi_f - mid + math.pi) % (2 * math.pi) - math.pi
    m_lo = dphi - ends[-1] - MARGIN_EPS if -1 in ends else math.inf
    m_hi = ends[1] - dphi - MARGIN_EPS if 1 in ends else math.inf
    if side == -1:
        return m_lo, -1, ders.get(-1)
    if side == 1:
        return m_hi, 1, ders.get(1)
    return (m_lo, -1, ders.get(-1)) if m_lo <= m_hi else (m_hi, 1, ders.get(1))


def _polygon_ends_memo(c, r, sense, skey, support, state):
    """:func:`_polygon_ends`, remembered in ``state`` for the last points asked: the ray solver asks
    again at a point it has solved (the other end's check at the accepted radius, a bracket's end),
    and one solve gives both ends and their gradients. A failure is not remembered."""
    if state is None:
        return _polygon_ends(c, r, sense, skey, support, state)
    memo = state.get("ends_memo")
    if memo is None or len(memo) > 256:
        memo = state["ends_memo"] = {}
    k = (float(r[0]), float(r[1]), int(sense), float(c[0]), float(c[1]), skey)
    hit = memo.get(k, memo)   # (None is an answer: no force makes r a COR of this sense)
    if hit is memo:
        hit = _polygon_ends(c, r, sense, skey, support, state)
        if hit is not _SMALL_FAILED:
            memo[k] = hit
    return hit


def _polygon_ends(c, r, sense, skey, support, state):
    """Both ends ``(lo, hi, grad lo, grad hi)`` of the force interval at ``r`` on a polygon support from the
    compiled :class:`primitives.lp._tableau.PolygonLP` of this sense (kept in ``state`` for its warm start);
    None where no force makes ``r`` a COR of this sense; ``_SMALL_FAILED`` where it does not apply (not a
    polygon, the extension not built) or fails (the caller then solves each end on its own)."""
    if _compiled is None or skey[0] != "polygon":
        return _SMALL_FAILED
    key = ("polygon_lp", int(sense), float(c[0]), float(c[1]), skey)    # one LP per contact, sense and polygon
    lp = None if state is None else state.get(key)
    if lp is None:
        lp = _compiled.PolygonLP(np.asarray(c, dtype=float), _vertices(skey), int(sense))
        if state is not None:
            state[key] = lp
    try:
        return lp.at(float(r[0]), float(r[1]), bool(inside_support(support, r)))
    except _LPFailure:
        lp.warm = None
        return _SMALL_FAILED


def _ray_limit(c, f, u, t_max) -> float:
    """Distance along the ray ``t u`` to the force line (no COR lies on it), capped by ``t_max``."""
    n = perp(f)
    cn = float(c @ n)
    un = float(u @ n)
    if un * cn > 0:
        return min(t_max, cn / un)
    return t_max


def _illinois(fun, t_in, h_in, t_out, h_out, tol):
    """Shrink a bracket (fun(t_in) >= 0 > fun(t_out)) to width ``tol``; returns (t_in, t_out).

    Illinois variant of regula falsi: when the same end is replaced twice in a
    row, the stored value of the other end is halved. Where ``fun`` reports
    -pi (LP infeasible: no signed margin) the step is a bisection.
    """
    last = 0
    for _ in range(100):
        span = t_out - t_in
        if abs(span) <= tol:
            break
        if h_out > -math.pi and h_in < math.pi and h_in - h_out > 0:
            t = t_in + span * h_in / (h_in - h_out)
            g = math.copysign(min(0.45 * tol, 0.5 * abs(span)), span)
            lo_t, hi_t = sorted((t_in + g, t_out - g))
            t = min(max(t, lo_t), hi_t)
        else:
            t = 0.5 * (t_in + t_out)
        h = fun(t)
        if h >= 0:
            t_in, h_in = t, h
            if last == 1:
                h_out *= 0.5
            last = 1
        else:
            t_out = t
            if h > -math.pi:
                h_out = h
                if last == -1:
                    h_in *= 0.5
            else:
                h_out = -math.pi
            last = -1
    return t_in, t_out


def _newton_ray(c, f, phi_f, skey, u, t_hi, settings, tol, guess, h0, state, side, t_in=0.0, t_out=None,
                both=False):
    """Newton's method on one end's margin along ``t u``, safeguarded by a bracket.

    Returns (t_in, t_out, side, ok): ``t_in`` a proven COR whose margin's
    linear model puts the LP boundary within ``tol`` beyond it. (``h0``, the margin at the CM,
    is not needed here: the bracket starts at ``t_in``.) With ``both`` (and ``side`` None) every
    step measures both ends (one polygon LP gives both) and follows the binding one: ``t_in`` is
    then inside both ends, and a change of the binding end along the ray costs no restart.
    """
    t_out = t_hi if t_out is None else t_out
    t = guess
    side_in = side
    for _ in range(30):
        if not (t_in < t < t_out):
            t = 0.5 * (t_in + t_out)
        m, sd, dm = _margin(c, f, phi_f, skey, t * u, settings, None if both else side, state, u)
        if side is None and not both:
            side = sd
        if m >= 0:
            t_in = t
            side_in = sd
            if dm is not None and dm < 0 and m / -dm <= tol:
                return t_in, min(t_out, t_in + tol), side_in if both else side, True
        else:
            t_out = t
        if t_out - t_in <= tol:
            return t_in, t_out, (side_in if both else side), True
        if m <= -math.pi or dm is None or dm >= 0:
            t = 0.5 * (t_in + t_out)
            continue
        # aim just inside, where the proof is (from inside too: the next point is then accepted, not
        # an overshoot to be stepped back from)
        t = t - m / dm - 0.5 * tol
    return t_in, t_out, side, False


def _solve_ray(c, f, phi_f, skey, u, t_hi, settings, tol, guess=None, h0=None, step=None, state=None,
               side0=None):
    """Boundary radius along ``t u`` in ``(0, t_hi]``; returns (t_in, t_out, clipped).

    ``t_in`` is a proven COR (LP feasible) and the LP boundary lies in
    ``[t_in, t_out]``, ``t_out - t_in <= tol``.
    """
    state = {} if state is None else state
    if highs.available():
        if guess is None or not (0 < guess < t_hi):
            guess = 0.5 * t_hi
        h0v = h0 if h0 is not None else _margin(c, f, phi_f, skey, np.zeros(2), settings)[0]
        both = _compiled is not None and skey[0] == "polygon" and _USE_SMALL and _USE_POLYGON_LP
        ti, to, sd, ok = _newton_ray(c, f, phi_f, skey, u, t_hi, settings, tol, guess, h0v, state,
                                     None if both else side0, both=both)
        if ok and both and sd is None:   # no proven point but the CM (t_in = 0): the bracket's ends decide
            sd = side0 if side0 is not None else -1
        if ok and not both:   # one end was measured: the other must hold at the accepted point
            other = _margin(c, f, phi_f, skey, ti * u, settings, -sd, state)[0] if ti > 0 else 1.0
            if other < 0:  # the other end binds: solve for it inside [0, ti]
                ti, to, sd, ok = _newton_ray(c, f, phi_f, skey, u, t_hi, settings, tol, 0.5 * ti, h0v, state, -sd,
                                             0.0, ti)
                if ok and ti > 0 and _margin(c, f, phi_f, skey, ti * u, settings, -sd, state)[0] < 0:
                    ok = False
        if ok:
            if to >= t_hi and ti >= t_hi * (1 - 1e-12):
                return t_hi, t_hi, True
            state["side"] = sd
            return ti, to, False

    def full(t):
        return _margin(c, f, phi_f, skey, t * u, settings, None, state)[:2]

    if guess is None or not (0 < guess < t_hi):
        guess = 0.5 * t_hi
    step = max(step or 0.0, 100 * tol)
    h, side = full(guess)
    while h <= -math.pi and guess > 100 * tol:  # infeasible: no binding end known yet
        guess = max(guess - step, 0.5 * guess)
        step *= 2
        h, side = full(guess)
    if h <= -math.pi:
        h, side = (h0 if h0 is not None else full(0.0)[0]), side
        guess = 0.0
    # bracket around the guess, measuring against the binding end only
    def one(t, sd=side):
        return _margin(c, f, phi_f, skey, t * u, settings, sd, state)[0]

    if h >= 0:
        t_in, h_in = guess, h
        t_out, h_out = None, None
        t = guess
        while t_out is None:
            t = min(t + step, t_hi)
            hv = one(t)
            if hv >= 0:
                t_in, h_in = t, hv
                if t >= t_hi:
                    return t_hi, t_hi, True
                step *= 2
            else:
                t_out, h_out = t, hv
    else:
        t_out, h_out = guess, h
        t_in, h_in = None, None
        t = guess
        while t_in is None:
            t = max(t - step, 0.0)
            hv = one(t) if t > 0 else (h0 if h0 is not None else full(0.0)[0])
            if hv >= 0:
                t_in, h_in = t, hv
            else:
                t_out, h_out = t, hv
                step *= 2
    t_in, t_out = _illinois(one, t_in, h_in, t_out, h_out, tol)
    # the other end of the force interval must not be violated at the accepted vertex
    if t_in > 0 and _margin(c, f, phi_f, skey, t_in * u, settings, -side, state)[0] < 0:
        t_in, t_out = _illinois(lambda t: full(t)[0], 0.0, h0 if h0 is not None else full(0.0)[0],
                                t_out, full(t_out)[0], tol)
        side = -side
    if state is not None:
        state["side"] = side
    return t_in, t_out, False


def _t_max(c, f, a):
    d = abs(float(cross(c, f)))  # distance from the CM to the force line
    return (max(a, a * a / d) * 1.01 + 1e-9 * a) if d > a / 20 else 20.0 * a


def _ring_guess(ang, theta0, radii):
    """Radii at angles ``ang`` from a ring of ``radii`` at uniform angles ``theta0 + 2πi/m``: periodic
    Catmull-Rom interpolation (cubic, exact for quadratics in the angle, where linear
    interpolation is exact for lines only), so the Newton solve of each ray starts within its
    quadratic convergence; where the ring is not smooth (a corner of the locus) it is a guess the
    safeguarded solve corrects like any other."""
    m = len(radii)
    x = np.mod(np.asarray(ang) - theta0, 2 * math.pi) * (m / (2 * math.pi))
    i = np.floor(x).astype(np.int64) % m
    s = x - np.floor(x)
    p0, p1, p2, p3 = radii[(i - 1) % m], radii[i], radii[(i + 1) % m], radii[(i + 2) % m]
    return p1 + 0.5 * s * (p2 - p0 + s * (2 * p0 - 5 * p1 + 4 * p2 - p3 + s * (3 * (p1 - p2) + p3 - p0)))


@lru_cache(maxsize=256)
def _boundary_cached(c, f, skey, n, settings, tol) -> LocusBoundary:
    c = np.array(c)
    f = np.array(f)
    support = _support_from_key(skey)
    a = circumradius(support)
    t_max = _t_max(c, f, a)
    phi_f = math.atan2(f[1], f[0])
    h0 = _margin(c, f, phi_f, skey, np.zeros(2), settings)[0]
    if h0 < 0:
        raise InputError("polygon", "the centre of mass is not an interior COR of this locus "
                                    "(is it on the support boundary?)")
    # start with the ray away from the force line (through the tip region) and sweep ccw
    nrm = perp(f) * (1 if float(c @ perp(f)) < 0 else -1)
    theta0 = math.atan2(nrm[1], nrm[0])
    state = {}

    def sweep(angles, tol=tol, guesses=None):
        radii = np.empty(len(angles))
        clipped = np.zeros(len(angles), dtype=bool)
        prev = []
        for i, th in enumerate(angles):
            u = np.array([math.cos(th), math.sin(th)])
            hi = _ray_limit(c, f, u, t_max)
            if guesses is not None:
                guess, step = guesses[i], 0.02 * a
            elif len(prev) >= 2:
                guess = 2 * prev[-1] - prev[-2]
                step = 0.5 * abs(prev[-1] - prev[-2])
            elif prev:
                guess, step = prev[-1], 0.05 * a
            else:
                guess, step = min(hi, a * a / max(abs(float(cross(c, f))), 1e-9 * a)) * 0.999, 0.05 * a
            guess = min(max(guess, 1e-3 * a), 0.9999 * hi)
            t_in, _, cl = _solve_ray(c, f, phi_f, skey, u, hi, settings, tol * a, guess, h0, step, state,
                                     state.get("side"))
            radii[i] = t_in
            clipped[i] = cl
            prev.append(t_in)
        return radii, clipped

    if n <= 32:
        ang = theta0 + np.arange(n) * (2 * math.pi / n)
        radii, clipped = sweep(ang)
    else:
        # a quarter of the rays at uniform angles; the rest at equal arc length along that ring
        # (blended with angle so that no angular gap gets too wide), started from its radii
        m = n // 4
        ang_c = theta0 + np.arange(m) * (2 * math.pi / m)
        rad_c, clip_c = sweep(ang_c)
        pc = rad_c[:, None] * np.column_stack([np.cos(ang_c), np.sin(ang_c)])
        seg = np.hypot(*(np.roll(pc, -1, axis=0) - pc).T)
        w = 0.85 * seg / seg.sum() + 0.15 / m
        cum = np.concatenate([[0.0], np.cumsum(w)])
        ang_closed = np.append(ang_c, ang_c[0] + 2 * math.pi)
        ang_a = np.interp((np.arange(n - m) + 0.5) / (n - m), cum, ang_closed)
        guesses = _ring_guess(ang_a, theta0, rad_c)
        rad_a, clip_a = sweep(ang_a, tol, guesses)
        ang = np.concatenate([ang_c, ang_a])
        radii = np.concatenate([rad_c, rad_a])
        clipped = np.concatenate([clip_c, clip_a])
    order = np.argsort(np.mod(ang, 2 * math.pi))
    ang = np.mod(ang, 2 * math.pi)[order]
    radii = radii[order]
    clipped = clipped[order]
    pts = radii[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
    return LocusBoundary(pts, radii, ang, clipped)


_SHARED: dict = {}
"""Results shared by equal loci (same polygon, contact, force, rays, tolerance, settings)."""


def _shared(key, name, compute):
    k = (key, name)
    if k not in _SHARED:
        if len(_SHARED) > 1024:
            _SHARED.clear()
        _SHARED[k] = compute()
    return _SHARED[k]


class PolygonLocus(_Base):
    """{COR}_f for a pusher force along ``force_dir`` at ``contact`` on a polygonal support.

    Implements the :class:`primitives.mechanics.locus.CORLocus` interface.

    Parameters
    ----------
    contact : (2,) array_like
        Contact point relative to the CM.
    force_dir : (2,) array_like
        Direction of the pushing force (normalised).
    polygon : shapely Polygon or (n, 2) array_like
        The support region; simple, containing the CM (origin).
    n_rays : int
        Boundary vertices computed for :attr:`polygon` and the derived queries.
    tol : float
        Radial root-finding tolerance relative to the circumradius.
    settings : LPSettings, optional
        LP discretisation (see :mod:`primitives.mechanics.locus.membership`).

    Raises
    ------
    InputError
        Non-finite or degenerate input, contact at the CM, CM outside the
        polygon, self-intersecting polygon.

    Example
    -------
    >>> loc = PolygonLocus((-0.5, -0.5), (0.0, 1.0), [(-1, -1), (1, -1), (1, 1), (-1, 1)], n_rays=32)
    >>> loc.sense
    -1
    >>> bool(loc.contains((0.5, 0.0)))
    True
    """

    def __init__(self, contact, force_dir, polygon, n_rays: int = 128, tol: float = DEFAULT_TOL,
                 settings: LPSettings | None = None):
        c, f, support = _validate(contact, force_dir, polygon)
        if isinstance(support, Disk):
            raise InputError("polygon", "PolygonLocus needs a polygon; use cor_locus() for a disk")
        d = object.__setattr__
        d(self, "contact", c)
        d(self, "force_dir", f)
        d(self, "support", support)
        d(self, "n_rays", int(n_rays))
        d(self, "tol", float(tol))
        d(self, "settings", settings or LPSettings())
        d(self, "_key", (tuple(c), tuple(f), support_key(support)))

    def __setattr__(self, name, value):
        raise AttributeError("PolygonLocus is immutable")

    def __repr__(self):
        return (f"PolygonLocus(contact={self.contact.tolist()}, force_dir={self.force_dir.tolist()}, "
                f"polygon with {len(self.support.exterior.coords) - 1} vertices)")

    # ------------------------------------------------------------ basics
    @property
    def scale(self) -> float:
        """Circumradius of the support about the CM (the part size)."""
        return circumradius(self.support)

    @property
    def unbounded(self) -> bool:
        """True when the force line passes through the CM (pure translation is possible)."""
        return abs(float(cross(self.contact, self.force_dir))) <= 1e-12 * self.scale

    @property
    def sense(self) -> int:
        """Rotation sense of every COR of the locus: ``sign(c x f)`` (moments about the COR)."""
        if self.unbounded:
            return 0
        m = float(cross(self.contact, self.force_dir))
        return 1 if m > 0 else -1

    def _compute(self, n: int, settings: LPSettings) -> LocusBoundary:
        c, f, skey = self._key
        return _boundary_cached(c, f, skey, int(n), settings, self.tol)

    def boundary_data(self, n: int | None = None) -> LocusBoundary:
        """The raw boundary computation (radii, angles, clip flags)."""
        return self._compute(n or self.n_rays, self.settings)

    def boundary(self, n: int = 256) -> np.ndarray:
        """``(n, 2)`` counter-clockwise ring of proven CORs on (within ``tol`` + :attr:`error` of) the boundary.

        ``n`` rays at uniform angles about the CM; ``n`` equal to ``n_rays``
        reuses the cached computation.
        """
        return self._compute(int(n), self.settings).points.copy()

    @cached_property
    def polygon(self) -> Polygon:
        """Shapely polygon of the boundary with ``n_rays`` vertices (inner approximation)."""
        return Polygon(self.boundary(self.n_rays))

    # ------------------------------------------------------------ error
    @property
    def _ckey(self):
        return (self._key, self.n_rays, self.tol, self.settings)

    @cached_property
    def error(self) -> float:
        """Estimated distance by which the raw boundary may lie inside the true locus.

        ``(4/3) max delta + tol + chord``, with ``delta`` the radial change on
        every 8th ray when the LP samples are doubled (Richardson for an
        ``O(N^-2)`` error) and ``chord`` the polygon's estimated sagitta.
        """
        return _shared(self._ckey, "error", self._compute_error)

    def _compute_error(self) -> float:
        c, f, skey = self._key
        b = self.boundary_data()
        idx = np.arange(0, len(b.angles), 8)
        phi_f = math.atan2(f[1], f[0])
        fine = self.settings.doubled()
        a = self.scale
        delta = 0.0
        for i in idx:
            if b.clipped[i]:
                continue
            u = np.array([math.cos(b.angles[i]), math.sin(b.angles[i])])
            hi = _ray_limit(np.array(c), np.array(f), u, b.radii[i] + 0.1 * a)
            t_in, _, _ = _solve_ray(np.array(c), np.array(f), phi_f, skey, u, hi, fine, self.tol * a, b.radii[i],
                                    None, 1e-3 * a)
            delta = max(delta, t_in - b.radii[i])
        return (4.0 / 3.0) * max(delta, 0.0) + self.tol * a + self.chord_error

    @cached_property
    def chord_error(self) -> float:
        """Estimated sagitta of the boundary polygon (max over vertex triples of a quarter of
        the middle vertex's distance to its neighbours' chord)."""
        p = self.boundary_data().points
        a, b, m = np.roll(p, 1, axis=0), np.roll(p, -1, axis=0), p
        ch = b - a
        L = np.hypot(ch[:, 0], ch[:, 1])
        dist = np.abs(cross(ch, m - a)) / np.where(L > 0, L, 1.0)
        return float(np.max(dist) / 4.0)

    def outer(self, margin: float | None = None) -> Polygon:
        """A region containing the locus: the boundary polygon buffered by ``margin``
        (default ``2 * error``, twice the convergence estimate)."""
        m = 2.0 * self.error if margin is None else float(margin)
        return self.polygon.buffer(m, quad_segs=8)

    # ------------------------------------------------------------ queries
    def contains(self, points):
        """Membership of points in the boundary polygon (vectorised; a (2,) point gives a bool).

        This is the computed inner approximation: a point within :attr:`error`
        outside it may still be a COR. Use :meth:`contains_lp` for a proof and
        :meth:`outer` for a conservative region.
        """
        p = np.asarray(points, dtype=float)
        single = p.ndim == 1
        p = p.reshape(-1, 2)
        res = shapely.intersects_xy(self.polygon, p[:, 0], p[:, 1])
        return bool(res[0]) if single else res

    def contains_lp(self, points):
        """LP membership (a True is a proof; vectorised, one LP per point)."""
        p = np.asarray(points, dtype=float)
        res = lp_contains_many(self.contact, self.force_dir, self.support, p.reshape(-1, 2),
                               self.settings.n_boundary, self.settings.n_friction)
        return bool(res[0]) if p.ndim == 1 else res

    def _margin_at(self, r, settings=None) -> float:
        c, f, skey = self._key
        return _margin(np.array(c), np.array(f), math.atan2(f[1], f[0]), skey, np.asarray(r, float),
                       settings or self.settings)[0]

    def _ray_radius(self, theta: float, guess: float | None = None) -> float:
        c, f, skey = self._key
        c = np.array(c)
        f = np.array(f)
        a = self.scale
        u = np.array([math.cos(theta), math.sin(theta)])
        st = self.__dict__.setdefault("_ray_state", {})
        t_in, _, _ = _solve_ray(c, f, math.atan2(f[1], f[0]), skey, u, _ray_limit(c, f, u, _t_max(c, f, a)),
                                self.settings, self.tol * a, guess, None, 1e-3 * a, st, st.get("side"))
        return t_in

    def _refine_max(self, score, iters: int = 12) -> tuple[float, np.ndarray]:
        """Golden-section refinement over the ray angle of ``score(point)`` around the best vertex."""
        b = self.boundary_data()
        vals = score(b.points)
        k = int(np.argmax(vals))
        step = 2 * math.pi / len(b.angles)
        lo, hi = b.angles[k] - step, b.angles[k] + step
        best_v, best_p = float(vals[k]), b.points[k].copy()
        g = (math.sqrt(5) - 1) / 2
        cache = {}

        def ev(th):
            if th not in cache:
                rad = self._ray_radius(th, b.radii[k])
                p = rad * np.array([math.cos(th), math.sin(th)])
                cache[th] = (float(score(p[None, :])[0]), p)
            return cache[th]

        x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
        for _ in range(iters):
            if ev(x1)[0] >= ev(x2)[0]:
                hi, x2 = x2, x1
                x1 = hi - g * (hi - lo)
            else:
                lo, x1 = x1, x2
                x2 = lo + g * (hi - lo)
        for v, p in cache.values():
            if v > best_v:
                best_v, best_p = v, p
        return best_v, best_p

    @cached_property
    def tip(self) -> np.ndarray:
        """The COR farthest from the CM (refined by golden section over the ray angle);
        inf-valued when :attr:`unbounded`."""
        if self.unbounded:
            return np.array([math.inf, math.inf])
        return _shared(self._ckey, "tip",
                       lambda: self._refine_max(lambda q: np.hypot(q[:, 0], q[:, 1]))[1]).copy()

    def maximize(self, fn_or_weights) -> LocusExtreme:
        """Maximum of ``w . r`` (or a vectorised ``fn((n, 2)) -> (n,)``) over the locus, with a proven argmax.

        Boundary vertices, then golden-section refinement over the ray angle
        around the best one. For weights ``w`` the true maximum exceeds
        ``value`` by at most ``error * |w|`` (reported in ``error``); for a
        function, ``error`` is the distance bound :attr:`error` itself.
        """
        if self.unbounded:
            raise InputError("force_dir", "the locus is unbounded (force line through the CM)")
        if callable(fn_or_weights):
            score = lambda q: _apply(fn_or_weights, q)  # noqa: E731
            err = self.error
        else:
            w = check_point(fn_or_weights, "weights")
            score = lambda q: q @ w  # noqa: E731
            err = self.error * float(np.hypot(*w))
        v, p = self._refine_max(score)
        return LocusExtreme(v, p, err)

    def line_intervals(self, point, direction) -> list[tuple[float, float]]:
        """Parameter intervals ``[t0, t1]`` where ``point + t direction`` is in the locus.

        Found on the padded boundary polygon (:meth:`outer`), then each end
        refined by a safeguarded Newton iteration on the LP margin to ``tol``;
        the returned ends are proven CORs (inward error, at most about ``tol``
        plus the discretisation part of :attr:`error`).
        """
        p0 = check_point(point, "point")
        dvec = check_point(direction, "direction")
        nd = float(np.hypot(*dvec))
        if nd == 0:
            raise InputError("direction", "must be non-zero")
        a = self.scale
        big = 50.0 * a / nd + float(np.hypot(*p0)) / nd
        line = LineString([p0 - big * dvec, p0 + big * dvec])
        inter = self.outer(2.0 * self.error + 2 * self.tol * a).intersection(line)
        segs = [inter] if inter.geom_type == "LineString" else list(getattr(inter, "geoms", []))
        out = []
        for seg in segs:
            if seg.is_empty or seg.length == 0:
                continue
            q = np.asarray(seg.coords)
            ts = sorted(float((x - p0) @ dvec) / nd ** 2 for x in q[[0, -1]])
            t0, t1 = self._refine_end(p0, dvec, ts[0], ts[1])
            if t0 is not None:
                out.append((t0, t1))
        return out

    def _refine_end(self, p0, dvec, ta, tb):
        """Shrink the outer bracket ``[ta, tb]`` to proven-inside ends (safeguarded Newton on the margin)."""
        c, f, skey = self._key
        c = np.array(c)
        f = np.array(f)
        phi_f = math.atan2(f[1], f[0])
        tol = self.tol * self.scale / float(np.hypot(*dvec))
        state = self.__dict__.setdefault("_ray_state", {})

        def fun(t):
            m, _, dm = _margin(c, f, phi_f, skey, p0 + t * dvec, self.settings, None, state, dvec)
            return m, dm

        mid = None
        for t in np.linspace(ta, tb, 9)[1:-1]:
            if fun(float(t))[0] >= 0:
                mid = float(t)
                break
        if mid is None:
            return None, None
        pad = (2.0 * self.error + 2 * self.tol * self.scale) / float(np.hypot(*dvec))
        ends = []
        for out_t in (ta, tb):
            t_in, t_out = mid, out_t
            t = out_t + math.copysign(min(1.5 * pad, 0.5 * abs(out_t - mid)), mid - out_t)
            for _ in range(60):
                if abs(t_out - t_in) <= tol:
                    break
                if not (min(t_in, t_out) < t < max(t_in, t_out)):
                    t = 0.5 * (t_in + t_out)
                m, dm = fun(t)
                if m >= 0:
                    t_in = t
                    if dm is not None and dm != 0 and -m / dm * math.copysign(1.0, t_out - t_in) >= 0 \
                            and abs(m / dm) <= tol:
                        break
                else:
                    t_out = t
                if m <= -math.pi or dm is None or dm == 0:
                    t = 0.5 * (t_in + t_out)
                    continue
                t = t - m / dm - (0.5 * tol * math.copysign(1.0, t_out - t_in) if m < 0 else 0.0)
            ends.append(float(t_in))
        return ends[0], ends[1]

    def support_for(self, r):
        """A support distribution on the polygon making ``r`` the COR (see :func:`cor_lp.support_for_lp`)."""
        return support_for_lp(self, r, self.settings.n_boundary, self.settings.n_friction)
