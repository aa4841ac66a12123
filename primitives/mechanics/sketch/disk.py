"""The COR sketch with contact friction: every COR consistent with a push (section 3).

Sketch frame (as in the paper): the CM is the origin and the pusher moves
along **+x**. The pushed edge makes the angle ``alpha`` (``edge_angle``, in
``(0, pi)``) with +x; ``alpha_hat = (cos alpha, sin alpha)``; the edge normal
pointing into the part is ``n_hat = (sin alpha, -cos alpha)`` (angle
``alpha - pi/2``). Pusher-part friction is ``mu_c`` in ``[mu_min, mu_max]``,
``nu = atan(mu)`` (eq. 3).

Consistency rule
----------------
A COR ``r`` with sense ``s`` is possible iff some admissible force direction
``f`` at ``c`` has ``r`` in {COR}_f (so ``s = sign((c - r) x f)``) and the motion
is kinematically consistent with the position-controlled pusher:

* the contact's velocity ``v_c = omega perp(c - r)`` must share the pusher's
  normal velocity, ``(v_c - x_hat) . n_hat = 0``, which gives
  ``omega = -sin(alpha) / ((c - r) . alpha_hat)``; its sign must be ``s``;
* the tangential slip ``u = (v_c - x_hat) . alpha_hat = (r_x - c_x) / ((c - r) . alpha_hat)``
  decides the mode: ``u = 0`` (``r`` on the sticking line ``x = c_x``) **sticks**, and ``f``
  may be anywhere in the cone of half-angle ``nu_max``; ``u > 0`` slips **up** (the part moves
  along ``+alpha_hat`` relative to the pusher) and ``f`` is the cone edge at ``alpha - pi/2 - nu``;
  ``u < 0`` slips **down** with ``f`` at ``alpha - pi/2 + nu``, for some ``nu`` in ``[nu_min, nu_max]``.

For ``c`` left of the CM and clockwise rotation this is the paper's
construction (section 3.4: COR right of the sticking line => slip up => force
at ``alpha - nu - pi/2``); mirrored and counter-clockwise cases follow from the
same rule, and Mason's voting theorem for the rotation sense falls out of it
(``rotation_sense``).

Exact membership
----------------
For a fixed ``r`` the force lines for which ``r`` is in the disk locus are
found in closed form: with the normal ``n`` of the force line at angle
``theta_c + psi`` (``theta_c`` the polar angle of ``c``) and ``T = tan psi``, the
disk locus conditions of :mod:`primitives.mechanics.locus` become a **quadratic**
in ``T`` inside the disk and a **cubic** (plus a linear constraint) outside.
Whether one admissible ``f`` exists is the minimum of that polynomial over an
interval of ``T``: closed form, vectorised.

Accuracy and error direction
----------------------------
* :meth:`CORSketch.contains` is exact (closed form, rounding only).
* :attr:`CORSketch.stick` endpoints: exact membership on a grid refined by
  vectorised multisection to 1e-12 relative, rounded **outward**; a sticking
  component narrower than the grid spacing (1/400 of the reachable range)
  could be missed.
* :meth:`CORSketch.extreme`: stick part exact for linear functions (endpoints),
  Brent-refined otherwise; slipping part sampled (9 values of nu x 256 polar
  angles plus the zone edge where omega -> inf) and zoom-refined; the value is
  attained by a possible COR, so a maximum can only be under-reported, by the
  stated ``error`` (an estimate: 10x the last refinement gain).
* :attr:`CORSketch.slip_up` / :attr:`CORSketch.slip_down` are polygons for
  drawing (union over 9 values of nu).

Eq. 24 (point pushing a unit disk, ``c = (-cos b, sin b)``, ``alpha = pi/2 - b``,
single ``mu_c``): ``beta_I`` is where :attr:`CORSketch.kind` becomes "I" (the
tip of {COR}_{alpha+nu} crosses the sticking line), ``beta_edge`` where the
lower sticking endpoint starts to come from the cone-edge locus instead of an
interior force (degrees; ``tests/primitives/test_cor_sketch.py``)::

    mu_c   atan(2 mu_c)   beta_I    beta_edge
    0.10      11.310      11.310     11.351
    0.25      26.565      26.565     27.085
    0.50      45.000      45.000     47.375
    1.00      63.435      63.435     69.527
    2.00      75.964      75.964     85.972

References
----------
M. A. Peshkin and A. C. Sanderson, "The Motion of a Pushed, Sliding Object,
Part 2: Contact Friction", CMU-RI-TR-86-7, 1986, section 3, figures 3-2 to 3-6.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from functools import cached_property, lru_cache

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from ...contract import ErrorDirection
from ...errors import InputError
from ...geometry import Disk, check_finite, check_mu, check_point
from ..kernels import compiled as _kernels
from ..locus.disk import DiskLocus, disk_locus_margin, radial_distance
from ..paper import tip_line
from .base import SketchExtreme

__all__ = ["CORSketch", "arc_feasible", "arc_feasible_reference", "KIND_MODES"]

_HALF_PI = 0.5 * math.pi

KIND_MODES: dict[str, dict[str, str]] = {
    "A": {"stick": "impossible", "slip_up": "certain", "slip_down": "impossible"},
    "B": {"stick": "possible", "slip_up": "possible", "slip_down": "impossible"},
    "C": {"stick": "possible", "slip_up": "possible", "slip_down": "possible"},
    "D": {"stick": "possible", "slip_up": "possible", "slip_down": "impossible"},
    "E": {"stick": "possible", "slip_up": "possible", "slip_down": "possible"},
    "F": {"stick": "possible", "slip_up": "possible", "slip_down": "possible"},
    "G": {"stick": "certain", "slip_up": "impossible", "slip_down": "impossible"},
    "H": {"stick": "possible", "slip_up": "impossible", "slip_down": "possible"},
    "I": {"stick": "possible", "slip_up": "impossible", "slip_down": "possible"},
}
"""Modes of the nine distinct sketches of figure 3-6 (section 3.7), canonical frame
(contact left of the CM, clockwise). In mirrored or counter-clockwise frames the
roles of up and down are exchanged by the reflections."""

# figure 3-6: (configuration of {COR}_{alpha+nu}, configuration of {COR}_{alpha-nu})
_KIND_TABLE = {
    ("P", "P"): "A", ("P", "S"): "B", ("S", "S"): "C",
    ("P", "O"): "D", ("S", "O"): "E", ("O", "O"): "F",
    ("P", "W"): "G", ("S", "W"): "H", ("O", "W"): "I",
}


# ----------------------------------------------------------------- exact feasibility
def _wrap(x):
    return (x + math.pi) % (2 * math.pi) - math.pi


def _poly_min_le0(c0, c1, c2, c3, T1, T2):
    """Vectorised: does ``c0 + c1 T + c2 T^2 + c3 T^3 <= 0`` for some ``T`` in ``[T1, T2]``?

    ``T1``/``T2`` may be infinite; empty where ``T1 > T2``. The minimum over the
    interval is at an end or at a real root of the derivative (closed form).
    """
    nonempty = T1 <= T2
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        T1f = np.where(np.isfinite(T1), T1, 0.0)
        T2f = np.where(np.isfinite(T2), T2, 0.0)
        v1 = ((c3 * T1f + c2) * T1f + c1) * T1f + c0
        v2 = ((c3 * T2f + c2) * T2f + c1) * T2f + c0
        ok = (np.isfinite(T1) & (v1 <= 0)) | (np.isfinite(T2) & (v2 <= 0))
        # critical points: 3 c3 T^2 + 2 c2 T + c1 = 0
        A, B, C = 3.0 * c3, 2.0 * c2, c1
        disc = B * B - 4.0 * A * C
        sq = np.sqrt(np.abs(disc))
        qq = -0.5 * (B + np.copysign(sq, B))
        quad = A != 0
        r1 = np.where(quad, qq / np.where(quad, A, 1.0), -C / np.where(B != 0, B, np.nan))
        r2 = np.where(quad, C / np.where(qq != 0, qq, np.nan), np.nan)
        real = ~quad | (disc >= 0)
        for r in (r1, r2):
            rr = np.where(real & (r >= T1) & (r <= T2), r, np.nan)
            v = ((c3 * rr + c2) * rr + c1) * rr + c0
            ok |= v <= 0
        # infinite ends: sign of the leading coefficient
        lead = np.where(c3 != 0, c3, np.where(c2 != 0, c2, np.where(c1 != 0, c1, c0)))
        odd = (c3 != 0) | ((c2 == 0) & (c1 != 0))
        deg0 = (c3 == 0) & (c2 == 0) & (c1 == 0)
        ok |= np.isposinf(T2) & ((lead < 0) | (deg0 & (c0 <= 0)))
        ok |= np.isneginf(T1) & (np.where(odd, lead > 0, lead < 0) | (deg0 & (c0 <= 0)))
    return ok & nonempty


def arc_feasible(points, sense, phi_lo, phi_hi, contact, radius):
    """Exact, vectorised: is each ``r`` in {COR}_f of the disk for some force angle in ``[phi_lo, phi_hi]``
    whose locus has rotation sense ``sense``?

    Same parameters and result as :func:`arc_feasible_reference` (the definition, with the
    derivation); this runs the compiled elementwise loop of :mod:`primitives.mechanics._kernels` when
    it is built.
    """
    if _kernels is None:
        return arc_feasible_reference(points, sense, phi_lo, phi_hi, contact, radius)
    r = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 2))
    n = r.shape[0]
    c = np.asarray(contact, dtype=float)
    c = np.ascontiguousarray(c.reshape(1, 2) if c.ndim == 1 else np.broadcast_to(c, (n, 2)))
    out = np.empty(n, dtype=np.uint8)

    def vec(x):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float), (n,)))

    _kernels.arc_feasible(r, vec(sense), vec(phi_lo), vec(phi_hi), c, float(radius), out)
    return out.view(bool)


def arc_feasible_reference(points, sense, phi_lo, phi_hi, contact, radius):
    """Exact, vectorised: is each ``r`` in {COR}_f of the disk for some force angle in ``[phi_lo, phi_hi]``
    whose locus has rotation sense ``sense``? (numpy reference of :func:`arc_feasible`)

    Parameters
    ----------
    points : (n, 2) array_like
    sense : (n,) array of +1/-1
    phi_lo, phi_hi : (n,) arrays (``phi_hi - phi_lo < pi``)
    contact : (2,) or (n, 2) array_like
        One contact point for every ``r``, or one per ``r`` (a batch of sketches).
    radius : float

    Notes
    -----
    With the force line's normal ``n`` (from the CM towards the line) at angle
    ``theta_c + psi``, ``|psi| < pi/2`` (``d = |c| cos psi > 0``), the force is
    ``f = s perp(n)``, i.e. ``phi = theta_c + psi + s pi/2``. Writing
    ``(p, q)`` for ``r`` in the frame of ``c`` and ``T = tan psi`` the disk conditions are

    * ``|r| <= a``:  ``((p T - q)^2 + |c|^2)(a + |r|) - 2 a |c| (|c| - p - q T) <= 0``;
    * ``|r| > a``:   ``p + q T + |c| <= 0`` and
      ``-(p + q T)((p T - q)^2 + |c|^2) - a^2 |c| (1 + T^2) <= 0``.
    """
    r = np.asarray(points, dtype=float).reshape(-1, 2)
    n = r.shape[0]
    s = np.broadcast_to(np.asarray(sense, dtype=float), (n,))
    lo = np.broadcast_to(np.asarray(phi_lo, dtype=float), (n,))
    hi = np.broadcast_to(np.asarray(phi_hi, dtype=float), (n,))
    c = np.asarray(contact, dtype=float)
    a = float(radius)
    if c.ndim == 1:
        cn = float(np.hypot(c[0], c[1]))
        thc = math.atan2(c[1], c[0])
        uc = c / cn
        p = r @ uc
        q = r[:, 1] * uc[0] - r[:, 0] * uc[1]
    else:
        c = np.broadcast_to(c, (n, 2))
        cn = np.hypot(c[:, 0], c[:, 1])
        thc = np.arctan2(c[:, 1], c[:, 0])
        ux, uy = c[:, 0] / cn, c[:, 1] / cn
        p = r[:, 0] * ux + r[:, 1] * uy
        q = r[:, 1] * ux - r[:, 0] * uy
    rho = np.hypot(r[:, 0], r[:, 1])
    # psi interval
    psa = _wrap(lo - s * _HALF_PI - thc)
    ln = hi - lo
    lo1, hi1 = np.maximum(psa, -_HALF_PI), np.minimum(psa + ln, _HALF_PI)
    lo2, hi2 = np.maximum(psa - 2 * math.pi, -_HALF_PI), np.minimum(psa + ln - 2 * math.pi, _HALF_PI)
    use2 = (lo1 > hi1) & (lo2 <= hi2)
    plo, phi_ = np.where(use2, lo2, lo1), np.where(use2, hi2, hi1)
    with np.errstate(over="ignore"):
        T1 = np.where(plo <= -_HALF_PI, -np.inf, np.tan(plo))
        T2 = np.where(phi_ >= _HALF_PI, np.inf, np.tan(phi_))
    T1 = np.where(plo > phi_, np.inf, T1)
    T2 = np.where(plo > phi_, -np.inf, T2)
    inner = rho <= a
    # inside the disk: quadratic in T
    k = a + rho
    i0 = (q * q + cn * cn) * k - 2.0 * a * cn * (cn - p)
    i1 = -2.0 * p * q * k + 2.0 * a * cn * q
    i2 = p * p * k
    # outside: cubic in T, with the linear constraint p + q T + |c| <= 0
    e2, e1, e0 = p * p, -2.0 * p * q, q * q + cn * cn
    a2c = a * a * cn
    o0 = -(p * e0) - a2c
    o1 = -(p * e1 + q * e0)
    o2 = -(p * e2 + q * e1) - a2c
    o3 = -(q * e2)
    with np.errstate(divide="ignore", invalid="ignore"):
        tl = (-cn - p) / q
    t2o = np.where(q > 0, np.minimum(T2, tl), T2)
    t1o = np.where(q < 0, np.maximum(T1, tl), T1)
    bad = (q == 0) & (p + cn > 0)
    t1o = np.where(bad, np.inf, t1o)
    t2o = np.where(bad, -np.inf, t2o)
    return _poly_min_le0(np.where(inner, i0, o0), np.where(inner, i1, o1), np.where(inner, i2, o2),
                         np.where(inner, 0.0, o3), np.where(inner, T1, t1o), np.where(inner, T2, t2o))


# ----------------------------------------------------------------- results


# ----------------------------------------------------------------- the sketch
class CORSketch:
    """The COR sketch of a push with contact friction (immutable; built by :func:`cor_sketch`).

    Attributes
    ----------
    contact : (2,) ndarray
        Contact point ``c`` (sketch frame: CM at the origin, pusher along +x).
    edge_angle : float
        ``alpha`` in ``(0, pi)``.
    mu, nu : (float, float)
        Friction interval and ``atan`` of it (eq. 3).
    support : Disk
    alpha_hat, n_hat : (2,) ndarray
        Edge direction and inward edge normal (the frictionless force, angle ``alpha - pi/2``).

    Main queries: :meth:`contains`, :attr:`stick`, :attr:`stick_intervals`,
    :attr:`slip_up`, :attr:`slip_down`, :attr:`kind` (with :attr:`mirrored`,
    :attr:`ccw`), :attr:`modes`, :attr:`rotation_sense`,
    :attr:`translation_possible`, :meth:`extreme`, :meth:`extreme_linear`.

    Examples
    --------
    >>> sk = CORSketch((-0.62, 0.36), 1.58, (0.5, 0.5))
    >>> sk.kind, sk.modes["slip_down"]
    ('D', 'impossible')
    """

    def __init__(self, contact, edge_angle, mu_c, support=Disk(1.0)):
        c = check_point(contact, "contact")
        al = check_finite(edge_angle, "edge_angle")
        if not (0.0 < al < math.pi):
            raise InputError("edge_angle", f"must lie in (0, pi), got {al}")
        mu = check_mu(mu_c)
        if not isinstance(support, Disk):
            raise InputError("support", "the COR sketch is implemented for disk support regions")
        a = support.radius
        if float(np.hypot(*c)) <= 1e-15 * a:
            raise InputError("contact", "the contact point must not be at the centre of mass")
        st = object.__setattr__
        st(self, "contact", c)
        st(self, "edge_angle", al)
        st(self, "mu", mu)
        st(self, "nu", (math.atan(mu[0]), math.atan(mu[1])))
        st(self, "support", support)
        st(self, "alpha_hat", np.array([math.cos(al), math.sin(al)]))
        st(self, "n_hat", np.array([math.sin(al), -math.cos(al)]))
        st(self, "phi0", al - _HALF_PI)

    def __setattr__(self, name, value):
        raise AttributeError("CORSketch is immutable")

    def __repr__(self):
        return (f"CORSketch(contact={self.contact.tolist()}, edge_angle={self.edge_angle!r}, mu={self.mu}, "
                f"support={self.support!r})")

    # ------------------------------------------------------------ basics
    @property
    def radius(self) -> float:
        return float(self.support.radius)

    @property
    def scale(self) -> float:
        return max(self.radius, float(np.hypot(*self.contact)))

    @property
    def friction_cone(self) -> tuple[float, float]:
        """Force-direction angles ``(alpha - nu_max - pi/2, alpha + nu_max - pi/2)`` (eq. 3, figure 3-1)."""
        return (self.phi0 - self.nu[1], self.phi0 + self.nu[1])

    @property
    def sticking_line_x(self) -> float:
        """The sticking line is ``x = c_x`` (section 3.3.1)."""
        return float(self.contact[0])

    def locus(self, phi: float) -> DiskLocus:
        """The elementary locus {COR}_phi for the force at angle ``phi``."""
        return DiskLocus(self.contact, (math.cos(phi), math.sin(phi)), self.support)

    @property
    def locus_up(self) -> DiskLocus:
        """{COR}_{alpha - nu_max}: the force at the lower cone edge (slip up)."""
        return self.locus(self.phi0 - self.nu[1])

    @property
    def locus_down(self) -> DiskLocus:
        """{COR}_{alpha + nu_max}: the force at the upper cone edge (slip down)."""
        return self.locus(self.phi0 + self.nu[1])

    # ------------------------------------------------------------ kinematics
    def kinematics(self, points):
        """Kinematic sense and mode of CORs: ``(sense, mode)`` arrays.

        ``sense`` is ``sign(omega) = -sign((c - r) . alpha_hat)`` (0: impossible, on the edge
        normal through ``c``); ``mode`` is 0 stick (on the sticking line), +1 slip up, -1 slip down.
        """
        r = np.asarray(points, dtype=float).reshape(-1, 2)
        pr = (self.contact - r) @ self.alpha_hat
        s = -np.sign(pr)
        s = np.where(np.abs(pr) <= 1e-14 * self.scale, 0.0, s)   # omega -> inf: no consistent motion
        dx = r[:, 0] - self.contact[0]
        mode = np.where(dx == 0, 0, -s * np.sign(dx))
        return s.astype(int), mode.astype(int)

    def _arcs(self, mode):
        lo_, hi_ = self.nu
        p0 = self.phi0
        lo = np.where(mode == 0, p0 - hi_, np.where(mode > 0, p0 - hi_, p0 + lo_))
        hi = np.where(mode == 0, p0 + hi_, np.where(mode > 0, p0 - lo_, p0 + hi_))
        return lo, hi

    def contains(self, points, line_tol: float = 0.0):
        """Exact membership of CORs in the sketch (vectorised over (n, 2); a (2,) point gives a bool).

        Points with ``|x - c_x| <= line_tol * scale`` are tested as sticking CORs
        (as well as slipping ones when off the line).
        """
        arr = np.asarray(points, dtype=float)
        single = arr.ndim == 1
        r = arr.reshape(-1, 2)
        s, mode = self.kinematics(r)
        ok = s != 0
        res = np.zeros(r.shape[0], dtype=bool)
        if np.any(ok):
            lo, hi = self._arcs(mode[ok])
            res[ok] = arc_feasible(r[ok], s[ok], lo, hi, self.contact, self.radius)
            if line_tol > 0:
                near = np.abs(r[ok, 0] - self.contact[0]) <= line_tol * self.scale
                if np.any(near):
                    lo0, hi0 = self._arcs(np.zeros(int(near.sum()), dtype=int))
                    rr = r[ok][near].copy()
                    rr[:, 0] = self.contact[0]
                    st = arc_feasible(rr, s[ok][near], lo0, hi0, self.contact, self.radius)
                    sub = res[ok]
                    sub[near] |= st
                    res[ok] = sub
        return bool(res[0]) if single else res

    def _stick_ok(self, y):
        y = np.asarray(y, dtype=float).reshape(-1)
        r = np.stack([np.full_like(y, self.contact[0]), y], axis=1)
        s = np.sign(y - self.contact[1])
        s = np.where(np.abs(y - self.contact[1]) * math.sin(self.edge_angle) <= 1e-14 * self.scale, 0.0, s)
        ok = s != 0
        res = np.zeros(y.shape, dtype=bool)
        if np.any(ok):
            lo, hi = self.friction_cone
            res[ok] = arc_feasible(r[ok], s[ok], lo, hi, self.contact, self.radius)
        return res

    # ------------------------------------------------------------ sticking locus
    @cached_property
    def _dmin(self) -> float:
        """Smallest distance from the CM of a force line in the stick cone."""
        c = self.contact
        thc = math.atan2(c[1], c[0])
        lo, hi = self.friction_cone
        cn = float(np.hypot(*c))
        for target in (thc, thc + math.pi):
            if _wrap(target - lo) % (2 * math.pi) <= hi - lo:
                return 0.0
        return cn * min(abs(math.sin(lo - thc)), abs(math.sin(hi - thc)))

    @cached_property
    def stick_intervals(self) -> tuple[tuple[float, float], ...]:
        """The sticking locus as a union of ``y``-intervals on ``x = c_x`` (outward-rounded ~1e-12 relative)."""
        return _stick_intervals(self)

    @property
    def stick(self) -> tuple[float, float] | None:
        """Sticking-locus endpoints ``(y_low, y_high)`` on the sticking line, or None if empty.

        The exact union over every force direction in the cone (half-angle
        ``nu_max``) of {COR}_phi on the sticking line, found by exact membership
        (:func:`arc_feasible`) and vectorised bisection to ~1e-12 relative, the
        reported ends rounded outward. ``+-inf`` when unbounded.
        """
        iv = self.stick_intervals
        if not iv:
            return None
        return (iv[0][0], iv[-1][1])

    @property
    def stick_tipline_low(self) -> float:
        """The paper's approximation of the lower sticking endpoint: the tip line at ``x = c_x`` (section 3.5).

        NaN where the construction does not apply: the tip-line point is above
        the contact, or the locus whose tip it is has ``d > a`` (tip not on the
        tip line) or a force outside the cone.
        """
        tl = tip_line(self.contact, self.radius)
        y = tl.at_x(self.sticking_line_x)
        if not math.isfinite(y) or y >= self.contact[1]:
            return math.nan
        P = np.array([self.sticking_line_x, y])
        rp = float(np.hypot(*P))
        if rp < self.radius:
            return math.nan
        nvec = -P / rp               # force-line normal, CM -> line
        phi = math.atan2(nvec[1], nvec[0]) - _HALF_PI   # f = s perp(n), s = -1
        lo, hi = self.friction_cone
        if _wrap(phi - lo) % (2 * math.pi) > hi - lo + 1e-15:
            return math.nan
        return y

    # ------------------------------------------------------------ slipping loci
    def _nu_samples(self, k: int = 9) -> np.ndarray:
        lo, hi = self.nu
        if hi - lo <= 0:
            return np.array([lo])
        return np.linspace(lo, hi, k)

    def _zone(self, sense: int, up: bool) -> Polygon:
        """Open wedge of CORs with kinematic sense ``sense`` and slip direction up/down (polygon, large)."""
        c = self.contact
        R = 1e4 * self.scale
        # sign((c - r) . alpha_hat) = -sense  and  sign(r_x - c_x) = -sense * (+1 if up else -1)
        ah = self.alpha_hat
        sx = -sense * (1 if up else -1)
        # half-plane A: (r - c) . alpha_hat has sign +sense
        nA = ah * sense
        tA = np.array([-nA[1], nA[0]])
        hA = Polygon([c + R * tA, c + R * tA + R * nA, c - R * tA + R * nA, c - R * tA])
        xB = c[0]
        hB = Polygon([(xB, -R), (xB + sx * R, -R), (xB + sx * R, R), (xB, R)])
        return hA.intersection(hB)

    def _slip_geometry(self, up: bool) -> BaseGeometry:
        parts = []
        for nu in self._nu_samples():
            phi = self.phi0 - nu if up else self.phi0 + nu
            L = self.locus(phi)
            if L.unbounded:
                continue
            z = self._zone(L.sense, up)
            g = L.polygon.intersection(z)
            if not g.is_empty and g.area > 0:
                parts.append(g)
        if not parts:
            return Polygon()
        return shapely.union_all(parts)

    @cached_property
    def slip_up(self) -> BaseGeometry:
        """Up-slipping locus: union over ``nu`` in the interval of {COR}_{alpha-nu} within its zone (polygonal)."""
        return self._slip_geometry(True)

    @cached_property
    def slip_down(self) -> BaseGeometry:
        """Down-slipping locus: union over ``nu`` of {COR}_{alpha+nu} within its zone (polygonal)."""
        return self._slip_geometry(False)

    def _slip_nonempty(self, up: bool) -> bool:
        pts = self._slip_samples(up)[0]
        return len(pts) > 0

    # ------------------------------------------------------------ translation
    @cached_property
    def translation_mode(self) -> str | None:
        """Mode of a pure translation (COR at infinity) if one is consistent, else None."""
        c = self.contact
        thc = math.atan2(c[1], c[0])
        lo_, hi_ = self.nu
        modes = []
        for phi in (thc + math.pi, thc):   # force line through the CM
            delta = _wrap(phi - self.phi0)
            if abs(delta) > hi_:
                continue
            u = -math.cos(self.edge_angle + delta) / math.cos(delta)
            if abs(u) <= 1e-14:
                modes.append("stick")
            elif u > 0 and -hi_ <= delta <= -lo_:
                modes.append("slip_up")
            elif u < 0 and lo_ <= delta <= hi_:
                modes.append("slip_down")
        return modes[0] if modes else None

    @property
    def translation_possible(self) -> bool:
        """A COR at infinity (pure translation) is consistent: rotation-based bounds are infinite."""
        return self.translation_mode is not None

    @cached_property
    def translation_direction(self) -> np.ndarray | None:
        """Unit velocity direction of the consistent translation (along the force through the CM)."""
        if not self.translation_possible:
            return None
        c = self.contact
        f = -c / float(np.hypot(*c))
        if f @ self.n_hat <= 0:
            f = -f
        return f

    # ------------------------------------------------------------ classification
    def _elementary(self, L: DiskLocus) -> tuple[int, str]:
        """(sense, P/S/O) of an elementary locus w.r.t. the sticking line (section 3.6)."""
        if L.unbounded:
            return 0, "W"
        cx = self.contact[0]
        e = np.array([1.0 if cx > 0 else -1.0, 0.0])
        far = L.maximize(e).value
        if far <= abs(cx):
            return L.sense, "P"
        tip_side = float(L.tip @ e)
        return L.sense, ("O" if tip_side > abs(cx) else "S")

    @cached_property
    def _classification(self):
        s_p, cfg_p = self._elementary(self.locus_down)  # {COR}_{alpha+nu}
        s_m, cfg_m = self._elementary(self.locus_up)    # {COR}_{alpha-nu}
        if s_p == s_m and s_p != 0:
            sigma = s_p
            pair = (cfg_p, cfg_m)
        else:
            sigma = {"cw": -1, "ccw": 1}.get(self.rotation_sense)
            if sigma is None:
                return None, bool(self.contact[0] > 0), False, ("?", "?"), 0
            pair = (cfg_p if s_p == sigma else "W", cfg_m if s_m == sigma else "W")
        mirrored = bool(self.contact[0] > 0)
        hflip = (sigma == 1) != mirrored
        if hflip:
            # the horizontal reflection exchanges the roles of the two cone edges
            pair = pair[::-1]
        kind = _KIND_TABLE.get(pair)
        return kind, mirrored, hflip, pair, sigma

    @property
    def kind(self) -> str | None:
        """Distinct sketch of figure 3-6, ``"A"``...``"I"``, in the canonical frame (None if none applies).

        The canonical frame has the contact left of the CM and clockwise
        rotation; :attr:`mirrored` and :attr:`ccw` tell which reflections lead
        there (section 3.7). The elementary configurations (P pure slipping,
        S same-sided split, O opposite-sided split, W wrapped) are those of
        {COR}_{alpha+nu_max} and {COR}_{alpha-nu_max}.
        """
        return self._classification[0]

    @property
    def mirrored(self) -> bool:
        """Contact right of the CM (figure 3-5): the kind refers to the vertically reflected sketch."""
        return self._classification[1]

    @property
    def ccw(self) -> bool:
        """The canonical figure must be reflected about a horizontal axis to give this sketch.

        Section 3.7: the counter-clockwise sketches are the horizontal
        reflections of figure 3-6, the mirrored ones (contact right of the CM)
        its vertical reflections. A vertical reflection reverses the drawn
        rotation, so ``ccw == (sketch_sense == +1) != mirrored``. A horizontal
        reflection exchanges slip up and slip down (:meth:`expected_modes`).
        """
        return self._classification[2]

    @property
    def sketch_sense(self) -> int:
        """Rotation sense of the non-wrapped elementary loci (+1 ccw, -1 cw; 0 if undetermined)."""
        return self._classification[4]

    def expected_modes(self) -> dict[str, str] | None:
        """Figure 3-6's modes for :attr:`kind`, with up/down exchanged when :attr:`ccw` (None if no kind)."""
        k = self.kind
        if k is None:
            return None
        m = dict(KIND_MODES[k])
        if self.ccw:
            m["slip_up"], m["slip_down"] = m["slip_down"], m["slip_up"]
        return m

    @property
    def configurations(self) -> tuple[str, str]:
        """Elementary configurations (P, S, O or W) of ({COR}_{alpha+nu_max}, {COR}_{alpha-nu_max})."""
        return self._classification[3]

    @cached_property
    def modes(self) -> dict[str, str]:
        """{"stick", "slip_up", "slip_down"} -> "impossible" | "possible" | "certain" (from the exact sketch)."""
        have = {
            "stick": self.stick is not None or self.translation_mode == "stick",
            "slip_up": self._slip_nonempty(True) or self.translation_mode == "slip_up",
            "slip_down": self._slip_nonempty(False) or self.translation_mode == "slip_down",
        }
        n = sum(have.values())
        return {k: ("impossible" if not v else ("certain" if n == 1 else "possible")) for k, v in have.items()}

    @cached_property
    def rotation_sense(self) -> str:
        """"cw", "ccw" or "either" (both senses consistent for some support and some mu in the interval).

        "none" when no finite COR is consistent (only a pure translation, or nothing).
        """
        senses = set()
        for lo, hi in self.stick_intervals:
            if lo < self.contact[1]:
                senses.add(-1)
            if hi > self.contact[1]:
                senses.add(1)
        for up in (True, False):
            ss = self._slip_samples(up)[2]
            senses.update(int(v) for v in np.unique(ss))
        if senses == {-1}:
            return "cw"
        if senses == {1}:
            return "ccw"
        if not senses:
            return "none"
        return "either"

    # ------------------------------------------------------------ extremes
    def _slip_samples(self, up: bool, n: int = 256, k: int = 9):
        """Boundary samples of the slipping loci within their zones: (points, nu, sense)."""
        return _slip_samples_cached(self, up, n, k)

    def extreme(self, fn: Callable, maximize: bool = True) -> SketchExtreme:
        """The possible COR maximising (or minimising) a vectorised ``fn((n,2)) -> (n,)``.

        For functions whose extremum over a region is on its boundary (linear,
        linear-fractional): the sticking intervals (endpoints and interior
        samples, refined by Brent's method), the boundaries of the slipping loci
        over the ``nu`` interval (samples refined by Nelder-Mead in
        ``(nu, polar angle)``), the edge-normal line bounding the slip zones, and
        a COR at infinity when translation is possible.

        The reported value is attained by a possible COR (or is the limit at a
        zone boundary); ``error`` estimates how far the true extreme may lie beyond it.
        """
        sgn = 1.0 if maximize else -1.0

        def g(P):
            return sgn * np.asarray(fn(np.asarray(P, dtype=float).reshape(-1, 2)), dtype=float)

        cands = []  # (value, point, mode)
        # sticking locus
        cx = self.sticking_line_x
        for lo, hi in self.stick_intervals:
            flo, fhi = lo, hi
            big = 1e12 * self.scale
            if not math.isfinite(flo):
                flo = -big
            if not math.isfinite(fhi):
                fhi = big
            ys = np.linspace(flo, fhi, 65)
            P = np.stack([np.full_like(ys, cx), ys], 1)
            v = g(P)
            v = np.where(np.isfinite(v), v, -np.inf)
            i = int(np.argmax(v))
            cands.append((float(v[i]), P[i], "stick"))
            if 0 < i < len(ys) - 1:
                from scipy.optimize import minimize_scalar  # imported when needed: it is slow to import

                res = minimize_scalar(lambda y: -float(g([[cx, y]])[0]), bounds=(ys[i - 1], ys[i + 1]),
                                      method="bounded", options={"xatol": 1e-13 * self.scale})
                if np.isfinite(res.fun):
                    cands.append((-float(res.fun), np.array([cx, res.x]), "stick"))
        # slipping loci
        coarse_best = -np.inf
        slip_err = 0.0
        for up in (True, False):
            pts, nus, ss, hns, has = self._slip_samples(up)
            if len(pts) == 0:
                continue
            v = g(pts)
            v = np.where(np.isfinite(v), v, -np.inf)
            i = int(np.argmax(v))
            mode = "slip_up" if up else "slip_down"
            cands.append((float(v[i]), pts[i], mode))
            coarse_best = max(coarse_best, float(v[i]))
            ref = self._refine_slip(g, up, pts[i], float(nus[i]), float(hns[i]), float(has[i]))
            if ref is not None:
                cands.append((ref[0], ref[1], mode))
                slip_err = max(slip_err, ref[2])
        # translation
        if self.translation_possible:
            V = self.translation_direction
            perp = np.array([-V[1], V[0]])
            big = 1e12 * self.scale
            for sgn_side in (1.0, -1.0):
                P = (sgn_side * big * perp)[None, :]
                v = float(g(P)[0])
                if np.isfinite(v):
                    cands.append((v, np.array([math.inf, math.inf]) * sgn_side * perp, "translation"))
        if not cands:
            return SketchExtreme(math.nan, np.array([math.nan, math.nan]), "none", 0.0, ErrorDirection.EXACT)
        best = max(cands, key=lambda t: t[0])
        val = best[0]
        err = 0.0
        if best[2].startswith("slip"):
            # the last zoom step's gain bounds what further refinement could add (geometric convergence)
            err = max(10.0 * slip_err, 1e-12 * max(1.0, abs(val)))
        else:
            err = 1e-12 * max(1.0, abs(val))
        return SketchExtreme(sgn * val, np.asarray(best[1], dtype=float), best[2], err, ErrorDirection.UNKNOWN)

    def _slip_points(self, up, nus, angs):
        """Boundary points of {COR}_{alpha -+ nu} along polar angles (broadcast (k, m)), with validity mask."""
        c = self.contact
        phis = self.phi0 - nus if up else self.phi0 + nus
        fx, fy = np.cos(phis), np.sin(phis)
        m = fx * c[1] - fy * c[0]
        sgn = np.sign(m)
        nx, ny = -fy * sgn, fx * sgn
        d = np.abs(m)
        ux, uy = np.cos(angs), np.sin(angs)
        S = nx * ux + ny * uy
        dd = np.broadcast_to(d, S.shape)
        R = radial_distance(S, dd, self.radius)
        P = np.stack([R * ux * np.ones_like(S), R * uy * np.ones_like(S)], axis=-1)
        sense = np.broadcast_to(-sgn, S.shape)
        ks, km = self.kinematics(P.reshape(-1, 2))
        valid = (dd.reshape(-1) > 1e-13 * self.scale) & (ks == sense.reshape(-1)) & (km == (1 if up else -1))
        return P.reshape(-1, 2), valid

    def _refine_slip(self, g, up, p_best, nu_best, h_nu0=None, h_ang0=None, iters: int = 18):
        """Vectorised zoom refinement of a slipping extreme over (nu, polar angle).

        A 9 x 9 grid around the incumbent, shrunk 4x per step (to ~1e-9 rad), stopped
        early once two steps gain less than 1e-14 relative.
        """
        lo_, hi_ = self.nu
        x_nu, x_ang = float(nu_best), math.atan2(p_best[1], p_best[0])
        h_nu = (h_nu0 if h_nu0 else (hi_ - lo_) / 8.0) if hi_ > lo_ else 0.0
        h_ang = h_ang0 if h_ang0 else 2 * math.pi / 256
        best_v, best_p = -np.inf, None
        gain = 0.0
        quiet = 0
        gn = np.linspace(-1, 1, 9) if h_nu > 0 else np.zeros(1)
        ga = np.linspace(-1, 1, 9)
        shape = (len(gn), len(ga))
        for _ in range(iters):
            nus = np.clip(x_nu + h_nu * gn, lo_, hi_)[:, None]
            angs = (x_ang + h_ang * ga)[None, :]
            P, valid = self._slip_points(up, nus, angs)
            if not np.any(valid):
                break
            v = np.where(valid, g(P), -np.inf)
            v = np.where(np.isfinite(v), v, -np.inf)
            j = int(np.argmax(v))
            if v[j] > best_v:
                gain = float(v[j] - best_v) if np.isfinite(best_v) else 0.0
                best_v, best_p = float(v[j]), P[j].copy()
                x_nu = float(np.broadcast_to(nus, shape).reshape(-1)[j])
                x_ang = float(np.broadcast_to(angs, shape).reshape(-1)[j])
            else:
                gain = 0.0
            quiet = quiet + 1 if gain <= 1e-14 * max(1.0, abs(best_v)) else 0
            if quiet >= 2:
                break
            h_nu /= 4.0
            h_ang /= 4.0
        if best_p is None:
            return None
        return best_v, best_p, gain

    def extreme_linear(self, w, maximize: bool = True) -> SketchExtreme:
        """Extreme of ``w . r`` over the sketch (``+-inf`` when unbounded in that direction)."""
        w = check_point(w, "w")
        sgn = 1.0 if maximize else -1.0
        ws = sgn * w
        # unbounded directions
        for lo, hi in self.stick_intervals:
            if (not math.isfinite(hi) and ws[1] > 0) or (not math.isfinite(lo) and ws[1] < 0):
                return SketchExtreme(sgn * math.inf, np.array([self.sticking_line_x, math.copysign(math.inf, ws[1])]),
                                     "stick", 0.0, ErrorDirection.EXACT)
        if self.translation_possible:
            V = self.translation_direction
            perp = np.array([-V[1], V[0]])
            if abs(float(ws @ perp)) > 0:
                return SketchExtreme(sgn * math.inf, np.array([math.inf, math.inf]), "translation", 0.0,
                                     ErrorDirection.EXACT)
        return self.extreme(lambda P: P @ w, maximize=maximize)

    # ------------------------------------------------------------ drawing
    def plot(self, ax=None, path=None):
        """Draw the sketch (matplotlib): edge loci outlined, slip loci shaded, sticking locus bold."""
        import matplotlib.pyplot as plt
        own = ax is None
        if own:
            fig, ax = plt.subplots(figsize=(5, 5))
        t = np.linspace(0, 2 * np.pi, 200)
        a = self.radius
        ax.plot(a * np.cos(t), a * np.sin(t), "k-", lw=0.5)
        for L, col in ((self.locus_up, "tab:red"), (self.locus_down, "tab:blue")):
            if not L.unbounded:
                b = L.boundary(256)
                ax.plot(*np.vstack([b, b[:1]]).T, color=col, lw=0.8)
        for g, col in ((self.slip_up, "tab:red"), (self.slip_down, "tab:blue")):
            for p in getattr(g, "geoms", [g]):
                if not p.is_empty and p.geom_type == "Polygon":
                    ax.fill(*np.asarray(p.exterior.coords).T, color=col, alpha=0.3)
        for lo, hi in self.stick_intervals:
            lo_, hi_ = max(lo, -10 * a), min(hi, 10 * a)
            ax.plot([self.sticking_line_x] * 2, [lo_, hi_], "k-", lw=3)
        ax.plot(*self.contact, "ko")
        ax.set_aspect("equal")
        if own and path is not None:
            fig.savefig(path)
            plt.close(fig)
        return ax


