"""Shared geometry and input validation.

Conventions used throughout :mod:`primitives`:

* Angles are in **radians**, counter-clockwise positive.
* Lengths are in the part's own units (whatever the polygon or radius was
  given in); nothing is rescaled.
* Mechanics functions work in the *primitive frame* of the paper: the CM of
  the part is the origin and the pusher moves along **+x**.
* ``perp(x, y) = (-y, x)`` and ``cross(a, b) = a_x b_y - a_y b_x``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.validation import explain_validity

from .errors import InputError

__all__ = [
    "Disk",
    "as_polygon",
    "as_support",
    "check_finite",
    "check_positive",
    "check_mu",
    "check_point",
    "rotation",
    "rotate",
    "perp",
    "cross",
    "circumradius",
]


@dataclass(frozen=True)
class Disk:
    """A disk-shaped support region (or part) of radius ``radius`` centred on the CM.

    Examples
    --------
    >>> Disk(1.0).radius
    1.0
    """

    radius: float

    def __post_init__(self):
        check_positive(self.radius, "radius")

    @property
    def polygon(self) -> Polygon:
        """A 256-gon inscribed in the disk (for drawing only)."""
        return shapely.Point(0.0, 0.0).buffer(self.radius, quad_segs=64)


def check_finite(value, field: str) -> float:
    """Return ``value`` as a float, raising :class:`InputError` for NaN/inf/non-numbers."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(field, f"must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(field, f"must be finite, got {v}")
    return v


def check_positive(value, field: str) -> float:
    """Return ``value`` as a finite float > 0."""
    v = check_finite(value, field)
    if v <= 0.0:
        raise InputError(field, f"must be positive, got {v}")
    return v


def check_point(value, field: str) -> np.ndarray:
    """Return ``value`` as a finite float array of shape (2,)."""
    try:
        p = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(field, f"must be a 2-vector of numbers, got {value!r}") from None
    if p.shape != (2,):
        raise InputError(field, f"must be a 2-vector, got shape {np.shape(value)}")
    if not np.all(np.isfinite(p)):
        raise InputError(field, f"must be finite, got {p.tolist()}")
    return p


def check_mu(mu_c, field: str = "mu_c") -> tuple[float, float]:
    """Normalise a pusher-part friction bound to an interval ``(mu_min, mu_max)``.

    A number ``m`` means the interval ``(0, m)``: the true friction is only
    known to lie below ``m``.

    Examples
    --------
    >>> check_mu(0.25)
    (0.0, 0.25)
    >>> check_mu((0.1, 0.3))
    (0.1, 0.3)
    """
    if isinstance(mu_c, (tuple, list, np.ndarray)):
        if len(mu_c) != 2:
            raise InputError(field, f"must be a number or an interval (mu_min, mu_max), got {mu_c!r}")
        lo = check_finite(mu_c[0], field + "[0]")
        hi = check_finite(mu_c[1], field + "[1]")
    else:
        lo, hi = 0.0, check_finite(mu_c, field)
    if lo < 0 or hi < 0:
        raise InputError(field, f"friction must be non-negative, got {(lo, hi)}")
    if lo > hi:
        raise InputError(field, f"interval is reversed: mu_min={lo} > mu_max={hi}")
    return (lo, hi)


def as_polygon(value, field: str = "polygon") -> Polygon:
    """Validate and return a simple polygon with positive area.

    ``value`` may be a shapely Polygon or an (n, 2) array of vertices
    (either orientation; the result is counter-clockwise).

    Raises
    ------
    InputError
        If the polygon has fewer than 3 vertices, non-finite coordinates,
        holes, zero area, or is self-intersecting.
    """
    if isinstance(value, Polygon):
        poly = value
        if len(poly.interiors):
            raise InputError(field, "polygon must not have holes")
        coords = np.asarray(poly.exterior.coords, dtype=float)[:-1]
    else:
        try:
            coords = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InputError(field, "must be an (n, 2) array of vertex coordinates") from None
        if coords.ndim != 2 or coords.shape[1] != 2:
            raise InputError(field, f"must be an (n, 2) array of vertices, got shape {coords.shape}")
    if len(coords) < 3:
        raise InputError(field, f"polygon needs at least 3 vertices, got {len(coords)}")
    if not np.all(np.isfinite(coords)):
        raise InputError(field, "polygon has non-finite coordinates")
    poly = Polygon(coords)
    scale = float(np.max(np.abs(coords))) or 1.0
    x, y = coords[:, 0], coords[:, 1]
    signed_area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    spread = np.linalg.svd(coords - coords.mean(axis=0), compute_uv=False)
    if abs(signed_area) <= 1e-12 * scale * scale and spread[-1] <= 1e-9 * scale:
        raise InputError(field, "polygon has zero area (its vertices are collinear)")
    if not poly.is_valid:
        raise InputError(field, f"polygon is not simple ({explain_validity(poly)})")
    if poly.area <= 1e-12 * scale * scale:
        raise InputError(field, "polygon has zero area")
    return shapely.orient_polygons(poly) if hasattr(shapely, "orient_polygons") else shapely.geometry.polygon.orient(poly, 1.0)


def as_support(value, field: str = "support"):
    """Return ``value`` as a :class:`Disk` or a validated polygon containing the CM (origin)."""
    if isinstance(value, Disk):
        return value
    poly = as_polygon(value, field)
    if not poly.covers(shapely.Point(0.0, 0.0)):
        raise InputError(field, "the centre of mass (origin) lies outside the support region")
    return poly


def rotation(theta: float) -> np.ndarray:
    """2x2 counter-clockwise rotation matrix."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def rotate(points, theta: float) -> np.ndarray:
    """Rotate (n, 2) points counter-clockwise by ``theta`` about the origin."""
    return np.asarray(points, dtype=float) @ rotation(theta).T


def perp(v) -> np.ndarray:
    """``perp(x, y) = (-y, x)``, vectorised over the last axis."""
    v = np.asarray(v, dtype=float)
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def cross(a, b):
    """2-D cross product ``a_x b_y - a_y b_x``, vectorised over the last axis."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def circumradius(support) -> float:
    """Radius of the smallest disk centred on the CM (origin) containing ``support``."""
    if isinstance(support, Disk):
        return support.radius
    coords = np.asarray(support.exterior.coords, dtype=float)
    return float(np.max(np.hypot(coords[:, 0], coords[:, 1])))
