"""Tests of the independent quasi-static simulator: analytic cases, equilibrium, integration accuracy.

Nothing here trusts the solver's own bookkeeping: every instantaneous motion is
re-checked from first principles (Coulomb friction at every support point
recomputed from the returned twist, force and moment balance with the pusher
force, the friction cone and the direction of slip), and integrated pushes are
compared with closed forms or with an independent quadrature.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primitives.errors import InputError
from simulator.integrate import convex_hull_ccw, simulate_fence, simulate_point
from simulator.quasistatic import Mode, cor_of_twist, solve_motion
from simulator.sampling import region, sample_supports


def _perp(v):
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def check_equilibrium(W, P, c, n, vp, mu, m, tol=1e-8):
    """Independent check of a quasi-static solution (returns the number of failures).

    From the twist alone: support velocities ``v_i``; friction ``-p_i v_i/|v_i|``
    (a support point at rest may carry any static friction of norm <= p_i,
    solved for by least squares); the pusher force must balance the friction
    wrench, lie in the friction cone about ``n`` and -- when the contact slips --
    lie on the cone edge opposing the slip; the contact's normal velocity equals
    the pusher's.
    """
    P = P / P.sum(axis=1, keepdims=True)
    V = m.twist
    vi = V[:, None, :2] + V[:, None, 2:3] * _perp(W)
    s = np.linalg.norm(vi, axis=2)
    speed = np.linalg.norm(vp, axis=1)
    rest = s <= 1e-9 * speed[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        vh = np.where(rest[..., None], 0.0, vi / s[..., None])
    Fk = np.einsum("nk,nki->ni", P, vh)                       # kinetic friction sum (force on the pusher side)
    Mk = np.einsum("nk,nk->n", P, _cross(W, vh))
    bad = 0
    t = _perp(n)
    for i in range(len(P)):
        j = np.nonzero(rest[i])[0]
        F = Fk[i].copy()
        if j.size:
            # static friction phi at the resting point w_j: unknowns phi (2) and the force F = Fk + phi;
            # moment balance c x F = Mk + w_j x phi. One equation, two unknowns: pick phi to put F on the
            # ray through the cone's allowed set closest to m.force (the solver's answer) and check |phi| <= p_j.
            w = W[i, j[0]]
            phi = m.force[i] - Fk[i]
            F = Fk[i] + phi
            if np.linalg.norm(phi) > P[i, j[0]] * (1 + 1e-7) + 1e-9:
                bad += 1
                continue
            mom = _cross(c[i], F) - Mk[i] - _cross(w, phi)
        else:
            mom = _cross(c[i], F) - Mk[i]
            if np.linalg.norm(F - m.force[i]) > tol * (1 + np.linalg.norm(F)):
                bad += 1
                continue
        if abs(mom) > tol * (1 + np.abs(c[i]).max()):
            bad += 1
            continue
        fn, ft = F @ n[i], F @ t[i]
        if fn <= 0 or abs(ft) > mu[i] * fn * (1 + 1e-9) + 1e-9 * abs(fn):
            bad += 1
            continue
        vc = V[i, :2] + V[i, 2] * _perp(c[i])
        if abs((vc - vp[i]) @ n[i]) > 1e-9 * speed[i]:
            bad += 1
            continue
        slip = (vc - vp[i]) @ t[i]
        if m.mode[i] == Mode.STICK:
            if abs(slip) > 1e-9 * speed[i]:
                bad += 1
        else:
            # kinetic contact friction: on the cone edge, opposing the slip
            if abs(abs(ft) - mu[i] * fn) > 1e-7 * abs(fn) or ft * slip > 1e-9 * abs(fn) * abs(slip):
                bad += 1
    return bad


def _random_worlds(rng, N, k=8, a=1.0, kind="mixed"):
    W, P = sample_supports(rng, a, N, k, kind)
    ang = rng.uniform(0, 2 * math.pi, N)
    c = 1.1 * a * np.stack([np.cos(ang), np.sin(ang)], 1)
    # inward normals within 80 degrees of the direction to the CM
    dev = rng.uniform(-1.4, 1.4, N)
    base = np.arctan2(-c[:, 1], -c[:, 0]) + dev
    n = np.stack([np.cos(base), np.sin(base)], 1)
    pa = base + rng.uniform(-1.2, 1.2, N)
    vp = np.stack([np.cos(pa), np.sin(pa)], 1)
    mu = rng.choice([0.0, 0.1, 0.3, 0.7, 2.0], N) * rng.uniform(0.5, 1.0, N)
    return W, P, c, n, vp, mu


# ------------------------------------------------------------------------------ instantaneous motion
@pytest.mark.parametrize("kind", ["uniform", "clustered", "adversarial"])
def test_random_worlds_satisfy_equilibrium(kind):
    rng = np.random.default_rng(11)
    W, P, c, n, vp, mu = _random_worlds(rng, 3000, 8, kind=kind)
    m = solve_motion(W, P, c, n, vp, mu)
    assert m.converged.all()
    assert not np.any(m.mode == Mode.SEPARATE)
    assert check_equilibrium(W, P, c, n, vp, mu, m) == 0
    # all three modes occur, so every branch is exercised
    assert set(np.unique(m.mode)) >= {Mode.STICK, Mode.SLIP_UP, Mode.SLIP_DOWN}


def test_minimum_dissipation_against_brute_force():
    """The twist minimises the table's dissipation over the motions allowed by the contact mode."""
    rng = np.random.default_rng(5)
    W, P, c, n, vp, mu = _random_worlds(rng, 25, 5)
    m = solve_motion(W, P, c, n, vp, mu)
    for i in range(25):
        V = m.twist[i]
        vc = V[:2] + V[2] * _perp(c[i])

        def D(vcx, vcy, om):
            vi = np.array([vcx, vcy])[None] + om * _perp(W[i] - c[i])
            return float(np.sum(P[i] * np.linalg.norm(vi, axis=1)))

        D0 = D(*vc, V[2])
        if m.mode[i] == Mode.STICK:
            # contact velocity fixed; scan omega
            oms = V[2] + np.linspace(-2, 2, 4001)
            assert D0 <= min(D(*vc, o) for o in oms) + 1e-12
        else:
            # force direction fixed: minimise D over motions with the same power F.v_c
            f = m.force[i] / np.linalg.norm(m.force[i])
            g = _perp(f)
            base = vc
            grid = np.linspace(-1, 1, 41)
            best = min(D(*(base + tt * g), V[2] + oo) for tt in grid for oo in grid)
            assert D0 <= best + 1e-12


