"""Closed forms of the paper's section 2 and 3.2 (eqs. 1-3), with their stated validity.

These are the paper's formulas, kept for comparison with the exact locus of
:mod:`primitives.mechanics.locus`. Where a formula is only valid in a range, or is
not what the exact locus shows, the docstring says so and the tests
(``tests/primitives/test_cor_locus_disk.py``) check the claim against the numerical locus.

References
----------
M. A. Peshkin and A. C. Sanderson, "The Motion of a Pushed, Sliding Object,
Part 2: Contact Friction", CMU-RI-TR-86-7, 1986.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..geometry import check_finite, check_point, check_positive

_FLOAT_MAX = float(np.finfo(float).max)

__all__ = ["r_tip", "r_tip_exact", "tip_line", "TipLine", "tip_curvature", "friction_angle"]


def r_tip(edge_angle: float, contact, radius: float = 1.0) -> float:
    """Distance from the CM to the tip of {COR}_alpha, eq. 1: ``r_tip = a^2 / (alpha_hat . c)``.

    Parameters
    ----------
    edge_angle : float
        Edge angle ``alpha`` (radians); the frictionless force is along the edge
        normal, at ``alpha - pi/2``.
    contact : (2,) array_like
        Contact point ``c`` relative to the CM.
    radius : float
        Disk radius ``a``.

    Returns
    -------
    float
        ``a^2 / |alpha_hat . c|`` (``inf`` when the edge normal through ``c``
        passes through the CM).

    Notes
    -----
    Validity: ``|alpha_hat . c|`` is the distance ``d`` of the force line from
    the CM. Eq. 1 is exact for ``d <= a``. For ``d > a`` the exact tip is on the
    support circle, at distance ``a`` (see :func:`r_tip_exact`); eq. 1 then
    *under*-states it (``alpha_hat . c = 1.5, a = 1``: eq. 1 gives 0.667, the
    locus reaches 1.0). Confirmed in ``tests/primitives/test_cor_locus_disk.py``.

    Examples
    --------
    >>> r_tip(math.pi / 2, (0.5, 0.0))    # alpha_hat = (0, 1): alpha . c = 0 -> force through CM
    inf
    >>> round(r_tip(0.0, (0.5, -0.2)), 12)
    2.0
    """
    a = check_positive(radius, "radius")
    al = check_finite(edge_angle, "edge_angle")
    c = check_point(contact, "contact")
    d = abs(math.cos(al) * c[0] + math.sin(al) * c[1])
    if d <= 1e-13 * max(a, float(np.hypot(*c))):
        return math.inf          # the force line passes through the CM (to rounding)
    return float(a * a / d)


def r_tip_exact(edge_angle: float, contact, radius: float = 1.0) -> float:
    """Exact tip distance of the disk locus: eq. 1 for ``|alpha_hat . c| <= a``, ``a`` beyond."""
    a = check_positive(radius, "radius")
    v = r_tip(edge_angle, contact, a)
    return max(v, a)


@dataclass(frozen=True)
class TipLine:
    """The tip line (section 2, figure 2-3): ``point + s * direction``.

    Attributes
    ----------
    point : (2,) ndarray
        Foot of the perpendicular from the CM: ``-(a^2/|c|^2) c``, on the far side of the CM from ``c``.
    direction : (2,) ndarray
        Unit direction, perpendicular to ``c``.
    distance : float
        ``a^2 / |c|``.
    """

    point: np.ndarray
    direction: np.ndarray
    distance: float

    def at_x(self, x: float) -> float:
        """``y`` of the tip line at abscissa ``x`` (``nan`` if the line is vertical).

        On the line ``P . u = -distance`` (``u = c/|c|``, section 2), so
        ``y = (-distance - x u_x) / u_y``. A nearly vertical line (a contact
        almost on the x-axis: ``|c_y|`` below about ``1e-308 |c|``) meets
        ``x`` beyond the floats: ``+-inf`` then, with the exact sign, rather
        than an overflowing division.

        Examples
        --------
        >>> tip_line((0.0, 1.0)).at_x(3.0)
        -1.0
        >>> tip_line((0.5, 1e-310)).at_x(0.5)      # the exact y is -(a^2 + c_x^2)/c_y = -1.25e310
        -inf
        """
        ux, uy = float(self.direction[1]), -float(self.direction[0])
        if uy == 0:
            return math.nan
        num = -float(self.distance) - float(x) * ux
        if abs(num) >= abs(uy) * _FLOAT_MAX:       # |y| > the largest float
            return math.copysign(math.inf, num) * math.copysign(1.0, uy)
        return num / uy


def tip_line(contact, radius: float = 1.0) -> TipLine:
    """The tip line: the locus of the tips of {COR}_alpha as alpha varies (section 2).

    It is the line perpendicular to ``c`` at distance ``a^2/|c|`` from the CM, on
    the side opposite ``c``: the tip of {COR}_alpha is at ``-(a^2/(alpha_hat . c)) alpha_hat``
    (eq. 1, with ``alpha_hat . c > 0``), whose projection on ``c/|c|`` is ``-a^2/|c|``
    for every alpha. Valid while eq. 1 is (``|alpha_hat . c| <= a``); tips of loci
    with ``|alpha_hat . c| > a`` are on the support circle instead.

    Examples
    --------
    >>> tl = tip_line((0.0, 1.0))
    >>> tl.point.tolist(), tl.distance
    ([-0.0, -1.0], 1.0)
    """
    a = check_positive(radius, "radius")
    c = check_point(contact, "contact")
    cn = float(np.hypot(*c))
    if cn == 0:
        raise InputError("contact", "must not be at the centre of mass")
    u = c / cn
    dist = a * a / cn
    return TipLine(point=-dist * u, direction=np.array([-u[1], u[0]]), distance=dist)


def tip_curvature(r_tip: float, radius: float = 1.0, form: str = "paper") -> float:
    """Radius of curvature ``s`` of the locus boundary at the tip.

    Parameters
    ----------
    r_tip : float
        Tip distance (eq. 1).
    radius : float
        Disk radius ``a``.
    form : {"paper", "measured"}
        ``"paper"``: eq. 2 as printed, ``s = r_tip / (1/2 + r_tip^4/a^4)``.
        ``"measured"``: ``s = a^4 / (2 r_tip^3)``, the curvature of the witch of
        Agnesi that bounds the exact locus near its tip.

    Notes
    -----
    The tests fit a circle to boundary points near the tip of the exact locus
    and find the ``"measured"`` form (to ~1e-6); eq. 2 as printed is larger by
    the factor ``4 r^4 / (a^4 + 2 r^4)`` (4/3 at ``r = a`` to 2 as ``r -> inf``).
    Eq. 11 uses ``s`` in an upper bound where an over-estimate of ``s`` is on the
    safe side, so eq. 2 keeps that bound conservative. Valid for ``r_tip >= a``.

    Examples
    --------
    >>> tip_curvature(2.0, 1.0, "measured")
    0.0625
    >>> round(tip_curvature(2.0, 1.0, "paper"), 6)
    0.121212
    """
    r = check_positive(r_tip, "r_tip")
    a = check_positive(radius, "radius")
    if form == "paper":
        return r / (0.5 + r ** 4 / a ** 4)
    if form == "measured":
        return a ** 4 / (2 * r ** 3)
    raise InputError("form", f"must be 'paper' or 'measured', got {form!r}")


def friction_angle(mu) -> float:
    """Half-angle of the friction cone, eq. 3: ``nu = atan(mu_c)``.

    Examples
    --------
    >>> round(friction_angle(1.0), 12) == round(math.pi / 4, 12)
    True
    """
    m = check_finite(mu, "mu")
    if m < 0:
        raise InputError("mu", f"friction must be non-negative, got {m}")
    return math.atan(m)
