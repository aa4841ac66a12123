"""Tests for primitives.fence_alignment (paper section 4: aligning a part with a fence)."""
from __future__ import annotations

import importlib
import importlib.util
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import quad

from primitives.errors import InputError

fa = importlib.import_module("primitives.fence.alignment")
fp = importlib.import_module("primitives.fence.paper")

RECT = [(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)]
DEG = math.pi / 180


# --------------------------------------------------------------------------- closed forms against quadrature
@pytest.mark.parametrize("phi_deg,c,a,b0,b1", [
    (60, 1.0, 1.0, 45, 80), (75, 0.8, 1.2, 30, 70), (100, 0.5, 1.0, 10, 60), (40, 1.118, 1.118, 60, 100),
    (120, 0.9, 1.0, 5, 40),
])
def test_eq8_is_integral_of_eq7(phi_deg, c, a, b0, b1):
    phi = phi_deg * DEG
    b0, b1 = b0 * DEG, b1 * DEG
    # the integrand must be regular: cos(φ + β) < 0 on the range
    assert np.all(np.cos(phi + np.linspace(b0, b1, 50)) < 0)
    num = quad(lambda b: float(fp.y_sliplow(b, phi, c, a)), b0, b1, epsabs=1e-13, epsrel=1e-12)[0]
    closed = float(fp.x_sliplow(b1, phi, c, a) - fp.x_sliplow(b0, phi, c, a))
    assert closed == pytest.approx(num, rel=1e-10)


@pytest.mark.parametrize("c,a,b0,b1", [(1.0, 1.0, 45, 80), (0.5, 1.0, 10, 170), (1.118, 1.118, 60, 100)])
def test_eq10_is_integral_of_eq9(c, a, b0, b1):
    b0, b1 = b0 * DEG, b1 * DEG
    num = quad(lambda b: float(fp.y_sticklow(b, c, a)), b0, b1, epsabs=1e-13, epsrel=1e-12)[0]
    closed = float(fp.x_sticklow(b1, c, a) - fp.x_sticklow(b0, c, a))
    assert closed == pytest.approx(num, rel=1e-10)


@pytest.mark.parametrize("phi_deg,c,a,b0,b1", [(60, 1.0, 1.0, 45, 80), (100, 0.5, 1.0, 10, 60)])
def test_eq13_is_integral_of_eq11_correction_with_eq12(phi_deg, c, a, b0, b1):
    phi = phi_deg * DEG
    b0, b1 = b0 * DEG, b1 * DEG
    corr = lambda b: float(fp.y_bound_slip(b, phi, c, a, "eq12") - fp.y_sliplow(b, phi, c, a))
    num = quad(corr, b0, b1, epsabs=1e-14, epsrel=1e-12)[0]
    closed = float(fp.x_adnl(b1, phi, c, a) - fp.x_adnl(b0, phi, c, a))
    assert closed == pytest.approx(num, rel=1e-9)


def test_eq7_and_eq9_are_distances_to_tip_points():
    # Independent geometry: the tip of {COR}_φ is −r_tip·φ̂ with r_tip = a²/|φ̂·c| (eq. 1);
    # the tip line is {r : r·ĉ = −a²/|c|}; the line of motion is y = c_y.
    a, cn, beta, phi = 1.1, 0.9, 50 * DEG, 70 * DEG
    c = cn * np.array([-math.cos(beta), math.sin(beta)])
    ph = np.array([math.cos(phi), math.sin(phi)])
    tip = -(a * a / abs(ph @ c)) * ph
    assert c[1] - tip[1] == pytest.approx(float(fp.y_sliplow(beta, phi, cn, a)), rel=1e-12)
    # tip ∩ sticking line: x = c_x and r·ĉ = −a²/|c|
    ch = c / cn
    y = (-a * a / cn - c[0] * ch[0]) / ch[1]
    assert c[1] - y == pytest.approx(float(fp.y_sticklow(beta, cn, a)), rel=1e-12)
    assert tip @ ch == pytest.approx(-a * a / cn, rel=1e-12)


def test_curvature_forms_order():
    # eq. 12 (a⁴/r³) ≥ eq. 2 as printed ≥ measured a⁴/(2r³) for r ≥ a: eq. 12 makes eq. 11 largest
    r = np.linspace(1.0, 5.0, 41)
    s12 = fp._tip_radius_of_curvature(r, 1.0, "eq12")
    s2 = fp._tip_radius_of_curvature(r, 1.0, "eq2")
    sm = fp._tip_radius_of_curvature(r, 1.0, "measured")
    assert np.all(s12 >= s2) and np.all(s2 >= sm)
    # the factor eq2/measured is 4r⁴/(a⁴ + 2r⁴), from 4/3 to 2 (notes)
    assert np.allclose(s2 / sm, 4 * r ** 4 / (1 + 2 * r ** 4))


def test_eq15_matches_printed_form_for_unit_radius():
    # Eq. 15 as printed (a = 1): cos³α_x/(c³ cos³β sin β)·(1 + cos(α_x + β)), tan α_x = (1 + c² + tan²β)/(c² tan β)
    c = 0.8
    for beta in np.linspace(10, 80, 8) * DEG:
        ax = math.atan((1 + c * c + math.tan(beta) ** 2) / (c * c * math.tan(beta)))
        printed = math.cos(ax) ** 3 / (c ** 3 * math.cos(beta) ** 3 * math.sin(beta)) * (1 + math.cos(ax + beta))
        assert float(fp.y_dip(beta, c, 1.0)) == pytest.approx(printed, rel=1e-12)