def test_translation_when_pushed_through_the_cm():
    """A symmetric support pushed along a line through the CM translates (any friction)."""
    rng = np.random.default_rng(2)
    N = 200
    half = rng.uniform(-1, 1, (N, 4, 2))
    W = np.concatenate([half, -half], axis=1)
    q = rng.uniform(0.1, 1, (N, 4))
    P = np.concatenate([q, q], axis=1)
    ang = rng.uniform(0, 2 * math.pi, N)
    c = 1.2 * np.stack([np.cos(ang), np.sin(ang)], 1)
    n = -c / np.linalg.norm(c, axis=1)[:, None]
    mu = rng.uniform(0, 1, N)
    m = solve_motion(W, P, c, n, n, mu)
    assert m.converged.all()
    assert np.allclose(m.twist[:, 2], 0, atol=1e-12)
    assert np.allclose(m.twist[:, :2], n, atol=1e-12)
    assert np.all(m.mode == Mode.STICK)
    assert np.all(~np.isfinite(m.cor))


def test_heavy_point_is_the_centre_of_rotation():
    """With 99.9% of the load on one point the part rotates about that very point."""
    rng = np.random.default_rng(3)
    N = 300
    u = rng.uniform(0, 2 * math.pi, N)
    w1 = np.stack([np.cos(u), np.sin(u)], 1)           # light point on the rim
    w0 = -(0.001 / 0.999) * w1                          # heavy point: centroid at the CM
    W = np.stack([w0, w1], 1)
    P = np.tile([0.999, 0.001], (N, 1))
    ang = rng.uniform(0, 2 * math.pi, N)
    c = 1.0 * np.stack([np.cos(ang), np.sin(ang)], 1)
    dev = rng.uniform(-1.2, 1.2, N)
    b = np.arctan2(-c[:, 1], -c[:, 0]) + dev
    n = np.stack([np.cos(b), np.sin(b)], 1)
    mu = rng.uniform(0, 1, N)
    m = solve_motion(W, P, c, n, n, mu)
    assert m.converged.all()
    # The COR is w0 (to round-off) unless the line from the contact to w0 lies inside the friction
    # cone about the push: then the pusher can push straight at the heavy point and carry the part
    # along (a near-translation) -- or unless that line is within ~0.001 of the cone's edge.
    to_w0 = w0 - c
    gap = np.abs(np.arctan2(_cross(n, to_w0), np.einsum("ni,ni->n", n, to_w0)))
    ok = np.linalg.norm(m.cor - w0, axis=1) <= 1e-9
    exempt = gap <= np.arctan(mu) + 0.01
    assert np.all(ok | exempt)
    assert ok[~exempt].all() and (~exempt).mean() > 0.5
    carried = gap < np.arctan(mu) - 0.01
    assert np.all(np.linalg.norm(m.cor[carried], axis=1) > 0.5)
    assert check_equilibrium(W, P, c, n, n, mu, m) == 0


