"""Rates of a disk pushed by a point, tabulated over the collision parameter (sections 5 and 6).

At collision parameter ``beta`` the contact is ``a(-cos beta, sin beta)`` and the
pusher moves along +x (sketch frame, CM at the origin). The advance per change
of ``beta`` (eq. 19) and the rotation per change of ``beta`` have their extremes
over the COR sketch of the friction interval; :func:`rate_table` tabulates them
on a fixed grid of ``beta`` with sound interpolation, shared by
:mod:`.push_aside` and :mod:`.herding`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import InputError
from ..geometry import Disk
from ..mechanics.sketch.factory import cor_sketch

__all__ = ["BETA_MIN", "RatesAt", "RateTable", "advance_rate", "eq23", "rate_table", "sketch_rates"]


BETA_MIN = 0.01
"""Smallest collision parameter (radians) for which bounds are computed."""

_U_MIN = 1e-7          # last tabulated node is π/2 - _U_MIN

_SKETCH_TOL = 1e-9     # stated accuracy of the sketch extremes (unit disk)

_HALF_PI = 0.5 * math.pi


def eq23(beta, radius: float = 1.0):
    """Paper's maximum encounter length (eq. 23), tip-line approximation.

    ``x_encounter = -a ln((1 - cos β)/(1 + cos β)) = 2a ln cot(β/2)``: the
    integral from ``β`` to ``π/2`` of the corrected eq. 22,
    ``a (sin β + (1 + cos²β)/sin β) = 2a / sin β``. Not a bound (see
    :func:`push_aside_bounds` for its signed error against the exact maximum).

    Examples
    --------
    >>> round(float(eq23(math.pi / 2)), 12)
    0.0
    >>> round(float(eq23(math.pi / 4)), 6)   # 2 ln cot(pi/8) = 2 ln(1 + sqrt 2)
    1.762747
    """
    b = np.asarray(beta, dtype=float)
    return -radius * np.log((1.0 - np.cos(b)) / (1.0 + np.cos(b)))


def _eq22_corrected(beta):
    """Integrand of eq. 23 (eq. 22 corrected), unit disk: sin β + (1 + cos²β)/sin β."""
    b = np.asarray(beta, dtype=float)
    return np.sin(b) + (1.0 + np.cos(b) ** 2) / np.sin(b)


def advance_rate(points, beta):
    """``dx/dβ`` of eq. 19 for CORs ``points`` ((n, 2), unit disk), vectorised.

    ``a (sin β + cos β / tan θ)`` with ``tan θ = x_r / y_r`` (eq. 20), i.e.
    ``(r · t) / x_r`` with ``t = (sin β, cos β)``.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    sb, cb = math.sin(beta), math.cos(beta)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (p[:, 0] * sb + p[:, 1] * cb) / p[:, 0]


@dataclass(frozen=True)
class RatesAt:
    """Extreme rates over the COR sketch at one collision parameter (unit disk).

    Attributes
    ----------
    beta : float
    kind : str
        Sketch kind (figure 3-6): "G", "H" or "I" for a point pushing a disk
        ("?" when only the advance rates were asked for).
    advance_max, advance_min : float
        Max/min of ``dx/dβ`` (eq. 19) over the whole sketch (exact numeric).
    advance_stick_low, advance_stick_high : float
        ``dx/dβ`` at the lower / upper end of the sticking locus
        (``sin β - y``), for checking the paper's claim about θ extremes.
    advance_tipline : float
        ``2 / sin β``: the tip-line value (eqs. 20-22 corrected).
    spin_max, spin_min : float
        Max/min of ``|dξ/dβ| = cos β / |x_r|`` over the sketch.
    stick_low, stick_high : float
        Exact ends of the sticking locus (y on the sticking line).
    stick_tipline_low : float
        The paper's tip-line approximation of ``stick_low`` (eq. 20).
    """

    beta: float
    kind: str
    advance_max: float
    advance_min: float
    advance_stick_low: float
    advance_stick_high: float
    advance_tipline: float
    spin_max: float
    spin_min: float
    stick_low: float
    stick_high: float
    stick_tipline_low: float


