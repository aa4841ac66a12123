"""Tests of the FencePush primitive (primitives/fence.py)."""
import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Point, Polygon

from primitives.arcs import ArcSet
from primitives.contract import Belief, Primitive, Status
from primitives.errors import InputError
from primitives.fence.geometry import fence_geometry, fence_normal, fence_tangent
from primitives.fence.push import FencePush, conveyor_fence
from primitives.geometry import Disk

D = math.radians
RECT = [(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)]


# ------------------------------------------------------------------ disks
def test_disk_perpendicular_push_fixes_normal_keeps_tangential():
    # Derivation (module docstring of primitives.fence): for α = 90° the disk's normal velocity equals
    # the fence's, and |v_cm| ≤ |v_fence| (power balance), so the tangential velocity is 0 for every μ.
    b = Belief.make(Disk(0.5), shapely.box(0, 0, 3, 2), mu_c=(0.1, 0.8))
    out = FencePush(direction=0.0).apply(b)
    assert out.status is Status.OK and out.success
    x0, y0, x1, y1 = out.belief.positions.bounds
    # the fence starts with its front line at x = 0 − 0.5 and travels until it reaches x = 3 − 0.5
    assert math.isclose(out.cost, 3.0) and math.isclose(x0, 3.0) and math.isclose(x1, 3.0)
    assert math.isclose(y0, 0.0, abs_tol=1e-12) and math.isclose(y1, 2.0)
    assert out.bounds["tangential_drift"].value == 0.0 and out.bounds["tangential_drift"].guaranteed
    # the fence path and its swept body
    (px0, py0), (px1, py1) = out.pusher_path.coords
    assert math.isclose(px1 - px0, 3.0) and math.isclose(py1, py0)
    assert out.pusher_swept.area > 0 and out.pusher_swept.covers(shapely.box(-0.5, 0, 2.5, 2).boundary.interpolate(0))
    assert out.swept_region.covers(b.positions) and out.swept_region.covers(out.belief.positions)


def test_disk_sketch_agrees_translation_only():
    # The sketch check of the derivation: head-on contact c = (−a, 0), α = 90°: the sticking line
    # x = −a touches the disk only at c, so the only consistent motion is the translation.
    from primitives.mechanics.sketch.factory import cor_sketch
    for mu in (0.0, 0.3, (0.1, 1.0), 2.0):
        sk = cor_sketch(np.array([-1.0, 0.0]), math.pi / 2, mu, Disk(1.0))
        assert sk.translation_possible
        assert sk.stick is None
        assert sk.modes["slip_up"] == "impossible" and sk.modes["slip_down"] == "impossible"
        assert np.allclose(sk.translation_direction, [1.0, 0.0])


def test_disk_slanted_fence_bounded_drift():
    b = Belief.make(Disk(1.0), shapely.box(0, 0, 2, 2), mu_c=0.4)
    p = FencePush(direction=0.0, angle=D(60))
    out = p.apply(b)
    assert out.success
    T = out.cost
    # drift bounded by T |cos α| (|v_t| ≤ |cos α| per unit travel)
    assert math.isclose(out.bounds["tangential_drift"].value, T * math.cos(D(60)))
    # μ = 0: the disk translates along n̂, no drift
    out0 = p.apply(b.with_(mu_c=(0.0, 0.0)))
    assert out0.bounds["tangential_drift"].value == 0.0
    # all final centres lie on one line parallel to the fence at distance a in front of its final line
    n = fence_normal(D(60))
    c = np.asarray(shapely.get_coordinates(out.belief.positions))
    h = c @ n
    assert np.ptp(h) < 1e-9
    end_ref = np.asarray(out.pusher_path.coords)[-1]
    assert math.isclose(float(h[0] - end_ref @ n), 1.0, abs_tol=1e-9)


def test_two_perpendicular_pushes_localize_a_disk():
    b = Belief.make(Disk(1.0), shapely.box(0, 0, 5, 3), mu_c=0.5)
    b1 = FencePush(direction=0.0).apply(b).belief
    b2 = FencePush(direction=math.pi / 2).apply(b1).belief
    x0, y0, x1, y1 = b2.positions.bounds
    assert x1 - x0 < 1e-9 and y1 - y0 < 1e-9


