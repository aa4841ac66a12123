r"""Guaranteed spiral herding of a disk by a point pusher (paper section 6).

A point pusher circles a goal with a slowly shrinking radius. A disk (radius
``a``, unknown support distribution, pusher friction in ``[mu_min, mu_max]``)
somewhere inside the first circle is bumped, again and again, towards the
centre -- provided the spiral never shrinks too fast.

Critical radius (section 6.3)
-----------------------------
At collision parameter ``β`` let the pusher move on a circle of radius ``R``
about ``PC``, which lies directly below the contact, at distance ``R`` from
the line of motion. The disk is pushed *into* the circle (``β`` grows) iff
every possible COR lies left of the critical line through ``PC`` and the CM.
The line from the CM through a COR ``r`` meets the sticking line
``x = -a cos β`` at height ``-a cos β · y_r / x_r``, so the condition is
``R ≥ a sin β + a cos β · y_r / x_r`` -- exactly the advance rate ``dx/dβ`` of
eq. 19. Hence

    ``r*(β) = max over the COR sketch of dx/dβ``,

which equals the distance from the line of motion to the lower end of the
sticking locus when (as the paper states, and the tests check) the maximum is
at that end. This is :func:`critical_radius`. ``β*(r)`` is its inverse and
``d*(r) = a(1 - sin β*(r))`` (eq. 31). To stay sound even if ``r*`` were not
monotone, ``β*(r)`` is defined from the non-increasing envelope
``sup_{β' ≥ β} r*(β')`` (the encounter only ever increases ``β``).

Limiting radius (section 6.4)
-----------------------------
``b_∞ = r*(β → π/2)`` (:func:`limiting_radius`), extrapolated linearly from
``β = π/2 - 1e-7`` (``r* - b_∞`` is linear in ``π/2 - β`` there). Eq. 32 says
``a(1 + μ)`` for ``μ ≤ 1`` and ``2a`` beyond; the tests compare.

Schedules (section 6.5)
-----------------------
``b_n`` is the pusher radius at the start of revolution ``n``; during
revolution ``n`` the radius decreases (linearly in angle) from ``b_n`` to
``b_{n+1}``. Write ``g_n = b_{n-1} - b_n`` (the gap: a disk left tangent inside
revolution ``n-1`` meets the pusher of revolution ``n`` at a distance at most
``g_n`` from its outer edge; in revolution 1 at most ``b_1 - b_2``).

* ``kind="too_fast"`` (eq. 33): ``g_n = d*(b_n)``, solved as the scalar
  equation ``g = d*(b_{n-1} - g)``. Not guaranteed (the radius drops below
  ``b_n`` during the revolution).
* ``kind="too_slow"`` (eq. 34, sound form): the paper's recursion
  ``b_n = b_{n-1} - d*(b_{n+1})`` is second order and implicit. We solve,
  for each ``n``, the first-order implicit equation

      ``g_n = d*(b_{n-1} - (2 + L) g_n)``      (``L = lookahead``, default 0)

  by bisection (``g ↦ g - d*(b_{n-1} - (2+L) g)`` is increasing because ``d*``
  is non-decreasing in ``r``, so the root is unique).

**Proof that the too-slow schedule guarantees localization** (in the paper's
model: the pusher is locally on a circle of radius equal to its distance from
the spiral centre, and the straight-line gap relation eq. 31 is used; on a
circle ``1 - sin β = (d/a)(R - a + d/2)/R ≤ d/a`` for ``d ≤ 2a``, so eq. 31 is
conservative):

1. *Steps shrink.* If ``b' < b`` then the root for ``b'`` is not larger than
   the root for ``b``, because the right-hand side ``d*(b - m g)`` decreases
   pointwise when ``b`` decreases. So ``g_{n+1} ≤ g_n``.
2. *Radii during revolution n.* The radius during revolution ``n`` lies in
   ``[b_{n+1}, b_n]`` and in the next ``L`` revolutions in
   ``[b_{n+1+L}, b_{n+1}]``. By 1, ``b_{n+1+L} ≥ b_n - (1 + L) g_n =
   b_{n-1} - (2 + L) g_n``.
3. *The step never exceeds d\*.* ``d*`` is non-decreasing, so for every radius
   ``ρ`` the pusher takes during revolution ``n`` (and the ``L`` following
   ones) ``d*(ρ) ≥ d*(b_{n-1} - (2+L) g_n) = g_n``. The gap at angle fraction
   ``u`` of revolution ``n`` is ``(1-u) g_n + u g_{n+1} ≤ g_n``.
4. *No loss.* An encounter starting in revolution ``n`` starts with
   ``β_0 ≥ β*(ρ)`` for every such ``ρ``, i.e. ``r̄*(β_0) ≤ ρ``. While in
   contact ``β`` only increases (each instant ``r*(β) ≤ r̄*(β_0) ≤ ρ``), so
   the disk is pushed in, reaches ``β = π/2`` and is left tangent inside the
   path; it is never pushed out. With ``L ≥ 1`` this holds even if an
   encounter lasts up to ``L`` further revolutions (the paper argues less than
   half a revolution, figure 6-6).

The tests check property 3 independently of the interpolated ``d*`` (with
``critical_radius`` evaluated from the sketch) on a sample of revolutions.
:class:`SpiralHerd` solves ``g (1 + ε) = d*(b - (3 + ε) g)`` (``L = 1``,
``ε = 0.01``): its polyline path deviates from the nominal radius by at most
``ε g / 2``, which can widen the gap by that much and lower the radius by
that much; both are covered by the margin.

The model's limits: the pusher's instantaneous centre of curvature is taken
to be the spiral centre (for a slowly shrinking spiral the two differ by a
fraction of the step), and the disk is assumed to be left tangent inside the
path (quasi-static, as in the paper).

What the tests established about the paper's formulas here is in ``docs/findings.md``
(section "Spiral herding").

References
----------
Peshkin, M. A. and Sanderson, A. C., *The Motion of a Pushed, Sliding Object,
Part 2: Contact Friction*, 1986, section 6 (eqs. 31-34, figures 6-4 and 6-7).
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from functools import lru_cache
from typing import ClassVar

import numpy as np
import shapely
from shapely.geometry import LineString

from ..contract import Belief, Bound, ErrorDirection, Guarantee, Outcome, Status
from ..errors import InputError
from ..geometry import check_finite, check_mu, check_point, check_positive
from .push_aside import encounter_range
from .rates import _HALF_PI, _U_MIN, BETA_MIN, _disk_sketch, rate_table

__all__ = [
    "critical_radius",
    "critical_beta",
    "critical_distance",
    "limiting_radius",
    "eq32",
    "herding_radii",
    "revolutions_to",
    "approach_exponent",
    "spiral_gap",
    "SpiralHerd",
]


def eq32(mu_c, radius: float = 1.0) -> float:
    """The paper's limiting radius (eq. 32): ``a(1 + μ_c)`` for ``μ_c ≤ 1``, ``2a`` beyond."""
    lo, hi = check_mu(mu_c)
    return radius * (1.0 + min(hi, 1.0))


