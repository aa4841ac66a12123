"""Functions of beliefs the planner needs: canonical keys, the remaining uncertainty, the part's region."""
from __future__ import annotations

import shapely
from shapely import affinity
from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry

from primitives.arcs import TWO_PI, ArcSet
from primitives.contract import Belief

__all__ = ["belief_key", "belief_measure", "orientation_spread", "tight_occupancy"]


def round_key(x: float, nd: int = 9) -> float:
    v = round(float(x), nd)
    return 0.0 if v == 0 else v


def belief_key(b: Belief) -> tuple:
    """A hashable canonical key: equal keys mean equal beliefs (up to 1e-9 rounding)."""
    pos = shapely.normalize(shapely.set_precision(b.positions, 1e-9))
    arcs = () if b.is_disk else tuple((round_key(s), round_key(m)) for s, m in b.orientations.arcs)
    return (shapely.to_wkb(pos), arcs, b.mu_c, b.symmetry)


def orientation_spread(arcs: ArcSet, symmetry: int = 1) -> float:
    """Width of the smallest arc containing ``arcs`` modulo ``2π/symmetry`` (radians).

    Scaling angles by ``symmetry`` maps one period onto the full circle; the
    smallest covering arc is the circle minus the largest gap between arcs.

    Examples
    --------
    >>> import math
    >>> round(orientation_spread(ArcSet.from_arcs([(0.1, 0.1), (0.1 + math.pi, 0.1 + math.pi)]), 2), 12)
    0.0
    >>> round(orientation_spread(ArcSet.from_arcs([(0.0, 0.2), (6.2, 6.2)]), 1), 6)
    0.283185
    """
    if arcs.is_empty:
        return 0.0
    k = max(int(symmetry), 1)
    scaled = ArcSet.from_arcs([(k * s, k * (s + m)) for s, m in arcs.arcs])
    if scaled.is_full:
        return TWO_PI / k
    iv = scaled.intervals()
    gaps = [((iv[(i + 1) % len(iv)][0] - iv[i][1]) % TWO_PI) for i in range(len(iv))]
    if len(iv) == 1:
        gaps = [TWO_PI - iv[0][1] + iv[0][0]]
    return max(TWO_PI - max(gaps), 0.0) / k


def _fold(b: Belief) -> ArcSet:
    """Orientations folded onto one symmetry period (for measures)."""
    if b.symmetry > 1:
        return b.orientations.modulo(TWO_PI / b.symmetry)
    return b.orientations


def belief_measure(b: Belief, goal_positions=None, goal_orientations=None) -> tuple[float, float, float]:
    """Remaining uncertainty of a belief, smaller is better (used for the best belief reached).

    The tuple, compared lexicographically, is

    1. the orientation measure (radians, modulo symmetry) outside the goal
       arcs — or, when the belief's orientations are a finite set of points,
       the number of them outside the goal, as a small fraction (1e-3 per
       orientation) so that fewer orientations rank better;
    2. the area of the position region outside the goal region;
    3. the largest distance from a vertex of the (densified) position region
       to the goal region (0 when no position goal is set).
    """
    if b.is_disk:
        om = 0.0
    else:
        orient = _fold(b)
        goal = None
        if goal_orientations is not None:
            goal = goal_orientations.modulo(TWO_PI / b.symmetry) if b.symmetry > 1 else goal_orientations
        om = 0.0
        for s, m in orient.arcs:
            sub = ArcSet(((s, m),))
            if goal is not None and goal.covers(sub):
                continue
            om += m if m > 1e-9 else 1e-3
        if goal is None:
            om = orient.measure + 1e-3 * len(orient.arcs) if len(orient.arcs) > 1 or orient.measure > 1e-9 else 0.0
    if goal_positions is None:
        return (om, 0.0, 0.0)
    out = b.positions.difference(goal_positions.buffer(1e-9))
    area = float(out.area)
    geom = shapely.segmentize(b.positions, max(b.positions.length / 64.0, 1e-6)) if b.positions.length > 0 else b.positions
    coords = shapely.get_coordinates(geom)
    dist = float(max(goal_positions.distance(Point(x, y)) for x, y in coords)) if len(coords) else 0.0
    return (round_key(om, 12), round_key(area, 12), round_key(dist, 12))


def tight_occupancy(b: Belief) -> BaseGeometry:
    """A region guaranteed to contain the whole part, tighter than ``Belief.occupancy`` when possible.

    With finitely many orientations (at most 64) and a position set made of
    points and segments, the part's possible region is the union, over the
    orientations and the segments, of the convex hull of the (convex hull of
    the) rotated part placed at both ends of the segment — the exact
    Minkowski sum for a convex part, a superset otherwise. Else
    ``Belief.occupancy()`` (the circumscribed disk swept over the positions).
    """
    if b.is_disk or any(m > 0 for _, m in b.orientations.arcs) or len(b.orientations.arcs) > 64:
        return b.occupancy()
    parts = []
    for g in getattr(b.positions, "geoms", [b.positions]):
        if g.geom_type not in ("Point", "LineString"):
            return b.occupancy()
        parts.append(np_coords(g))

    hull = b.shape.convex_hull
    out = []
    for th, _ in b.orientations.arcs:
        rot = affinity.rotate(hull, th, origin=(0.0, 0.0), use_radians=True)
        for pts in parts:
            out.append(shapely.union_all([affinity.translate(rot, x, y) for x, y in pts]).convex_hull
                       if len(pts) == 2 else shapely.union_all([affinity.translate(rot, x, y) for x, y in pts]))
    return shapely.union_all(out)


def np_coords(g):
    return [tuple(c[:2]) for c in g.coords]