# --------------------------------------------------------------------------- eqs. 5 and 6
@pytest.mark.parametrize("phi_deg,c,a", [(72, 1.0, 1.0), (75, 1.118, 1.118), (80, 0.9, 1.0), (85, 0.7, 1.0)])
def test_eq6_roots_solve_eq5_and_put_the_tip_on_the_sticking_line(phi_deg, c, a):
    phi = phi_deg * DEG
    roots = fp.transition_betas(phi, c, a)
    assert roots, "expected real roots for these cases"
    for b in roots:
        assert abs(float(fp.eq5_residual(b, phi, c, a))) < 1e-8 * (a * a + c * c)
        tip_x = a * a / (c * math.cos(phi + b)) * math.cos(phi)
        assert tip_x == pytest.approx(-c * math.cos(b), abs=1e-10)


def test_eq5_inequality_direction_is_reversed():
    """The paper: tip on the CM side when LHS < RHS. Found: when LHS > RHS (β < 90°, cw locus)."""
    phi, c, a = 75 * DEG, 1.0, 1.0
    checked = 0
    for b in np.linspace(2, 88, 200) * DEG:
        if math.cos(phi + b) >= 0:
            continue
        resid = float(fp.eq5_residual(b, phi, c, a))  # LHS − RHS
        if abs(resid) < 1e-6:
            continue
        cm_side = bool(fp.tip_on_cm_side(b, phi, c, a))
        assert cm_side == (resid > 0)
        checked += 1
    assert checked > 50


def test_paper_regimes_match_example_structure():
    # A sticking-lowest start that changes to slipping-lowest with {COR}_{α+ν} (figure 4-3 kind of example)
    alpha, nu, c, a = 60 * DEG, math.atan(0.25), 1.0, 1.0
    t = fp.transition_betas(alpha + nu, c, a)
    # real roots need c⁴tan²φ ≥ 4a²(a² + c²); here tan φ ≈ 3.49 ≥ √8
    assert len(t) == 2
    lo, hi = t
    # between the roots the tip of {COR}_{α+ν} is on the CM side (and {COR}_{α−ν}'s is not): sticking-lowest;
    # outside them it is on the far side: slipping-lowest on {COR}_{α+ν}
    assert fp.paper_regime(0.5 * (lo + hi), alpha, nu, c, a) == "stick"
    assert fp.paper_regime(hi + 2 * DEG, alpha, nu, c, a) == "slip+"
    assert fp.paper_regime(lo - 2 * DEG, alpha, nu, c, a) == "slip+"


# --------------------------------------------------------------------------- kinematics
def _fence_height(verts, alpha):
    n = np.array([math.sin(alpha), -math.cos(alpha)])
    return float(np.min(verts @ n))


@given(alpha=st.floats(0.3, 2.8), rx=st.floats(-3, 3), ry=st.floats(-4, -0.6), beta=st.floats(0.3, 1.3))
def test_advance_rate_against_finite_rotation(alpha, rx, ry, beta):
    """Rotate a corner wedge clockwise by a small angle about r and measure the fence advance needed."""
    c = 0.8 * np.array([-math.cos(beta), math.sin(beta)])
    r = np.array([rx, ry])
    n = np.array([math.sin(alpha), -math.cos(alpha)])
    h = 1e-6

    def rot(p, t):  # rotate points p by t (ccw) about r
        cs, sn = math.cos(t), math.sin(t)
        return (p - r) @ np.array([[cs, -sn], [sn, cs]]).T + r

    # the fence line, moved by dx along +x, moves by dx·sin α along n (central difference: O(h²))
    dx_num = (float(rot(c[None], -h)[0] @ n) - float(rot(c[None], h)[0] @ n)) / (2 * h * math.sin(alpha))
    assert float(fa.advance_rate(c, r, alpha)) == pytest.approx(dx_num, rel=1e-4, abs=1e-6)


@given(alpha=st.floats(0.2, 2.9), y=st.floats(-5, 5), beta=st.floats(0.1, 1.5))
def test_advance_rate_equals_eq4_on_sticking_line(alpha, y, beta):
    c = np.array([-math.cos(beta), math.sin(beta)])
    r = np.array([c[0], y])
    assert float(fa.advance_rate(c, r, alpha)) == pytest.approx(float(fa.advance_rate_eq4(c, r)), rel=1e-9, abs=1e-12)


@given(x=st.floats(-5, 5), y=st.floats(-5, 5), beta=st.floats(0.1, 1.5))
def test_advance_rate_equals_eq4_for_perpendicular_fence(x, y, beta):
    c = np.array([-math.cos(beta), math.sin(beta)])
    r = np.array([x, y])
    assert float(fa.advance_rate(c, r, math.pi / 2)) == pytest.approx(float(fa.advance_rate_eq4(c, r)), abs=1e-12)


def test_advance_rate_differs_from_eq4_for_slipping_cor_on_slanted_fence():
    c = np.array([-0.5, 0.6])
    r = np.array([0.4, -1.5])  # right of the sticking line: slipping
    alpha = 60 * DEG
    assert abs(float(fa.advance_rate(c, r, alpha)) - float(fa.advance_rate_eq4(c, r))) > 0.1