def critical_radius(beta, mu_c, radius):
    """Critical radius ``r*(β)`` (section 6.3, figure 6-4): vectorised over ``beta``.

    The smallest pusher-circle radius for which, at collision parameter
    ``β``, every possible COR pushes the disk into the circle: the maximum of
    ``dx/dβ`` (eq. 19) over the COR sketch -- the distance from the line of
    motion to the exact lower end of the sticking locus when the maximum lies
    there (checked in the tests).

    Parameters
    ----------
    beta : float or array
        Collision parameters in ``[BETA_MIN, π/2)``.
    mu_c : float or (float, float)
        Pusher-disk friction (a number ``m`` means ``[0, m]``).
    radius : float
        Disk radius ``a``.

    Returns
    -------
    float or ndarray
        ``r*`` in length units (exact numeric, sketch tolerance 1e-9·a).

    Raises
    ------
    InputError
        Bad radius or friction, or ``β`` outside ``[BETA_MIN, π/2)``.

    Examples
    --------
    Nearly grazing (``β`` close to π/2) the circle must be at least about ``a sin β``
    wide, and friction widens it:

    >>> import math
    >>> r = critical_radius(1.5, 0.25, 1.0)
    >>> bool(r >= math.sin(1.5)), bool(r > critical_radius(1.5, 0.0, 1.0))
    (True, True)
    """
    lo, hi = check_mu(mu_c)
    a = check_positive(radius, "radius")
    b = np.asarray(beta, dtype=float)
    if not np.all(np.isfinite(b)):
        raise InputError("beta", "must be finite")
    if np.any(b < BETA_MIN) or np.any(b >= _HALF_PI):
        raise InputError("beta", f"collision parameters must lie in [{BETA_MIN}, pi/2)")
    out = np.array([_advance_max(float(x), lo, hi) for x in b.reshape(-1)]).reshape(b.shape)
    out = a * out
    return float(out) if out.ndim == 0 else out