# ------------------------------------------------------------------ polygons
def _rect_belief(arc, mu=0.0, pos=shapely.box(0, 0, 2, 1)):
    return Belief.make(Polygon(RECT), pos, orientations=ArcSet.from_arcs([arc]), mu_c=mu)


def test_unbounded_when_translation_possible():
    # the full circle contains the unstable equilibria (a diagonal through the CM along the push)
    b = Belief.make(Polygon(RECT), Point(0, 0).buffer(1.0), mu_c=0.2)
    out = FencePush(direction=0.3).apply(b)
    assert out.status is Status.UNBOUNDED and not out.success and out.belief is None
    assert "translation" in out.message
    assert out.detail["unbounded_orientations"]


def test_polygon_push_orientation_and_strip():
    # rectangle with orientations in [5°, 20°] (world), fence moving along +x (direction 0, α = 90°):
    # the fence-frame orientation is the same, every start turns clockwise onto the short edge
    # (flush at 0°), whose distance from the CM is 1 (half the length 2).
    arc = (D(5), D(20))
    b = _rect_belief(arc)
    p = FencePush(direction=0.0)
    out = p.apply(b)
    assert out.success, out.message
    fmap = p.fence_map(b)
    assert out.belief.orientations.arcs == fmap.image(ArcSet.from_arcs([arc])).arcs
    assert [round(s, 12) for s, _ in out.belief.orientations.arcs] == [0.0]
    # normal coordinate: CM exactly 1 in front of the fence's final front line (independent:
    # shapely distance from the centroid to the short edge)
    d_edge = Polygon(RECT).exterior.distance(Point(0, 0))
    assert math.isclose(d_edge, 0.5)  # (the closest edge is the long one ...)
    d_short = shapely.LineString([(-1, -0.5), (-1, 0.5)]).distance(Point(0, 0))
    end_ref = np.asarray(out.pusher_path.coords)[-1]
    xs = np.asarray(shapely.get_coordinates(out.belief.positions))[:, 0]
    assert np.allclose(xs - end_ref[0], d_short)
    # tangential strip: initial y-range widened by at most the stated drift
    y0, y1 = out.belief.positions.bounds[1::2]
    drift = out.bounds["tangential_drift"].value
    assert y0 >= 0 - drift - 1e-12 and y1 <= 1 + drift + 1e-12 and y1 - y0 >= 1 - 1e-12
    # at μ = 0 and α = 90° the drift is the rotation term a·Δβ (capped by the travel)
    a = math.hypot(1, 0.5)
    assert drift <= a * D(20) + 1e-9
    # the travel guarantees alignment: first contact of the farthest part + the max push distance
    assert out.cost >= out.bounds["max_push_distance"].value
    assert out.bounds["max_push_distance"].guaranteed
    # provenance
    assert out.bounds["max_push_distance"].guarantee.value == "exact-numeric"


def test_box_aligned_and_located_by_two_pushes():
    # planner family 4: push along +x, then along +y, both α = 90°
    b = _rect_belief((D(5), D(20)), pos=shapely.box(0, 0, 3, 2))
    o1 = FencePush(direction=0.0).apply(b)
    assert o1.success, o1.message
    o2 = FencePush(direction=math.pi / 2).apply(o1.belief)
    assert o2.success, o2.message
    x0, y0, x1, y1 = o2.belief.positions.bounds
    assert x1 - x0 < 1e-9 and y1 - y0 < 1e-9
    assert len(o2.belief.orientations.arcs) == 1 and o2.belief.orientations.measure == 0.0


def test_travel_and_fence_length_infeasible():
    b = _rect_belief((D(5), D(20)))
    need = FencePush(direction=0.0).apply(b)
    assert need.success
    short = FencePush(direction=0.0, travel=0.5 * need.cost).apply(b)
    assert short.status is Status.INFEASIBLE and "travel" in short.message
    longer = FencePush(direction=0.0, travel=need.cost + 1.0).apply(b)
    assert longer.success and math.isclose(longer.cost, need.cost + 1.0)
    tiny = FencePush(direction=0.0, fence_length=0.1).apply(b)
    assert tiny.status is Status.INFEASIBLE and "fence length" in tiny.message