def test_translation_betas_agree_with_voting_theorem():
    """Independent: Mason's voting theorem in primitives.fence.geometry (sense 0 ⇔ translation possible)."""
    from primitives.fence.geometry import voting_sense

    for alpha in np.array([30, 45, 60, 90, 110, 135]) * DEG:
        for mu in [(0.0, 0.0), (0.0, 0.3), (0.1, 0.5), (0.0, 2.0)]:
            nu = (math.atan(mu[0]), math.atan(mu[1]))
            iv = fa.translation_betas(alpha, nu)
            for beta in np.linspace(-1.5, 1.5, 301):
                psi = math.pi / 2 - alpha - beta
                vote = int(voting_sense(psi, alpha, mu))
                ours = any(t0 - 1e-12 <= beta <= t1 + 1e-12 for t0, t1 in iv)
                if ours:
                    assert vote == 0, (alpha, mu, beta)
                elif vote == 0:
                    # the voting theorem also lets a translation happen with the force inside the cone
                    # only when β = 0 (sticking translation), which ours lists as a point
                    assert abs(beta) < 1e-9 or any(abs(beta - t) < 0.011 for iv_ in iv for t in iv_), (alpha, mu, beta)


# --------------------------------------------------------------------------- input errors
@pytest.mark.parametrize("kwargs,field", [
    (dict(fence_angle=0.0), "fence_angle"), (dict(fence_angle=math.pi), "fence_angle"),
    (dict(fence_angle=float("nan")), "fence_angle"), (dict(fence_angle=-1.0), "fence_angle"),
    (dict(mu_c=-0.1), "mu_c"), (dict(mu_c=float("nan")), "mu_c"), (dict(mu_c=(0.3, 0.1)), "mu_c"),
    (dict(orientation=float("nan")), "orientation"), (dict(support="sphere"), "support"),
    (dict(part=[(0, 0), (1, 1), (1, 0), (0, 1)]), "part"), (dict(part=[(0, 0), (1, 1), (2, 2)]), "part"),
    (dict(part=[(0, 0), (1, 0)]), "part"), (dict(cm=(5.0, 5.0)), "cm"), (dict(cm=(float("nan"), 0)), "cm"),
    (dict(mu_c=0.2, mu_min=0.5), "mu_min"), (dict(mu_c=0.2, mu_min=-0.1), "mu_min"), (dict(rtol=0.0), "rtol"),
    (dict(contact_vertex=7), "contact_vertex"), (dict(contact_vertex=1.5), "contact_vertex"),
    (dict(contact_vertex=True), "contact_vertex"), (dict(contact_vertex=0), "contact_vertex"),  # not touching
    (dict(cell=0.0), "cell"), (dict(cell=-0.1), "cell"), (dict(cell=float("nan")), "cell"),
])
def test_bad_input_names_the_argument(kwargs, field):
    args = dict(part=RECT, orientation=0.3, fence_angle=math.pi / 2, mu_c=0.2)
    args.update(kwargs)
    with pytest.raises(InputError) as ei:
        fa.fence_alignment(**args)
    assert ei.value.field.split(".")[0].split("[")[0] == field


@pytest.mark.parametrize("phi_deg,c,a", [(75, 1.0, 1.0), (80, 0.9, 1.0), (72, 1.118, 1.118), (84, 0.6, 1.0)])
def test_eq6_against_numerical_tip_crossing(phi_deg, c, a):
    """Eq. 6 against the β where the tip of the exact {COR}_φ (cor_locus(...).tip) crosses the sticking line."""
    from scipy.optimize import brentq

    from primitives.geometry import Disk
    from primitives.mechanics.locus.factory import cor_locus

    phi = phi_deg * DEG
    f = np.array([math.sin(phi), -math.cos(phi)])  # the force of {COR}_φ, at angle φ − π/2

    def gap(b):
        cc = c * np.array([-math.cos(b), math.sin(b)])
        return float(cor_locus(cc, f, Disk(a)).tip[0] - cc[0])

    grid = np.linspace(max(1e-3, math.pi / 2 - phi + 1e-3), math.pi / 2 - 1e-3, 120)
    g = np.array([gap(b) for b in grid])
    found = [brentq(gap, grid[i], grid[i + 1], xtol=1e-13) for i in range(len(grid) - 1) if g[i] * g[i + 1] < 0]
    expected = [t for t in fp.transition_betas(phi, c, a) if grid[0] < t < grid[-1]]
    assert len(found) == len(expected) and len(found) > 0
    for t_num, t_eq6 in zip(sorted(found), sorted(expected)):
        assert t_num == pytest.approx(t_eq6, abs=1e-8)
    # and the side rule: between the two roots the exact tip is on the CM side (gap > 0 for β < 90°)
    if len(found) == 2:
        assert gap(0.5 * sum(found)) > 0


# --------------------------------------------------------------------------- exact bounds (need the COR sketch)
TRIANGLE = [(0.0, 0.0), (2.0, 0.0), (0.6, 1.3)]
HEPTAGON = [(math.cos(t) * (1.0 + 0.25 * math.sin(3 * t)), math.sin(t) * (1.0 + 0.25 * math.sin(3 * t)))
            for t in [2 * math.pi * k / 7 for k in range(7)]]
SQUARE = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
THIN = [(-1.5, -0.5), (1.5, -0.5), (1.5, 0.5), (-1.5, 0.5)]
RECT_THETA = -math.atan(1 / 3)  # the notes' example: β from 45° to 56.6° on a 60° fence