def test_sticking_rate_is_eq4_and_slanted_kinematics():
    """Sticking at a fence: dx = y dβ (eq. 4); any mode: dx sin α = −dθ (c − r)·α̂ (notes)."""
    rng = np.random.default_rng(8)
    N = 2000
    W, P = sample_supports(rng, 1.0, N, 8, "mixed")
    alpha = rng.uniform(0.4, math.pi - 0.4, N)
    nh = np.stack([np.sin(alpha), -np.cos(alpha)], 1)
    ah = np.stack([np.cos(alpha), np.sin(alpha)], 1)
    cang = rng.uniform(math.pi / 2, 3 * math.pi / 2, N)
    c = np.stack([np.cos(cang), np.sin(cang)], 1)
    vp = np.tile([1.0, 0.0], (N, 1))
    mu = np.where(rng.uniform(0, 1, N) < 0.5, 50.0, rng.uniform(0, 0.5, N))
    m = solve_motion(W, P, c, nh, vp, mu)
    assert m.converged.all()
    om = m.twist[:, 2]
    r = m.cor
    rot = np.abs(om) > 1e-9
    stick = (m.mode == Mode.STICK) & rot
    assert stick.sum() > 500
    # eq. 4: per unit advance |dβ| = 1/y with y = c_y - r_y, the distance from the line of motion
    y = c[stick, 1] - r[stick, 1]
    assert np.allclose(1.0 / np.abs(om[stick]), np.abs(y), rtol=1e-9)
    # sticking CORs lie on the sticking line x = c_x
    assert np.allclose(r[stick, 0], c[stick, 0], atol=1e-9)
    # general kinematics (any mode): 1 * sin α = -ω (c - r)·α̂
    lhs = np.sin(alpha[rot])
    rhs = -om[rot] * np.einsum("ni,ni->n", c[rot] - r[rot], ah[rot])
    assert np.allclose(lhs, rhs, rtol=1e-8, atol=1e-10)
    # and eq. 4 is wrong for slipping CORs on slanted fences
    slip = rot & (m.mode != Mode.STICK) & (np.abs(alpha - math.pi / 2) > 0.3)
    y4 = c[slip, 1] - r[slip, 1]
    assert np.max(np.abs(1.0 / np.abs(om[slip]) - np.abs(y4)) / np.abs(y4)) > 0.05


