"""Guaranteed push-aside of a disk by a point moving in a straight line (paper section 5).

A point (a robot finger, or the corner of a moving object) moves along a
straight line and meets a disk of radius ``a`` whose support distribution is
unknown and whose friction with the pusher is only known to lie in
``[mu_min, mu_max]``. The disk is pushed aside and left tangent to the path
(quasi-static motion: it stops when contact is lost).

Sketch frame and the collision parameter
----------------------------------------
In the sketch frame the disk's centre of mass (CM) is the origin and the
pusher moves along **+x** on the line ``y = a sin β`` above it. The contact is
``c = a(-cos β, sin β)``, the pushed "edge" is the disk's tangent at ``c``
(angle ``α = π/2 - β`` with the line of motion) and the frictionless force
points at the CM. ``β`` runs from ``β_initial`` (first contact) to ``π/2``
(grazing, contact lost). The COR sketch is of kind G, H or I (figure 3-6).

Equations of motion (re-derived)
--------------------------------
Let the instantaneous motion be a rotation about a possible COR ``r`` of the
sketch, and let the pusher advance ``dx``. Keeping the point on the disk and
writing ``t = (sin β, cos β)`` (the disk's tangent at ``c``):

* advance per collision-parameter change (eq. 19 with ``tan θ = x_r / y_r``,
  eqs. 16-21)::

      dx/dβ = a (sin β + cos β · y_r / x_r) = a (r · t) / x_r

  On the sticking line (``x_r = -a cos β``) this is ``a sin β - y_r``, the
  distance from the line of motion to the COR (the analogue of eq. 4). At the
  tip-line point of eq. 20 it is ``2a / sin β``: **eq. 22 as printed is
  misprinted** -- it should read ``dx = a dβ (sin β + (1 + cos²β)/sin β)``,
  whose integral is eq. 23, ``x = a ln((1 - cos β)/(1 + cos β))`` (checked in
  the tests by integrating the corrected eq. 22 numerically).

* rotation of the disk per collision-parameter change::

      dξ/dβ = a cos β / x_r          (clockwise, |dξ/dβ| = a cos β / |x_r|)

  from ``dβ/dt = ω x_r / (a cos β)`` (the CM moves with ``-ω perp(r)``) and
  ``dξ/dt = ω``. The rotation rate ``ω`` cancels. On the sticking line the rate
  is exactly 1 (no slip: eq. 25 is the arc ``a(π/2 - β)`` rolled off, i.e.
  ``π/2 - β`` radians); down-slipping CORs (``x_r < -a cos β``) turn the disk
  less. This replaces eqs. 26-29, which assume no slip (eq. 29 also has an
  unbalanced parenthesis). The minimum rotation rate is therefore attained at
  the *leftmost* COR of the sketch (``min x_r``), found exactly with
  ``CORSketch.extreme_linear``; integrating it gives eq. 30.

The maximum and minimum of ``dx/dβ`` over the sketch are the values at the
exact ends of the sticking locus (``CORSketch.stick``, rounded outward, so
the rates are conservative): the paper's claim (section 5.1) that the
extremes of θ occur there. The tests verify it against the whole-sketch
extremes (``CORSketch.extreme`` over the sticking segment *and* the slipping
loci, ``sketch_rates(..., whole=True)``) on a grid of β and friction
intervals, where the two agree to 1e-7; the whole-sketch search costs a few
hundred ms per β, the ends a few ms.

Friction known as an interval ``[mu_min, mu_max]``: the sketch is built for the
whole interval (union over μ), so every bound holds for every μ in it. If
``mu_min = 0`` the frictionless motion (pure translation along the contact
normal, Mason's result, ``dx/dβ = a / sin β`` and no rotation) is included
explicitly as well.

Integration and error
---------------------
The rates are tabulated on a graded grid of ``β`` (fine near 0 and near
``π/2``) for a unit disk, once per friction interval (``functools.lru_cache``
on the exact floats), and integrated exactly as cubic-spline interpolants
in the variable ``w = ln tan(β/2)``. The stated error of each integral is the difference between the
full-grid and the half-grid integrals (an over-estimate of the full-grid
error) plus the sketch tolerance times the interval length, and every
guaranteed number is padded by it in the safe direction. Everything scales
linearly with ``a`` (the sketch is scale-free), rotations do not scale.

Results below ``BETA_MIN`` (an almost head-on collision) are reported as
unbounded: the encounter length grows without bound as ``β → 0``.

What the tests established about the paper's formulas here (eq. 23 is not a bound for
μ ≤ 0.5, the neglected effects, the onset of kind I) is in ``docs/findings.md``
(section "Push-aside").

References
----------
Peshkin, M. A. and Sanderson, A. C., *The Motion of a Pushed, Sliding Object,
Part 2: Contact Friction*, 1986, section 5 (eqs. 16-30) and figure 3-6.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import lru_cache
from typing import ClassVar

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon
from shapely.geometry.base import BaseGeometry

from ..contract import Belief, Bound, ErrorDirection, Guarantee, Outcome, Status
from ..errors import InputError
from ..geometry import check_finite, check_mu, check_point, check_positive
from .rates import _HALF_PI, BETA_MIN, _disk_sketch, eq23, rate_table

__all__ = [
    "PushAsideBound",
    "push_aside_bounds",
    "encounter_range",
    "neglected_effects",
    "kind_I_onset",
    "PushAside",
]


# ----------------------------------------------------------------------------- closed forms


# ----------------------------------------------------------------------------- rates at one β


# ----------------------------------------------------------------------------- tabulation


# ----------------------------------------------------------------------------- bounds
@dataclass(frozen=True)
class PushAsideBound:
    """Bounds on one push-aside encounter (section 5), for collision parameter ``beta``.

    Attributes
    ----------
    beta, mu, radius : float, (float, float), float
    encounter_max : float
        Guaranteed maximum pusher advance during contact (exact numeric, padded up).
    encounter_min : float
        Guaranteed minimum pusher advance during contact (padded down).
    eq23 : float
        The paper's tip-line value (eq. 23), not a bound.
    eq23_error : float
        Signed error of eq. 23 against the exact maximum: ``eq23 - exact max``
        (positive: eq. 23 too high).
    rotation_max, rotation_min : float
        Guaranteed max / min rotation of the disk (radians, magnitude).
    eq25_arc_length : float
        ``a (π/2 - β)`` (eq. 25, an arc length, not an angle).
    bounds : dict of str to Bound
        All of the above with provenance.
    """

    beta: float
    mu: tuple[float, float]
    radius: float
    encounter_max: float
    encounter_min: float
    eq23: float
    eq23_error: float
    rotation_max: float
    rotation_min: float
    eq25_arc_length: float
    bounds: Mapping[str, Bound]


def _check_beta(beta, field="beta") -> float:
    b = check_finite(beta, field)
    if not (0.0 < b <= _HALF_PI):
        raise InputError(field, f"collision parameter must lie in (0, pi/2], got {b}")
    return b


def encounter_range(beta0, mu, radius: float = 1.0, rotation: bool = False):
    """Vectorised guaranteed encounter bounds for collision parameters ``beta0``.

    Returns ``(x_min, x_max)`` arrays -- guaranteed lower/upper bounds on the
    pusher advance during contact, padded by their stated errors (``x_max`` is
    ``inf`` below the first tabulated ``β``) -- and, with ``rotation=True``,
    also ``(rot_min, rot_max)`` (radians).
    """
    lo, hi = check_mu(mu)
    a = check_positive(radius, "radius")
    t = rate_table(lo, hi)
    b0 = np.asarray(beta0, dtype=float)
    xM, eM = t.integral("advance_max", b0)
    xm, em = t.integral("advance_min", b0)
    x_max = a * (xM + eM)
    x_min = np.maximum(a * (xm - em), 0.0)
    x_min = np.where(np.isfinite(xm), x_min, 0.0)
    if not rotation:
        return x_min, x_max
    rM, erM = t.integral("spin_max", b0)
    rm, erm = t.integral("spin_min", b0)
    rot_max = np.where(np.isfinite(rM), rM + erM, np.inf)
    rot_min = np.where(np.isfinite(rm), np.maximum(rm - erm, 0.0), 0.0)
    if hi == 0.0:
        rot_max = np.zeros_like(rot_max)
    return x_min, x_max, rot_min, rot_max


def push_aside_bounds(beta, mu_c, radius) -> PushAsideBound:
    """Guaranteed bounds on one push-aside encounter of a disk by a point (section 5).

    Parameters
    ----------
    beta : float
        Collision parameter at first contact (figure 5-1), in ``(0, π/2]``.
    mu_c : float or (float, float)
        Pusher-disk friction: a number ``m`` means ``[0, m]``.
    radius : float
        Disk radius ``a`` (> 0).

    Returns
    -------
    PushAsideBound
        ``encounter_max``/``encounter_min`` (pusher advance while in contact, as
        β runs from ``beta`` to ``π/2``), ``rotation_max``/``rotation_min``
        (radians), the paper's eq. 23 and its signed error, eq. 25's arc length.

    Raises
    ------
    InputError
        For ``beta`` outside ``(0, π/2]``, a non-positive radius, negative or
        non-finite friction.

    Examples
    --------
    >>> import math
    >>> b = push_aside_bounds(math.pi / 4, 0.25, 1.0)
    >>> b.encounter_min <= b.encounter_max
    True

    References
    ----------
    Peshkin & Sanderson (1986), section 5, eqs. 19-30.
    """
    b = _check_beta(beta)
    mu = check_mu(mu_c)
    a = check_positive(radius, "radius")
    if b < BETA_MIN:
        raise InputError("beta", f"collision parameter {b} is below BETA_MIN={BETA_MIN}: "
                         "an almost head-on encounter has no finite tabulated bound")
    return _bounds_cached(b, mu[0], mu[1], a)


@lru_cache(maxsize=4096)
def _bounds_cached(b: float, lo: float, hi: float, a: float) -> PushAsideBound:
    t = rate_table(lo, hi)
    xM, eM = (float(v) for v in t.integral("advance_max", b))
    xm, em = (float(v) for v in t.integral("advance_min", b))
    rM, erM = (float(v) for v in t.integral("spin_max", b))
    rm, erm = (float(v) for v in t.integral("spin_min", b))
    e23 = float(eq23(b, 1.0))
    enc_max, enc_min = a * (xM + eM), max(a * (xm - em), 0.0)
    rot_max, rot_min = rM + erM, max(rm - erm, 0.0)
    if not math.isfinite(enc_min):
        enc_min = 0.0
    # every tabulated max rotation rate is exactly 1 (sticking possible, no up-slip): the exact
    # maximum rotation is then pi/2 - beta (eq. 25 read in radians), with no quadrature error
    eq25_ok = bool(np.all(t.values["spin_max"][t.beta >= b - 1e-15] <= 1.0)) and hi > 0.0
    if eq25_ok:
        rot_max, erM = min(rot_max, _HALF_PI - b), 0.0
    if not math.isfinite(rot_min):
        rot_min = 0.0
    if hi == 0.0:  # frictionless: pure translation, no rotation at all (Mason)
        rot_max = rot_min = erM = erm = 0.0
    arc = a * (_HALF_PI - b)
    err23 = a * (e23 - xM)
    mu_txt = f"mu in [{lo}, {hi}]"
    bounds = {
        "encounter_max": Bound(enc_max, Guarantee.EXACT_NUMERIC, True, a * eM, ErrorDirection.CONSERVATIVE,
                               f"eq. 19 integrated at the sketch's max dx/dbeta (lower sticking end), {mu_txt}"),
        "encounter_min": Bound(enc_min, Guarantee.EXACT_NUMERIC, True, a * em, ErrorDirection.CONSERVATIVE,
                               f"eq. 19 integrated at the sketch's min dx/dbeta (upper sticking end), {mu_txt}"),
        "encounter_eq23": Bound(a * e23, Guarantee.APPROXIMATION, False, 0.0, ErrorDirection.EXACT,
                                f"eq. 23 (tip line); signed error vs exact max {err23:+.6g}"),
        "rotation_max": Bound(rot_max, Guarantee.EXACT_NUMERIC, True, erM, ErrorDirection.CONSERVATIVE,
                              "integral of max |dxi/dbeta| = cos(beta)/|x_r| over the sketch (radians)"),
        "rotation_min": Bound(rot_min, Guarantee.EXACT_NUMERIC, True, erm, ErrorDirection.CONSERVATIVE,
                              "eq. 30 with the true rotation rate cos(beta)/|x_r| minimised over the sketch"),
        "rotation_eq25": Bound(_HALF_PI - b, Guarantee.PAPER_BOUND, eq25_ok or hi == 0.0,
                               0.0, ErrorDirection.EXACT,
                               f"eq. 25 read in radians: pi/2 - beta; eq. 25 itself is the arc {arc:.6g}"),
    }
    return PushAsideBound(b, (lo, hi), a, enc_max, enc_min, a * e23, err23, rot_max, rot_min, arc, bounds)


def neglected_effects(mu_c) -> dict[str, float]:
    """The two effects eq. 23 neglects (section 5.1.2), integrated over ``β`` in ``(BETA_MIN, π/2)``.

    Returns a dict with

    * ``"sketch_I"`` -- ``∫ (tip-line rate - exact stick-low rate)`` over the
      β where the sketch is of kind I: positive means eq. 23 is too high there;
    * ``"tip_dip"`` -- ``∫ (exact stick-low rate - tip-line rate)`` over kinds G
      and H: positive means the curved tip dips below the tip line and eq. 23 is
      too low there;
    * ``"beta_I"`` -- the first tabulated β of kind I (compare eq. 24,
      ``atan(2 μ_c)``).

    Unit disk.
    """
    lo, hi = check_mu(mu_c)
    t = rate_table(lo, hi)
    diff = t.values["advance_stick_low"] - t.values["advance_tipline"]
    isI = np.array([k == "I" for k in t.kinds])
    b = t.beta
    # trapezoid over the tabulated intervals whose both ends share the kind
    w = np.diff(b)
    mid = 0.5 * (diff[1:] + diff[:-1])
    bothI = isI[1:] & isI[:-1]
    bothGH = (~isI[1:]) & (~isI[:-1])
    first_I = float(b[np.argmax(isI)]) if isI.any() else math.nan
    return {"sketch_I": float(-(mid * w)[bothI].sum()), "tip_dip": float((mid * w)[bothGH].sum()),
            "beta_I": first_I}


def kind_I_onset(mu_c, tol: float = 1e-5) -> float:
    """The collision parameter where the push-aside sketch becomes kind I (section 5.1.2), by bisection on
    ``CORSketch.kind`` between tabulated nodes (compare eq. 24, ``tan β > 2 μ_c``). NaN if never."""
    lo, hi = check_mu(mu_c)
    t = rate_table(lo, hi)
    isI = np.array([k == "I" for k in t.kinds])
    if not isI.any():
        return math.nan
    j = int(np.argmax(isI))
    if j == 0:
        return float(t.beta[0])
    a, b = float(t.beta[j - 1]), float(t.beta[j])
    while b - a > tol:
        m = 0.5 * (a + b)
        if str(_disk_sketch(m, lo, hi).kind) == "I":
            b = m
        else:
            a = m
    return b


# ----------------------------------------------------------------------------- the primitive
def _frame(start, direction):
    u = np.array([math.cos(direction), math.sin(direction)])
    n = np.array([-u[1], u[0]])
    return u, n


def _to_world(S, u, n, s, h):
    s = np.asarray(s, dtype=float)
    h = np.asarray(h, dtype=float)
    return S[None, :] + s[..., None] * u[None, :] + h[..., None] * n[None, :]


def _box_world(S, u, n, s0, s1, h0, h1) -> Polygon:
    pts = _to_world(S, u, n, np.array([s0, s1, s1, s0]), np.array([h0, h0, h1, h1]))
    return Polygon(pts)


@dataclass(frozen=True)
class PushAside:
    """A point pusher moving along a straight stroke, pushing disks aside (section 5).

    Parameters
    ----------
    start : (float, float)
        Start point of the pusher, world frame.
    direction : float
        Direction of motion, radians (counter-clockwise from +x).
    length : float
        Stroke length (> 0).

    Notes
    -----
    ``apply(belief)`` treats ``belief.positions`` as the possible disk centres.
    In the stroke frame (``s`` along the stroke from ``start``, ``h`` the
    signed offset to the left) a centre with ``|h| < a`` is first touched when
    the pusher is at ``s - sqrt(a² - h²)`` (collision parameter
    ``sin β = |h|/a``); if that lies in ``[0, length)`` the disk ends tangent
    to the path on its own side (offset ``±a``) with its centre at
    ``s_final ∈ [x_touch + x_min(β), x_touch + x_max(β)]``
    (:func:`encounter_range`). The region is cut into thin strips of ``h``; in
    each strip the extreme ``s`` and ``|h|`` of the belief's part in it (its
    vertices' extremes, exact for a polygon, not the strip's edges) and the
    monotonicity of
    ``x_max(β)`` (decreasing in ``|h|``) and ``sqrt(a² - h²)`` give rigorous
    per-strip bounds, so the final region is a guaranteed superset. Centres the
    stroke cannot meet stay where they are. The output region is padded by the
    stated numerical error.

    Examples
    --------
    >>> import shapely
    >>> p = PushAside((0.0, 0.0), 0.0, 10.0)
    >>> p.params()["length"]
    10.0
    """

    start: tuple[float, float]
    direction: float
    length: float
    family: ClassVar[str] = "push_aside"
    strips: ClassVar[int] = 96

    def __post_init__(self):
        S = check_point(self.start, "start")
        object.__setattr__(self, "start", (float(S[0]), float(S[1])))
        object.__setattr__(self, "direction", check_finite(self.direction, "direction"))
        object.__setattr__(self, "length", check_positive(self.length, "length"))

    # ------------------------------------------------------------------ contract
    def params(self) -> dict:
        return {"start": list(self.start), "direction": self.direction, "length": self.length}

    @property
    def pusher_path(self) -> LineString:
        S = np.array(self.start)
        u, _ = _frame(S, self.direction)
        return LineString([S, S + self.length * u])

    def apply(self, belief: Belief) -> Outcome:
        if not belief.is_disk:
            raise InputError("belief.shape", "push-aside acts on a disk (section 5); got a polygonal part")
        return self._run(belief, self._edges(belief.radius, False))

    def preview(self, belief: Belief) -> Outcome | None:
        """A cheaper outcome with coarser strips (the contract's ``preview`` hook), or None where it
        is not ``OK`` (then only ``apply`` decides).

        The strips of ``apply`` are kept within ``0.15 a`` of the stroke line (where the encounter
        lengths change fastest with ``h``) and merged eight by eight farther out. A merged strip is
        the union of fine ones and every per-strip bound is looser than each of theirs: the strip's
        extreme ``s`` are at least as extreme, ``sqrt(a² - h²)`` is larger at the nearer and smaller
        at the farther ``|h|``, and the guaranteed encounter lengths decrease with ``|h|``. So the
        final segments and the swept region contain ``apply``'s (``detail["positions"] =
        "superset"``); a merged strip may however report an encounter that does not finish where
        ``apply`` finds it does (then there is no preview).
        """
        if not belief.is_disk:
            return None
        out = self._run(belief, self._edges(belief.radius, True))
        if out.status is not Status.OK:
            return None
        detail = dict(out.detail)
        detail.update(preview=True, positions="superset", swept="superset")
        return Outcome(Status.OK, out.message + " (preview: coarse strips)", out.belief, out.pusher_path, out.cost,
                       out.bounds, out.swept_region, out.pusher_swept, detail)

    def _edges(self, a: float, coarse: bool) -> np.ndarray:
        """Strip edges in ``h`` over ``[-a, a]``: ``2 strips`` equal strips, or (``coarse``) their edges
        within ``0.15 a`` of the line and every eighth edge beyond (each coarse strip a union of fine ones)."""
        k = self.strips
        edges = np.linspace(-a, a, 2 * k + 1)
        if not coarse:
            return edges
        i = np.arange(2 * k + 1) - k
        keep = (np.abs(edges) <= 0.15 * a) | (i % 8 == 0) | (np.abs(i) == k)
        return edges[keep]

    def _run(self, belief: Belief, edges: np.ndarray) -> Outcome:
        a = belief.radius
        S = np.array(self.start)
        u, n = _frame(S, self.direction)
        L = self.length
        P = belief.positions
        path = self.pusher_path
        if P.distance(shapely.Point(S)) < a * (1 - 1e-12):
            return Outcome.fail(Status.INFEASIBLE, "the stroke starts inside a possible disk position",
                                start=list(self.start))
        # strips in h over (-a, a)
        strips = [_box_world(S, u, n, -a, L + a, edges[i], edges[i + 1]) for i in range(len(edges) - 1)]
        parts = shapely.intersection(P, np.array(strips, dtype=object))
        # express each part's extent in s (its bounds in the stroke frame)
        images_pos, images_neg, swept = [], [], []
        bad = []
        mu = belief.mu_c
        h0s, h1s = edges[:-1], edges[1:]
        hnear = np.where(h0s >= 0, h0s, -h1s)   # smaller |h| in the strip (>= 0), then the part's own
        hfar = np.where(h0s >= 0, h1s, -h0s)    # larger |h| in the strip, then the part's own
        pad = 1e-9 * a + 1e-12 * (L + a)
        # first pass: which strips can be met (no mechanics needed)
        met = []
        for i, g in enumerate(parts):
            if g.is_empty:
                continue
            c = np.asarray(shapely.get_coordinates(g))
            if len(c) == 0:
                continue
            s = (c - S) @ u
            s_lo, s_hi = float(s.min()), float(s.max())
            # the part's own extreme |h| (attained at vertices: |h| is linear on one side of the line),
            # kept inside the strip's edges
            habs = ((c - S) @ n) * (1.0 if h0s[i] >= 0 else -1.0)
            hnear[i] = min(max(float(habs.min()), hnear[i]), hfar[i])
            hfar[i] = max(min(float(habs.max()), hfar[i]), hnear[i])
            root_near = math.sqrt(max(a * a - hnear[i] ** 2, 0.0))
            root_far = math.sqrt(max(a * a - hfar[i] ** 2, 0.0))
            if s_lo - root_near >= L:          # nothing in this strip can be reached
                continue
            if s_hi + root_near <= 0.0:        # entirely behind the start
                continue
            met.append((i, s_lo, s_hi, root_near, root_far))
        met_any = bool(met)
        if not met_any:
            return Outcome.fail(Status.INFEASIBLE, "the pusher path does not meet the belief region")
        idx = np.array([m[0] for m in met])
        beta_near = np.arcsin(np.clip(hnear / a, 0.0, 1.0))
        beta_far = np.arcsin(np.clip(hfar / a, 0.0, 1.0))
        xmin_far, _ = encounter_range(np.maximum(beta_far[idx], 1e-300), mu, a)
        _, xmax_near = encounter_range(np.maximum(beta_near[idx], 1e-300), mu, a)
        xmax_near = np.where(beta_near[idx] <= 0.0, np.inf, xmax_near)
        enc_max_used, enc_min_used = 0.0, math.inf
        for j, (i, s_lo, s_hi, root_near, root_far) in enumerate(met):
            upper = s_hi - root_far + xmax_near[j]
            lower = max(s_lo - root_near, 0.0) + xmin_far[j]
            enc_max_used = max(enc_max_used, float(xmax_near[j]))
            enc_min_used = min(enc_min_used, float(xmin_far[j]))
            if not math.isfinite(upper) or upper > L:
                bad.append((float(h0s[i]), float(h1s[i])))
                continue
            side = 1.0 if h0s[i] >= 0 else -1.0
            seg = (lower - pad, upper + pad)
            (images_pos if side > 0 else images_neg).append(seg)
            hh = (hnear[i], a) if side > 0 else (-hnear[i], -a)
            swept.append(_box_world(S, u, n, s_lo - pad, upper + pad, min(hh) - pad, max(hh) + pad))
        if bad:
            # merge adjacent strips into bands
            bad.sort()
            merged = [list(bad[0])]
            for b0, b1 in bad[1:]:
                if b0 <= merged[-1][1] + 1e-12 * a:
                    merged[-1][1] = max(merged[-1][1], b1)
                else:
                    merged.append([b0, b1])
            straddle = any(b0 < 0 < b1 for b0, b1 in merged) or (
                any(abs(b1) < 1e-12 * a for b0, b1 in merged) and any(abs(b0) < 1e-12 * a for b0, b1 in merged))
            msg = ("the belief straddles the stroke's centre line: a head-on disk can be carried indefinitely"
                   if straddle else "an encounter may not finish before the stroke ends")
            return Outcome(status=Status.UNBOUNDED, message=msg, pusher_path=path, cost=L,
                           detail={"offending_band": [[float(x), float(y)] for x, y in merged],
                                   "band_frame": "signed offset h from the stroke line (left positive)"})
        # unmet centres stay; remove an inner approximation of the met set
        inner_met = shapely.difference(
            shapely.union(_box_world(S, u, n, 0.0, L, -a * (1 - 1e-9), a * (1 - 1e-9)),
                          shapely.Point(S + L * u).buffer(a * (1 - 1e-9), quad_segs=32)),
            shapely.Point(S).buffer(a / math.cos(math.pi / 128) * (1 + 1e-9), quad_segs=32))
        stay = shapely.difference(P, inner_met)
        geoms = [stay] if not stay.is_empty else []
        for segs, hside in ((images_pos, a), (images_neg, -a)):
            if segs:
                lo_s = min(x for x, _ in segs)
                hi_s = max(y for _, y in segs)
                line = LineString(_to_world(S, u, n, np.array([lo_s, hi_s]), np.array([hside, hside])))
                geoms.append(line.buffer(pad, cap_style="square"))
        region = shapely.union_all(geoms)
        region = shapely.make_valid(region) if not region.is_valid else region
        new_belief = belief.with_(positions=region)
        swept_region = shapely.union_all([P] + swept).buffer(a)
        bounds = {
            "encounter_max_used": Bound(float(enc_max_used), Guarantee.EXACT_NUMERIC, True, 0.0,
                                        ErrorDirection.CONSERVATIVE, "largest per-strip max encounter length"),
            "encounter_min_used": Bound(float(enc_min_used if math.isfinite(enc_min_used) else 0.0),
                                        Guarantee.EXACT_NUMERIC, True, 0.0, ErrorDirection.CONSERVATIVE,
                                        "smallest per-strip min encounter length"),
        }
        return Outcome(status=Status.OK, message="pushed aside", belief=new_belief, pusher_path=path,
                       cost=L, bounds=bounds, swept_region=swept_region, pusher_swept=path,
                       detail={"strips": len(edges) - 1})

    # ------------------------------------------------------------------ candidates
    @classmethod
    def goal_candidates(cls, belief: Belief, goal, corridor: BaseGeometry | None = None, clearance: float = None,
                        directions: Iterable[float] | None = None, direction=None, n_directions: int = 8,
                        **_ignored) -> list[PushAside]:
        """Strokes whose offset is solved for the goal region (the contract's ``goal_candidates`` hook).

        A disk met by the stroke ends tangent to its line, its centre at the offset ``h_line ± a``
        on its own side (:meth:`apply`), so the line's offset sets the final lateral coordinate.
        For each direction and side, the line is put where that coordinate is the middle of the
        goal's lateral extent, provided every possible centre is met on that side (``|h - h_line|
        < a``, more than ``clearance`` off the line, and not too head-on: β ≥ ``BETA_MIN``). The
        coordinate along the stroke is not chosen (the disk stops where contact is lost)."""
        if not belief.is_disk or goal is None or goal.is_empty:
            return []
        a = belief.radius
        clearance = 0.05 * a if clearance is None else check_positive(clearance, "clearance")
        if direction is not None:
            directions = [direction]
        if directions is None:
            directions = [2 * math.pi * i / n_directions for i in range(n_directions)]
        elif np.ndim(directions) == 0:
            directions = [directions]
        c = np.asarray(shapely.get_coordinates(belief.positions.convex_hull))
        gc = np.asarray(shapely.get_coordinates(goal))
        out = []
        for d in directions:
            d = check_finite(d, "directions")
            u, n = _frame(None, d)
            s, h = c @ u, c @ n
            gh = gc @ n
            gmid = 0.5 * (gh.min() + gh.max())
            for side in (+1, -1):
                h_line = gmid - side * a
                gap = (h.min() - h_line) if side > 0 else (h_line - h.max())   # nearest centre's offset
                far = (h.max() - h_line) if side > 0 else (h_line - h.min())
                if gap < clearance or far >= a * (1 - 1e-9):
                    continue
                beta0 = math.asin(min(gap / a, 1.0))
                if beta0 < BETA_MIN:
                    continue
                xmax = float(encounter_range(beta0, belief.mu_c, a)[1])
                s0 = s.min() - a * 1.05 - clearance
                length = (s.max() - s0) + xmax + 0.05 * a
                S = s0 * u + h_line * n
                p = cls((float(S[0]), float(S[1])), float(d), float(length))
                if corridor is not None and not corridor.buffer(1e-9).covers(p.pusher_path):
                    continue
                out.append(p)
        return out

    @classmethod
    def candidates(cls, belief: Belief, corridor: BaseGeometry | None = None, clearance: float = None,
                   directions: Iterable[float] | None = None, starts=None, direction=None, start=None,
                   n_directions: int = 8, **_ignored) -> Iterable[PushAside]:
        """Strokes whose centre line misses the belief region, tangent to it on one side.

        For each direction (``directions`` in radians, default ``n_directions``
        evenly spaced), two strokes are proposed: one on each side of the
        region, at offset ``clearance`` (default ``0.05 a``) outside its
        extent, so every centre is met on one side and none straddles the
        line. The stroke starts ``a`` (plus a margin) behind the region and
        runs on past it by the guaranteed maximum encounter length at the
        clearance. With ``starts`` (or ``start``), strokes start at those
        points instead. With ``corridor`` only strokes whose path lies inside
        it are kept.
        """
        if not belief.is_disk:
            return []
        a = belief.radius
        clearance = 0.05 * a if clearance is None else check_positive(clearance, "clearance")
        if direction is not None:
            directions = [direction]
        if directions is None:
            directions = [2 * math.pi * i / n_directions for i in range(n_directions)]
        elif np.ndim(directions) == 0:
            directions = [directions]
        if start is not None:
            starts = [start]
        if starts is not None and np.ndim(starts) == 1:
            starts = [starts]
        out = []
        P = belief.positions
        c = np.asarray(shapely.get_coordinates(P.convex_hull))
        beta0 = math.asin(min(clearance / a, 1.0))
        if beta0 < BETA_MIN:
            raise InputError("clearance", f"must be at least a sin(BETA_MIN) = {a * math.sin(BETA_MIN):.3g}")
        xmax = float(encounter_range(beta0, belief.mu_c, a)[1])
        for d in directions:
            d = check_finite(d, "directions")
            u, n = _frame(None, d)
            s = c @ u
            h = c @ n
            if starts is not None:
                # user-given start points: run past the region by the guaranteed maximum encounter length
                for st in starts:
                    S = check_point(st, "starts")
                    length = (s.max() - float(S @ u)) + a + xmax + 0.05 * a
                    if length > 0:
                        p = cls((float(S[0]), float(S[1])), float(d), float(length))
                        if corridor is None or corridor.buffer(1e-9).covers(p.pusher_path):
                            out.append(p)
                continue
            for side in (+1, -1):
                # stroke line offset (world-frame, along n) so that all centres lie on one side
                h_line = (h.min() - clearance) if side > 0 else (h.max() + clearance)
                s0 = s.min() - a * 1.05 - clearance
                length = (s.max() - s0) + xmax + 0.05 * a
                S = s0 * u + h_line * n
                p = cls((float(S[0]), float(S[1])), float(d), float(length))
                if corridor is not None and not corridor.buffer(1e-9).covers(p.pusher_path):
                    continue
                out.append(p)
        return out
