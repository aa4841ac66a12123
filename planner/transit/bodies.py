"""Pusher transits between primitives, carrying the pusher's body.

A point pusher moves as the query's pusher disk; a primitive whose outcome has
a ``pusher_body`` (a fence's front segment) is left and approached by
straight motions at its orientation, and in between the fence moves as the
disk that covers it at every orientation (radius: its half length plus the
pusher radius). Every motion is checked exactly against the workspace, the
obstacles, the other objects and the part's possible region; a blocked
straight line goes to the OMPL planner (:mod:`.ompl`).
"""
from __future__ import annotations

import math

import shapely
import shapely.ops
from shapely import affinity
from shapely.geometry import LineString, Point, box
from shapely.geometry.base import BaseGeometry

from primitives.contract import Belief, Outcome, retreat_of
from primitives.errors import InputError

from ..beliefs import belief_key, tight_occupancy
from ..workspace import overlaps

__all__ = ["TransitPlanner", "path_endpoints"]


class TransitPlanner:
    """Collision-free pusher transits between primitives (straight line first, then OMPL).

    Parameters
    ----------
    workspace : planner.workspace.Workspace
        Bounds and obstacles.
    pusher_radius : float
        The pusher disk's radius (part units).
    keep_out : geometry, optional
        Regions of other objects that the pusher may not enter.
    seed : int
        Base seed of the OMPL queries (the n-th query uses ``seed + n``).
    time_limit : float
        Seconds per OMPL query, when a straight transit is blocked.

    Calling the planner returns ``(path, length, reason)``: the reference point's path (None when
    there is no transit) and, when there is none, why. Results are cached per query.
    """

    def __init__(self, workspace, pusher_radius: float, keep_out: BaseGeometry | None = None, seed: int = 0,
                 time_limit: float = 0.5):
        self.workspace = workspace
        self.pusher_radius = pusher_radius
        self.keep_out = keep_out
        self.seed = seed
        self.time_limit = time_limit
        self.cache: dict[tuple, tuple[LineString | None, float, str]] = {}
        self.calls = 0

    def retreat(self, primitive, belief: Belief):
        """The straight back-out ``primitive`` declares safe after it (:func:`primitives.contract.retreat_of`),
        lengthened by the pusher's diameter; None when it declares none (or for no primitive)."""
        if primitive is None:
            return None
        r = retreat_of(primitive, belief)
        if r is None:
            return None
        u, L = r
        return u, L + 2 * max(self.pusher_radius, 0.0) + 1e-6 * max(1.0, belief.radius)

    def __call__(self, start, goal, belief: Belief, retreat=None, prev: Outcome | None = None,
                 nxt: Outcome | None = None) -> tuple[LineString | None, float, str]:
        """Transit from ``start`` to ``goal``; ``retreat = (u, L)`` first backs out straight along ``u``
        by ``L`` (declared safe by the previous primitive's family; still checked against the
        workspace, the obstacles and the other objects). ``prev`` and ``nxt``: the outcomes of the
        primitives before and after; when either has a ``pusher_body`` (a fence) the transit
        carries the bodies (:meth:`_with_bodies`)."""
        if start is None:
            return None, 0.0, ""
        body_s = prev.pusher_body[1] if prev is not None and prev.pusher_body is not None else None
        body_g = nxt.pusher_body[0] if nxt is not None and nxt.pusher_body is not None else None
        if body_s is not None or body_g is not None:
            return self._with_bodies(start, goal, belief, retreat, prev, nxt, body_s, body_g)
        if retreat is not None:
            (ux, uy), L = retreat
            p0 = (float(start[0]), float(start[1]))
            p1 = (p0[0] + L * ux, p0[1] + L * uy)
            back = LineString([p0, p1])
            why = self._clearance_why(back, max(self.pusher_radius, 0.0))
            if why:
                return None, math.inf, f"back-out {why}"
            path, length, msg = self(p1, goal, belief)
            if path is None:
                return None, math.inf, msg
            return LineString([p0] + list(path.coords)), back.length + length, msg
        p = (float(start[0]), float(start[1]))
        q = (float(goal[0]), float(goal[1]))
        if math.hypot(p[0] - q[0], p[1] - q[1]) <= 1e-12:
            return LineString([p, q]), 0.0, ""
        key = (p, q, belief_key(belief))
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        res = self._plan(p, q, belief)
        self.cache[key] = res
        return res

    def _with_bodies(self, start, goal, belief: Belief, retreat, prev, nxt, body_s, body_g):
        """A transit carrying pusher bodies (fences), in three motions, each checked exactly:

        1. *leave*: the previous body backs out straight (along the family's ``retreat``, else
           against the last direction of the previous pusher path), at its orientation, until the
           disk of radius ``rho`` about the reference point is clear of the part's possible region,
           the obstacles, the other objects and the bounds; ``rho`` is the largest distance from the
           reference point to either body, plus the pusher radius, so that the disk covers the
           body at every orientation;
        2. *free*: that disk moves to the start of the approach (a straight line, else OMPL with
           radius ``rho``; the body may turn anywhere inside the disk);
        3. *arrive*: the next body comes in straight along the next pusher path's first direction,
           at its orientation, from the first point on that line behind the start where the disk
           is clear.

        The swept regions of 1 and 3 are the convex hulls of the body at both ends (exact for a
        translation of a convex body), buffered by the pusher radius; the region of the body
        where it starts (1) or ends (3) is allowed to touch the part, nothing more. A body-less
        side is the pusher disk. Returns the reference point's path and its length.
        """
        r = max(self.pusher_radius, 0.0)
        p, q = (float(start[0]), float(start[1])), (float(goal[0]), float(goal[1]))
        rho = r
        for b, c in ((body_s, p), (body_g, q)):
            if b is not None:
                rho = max(rho, float(shapely.hausdorff_distance(Point(c), b)) + r)
        key = (p, q, belief_key(belief), "bodies", None if body_s is None else body_s.wkb,
               None if body_g is None else body_g.wkb, None if retreat is None else retreat)
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        occ = tight_occupancy(belief)
        u, d0 = None, 0.0
        if retreat is not None:
            u, d0 = (float(retreat[0][0]), float(retreat[0][1])), float(retreat[1])
        else:
            # straight away from the convex hull of the part's possible region (the distance to a
            # convex set grows along the outward normal), else back along the previous path
            hull = occ.convex_hull
            if not hull.is_empty and hull.distance(Point(p)) > 1e-12:
                n0 = shapely.ops.nearest_points(hull, Point(p))[0]
                dx, dy = p[0] - n0.x, p[1] - n0.y
                nn = math.hypot(dx, dy)
                u = (dx / nn, dy / nn)
            elif prev is not None and prev.pusher_path is not None:
                u = _unit_from(prev.pusher_path, last=True, reverse=True)
        v = _unit_from(nxt.pusher_path, last=False, reverse=False) if nxt is not None and nxt.pusher_path is not None \
            else None
        res = None, math.inf, ""
        # a family's retreat is its guarantee that backing out along it moves away from every part
        # (a fence: every part lies ahead of its front line, which the belief's unpaired occupancy
        # may straddle): the leave motion is then checked against everything but the part
        a, why = self._clear_on_ray(p, u, d0, rho, occ, belief, body_s, check_part=retreat is None)
        if a is None:
            res = None, math.inf, f"leaving: {why}"
        else:
            c, why = self._clear_on_ray(q, None if v is None else (-v[0], -v[1]), 0.0, rho, occ, belief, body_g)
            if c is None:
                res = None, math.inf, f"arriving: {why}"
            else:
                mid, mlen, why = self._plan_cached((float(a[0]), float(a[1])), (float(c[0]), float(c[1])), belief,
                                                   rho, exempt_ends=False)
                if mid is None:
                    res = None, math.inf, why
                else:
                    pts = [p] + list(mid.coords) + [q]
                    pts = [pt for i, pt in enumerate(pts) if i == 0 or pt != pts[i - 1]]
                    path = LineString(pts) if len(pts) > 1 else LineString([p, q])
                    res = path, float(path.length), ""
        self.cache[key] = res
        return res

    def _clear_on_ray(self, p, u, d0: float, rho: float, occ, belief: Belief, body, check_part: bool = True):
        """``(x, "")``: the first point ``x = p + D u``, ``D >= d0``, where the disk of radius ``rho``
        is clear, the straight motion of ``body`` (the pusher disk if None) from ``p`` to ``x`` being
        admissible (against the part's possible region too unless ``check_part`` is False);
        ``(None, reason)`` when there is none (``u`` None: only ``D = 0``)."""
        r = max(self.pusher_radius, 0.0)
        ws = self.workspace
        extra = self.keep_out
        bad = [occ] + list(ws.obstacles) + ([extra] if extra is not None and not extra.is_empty else [])

        def clear(x):
            pt = Point(x)
            if ws.bounds is not None:
                x0, y0, x1, y1 = ws.bounds
                if not (x0 + rho <= x[0] <= x1 - rho and y0 + rho <= x[1] <= y1 - rho):
                    return False
            return all(float(pt.distance(g)) >= rho * (1 + 1e-12) for g in bad)

        if u is None:
            D = 0.0
            if not clear(p):
                return None, "no clear disk at the pusher's position (no direction to back out along)"
        else:
            # bad region for the disk centre: the obstacles inflated by a polygon containing the disk
            # (chords outside the circle), then the exact distance test decides
            k = 16
            grow = rho / math.cos(math.pi / (4 * k))
            blocked = shapely.union_all([g.buffer(grow, quad_segs=k) for g in bad])
            span = 4.0 * (rho + d0 + float(belief.radius) + abs(p[0]) + abs(p[1]) + 1.0)
            if ws.bounds is not None:
                x0, y0, x1, y1 = ws.bounds
                span = max(span, 2.0 * math.hypot(x1 - x0, y1 - y0))
            s0 = (p[0] + d0 * u[0], p[1] + d0 * u[1])
            ray = LineString([s0, (p[0] + (d0 + span) * u[0], p[1] + (d0 + span) * u[1])])
            free = ray.difference(blocked)
            if ws.bounds is not None:
                x0, y0, x1, y1 = ws.bounds
                inner = box(x0 + rho, y0 + rho, x1 - rho, y1 - rho) if x1 - x0 > 2 * rho and y1 - y0 > 2 * rho \
                    else None
                free = free.intersection(inner) if inner is not None else LineString()
            D = None
            for g in getattr(free, "geoms", [free]):
                if g.is_empty or g.geom_type != "LineString":
                    continue
                t = min(ray.project(Point(xy)) for xy in g.coords)
                D = t if D is None else min(D, t)
            if D is None:
                return None, "no clear disk along the back-out line"
            D += d0
            for _ in range(8):   # the polygon inflation is a superset: the exact test passes at once
                if clear((p[0] + D * u[0], p[1] + D * u[1])):
                    break
                D += 1e-9 * max(1.0, rho) + 1e-3 * rho
            else:
                return None, "no clear disk along the back-out line"
        x = (p[0] + D * u[0], p[1] + D * u[1]) if u is not None else p
        b0 = body if body is not None else Point(p)
        moved = affinity.translate(b0, x[0] - p[0], x[1] - p[1])
        hull = shapely.union_all([b0, moved]).convex_hull
        why = self._clearance_why(hull, r)
        if why:
            return None, f"the straight motion {why}"
        if check_part:
            rest = _inflate(hull, r, outward=True).difference(_inflate(b0, r, outward=False))
            if rest.intersection(occ).area > 1e-9 * max(rho * rho, 1e-12) or \
                    (rest.area == 0.0 and rest.intersects(occ.buffer(-1e-9))):
                return None, "the straight motion crosses the part's possible region"
        return x, ""

    def _clearance_why(self, geom: BaseGeometry, r: float) -> str | None:
        """Exactly: does ``geom`` inflated by ``r`` stay in the bounds and off the obstacles and the other
        objects? ``None`` if so, else the reason. The bounds are a convex box, so the vertices decide;
        the rest are GEOS distances (no buffer's polygonal error); touching at distance ``r`` is a hit."""
        ws = self.workspace
        if ws.bounds is not None:
            x0, y0, x1, y1 = ws.bounds
            c = shapely.get_coordinates(geom)
            if len(c) and not (float(c[:, 0].min()) >= x0 + r and float(c[:, 0].max()) <= x1 - r
                               and float(c[:, 1].min()) >= y0 + r and float(c[:, 1].max()) <= y1 - r):
                return "leaves the workspace bounds"
        for g, why in [(o, "hits an obstacle") for o in ws.obstacles] + \
                ([(self.keep_out, "hits another object's region")]
                 if self.keep_out is not None and not self.keep_out.is_empty else []):
            if (float(shapely.distance(g, geom)) <= r) if r > 0 else overlaps(geom, g):
                return why
        return None

    def _plan_cached(self, p, q, belief: Belief, radius: float, exempt_ends: bool = True):
        if math.hypot(p[0] - q[0], p[1] - q[1]) <= 1e-12:
            return LineString([p, q]), 0.0, ""
        key = (p, q, belief_key(belief), radius, exempt_ends)
        hit = self.cache.get(key)
        if hit is None:
            hit = self.cache[key] = self._plan(p, q, belief, radius, exempt_ends)
        return hit

    def _blocked(self, path: LineString, p, belief: Belief, radius: float | None = None,
                 exempt: bool = True) -> str | None:
        """Why ``path`` is not a safe pusher transit (``None`` if it is); ``exempt=False``: the disk at ``p``
        may not touch the part either.

        The part lies inside ``belief.occupancy()`` and (physically) does not
        overlap the pusher disk at ``p``, where the previous primitive left
        it; so the transit is safe when the region swept by the pusher,
        minus that disk, misses the occupancy, the obstacles and the other
        objects, and stays inside the bounds.
        """
        r = max(self.pusher_radius if radius is None else radius, 0.0)
        why = self._clearance_why(path, r)
        if why:
            return why
        occ = tight_occupancy(belief)
        if not exempt and r > 0:
            return "crosses the part's possible region" if float(shapely.distance(occ, path)) <= r else None
        # the disk at p may touch the part: the swept region (inflated outward) minus that disk (inflated
        # inward) must miss it
        rest = _inflate(path, r, outward=True).difference(_inflate(Point(p), r, outward=False)) if r > 0 \
            else LineString(path.coords)
        if r > 0:
            if rest.intersection(occ).area > 1e-9 * max(r * r, 1e-12):
                return "crosses the part's possible region"
        else:
            # a point pusher: the open segment after p must not enter the occupancy's interior
            tail = shapely.line_interpolate_point(path, 1e-9, normalized=True)
            seg = LineString([tail] + list(path.coords)[1:]) if path.length > 0 else path
            if seg.intersects(occ.buffer(-1e-9)):
                return "crosses the part's possible region"
        return None

    def _plan(self, p, q, belief: Belief, radius: float | None = None, exempt_ends: bool = True):
        """A transit of the disk of ``radius`` (the pusher's by default) from ``p`` to ``q``: straight, else
        OMPL. ``exempt_ends``: the ends may touch the part (OMPL does not see it near them; the exact
        check of :meth:`_blocked` allows that contact and nothing more)."""
        straight = LineString([p, q])
        why = self._blocked(straight, p, belief, radius, exempt_ends)
        if why is None:
            return straight, straight.length, ""
        from . import ompl as tr  # imports OMPL on the first blocked straight transit
        ws = self.workspace
        bounds = ws.bounds
        if bounds is None:
            occ = belief.occupancy()
            env = shapely.union_all([occ, Point(p), Point(q)] + list(ws.obstacles)).envelope
            bounds = tuple(env.buffer(10 * max(self.pusher_radius, belief.radius, 1.0)).bounds)
        r = self.pusher_radius if radius is None else radius
        keep = tight_occupancy(belief)
        # OMPL sees the keep-out without small balls at both ends (the previous primitive may leave
        # the pusher touching the part, the next may start touching it); the returned path is then
        # re-checked exactly by _blocked, which allows that contact and nothing more
        if exempt_ends:
            eps = max(2 * r, 1e-6 * max(1.0, belief.radius))
            keep = keep.difference(Point(p).buffer(eps)).difference(Point(q).buffer(eps))
        if self.keep_out is not None:
            keep = keep.union(self.keep_out)
        self.calls += 1
        try:
            prob = tr.TransitProblem(bounds=bounds, obstacles=list(ws.obstacles), keep_out=keep, pusher_radius=r)
            res = tr.plan_transit(prob, p, q, seed=self.seed + self.calls,
                                  time_limit=self.time_limit)
        except InputError as exc:
            return None, math.inf, f"transit planner rejected the query: {exc}"
        path = res.path
        if path is None or not res.success:
            return None, math.inf, f"no transit found ({getattr(res, 'message', '')})"
        why2 = self._blocked(path, p, belief, radius, exempt_ends)
        if why2 is not None:
            return None, math.inf, f"transit path {why2}"
        return path, float(path.length), ""


def _inflate(g: BaseGeometry, r: float, outward: bool) -> BaseGeometry:
    """``g`` buffered by ``r`` as a polygon containing (``outward``) or contained in the true offset region:
    the chords of a buffer lie inside its circles, so the outward one uses ``r / cos(pi / 64)``."""
    if r <= 0:
        return g
    return g.buffer(r / math.cos(math.pi / 64) if outward else r, quad_segs=16)


def _unit_from(path: LineString, last: bool, reverse: bool):
    """Unit direction of the first (or ``last``) non-degenerate segment of ``path``, reversed if asked."""
    c = list(path.coords)
    pairs = list(zip(c[:-1], c[1:]))
    for a, b in (reversed(pairs) if last else pairs):
        dx, dy = b[0] - a[0], b[1] - a[1]
        n = math.hypot(dx, dy)
        if n > 1e-12:
            return (-dx / n, -dy / n) if reverse else (dx / n, dy / n)
    return None


def path_endpoints(outcome: Outcome):
    pp = outcome.pusher_path
    if pp is None or pp.is_empty:
        return None, None
    coords = list(pp.coords)
    return coords[0][:2], coords[-1][:2]