def test_separation_and_input_errors():
    W = [[(-1.0, 0.0), (1.0, 0.0)]]
    m = solve_motion(W, [[0.5, 0.5]], [[0.0, -1.0]], [[0.0, 1.0]], [[0.0, -1.0]], 0.2)
    assert m.mode[0] == Mode.SEPARATE and np.all(m.twist == 0)
    with pytest.raises(InputError) as e:
        solve_motion(W, [[0.5, -0.5]], [[0.0, -1.0]], [[0.0, 1.0]], [[0.0, 1.0]], 0.2)
    assert e.value.field == "loads"
    with pytest.raises(InputError) as e:
        solve_motion(W, [[0.5, 0.5]], [[0.0, -1.0]], [[0.0, 1.0]], [[0.0, 1.0]], -1.0)
    assert e.value.field == "mu"
    with pytest.raises(InputError) as e:
        solve_motion(W, [[0.5, 0.5, 0.1]], [[0.0, -1.0]], [[0.0, 1.0]], [[0.0, 1.0]], 0.1)
    assert e.value.field == "support_points"
    with pytest.raises(InputError):
        solve_motion(W, [[0.5, np.nan]], [[0.0, -1.0]], [[0.0, 1.0]], [[0.0, 1.0]], 0.1)


def test_cor_of_twist():
    r = cor_of_twist(np.array([[0.0, 1.0, 1.0], [1.0, 0.0, 0.0]]))
    # v + ω perp(r) = 0 at r = perp(v)/ω = (-1, 0)
    assert np.allclose(r[0], [-1.0, 0.0]) and np.all(np.isinf(r[1]))


@settings(max_examples=40)
@given(st.floats(0.05, 3.0), st.floats(0.0, 2 * math.pi), st.integers(2, 64), st.integers(0, 10 ** 6))
def test_property_equilibrium_any_k(mu, ang, k, seed):
    rng = np.random.default_rng(seed)
    W, P, c, n, vp, _ = _random_worlds(rng, 8, k)
    mus = np.full(8, mu)
    m = solve_motion(W, P, c, n, vp, mus)
    assert m.converged.all()
    assert check_equilibrium(W, P, c, n, vp, mus, m) == 0


# ------------------------------------------------------------------------------ sampling
@pytest.mark.parametrize("kind", ["uniform", "clustered", "adversarial", "mixed"])
@pytest.mark.parametrize("reg", [1.0, [(-2, -1), (2, -1), (2, 1), (-2, 1)], [(-1, -1), (2, -1), (-1, 2)]])
def test_sampled_supports_are_admissible(kind, reg):
    rng = np.random.default_rng(0)
    for k in (2, 3, 8, 64):
        W, P = sample_supports(rng, reg, 200, k, kind)
        assert W.shape == (200, k, 2) and P.shape == (200, k)
        assert np.all(P >= 0) and np.allclose(P.sum(1), 1)
        assert np.allclose(np.einsum("nk,nki->ni", P, W), 0, atol=1e-12)
        R = region(reg)
        from simulator.sampling import _outside

        assert not _outside(R, W.reshape(-1, 2) * (1 - 1e-12)).any()


def test_sampling_is_deterministic_and_validates():
    a = sample_supports(np.random.default_rng(4), 1.0, 10, 8, "mixed")
    b = sample_supports(np.random.default_rng(4), 1.0, 10, 8, "mixed")
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    with pytest.raises(InputError) as e:
        sample_supports(np.random.default_rng(0), 1.0, 10, 1)
    assert e.value.field == "k"
    with pytest.raises(InputError):
        sample_supports(np.random.default_rng(0), 1.0, 10, 8, "nope")
    with pytest.raises(InputError):
        region([(1, 1), (2, 1), (2, 2)])   # CM outside


# ------------------------------------------------------------------------------ integration
SQUARE = np.array([(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)])


def test_frictionless_fence_turns_a_square_flush():
    rng = np.random.default_rng(1)
    W, P = sample_supports(rng, SQUARE, 60, 8, "mixed")
    for th in (0.3, -0.5, 0.7):
        r = simulate_fence(SQUARE, th, math.pi / 2, W, P, 0.0)
        assert r.aligned.all() and r.converged.all()
        # flush: an edge of the square is parallel to the fence (orientation a multiple of π/2)
        fin = np.mod(r.final_theta + math.pi / 4, math.pi / 2) - math.pi / 4
        assert np.allclose(fin, 0, atol=1e-8)
        # the frictionless fence turns the square towards the nearer flush edge (|θ| < π/4 here)
        assert np.allclose(r.rotation, -th, atol=1e-8)
        assert np.all(r.distance > 0)