@lru_cache(maxsize=256)
def _slip_samples_key(cx, cy, al, nlo, nhi, a, up, n, k):
    sk = CORSketch((cx, cy), al, (math.tan(nlo), math.tan(nhi)), Disk(a))
    return _slip_samples_impl(sk, up, n, k)


def _slip_samples_cached(sk: CORSketch, up, n, k):
    return _slip_samples_key(float(sk.contact[0]), float(sk.contact[1]), sk.edge_angle, sk.nu[0], sk.nu[1],
                             sk.radius, bool(up), int(n), int(k))


def _slip_nus(sk: CORSketch, up: bool, k: int) -> np.ndarray:
    """Values of nu for the slipping samples: uniform in nu and uniform in the tip distance ``a^2/d``.

    ``d(nu)`` (distance of the cone-edge force line from the CM) is concave in
    nu between its zeros, so the long loci (small ``d``) sit at one end; sampling
    ``1/d`` uniformly spreads the loci's tips evenly along the tip line.
    """
    lo, hi = sk.nu
    if hi <= lo:
        return np.array([lo])
    c = sk.contact
    nus = np.linspace(lo, hi, k)
    fine = np.linspace(lo, hi, 129)
    phis = sk.phi0 - fine if up else sk.phi0 + fine
    d = np.abs(np.cos(phis) * c[1] - np.sin(phis) * c[0])
    inv = 1.0 / np.maximum(d, 1e-12 * sk.scale)
    if np.all(np.diff(inv) >= 0) or np.all(np.diff(inv) <= 0):
        order = np.argsort(inv)
        extra = np.interp(np.linspace(inv.min(), inv.max(), k), inv[order], fine[order])
        nus = np.concatenate([nus, extra])
    return np.unique(nus)