def _advance_max(beta: float, lo: float, hi: float) -> float:
    """``r*`` for a unit disk: the distance from the line of motion to the exact lower end of the sticking locus,
    merged with the frictionless translation when ``lo == 0`` (the whole-sketch maximum, see
    :func:`primitives.disk.rates.sketch_rates`)."""
    sb = math.sin(beta)
    if hi == 0.0:
        return 1.0 / sb
    st = _disk_sketch(beta, lo, hi).stick
    if st is None:
        raise RuntimeError(f"empty sticking locus at beta={beta}")
    v = sb - float(st[0])
    return max(v, 1.0 / sb) if lo == 0.0 else v


@lru_cache(maxsize=64)
def _limit(lo: float, hi: float) -> float:
    u1, u2 = _U_MIN, 2 * _U_MIN
    r1 = _advance_max(_HALF_PI - u1, lo, hi)
    r2 = _advance_max(_HALF_PI - u2, lo, hi)
    return r1 - (r2 - r1) * u1 / (u2 - u1)


def limiting_radius(mu_c, radius) -> float:
    """Limiting radius ``b_∞ = r*(β → π/2)`` (section 6.4), from the COR sketch.

    Compare eq. 32 (:func:`eq32`). Length units.

    Examples
    --------
    Without friction the disk is herded down to its own radius; with friction the
    exact limit stays within eq. 32's ``a(1 + μ)``:

    >>> round(limiting_radius(0.0, 1.0), 9)
    1.0
    >>> limiting_radius(0.25, 1.0) <= eq32(0.25, 1.0) + 1e-9
    True
    """
    lo, hi = check_mu(mu_c)
    a = check_positive(radius, "radius")
    return a * _limit(lo, hi)


# ----------------------------------------------------------------------------- d*(r) tables
_X_PAD = math.log1p(-4e-4)


@dataclass(frozen=True, eq=False)
class _DStar:
    """Conservative ``d*(r)`` for a unit disk on a dense log-log grid."""

    b_inf: float
    r_min: float           # smallest tabulated envelope radius (d* = d_min there)
    r_max: float
    X: np.ndarray          # log(r - b_inf), increasing
    Y: np.ndarray          # log(d*) (conservative, i.e. padded down)
    err: float             # max relative pad used

    def __call__(self, r: float) -> float:
        if r <= self.r_min:
            return 0.0
        if r >= self.r_max:
            return float(math.exp(self.Y[-1]))
        x = math.log(r - self.b_inf) + _X_PAD
        if x <= self.X[0]:
            return 0.0
        return math.exp(float(np.interp(x, self.X, self.Y)))


@lru_cache(maxsize=64)
def _dstar(lo: float, hi: float) -> _DStar:
    from scipy.interpolate import PchipInterpolator

    t = rate_table(lo, hi)
    b = t.beta
    r = t.values["advance_max"].copy()
    # non-increasing envelope from the right: sup over β' >= β
    env = np.maximum.accumulate(r[::-1])[::-1]
    binf = _limit(lo, hi)
    d = 1.0 - np.sin(b)
    # strictly decreasing envelope: drop nodes on flats, keeping the larger-β end
    keep = np.ones(len(b), bool)
    keep[:-1] = env[:-1] > env[1:]
    b, env, d = b[keep], env[keep], d[keep]
    X = np.log(np.maximum(env - binf, 1e-300))[::-1]
    Y = np.log(d)[::-1]
    full = PchipInterpolator(X, Y)
    half = PchipInterpolator(X[::2], Y[::2]) if len(X) > 6 else full
    Xd = np.linspace(X[0], X[-1], 6000)
    yf, yh = full(Xd), half(Xd)
    # pad down by the full/half disagreement (an over-estimate of the full-grid
    # error) and by the error of linear interpolation on the dense grid
    lin_err = np.zeros_like(Xd)
    mids = 0.5 * (Xd[1:] + Xd[:-1])
    lin_err[1:] = np.abs(full(mids) - 0.5 * (yf[1:] + yf[:-1]))
    lin_err[:-1] = np.maximum(lin_err[:-1], lin_err[1:])
    # The full/half disagreement is an estimate, not a bound: a dense independent check against the
    # sketch (170 radii per friction in [0.1, 2]) found the inverse too generous by up to 1.1e-4 of
    # r - b_inf where the node spacing changes. The lookup therefore also shrinks r - b_inf by
    # _X_PAD (4e-4, i.e. it uses a slightly smaller radius: a smaller, safe d*).
    Yc = np.minimum(yf, yh) - 2.0 * np.abs(yf - yh) - 2 * lin_err - 1e-9
    return _DStar(binf, float(env[-1]), float(env[0]), Xd, Yc, float(np.max(np.abs(yf - yh))))