def test_fence_distance_matches_quadrature():
    """Stepping in the advance agrees with x = ∫ dθ/|ω(θ)| by Gauss-Legendre (independent integration)."""
    rng = np.random.default_rng(6)
    rect = np.array([(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)])
    N = 30
    W, P = sample_supports(rng, rect, N, 8, "mixed")
    mu = rng.uniform(0, 0.3, N)
    th0, al = 0.4, 1.2
    r = simulate_fence(rect, th0, al, W, P, mu)
    assert r.aligned.all()
    hull = convex_hull_ccw(rect)
    nh = np.array([math.sin(al), -math.cos(al)])
    xg, wg = np.polynomial.legendre.leggauss(24)
    for i in range(N):
        rot_total = r.rotation[i]
        edges = np.linspace(0, rot_total, 17)
        tot = 0.0
        for e0, e1 in zip(edges[:-1], edges[1:]):
            th = th0 + 0.5 * (e0 + e1) + 0.5 * (e1 - e0) * xg
            R = np.stack([np.stack([np.cos(th), -np.sin(th)], -1), np.stack([np.sin(th), np.cos(th)], -1)], -2)
            Vw = np.einsum("nij,mj->nmi", R, hull)
            c = Vw[np.arange(len(th)), np.argmin(Vw @ nh, axis=1)]
            Wr = np.einsum("nij,kj->nki", R, W[i])
            m = solve_motion(Wr, np.tile(P[i], (len(th), 1)), c, np.tile(nh, (len(th), 1)),
                             np.tile([1.0, 0.0], (len(th), 1)), mu[i])
            tot += 0.5 * abs(e1 - e0) * np.sum(wg / np.abs(m.twist[:, 2]))
        # fixed Gauss-Legendre panels lose accuracy at the kinks of ω(θ) (stick-slip switches)
        assert abs(tot - r.distance[i]) <= 5e-5 * tot, (i, tot, r.distance[i])


def test_frictionless_push_aside_closed_form():
    """μ = 0: the disk translates along the contact normal; x = a ln cot(β0/2) (from dx/dβ = a/sin β)."""
    rng = np.random.default_rng(9)
    a = 1.5
    W, P = sample_supports(rng, a, 50, 8, "mixed")
    for b0 in (0.3, 0.8, 1.3):
        y = a * math.sin(b0)
        x0 = -a * math.cos(b0)
        r = simulate_point(a, [(x0 - 1.0, y), (x0 + 12 * a, y)], np.zeros((50, 2)), 0.0, W, P, 0.0,
                           stop_after_first=True)
        assert r.first_encounter_done.all() and r.converged.all()
        exact = a * math.log(1 / math.tan(b0 / 2))
        assert np.allclose(r.first_encounter_length, exact, rtol=2e-6)
        assert np.allclose(r.rotation, 0, atol=1e-12)
        # left tangent to the path, below it
        assert np.allclose(r.final_cm[:, 1], y - a, atol=1e-9)


@pytest.mark.slow
def test_point_push_tolerance_convergence():
    """Tightening the tolerance from 1e-7 to 1e-10 moves encounter lengths by < 5e-5 relative (global error)."""
    rng = np.random.default_rng(10)
    W, P = sample_supports(rng, 1.0, 20, 8, "mixed")
    mu = rng.uniform(0, 0.5, 20)
    b0 = 0.7
    path = [(-3.0, math.sin(b0)), (6.0, math.sin(b0))]
    r1 = simulate_point(1.0, path, np.zeros((20, 2)), 0.0, W, P, mu, stop_after_first=True)
    r2 = simulate_point(1.0, path, np.zeros((20, 2)), 0.0, W, P, mu, stop_after_first=True, tol=1e-10)
    assert np.allclose(r1.first_encounter_length, r2.first_encounter_length, rtol=5e-5)
    assert np.allclose(r1.first_encounter_rotation, r2.first_encounter_rotation, atol=1e-4)