@lru_cache(maxsize=2048)
def _disk_sketch(beta: float, mu_lo: float, mu_hi: float):
    sb, cb = math.sin(beta), math.cos(beta)
    return cor_sketch((-cb, sb), _HALF_PI - beta, (mu_lo, mu_hi), Disk(1.0))


@lru_cache(maxsize=65536)
def sketch_rates(beta: float, mu_lo: float, mu_hi: float, whole: bool = False,
                 spin_min: bool = True, spin: bool = True) -> RatesAt:
    """Extreme rates of eq. 19 and of the rotation (re-derived) over the COR sketch at ``β`` (unit disk).

    Parameters
    ----------
    beta : float
        Collision parameter in ``(0, π/2)``.
    mu_lo, mu_hi : float
        Pusher-disk friction interval.
    whole : bool
        If True, take every extreme over the whole sketch with
        ``CORSketch.extreme`` / ``extreme_linear`` (slow: a few hundred ms).
        If False (production), take the advance extremes at the exact ends of
        the sticking locus (``CORSketch.stick``, 1e-9) -- the paper's claim
        (section 5.1) that the extremes of θ occur there, which the tests
        verify against ``whole=True`` over a grid of β and μ -- and the rotation
        extremes from the structure of the sketch: sticking CORs turn the disk
        at rate exactly 1 and down-slipping ones slower, so the maximum is 1
        whenever sticking is possible and up-slipping impossible (checked with
        ``CORSketch.modes``; otherwise the whole-sketch extreme is used); the
        minimum is 0 when ``mu_lo == 0`` (frictionless translation) and the
        whole-sketch extreme (leftmost COR) otherwise.
    spin_min : bool
        If False, skip the (slow, for ``mu_lo > 0``) minimum rotation rate and
        report NaN for it.
    spin : bool
        If False, skip both rotation rates (NaN), e.g. when only the advance
        rates are tabulated.

    Returns
    -------
    RatesAt

    Notes
    -----
    When ``mu_lo == 0`` the frictionless translation (``dx/dβ = 1/sin β``, no
    rotation) is merged in.
    """
    sb, cb = math.sin(beta), math.cos(beta)
    tip = 2.0 / sb
    y_tip = -(1.0 + cb * cb) / sb
    if mu_hi == 0.0:
        v = 1.0 / sb
        return RatesAt(beta, "translation", v, v, v, v, tip, 0.0, 0.0, -math.inf, math.inf, y_tip)
    sk = _disk_sketch(beta, mu_lo, mu_hi)
    st = sk.stick
    if st is None:
        ylo, yhi = math.nan, math.nan
        s_lo = s_hi = math.nan
    else:
        ylo, yhi = float(st[0]), float(st[1])
        s_lo, s_hi = sb - ylo, sb - yhi
    if whole:
        def fn(p):
            return advance_rate(p, beta)

        amax = float(sk.extreme(fn, maximize=True).value)
        amin = float(sk.extreme(fn, maximize=False).value)

        def spin(p):
            x = p[:, 0]
            with np.errstate(divide="ignore", invalid="ignore"):
                return np.where(x < 0, cb / np.abs(x), 0.0)

        spin_max = float(sk.extreme(spin, maximize=True).value)
        spin_min_v = float(sk.extreme(spin, maximize=False).value)
    else:
        if st is None:
            raise RuntimeError(f"empty sticking locus at beta={beta}: the push-aside sketch must be of kind G, H or I")
        amax, amin = s_lo, s_hi
        if not spin:
            spin_max = math.nan
        elif sk.modes.get("slip_up") == "impossible":
            spin_max = 1.0
        else:  # pragma: no cover - not expected for a point pushing a disk
            def spin(p):
                x = p[:, 0]
                with np.errstate(divide="ignore", invalid="ignore"):
                    return np.where(x < 0, cb / np.abs(x), 0.0)

            spin_max = float(sk.extreme(spin, maximize=True).value)
        if mu_lo == 0.0:
            spin_min_v = 0.0
        elif not (spin and spin_min):
            spin_min_v = math.nan
        else:
            xmin = float(sk.extreme_linear((1.0, 0.0), maximize=False).value)
            spin_min_v = cb / -xmin if xmin < 0 else 0.0
    if mu_lo == 0.0:  # the frictionless translation is a possible motion too
        v = 1.0 / sb
        amax, amin = max(amax, v), min(amin, v)
        spin_min_v = 0.0
    tl = getattr(sk, "stick_tipline_low", y_tip)
    try:
        tl = float(tl)
    except (TypeError, ValueError):
        tl = y_tip
    kind = str(sk.kind) if (whole or spin) else "?"   # the classification costs more than the rates
    return RatesAt(beta, kind, amax, amin, s_lo, s_hi, tip, spin_max, spin_min_v, ylo, yhi, tl)


