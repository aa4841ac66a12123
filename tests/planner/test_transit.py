"""Tests for transit motions (planner.transit, planner.transit_problem).

Every returned path is checked *independently* of the implementation:

* with shapely, as the brief asks: each segment buffered by the pusher radius
  is disjoint from every obstacle / keep-out (the buffer is a polygon inscribed
  in the true swept disk, so this is a necessary condition);
* with an exact segment-to-polygon distance written here in numpy (no GEOS):
  segment-segment distance is 0 if they cross, else the smallest of the four
  end-point-to-segment distances; a segment inside a polygon has distance 0.
  Every segment must keep distance >= pusher radius.
"""
from __future__ import annotations

import dataclasses
import doctest
import math
import time

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon, box

import planner.transit.ompl as transit_mod
import planner.transit.problem as problem_mod
from planner.transit import STATUSES, TransitProblem, TransitResult, plan_transit
from primitives.errors import InputError


# ----------------------------------------------------------------------------- independent checks
def _point_seg_dist(p, a, b):
    """Distance from points p (n, 2) to segments a->b ((m, 2) each): (n, m)."""
    p = p[:, None, :]
    ab = b - a
    L2 = np.einsum("ij,ij->i", ab, ab)
    t = np.where(L2 > 0, np.einsum("nmj,mj->nm", p - a, ab) / np.where(L2 > 0, L2, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    proj = a + t[..., None] * ab
    return np.linalg.norm(p - proj, axis=-1)


def _orient(a, b, c):
    return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])


def _inside(p, ring):
    """Even-odd point-in-polygon for points p (n, 2), ring (m+1, 2) closed."""
    x, y = p[:, 0:1], p[:, 1:2]
    x0, y0, x1, y1 = ring[:-1, 0], ring[:-1, 1], ring[1:, 0], ring[1:, 1]
    cond = (y0 > y) != (y1 > y)
    xint = x0 + (y - y0) * (x1 - x0) / np.where(y1 != y0, y1 - y0, 1.0)
    return np.sum(cond & (x < xint), axis=1) % 2 == 1


def seg_polygon_distance(p, q, poly: Polygon) -> float:
    """Exact distance between segment p-q and a (hole-free) polygon, numpy only."""
    ring = np.asarray(poly.exterior.coords, dtype=float)
    a, b = ring[:-1], ring[1:]
    P = np.asarray([p], dtype=float)
    Q = np.asarray([q], dtype=float)
    if _inside(P, ring)[0] or _inside(Q, ring)[0]:
        return 0.0
    o1 = _orient(P, Q, a)
    o2 = _orient(P, Q, b)
    o3 = _orient(a, b, P)
    o4 = _orient(a, b, Q)
    if np.any((o1 * o2 <= 0) & (o3 * o4 <= 0)):  # crossing or touching
        return 0.0
    d = min(_point_seg_dist(P, a, b).min(), _point_seg_dist(Q, a, b).min(),
            _point_seg_dist(a, P, Q).min(), _point_seg_dist(b, P, Q).min())
    return float(d)


def assert_path_clear(res: TransitResult, problem: TransitProblem, start, goal, polygons=None):
    assert res.status == "ok" and res.success, res.message
    assert isinstance(res.path, LineString)
    c = np.asarray(res.path.coords)
    np.testing.assert_array_equal(c[0], start)
    np.testing.assert_array_equal(c[-1], goal)
    assert res.length == pytest.approx(res.path.length)
    r = problem.pusher_radius
    x0, y0, x1, y1 = problem.bounds
    assert np.all(c[:, 0] >= x0 + r) and np.all(c[:, 0] <= x1 - r)
    assert np.all(c[:, 1] >= y0 + r) and np.all(c[:, 1] <= y1 - r)
    polys = list(problem.obstacles) if polygons is None else list(polygons)
    for p, q in zip(c[:-1], c[1:]):
        seg = LineString([p, q])
        swept = seg.buffer(r, quad_segs=32) if r > 0 else seg
        for poly in polys:
            assert swept.disjoint(poly), f"segment {p}->{q} touches {poly.wkt}"
            assert seg_polygon_distance(p, q, poly) >= r, f"segment {p}->{q} within {r} of {poly.wkt}"