@pytest.mark.slow
def test_fence_stepping_agrees_with_quadrature():
    rng = np.random.default_rng(12)
    tri = np.array([(-1.0, -0.6), (1.2, -0.4), (-0.2, 1.0)])
    tri = tri - tri.mean(axis=0)
    W, P = sample_supports(rng, tri, 12, 8, "mixed")
    mu = rng.uniform(0, 0.4, 12)
    q = simulate_fence(tri, 0.5, 1.9, W, P, mu, method="quadrature", tol=1e-9)
    s = simulate_fence(tri, 0.5, 1.9, W, P, mu, method="stepping", tol=1e-10)
    assert q.aligned.all() and s.aligned.all()
    assert np.allclose(q.distance, s.distance, rtol=1e-6)
    assert np.allclose(q.final_cm, s.final_cm, atol=1e-6)
    assert np.array_equal(q.flush_vertex, s.flush_vertex)


def test_point_pusher_polyline_and_no_contact():
    W, P = sample_supports(np.random.default_rng(0), 1.0, 3, 8)
    # a path that misses the disk entirely
    r = simulate_point(1.0, [(-5, 3), (5, 3)], np.zeros((3, 2)), 0.0, W, P, 0.3)
    assert np.all(r.encounters == 0) and np.allclose(r.final_cm, 0)
    # an L-shaped path: pushes, turns away, then meets the disk again from the other side
    r = simulate_point(1.0, [(-4, 0.5), (0.5, 0.5), (0.5, 4), (4, 4), (4, -4), (-4, -4), (-4, 0.0), (4, 0.0)],
                       np.zeros((3, 2)), 0.0, W, P, 0.3)
    assert np.all(r.encounters >= 2) and r.converged.all()
    with pytest.raises(InputError):
        simulate_point(1.0, [(0, 0)], np.zeros((3, 2)), 0.0, W, P, 0.3)
    with pytest.raises(InputError):
        simulate_fence(SQUARE, 0.1, 0.0, W, P, 0.3)


def test_traces_are_recorded():
    W, P = sample_supports(np.random.default_rng(0), SQUARE, 2, 8)
    r = simulate_fence(SQUARE, 0.3, 1.3, W, P, 0.2, record=[1])
    t = r.trace[1]
    assert len(t["s"]) == len(t["theta"]) == len(t["cm"]) and len(t["cor"]) == len(t["s"]) - 1
    assert t["s"][-1] == pytest.approx(r.distance[1])


def test_simulator_imports_no_mechanics_from_primitives():
    """The simulator shares no code with the bounds: only errors and contract data types are imported."""
    import subprocess
    import sys

    code = (
        "import sys, math, numpy as np\n"
        "import simulator, simulator.quasistatic, simulator.integrate, simulator.sampling, simulator.attack\n"
        "import simulator.replay, simulator.animate\n"
        "from simulator.sampling import sample_supports\n"
        "from simulator.integrate import simulate_fence, simulate_point\n"
        "W, P = sample_supports(np.random.default_rng(0), 1.5, 3, 8)\n"
        "simulate_fence([(-1, -1), (1, -1), (1, 1), (-1, 1)], 0.3, 1.4, W, P, 0.2)\n"
        "simulate_point(1.0, [(-3, 0.5), (3, 0.5)], np.zeros((3, 2)), 0.0, W, P, 0.2)\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'primitives'))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    mods = set(eval(out.strip().splitlines()[-1]))
    assert mods <= {"primitives", "primitives.errors", "primitives.contract", "primitives.arcs",
                    "primitives.geometry"}, mods


# ------------------------------------------------------------------- independence of the batch layout
def _same_rows(a, b, rows):
    """Fields of two runs agree bit for bit on ``rows`` of ``a`` (``b`` holds exactly those rows)."""
    for name in ("final_cm", "final_theta", "rotation", "encounters", "contact_length", "distance", "aligned"):
        if hasattr(a, name):
            x, y = np.asarray(getattr(a, name))[rows], np.asarray(getattr(b, name))
            assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), name


