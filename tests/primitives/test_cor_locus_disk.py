"""Tests of the closed-form COR locus for a disk support (primitives.mechanics.locus) and of eqs. 1-3.

Independent references used here:

* a private LP (``_lp_member``): support loads on rim samples plus a COR point
  mass with a polygon of static-friction directions, the exact reduction of
  ``cor-locus-notes.md``; it errs inward only (a discretised support is a
  subset of the true one), so it is used with a margin;
* random two-point, three-point and COR-mass supports replayed through the
  balance equations: each gives a push (c, f) and a COR r that must lie in the
  locus.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from primitives import InputError
from primitives.geometry import Disk
from primitives.mechanics.locus.base import CORLocus
from primitives.mechanics.locus.disk import DiskLocus, disk_locus_margin
from primitives.mechanics.locus.factory import cor_locus
from primitives.mechanics.paper import friction_angle, r_tip, r_tip_exact, tip_curvature, tip_line


# ----------------------------------------------------------------- independent oracle
def _lp_member(r, c, f, a=1.0, n=720, k=64):
    """Feasibility LP for r in {COR}_f (inner approximation: rim samples + COR mass)."""
    r = np.asarray(r, float)
    c = np.asarray(c, float)
    f = np.asarray(f, float) / np.linalg.norm(f)
    cr = c - r
    m = cr[0] * f[1] - cr[1] * f[0]
    if m == 0:
        return False
    s = np.sign(m)
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    if np.hypot(*r) > 0:
        th = np.concatenate([th, math.atan2(r[1], r[0]) + np.linspace(-0.2, 0.2, 201) + 1e-7])
    W = a * np.stack([np.cos(th), np.sin(th)], 1)
    dv = W - r
    nd = np.hypot(dv[:, 0], dv[:, 1])
    v = s * np.stack([-dv[:, 1], dv[:, 0]], 1) / nd[:, None]
    mom = W[:, 0] * v[:, 1] - W[:, 1] * v[:, 0]
    cols = [np.stack([W[:, 0], W[:, 1], v[:, 0], v[:, 1], mom], 0)]
    inside = np.hypot(*r) < a
    if inside:
        ph = np.linspace(0, 2 * np.pi, k, endpoint=False)
        U = np.stack([np.cos(ph), np.sin(ph)], 1)
        cols += [np.array([[r[0]], [r[1]], [0], [0], [0]]),
                 np.stack([np.zeros(k), np.zeros(k), U[:, 0], U[:, 1], r[0] * U[:, 1] - r[1] * U[:, 0]], 0)]
    A = np.concatenate(cols, 1)
    b = np.array([0, 0, f[0], f[1], c[0] * f[1] - c[1] * f[0]])
    nv = A.shape[1]
    A_ub = b_ub = None
    if inside:
        A_ub = np.zeros((1, nv))
        A_ub[0, len(th)] = -1
        A_ub[0, len(th) + 1:] = 1
        b_ub = [0]
    res = linprog(np.zeros(nv), A_ub=A_ub, b_ub=b_ub, A_eq=A, b_eq=b, bounds=(0, None), method="highs")
    return res.status == 0


def _edge_push(alpha_deg, ac, along=0.4):
    """A push at edge angle alpha (sketch frame): force along the edge normal, alpha_hat . c = ac."""
    al = math.radians(alpha_deg)
    ah = np.array([math.cos(al), math.sin(al)])
    nh = np.array([math.sin(al), -math.cos(al)])
    return ac * ah + along * nh, nh


def _random_case(rng):
    d = float(rng.choice([0.05, 0.1, 0.3, 0.5, 0.65, 0.7071, 0.75, 0.9, 1.0, 1.3, 2.0]))
    ang = rng.uniform(0, 2 * np.pi)
    f = np.array([np.cos(ang), np.sin(ang)])
    n = np.array([-f[1], f[0]]) * rng.choice([-1, 1])
    c = d * n + rng.uniform(-2, 2) * f
    return c, f, d


# ----------------------------------------------------------------- eq. 1
@pytest.mark.parametrize("alpha_deg", [45, 60, 90, 100, 120])
@pytest.mark.parametrize("ac", [0.1, 0.3, 0.5, -0.7, 0.95, 1.0])
def test_eq1_tip_distance(alpha_deg, ac):
    c, f = _edge_push(alpha_deg, ac)
    loc = cor_locus(c, f, Disk(1.0))
    # measured: farthest boundary point (samples + Brent), not the closed-form tip property
    far = loc.maximize(lambda P: np.hypot(P[:, 0], P[:, 1]))
    assert far.value == pytest.approx(r_tip(math.radians(alpha_deg), c, 1.0), rel=1e-6)
    assert float(np.hypot(*loc.tip)) == pytest.approx(1.0 / abs(ac), rel=1e-12)
    # the tip lies along -alpha_hat * sign(alpha . c) (figure 2-3)
    al = math.radians(alpha_deg)
    ah = np.array([math.cos(al), math.sin(al)])
    np.testing.assert_allclose(loc.tip, -ah / ac, atol=1e-12)


@pytest.mark.parametrize("alpha_deg", [45, 90, 120])
def test_eq1_tip_independent_lp(alpha_deg):
    """The tip itself, checked by the LP: just inside is a COR, just outside is not."""
    c, f = _edge_push(alpha_deg, 0.5)
    loc = cor_locus(c, f)
    assert _lp_member(0.995 * loc.tip, c, f)
    assert not _lp_member(1.005 * loc.tip, c, f)


@pytest.mark.parametrize("alpha_deg", [45, 90])
def test_eq1_fails_beyond_the_disk(alpha_deg):
    """alpha . c = 1.5 > a: eq. 1 gives 0.667 but the locus reaches the support circle (1.0)."""
    c, f = _edge_push(alpha_deg, 1.5)
    loc = cor_locus(c, f)
    al = math.radians(alpha_deg)
    assert r_tip(al, c) == pytest.approx(2.0 / 3.0)
    far = loc.maximize(lambda P: np.hypot(P[:, 0], P[:, 1])).value
    assert far == pytest.approx(1.0, rel=1e-9)
    assert r_tip_exact(al, c) == pytest.approx(1.0)
    # independent: a COR at distance 0.95 > 0.667 on the axis exists
    ah = np.array([math.cos(al), math.sin(al)])
    assert _lp_member(-0.95 * ah, c, f)
    assert not _lp_member(-1.02 * ah, c, f)


# ----------------------------------------------------------------- eq. 2
@pytest.mark.parametrize("d", [0.2, 0.4, 0.6, 0.8, 0.95])
def test_tip_curvature_measured_not_eq2(d):
    """Fit y = y0 + k x^2 to boundary points near the tip: radius 1/(2k) = a^4/(2 r_tip^3), not eq. 2."""
    a = 1.0
    loc = DiskLocus((0.3, -d), (1.0, 0.0), Disk(a))     # force line y = -d, tip above the CM
    rt = a * a / d
    # boundary points in a small lateral window around the axis (radial function, exact)
    x = np.linspace(-1, 1, 41) * 0.02 * d
    ang = np.arctan2(rt - 0 * x, x)                     # directions towards the tip region
    u = np.stack([np.cos(ang), np.sin(ang)], 1)
    P = u * loc.radial(u)[:, None]
    A = np.stack([np.ones(len(P)), P[:, 0] ** 2, P[:, 0] ** 4], 1)
    coef, *_ = np.linalg.lstsq(A, P[:, 1], rcond=None)
    s_meas = 1.0 / (2.0 * abs(coef[1]))
    assert s_meas == pytest.approx(tip_curvature(rt, a, "measured"), rel=1e-5)
    assert s_meas == pytest.approx(loc.tip_curvature_radius, rel=1e-5)
    ratio = tip_curvature(rt, a, "paper") / s_meas
    assert ratio == pytest.approx(4 * rt ** 4 / (a ** 4 + 2 * rt ** 4), rel=1e-4)
    assert 4 / 3 - 1e-6 <= ratio <= 2.0          # eq. 2 over-states s: safe where eq. 11 uses it


def test_eq3_and_tip_line():
    assert friction_angle(0.0) == 0.0
    assert friction_angle(1.0) == pytest.approx(math.pi / 4)
    with pytest.raises(InputError):
        friction_angle(-1)
    c = np.array([-0.6, 0.8])
    tl = tip_line(c, 1.0)
    assert tl.distance == pytest.approx(1.0)
    assert abs(float(tl.direction @ c)) < 1e-12
    # every tip of {COR}_alpha with |alpha . c| <= a lies on the tip line
    for al in np.linspace(0.2, 2.9, 12):
        f = np.array([math.sin(al), -math.cos(al)])
        loc = DiskLocus(c, f)
        if loc.d < 1.0 and not loc.unbounded:
            assert abs(float((loc.tip - tl.point) @ (c / np.linalg.norm(c)))) < 1e-9
    with pytest.raises(InputError):
        tip_curvature(1.0, form="other")


# ----------------------------------------------------------------- closed form vs notes and LP
def test_factored_inner_form_equals_notes_form():
    """(x^2+d^2)(a+rho) <= 2ad(d-y)  <=>  ((a+rho)rho/(d-y) + y)^2 + x^2 <= a^2 (y towards the force line).

    The difference of the two sides is (a + rho)/(d - y)^2 times a positive factor
    (sympy: e = (a + rho) * H), so the signs agree wherever d - y > 0. The notes'
    ``- s y`` term corresponds to ``+ y`` in this frame (checked at the near end
    ``y = a d / (2a + d)`` of the locus on the axis).
    """
    rng = np.random.default_rng(3)
    a = 1.0
    for d in (0.1, 0.5, 0.9, 1.5):
        x = rng.uniform(-1, 1, 20000)
        y = rng.uniform(-1, min(1, d) - 1e-6, 20000)
        rho = np.hypot(x, y)
        m = rho <= a
        x, y, rho = x[m], y[m], rho[m]
        lhs1 = (x * x + d * d) * (a + rho) - 2 * a * d * (d - y)
        lhs2 = ((a + rho) * rho / (d - y) + y) ** 2 + x * x - a * a
        keep = (np.abs(lhs1) > 1e-9) & (np.abs(lhs2) > 1e-9)
        assert np.array_equal(lhs1[keep] <= 0, lhs2[keep] <= 0)
        # near end on the axis
        ye = a * d / (2 * a + d)
        assert ((a + ye) * ye / (d - ye) + ye) == pytest.approx(a)


def test_closed_form_vs_lp_near_boundary():
    """Boundary points scaled by 0.98 are LP-feasible, by 1.02 infeasible (both directions of error)."""
    rng = np.random.default_rng(11)
    for _ in range(24):
        c, f, d = _random_case(rng)
        loc = DiskLocus(c, f)
        b = loc.boundary(48)
        p = b[rng.integers(len(b))]
        assert loc.contains(0.98 * p)
        assert not loc.contains(1.02 * p)
        assert _lp_member(0.98 * p, c, f, k=128)
        assert not _lp_member(1.02 * p, c, f)


def _replay(rng, a=1.0):
    """A random admissible support and COR, replayed through the balance: returns (c, f, r, s)."""
    kind = rng.integers(3)
    r = rng.uniform(-3, 3, 2) * rng.choice([0.3, 1.0])
    s = int(rng.choice([-1, 1]))
    pts, loads = [], []
    phi = np.zeros(2)
    if kind == 0:       # antipodal pairs on the rim (plus a second pair)
        for _ in range(rng.integers(1, 3)):
            t = rng.uniform(0, 2 * np.pi)
            u = a * np.array([np.cos(t), np.sin(t)])
            w = rng.uniform(0.1, 1)
            pts += [u, -u]
            loads += [w, w]
    elif kind == 1:     # three points in the disk with the CM inside their triangle
        while True:
            P = rng.uniform(-a, a, (3, 2))
            P = P[np.hypot(P[:, 0], P[:, 1]) <= a]
            if len(P) < 3:
                continue
            M = np.vstack([P.T, np.ones(3)])
            try:
                lam = np.linalg.solve(M, [0, 0, 1])
            except np.linalg.LinAlgError:
                continue
            if np.all(lam > 1e-3):
                break
        pts, loads = list(P), list(lam)
    else:               # COR point mass with static friction and its antipodal rim point
        rho = float(np.hypot(*r))
        if rho >= a:
            r = r / rho * rng.uniform(0.05, 0.95) * a
            rho = float(np.hypot(*r))
        q = 1.0
        pts = [-a * r / rho]
        loads = [q * rho / a]
        phi = rng.uniform(-1, 1, 2)
        phi = phi / np.linalg.norm(phi) * q * rng.uniform(0, 1)
        if rng.random() < 0.5:  # plus an antipodal pair
            t = rng.uniform(0, 2 * np.pi)
            u = a * np.array([np.cos(t), np.sin(t)])
            pts += [u, -u]
            loads += [0.3, 0.3]
    pts = np.array(pts)
    loads = np.array(loads)
    mass_r = 1.0 if kind == 2 else 0.0
    # centroid check
    cen = (loads @ pts + mass_r * r) / (loads.sum() + mass_r)
    assert np.allclose(cen, 0, atol=1e-12)
    dv = pts - r
    nd = np.hypot(dv[:, 0], dv[:, 1])
    v = s * np.stack([-dv[:, 1], dv[:, 0]], 1) / nd[:, None]
    F = loads @ v + phi
    M = float(loads @ (pts[:, 0] * v[:, 1] - pts[:, 1] * v[:, 0]) + (r[0] * phi[1] - r[1] * phi[0]))
    nF = float(np.hypot(*F))
    f = F / nF
    c0 = M * np.array([F[1], -F[0]]) / nF ** 2
    c = c0 + rng.uniform(-2, 2) * f
    return c, f, r, s


def test_random_supports_replayed_are_in_the_locus():
    """Soundness: every COR produced by an admissible support lies in the closed-form locus."""
    rng = np.random.default_rng(2024)
    n_ok = 0
    for _ in range(3000):
        c, f, r, s = _replay(rng)
        if np.hypot(*c) < 1e-6:
            continue
        loc = DiskLocus(c, f)
        if loc.unbounded:
            continue
        # the sense is forced: s = sign((c - r) x f) (moments about r)
        m = (c - r)[0] * f[1] - (c - r)[1] * f[0]
        assert np.sign(m) == s
        assert loc.sense == s
        x, y = loc.to_local(r[None, :])
        marg = disk_locus_margin(x, y, loc.d, 1.0)[0]
        # extreme supports land exactly on the boundary: allow rounding only
        assert marg <= 1e-9 * max(1.0, abs(x[0]) ** 3 + abs(y[0]) ** 3 + loc.d ** 3), (c, f, r, marg)
        n_ok += 1
    assert n_ok > 2500


# ----------------------------------------------------------------- geometry of the locus
@settings(max_examples=40)
@given(st.floats(0.02, 2.5), st.floats(-math.pi, math.pi), st.floats(-2, 2), st.sampled_from([-1, 1]))
def test_symmetry_star_shape_and_boundary(d, ang, along, side):
    f = np.array([math.cos(ang), math.sin(ang)])
    n = np.array([-f[1], f[0]]) * side
    c = d * n + along * f
    loc = DiskLocus(c, f)
    b = loc.boundary(128)
    # on the boundary: margin ~ 0; just inside / just outside
    x, y = loc.to_local(b)
    assert np.all(np.abs(disk_locus_margin(x, y, loc.d, 1.0)) <= 1e-9)
    assert np.all(loc.contains(b * (1 - 1e-7)))
    assert not np.any(loc.contains(b * (1 + 1e-7)))
    # symmetric about the axis through the CM normal to the force line
    ax = loc.axis
    refl = 2 * np.outer(b @ ax, ax) - b
    xr, yr = loc.to_local(refl)
    assert np.all(np.abs(disk_locus_margin(xr, yr, loc.d, 1.0)) <= 1e-9)
    # star-shaped about the CM (relied on by the radial boundary)
    for t in (0.1, 0.5, 0.9, 0.999):
        assert np.all(loc.contains(t * b))
    # counter-clockwise ring
    area2 = np.sum(b[:, 0] * np.roll(b[:, 1], -1) - np.roll(b[:, 0], -1) * b[:, 1])
    assert area2 > 0
    assert loc.polygon.is_valid


def test_contains_shapes_and_dense_grid():
    loc = cor_locus((0.5, 0.3), (0.0, -1.0))
    assert isinstance(loc, CORLocus)
    assert isinstance(loc.contains((0.0, 0.0)), bool)
    assert loc.contains((0.0, 0.0))                 # the CM is always a possible COR
    assert loc.contains(np.zeros((5, 2))).shape == (5,)
    assert loc.sense == -1
    # grid: closed form vs LP on points away from the boundary
    rng = np.random.default_rng(5)
    P = rng.uniform(-2.2, 2.2, (60, 2))
    m = loc.margin(P)
    for p, mm in zip(P, m):
        if abs(mm) > 0.05:
            assert _lp_member(p, loc.contact, loc.force_dir) == (mm <= 0)


def test_regimes_of_the_boundary():
    """Inner curve + witch (d <= a/sqrt2), with a circle arc between (a/sqrt2 < d < a), circle end (d >= a)."""
    a = 1.0
    for d, expect_arc, expect_witch in ((0.5, False, True), (0.85, True, True), (1.2, True, False)):
        loc = DiskLocus((0.0, -d), (1.0, 0.0))
        b = loc.boundary(2048)
        rho = np.hypot(*b.T)
        on_circle = np.abs(rho - a) < 1e-12
        assert bool(np.any(on_circle)) == expect_arc
        assert bool(np.any(rho > a + 1e-9)) == expect_witch
        # near end on the axis at a d/(2a+d) (towards the force line, i.e. -y here)
        li = loc.line_intervals((0, 0), (0, 1))
        assert li[0][0] == pytest.approx(-a * d / (2 * a + d), rel=1e-12)
        assert li[-1][1] == pytest.approx(max(a * a / d, a) if d < a else a, rel=1e-12)


# ----------------------------------------------------------------- line intervals and maxima
def test_line_intervals_exact_against_dense_membership():
    rng = np.random.default_rng(7)
    for _ in range(40):
        c, f, d = _random_case(rng)
        loc = DiskLocus(c, f)
        p0 = rng.uniform(-1.5, 1.5, 2)
        ang = rng.uniform(0, np.pi)
        u = np.array([np.cos(ang), np.sin(ang)]) * rng.uniform(0.5, 2)
        iv = loc.line_intervals(p0, u)
        R = 3 * max(1.0, 1.0 / d) + 3
        t = np.linspace(-R, R, 20001)
        inside = loc.contains(p0 + t[:, None] * u)
        est = np.zeros_like(inside)
        for t0, t1 in iv:
            est |= (t >= t0) & (t <= t1)
            for te in (t0, t1):
                # endpoints on the boundary to ~1e-10 relative
                pe = p0 + te * u
                x, y = loc.to_local(pe[None])
                scale = max(1.0, float(np.hypot(*pe)))
                assert abs(disk_locus_margin(x, y, loc.d, 1.0)[0]) <= 1e-9 * scale ** 3
        assert np.array_equal(est, inside)


def test_maximize_linear_is_the_max_over_the_boundary():
    rng = np.random.default_rng(9)
    for _ in range(20):
        c, f, d = _random_case(rng)
        loc = DiskLocus(c, f)
        w = rng.normal(size=2)
        res = loc.maximize(w)
        dense = loc.boundary(20000) @ w
        assert res.value >= dense.max() - 1e-12
        # the dense ring may cut corners (inner curve meeting the circle) by ~ its spacing
        spacing = float(np.max(np.hypot(*np.diff(loc.boundary(20000), axis=0).T)))
        assert res.value <= dense.max() + spacing * float(np.hypot(*w)) + 1e-12
        assert loc.contains(res.point * (1 - 1e-9)) or loc.contains(res.point)
        v, p = res
        assert v == res.value


def test_unbounded_locus_force_through_cm():
    loc = cor_locus((-1.0, 0.0), (1.0, 0.0))
    assert loc.unbounded
    assert np.all(np.isinf(loc.tip))
    assert loc.sense == 0
    assert loc.contains((0.0, 5.0)) and not loc.contains((0.5, 0.0))


def test_support_certificate():
    loc = cor_locus((0.5, 0.3), (0.0, -1.0))
    for r in ([-0.5, 0.1], [-1.5, 0.05]):
        cert = loc.support_for(r)
        assert cert.residual <= 1e-8
        assert cert.sense == loc.sense
        assert np.all(cert.loads >= 0) and cert.lam > 0
        assert np.hypot(*cert.cor_friction) <= cert.cor_mass + 1e-12
    with pytest.raises(InputError):
        loc.support_for([3.0, 0.0])


@pytest.mark.parametrize("args,field", [
    (((0.0, 0.0), (1.0, 0.0)), "contact"),
    (((0.5, 0.0), (0.0, 0.0)), "force_dir"),
    (((math.nan, 0.0), (1.0, 0.0)), "contact"),
    (((0.5, 0.0), (1.0, math.inf)), "force_dir"),
])
def test_input_errors(args, field):
    with pytest.raises(InputError) as e:
        cor_locus(*args)
    assert e.value.field == field


def test_polygon_support_dispatch_and_validation():
    with pytest.raises(InputError):
        cor_locus((0.5, 0.0), (0.0, 1.0), [(1, 1), (2, 1), (2, 2), (1, 2)])   # CM outside
    loc = cor_locus((-0.5, -0.5), (0.0, 1.0), [(-1, -1), (1, -1), (1, 1), (-1, 1)])
    assert isinstance(loc, CORLocus) and not isinstance(loc, DiskLocus)
    assert loc.sense == DiskLocus((-0.5, -0.5), (0.0, 1.0), Disk(math.sqrt(2))).sense


def test_boundary_is_immutable_copy_and_cached_polygon():
    loc = cor_locus((0.2, -0.4), (1.0, 0.2))
    b = loc.boundary(64)
    b[:] = 0
    assert np.any(loc.boundary(64) != 0)
    assert loc.polygon is loc.polygon
    with pytest.raises(AttributeError):
        loc.contact = np.zeros(2)