def _nodes(breaks: tuple[float, ...] = ()) -> tuple[np.ndarray, tuple[int, ...]]:
    """Graded β nodes and the indices of the breakpoints among them.

    Every piece between consecutive breakpoints (and the end point π/2, which
    is appended later) holds an odd number of nodes, so the half grid of each
    piece shares both of its ends with the full grid.
    """
    lo = np.geomspace(BETA_MIN, 0.12, 30)
    mid = np.linspace(0.12, _HALF_PI - 0.12, 48)
    hi = _HALF_PI - np.geomspace(0.12, _U_MIN, 44)
    b = np.unique(np.concatenate([lo, mid, hi]))
    br = sorted(x for x in breaks if b[1] < x < b[-2])
    # drop base nodes too close to a breakpoint, then insert it, with dense nodes just after it
    # (the rates bend sharply over a few hundredths of a radian past the kind-I onset)
    for x in br:
        b = b[np.abs(b - x) > 1e-3 * max(x, 1e-3)]
        extra = x + np.array([-0.01, -0.003, 2e-4, 1e-3, 3e-3, 6e-3, 0.01, 0.015, 0.02, 0.03, 0.045, 0.06])
        b = b[(b < x - 0.012) | (b > x + 0.065)]
        b = np.concatenate([b, extra[(extra > b[0]) & (extra < _HALF_PI - 0.12)]])
    b = np.unique(np.concatenate([b, br]))
    ends = [0] + [int(np.searchsorted(b, x)) for x in br]
    full = np.append(b, _HALF_PI)
    pieces = ends + [len(full) - 1]
    out = [full[: pieces[0] + 1]]
    for i0, i1 in zip(pieces[:-1], pieces[1:]):
        seg = full[i0:i1 + 1]
        if len(seg) % 2 == 0:   # even count: add the midpoint of the widest gap
            k = int(np.argmax(np.diff(seg)))
            seg = np.insert(seg, k + 1, 0.5 * (seg[k] + seg[k + 1]))
        out.append(seg[1:])
    nodes = np.concatenate(out)[:-1]    # without π/2
    idx = tuple(int(np.searchsorted(nodes, x)) for x in br)
    return nodes, idx

_FIELDS = ("advance_max", "advance_min", "advance_stick_low", "advance_stick_high", "advance_tipline",
           "spin_max", "spin_min")