PARTS = {"rect": RECT, "square": SQUARE, "thin": THIN, "triangle": TRIANGLE, "heptagon": HEPTAGON}
GRID = [(p, th, al, (0.3, 0.3)) for p, th, als in [
    ("rect", RECT_THETA, (60, 90, 115)), ("rect", 0.9, (90,)), ("square", 0.3, (60, 115)), ("thin", 2.0, (60, 90)),
    ("triangle", 0.5, (115,)), ("triangle", 2.4, (60, 90)), ("heptagon", 0.4, (60, 90, 115)), ("heptagon", 1.3, (60,))]
    for al in als]


def _raw(r, name="exact_max"):
    """The quadrature value before padding by the stated error."""
    b = r.bounds[name]
    return b.value - b.error if name.endswith("max") else b.value + b.error


def test_notes_example_geometry():
    r = fa.fence_alignment(RECT, RECT_THETA, 60 * DEG, 0.25)
    assert r.rotation_sense == "cw" and not r.mirrored
    assert math.degrees(r.beta_initial) == pytest.approx(45.0, abs=1e-9)
    # The corner (−1, 0.5) lies at 180° − atan(1/2) from the CM; rotated by θ = −atan(1/3) it is at 135°: β = 45°.
    # Its short edge (direction −90° in the part frame) is then at −90° − 18.43°, and turns flush with the
    # fence direction α − 180° = −120° after a clockwise turn of 30° − atan(1/3) = 11.57°: β_final = 56.57°.
    assert math.degrees(r.beta_final) == pytest.approx(45 + 30 - math.degrees(math.atan(1 / 3)), abs=1e-9)


def test_non_monotone_in_mu_and_interval_bound_covers_both():
    """Notes: 2×1 rectangle, 60° fence, β 45°→56.6°: exact max ≈ 0.76·a at μ = 0, ≈ 0.54·a at μ = 0.25."""
    a = math.hypot(1.0, 0.5)
    r0 = fa.fence_alignment(RECT, RECT_THETA, 60 * DEG, (0.0, 0.0))
    r25 = fa.fence_alignment(RECT, RECT_THETA, 60 * DEG, (0.25, 0.25))
    rint = fa.fence_alignment(RECT, RECT_THETA, 60 * DEG, (0.0, 0.25))
    assert r0.exact_max / a == pytest.approx(0.76, abs=0.01)
    assert r25.exact_max / a == pytest.approx(0.54, abs=0.01)
    assert r0.exact_max > r25.exact_max * 1.3  # not monotone: more friction, shorter push
    # the same integral when the μ = 0 sketch is the extremal one: equal up to rounding
    assert rint.exact_max >= max(r0.exact_max, r25.exact_max) * (1 - 1e-12)
    # (the ends' sketches are evaluated separately, so equal integrals may differ by their stated errors)
    assert rint.exact_min <= min(r0.exact_min, r25.exact_min) * (1 + 1e-9)
    # a bound evaluated at μ_max alone would be unsound for the interval
    assert r25.exact_max < rint.exact_max


@pytest.mark.slow
@pytest.mark.parametrize("part,theta,alpha_deg,mu", [
    (HEPTAGON, 0.4, 115, (0.1, 0.3)),     # the interval sketch's own search misses here (the ends catch it)
    (RECT, RECT_THETA, 60, (0.0, 0.25)),
])
@pytest.mark.slow
def test_interval_bounds_cover_every_known_friction_inside(part, theta, alpha_deg, mu):
    """The sketch of a friction interval is the union of the known-friction sketches over it, so the interval's
    maximum can be below no known-friction estimate inside it (the reported bound minus its padding), and
    its minimum above none: for the disk and for the footprint support, at the ends and inside."""
    alpha = alpha_deg * DEG
    I = fa.fence_alignment(part, theta, alpha, mu, support="footprint", workers=2)
    for m in np.linspace(mu[0], mu[1], 5):
        K = fa.fence_alignment(part, theta, alpha, (float(m), float(m)), support="footprint", workers=2)
        for key, lower in (("exact_max", False), ("footprint_max", False), ("exact_min", True),
                           ("footprint_min", True)):
            bi, bk = I.bounds.get(key), K.bounds.get(key)
            if bi is None or bk is None:   # footprint_min is an attribute only
                vi, vk, ek = getattr(I, key), getattr(K, key), 0.0
            else:
                vi, vk, ek = bi.value, bk.value, bk.error
            slack = 2 * ek + 1e-9 * abs(vk)
            if lower:
                assert vi <= vk + slack, (key, m, vi, vk, ek)
            else:
                assert vi >= vk - slack, (key, m, vi, vk, ek)


def _footprint_sketch_available() -> bool:
    try:
        from primitives.mechanics.sketch.factory import cor_sketch

        cor_sketch((-0.5, 0.4), 1.2, 0.2, np.array(SQUARE) * 2)
        return True
    except Exception:
        return False


@pytest.mark.slow
def test_ordering_with_footprint():
    """(5) ≤ (4) ≤ (3): the footprint is inside the circumscribed disk."""
    if not _footprint_sketch_available():
        pytest.skip("the COR sketch does not take polygon supports yet")
    for p, th, al, mu in [("rect", RECT_THETA, 60, (0.0, 0.25)), ("triangle", 0.5, 90, (0.0, 0.3))]:
        r = fa.fence_alignment(PARTS[p], th, al * DEG, mu, support="footprint")
        assert r.guaranteed
        assert r.exact_min <= r.footprint_min + 1e-12
        assert r.footprint_min <= r.footprint_max
        assert r.footprint_max <= r.exact_max
        assert "capped" not in r.bounds["footprint_max"].note, r.bounds["footprint_max"].note
        assert r.max_push_distance == r.footprint_max