def critical_beta(r, mu_c, radius):
    """``β*(r)``: the smallest collision parameter from which a pusher circle of radius ``r``
    still guarantees the disk is pushed in (inverse of the envelope of :func:`critical_radius`).

    Vectorised over ``r``; ``π/2`` for ``r ≤ b_∞`` (no collision is safe).
    Conservative: the returned ``β*`` is never smaller than the exact one (up
    to the stated interpolation error, padded).
    """
    d = critical_distance(r, mu_c, radius)
    a = check_positive(radius, "radius")
    return np.arcsin(np.clip(1.0 - np.asarray(d) / a, -1.0, 1.0))


def critical_distance(r, mu_c, radius):
    """``d*(r) = a(1 - sin β*(r))`` (eq. 31): the largest distance of the pusher from the
    disk's edge for which a circle of radius ``r`` still guarantees localization.

    Vectorised over ``r``; 0 for ``r ≤ b_∞``; padded down (conservative).
    """
    lo, hi = check_mu(mu_c)
    a = check_positive(radius, "radius")
    ds = _dstar(lo, hi)
    rr = np.asarray(r, dtype=float) / a
    out = np.array([ds(float(x)) for x in rr.reshape(-1)]).reshape(rr.shape) * a
    return float(out) if out.ndim == 0 else out


def _solve_step(ds: _DStar, b_prev: float, m: float, hi: float | None = None, eps: float = 0.0) -> float:
    """Largest ``g`` (to 1e-14 relative) with ``g (1 + eps) <= d*(b_prev - (m + eps) g)``.

    ``g - d*(b_prev - m g)`` is increasing in ``g`` (``d*`` is non-decreasing),
    so the root is unique; Brent's method finds it and the result is nudged to
    the sound side (where ``g <= d*``). ``hi`` is an upper bracket (the
    previous step: steps shrink).
    """
    from scipy.optimize import brentq

    top = max((b_prev - ds.r_min) / (m + eps), 0.0)
    if top <= 0.0:
        return 0.0
    hi = top if hi is None else min(hi * (1 + 1e-9) + 1e-300, top)

    def f(g):
        return g * (1.0 + eps) - ds(b_prev - (m + eps) * g)

    if f(hi) <= 0.0:
        hi = top
        if f(hi) <= 0.0:
            return hi
    tol = 1e-14 * max(1.0, b_prev)
    g = brentq(f, 0.0, hi, xtol=tol, rtol=1e-15)
    while g > 0.0 and f(g) > 0.0:
        g = max(g - 2 * tol, 0.0)
    return g