def test_independent_distance_matches_shapely():
    """The numpy reference itself is checked against GEOS on random segments."""
    rng = np.random.default_rng(7)
    poly = Polygon([(0, 0), (4, 0), (4, 1), (1, 1), (1, 4), (0, 4)])  # non-convex L
    for _ in range(300):
        p, q = rng.uniform(-2, 6, 2), rng.uniform(-2, 6, 2)
        assert seg_polygon_distance(p, q, poly) == pytest.approx(LineString([p, q]).distance(poly), abs=1e-12)


# ----------------------------------------------------------------------------- scenarios
WALL = (box(4, 0, 6, 4), box(4, 6, 6, 10))  # a wall 4 <= x <= 6 with a gap 4 < y < 6


def test_straight_line_without_calling_ompl(monkeypatch):
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=(box(4, 4, 6, 6),), pusher_radius=0.3)

    def boom(*a, **k):
        raise AssertionError("OMPL must not be called for a free straight segment")

    monkeypatch.setattr(transit_mod, "_ompl_solve", boom)
    res = plan_transit(prob, (1, 1), (9, 2))
    assert_path_clear(res, prob, (1, 1), (9, 2))
    assert res.planner == "straight"
    assert len(res.path.coords) == 2
    assert res.length == pytest.approx(math.hypot(8, 1))


@pytest.mark.parametrize("planner", ["RRTConnect", "BITstar"])
def test_wall_with_gap(planner):
    r = 0.5
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=WALL, pusher_radius=r)
    res = plan_transit(prob, (1, 1), (9, 1), seed=2, planner=planner)
    assert_path_clear(res, prob, (1, 1), (9, 1))
    assert res.planner == planner
    # The path must cross the wall's mid-line x = 5 inside the gap, shrunk by the radius.
    crossing = res.path.intersection(LineString([(5, 0), (5, 10)]))
    ys = shapely.get_coordinates(crossing)[:, 1]
    assert len(ys) >= 1 and np.all((ys >= 4 + r) & (ys <= 6 - r))
    # Lower bound on any free path: at x = 4 and at x = 6 the centre must be more than r = 0.5
    # above the lower wall (y > 4.5), so the path visits (4, y1) and (6, y2) with y1, y2 >= 4.5
    # and is at least |(1,1)-(4,4.5)| + 2 + |(6,4.5)-(9,1)| = 2 hypot(3, 3.5) + 2.
    lower = 2 * math.hypot(3, 3.5) + 2
    assert res.length >= lower - 1e-9
    assert res.length < 1.3 * lower  # simplified: close to the shortest


def test_narrow_corridor():
    # corridor 4.4 < y < 5.6 (width 1.2) for a pusher of radius 0.5: 0.2 of play
    obstacles = (box(0, 0, 8.6, 4.4), box(0, 5.6, 10, 10))
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=obstacles, pusher_radius=0.5)
    start, goal = (0.8, 5.0), (9.3, 0.8)
    assert not prob.segment_valid(start, goal)
    res = plan_transit(prob, start, goal, seed=0, time_limit=2.0)
    assert_path_clear(res, prob, start, goal)
    c = np.asarray(res.path.coords)
    assert np.all(np.abs(c[c[:, 0] < 8.6, 1] - 5.0) <= 0.1 + 1e-12)


def test_keep_out_respected():
    part = Point(5, 5).buffer(2.0)  # belief occupancy already inflated by the part radius
    prob = TransitProblem(bounds=(0, 0, 10, 10), keep_out=part, pusher_radius=0.4)
    res = plan_transit(prob, (1, 5), (9, 5), seed=1)
    assert res.planner != "straight"
    # the test's own disk: a 256-gon *containing* the radius-2 disk (circumscribed)
    outer = Point(5, 5).buffer(2.0 / math.cos(math.pi / 256), quad_segs=64)
    assert_path_clear(res, prob, (1, 5), (9, 5), polygons=[outer])
    # the pusher's own radius is added: a start 2.2 from the centre is too close
    bad = plan_transit(prob, (5, 7.2), (9, 5))
    assert bad.status == "start_invalid" and "keep_out" in bad.message
    assert not bad.success and bad.path is None and bad.length == math.inf