LBRACKET = [(0, 0), (3, 0), (3, 0.8), (0.8, 0.8), (0.8, 2), (0, 2)]


@pytest.mark.heavy_reference   # no-kernel tier: the Python tableau at length; its paths are covered there by test_footprint_sketch's node tests
def test_footprint_nodes_the_tracker_finds_empty_take_the_disk_bound():
    """Known friction 0, the L-bracket's vertex 3 on a 60° fence (a step of the shipped L-bracket plan): next
    to the translation at β = -30° the tracker finds no footprint COR at some nodes where the disk sketch has
    slipping ones. Those nodes take the disk's bound (the footprint lies inside the disk), so the footprint
    bound stays finite and guaranteed (it was reported infinite, "sense:none"), between the exact minimum and
    the disk maximum, and still tighter than the disk."""
    if not _footprint_sketch_available():
        pytest.skip("the COR sketch does not take polygon supports yet")
    P = np.array(LBRACKET, dtype=float)
    cm = (1.1857142857142857, 0.6857142857142857)       # the area centroid
    r = fa.fence_alignment(P, 0.313184, 60 * DEG, 0.0, mu_min=0.0, cm=cm, contact_vertex=3, support="footprint")
    assert r.guaranteed and math.isfinite(r.exact_max)
    fpm = r.bounds["footprint_max"]
    assert fpm.guaranteed and math.isfinite(fpm.value), fpm.note
    assert r.exact_min <= r.footprint_min <= r.footprint_max <= r.exact_max
    assert r.footprint_max < 0.9 * r.exact_max          # the tracked nodes still count
# no-kernel tier: the disk case only (the cells' logic); the footprint case is the Python tableau at length
@pytest.mark.parametrize("support", ["disk", pytest.param("footprint", marks=pytest.mark.heavy_reference)])
def test_cells_are_reused_by_another_start_and_agree_with_one_integral(support, monkeypatch):
    """``cell``: the integrals split on a grid fixed by the vertex phase; a second start in the same
    phase integrates only its head cell, and both agree with the single integral within their errors."""
    if support == "footprint" and not _footprint_sketch_available():
        pytest.skip("the COR sketch does not take polygon supports yet")
    inner = "_exact_footprint_compute" if support == "footprint" else "_exact_disk"
    fa._exact_disk.cache_clear()
    fa._FOOTPRINT_CACHE.cache_clear()
    calls = []
    original = getattr(fa, inner)
    if support == "footprint":
        monkeypatch.setattr(fa, inner, lambda *a, **k: calls.append(a[2:4]) or original(*a, **k))
    name = "footprint_max" if support == "footprint" else "exact_max"
    al, cell = 60 * DEG, 8 * DEG
    for th in (108.45, 109.75):
        one = fa.fence_alignment(RECT, th * DEG, al, 0.25, support=support)
        before = fa._exact_disk.cache_info().misses if support == "disk" else len(calls)
        split = fa.fence_alignment(RECT, th * DEG, al, 0.25, support=support, cell=cell)
        after = fa._exact_disk.cache_info().misses if support == "disk" else len(calls)
        assert split.guaranteed and one.guaranteed
        assert split.beta_final == pytest.approx(one.beta_final, abs=1e-12)
        n_cells = math.ceil(abs(split.beta_final - split.beta_initial) / cell)
        assert after - before == (n_cells if th == 108.45 else 1)   # the second start: its head cell only
        for key in (name, "exact_min"):
            b1, b2 = one.bounds[key], split.bounds[key]
            assert abs(b1.value - b2.value) <= b1.error + b2.error + 1e-12, (key, b1, b2)


def test_a_change_of_part_between_the_last_node_and_the_end_is_integrated():
    """The slowest COR moves to the sticking locus 0.17° before alignment, between the last node of the
    range's single G7-K15 piece and its end: the ends are evaluated, the kink found, and the padded
    minimum lies below a fine reference quadrature of the same integrand (it was 1.3e-6 above it)."""
    from primitives.geometry import Disk
    r = fa.fence_alignment(RECT, 108.45 * DEG, 60 * DEG, 0.25)
    assert not r.mirrored
    f = fa._Integrand(math.hypot(*r.contact), 60 * DEG, r.mu, lambda b: Disk(r.radius), disk_radius=r.radius)
    ends = f.many([r.beta_final - 1e-3, r.beta_final])
    assert [f.modes[b][1] for b in (r.beta_final - 1e-3, r.beta_final)] == ["stick|int"] * 2
    assert ends[0][1] > 0
    ref, err = quad(lambda b: f.many([b])[0][1], r.beta_initial, r.beta_final, epsabs=1e-13, epsrel=1e-12,
                    limit=200, points=[r.beta_final - 3e-3])
    assert r.exact_min <= ref - err, (r.exact_min, ref)
    assert ref - r.exact_min < 1e-6


