"""Transits that carry a pusher body (a fence): leave straight, move as the covering disk, arrive straight.

The planner's transit (planner.transit.TransitPlanner) is checked here independently of its construction:
the fence segment swept along the first and the last leg of every transit, and the disk that covers
the fence at any orientation swept along the legs between, must miss the obstacles and stay in the
workspace; the disk must also miss the part's possible region.
"""
from __future__ import annotations

import math
from pathlib import Path

import pytest
import shapely
from shapely import affinity
from shapely.geometry import LineString, Point, box

from planner.api import load_scenario, plan
from planner.beliefs import tight_occupancy
from planner.transit import TransitPlanner
from planner.workspace import Workspace
from primitives import ArcSet, Belief
from primitives.contract import Outcome, Status

ROOT = Path(__file__).resolve().parents[2]


def _fence_outcome(mid, direction, length, travel=1.0):
    """An outcome whose fence (a segment of ``length`` across ``direction``) moves from ``mid`` by ``travel``."""
    ux, uy = math.cos(direction), math.sin(direction)
    tx, ty = -uy, ux
    a = (mid[0], mid[1])
    b = (mid[0] + travel * ux, mid[1] + travel * uy)

    def seg(c):
        return LineString([(c[0] - 0.5 * length * tx, c[1] - 0.5 * length * ty),
                           (c[0] + 0.5 * length * tx, c[1] + 0.5 * length * ty)])

    return Outcome(Status.OK, pusher_path=LineString([a, b]), pusher_body=(seg(a), seg(b)))


def _sweep(body, a, b, at_start, r):
    """Region swept by ``body`` translated from ``a`` to ``b`` (it sits at ``a`` if ``at_start``, else at ``b``)."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    other = affinity.translate(body, dx, dy) if at_start else affinity.translate(body, -dx, -dy)
    sw = shapely.union_all([body, other]).convex_hull
    return sw.buffer(r) if r > 0 else sw


def _transit(obstacles, belief, r=0.1):
    return TransitPlanner(Workspace(bounds=(-20, -20, 20, 20), obstacles=tuple(obstacles)), r, seed=3)


def _washer(x, y):
    return Belief.make(Point(0, 0).buffer(0.5, quad_segs=32), Point(x, y), ArcSet.full(), mu_c=0.2)


def test_fence_body_avoids_an_obstacle_the_pusher_disk_would_miss():
    """An obstacle 3 from the straight line: clear for the 0.1 pusher disk, not for an 8-long fence."""
    obstacle = box(-0.5, -1.5, 0.5, -0.5)
    belief = _washer(-12.0, 12.0)
    tr = _transit([obstacle], belief)
    prev = _fence_outcome((-6.0, -5.0), math.pi / 2, 8.0)     # ended at (-6, -4), fence along x
    nxt = _fence_outcome((6.0, -4.0), math.pi / 2, 8.0)
    start, goal = (-6.0, -4.0), (6.0, -4.0)
    plain, _, _ = tr(start, goal, belief)                    # no bodies: the disk of radius 0.1
    assert plain is not None and len(plain.coords) == 2      # straight
    path, length, why = tr(start, goal, belief, ((0.0, -1.0), 0.5), prev, nxt)
    assert path is not None, why
    assert path.coords[0] == start and path.coords[-1] == goal
    rho = 4.0 + 0.1
    inner = LineString(list(path.coords)[1:-1])
    assert inner.distance(obstacle) >= rho - 1e-9
    assert length > plain.length
    # the first and last legs keep the fence at its orientation: their sweeps miss the obstacle
    for leg, body in ((LineString(path.coords[:2]), prev.pusher_body[1]),
                      (LineString(path.coords[-2:]), nxt.pusher_body[0])):
        (x0, y0), (x1, y1) = leg.coords
        sw = _sweep(body, (x0, y0), (x1, y1), body is prev.pusher_body[1], 0.1)
        assert not sw.intersects(obstacle)


def test_no_room_for_the_fence_is_reported():
    """Walls closer than the fence's half length on both sides: no transit, with a reason."""
    walls = [box(-20, 1.0, 20, 2.0), box(-20, -10.0, 20, -9.0)]
    belief = _washer(15.0, -15.0)
    tr = _transit(walls, belief)
    prev = _fence_outcome((-6.0, -5.0), math.pi / 2, 14.0)
    nxt = _fence_outcome((6.0, -4.0), math.pi / 2, 14.0)
    path, length, why = tr((-6.0, -4.0), (6.0, -4.0), belief, ((0.0, -1.0), 0.5), prev, nxt)
    assert path is None and math.isinf(length) and why