def test_unreachable_goal_is_no_path_fast():
    ring = (box(6, 6, 9, 6.5), box(6, 8.5, 9, 9), box(6, 6, 6.5, 9), box(8.5, 6, 9, 9))
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=ring, pusher_radius=0.1)
    res = plan_transit(prob, (1, 1), (7.5, 7.5), time_limit=0.5)
    assert res.status == "no_path" and not res.success
    assert res.path is None and res.length == math.inf
    assert "proved" in res.message
    assert res.time < 0.5


def test_gap_narrower_than_pusher_is_no_path():
    # the wall's gap (width 2) is narrower than the pusher (diameter 2.2)
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=WALL, pusher_radius=1.1)
    res = plan_transit(prob, (1.5, 1.5), (8.5, 1.5), time_limit=0.5)
    assert res.status == "no_path" and "proved" in res.message


def test_unreachable_goal_respects_time_limit_in_ompl(monkeypatch):
    """With the disconnection proof switched off OMPL must give up within the time limit."""
    monkeypatch.setattr(TransitProblem, "proved_disconnected", lambda self, a, b: False)
    ring = (box(6, 6, 9, 6.5), box(6, 8.5, 9, 9), box(6, 6, 6.5, 9), box(8.5, 6, 9, 9))
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=ring, pusher_radius=0.1)
    limit = 0.3
    t0 = time.perf_counter()
    res = plan_transit(prob, (1, 1), (7.5, 7.5), time_limit=limit)
    wall = time.perf_counter() - t0
    assert res.status == "no_path" and res.planner == "RRTConnect"
    assert "proved" not in res.message
    assert wall < limit + 1.0  # generous slack for a loaded CI machine; not a timing benchmark


@pytest.mark.parametrize("planner", ["RRTConnect", "BITstar"])
def test_deterministic_with_seed(planner):
    def make():
        return TransitProblem(bounds=(0, 0, 10, 10), obstacles=WALL, pusher_radius=0.5)

    prob = make()
    a = plan_transit(prob, (1, 1), (9, 1), seed=11, planner=planner)
    b = plan_transit(prob, (1, 1), (9, 1), seed=11, planner=planner)
    plan_transit(prob, (1, 9), (9, 2), seed=5, planner=planner)  # interleaved other query
    c = plan_transit(make(), (1, 1), (9, 1), seed=11, planner=planner)
    assert a.success and b.success and c.success
    np.testing.assert_array_equal(np.asarray(a.path.coords), np.asarray(b.path.coords))
    np.testing.assert_array_equal(np.asarray(a.path.coords), np.asarray(c.path.coords))
    raw = [plan_transit(prob, (1, 1), (9, 1), seed=s, planner=planner, simplify=False) for s in (11, 11, 12)]
    np.testing.assert_array_equal(np.asarray(raw[0].path.coords), np.asarray(raw[1].path.coords))


def test_seed_changes_raw_path():
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=WALL, pusher_radius=0.5)
    paths = {tuple(map(tuple, np.round(np.asarray(
        plan_transit(prob, (1, 1), (9, 1), seed=s, simplify=False).path.coords), 9))) for s in range(4)}
    assert len(paths) > 1


def test_corner_clipping_thin_obstacle():
    """A 1e-3-thick wall that a resolution-based motion check would step over."""
    thin = box(5.0, 0.0, 5.001, 9.0)
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=(thin,), pusher_radius=0.0)
    start, goal = (1.0, 1.0), (9.0, 1.0)
    # A check at resolution 0.3 along the straight segment sees only free states ...
    xs = np.arange(1.0, 9.0 + 1e-12, 0.3)
    assert not np.any((xs >= 5.0) & (xs <= 5.001))
    assert np.all(prob.is_valid_xy(xs, np.ones_like(xs)))
    # ... and OMPL's own discrete validator at that resolution accepts the motion:
    from ompl import base as ob

    space = ob.RealVectorStateSpace(2)
    bnd = ob.RealVectorBounds(2)
    bnd.setLow(0.0)
    bnd.setHigh(10.0)
    space.setBounds(bnd)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: bool(prob.is_valid_xy(s[0], s[1])))
    si.setStateValidityCheckingResolution(0.3 / space.getMaximumExtent())
    si.setup()
    s1, s2 = space.allocState(), space.allocState()
    s1[0], s1[1], s2[0], s2[1] = *start, *goal
    coarse_accepts = si.checkMotion(s1, s2)
    # (if OMPL ever changes its discretisation this documents it rather than failing)
    if not coarse_accepts:
        pytest.skip("OMPL's discrete validator happened to hit the wall at this resolution")
    # The exact segment test rejects it, and the planned path goes around the wall's top.
    assert not prob.segment_valid(start, goal)
    res = plan_transit(prob, start, goal, seed=0)
    assert_path_clear(res, prob, start, goal)
    assert np.max(np.asarray(res.path.coords)[:, 1]) > 9.0