@pytest.mark.parametrize("case", GRID, ids=lambda c: f"{c[0]}-{c[1]:.2f}-{c[2]}")
def test_grid_ordering_and_paper_errors(case):
    """On a grid of parts, orientations and fences (known μ = 0.3): min ≤ max, provenance, and the signed
    error of the paper's numbers (eqs. 8 + 10, and eqs. 11-15) against the exact maximum."""
    p, th, al, mu = case
    r = fa.fence_alignment(PARTS[p], th, al * DEG, mu)
    assert r.rotation_sense in ("cw", "ccw")
    assert 0 < r.exact_min <= _raw(r, "exact_min") <= _raw(r) <= r.exact_max
    assert r.guaranteed and math.isfinite(r.exact_max)
    assert r.bounds["exact_max"].guarantee.value == "exact-numeric" and r.bounds["exact_max"].guaranteed
    assert not r.bounds["paper_approx"].guaranteed and not r.bounds["paper_bound"].guaranteed
    pa = (r.paper_approx - _raw(r)) / _raw(r)
    pb = (r.paper_bound - _raw(r)) / _raw(r)
    # eqs. 11-15 only ever add to eqs. 8 + 10
    assert pb >= pa - 1e-12
    # recorded pattern (module docstring): the tip line never over-reports the exact maximum ...
    assert -0.40 < pa < 0.0
    # ... the corrected form is within a few % above it at most, so it is not a bound either
    assert pb < 0.03
    if al == 90:
        assert pa > -0.01  # perpendicular fence: eq. 4 is exact, only the tip line is approximate
    if (p, th, al) in (("rect", RECT_THETA, 115), ("heptagon", 0.4, 60)):
        assert pa < -0.1 and pb < -0.1  # far off: slanted fences with slipping CORs


# --------------------------------------------------------------------------- independent: the quasi-static simulator
def _random_world(rng, poly_verts, k):
    """k support points inside the polygon (own frame, CM at origin) with loads whose centroid is the CM."""
    import shapely
    from shapely.geometry import Polygon

    poly = Polygon(poly_verts)
    minx, miny, maxx, maxy = poly.bounds
    pts = []
    while len(pts) < k:
        p = rng.uniform([minx, miny], [maxx, maxy])
        if poly.contains(shapely.Point(*p)):
            pts.append(p)
    pts = np.array(pts)
    loads = rng.exponential(1.0, k) ** 2  # uneven loads
    m = loads @ pts
    if np.hypot(*m) > 1e-12:
        # add a balancing point on the ray from the CM opposite to the load moment, inside the part
        d = -m / np.hypot(*m)
        far = shapely.LineString([(0, 0), tuple(10 * d * max(maxx - minx, maxy - miny))]).intersection(poly.exterior)
        R = 0.97 * min(np.hypot(*np.asarray(g.coords[0])) for g in getattr(far, "geoms", [far]))
        pts = np.vstack([pts, R * d])
        loads = np.append(loads, np.hypot(*m) / R)
    assert np.allclose(loads @ pts, 0, atol=1e-12)
    return pts, loads


def _simulate_push(W0, P, c0, alpha, mu, rotation, sense, n_panels=8):
    """Fence advance needed to turn by ``rotation`` (radians, in ``sense``) for N concrete worlds.

    The simulator (maximum dissipation, Coulomb contact; shares no mechanics with primitives) gives the
    angular velocity ω per unit fence advance; x = ∫ dφ/|ω| over the rotation, composite Gauss-Legendre.
    """
    from simulator.quasistatic import Mode, solve_motion

    N = W0.shape[0]
    xg, wg = np.polynomial.legendre.leggauss(8)
    edges = np.linspace(0.0, rotation, n_panels + 1)
    n = np.array([math.sin(alpha), -math.cos(alpha)])
    s = -1.0 if sense == "cw" else 1.0
    total = np.zeros(N)
    for e0, e1 in zip(edges[:-1], edges[1:]):
        for xi, wi in zip(xg, wg):
            phi = 0.5 * (e0 + e1) + 0.5 * (e1 - e0) * xi
            t = s * phi
            R = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
            m = solve_motion(W0 @ R.T, P, np.tile(R @ c0, (N, 1)), np.tile(n, (N, 1)), np.tile([1.0, 0.0], (N, 1)),
                             mu)
            assert np.all(m.converged) and not np.any(m.mode == Mode.SEPARATE)
            om = m.twist[:, 2] * s
            assert np.all(om > 0), "the simulated part turns the other way"
            total += 0.5 * (e1 - e0) * wi / om
    return total


@pytest.mark.parametrize("p,th,al,mu", [("rect", RECT_THETA, 60, (0.0, 0.25)), ("triangle", 0.5, 90, (0.0, 0.4)),
                                        ("heptagon", 0.4, 115, (0.1, 0.3)), ("thin", 2.0, 75, (0.0, 0.5))])