@pytest.mark.parametrize("name", ["box_align", "washer_localize"])
def test_shipped_plans_carry_the_fence_body_through_their_transits(name):
    q = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    p = plan(q)
    assert p.success, p.message
    ws = q.settings.workspace
    region = box(*ws.bounds).buffer(1e-9)
    obstacles = shapely.union_all(list(ws.obstacles)) if ws.obstacles else None
    r = q.settings.pusher_radius
    belief = q.objects[0]
    prev_body = None
    checked = 0
    for st in p.steps:
        body = None
        if st.family == "fence_push":
            # the fence segment at the start of this push (the outcome's pusher_body, rebuilt)
            out = st_outcome(q, st, belief)
            body = out.pusher_body
        if st.transit is not None and (body is not None or prev_body is not None) and len(st.transit.coords) >= 3:
            occ = tight_occupancy(belief)
            pts = list(st.transit.coords)
            rho = r + max([shapely.hausdorff_distance(Point(pts[0]), prev_body) if prev_body is not None else 0.0,
                           shapely.hausdorff_distance(Point(pts[-1]), body[0]) if body is not None else 0.0])
            inner = LineString(pts[1:-1]) if len(pts) > 3 else Point(pts[1])
            disk = inner.buffer(rho * 0.999)
            assert region.covers(disk)
            assert obstacles is None or not disk.intersects(obstacles)
            assert disk.intersection(occ).area <= 1e-9
            # leave: the previous body (or the pusher disk) at the transit's start; arrive: the next at its end
            legs = ((pts[0], pts[1], prev_body if prev_body is not None else Point(pts[0]), True),
                    (pts[-2], pts[-1], body[0] if body is not None else Point(pts[-1]), False))
            for a, b, geom, at_start in legs:
                sw = _sweep(geom, a, b, at_start, r)
                assert region.covers(sw)
                assert obstacles is None or sw.intersection(obstacles).area <= 1e-9
            checked += 1
        prev_body = None if body is None else body[1]
        belief = st.belief
    assert checked >= 1


def st_outcome(q, step, belief):
    """Re-apply a plan step's primitive to the belief before it (the plan stores its parameters)."""
    from planner.families import get_family

    cls = get_family(step.family)
    prim = cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in step.params.items()})
    return prim.apply(belief)


def test_transit_check_is_exact_where_a_buffer_polygon_is_not():
    """An obstacle 0.9995 from the end of a transit of a radius-1 pusher, between two vertices of the
    buffer's polygonal cap: a buffered test misses it, the exact check (GEOS distance) does not."""
    belief = _washer(-12.0, 12.0)
    p, q = (-5.0, 0.0), (5.0, 0.0)
    a = math.pi / 64                       # midway between buffer vertices (quad_segs 16: every pi/32)
    ob = Point(5.0 + 0.9995 * math.cos(a), 0.9995 * math.sin(a)).buffer(1e-5, quad_segs=4)
    tr = _transit([ob], belief, r=1.0)
    path = LineString([p, q])
    assert not path.buffer(1.0).intersects(ob)           # what a buffer-based check would accept
    assert tr._blocked(path, p, belief) == "hits an obstacle"
    assert tr._blocked(path, p, belief, exempt=False) == "hits an obstacle"
    got, length, why = tr(p, q, belief)
    assert got is None and math.isinf(length) and why