def _batch_boundaries(f, nrm, d, a, n, m=512):
    """Boundaries of K disk loci at once: (K, n) points, arc-length resampled as in DiskLocus.boundary.

    ``f``, ``nrm``: (K, 2) force directions and line normals; ``d``: (K,) distances.
    """
    K = len(d)
    base = np.arctan2(-nrm[:, 1], -nrm[:, 0])[:, None]            # the tip direction
    ang = base + np.linspace(-math.pi, math.pi, m + 1)[None, :]
    S = np.cos(ang) * nrm[:, :1] + np.sin(ang) * nrm[:, 1:]
    R = radial_distance(S, np.broadcast_to(d[:, None], S.shape), a)
    X, Y = R * np.cos(ang), R * np.sin(ang)
    seg = np.hypot(np.diff(X, axis=1), np.diff(Y, axis=1))
    sl = np.concatenate([np.zeros((K, 1)), np.cumsum(seg, axis=1)], axis=1)
    sl = sl / sl[:, -1:] + (ang - ang[:, :1]) / (2 * math.pi) * 0.25
    sl = sl / sl[:, -1:]
    target = np.linspace(0.0, 1.0, n, endpoint=False)
    ang_t = np.stack([np.interp(target, sl[i], ang[i]) for i in range(K)])
    S2 = np.cos(ang_t) * nrm[:, :1] + np.sin(ang_t) * nrm[:, 1:]
    R2 = radial_distance(S2, np.broadcast_to(d[:, None], S2.shape), a)
    P = np.stack([R2 * np.cos(ang_t), R2 * np.sin(ang_t)], axis=-1)
    return P, ang_t


