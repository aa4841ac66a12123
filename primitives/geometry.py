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

import functools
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
    "SYMMETRY_TOLERANCE",
    "MAX_SYMMETRY",
    "SymmetryCheck",
    "symmetry_defect",
    "detect_symmetry",
    "check_symmetry",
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


# ------------------------------------------------------------------ rotational symmetry
SYMMETRY_TOLERANCE = 1e-3
"""Relative tolerance of a rotational symmetry: the outline rotated by 360°/k about the CM must lie
within this fraction of the part's radius (its farthest point from the CM) of the outline."""

MAX_SYMMETRY = 64
"""Largest symmetry order accepted or detected (orientation sets are repeated k times)."""

_MAX_SAMPLES = 50_000
_EXACT_VERTICES = 64      # up to this many vertices, the vertex screen uses exact distances


@dataclass(frozen=True)
class SymmetryCheck:
    """How far a polygon is from mapping onto itself under a rotation by ``2π/order`` about the origin.

    Attributes
    ----------
    order : int
        The symmetry order ``k`` tested.
    defect : float
        Sound upper bound on the Hausdorff distance between the outline and its rotation
        (the part's length units).
    lower : float
        Lower bound on the same distance.
    size : float
        The part's radius about the origin (the scale of the tolerance).
    tolerance : float
        Relative tolerance: accepted when ``defect <= tolerance * size``.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> c = symmetry_defect(box(-1.5, -0.5, 1.5, 0.5), 4)
    >>> c.accepted, round(c.lower, 3) <= 1.0 <= round(c.defect, 3)
    (False, True)
    >>> symmetry_defect(box(-1.5, -0.5, 1.5, 0.5), 2).accepted
    True
    """

    order: int
    defect: float
    lower: float
    size: float
    tolerance: float = SYMMETRY_TOLERANCE

    @property
    def accepted(self) -> bool:
        return self.defect <= self.tolerance * self.size

    @property
    def relative(self) -> float:
        """``defect / size``."""
        return self.defect / self.size if self.size > 0 else math.inf

    def describe(self, units: str = "") -> str:
        """A sentence stating the distance in the part's units and relative to its radius."""
        u = f" {units}" if units else ""
        deg = 360.0 / self.order
        return (f"rotated by {deg:.4g}° about its centre of mass the outline moves by up to {self.defect:.3g}{u} "
                f"({100 * self.relative:.3g}% of the part's radius; {self.order}-fold symmetry is accepted up to "
                f"{100 * self.tolerance:.3g}%)")


class _Outline:
    """Dense samples of a polygon's outline, with a KD-tree, for the symmetry bounds."""

    def __init__(self, poly: Polygon, tol: float, coarse: bool = False):
        ring = np.asarray(poly.exterior.coords, dtype=float)
        self.ring = shapely.LineString(ring)
        self.vertices = ring[:-1]
        self.size = float(np.max(np.hypot(self.vertices[:, 0], self.vertices[:, 1])))
        seg = np.diff(ring, axis=0)
        lengths = np.hypot(seg[:, 0], seg[:, 1])
        perimeter = float(np.sum(lengths))
        h = self.size / 1000.0 if coarse else tol * self.size / 4.0
        h = max(h, perimeter / _MAX_SAMPLES, 1e-300)
        counts = np.maximum(np.ceil(lengths / h).astype(np.int64), 1)
        idx = np.repeat(np.arange(len(seg)), counts)
        start = np.repeat(np.cumsum(counts) - counts, counts)
        frac = (np.arange(int(np.sum(counts))) - start) / counts[idx]
        self.samples = ring[:-1][idx] + seg[idx] * frac[:, None]
        self.spacing = float(np.max(lengths / counts))  # every outline point is within spacing/2 of a sample

    @functools.cached_property
    def tree(self):
        """A KD-tree of the samples, built on first use (an asymmetric part is rejected on its
        vertices alone and never needs it)."""
        from scipy.spatial import cKDTree

        return cKDTree(self.samples, balanced_tree=False, compact_nodes=False)

    def directed(self, points: np.ndarray, theta: float, bound: float = math.inf) -> float:
        """Largest distance from the rotated ``points`` to the nearest outline sample (inf: beyond ``bound``)."""
        d, _ = self.tree.query(rotate(points, theta), distance_upper_bound=bound)
        return float(np.max(d))

    def vertex_distance(self, theta: float) -> float:
        """Largest exact distance from the vertices rotated by ``theta`` to the outline."""
        return float(np.max(shapely.distance(self.ring, shapely.points(rotate(self.vertices, theta)))))