def herding_radii(mu_c, radius, start_radius, final_radius, kind: str = "too_slow", lookahead: int = 0,
                  max_revolutions: int = 1_000_000, rel_margin: float = 0.0) -> np.ndarray:
    """Radius ``b_n`` of each revolution ``n = 1, 2, ...`` of a herding spiral (section 6.5).

    Parameters
    ----------
    mu_c : float or (float, float)
        Pusher-disk friction.
    radius : float
        Disk radius ``a``.
    start_radius : float
        ``b_1``.
    final_radius : float
        Stop at the first ``b_n ≤ final_radius`` (must exceed ``b_∞``).
    kind : {"too_slow", "too_fast"}
        ``"too_slow"``: the sound form of eq. 34 (module docstring, with the
        proof); ``"too_fast"``: eq. 33 (not guaranteed).
    lookahead : int
        Extra revolutions an encounter may last (too-slow only); 0 is the paper's
        setting.
    max_revolutions : int
        Safety cap.
    rel_margin : float
        Too-slow only: solve ``g (1 + ε) = d*(b_{n-1} - (2 + L + ε) g)``
        instead, leaving room for a path that deviates from the nominal radius
        by up to ``ε g / 2`` (the polyline of :class:`SpiralHerd`).

    Returns
    -------
    ndarray
        ``[b_1, b_2, ..., b_N]`` with ``b_N ≤ final_radius < b_{N-1}``.

    Raises
    ------
    InputError
        Non-positive radii, ``start_radius ≤ final_radius``, ``final_radius ≤ b_∞``,
        unknown ``kind``, or more than ``max_revolutions`` revolutions.

    Examples
    --------
    >>> b = herding_radii(0.25, 1.0, 100.0, 2.0)
    >>> float(b[0]), bool(b[-1] <= 2.0)   # from the start radius down to the final one
    (100.0, True)
    """
    lo, hi = check_mu(mu_c)
    a = check_positive(radius, "radius")
    b1 = check_positive(start_radius, "start_radius")
    bf = check_positive(final_radius, "final_radius")
    if b1 <= bf:
        raise InputError("start_radius", f"must be larger than final_radius ({b1} <= {bf})")
    if kind not in ("too_slow", "too_fast"):
        raise InputError("kind", f"must be 'too_slow' or 'too_fast', got {kind!r}")
    lookahead = int(lookahead)
    if lookahead < 0:
        raise InputError("lookahead", f"must be >= 0, got {lookahead}")
    ds = _dstar(lo, hi)
    binf = ds.b_inf * a
    if bf <= binf:
        raise InputError("final_radius", f"must exceed the limiting radius b_inf = {binf:.9g} "
                         f"for mu_c in [{lo}, {hi}] and disk radius {a} (eq. 32: {eq32((lo, hi), a):.9g})")
    if bf <= ds.r_min * a:
        raise InputError("final_radius", f"{bf} is within the untabulated range just above b_inf = {binf:.9g};"
                         f" use a final radius above {ds.r_min * a:.9g}")
    m = 1.0 if kind == "too_fast" else 2.0 + lookahead
    eps = 0.0 if kind == "too_fast" else float(check_finite(rel_margin, "rel_margin"))
    if eps < 0:
        raise InputError("rel_margin", f"must be >= 0, got {eps}")
    out = [b1 / a]
    b = b1 / a
    f = bf / a
    g = None
    while b > f:
        g = _solve_step(ds, b, m, g, eps)
        if g <= 0.0:
            raise InputError("final_radius", "the spiral cannot shrink any further at this radius")
        b = b - g
        out.append(b)
        if len(out) > max_revolutions:
            raise InputError("final_radius", f"more than {max_revolutions} revolutions are needed")
    return np.array(out) * a


def revolutions_to(b, mu_c, radius, start_radius, kind: str = "too_slow") -> int:
    """Number of revolutions ``n`` after which the spiral radius ``b_n`` first is ``≤ b``
    (``b_∞ < b < b_1``); ``b_1`` is revolution 1."""
    return int(len(herding_radii(mu_c, radius, start_radius, b, kind=kind)))


def approach_exponent(radii: np.ndarray, b_inf: float, window: tuple[int, int]) -> float:
    """Least-squares slope ``p`` of ``log(b_n - b_∞)`` against ``log n`` over ``n ∈ window``:
    ``b_n - b_∞ ~ n^p`` (the paper reports ``p ≈ -1.6``)."""
    n = np.arange(1, len(radii) + 1)
    sel = (n >= window[0]) & (n <= window[1]) & (radii > b_inf)
    if sel.sum() < 3:
        raise InputError("window", f"fewer than 3 revolutions in {window}")
    return float(np.polyfit(np.log(n[sel]), np.log(radii[sel] - b_inf), 1)[0])


def spiral_gap(mu_c, radius, start_radius, final_radius) -> dict:
    """Revolutions needed by the too-fast and too-slow spirals, and their ratio."""
    fast = herding_radii(mu_c, radius, start_radius, final_radius, kind="too_fast")
    slow = herding_radii(mu_c, radius, start_radius, final_radius, kind="too_slow")
    return {"too_fast": len(fast), "too_slow": len(slow), "ratio": len(slow) / len(fast)}


