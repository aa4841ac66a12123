"""Support regions (a disk or a polygonal footprint about the CM) and support certificates.

A support region ``S`` holds every support distribution a part may have: its
loads are non-negative and their centroid is the CM (the origin of the part
frame). This module keys regions for caches, samples their boundaries for the
LPs of :mod:`primitives.mechanics.locus`, and defines
:class:`SupportCertificate`, an explicit distribution that produces a given COR.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..geometry import Disk

__all__ = ["SupportCertificate", "support_key", "boundary_samples", "inside_support"]


def support_key(support) -> tuple:
    """A hashable key for a validated support (used for caching)."""
    if isinstance(support, Disk):
        return ("disk", float(support.radius))
    coords = np.asarray(support.exterior.coords, dtype=float)[:-1]
    return ("polygon",) + tuple(map(tuple, np.round(coords, 15).tolist()))


@lru_cache(maxsize=512)
def _support_from_key(key):
    if key[0] == "disk":
        return Disk(key[1])
    from shapely.geometry import Polygon

    return Polygon(key[1:])


def inside_support(support, r: np.ndarray) -> bool:
    """Whether the point ``r`` (part frame) lies in the support region (a :class:`~primitives.geometry.Disk`
    about the CM, or a shapely polygon; its boundary included).

    Examples
    --------
    >>> import numpy as np, shapely
    >>> inside_support(shapely.box(-1, -1, 1, 1), np.array([0.5, 1.0])), inside_support(shapely.box(-1, -1, 1, 1), np.array([2.0, 0.0]))
    (True, False)
    """
    if isinstance(support, Disk):
        return float(np.hypot(*r)) <= support.radius
    import shapely

    return bool(shapely.intersects_xy(support, float(r[0]), float(r[1])))


def _disk_samples(a: float, r: np.ndarray, n: int) -> np.ndarray:
    psi = (np.arange(n) + 0.5) * (2 * math.pi / n)
    pts = [a * np.column_stack([np.cos(psi), np.sin(psi)])]
    rho = float(np.hypot(*r))
    if rho < a:
        th = np.arange(n) * (2 * math.pi / n) + math.atan2(-r[1], -r[0])
        u = np.column_stack([np.cos(th), np.sin(th)])
        ru = u @ r
        t = -ru + np.sqrt(np.maximum(ru * ru - rho * rho + a * a, 0.0))
        pts.append(r + t[:, None] * u)
    elif rho > 0:
        half = math.asin(min(1.0, a / rho))
        base = math.atan2(-r[1], -r[0])
        th = base + half * (np.arange(n) + 0.5 - n / 2) / (n / 2)
        u = np.column_stack([np.cos(th), np.sin(th)])
        ru = u @ r
        disc = np.sqrt(np.maximum(ru * ru - rho * rho + a * a, 0.0))
        pts.append(r + (-ru - disc)[:, None] * u)
        pts.append(r + (-ru + disc)[:, None] * u)
    return np.vstack(pts)


class _PolyData:
    """Per-polygon constants (vertices, edges, circumradius), cached by coordinate bytes."""

    __slots__ = ("A", "E", "scale", "arc")

    def __init__(self, A):
        self.A = A
        self.E = np.roll(A, -1, axis=0) - A
        self.scale = float(np.max(np.hypot(A[:, 0], A[:, 1])))
        self.arc = {}

_POLY_CACHE: dict = {}


def _polydata(coords: np.ndarray) -> _PolyData:
    key = coords.tobytes()
    pd = _POLY_CACHE.get(key)
    if pd is None:
        if len(_POLY_CACHE) > 512:
            _POLY_CACHE.clear()
        pd = _POLY_CACHE[key] = _PolyData(np.array(coords, dtype=float))
    return pd


def _ranks(k: np.ndarray) -> np.ndarray:
    """``concatenate([arange(1, m + 1) / (m + 1) for m in k])``, vectorised."""
    tot = int(k.sum())
    start = np.repeat(np.cumsum(k) - k, k)
    j = np.arange(tot) - start + 1
    return j / np.repeat(k + 1, k)


@lru_cache(maxsize=256)
def _arc_samples(key: tuple, n: int) -> np.ndarray:
    """Vertices plus about ``n`` points uniform in arc length (independent of r: cached)."""
    A = np.asarray(key, dtype=float)
    E = np.roll(A, -1, axis=0) - A
    L = np.hypot(E[:, 0], E[:, 1])
    k = np.maximum(0, np.ceil(n * L / L.sum()).astype(int) - 1)
    e = np.repeat(np.arange(len(A)), k)
    j = _ranks(k)
    out = np.vstack([A, A[e] + j[:, None] * E[e]])
    out.setflags(write=False)
    return out


def _polygon_samples(coords: np.ndarray, r: np.ndarray, n: int) -> np.ndarray:
    pd = _polydata(coords)
    A, E = pd.A, pd.E
    base = pd.arc.get(n)
    if base is None:
        base = pd.arc[n] = _arc_samples(tuple(map(tuple, A.tolist())), n)
    # uniform in the angle seen from r (vectorised over all edges)
    da = A - r
    db = da + E
    dth = np.arctan2(da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0], np.einsum("ij,ij->i", da, db))
    th0 = np.arctan2(da[:, 1], da[:, 0])
    k = np.maximum(0, np.ceil(n * np.abs(dth) / (2 * math.pi)).astype(int) - 1)
    if not k.sum():
        return np.array(base)
    e = np.repeat(np.arange(len(A)), k)
    th = th0[e] + dth[e] * _ranks(k)
    ux, uy = np.cos(th), np.sin(th)
    # r + t u = A + s E; crossing with u gives s = ((r - A) x u) / (E x u)
    Ee = E[e]
    den = Ee[:, 0] * uy - Ee[:, 1] * ux
    ok = np.abs(den) > 1e-300
    ra = r - A[e]
    sv = np.clip((ra[:, 0] * uy - ra[:, 1] * ux)[ok] / den[ok], 0.0, 1.0)
    return np.vstack([base, A[e[ok]] + sv[:, None] * Ee[ok]])


def _scale_of(support) -> float:
    if isinstance(support, Disk):
        return support.radius
    return _polydata(np.asarray(support.exterior.coords, dtype=float)[:-1]).scale


def boundary_samples(support, r, n: int) -> np.ndarray:
    """Sample points of ``dS`` for the LP at COR ``r`` (never within 1e-12 of ``r``)."""
    r = np.asarray(r, dtype=float)
    if isinstance(support, Disk):
        pts = _disk_samples(support.radius, r, n)
        scale = support.radius
    else:
        coords = np.asarray(support.exterior.coords, dtype=float)[:-1]
        pts = _polygon_samples(coords, r, n)
        scale = _polydata(coords).scale
    d = np.hypot(pts[:, 0] - r[0], pts[:, 1] - r[1])
    return pts[d > 1e-12 * scale]


@dataclass(frozen=True)
class SupportCertificate:
    """A support distribution that makes ``r`` the COR of a push.

    The loads and ``cor_mass`` sum to 1 and satisfy ``sum loads_i points_i +
    cor_mass r = 0`` (centroid at the CM) and the balance
    ``(f, c x f) = lam (sum_i loads_i (v_i, w_i x v_i) + (cor_friction, r x cor_friction))``.

    Attributes
    ----------
    points : (k, 2) ndarray
        Support points (on the boundary of the support region).
    loads : (k,) ndarray
        Their normal loads (>= 0).
    cor_mass : float
        Load at the COR itself (0 when the COR is outside the support).
    cor_friction : (2,) ndarray
        Static friction force at the COR point (``|cor_friction| <= cor_mass``).
    sense : int
        +1 counter-clockwise, -1 clockwise.
    lam : float
        Ratio of pushing force to table friction (``> 0``).
    residual : float
        Largest absolute error of the centroid and wrench equations.
    """

    points: np.ndarray
    loads: np.ndarray
    cor_mass: float
    cor_friction: np.ndarray
    sense: int
    lam: float
    residual: float