def test_simulated_pushes_lie_within_the_bounds(p, th, al, mu):
    from primitives.fence.geometry import fence_geometry

    rng = np.random.default_rng(7)
    r = fa.fence_alignment(PARTS[p], th, al * DEG, mu)
    assert r.guaranteed
    g = fence_geometry(PARTS[p])
    ct, st_ = math.cos(th), math.sin(th)
    Rt = np.array([[ct, -st_], [st_, ct]])
    worlds = [_random_world(rng, g.vertices, int(k)) for k in rng.integers(2, 6, 16)]
    kmax = max(len(w[1]) for w in worlds)
    W = np.zeros((len(worlds), kmax, 2))
    P = np.zeros((len(worlds), kmax))
    for i, (pts, loads) in enumerate(worlds):
        W[i, :len(loads)] = pts @ Rt.T
        P[i, :len(loads)] = loads
    mus = rng.uniform(mu[0], mu[1], len(worlds))
    mus[:2] = mu  # the interval's ends
    c0 = np.array(r.contact)
    x = _simulate_push(W, P, c0, al * DEG, mus, r.beta_final - r.beta_initial, r.rotation_sense)
    assert np.all(x <= r.exact_max), (x.max(), r.exact_max)
    assert np.all(x >= r.exact_min), (x.min(), r.exact_min)
    # Worlds on the circumscribed disk (allowed by the disk-support bound): two antipodal rim points, the
    # extreme supports of the locus outside the disk (notes), plus a small load at the CM.
    a, n2 = r.radius, 96
    t = rng.uniform(0, 2 * math.pi, n2)
    u = np.column_stack([np.cos(t), np.sin(t)])
    q = rng.uniform(0, 0.2, n2) ** 2
    W2 = np.stack([a * u, -a * u, np.zeros_like(u)], axis=1)
    P2 = np.column_stack([(1 - q) / 2, (1 - q) / 2, q])
    mus2 = rng.uniform(mu[0], mu[1], n2)
    mus2[:2] = mu
    x2 = _simulate_push(W2, P2, c0, al * DEG, mus2, r.beta_final - r.beta_initial, r.rotation_sense)
    assert np.all(x2 <= r.exact_max), (x2.max(), r.exact_max)
    assert np.all(x2 >= r.exact_min), (x2.min(), r.exact_min)
    # these come close to the exact maximum (measured 0.95-0.999 of the unpadded value): it is not loose
    assert x2.max() >= 0.9 * _raw(r), (x2.max(), _raw(r))


# --------------------------------------------------------------------------- brute force over sampled sketch CORs
def _sample_sketch(sk, rng, n=4000):
    """Possible CORs of a sketch: points on the sticking segment plus random points kept by ``contains``."""
    pts = []
    if sk.stick is not None:
        y0, y1 = sk.stick
        y0, y1 = max(y0, -50.0), min(y1, 50.0)
        ys = np.concatenate([[y0, y1], rng.uniform(y0, y1, 50)])
        pts.append(np.column_stack([np.full(len(ys), sk.sticking_line_x), ys]))
    for geom in (sk.slip_up, sk.slip_down):
        if geom is None or geom.is_empty:
            continue
        x0, y0, x1, y1 = geom.bounds
        cand = rng.uniform([x0, y0], [x1, y1], (n, 2))
        keep = np.asarray(sk.contains(cand), dtype=bool)
        pts.append(cand[keep])
        # boundary vertices of the drawn region, pulled slightly inside and re-checked
        ring = np.vstack([np.asarray(g.exterior.coords) for g in getattr(geom, "geoms", [geom])
                          if g.geom_type == "Polygon"])
        cen = np.array(geom.representative_point().coords[0])
        ring = cen + 0.999 * (ring - cen)
        pts.append(ring[np.asarray(sk.contains(ring), dtype=bool)])
    return np.vstack(pts) if pts else np.zeros((0, 2))


@pytest.mark.parametrize("p,th,al,mu", [("rect", RECT_THETA, 60, (0.0, 0.25)), ("heptagon", 0.4, 115, (0.1, 0.3)),
                                        ("triangle", 2.4, 90, (0.0, 0.25)),
                                        # witness: here the interval sketch's own extreme misses the ν = ν_min
                                        # end of the slipping sweep by up to 40 % near β = 14°-18°
                                        ("heptagon", 2.0, 75, (0.1, 0.4))])
def test_brute_force_sampled_cors_never_beat_exact_max(p, th, al, mu):
    from primitives.geometry import Disk
    from primitives.mechanics.sketch.factory import cor_sketch

    r = fa.fence_alignment(PARTS[p], th, al * DEG, mu)
    assert r.guaranteed
    rng = np.random.default_rng(3)
    betas = np.linspace(r.beta_initial, r.beta_final, 25)
    alpha = r.alpha_canonical
    prof = fa.rate_profile(r, betas)
    slow, rand, fast = [], [], []
    for b, rmax, rmin in zip(betas, prof["max"], prof["min"]):
        c = r.contact_norm * np.array([-math.cos(b), math.sin(b)])
        sk = cor_sketch(c, alpha, r.mu, Disk(r.radius))
        cors = _sample_sketch(sk, rng, 2500)
        assert len(cors) > 0
        rates = fa.advance_rate(c, cors, alpha)
        # pointwise: no sampled COR is slower (larger dx/dβ) than the exact maximum, or faster than the minimum
        assert rates.max() <= rmax * (1 + 1e-9) + 1e-12
        assert rates.min() >= rmin * (1 - 1e-9) - 1e-12
        slow.append(rates.max())
        fast.append(rates.min())
        rand.append(rates[rng.integers(len(rates))])
    def trap(y, step=1):
        y, b = np.asarray(y)[::step], betas[::step]
        return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(b)))

    # integrated with the same rule, no sampled selection beats the exact extremes
    assert trap(slow) <= trap(prof["max"]) * (1 + 1e-9)
    assert trap(rand) <= trap(prof["max"])
    assert trap(fast) >= trap(prof["min"]) * (1 - 1e-9)
    # the slowest sampled rule approaches the exact maximum (sampling only loses a little)
    assert trap(slow) >= 0.97 * trap(prof["max"])
    # independent check of the adaptive quadrature: the trapezoid rule with a Richardson error estimate
    t1, t2 = trap(prof["max"]), trap(prof["max"], 2)
    assert abs(t1 - _raw(r)) <= 2 * abs(t1 - t2) / 3 + 1e-6 * abs(t1), (t1, t2, _raw(r))


