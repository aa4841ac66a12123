"""The COR locus interface shared by the disk closed form and the polygon-support locus.

{COR}_f is the set of centres of rotation that some support distribution on the
support region makes possible for a frictionless push of direction ``f`` at the
contact ``c`` (part frame, CM at the origin); see :mod:`.disk` for the mechanics.
"""
from __future__ import annotations

import abc
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from shapely.geometry import LineString, Polygon

from ...errors import InputError
from ...geometry import check_point
from ..support import SupportCertificate

__all__ = ["CORLocus", "LocusExtreme"]


@dataclass(frozen=True)
class LocusExtreme:
    """Maximum of a function over a locus: ``value`` at ``point``. Unpacks as ``value, point``."""

    value: float
    point: np.ndarray

    def __iter__(self):
        yield self.value
        yield self.point


class CORLocus(abc.ABC):
    """Abstract frictionless COR locus {COR}_f (immutable).

    Attributes
    ----------
    contact : (2,) ndarray
        Contact point ``c`` relative to the CM.
    force_dir : (2,) ndarray
        Unit force direction ``f``.
    support : Disk or shapely Polygon
        The support region.

    Subclasses implement :meth:`contains`, :meth:`boundary`, :attr:`tip`,
    :attr:`sense` and :meth:`support_for`; the other methods have generic
    (polygonal, approximate) defaults that exact subclasses override.
    """

    contact: np.ndarray
    force_dir: np.ndarray
    support: object

    @abc.abstractmethod
    def contains(self, points):
        """Membership: bool for a (2,) point, bool ndarray for (n, 2) points."""

    @abc.abstractmethod
    def boundary(self, n: int = 256) -> np.ndarray:
        """``n`` boundary points, a counter-clockwise ring (not closed)."""

    @property
    @abc.abstractmethod
    def tip(self) -> np.ndarray:
        """The COR farthest from the CM ((2,) ndarray; inf-valued if unbounded)."""

    @property
    @abc.abstractmethod
    def sense(self) -> int:
        """Rotation sense shared by every COR of the locus (+1 ccw, -1 cw)."""

    @abc.abstractmethod
    def support_for(self, r) -> SupportCertificate:
        """A support distribution making ``r`` the COR (raises InputError if none)."""

    @property
    def unbounded(self) -> bool:
        """True when the force line passes through the CM (a COR at infinity is possible)."""
        return False

    @cached_property
    def polygon(self) -> Polygon:
        """Shapely polygon of :meth:`boundary` (cached; for drawing and coarse geometry)."""
        return Polygon(self.boundary(256))

    def line_intervals(self, point, direction) -> list[tuple[float, float]]:
        """Parameter intervals ``(t0, t1)`` where ``point + t direction`` is in the locus.

        Generic default: intersection with :attr:`polygon` (approximate).
        """
        p0 = check_point(point, "point")
        u = check_point(direction, "direction")
        nu = float(u @ u)
        if nu == 0:
            raise InputError("direction", "must be non-zero")
        R = 4.0 * float(np.max(np.hypot(*self.boundary(64).T))) + float(np.hypot(*p0))
        span = R / math.sqrt(nu)
        seg = LineString([p0 - span * u, p0 + span * u])
        inter = self.polygon.intersection(seg)
        out = []
        for g in getattr(inter, "geoms", [inter]):
            if g.is_empty or g.geom_type != "LineString":
                continue
            q = np.asarray(g.coords)
            ts = sorted(float((x - p0) @ u) / nu for x in q[[0, -1]])
            out.append((ts[0], ts[1]))
        return sorted(out)

    def maximize(self, fn_or_weights) -> LocusExtreme:
        """Maximum of ``w . r`` (or of a vectorised ``fn((n,2)) -> (n,)``) over the boundary samples."""
        pts = self.boundary(1024)
        vals = _apply(fn_or_weights, pts)
        i = int(np.argmax(vals))
        return LocusExtreme(float(vals[i]), pts[i].copy())


def _apply(fn_or_weights, pts):
    if callable(fn_or_weights):
        return np.asarray(fn_or_weights(pts), dtype=float)
    w = check_point(fn_or_weights, "weights")
    return pts @ w