def test_corner_clipping_with_radius():
    """A path vertex pair that clears both corner states but whose segment grazes the corner."""
    sq = box(4, 4, 6, 6)
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=(sq,), pusher_radius=0.5)
    # segment from (3.3, 6.2) to (6.2, 6.9)... passes at distance < 0.5 from corner (4, 6)?
    p, q = np.array([3.0, 5.0]), np.array([5.0, 7.0])
    d = seg_polygon_distance(p, q, sq)  # line y = x + 2 passes the corner (4, 6) at distance 0
    assert d < 0.5
    assert prob.is_valid_xy(*p) and prob.is_valid_xy(*q)
    assert not prob.segment_valid(p, q)
    res = plan_transit(prob, tuple(p), tuple(q), seed=4)
    assert_path_clear(res, prob, tuple(p), tuple(q))


def test_final_exact_check_rejects_a_bad_planner_path(monkeypatch):
    """If OMPL ever returned a colliding path, the final check must refuse it."""
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=WALL, pusher_radius=0.5)
    through_wall = np.array([[1.0, 1.0], [5.0, 2.0], [9.0, 1.0]])
    monkeypatch.setattr(transit_mod, "_ompl_solve",
                        lambda *a, **k: (through_wall, through_wall, "Exact solution"))
    res = plan_transit(prob, (1, 1), (9, 1))
    assert res.status == "no_path" and "final exact segment check" in res.message
    # a bad simplification with a good raw path falls back to the raw path
    good = np.array([[1.0, 1.0], [4.0, 5.0], [6.0, 5.0], [9.0, 1.0]])
    monkeypatch.setattr(transit_mod, "_ompl_solve", lambda *a, **k: (good, through_wall, "Exact solution"))
    res = plan_transit(prob, (1, 1), (9, 1))
    assert_path_clear(res, prob, (1, 1), (9, 1))
    np.testing.assert_array_equal(np.asarray(res.path.coords), good)


# ----------------------------------------------------------------------------- validity tests
def test_state_validity_matches_independent_distance():
    rng = np.random.default_rng(3)
    obs = (box(2, 2, 4, 7), Polygon([(6, 1), (9, 2), (7, 5)]))
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=obs, pusher_radius=0.7)
    pts = rng.uniform(0, 10, (3000, 2))
    valid = prob.is_valid_xy(pts[:, 0], pts[:, 1])
    d = np.min([[seg_polygon_distance(p, p, o) for o in obs] for p in pts], axis=1)
    inbox = np.all((pts >= 0.7) & (pts <= 9.3), axis=1)
    assert np.all(valid[(d > 0.7 + 1e-6) & inbox])
    assert not np.any(valid[(d < 0.7 - 1e-6) | ~inbox])


def test_segment_validity_matches_independent_distance():
    """segments_valid against the numpy exact distance, with long, short and zero-length segments."""
    rng = np.random.default_rng(11)
    obs = (box(2, 2, 4, 7), Polygon([(6, 1), (9, 2), (7, 5)]))
    r = 0.35
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=obs, pusher_radius=r)
    a = rng.uniform(r, 10 - r, (1500, 2))
    step = rng.normal(size=(1500, 2)) * np.repeat([3.0, 0.3, 1e-6, 0.0], 375)[:, None]
    b = np.clip(a + step, r, 10 - r)
    valid = prob.segments_valid(a, b)
    d = np.array([min(seg_polygon_distance(p, q, o) for o in obs) for p, q in zip(a, b)])
    assert 0 < valid.sum() < len(valid)
    assert np.all(valid[d > r + 1e-6])
    assert not np.any(valid[d < r - 1e-6])