# ----------------------------------------------------------------------------- the primitive
def _spiral_points(center, radii, final_turn: float, sag) -> np.ndarray:
    """Polyline of the spiral: radius linear in angle from b_n to b_{n+1} in revolution n,
    then ``final_turn`` radians at the last radius. Vertices lie on the nominal spiral, so the
    chords stay inside it by at most ``sag[n]`` in revolution n (``sag[-1]`` on the final circle)."""
    pts = []
    phi0 = 0.0
    sag = np.broadcast_to(np.asarray(sag, dtype=float), (len(radii),))
    for n in range(len(radii) - 1):
        R0, R1 = radii[n], radii[n + 1]
        m = max(16, int(math.ceil(math.pi / math.acos(max(1.0 - sag[n] / R0, -1.0)))))
        u = np.arange(m) / m
        R = R0 + (R1 - R0) * u
        ph = phi0 + 2 * math.pi * u
        pts.append(np.stack([R * np.cos(ph), R * np.sin(ph)], axis=1))
    Rf = radii[-1]
    per = max(16, int(math.ceil(math.pi / math.acos(max(1.0 - sag[-1] / Rf, -1.0)))))
    m = max(16, int(math.ceil(per * final_turn / (2 * math.pi))))
    ph = np.linspace(0.0, final_turn, m + 1)
    pts.append(np.stack([Rf * np.cos(ph), Rf * np.sin(ph)], axis=1))
    return np.concatenate(pts) + np.asarray(center)[None, :]