def test_apply_is_deterministic():
    b = _rect_belief((D(5), D(20)))
    p = FencePush(direction=0.0)
    a1, a2 = p.apply(b), p.apply(b)
    assert a1.belief.positions.equals(a2.belief.positions)
    assert a1.belief.orientations == a2.belief.orientations and a1.cost == a2.cost


def test_world_frame_rotation_of_orientations():
    # a fence moving along direction δ sees the fence-frame orientation θ_w − δ: the same rectangle
    # belief rotated by δ with the fence rotated by δ gives the rotated image
    from primitives.fence.push_map import fence_push_map
    m = fence_push_map(Polygon(RECT), math.pi / 2, 0.0, cm=(0, 0))
    delta = 0.7
    arc = ArcSet.from_arcs([(D(5) + delta, D(20) + delta)])
    p = FencePush(direction=delta)
    img = p.fence_map(_rect_belief((0.1, 0.2))).image(arc.shift(-delta)).shift(delta)
    assert [round(s - delta, 9) % round(2 * math.pi, 9) for s, _ in img.arcs] == [0.0]
    assert m is p.fence_map(_rect_belief((0.1, 0.2)))  # cached


# ------------------------------------------------------------------ candidates and contract
def test_conveyor_convention():
    for side, sign in (("left", -1.0), ("right", 1.0)):
        d, a = conveyor_fence(D(30), side)
        assert d == math.pi
        # front normal in the belt frame: fence frame rotated by direction = π
        n_f = fence_normal(a)
        n_w = -n_f
        assert n_w[0] < 0                       # faces upstream
        assert np.sign(n_w[1]) == sign          # and towards the belt centre (left fence sits at +y)
        t_w = -fence_tangent(a)
        assert math.isclose(abs(math.atan2(t_w[1], t_w[0])) % math.pi, D(30)) or \
            math.isclose(math.pi - abs(math.atan2(t_w[1], t_w[0])) % math.pi, D(30))
    b = Belief.make(Polygon(RECT), Point(0, 0), mu_c=0.1)
    c = list(FencePush.candidates(b, angles=[D(30), D(45)]))
    assert len(c) == 4 and {x.side for x in c} == {"left", "right"}
    c = list(FencePush.candidates(b, angles=[D(30)], alternate=True, last_side="left"))
    assert [x.side for x in c] == ["right"] and math.isclose(c[0].angle, D(30)) and c[0].gamma == D(30)
    t = list(FencePush.candidates(b, directions=[0.0, math.pi / 2], fence_angles=[math.pi / 2, D(60)]))
    assert len(t) == 4 and all(x.side is None for x in t)
    assert all(isinstance(x, Primitive) for x in c + t)
    with pytest.raises(InputError):
        list(FencePush.candidates(b, angles=[D(100)]))


def test_params_roundtrip_and_validation():
    p = FencePush(direction=1.0, angle=D(60), travel=3.0, support="footprint", fence_length=5.0)
    assert FencePush.from_params(p.params()) == p
    assert FencePush.family == "fence_push"
    for kw, field in (({"angle": 0.0}, "angle"), ({"travel": -1.0}, "travel"), ({"support": "x"}, "support"),
                      ({"fence_length": 0.0}, "fence_length"), ({"direction": float("nan")}, "direction")):
        args = {"direction": 0.0, **kw}
        with pytest.raises(InputError) as e:
            FencePush(**args)
        assert e.value.field == field


# ------------------------------------------------------------------ against the independent simulator

