"""The workspace: where the part and the pusher may be (the table or belt, its bounds and obstacles)."""
from __future__ import annotations

from dataclasses import dataclass

import shapely
from shapely.geometry import box
from shapely.geometry.base import BaseGeometry

__all__ = ["Workspace", "overlaps"]


@dataclass(frozen=True)
class Workspace:
    """Where the part and the pusher may be.

    Attributes
    ----------
    bounds : (xmin, ymin, xmax, ymax) or None
        The table (or belt) rectangle; ``None`` means unbounded.
    obstacles : tuple of Polygon
        Fixed obstacles the part and the pusher must not touch.
    belt : Polygon or None
        The conveyor belt region (drawn; conveyor fences use it).
    """

    bounds: tuple[float, float, float, float] | None = None
    obstacles: tuple[BaseGeometry, ...] = ()
    belt: BaseGeometry | None = None

    @property
    def region(self) -> BaseGeometry | None:
        return None if self.bounds is None else box(*self.bounds)

    @property
    def obstacle_union(self) -> BaseGeometry | None:
        return shapely.union_all(list(self.obstacles)) if self.obstacles else None

    def admits(self, geom: BaseGeometry | None, extra: BaseGeometry | None = None) -> str | None:
        """``None`` if ``geom`` lies in the workspace and misses every obstacle, else the reason."""
        if geom is None or geom.is_empty:
            return None
        reg = self.region
        if reg is not None and not reg.buffer(1e-9).covers(geom):
            return "leaves the workspace bounds"
        obs = self.obstacle_union
        if obs is not None and overlaps(geom, obs):
            return "hits an obstacle"
        if extra is not None and not extra.is_empty and overlaps(geom, extra):
            return "hits another object's region"
        return None


def overlaps(a: BaseGeometry, b: BaseGeometry, tol: float = 1e-9) -> bool:
    """True if ``a`` and ``b`` share more than boundary contact."""
    if not a.intersects(b):
        return False
    inter = a.intersection(b)
    if inter.is_empty:
        return False
    if inter.area > tol * max(1.0, a.area, b.area) * 1e-3:
        return True
    # lower-dimensional contact: a line/point pusher path crossing a region's interior
    if a.area == 0.0 or b.area == 0.0:
        return inter.length > tol or (a.area == 0 and b.area > 0 and b.buffer(-tol).intersects(a))
    return False
