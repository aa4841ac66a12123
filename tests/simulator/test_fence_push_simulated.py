"""The whole-travel fence push (:func:`simulator.fence.simulate_fence_push`).

Independent references: the single-phase integrator :func:`simulator.integrate.simulate_fence`
(quadrature in θ and stepping in the advance); the stability of a flush edge derived here
from the power balance of a translating part (the force line through the CM must meet the
contact segment); geometric non-penetration of the fence segment and the part along the
recorded trajectories.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from primitives.errors import InputError
from simulator.fence import STATUS_NOT_VERIFIED, STATUS_OK, FenceSpec, simulate_fence_push
from simulator.integrate import simulate_fence
from simulator.sampling import sample_supports
from simulator.shape import part_shape, rotational_symmetry

RECT = np.array([(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)])
TRI = np.array([(-1.0, -0.6), (1.2, -0.4), (-0.2, 1.0)])
TRI = TRI - TRI.mean(axis=0)
LBRACKET = np.array([(0.0, 0.0), (3.0, 0.0), (3.0, 0.8), (0.8, 0.8), (0.8, 2.0), (0.0, 2.0)])
LBRACKET = LBRACKET - np.asarray(shapely.Polygon(LBRACKET).centroid.coords[0])


def _rot(th):
    c, s = math.cos(th), math.sin(th)
    return np.array([[c, -s], [s, c]])


def test_symmetry_comes_from_the_shape():
    assert rotational_symmetry(RECT) == 2
    assert rotational_symmetry(RECT * [1, 2]) == 4            # a square
    assert rotational_symmetry(TRI) == 1
    hexagon = np.array([(math.cos(t), math.sin(t)) for t in np.arange(6) * math.pi / 3])
    assert rotational_symmetry(hexagon) == 6
    # collinear extra vertices do not break a symmetry
    assert rotational_symmetry(np.vstack([RECT[:1], [(0.0, -0.5)], RECT[1:]])) == 2
    assert rotational_symmetry(LBRACKET) == 1
    sh = part_shape(LBRACKET)
    assert sh.real_edge.sum() == len(sh.hull) - 1            # one hull edge bridges the inner corner


@pytest.mark.parametrize("part,theta,alpha,mu", [(RECT, 0.4, 1.2, 0.3), (TRI, 0.5, 1.9, 0.4),
                                                  (RECT, 0.3, math.pi / 2, 0.0)])
def test_one_phase_pushes_match_the_single_phase_integrator(part, theta, alpha, mu):
    """On a long fence a push that ends on a stable edge equals the flush distance of simulate_fence."""
    rng = np.random.default_rng(3)
    n = 16
    W, P = sample_supports(rng, part, n, 8, "mixed")
    m = rng.uniform(0, mu, n)
    ref = simulate_fence(part, theta, alpha, W, P, m, tol=1e-9)
    f = FenceSpec(alpha, -3.0, -1e3, 1e3, 60.0)
    run = simulate_fence_push(part, np.zeros((n, 2)), theta, f, W, P, m)
    assert np.all(run.status == STATUS_OK)
    one = run.phases == 2                  # contact, then the first flush edge is stable
    assert one.sum() >= n // 2
    assert np.allclose(run.push_distance[one], ref.distance[one], rtol=1e-6)
    d = np.mod(run.final_theta[one] - ref.final_theta[one] + math.pi, 2 * math.pi) - math.pi
    assert np.allclose(d, 0.0, atol=1e-9)
    # the CM displacement while turning (the quadrature's) and the flush translation after it
    assert np.all(run.first_contact > 0)


def _flush_stability(part, alpha, theta_f, mu):
    """Independent check: the line through the CM along the translating force meets the contact edge."""
    nh = np.array([math.sin(alpha), -math.cos(alpha)])
    ah = np.array([math.cos(alpha), math.sin(alpha)])
    hull = part_shape(part).hull
    V = hull @ _rot(theta_f).T
    w = V @ nh
    on = w <= w.min() + 1e-9
    u = V @ ah
    phi = float(np.clip(math.pi / 2 - alpha, -math.atan(mu), math.atan(mu)))
    F = math.cos(phi) * nh + math.sin(phi) * ah
    tau = w.min() / (F @ nh)
    hit = (tau * F) @ ah
    return bool(u[on].min() - 1e-9 <= hit <= u[on].max() + 1e-9)


def test_an_unstable_flush_edge_is_rolled_over():
    """The L-bracket on a 60° fence from 240°: it comes flush on an edge whose contact span misses the
    force line, rolls over it and ends on a stable edge (the replay bug of issue 12)."""
    alpha = math.radians(60.0)
    d = math.pi                                   # the conveyor fence's direction
    th_f = math.radians(240.0) - d
    W = np.array([[(-0.5, -0.3), (0.6, -0.2), (0.4, 0.5), (-0.5, 0.4)]])
    P = np.array([[0.25, 0.25, 0.25, 0.25]])
    W[0] -= P[0] @ W[0]                           # centroid at the CM
    f = FenceSpec(alpha, -4.0, -1e3, 1e3, 60.0)
    run = simulate_fence_push(LBRACKET, [(0.0, 0.0)], th_f, f, W, P, 0.0, record=[0])
    assert run.status[0] == STATUS_OK and run.aligned[0]
    assert run.phases[0] >= 3                     # flush at contact (unstable), vertex, flush (stable)
    t = run.trace[0]
    flush_thetas = t["theta"][t["phase"] == 2]
    stab = [_flush_stability(LBRACKET, alpha, th, 0.0) for th in flush_thetas]
    assert stab[-1] and not all(stab)             # it met an unstable edge and ended on a stable one
    assert _flush_stability(LBRACKET, alpha, float(run.final_theta[0]), 0.0)


def _penetration(part, fence, s, X, th):
    nh, ah = fence.normal, fence.tangent
    p0 = (fence.h0 + s * math.sin(fence.angle)) * nh + (fence.t_lo + s * math.cos(fence.angle)) * ah
    seg = shapely.LineString([p0, p0 + fence.length * ah])
    if np.ndim(part) == 0:
        body = shapely.Point(X).buffer(part * (1 - 1e-7), 512)
    else:
        body = shapely.Polygon(part @ _rot(th).T + X).buffer(-1e-7)
    return body.intersects(seg)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2 ** 31 - 1), which=st.sampled_from(["rect", "tri", "disk"]),
       alpha=st.floats(0.6, 2.5), mu=st.floats(0.0, 0.8), length=st.floats(0.5, 2.5))
def test_short_fences_never_cut_into_the_part(seed, which, alpha, mu, length):
    """Fences shorter than the part, placed anywhere: every world is simulated to the end of the travel,
    the fence segment never cuts into the part at a recorded state, and contacts at the ends are followed."""
    part = {"rect": RECT, "tri": TRI, "disk": 1.0}[which]
    rng = np.random.default_rng(seed)
    n = 3
    W, P = sample_supports(rng, part, n, 6, "mixed")
    X = np.stack([rng.uniform(2.5, 3.5, n), rng.uniform(-1.5, 1.5, n)], 1)
    th = rng.uniform(0, 2 * math.pi, n)
    m = rng.uniform(0, mu, n)
    nh = np.array([math.sin(alpha), -math.cos(alpha)])
    ah = np.array([math.cos(alpha), math.sin(alpha)])
    h0 = float((X @ nh).min() - 1.6)
    t0 = float(np.mean(X @ ah)) + float(rng.uniform(-1, 1)) - 0.5 * length
    f = FenceSpec(alpha, h0, t0, t0 + length, 5.0)
    run = simulate_fence_push(part, X, th, f, W, P, m, record=list(range(n)))
    assert np.all(run.status == STATUS_OK), run.reason
    for i in range(n):
        t = run.trace[i]
        for s, Xi, ti in zip(t["s"], t["cm"], t["theta"]):
            assert not _penetration(part, f, s, Xi, ti), (i, s)
        assert not _penetration(part, f, f.travel, run.final_cm[i], run.final_theta[i])


def test_a_disk_slides_off_a_slanted_frictionless_fence():
    """μ = 0: a disk moves along n̂, so relative to a slanted fence it drifts by cos α per unit advance
    towards the low end; it reaches the end, is pushed aside by it and left behind the fence's line."""
    alpha = 1.1
    a = 1.0
    f = FenceSpec(alpha, -1.0, -1.0, 1.0, 8.0)
    W = np.array([[(0.5, 0.0), (-0.5, 0.0)]])
    P = np.array([[0.5, 0.5]])
    run = simulate_fence_push(a, [(0.0, 0.0)], 0.0, f, W, P, 0.0)
    assert run.status[0] == STATUS_OK and run.slid_off[0]
    nh, ah = f.normal, f.tangent
    X = run.final_cm[0]
    u = X @ ah - f.travel * math.cos(alpha)
    assert u < f.t_lo                                       # beyond the low end
    # high friction on a long fence: the disk rolls along it; its normal coordinate follows the fence
    # exactly and its tangential speed is at most cos α (power balance: |v_cm| <= |v_fence|)
    long = FenceSpec(alpha, -1.0, -50.0, 50.0, 8.0)
    roll = simulate_fence_push(a, [(0.0, 0.0)], 0.0, long, W, P, 2.0)
    assert not roll.slid_off[0] and roll.status[0] == STATUS_OK
    X = roll.final_cm[0]
    assert X @ nh == pytest.approx(long.h0 + long.travel * math.sin(alpha) + a, abs=1e-9)
    moved = long.travel - (roll.first_contact[0])
    assert abs(X @ ah) <= moved * math.cos(alpha) * (1 + 1e-9)