@pytest.mark.slow
def test_point_push_of_a_world_does_not_depend_on_its_batch():
    """A world's trajectory is its own: simulated with others, alone or in another subset, bit for bit.

    ``verify_plan`` sizes its batches by the workers and relies on this for identical results on every
    backend; any iteration stopped by a batch-wide test (rather than per world) breaks it at round-off
    level, which the adaptive steps then amplify.
    """
    rng = np.random.default_rng(21)
    n = 24
    W, P = sample_supports(rng, 1.0, n, 8, "mixed")
    mu = rng.uniform(0.0, 0.4, n)
    X0 = rng.uniform(-0.3, 0.3, (n, 2))
    th0 = rng.uniform(-1, 1, n)
    path = [(-3.0, 0.4), (4.0, 0.4), (4.0, 3.5), (-3.0, 2.0)]
    full = simulate_point(1.0, path, X0, th0, W, P, mu)
    assert np.all(full.encounters >= 1)
    for rows in (np.arange(0, n, 2), np.array([5]), np.array([n - 1, 3, 11])):
        part = simulate_point(1.0, path, X0[rows], th0[rows], W[rows], P[rows], mu[rows])
        _same_rows(full, part, rows)


@pytest.mark.slow
def test_fence_budgets_per_world_match_separate_runs():
    """``max_advance`` per world: the same as running each world with its own scalar budget."""
    rng = np.random.default_rng(22)
    tri = np.array([(-1.0, -0.6), (1.2, -0.4), (-0.2, 1.0)])
    tri = tri - tri.mean(axis=0)
    n = 8
    W, P = sample_supports(rng, tri, n, 8, "mixed")
    mu = rng.uniform(0.0, 0.4, n)
    free = simulate_fence(tri, 0.5, 1.9, W, P, mu)
    assert free.aligned.all()
    # half the worlds get a budget that ends before alignment, half a generous one
    budget = np.where(np.arange(n) % 2 == 0, 0.5 * free.distance, 3.0 * free.distance)
    run = simulate_fence(tri, 0.5, 1.9, W, P, mu, max_advance=budget)
    assert np.array_equal(run.aligned, np.arange(n) % 2 == 1)
    for i in range(n):
        one = simulate_fence(tri, 0.5, 1.9, W[i:i + 1], P[i:i + 1], mu[i], max_advance=float(budget[i]))
        _same_rows(run, one, np.array([i]))


def test_trial_seeds_and_batches():
    from simulator.replay import MAX_BATCH, _batches, trial_seed

    for seed in (0, 3, 2 ** 40 + 1):
        kids = np.random.SeedSequence(seed).spawn(40)
        for t in (0, 1, 17, 39):
            assert np.array_equal(np.random.default_rng(kids[t]).random(4),
                                  np.random.default_rng(trial_seed(seed, t)).random(4))
    for trials in (1, 2, 7, 200, 1000, MAX_BATCH * 2 + 1, 5 * MAX_BATCH + 3):
        for parts in (1, 2, 3, 8):
            b = _batches(trials, parts)
            assert b[0][0] == 0 and b[-1][1] == trials and all(x[1] == y[0] for x, y in zip(b, b[1:]))
            sizes = [y - x for x, y in b]
            assert min(sizes) >= 1 and max(sizes) <= MAX_BATCH and max(sizes) - min(sizes) <= 1
            assert len(b) == min(trials, parts) or len(b) % parts == 0