def _check(outline: _Outline, k: int, tol: float, vertices_only: bool = False, bound: float = math.inf,
           poly: Polygon | None = None) -> SymmetryCheck:
    """The check of order ``k`` on ``outline``; distances beyond ``bound`` are measured on a coarse
    outline of ``poly`` (or, without it, reported as ``lower = bound, defect = inf``)."""
    th = 2 * math.pi / k
    if vertices_only and len(outline.vertices) <= _EXACT_VERTICES:
        # exact distances of the vertices (a lower bound on the outline's), without the samples' tree
        d = max(outline.vertex_distance(th), outline.vertex_distance(-th))
        return SymmetryCheck(k, math.inf, d, outline.size, tol)
    pts = outline.vertices if vertices_only else outline.samples
    half = outline.spacing / 2
    reach = bound + half
    d = max(outline.directed(pts, th, reach), outline.directed(pts, -th, reach))
    if math.isinf(d):
        if poly is None or vertices_only:
            return SymmetryCheck(k, math.inf, bound, outline.size, tol)
        coarse = _Outline(poly, tol, coarse=True)
        c = _check(coarse, k, tol)
        return SymmetryCheck(k, c.defect, max(c.lower, bound), outline.size, tol)
    # every outline point lies within half a spacing of a sample: the sampled distance is within
    # half a spacing of the true one on each side (and the vertices give only a lower bound)
    upper = math.inf if vertices_only else d + 2 * half
    return SymmetryCheck(k, upper, max(d - half, 0.0), outline.size, tol)


def symmetry_defect(poly: Polygon, k: int, tol: float = SYMMETRY_TOLERANCE) -> SymmetryCheck:
    """Bounds on the distance between ``poly``'s outline and its rotation by ``2π/k`` about the origin.

    The outline is sampled at a spacing ``h`` of at most ``tol/4`` of the part's radius
    (coarser only for outlines longer than 50000 such steps); since the distance to a set is
    1-Lipschitz, the sampled Hausdorff distance ``D`` gives ``D - h/2 <= true <= D + h``.
    Distances beyond ten times the tolerance are measured on a coarser sampling (a thousandth
    of the radius), with the same bounds.

    Parameters
    ----------
    poly : shapely Polygon
        The part, its centre of mass at the origin.
    k : int
        Symmetry order (``k = 1`` is the identity).
    tol : float
        Relative tolerance stored in the result (see :attr:`SymmetryCheck.accepted`).

    Returns
    -------
    SymmetryCheck
    """
    k = int(k)
    outline = _Outline(poly, tol)
    if k <= 1:
        return SymmetryCheck(1, 0.0, 0.0, outline.size, tol)
    return _check(outline, k, tol, bound=10 * tol * outline.size, poly=poly)


def detect_symmetry(poly: Polygon, tol: float = SYMMETRY_TOLERANCE, max_order: int = MAX_SYMMETRY,
                    near: float | None = None) -> tuple[int, SymmetryCheck | None]:
    """The largest rotational symmetry order of ``poly`` about the origin within ``tol``.

    Orders up to ``min(max_order, number of vertices)`` are tried from the largest down; each is
    first screened on the vertices (a lower bound), then confirmed on the sampled outline (an
    upper bound, :func:`symmetry_defect`). Returns ``(order, near_miss)`` where ``near_miss``
    is the check of the largest order that is not accepted, is not a divisor of ``order``, and
    lies within ``near`` (default ``10 * tol``) of the part's radius -- a nearly symmetric part
    (None if there is none).

    Examples
    --------
    >>> import math
    >>> from shapely.geometry import Polygon, box
    >>> detect_symmetry(box(-2, -1, 2, 1))[0], detect_symmetry(box(-1, -1, 1, 1))[0]
    (2, 4)
    >>> hexagon = Polygon([(round(math.cos(i * math.pi / 3), 4), round(math.sin(i * math.pi / 3), 4))
    ...                    for i in range(6)])
    >>> detect_symmetry(hexagon)[0]
    6
    """
    outline = _Outline(poly, tol)
    near = 10 * tol if near is None else near
    scale = outline.size
    top = min(int(max_order), len(outline.vertices))
    order, rejected = 1, []
    for k in range(top, 1, -1):
        v = _check(outline, k, tol, vertices_only=True, bound=near * scale)
        if v.lower > tol * scale:
            rejected.append(v)
            continue
        c = _check(outline, k, tol, bound=near * scale)
        if c.accepted:
            order = k
            break
        rejected.append(c)
    # the largest higher order the part is close to (rejected on the vertices or on the outline)
    miss = None
    for c in rejected:
        beyond = c.lower > near * scale or (math.isinf(c.defect) and c.lower >= near * scale)
        if order % c.order == 0 or beyond:
            continue
        if math.isinf(c.defect):
            c = _check(outline, c.order, tol, bound=near * scale)
        if c.lower <= near * scale and math.isfinite(c.defect):
            miss = c
            break
    return order, miss


def check_symmetry(poly: Polygon, k: int, field: str = "symmetry", tol: float = SYMMETRY_TOLERANCE,
                   units: str = "") -> SymmetryCheck:
    """Verify a declared symmetry order ``k`` of ``poly`` about the origin (its CM).

    Raises
    ------
    InputError
        If ``k`` is not an integer in ``[1, MAX_SYMMETRY]`` or the outline rotated by ``2π/k``
        is not within ``tol`` of the part's radius of itself.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> check_symmetry(box(-1, -1, 1, 1), 4).accepted
    True
    >>> check_symmetry(box(-1.5, -0.5, 1.5, 0.5), 4)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    primitives.errors.InputError: symmetry: the part does not have 4-fold symmetry: rotated by 90° about ...
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 1 <= int(k) <= MAX_SYMMETRY:
        raise InputError(field, f"must be an integer from 1 to {MAX_SYMMETRY}, got {k!r}")
    c = symmetry_defect(poly, int(k), tol)
    if not c.accepted:
        raise InputError(field, f"the part does not have {int(k)}-fold symmetry: {c.describe(units)}")
    return c