def test_a_part_beyond_the_fence_is_not_touched_and_overlap_is_not_verified():
    W, P = sample_supports(np.random.default_rng(0), RECT, 2, 6)
    f = FenceSpec(math.pi / 2, -2.0, 5.0, 6.0, 4.0)          # the fence passes beside the part
    run = simulate_fence_push(RECT, np.zeros((2, 2)), 0.2, f, W, P, 0.1)
    assert np.all(run.status == STATUS_OK) and np.all(np.isnan(run.first_contact))
    assert np.allclose(run.final_cm, 0.0) and np.allclose(run.final_theta, 0.2)
    over = FenceSpec(math.pi / 2, 0.0, -2.0, 2.0, 1.0)      # starts through the part
    run = simulate_fence_push(RECT, np.zeros((2, 2)), 0.2, over, W, P, 0.1)
    assert np.all(run.status == STATUS_NOT_VERIFIED) and "overlaps" in run.reason[0]


def test_a_fence_end_under_a_concavity_is_reported_not_verified():
    """A short fence whose end comes up beneath the L-bracket's inner corner: not modelled, stopped."""
    sh = part_shape(LBRACKET)
    j = int(np.nonzero(~sh.real_edge)[0][0])
    nrm = sh.normals[j]
    # orient the bridge edge to face a perpendicular fence (its inward normal along the fence's +x)
    th = -math.atan2(nrm[1], nrm[0])
    W = np.array([[(0.3, 0.0), (-0.3, 0.0)]])
    P = np.array([[0.5, 0.5]])
    V = sh.hull @ _rot(th).T
    mid = 0.5 * (V[j] + V[(j + 1) % len(V)])
    f = FenceSpec(math.pi / 2, float(V[:, 0].min()) - 0.5, float(mid[1]) - 0.2, float(mid[1]) + 0.2, 2.0)
    run = simulate_fence_push(sh, [(0.0, 0.0)], th, f, W, P, 0.0)
    assert run.status[0] == STATUS_NOT_VERIFIED and "concavity" in run.reason[0]


