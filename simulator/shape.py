"""Part shapes as the simulator sees them: convex hull, real and bridging hull edges, symmetry.

Everything here is computed from the part's own vertices (part frame, CM at
the origin), never taken from a plan's declarations: the rotational symmetry
used to compare orientations is :func:`rotational_symmetry` of the polygon.

A straight fence touches a polygon only at vertices of its convex hull. A
hull edge that is not an edge of the polygon *bridges* a concavity; a fence's
front line can lie flush against it (touching its two end vertices), but a
fence's *end* inside the bridged concavity would touch the polygon's concave
boundary, which the fence simulation does not model (it reports such a trial
as not verified).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["PartShape", "part_shape", "rotational_symmetry", "polygon_ccw"]


def polygon_ccw(poly) -> np.ndarray:
    """Vertices ``(n, 2)`` counter-clockwise, without a closing repeat or collinear/repeated vertices."""
    from primitives.errors import InputError

    v = np.asarray(poly, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3 or not np.all(np.isfinite(v)):
        raise InputError("part", "must be an (n, 2) array of finite polygon vertices, n >= 3")
    if np.allclose(v[0], v[-1]):
        v = v[:-1]
    x, y = v[:, 0], v[:, 1]
    area2 = float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    if area2 == 0.0:
        raise InputError("part", "polygon has zero area")
    if area2 < 0:
        v = v[::-1]
    scale = float(np.max(np.abs(v)))
    keep = []
    n = len(v)
    for i in range(n):
        p, q, r = v[i - 1], v[i], v[(i + 1) % n]
        cr = (q[0] - p[0]) * (r[1] - q[1]) - (q[1] - p[1]) * (r[0] - q[0])
        if np.hypot(*(q - p)) <= 1e-14 * scale:
            continue
        if abs(cr) <= 1e-13 * scale * scale:
            continue
        keep.append(i)
    return v[keep]


def rotational_symmetry(poly, tol: float = 1e-9) -> int:
    """Order of the part's rotational symmetry about its CM (the origin), from its vertices.

    The largest ``k`` such that rotating the polygon by ``2π/k`` about the
    origin maps every vertex onto a vertex and every edge onto an edge (within
    ``tol`` times the part's size); 1 for an asymmetric part. A disk has no
    orientation to check and is not handled here.

    Examples
    --------
    >>> rotational_symmetry([(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)])
    2
    >>> rotational_symmetry([(-1, -1), (1, -1), (1, 1), (-1, 1)])
    4
    >>> rotational_symmetry([(0, 0), (2, 0), (0, 1)])
    1
    """
    v = polygon_ccw(poly)
    n = len(v)
    scale = float(np.max(np.hypot(v[:, 0], v[:, 1])))
    for k in range(n, 1, -1):
        if n % k:
            continue
        ang = 2 * math.pi / k
        c, s = math.cos(ang), math.sin(ang)
        rv = np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]], -1)
        d = np.hypot(rv[:, None, 0] - v[None, :, 0], rv[:, None, 1] - v[None, :, 1])
        j = np.argmin(d, axis=1)
        if np.max(d[np.arange(n), j]) > tol * scale:
            continue
        # edges onto edges: the successor of vertex i maps onto the successor of its image
        if np.all(j[(np.arange(n) + 1) % n] == (j + 1) % n):
            return k
    return 1


@dataclass(frozen=True)
class PartShape:
    """A polygonal part prepared for the fence simulation.

    Attributes
    ----------
    polygon : (n, 2) ndarray
        The part's vertices, counter-clockwise (collinear vertices removed).
    hull : (m, 2) ndarray
        Convex hull, counter-clockwise.
    real_edge : (m,) bool ndarray
        Whether hull edge ``j`` (``hull[j] -> hull[j+1]``) is an edge of the polygon
        (False: it bridges a concavity).
    normals : (m, 2) ndarray
        Inward unit normals of the hull edges (part frame).
    radius : float
        Circumradius about the CM.
    symmetry : int
        :func:`rotational_symmetry` of the polygon.
    """

    polygon: np.ndarray
    hull: np.ndarray
    real_edge: np.ndarray
    normals: np.ndarray
    radius: float
    symmetry: int


def part_shape(poly) -> PartShape:
    """Hull, real/bridge edges, inward normals and symmetry of a polygonal part (CM at the origin)."""
    from .integrate import convex_hull_ccw

    v = polygon_ccw(poly)
    hull = convex_hull_ccw(v)
    m = len(hull)
    scale = float(np.max(np.hypot(v[:, 0], v[:, 1])))
    # polygon index of every hull vertex
    idx = [int(np.argmin(np.hypot(v[:, 0] - h[0], v[:, 1] - h[1]))) for h in hull]
    n = len(v)
    real = np.zeros(m, dtype=bool)
    for j in range(m):
        a, b = idx[j], idx[(j + 1) % m]
        chain = [(a + t) % n for t in range(1, (b - a) % n)]
        if not chain:
            real[j] = True
            continue
        # intermediate vertices all on the hull edge: still a real (subdivided) edge
        p, q = hull[j], hull[(j + 1) % m]
        e = q - p
        L = float(np.hypot(*e))
        off = np.abs((v[chain, 0] - p[0]) * e[1] - (v[chain, 1] - p[1]) * e[0]) / L
        real[j] = bool(np.all(off <= 1e-12 * scale))
    e = np.roll(hull, -1, axis=0) - hull
    L = np.hypot(e[:, 0], e[:, 1])
    normals = np.stack([-e[:, 1], e[:, 0]], -1) / L[:, None]
    return PartShape(polygon=v, hull=hull, real_edge=real, normals=normals, radius=scale,
                     symmetry=rotational_symmetry(v))