@pytest.mark.parametrize("poly,alpha,mu", [
    ([(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)], D(90), (0.0, 0.6)),
    ([(0.0, 0.0), (3.0, 0.0), (2.5, 1.0), (0.2, 1.4)], D(60), (0.1, 0.5)),
    ([(0.0, 0.0), (2.0, 0.0), (0.3, 1.2)], D(120), (0.0, 0.3)),
])
def test_map_and_drift_bounds_against_simulator(poly, alpha, mu):
    """Random supports (every kind), μ in the interval and starts away from the unbounded set:
    the simulated first rotation has a sense the map allows; when the edge it reaches is stable
    for that μ the final orientation is in the map's image; the CM never moves more than the
    fence advance (power balance) and its tangential drift obeys the rotation-phase bound."""
    from primitives.fence.push_map import fence_push_map
    from simulator.integrate import simulate_fence
    from simulator.sampling import sample_supports

    g = fence_geometry(poly)
    v = np.asarray(poly, float) - np.array(g.cm)
    m = fence_push_map(v, alpha, mu, cm=(0, 0))
    rng = np.random.default_rng(7)
    N = 48
    th = rng.uniform(0, 2 * math.pi, N)
    keep = ~np.array([m.is_unbounded(t) or
                      bool(m.unbounded_set().expand(0.05).contains(t)) for t in th])
    th = th[keep]
    N = len(th)
    W, P = sample_supports(rng, float(g.radius), N, k=8, kind="mixed")
    mus = rng.uniform(mu[0], mu[1], N)
    run = simulate_fence(v, th, alpha, W, P, mus)
    a = g.radius
    t_hat = fence_tangent(alpha)
    checked = 0
    for i in range(N):
        if not (run.converged[i] and run.aligned[i]):
            continue
        checked += 1
        pieces_i, on = m._locate(th[i])
        pi = int(pieces_i)
        rot = float(run.rotation[i])
        if rot < -1e-9:
            assert m.piece_cw[pi]
        elif rot > 1e-9:
            assert m.piece_ccw[pi]
        # the edge that came flush, and its stability for this world's μ
        th_end = float(run.final_theta[i])
        j = int(np.argmin([abs(math.remainder(th_end - e, 2 * math.pi)) for e in m.edge_orientations]))
        assert abs(math.remainder(th_end - m.edge_orientations[j], 2 * math.pi)) < 1e-5
        g0 = math.pi / 2 - alpha
        phi = math.copysign(min(abs(g0), math.atan(mus[i])), g0)
        if g.psi_a[j] + 1e-6 < phi < g.psi_b[j] - 1e-6:
            assert any(abs(math.remainder(th_end - t, 2 * math.pi)) < 1e-5 for t in m(th[i]))
        # |Δcm| ≤ advance (CM never outruns the fence) and the tangential rotation-phase bound
        dcm = np.asarray(run.final_cm[i])
        dist = float(run.distance[i])
        assert np.hypot(*dcm) <= dist * (1 + 1e-4) + 1e-6
        nu = math.atan(mu[1])
        bound = a * (1 / math.cos(nu) + math.tan(nu)) * abs(rot) + math.tan(nu) * math.sin(alpha) * dist
        assert abs(float(dcm @ t_hat)) <= bound * (1 + 1e-4) + 1e-6
    assert checked >= N // 2


def test_map_push_distance_bounds_simulated_distance():
    # μ = 0 keeps each fence_alignment call cheap; starts away from the unstable equilibria
    from primitives.fence.push_map import fence_push_map
    from simulator.integrate import simulate_fence
    from simulator.sampling import sample_supports

    poly = [(0.0, 0.0), (3.0, 0.0), (2.5, 1.0), (0.2, 1.4)]
    g = fence_geometry(poly)
    v = np.asarray(poly, float) - np.array(g.cm)
    m = fence_push_map(v, D(60), 0.0, cm=(0, 0))
    rng = np.random.default_rng(11)
    bad = m.unbounded_set().expand(0.15)
    th = [t for t in rng.uniform(0, 2 * math.pi, 40) if not bad.contains(t)][:6]
    K = 24
    W, P = sample_supports(rng, float(g.radius), K * len(th), k=8, kind="mixed")
    run = simulate_fence(v, np.repeat(th, K), D(60), W, P, 0.0)
    for i, t in enumerate(th):
        bound = m.max_push_distance(ArcSet.point(t))
        assert math.isfinite(bound)
        d = run.distance[i * K:(i + 1) * K][run.aligned[i * K:(i + 1) * K]]
        assert len(d) and np.max(d) <= bound * (1 + 1e-6) + 1e-9, (t, np.max(d), bound)
    # an arc's bound is at least each of its points' bounds (worst start = far end of each piece)
    arc = ArcSet.from_arcs([(th[0] - 0.05, th[0] + 0.05)])
    if not bad.contains(th[0] - 0.05) and not bad.contains(th[0] + 0.05):
        assert m.max_push_distance(arc) >= m.max_push_distance(ArcSet.point(th[0])) - 1e-12