def test_a_world_does_not_depend_on_its_batch():
    rng = np.random.default_rng(21)
    n = 10
    W, P = sample_supports(rng, TRI, n, 8, "mixed")
    m = rng.uniform(0.0, 0.4, n)
    th = rng.uniform(0, 2 * math.pi, n)
    X = rng.uniform(-0.3, 0.3, (n, 2))
    f = FenceSpec(1.9, -3.0, -4.0, 4.0, 6.0)
    full = simulate_fence_push(TRI, X, th, f, W, P, m)
    for rows in (np.arange(0, n, 2), np.array([7]), np.array([9, 3, 1])):
        part = simulate_fence_push(TRI, X[rows], th[rows], f, W[rows], P[rows], m[rows])
        for name in ("final_cm", "final_theta", "push_distance", "status"):
            a, b = np.asarray(getattr(full, name))[rows], np.asarray(getattr(part, name))
            assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), name


def test_travel_ending_mid_rotation_matches_the_budgeted_integrator():
    rng = np.random.default_rng(22)
    n = 6
    W, P = sample_supports(rng, TRI, n, 8, "mixed")
    m = rng.uniform(0.0, 0.4, n)
    free = simulate_fence(TRI, 0.5, 1.9, W, P, m)
    # first contact at s = 1 (the lowest vertex is 1 ahead of the line)
    low = float((part_shape(TRI).hull @ _rot(0.5).T @ np.array([math.sin(1.9), -math.cos(1.9)])).min())
    h0 = low - math.sin(1.9)
    budget = 1.0 + 0.5 * free.distance
    for i in range(n):
        f = FenceSpec(1.9, h0, -1e3, 1e3, float(budget[i]))
        run = simulate_fence_push(TRI, [(0.0, 0.0)], 0.5, f, W[i:i + 1], P[i:i + 1], m[i])
        ref = simulate_fence(TRI, 0.5, 1.9, W[i:i + 1], P[i:i + 1], m[i], max_advance=0.5 * free.distance[i],
                             method="stepping", tol=1e-10)
        assert run.first_contact[0] == pytest.approx(1.0, abs=1e-12)
        assert not run.aligned[0] and not ref.aligned[0]
        assert run.final_theta[0] == pytest.approx(ref.final_theta[0], abs=1e-7)


def test_input_errors():
    W, P = sample_supports(np.random.default_rng(0), RECT, 2, 6)
    with pytest.raises(InputError):
        FenceSpec(0.0, 0.0, -1.0, 1.0, 1.0)
    with pytest.raises(InputError):
        FenceSpec(1.0, 0.0, 1.0, -1.0, 1.0)
    with pytest.raises(InputError):
        FenceSpec(1.0, 0.0, -1.0, 1.0, -1.0)
    f = FenceSpec(1.0, -2.0, -1.0, 1.0, 1.0)
    with pytest.raises(InputError):
        simulate_fence_push(RECT, np.zeros((2, 2)), 0.0, f, W, P, -0.1)
    with pytest.raises(InputError):
        simulate_fence_push(-1.0, np.zeros((2, 2)), 0.0, f, W, P, 0.1)