@pytest.mark.parametrize("p,th,al,mu", [("rect", RECT_THETA, 60, (0.0, 0.25)), ("triangle", 0.5, 115, (0.1, 0.3))])
def test_mirror_image_turns_the_other_way_with_the_same_distances(p, th, al, mu):
    """Reflecting the world in the line of motion (y → −y) maps α → π − α, θ → −θ and cw → ccw."""
    part = np.array(PARTS[p])
    r = fa.fence_alignment(part, th, al * DEG, mu)
    m = fa.fence_alignment(part * [1.0, -1.0], -th, math.pi - al * DEG, mu)
    assert {r.rotation_sense, m.rotation_sense} == {"cw", "ccw"}
    assert m.mirrored != r.mirrored
    assert m.contact == pytest.approx((r.contact[0], -r.contact[1]), abs=1e-12)
    assert m.beta_final - m.beta_initial == pytest.approx(r.beta_final - r.beta_initial, abs=1e-12)
    for name in ("exact_max", "exact_min", "paper_approx", "paper_bound"):
        assert getattr(m, name) == pytest.approx(getattr(r, name), rel=1e-9)


def test_frictionless_push_through_the_cm_is_unbounded():
    """A frictionless fence whose normal through the contact passes through the CM may only translate the
    part (Mason): no finite alignment distance, not guaranteed, both neighbouring edges possible."""
    from scipy.optimize import brentq

    from primitives.fence.geometry import beta as fbeta

    alpha = 60 * DEG
    # the normal (sin α, −cos α) through c passes through the CM iff ψ = π/2 − α − β = 0, i.e. β = 30°
    th = brentq(lambda t: float(fbeta(RECT, t, alpha)) - (math.pi / 2 - alpha), -0.3, 0.3, xtol=1e-15)
    r = fa.fence_alignment(RECT, th, alpha, 0.0)
    assert not r.guaranteed
    assert r.exact_max == math.inf and r.max_push_distance == math.inf
    assert r.aligned_edge == -1 and len(r.candidate_edges) == 2
    assert r.bounds["max_push_distance"].guaranteed is False
    # with friction in [0, 0.2] a translation stays possible (at μ = 0)
    r2 = fa.fence_alignment(RECT, th + 0.05, alpha, 0.2)
    assert not r2.guaranteed and r2.exact_max == math.inf
    # but a known μ > 0 makes the voting theorem decide a sense: finite again
    r3 = fa.fence_alignment(RECT, th, alpha, (0.35, 0.35))
    assert r3.guaranteed and math.isfinite(r3.exact_max)


def test_already_flush_needs_no_push_and_result_serialises():
    import json

    r = fa.fence_alignment(RECT, 0.0, math.pi / 2, 0.3)  # the left edge of the 2×1 rectangle is flush already
    assert r.guaranteed and r.exact_max == 0.0 and r.exact_min == 0.0 and r.max_push_distance == 0.0
    assert r.aligned_edge in r.candidate_edges
    r2 = fa.fence_alignment(RECT, 0.3, math.pi / 2, (0.3, 0.3))
    d = json.loads(json.dumps(r2.to_dict()))
    assert d["exact_max"] == pytest.approx(r2.exact_max) and d["bounds"]["exact_max"]["guarantee"] == "exact-numeric"
    assert r2.bounds["max_push_distance"] == r2.bounds["exact_max"]


def test_figure_is_written(tmp_path):
    from planner.plots.fence import plot_fence_alignment

    r = fa.fence_alignment(RECT, RECT_THETA, 60 * DEG, (0.25, 0.25))
    out = plot_fence_alignment(r, RECT, tmp_path / "fence.png", n=7)
    data = (tmp_path / "fence.png").read_bytes()
    assert out.endswith("fence.png") and data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000
    assert not list(tmp_path.glob(".tmp-*"))  # the atomic write left no temporary file


@pytest.mark.parametrize("form", ["eq12", "eq2", "measured"])
@pytest.mark.parametrize("alpha_deg,nu,beta0,beta1,c,a", [
    (60, math.atan(0.25), 40, 85, 1.0, 1.0),      # sticking-lowest between eq. 6 roots, slipping outside
    (70, math.atan(0.25), 45, 80, 1.0, 1.0),      # figure 4-1
    (90, 0.0, 20, 70, 0.8, 1.118),
])
def test_paper_distance_matches_scipy_quadrature_of_its_rate(form, alpha_deg, nu, beta0, beta1, c, a):
    """paper_distance sums closed forms (eqs. 8, 10, 13) and its own G7-K15 of eq. 15 / eq. 11;
    scipy's QUADPACK over the rate of eq. 4 (paper_rate) on the same pieces must agree."""
    alpha = alpha_deg * DEG
    for corrected in (False, True):
        d, pieces = fp.paper_distance(beta0 * DEG, beta1 * DEG, alpha, nu, c, a, corrected=corrected, form=form)
        assert len(pieces) >= 1
        ref = sum(quad(lambda b: float(fp.paper_rate(b, alpha, nu, c, a, corrected, form)[0]), b0, b1,
                       epsabs=1e-13, epsrel=1e-11, limit=200)[0] for b0, b1, _ in pieces)
        assert d == pytest.approx(ref, rel=1e-9, abs=1e-12)
