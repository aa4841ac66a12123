"""The paper's fence-alignment formulas (section 4, eqs. 5-15), reported beside the exact bound.

These are the tip-line approximation (eqs. 5-10) and the corrected bound
(eqs. 11-15) in the canonical clockwise problem of
:mod:`primitives.fence.alignment`: the contact is ``c = |c| (-cos beta, sin beta)``,
``c`` is its distance from the CM and ``a`` the support radius. They are not
guarantees: ``docs/findings.md`` records how far they fall from the exact
maximum, and :func:`primitives.fence.fence_alignment` reports them with their
signed error.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..numerics.quadrature import quad_smooth

__all__ = ["eq5_residual", "tip_on_cm_side", "transition_betas", "y_sliplow", "x_sliplow", "y_sticklow",
           "x_sticklow", "y_bound_slip", "x_adnl", "y_dip", "paper_regime", "paper_rate", "paper_distance"]


def eq5_residual(beta, phi, c: float, a: float):
    """Eq. 5 written as a residual: ``(a² + c²) − (−a² tan β tan(φ + β))``.

    Eq. 5 (``a² + c² = −a² tan β tan(α ± ν + β)``, φ = α ± ν) is the condition
    for the tip of {COR}_φ to lie on the sticking line. Multiplying by
    ``cos β cos(φ + β)`` it is ``a² cos φ + c² cos β cos(φ + β) = 0``.
    The paper says the tip is on the CM side when the residual is negative;
    :func:`tip_on_cm_side` gives the correct rule (for β < π/2 and a
    clockwise locus, the CM side goes with a **positive** residual).
    """
    beta = np.asarray(beta, dtype=float)
    return (a * a + c * c) + a * a * np.tan(beta) * np.tan(phi + beta)


def tip_on_cm_side(beta, phi, c: float, a: float):
    """True where the tip of {COR}_φ (eq. 1 on the tip line) lies on the CM side of the sticking line.

    In the clockwise problem the tip is ``−r_tip·φ̂`` with
    ``r_tip = −a²/(c cos(φ + β))`` (eq. 7) and the sticking line is
    ``x = −c cos β``. A "wrapped" locus (``cos(φ + β) ≥ 0``) counts as having its
    tip on the far side from the CM, as in the paper.
    """
    beta = np.asarray(beta, dtype=float)
    cp = np.cos(phi + beta)
    with np.errstate(divide="ignore", invalid="ignore"):
        rt = -a * a / (c * cp)
        tip_x = -rt * np.cos(phi)
    xs = -c * np.cos(beta)
    same = np.where(xs < 0, tip_x > xs, tip_x < xs)
    return np.where(cp < 0, same, np.where(xs < 0, False, True))


def transition_betas(phi: float, c: float, a: float):
    """Eq. 6: the collision angles β in (0, π) at which the tip of {COR}_φ crosses the sticking line.

    ``tan β = (c² tan φ ± sqrt(c⁴ tan² φ − 4a²(a² + c²)))/(2a²)`` (roots of eq. 5
    as a quadratic in tan β). Returns a sorted tuple (empty when complex).
    """
    u = math.tan(phi)
    disc = c ** 4 * u * u - 4 * a * a * (a * a + c * c)
    if not math.isfinite(u) or disc < 0:
        return ()
    root = math.sqrt(disc)
    out = []
    for sgn in (1.0, -1.0):
        t = (c * c * u + sgn * root) / (2 * a * a)
        out.append(math.atan(t) % math.pi)
    return tuple(sorted(set(out)))


def y_sliplow(beta, phi, c: float, a: float):
    """Eq. 7: distance from the line of motion to the tip of {COR}_φ (slipping-lowest, tip line).

    ``y = c sin β + r_tip sin φ`` with ``r_tip = −a²/(c cos(φ + β))`` (eq. 1).
    """
    beta = np.asarray(beta, dtype=float)
    return c * np.sin(beta) - a * a * np.sin(phi) / (c * np.cos(phi + beta))


def x_sliplow(beta, phi, c: float, a: float):
    """Eq. 8: indefinite integral of eq. 7 in β (eq. 4, dx = y dβ).

    ``x = −c cos β − (a² sin φ/(2c))·log|(1 + sin(φ + β))/(1 − sin(φ + β))|``.
    """
    beta = np.asarray(beta, dtype=float)
    s = np.sin(phi + beta)
    with np.errstate(divide="ignore"):
        return -c * np.cos(beta) - a * a * math.sin(phi) / (2 * c) * np.log(np.abs((1 + s) / (1 - s)))


def y_sticklow(beta, c: float, a: float):
    """Eq. 9: distance from the line of motion to the tip line ∩ sticking line, ``(c² + a²)/(c sin β)``."""
    beta = np.asarray(beta, dtype=float)
    return (c * c + a * a) / (c * np.sin(beta))


def x_sticklow(beta, c: float, a: float):
    """Eq. 10: indefinite integral of eq. 9, ``((c² + a²)/(2c))·log|(1 − cos β)/(1 + cos β)|``."""
    beta = np.asarray(beta, dtype=float)
    cb = np.cos(beta)
    with np.errstate(divide="ignore"):
        return (c * c + a * a) / (2 * c) * np.log(np.abs((1 - cb) / (1 + cb)))


def _tip_radius_of_curvature(r, a: float, form: str):
    """Tip radius of curvature ``s`` of {COR}: eq. 12's ``a⁴/r³`` ("eq12", the largest),
    eq. 2 as printed ``r/(1/2 + r⁴/a⁴)`` ("eq2"), or the measured ``a⁴/(2r³)`` ("measured")."""
    r = np.asarray(r, dtype=float)
    if form == "eq12":
        return a ** 4 / r ** 3
    if form == "eq2":
        return r / (0.5 + r ** 4 / a ** 4)
    if form == "measured":
        return a ** 4 / (2 * r ** 3)
    raise InputError("form", f"unknown curvature form {form!r}")


def y_bound_slip(beta, phi, c: float, a: float, form: str = "eq12"):
    """Eq. 11: ``c sin β + (r_tip − s) sin φ + s`` (lowest point of the osculating tip circle)."""
    beta = np.asarray(beta, dtype=float)
    rt = -a * a / (c * np.cos(phi + beta))
    s = _tip_radius_of_curvature(rt, a, form)
    return c * np.sin(beta) + (rt - s) * math.sin(phi) + s


def x_adnl(beta, phi, c: float, a: float):
    """Eq. 13: indefinite integral of the eq. 11 correction ``s (1 − sin φ)`` with eq. 12's ``s = a⁴/r_tip³``.

    ``x = −(c³/a²)(1 − sin φ)(sin(φ + β) − sin³(φ + β)/3)``.
    """
    u = np.sin(phi + np.asarray(beta, dtype=float))
    return -(c ** 3) / (a * a) * (1 - math.sin(phi)) * (u - u ** 3 / 3.0)


def y_dip(beta, c: float, a: float, form: str = "eq12"):
    """Eq. 15 (eq. 14 evaluated at the tip line ∩ sticking line), generalised to radius ``a``.

    ``y_dip = s(r_x)(1 + cos(α_x + β))/sin β`` with ``r_x`` the distance from
    the CM to ``X`` = tip line ∩ sticking line, ``X = −r_x(cos α_x, sin α_x)``,
    ``tan α_x = (a² + c² cos² β)/(c² sin β cos β)`` (eq. 15 with a = 1:
    ``(1 + c² + tan² β)/(c² tan β)``) and ``s`` eq. 12's ``a⁴/r_x³`` by default
    (then ``s = a⁴ cos³ α_x/(c³ cos³ β)``, eq. 15's numerator).
    """
    beta = np.asarray(beta, dtype=float)
    xx = -c * np.cos(beta)
    xy = -(a * a / c + c * np.cos(beta) ** 2) / np.sin(beta)
    rx = np.hypot(xx, xy)
    ax = np.arctan2(-xy, -xx)
    s = _tip_radius_of_curvature(rx, a, form)
    return s * (1 + np.cos(ax + beta)) / np.sin(beta)


def paper_regime(beta, alpha: float, nu: float, c: float, a: float):
    """The paper's regime at β: ``"slip+"`` (lowest COR is the tip of {COR}_{α+ν}),
    ``"slip-"`` (tip of {COR}_{α−ν}) or ``"stick"`` (tip line ∩ sticking line), section 4.

    The α+ν locus contributes in the down-slipping zone (left of the sticking
    line), the α−ν locus in the up-slipping zone (right). With the tips in
    their usual order (α+ν right of α−ν), opposite sides mean sticking-lowest.
    """
    beta = float(beta)
    xs = -c * math.cos(beta)
    cp = math.cos(alpha + nu + beta)
    if cp < 0:
        tip_x = a * a / (c * cp) * math.cos(alpha + nu)
        if tip_x < xs:
            return "slip+"
    cm = math.cos(alpha - nu + beta)
    if cm < 0:
        tip_x = a * a / (c * cm) * math.cos(alpha - nu)
        if tip_x > xs:
            return "slip-"
    return "stick"


def paper_rate(beta, alpha: float, nu: float, c: float, a: float, corrected: bool = False, form: str = "eq12"):
    """The paper's advance rate dx/dβ = y (eq. 4) at β: eq. 7 or eq. 9 (``corrected``: eq. 11 or eq. 9 + eq. 15)."""
    out = []
    for b in np.atleast_1d(np.asarray(beta, dtype=float)):
        reg = paper_regime(b, alpha, nu, c, a)
        if reg == "stick":
            y = float(y_sticklow(b, c, a))
            if corrected:
                y += float(y_dip(b, c, a, form))
        else:
            phi = alpha + nu if reg == "slip+" else alpha - nu
            y = float(y_bound_slip(b, phi, c, a, form) if corrected else y_sliplow(b, phi, c, a))
        out.append(y)
    return np.asarray(out)


def paper_distance(beta0: float, beta1: float, alpha: float, nu: float, c: float, a: float,
                   corrected: bool = False, form: str = "eq12"):
    """The paper's push distance from β0 to β1 (section 4).

    Splits [β0, β1] at the eq. 6 transition angles of {COR}_{α±ν} (and at the
    wrapping angles, where a tip leaves to infinity), decides the regime on
    each piece from the tip positions, and sums closed forms: eq. 8 for
    slipping-lowest and eq. 10 for sticking-lowest pieces. With ``corrected``
    it adds eq. 13 (slipping; exact only with eq. 12's ``s``; other forms
    are integrated numerically) and the eq. 15 dip integrated numerically
    (sticking).

    Returns
    -------
    (float, list)
        The distance and the pieces ``(b0, b1, regime)``.
    """
    cuts = {beta0, beta1}
    for phi in (alpha + nu, alpha - nu):
        for t in transition_betas(phi, c, a):
            if beta0 < t < beta1:
                cuts.add(t)
        w = (math.pi / 2 - phi) % math.pi  # cos(φ + β) = 0
        for k in (-1, 0, 1):
            t = w + k * math.pi
            if beta0 < t < beta1:
                cuts.add(t)
    cuts = sorted(cuts)
    total, pieces = 0.0, []
    for b0, b1 in zip(cuts[:-1], cuts[1:]):
        if b1 <= b0:
            continue
        reg = paper_regime(0.5 * (b0 + b1), alpha, nu, c, a)
        pieces.append((b0, b1, reg))
        if reg == "stick":
            d = float(x_sticklow(b1, c, a) - x_sticklow(b0, c, a))
            if corrected:
                d += quad_smooth(lambda b: y_dip(b, c, a, form), b0, b1)
        else:
            phi = alpha + nu if reg == "slip+" else alpha - nu
            if math.cos(phi + b0) >= 0 or math.cos(phi + b1) >= 0:
                total = math.inf
                continue
            d = float(x_sliplow(b1, phi, c, a) - x_sliplow(b0, phi, c, a))
            if corrected:
                if form == "eq12":
                    d += float(x_adnl(b1, phi, c, a) - x_adnl(b0, phi, c, a))
                else:
                    d += quad_smooth(lambda b, phi=phi: y_bound_slip(b, phi, c, a, form) - y_sliplow(b, phi, c, a),
                                     b0, b1)
        total += d
    return total, pieces