def _slip_samples_impl(sk: CORSketch, up: bool, n: int, k: int):
    """Boundary samples of the slipping loci within their zones.

    Returns ``(points, nu, sense, h_nu, h_ang)``: the last two are the local sample
    spacings in nu and in polar angle, the starting steps of the zoom refinement.
    Loci are sampled at values of nu uniform in nu and in the tip distance
    (:func:`_slip_nus`), each by ``n`` boundary points spaced by arc length, plus
    its tip, plus points next to the edge-normal line through ``c`` (the zone
    boundary where ``omega -> inf``).
    """
    c = sk.contact
    a = sk.radius
    z = np.zeros(0)
    empty = (np.zeros((0, 2)), z, z, z, z)
    nus = _slip_nus(sk, up, k)
    phis = sk.phi0 - nus if up else sk.phi0 + nus
    f = np.stack([np.cos(phis), np.sin(phis)], 1)
    mm = f[:, 0] * c[1] - f[:, 1] * c[0]                      # perp(f) . c
    keep = np.abs(mm) > 1e-13 * max(a, float(np.hypot(*c)))
    if not np.any(keep):
        return empty
    gaps = np.diff(nus)
    hn_all = (np.maximum(np.concatenate([[0.0], gaps]), np.concatenate([gaps, [0.0]])) if len(nus) > 1
              else np.zeros(1))
    f, mm, nus, hn_all = f[keep], mm[keep], nus[keep], hn_all[keep]
    sgn = np.sign(mm)
    nrm = np.stack([-f[:, 1], f[:, 0]], 1) * sgn[:, None]
    d = np.abs(mm)
    sense = -sgn
    P, ang = _batch_boundaries(f, nrm, d, a, n)
    da = np.abs(_wrap(np.diff(np.concatenate([ang, ang[:, :1]], axis=1), axis=1)))
    ha = np.maximum(da, np.roll(da, 1, axis=1))
    tipd = np.where(d < a, a * a / np.where(d > 0, d, 1.0), a)
    tips = -nrm * tipd[:, None]
    P = np.concatenate([P, tips[:, None, :]], axis=1)          # (K, n+1, 2)
    ha = np.concatenate([ha, ha.min(axis=1, keepdims=True)], axis=1)
    pts = P.reshape(-1, 2)
    nu_of = np.repeat(nus, n + 1)
    s_of = np.repeat(sense, n + 1)
    hn_of = np.repeat(hn_all, n + 1)
    ha_of = ha.reshape(-1)
    want = 1 if up else -1
    ks, km = sk.kinematics(pts)
    ok = (ks == s_of) & (km == want)
    out = [pts[ok]], [nu_of[ok]], [s_of[ok]], [hn_of[ok]], [ha_of[ok]]
    # CORs next to the zone boundary where omega -> inf, nudged into the zone
    lam = np.concatenate([-np.geomspace(1e-6, 1e3, 64)[::-1], np.geomspace(1e-6, 1e3, 64)]) * max(a, 1.0)
    eps = 1e-9 * sk.scale
    Q = c[None, None, :] + lam[None, :, None] * sk.n_hat[None, None, :] \
        + (eps * sense)[:, None, None] * sk.alpha_hat[None, None, :]          # (K, 128, 2)
    x = Q[..., 0] * f[:, :1] + Q[..., 1] * f[:, 1:]
    y = Q[..., 0] * nrm[:, :1] + Q[..., 1] * nrm[:, 1:]
    inL = disk_locus_margin(x, y, d[:, None], a) <= 0
    qs, qm = sk.kinematics(Q.reshape(-1, 2))
    inL &= (qs.reshape(inL.shape) == sense[:, None]) & (qm.reshape(inL.shape) == want)
    if np.any(inL):
        kk = np.nonzero(inL)[0]
        out[0].append(Q[inL])
        out[1].append(nus[kk])
        out[2].append(sense[kk])
        out[3].append(hn_all[kk])
        out[4].append(np.full(len(kk), 2 * math.pi / n))
    return tuple(np.concatenate(o) for o in out)