def test_step_batches_keep_each_steps_attacks_in_one_process():
    """Pool batches: a partition of the trials; with at least as many steps as workers every step's
    adversarial trials (odd t, step (t // 2) % n_steps) fall in one batch; otherwise the plain ranges."""
    from simulator.replay import _batches, _step_batches

    for trials, workers, n_steps in [(100, 2, 4), (24, 2, 2), (7, 2, 3), (100, 3, 5), (100, 2, 1), (1000, 2, 4)]:
        b = _step_batches(trials, workers, n_steps, True)
        assert sorted(t for g in b for t in g) == list(range(trials))
        if n_steps >= workers and len(_batches(trials, workers)) == workers:
            assert len(b) <= workers
            for s in range(n_steps):
                owners = {i for i, g in enumerate(b) for t in g if t % 2 == 1 and (t // 2) % n_steps == s}
                assert len(owners) <= 1, (trials, workers, n_steps, s, owners)
            assert max(map(len, b)) - min(map(len, b)) <= trials // workers    # both workers get work
        else:
            assert b == [list(range(x, y)) for x, y in _batches(trials, workers)]
    assert _step_batches(100, 2, 4, False) == [list(range(0, 50)), list(range(50, 100))]


def test_a_polygon_with_the_cm_on_its_boundary_is_refused():
    """The L-bracket in its scenario frame has a corner at the origin: the boundary distances from the "CM"
    vanish along half the directions and the adversarial families' loads were 0/0 (NaN reached attack_fence
    with support="footprint"). The region is refused; in its CM frame every kind samples finite supports."""
    from shapely.geometry import Polygon

    lb = np.array([(0, 0), (3, 0), (3, 0.8), (0.8, 0.8), (0.8, 2), (0, 2)], float)
    with pytest.raises(InputError, match="boundary") as e:
        region(lb)
    assert e.value.field == "region"
    with pytest.raises(InputError, match="boundary"):
        sample_supports(np.random.default_rng(0), lb, 20, 8, "adversarial")
    with pytest.raises(InputError, match="boundary"):     # the origin on an edge
        region([(-1, 0), (1, 0), (1, 1), (-1, 1)])
    centred = lb - np.asarray(Polygon(lb).centroid.coords[0])
    for kind in ("adversarial", "mixed", "uniform", "clustered"):
        for k in (2, 3, 4, 8):
            W, P = sample_supports(np.random.default_rng(1), centred, 300, k, kind)
            assert np.isfinite(W).all() and np.isfinite(P).all(), (kind, k)
            assert np.allclose(np.einsum("nk,nki->ni", P, W), 0, atol=1e-12)


def test_a_non_finite_sample_raises_a_clear_error(monkeypatch):
    """The guard: a boundary distance that is not finite (a degenerate region) raises SamplingError naming
    the world, instead of handing NaN loads to the simulator."""
    import simulator.sampling as sampling

    monkeypatch.setattr(sampling, "boundary_distance", lambda reg, d: np.zeros(np.shape(d)[:-1]))
    with pytest.raises(sampling.SamplingError, match="not finite"), np.errstate(invalid="ignore", divide="ignore"):
        sampling.sample_supports(np.random.default_rng(0), 1.0, 10, 8, "adversarial")


@pytest.mark.parametrize("support", ["disk", pytest.param("footprint", marks=pytest.mark.slow)])
def test_attack_fence_simulates_about_the_bound_s_cm(support):
    """A part given off its CM frame (fence_alignment re-centres it on its area centroid and says so in
    ``bound.cm``) is attacked about that CM: the same worlds give the same distances as the centred part.
    Simulated about the frame's origin instead, the worst distance came out 2.8 times the disk bound."""
    from primitives.fence.alignment import fence_alignment
    from simulator.attack import attack_fence

    centred = np.array([(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)])
    shifted = centred + (2.0, 1.5)
    kw = dict(n=24, seed=5, kind="adversarial", refine_rounds=0, policies=False, support=support)
    b0 = fence_alignment(centred, 1.9, math.pi / 3, 0.2, support=support)
    b1 = fence_alignment(shifted, 1.9, math.pi / 3, 0.2, support=support)
    assert b1.cm == pytest.approx((2.0, 1.5))
    r0 = attack_fence(centred, 1.9, math.pi / 3, 0.2, bound=b0, **kw)
    r1 = attack_fence(shifted, 1.9, math.pi / 3, 0.2, bound=b1, **kw)
    assert r1.success and r1.observed["unaligned"] == 0
    assert r1.observed["distance_max"] == pytest.approx(r0.observed["distance_max"], rel=1e-9)
    assert r1.observed["distance_min"] == pytest.approx(r0.observed["distance_min"], rel=1e-9)