@dataclass(frozen=True)
class SpiralHerd:
    """Spiral herding of a disk towards ``center`` (section 6), too-slow schedule.

    Parameters
    ----------
    center : (float, float)
        Spiral centre, world frame.
    start_radius : float
        Pusher radius of the first revolution (the disk must lie inside it).
    final_radius : float
        Pusher radius of the last revolution (> ``b_∞``).
    mu_c : float or (float, float)
        Friction interval the schedule is designed for (a number ``m`` means ``[0, m]``).

    Notes
    -----
    The pusher path: revolutions ``n = 1 .. N-1`` with radius linear in angle
    from ``b_n`` to ``b_{n+1}`` (too-slow schedule, ``lookahead=1``, clamped so
    ``b_N = final_radius``), then one full circle at ``final_radius`` followed by
    ``final_turn`` more (enough for an encounter started at the very end of the
    circle to finish: the guaranteed maximum encounter length at ``β*(b_N)``
    over ``b_N - a``, plus margin). The polyline follows the spiral to
    ``1e-3 a``.

    **Guaranteed final belief**: the disk's centre lies in the closed disk of
    radius ``final_radius - a`` about ``center`` (every disk still crossing
    the final circle is hit during it and left tangent inside it). It holds in
    the paper's section-6 model (see the module docstring), for every support
    distribution and every friction in ``mu_c``; ``apply`` refuses a belief
    whose friction interval is not inside ``mu_c``.
    """

    center: tuple[float, float]
    start_radius: float
    final_radius: float
    mu_c: tuple[float, float]
    family: ClassVar[str] = "spiral_herd"
    lookahead: ClassVar[int] = 1
    rel_margin: ClassVar[float] = 0.01

    def __post_init__(self):
        c = check_point(self.center, "center")
        object.__setattr__(self, "center", (float(c[0]), float(c[1])))
        s = check_positive(self.start_radius, "start_radius")
        f = check_positive(self.final_radius, "final_radius")
        if s <= f:
            raise InputError("start_radius", f"must be larger than final_radius ({s} <= {f})")
        object.__setattr__(self, "start_radius", s)
        object.__setattr__(self, "final_radius", f)
        object.__setattr__(self, "mu_c", check_mu(self.mu_c))

    def params(self) -> dict:
        return {"center": list(self.center), "start_radius": self.start_radius,
                "final_radius": self.final_radius, "mu_c": list(self.mu_c)}

    def schedule(self, radius: float) -> np.ndarray:
        """Revolution radii ``b_1 .. b_N`` for a disk of ``radius`` (``b_N = final_radius``)."""
        a = check_positive(radius, "radius")
        binf = limiting_radius(self.mu_c, a)
        if self.final_radius <= binf:
            raise InputError("final_radius", f"must exceed the limiting radius b_inf = {binf:.9g} for mu_c in "
                             f"[{self.mu_c[0]}, {self.mu_c[1]}] and disk radius {a} "
                             f"(eq. 32: {eq32(self.mu_c, a):.9g})")
        b = herding_radii(self.mu_c, a, self.start_radius, self.final_radius, kind="too_slow",
                          lookahead=self.lookahead, rel_margin=self.rel_margin)
        b = b.copy()
        b[-1] = self.final_radius  # clamping the last radius up only shortens the last step
        return b

    def final_turn(self, radius: float) -> float:
        """Extra angle after the final full circle (radians)."""
        a = radius
        d = float(critical_distance(self.final_radius, self.mu_c, a))
        beta = math.asin(min(max(1.0 - d / a, BETA_MIN), 1.0))
        if beta >= _HALF_PI - 1e-12:
            return 2 * math.pi
        x = float(encounter_range(beta, self.mu_c, a)[1])
        return min(2 * math.pi, 2.0 * x / max(self.final_radius - a, 1e-9 * a) + 0.1)

    def _sags(self, radius: float) -> np.ndarray:
        """Chord sag allowed in each revolution (and the final circle): half the schedule's margin
        ``rel_margin * g`` of the unclamped step ``g`` leaving that revolution (steps shrink, so it is
        at most the margin of the step entering it; clamping the last step only widens its margin)."""
        raw = herding_radii(self.mu_c, radius, self.start_radius, self.final_radius, kind="too_slow",
                            lookahead=self.lookahead, rel_margin=self.rel_margin)
        g = -np.diff(raw)
        g = np.append(g, g[-1])
        return 0.5 * self.rel_margin * g

    def pusher_path_for(self, radius: float) -> LineString:
        b = self.schedule(radius)
        return LineString(_spiral_points(self.center, b, 2 * math.pi + self.final_turn(radius), self._sags(radius)))

    def apply(self, belief: Belief) -> Outcome:
        if not belief.is_disk:
            raise InputError("belief.shape", "spiral herding acts on a disk (section 6); got a polygonal part")
        a = belief.radius
        lo, hi = belief.mu_c
        if lo < self.mu_c[0] - 1e-15 or hi > self.mu_c[1] + 1e-15:
            return Outcome.fail(Status.INFEASIBLE,
                                f"the spiral is designed for mu_c in {list(self.mu_c)}, the belief allows {[lo, hi]}",
                                mu_c=list(self.mu_c))
        if self.start_radius <= a:
            return Outcome.fail(Status.INFEASIBLE, f"start_radius {self.start_radius} is not larger than the disk "
                                f"radius {a}")
        inner = self.start_radius - a
        # farthest belief point from the centre
        coords = np.asarray(shapely.get_coordinates(belief.positions))
        far = float(np.max(np.hypot(coords[:, 0] - self.center[0], coords[:, 1] - self.center[1])))
        if far > inner * (1 + 1e-12):
            return Outcome.fail(Status.INFEASIBLE,
                                f"the belief is not inside the start circle: a possible centre lies {far:.6g} from "
                                f"the spiral centre, more than start_radius - a = {inner:.6g}",
                                farthest=far, allowed=inner)
        b = self.schedule(a)
        path = LineString(_spiral_points(self.center, b, 2 * math.pi + self.final_turn(a), self._sags(a)))
        final, swept = self._regions(a)
        steps = -np.diff(b)
        ds = critical_distance(b[1:], self.mu_c, a)
        bounds = {
            "final_radius": Bound(self.final_radius - a, Guarantee.EXACT_NUMERIC, True, 0.0,
                                  ErrorDirection.CONSERVATIVE,
                                  "disk centre within final_radius - a of the spiral centre (section 6 model)"),
            "revolutions": Bound(float(len(b)), Guarantee.EXACT_NUMERIC, True, 0.0, ErrorDirection.EXACT,
                                 "revolutions of the too-slow schedule (eq. 34, sound form, lookahead 1) + final circle"),
            "limiting_radius": Bound(limiting_radius(self.mu_c, a), Guarantee.EXACT_NUMERIC, True, 1e-9 * a,
                                     ErrorDirection.UNKNOWN, "b_inf from the sketch at beta -> pi/2 (cf. eq. 32)"),
            "limiting_radius_eq32": Bound(eq32(self.mu_c, a), Guarantee.PAPER_BOUND, False, 0.0,
                                          ErrorDirection.EXACT, "eq. 32"),
        }
        return Outcome(status=Status.OK, message=f"herded in {len(b)} revolutions", belief=belief.with_(positions=final),
                       pusher_path=path, cost=float(path.length), bounds=bounds, swept_region=swept,
                       pusher_swept=path,
                       detail={"radii_head": [float(x) for x in b[:5]], "revolutions": int(len(b)),
                               "max_step_over_dstar": float(np.max(steps / np.maximum(ds, 1e-300))) if len(ds) else 0.0})

    _NSEG: ClassVar[int] = 256

    def _regions(self, a: float):
        """The guaranteed final region (the disk of radius ``final_radius - a`` about the centre, as a
        circumscribed polygon: a superset) and the swept region (the start circle, likewise)."""
        C = shapely.Point(self.center)
        nseg = self._NSEG
        rf = (self.final_radius - a) / math.cos(math.pi / nseg)
        final = C.buffer(rf * (1 + 1e-12), quad_segs=nseg // 4)
        swept = C.buffer(self.start_radius / math.cos(math.pi / nseg) * (1 + 1e-12), quad_segs=nseg // 4)
        return final, swept

    def preview(self, belief: Belief) -> Outcome | None:
        """The outcome without the pusher's path (the contract's ``preview`` hook): the same checks,
        final region and swept region as :meth:`apply` (``detail["positions"] = "superset"``, and the
        swept region is exact), without the revolution schedule and the polyline; cost 0."""
        if not belief.is_disk:
            return None
        a = belief.radius
        lo, hi = belief.mu_c
        if lo < self.mu_c[0] - 1e-15 or hi > self.mu_c[1] + 1e-15 or self.start_radius <= a:
            return None       # apply says why
        coords = np.asarray(shapely.get_coordinates(belief.positions))
        far = float(np.max(np.hypot(coords[:, 0] - self.center[0], coords[:, 1] - self.center[1])))
        if far > (self.start_radius - a) * (1 + 1e-12) or self.final_radius <= limiting_radius(self.mu_c, a):
            return None
        final, swept = self._regions(a)
        return Outcome(status=Status.OK, message="herding (preview: no path)", belief=belief.with_(positions=final),
                       swept_region=swept, detail={"preview": True, "positions": "superset", "swept": "exact"})

    @classmethod
    def goal_candidates(cls, belief: Belief, goal, margin: float = 1e-6, **_ignored) -> list[SpiralHerd]:
        """A spiral solved for the goal region (the contract's ``goal_candidates`` hook): centred at the
        centre of the largest disk inside the goal, with the largest final radius whose guaranteed
        final region (the circumscribed polygon of the disk of radius ``final_radius - a``) lies inside
        that disk, if it exceeds the limiting radius ``b_∞``; else none."""
        if not belief.is_disk or goal is None or goal.is_empty or goal.area <= 0:
            return []
        a = belief.radius
        line = shapely.maximum_inscribed_circle(goal, tolerance=1e-9 * max(1.0, math.sqrt(goal.area)))
        cx, cy = line.coords[0][:2]
        rho = float(line.length)
        f = a + rho * math.cos(math.pi / cls._NSEG) * (1 - 1e-9)
        if f <= limiting_radius(belief.mu_c, a) * (1 + 1e-9):
            return []
        coords = np.asarray(shapely.get_coordinates(belief.positions))
        far = float(np.max(np.hypot(coords[:, 0] - cx, coords[:, 1] - cy)))
        start = far + a + margin * max(1.0, far)
        if start <= f:
            return []
        return [cls((float(cx), float(cy)), start, float(f), belief.mu_c)]

    @classmethod
    def candidates(cls, belief: Belief, center=None, centers=None, goal=None, final_radii=None,
                   final_factors: Iterable[float] = (1.05, 1.25, 1.6), margin: float = 1e-6,
                   **_ignored) -> Iterable[SpiralHerd]:
        """Spirals about the belief's enclosing-circle centre (and ``center``/``centers``/``goal``).

        The start radius is the farthest belief point from the centre plus ``a``
        (plus ``margin``); final radii are ``final_radii`` or ``final_factors × b_∞``.
        """
        if not belief.is_disk:
            return []
        a = belief.radius
        cs = []
        for c in ([center] if center is not None else []) + list(centers or []) + ([goal] if goal is not None else []):
            cs.append(tuple(check_point(c, "center")))
        mbc = shapely.minimum_bounding_circle(belief.positions)
        cc = mbc.centroid if not mbc.is_empty else belief.positions.centroid
        cs.append((cc.x, cc.y))
        binf = limiting_radius(belief.mu_c, a)
        finals = list(final_radii) if final_radii is not None else [f * binf for f in final_factors]
        coords = np.asarray(shapely.get_coordinates(belief.positions))
        out = []
        seen = set()
        for c in cs:
            if c in seen:
                continue
            seen.add(c)
            far = float(np.max(np.hypot(coords[:, 0] - c[0], coords[:, 1] - c[1])))
            start = far + a + margin * max(1.0, far)
            for f in finals:
                if f <= binf or f >= start:
                    continue
                out.append(cls(c, start, float(f), belief.mu_c))
        return out