def _stick_intervals(sk: CORSketch) -> tuple[tuple[float, float], ...]:
    """Sticking locus on ``x = c_x``: exact membership on a grid, transitions refined by multisection.

    The grid covers every COR any locus of the cone can reach (``|r| <= a^2/d_min``, or a
    tangent-spaced grid when a force line of the cone passes through the CM). Components
    narrower than the grid spacing (about 1/400 of that range) could be missed; the grid
    also contains the tip-line point and points clustered at the contact.
    """
    c = sk.contact
    a = sk.radius
    cx, cy = float(c[0]), float(c[1])
    dmin = sk._dmin
    scale = sk.scale
    cn = float(np.hypot(*c))
    if dmin > 0:
        # every COR of a cone locus is within a^2/d_min (eq. 1) or a of the CM
        Rm = max(a, a * a / dmin) + cn + a
    else:
        # a force line of the cone passes through the CM: loci of nearly central forces are needles
        # of length a^2/d and half-width <= a^2/|r| about the line through the CM normal to f, so a
        # sticking COR (c_x, y) needs |c_x^2 + y c_y| <= |c| (a^2/|r| + a^2/|c|) / cos(eps): bounded
        # by (c_x^2 + 2 a^2) / |c_y| up to the factor 2 taken here.
        Rm = (2.0 * (cx * cx + 2 * a * a) / abs(cy) if cy != 0 else math.inf) + 2 * a + cn
    LIM = 1e8 * scale         # beyond this a COR is numerically a translation
    far = None
    if Rm > LIM:
        Rm, far = LIM, LIM
    u = np.linspace(-1.0, 1.0, 401)
    g = np.geomspace(1e-9 * scale, Rm, 200)
    ys = np.concatenate([cy + Rm * u, cy - g, cy + g])
    extra = []
    tl = sk.stick_tipline_low
    if math.isfinite(tl):
        extra.append(np.array([tl]))
    ys = np.unique(np.concatenate([ys] + extra))
    ys = ys[ys != cy]
    ok = sk._stick_ok(ys)
    if not np.any(ok):
        return ()
    idx = np.nonzero(ok[1:] != ok[:-1])[0]
    ins = np.where(ok[idx], ys[idx], ys[idx + 1])
    outs = np.where(ok[idx], ys[idx + 1], ys[idx])
    ins, outs = _refine_brackets(sk, ins, outs)
    # rising edges (outside -> inside) start intervals, falling edges end them
    rising = ~ok[idx]
    starts = list(outs[rising])
    ends = list(outs[~rising])
    if ok[0]:
        lo_end = -math.inf if (far is not None and sk._stick_ok([cy - far])[0]) else float(ys[0])
        starts.insert(0, lo_end)
    if ok[-1]:
        hi_end = math.inf if (far is not None and sk._stick_ok([cy + far])[0]) else float(ys[-1])
        ends.append(hi_end)
    return tuple((float(s0), float(e0)) for s0, e0 in zip(starts, ends))


def _refine_brackets(sk, ins, outs, m: int = 128, rtol: float = 1e-12):
    """Shrink each (inside, outside) bracket of the sticking set by vectorised multisection."""
    ins = np.array(ins, dtype=float)
    outs = np.array(outs, dtype=float)
    if len(ins) == 0:
        return ins, outs
    scale = sk.scale
    frac = np.linspace(0.0, 1.0, m + 2)[1:-1]
    rows = np.arange(len(ins))
    for _ in range(60):
        gap = np.abs(outs - ins)
        if np.all(gap <= rtol * np.maximum(scale, np.abs(ins))):
            break
        Y = ins[:, None] + (outs - ins)[:, None] * frac[None, :]
        ok = sk._stick_ok(Y.reshape(-1)).reshape(Y.shape)
        bad = ~ok
        has_out = bad.any(axis=1)
        first_out = np.where(has_out, np.argmax(bad, axis=1), m)
        new_in = np.where(first_out > 0, Y[rows, np.maximum(first_out - 1, 0)], ins)
        new_out = np.where(has_out, Y[rows, np.minimum(first_out, m - 1)], outs)
        ins, outs = new_in, new_out
    return ins, outs