def test_zero_length_segment_near_obstacle_is_invalid():
    # Regression: a degenerate LineString 0.13 from a prepared MultiPolygon was reported
    # free by GEOS's prepared dwithin; the pusher (radius 0.4) would overlap the wall.
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=WALL, pusher_radius=0.4)
    p = (6.13462965, 8.05287491)  # 0.1346 right of obstacles[1]
    assert not prob.segment_valid(p, p)
    assert not prob.segments_valid([p], [p])[0]


def test_scalar_fast_paths_agree_with_vectorised_tests():
    """The OMPL callbacks use scalar fast paths; they must give the same answers."""
    rng = np.random.default_rng(9)
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=WALL + (Polygon([(1, 7), (3, 8), (2, 9.5)]),),
                          keep_out=Point(8, 8).buffer(1.0), pusher_radius=0.4)
    a, b = rng.uniform(-0.5, 10.5, (500, 2)), rng.uniform(-0.5, 10.5, (500, 2))
    b[:50] = a[:50]  # zero-length segments
    vs = prob.is_valid_xy(a[:, 0], a[:, 1])
    vm = prob.segments_valid(a, b)
    assert 0 < vs.sum() < len(vs) and 0 < vm.sum() < len(vm)
    assert [prob._state_free(x, y) for x, y in a] == vs.tolist()
    assert [prob.segment_valid(p, q) for p, q in zip(a, b)] == vm.tolist()
    np.testing.assert_array_equal(vm[:50], vs[:50])
    assert not prob._state_free(float("nan"), 5.0)


def test_forbidden_buffers_bracket_true_region():
    """forbidden_inner ⊆ {d <= r} ⊆ forbidden, checked on random points."""
    rng = np.random.default_rng(5)
    obs = (Polygon([(3, 3), (7, 4), (5, 8)]),)
    r = 1.3
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=obs, pusher_radius=r)
    pts = rng.uniform(0, 10, (4000, 2))
    d = np.array([seg_polygon_distance(p, p, obs[0]) for p in pts])
    inner = shapely.contains_xy(prob.forbidden_inner, pts[:, 0], pts[:, 1])
    outer = shapely.contains_xy(prob.forbidden, pts[:, 0], pts[:, 1])
    assert np.all(d[inner] <= r)
    assert np.all(outer[d <= r])


@settings(max_examples=15)
@given(st.lists(st.tuples(st.floats(0.5, 8.5), st.floats(0.5, 8.5), st.floats(0.2, 2.5), st.floats(0.2, 2.5)),
                min_size=1, max_size=5),
       st.floats(0.0, 0.4), st.integers(0, 2**16))
def test_random_tables_paths_are_clear(rects, radius, seed):
    obstacles = tuple(box(x, y, x + w, y + h) for x, y, w, h in rects)
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=obstacles, pusher_radius=radius)
    rng = np.random.default_rng(seed)
    start, goal = rng.uniform(0, 10, 2), rng.uniform(0, 10, 2)
    res = plan_transit(prob, start, goal, seed=seed, time_limit=0.3)
    assert res.status in STATUSES
    if res.status == "ok":
        assert_path_clear(res, prob, start, goal)
    elif res.status == "start_invalid":
        assert not prob.is_valid_xy(*start)
    elif res.status == "goal_invalid":
        assert prob.is_valid_xy(*start) and not prob.is_valid_xy(*goal)


# ----------------------------------------------------------------------------- bad input
def test_invalid_start_and_goal_are_results_not_exceptions():
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=WALL, pusher_radius=0.5)
    r = plan_transit(prob, (-1, 5), (9, 5))
    assert r.status == "start_invalid" and "outside the workspace" in r.message
    r = plan_transit(prob, (0.2, 5), (9, 5))  # in bounds, but the disk would stick out
    assert r.status == "start_invalid" and "pusher radius" in r.message
    r = plan_transit(prob, (1, 5), (5, 2))
    assert r.status == "goal_invalid" and "inside obstacles[0]" in r.message
    r = plan_transit(prob, (1, 5), (6.3, 8))  # 0.3 from obstacles[1], radius 0.5
    assert r.status == "goal_invalid" and "obstacles[1]" in r.message
    for r in (plan_transit(prob, (-1, 5), (9, 5)),):
        assert not r.success and r.path is None and r.length == math.inf and r.planner == "none"