class RateTable:
    """Tabulated rates over ``β`` for one friction interval (unit disk), filled lazily per rate.

    ``integral(name, beta0)`` returns ``(value, error)`` of ``∫_{β0}^{π/2}``
    of the named rate, vectorised over ``beta0``; see the module docstring for
    the error statement. ``values[name]`` holds the tabulated rate at ``beta``.
    """

    def __init__(self, mu_lo: float, mu_hi: float, source: str):
        if source not in ("sketch", "tipline"):
            raise InputError("source", f"unknown rate source {source!r}")
        self.mu = (mu_lo, mu_hi)
        self.source = source
        # the rates have a slope kink where the sketch becomes kind I, tan β = 2 μ_max (eq. 24, which the
        # tests confirm to 1e-5); the splines are split there
        brk = (math.atan(2.0 * mu_hi),) if (source == "sketch" and mu_hi > 0.0) else ()
        self.beta, self._breaks = _nodes(brk)
        self._vals: dict[str, np.ndarray] = {}
        self._anti: dict[str, tuple] = {}
        self._kinds = None

    def _rates(self, name: str | None):
        lo, hi = self.mu
        spin = bool(name) and name.startswith("spin")
        return [sketch_rates(float(x), lo, hi, False, name == "spin_min", spin) for x in self.beta]

    @property
    def kinds(self) -> tuple[str, ...]:
        if self._kinds is None:
            if self.source == "tipline":
                self._kinds = tuple("tipline" for _ in self.beta)
            else:
                lo, hi = self.mu
                self._kinds = tuple(("translation" if hi == 0.0 else str(_disk_sketch(float(x), lo, hi).kind))
                                    for x in self.beta)
        return self._kinds

    @property
    def values(self) -> RateTable:
        return self

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in _FIELDS:
            raise KeyError(name)
        if name not in self._vals:
            b = self.beta
            if self.source == "tipline":  # paper's approximation only, for testing the integration machinery
                v = np.ones_like(b) if name.startswith("spin") else _eq22_corrected(b)
            else:
                rates = self._rates(name)
                v = np.array([getattr(r, name) for r in rates], dtype=float)
            self._vals[name] = v
        return self._vals[name]

    def rate(self, name: str, beta):
        from scipy.interpolate import PchipInterpolator

        return PchipInterpolator(self.beta, self[name])(np.asarray(beta, dtype=float))

    def _antiderivative(self, name: str):
        if name in self._anti:
            return self._anti[name]
        from scipy.interpolate import CubicSpline

        # Integrate in w = ln tan(β/2) (dβ = sin β dw): the integrands g = rate · sin β
        # stay bounded as β → 0 where the rates grow like 1/β. The end point π/2
        # (w = 0) is appended by linear extrapolation of the last two nodes; the
        # extrapolated piece has width _U_MIN, its possible error is padded.
        # Separate splines on the pieces between breakpoints (slope kinks).
        b = self.beta
        bb = np.append(b, _HALF_PI)
        ww = np.log(np.tan(0.5 * bb))
        ww[-1] = 0.0
        v = self[name]
        # a non-finite rate at a node makes every integral starting at or below it unbounded
        bad = np.flatnonzero(~np.isfinite(v))
        j0 = int(bad[-1]) + 1 if len(bad) else 0
        if j0 >= len(b) - 2:
            raise RuntimeError(f"rate {name} is not finite near beta = pi/2")
        slope = (v[-1] - v[-2]) / (b[-1] - b[-2])
        vend = v[-1] + slope * (_HALF_PI - b[-1])
        ga = np.append(v, vend) * np.sin(bb)
        ends = [0] + [i for i in self._breaks] + [len(bb) - 1]
        pieces = []
        for i0, i1 in zip(ends[:-1], ends[1:]):
            if i1 <= j0:
                continue
            i0 = max(i0, j0)
            if (i1 - i0) % 2 == 1:   # odd number of intervals (after dropping bad nodes): start one later
                i0 += 1
            if i1 - i0 < 2:
                continue
            full = CubicSpline(ww[i0:i1 + 1], ga[i0:i1 + 1]).antiderivative()
            half = CubicSpline(ww[i0:i1 + 1:2], ga[i0:i1 + 1:2]).antiderivative()
            pieces.append((ww[i0], ww[i1], full, half))
        top_pad = 2.0 * _U_MIN * (abs(v[-1]) + abs(slope) * _U_MIN)
        b_first = float(2.0 * math.atan(math.exp(pieces[0][0])))
        self._anti[name] = (pieces, top_pad, b_first)
        return self._anti[name]

    def integral(self, name: str, beta0):
        pieces, top_pad, b_first = self._antiderivative(name)
        b0 = np.asarray(beta0, dtype=float)
        bc = np.clip(b0, b_first, _HALF_PI)
        w0 = np.log(np.tan(0.5 * bc))
        v = np.zeros_like(w0)
        vh = np.zeros_like(w0)
        for wlo, whi, full, half in pieces:
            wc = np.clip(w0, wlo, whi)
            v = v + (full(whi) - full(wc))
            vh = vh + (half(whi) - half(wc))
        err = np.abs(v - vh) + _SKETCH_TOL * (_HALF_PI - bc) + top_pad + 1e-15 * np.abs(v)
        v = np.where(b0 < b_first, np.inf, v)
        return v, err


@lru_cache(maxsize=64)
def rate_table(mu_lo: float, mu_hi: float, source: str = "sketch") -> RateTable:
    """The (cached) :class:`RateTable` for the friction interval ``[mu_lo, mu_hi]``."""
    return RateTable(float(mu_lo), float(mu_hi), source)