@pytest.mark.parametrize("kwargs, field", [
    (dict(start=(float("nan"), 1.0), goal=(9, 1)), "start"),
    (dict(start=(1, 1), goal=(9, float("inf"))), "goal"),
    (dict(start=(1, 1, 1), goal=(9, 1)), "start"),
    (dict(start=(1, 1), goal=(9, 1), seed=-1), "seed"),
    (dict(start=(1, 1), goal=(9, 1), time_limit=0.0), "time_limit"),
    (dict(start=(1, 1), goal=(9, 1), planner="PRM"), "planner"),
])
def test_bad_arguments_raise_input_error(kwargs, field):
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=WALL)
    with pytest.raises(InputError) as e:
        plan_transit(prob, **kwargs)
    assert e.value.field == field


@pytest.mark.parametrize("kwargs, field", [
    (dict(bounds=(0, 0, float("nan"), 1)), "bounds.xmax"),
    (dict(bounds=(0, 0, -1, 1)), "bounds"),
    (dict(bounds=(0, 0, 1)), "bounds"),
    (dict(bounds=(0, 0, 1, 1), pusher_radius=-0.1), "pusher_radius"),
    (dict(bounds=(0, 0, 1, 1), pusher_radius=0.5), "pusher_radius"),
    (dict(bounds=(0, 0, 1, 1), obstacles=([(0, 0), (1, 1), (1, 0), (0, 1)],)), "obstacles[0]"),
    (dict(bounds=(0, 0, 1, 1), keep_out="disk"), "keep_out"),
    (dict(bounds=(0, 0, 1, 1), keep_out=Polygon([(0, 0), (1, 1), (1, 0), (0, 1)])), "keep_out"),
])
def test_bad_problem_raises_input_error(kwargs, field):
    with pytest.raises(InputError) as e:
        TransitProblem(**kwargs)
    assert e.value.field == field


def test_start_equal_goal_and_wrong_problem_type():
    prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=WALL, pusher_radius=0.5)
    res = plan_transit(prob, (1, 1), (1, 1))
    assert res.success and res.length == 0.0 and res.planner == "straight"
    assert plan_transit(prob, (5, 1), (5, 1)).status == "start_invalid"
    with pytest.raises(InputError) as e:
        plan_transit({"bounds": (0, 0, 1, 1)}, (0.5, 0.5), (0.6, 0.6))
    assert e.value.field == "problem"


def test_problem_is_immutable_value_object():
    a = TransitProblem(bounds=(0, 0, 10, 10), obstacles=[[(1, 1), (2, 1), (2, 2)]], pusher_radius=0.1)
    b = TransitProblem(bounds=(0, 0, 10, 10), obstacles=[[(1, 1), (2, 1), (2, 2)]], pusher_radius=0.1)
    assert a == b and hash(a) == hash(b)
    assert isinstance(a.obstacles, tuple) and isinstance(a.obstacles[0], Polygon)
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.pusher_radius = 1.0
    si = a.space_information()
    assert si is a.space_information()  # built once, cached
    assert a.free_bounds == (0.1, 0.1, 9.9, 9.9)


def test_problem_pickles_without_its_caches():
    import dataclasses
    import pickle

    a = TransitProblem(bounds=(0, 0, 10, 10), obstacles=WALL, pusher_radius=0.5)
    first = plan_transit(a, (1, 1), (9, 1), seed=3)  # fills the caches (prepared geometry, OMPL)
    b = pickle.loads(pickle.dumps(a))
    assert b == a
    again = plan_transit(b, (1, 1), (9, 1), seed=3)
    np.testing.assert_array_equal(np.asarray(first.path.coords), np.asarray(again.path.coords))
    c = dataclasses.replace(a, keep_out=Point(2, 5).buffer(1.0))
    assert c != a and plan_transit(c, (2, 5), (9, 1)).status == "start_invalid"


def test_docstring_examples():
    for mod in (transit_mod, problem_mod):
        res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
        assert res.failed == 0 and res.attempted > 0
