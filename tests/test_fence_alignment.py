"""Tests for primitives.fence_alignment (paper section 4: aligning a part with a fence)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, strategies as st
from scipy.integrate import quad

from primitives.errors import InputError
import importlib

fa = importlib.import_module("primitives.fence_alignment")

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
    num = quad(lambda b: float(fa.y_sliplow(b, phi, c, a)), b0, b1, epsabs=1e-13, epsrel=1e-12)[0]
    closed = float(fa.x_sliplow(b1, phi, c, a) - fa.x_sliplow(b0, phi, c, a))
    assert closed == pytest.approx(num, rel=1e-10)


@pytest.mark.parametrize("c,a,b0,b1", [(1.0, 1.0, 45, 80), (0.5, 1.0, 10, 170), (1.118, 1.118, 60, 100)])
def test_eq10_is_integral_of_eq9(c, a, b0, b1):
    b0, b1 = b0 * DEG, b1 * DEG
    num = quad(lambda b: float(fa.y_sticklow(b, c, a)), b0, b1, epsabs=1e-13, epsrel=1e-12)[0]
    closed = float(fa.x_sticklow(b1, c, a) - fa.x_sticklow(b0, c, a))
    assert closed == pytest.approx(num, rel=1e-10)


@pytest.mark.parametrize("phi_deg,c,a,b0,b1", [(60, 1.0, 1.0, 45, 80), (100, 0.5, 1.0, 10, 60)])
def test_eq13_is_integral_of_eq11_correction_with_eq12(phi_deg, c, a, b0, b1):
    phi = phi_deg * DEG
    b0, b1 = b0 * DEG, b1 * DEG
    corr = lambda b: float(fa.y_bound_slip(b, phi, c, a, "eq12") - fa.y_sliplow(b, phi, c, a))
    num = quad(corr, b0, b1, epsabs=1e-14, epsrel=1e-12)[0]
    closed = float(fa.x_adnl(b1, phi, c, a) - fa.x_adnl(b0, phi, c, a))
    assert closed == pytest.approx(num, rel=1e-9)


def test_eq7_and_eq9_are_distances_to_tip_points():
    # Independent geometry: the tip of {COR}_φ is −r_tip·φ̂ with r_tip = a²/|φ̂·c| (eq. 1);
    # the tip line is {r : r·ĉ = −a²/|c|}; the line of motion is y = c_y.
    a, cn, beta, phi = 1.1, 0.9, 50 * DEG, 70 * DEG
    c = cn * np.array([-math.cos(beta), math.sin(beta)])
    ph = np.array([math.cos(phi), math.sin(phi)])
    tip = -(a * a / abs(ph @ c)) * ph
    assert c[1] - tip[1] == pytest.approx(float(fa.y_sliplow(beta, phi, cn, a)), rel=1e-12)
    # tip ∩ sticking line: x = c_x and r·ĉ = −a²/|c|
    ch = c / cn
    y = (-a * a / cn - c[0] * ch[0]) / ch[1]
    assert c[1] - y == pytest.approx(float(fa.y_sticklow(beta, cn, a)), rel=1e-12)
    assert tip @ ch == pytest.approx(-a * a / cn, rel=1e-12)


def test_curvature_forms_order():
    # eq. 12 (a⁴/r³) ≥ eq. 2 as printed ≥ measured a⁴/(2r³) for r ≥ a: eq. 12 makes eq. 11 largest
    r = np.linspace(1.0, 5.0, 41)
    s12 = fa._tip_radius_of_curvature(r, 1.0, "eq12")
    s2 = fa._tip_radius_of_curvature(r, 1.0, "eq2")
    sm = fa._tip_radius_of_curvature(r, 1.0, "measured")
    assert np.all(s12 >= s2) and np.all(s2 >= sm)
    # the factor eq2/measured is 4r⁴/(a⁴ + 2r⁴), from 4/3 to 2 (notes)
    assert np.allclose(s2 / sm, 4 * r ** 4 / (1 + 2 * r ** 4))


def test_eq15_matches_printed_form_for_unit_radius():
    # Eq. 15 as printed (a = 1): cos³α_x/(c³ cos³β sin β)·(1 + cos(α_x + β)), tan α_x = (1 + c² + tan²β)/(c² tan β)
    c = 0.8
    for beta in np.linspace(10, 80, 8) * DEG:
        ax = math.atan((1 + c * c + math.tan(beta) ** 2) / (c * c * math.tan(beta)))
        printed = math.cos(ax) ** 3 / (c ** 3 * math.cos(beta) ** 3 * math.sin(beta)) * (1 + math.cos(ax + beta))
        assert float(fa.y_dip(beta, c, 1.0)) == pytest.approx(printed, rel=1e-12)


# --------------------------------------------------------------------------- eqs. 5 and 6
@pytest.mark.parametrize("phi_deg,c,a", [(72, 1.0, 1.0), (75, 1.118, 1.118), (80, 0.9, 1.0), (85, 0.7, 1.0)])
def test_eq6_roots_solve_eq5_and_put_the_tip_on_the_sticking_line(phi_deg, c, a):
    phi = phi_deg * DEG
    roots = fa.transition_betas(phi, c, a)
    assert roots, "expected real roots for these cases"
    for b in roots:
        assert abs(float(fa.eq5_residual(b, phi, c, a))) < 1e-8 * (a * a + c * c)
        tip_x = a * a / (c * math.cos(phi + b)) * math.cos(phi)
        assert tip_x == pytest.approx(-c * math.cos(b), abs=1e-10)


def test_eq5_inequality_direction_is_reversed():
    """The paper: tip on the CM side when LHS < RHS. Found: when LHS > RHS (β < 90°, cw locus)."""
    phi, c, a = 75 * DEG, 1.0, 1.0
    checked = 0
    for b in np.linspace(2, 88, 200) * DEG:
        if math.cos(phi + b) >= 0:
            continue
        resid = float(fa.eq5_residual(b, phi, c, a))  # LHS − RHS
        if abs(resid) < 1e-6:
            continue
        cm_side = bool(fa.tip_on_cm_side(b, phi, c, a))
        assert cm_side == (resid > 0)
        checked += 1
    assert checked > 50


def test_paper_regimes_match_example_structure():
    # A sticking-lowest start that changes to slipping-lowest with {COR}_{α+ν} (figure 4-3 kind of example)
    alpha, nu, c, a = 60 * DEG, math.atan(0.25), 1.0, 1.0
    t = fa.transition_betas(alpha + nu, c, a)
    # real roots need c⁴tan²φ ≥ 4a²(a² + c²); here tan φ ≈ 3.49 ≥ √8
    assert len(t) == 2
    lo, hi = t
    # between the roots the tip of {COR}_{α+ν} is on the CM side (and {COR}_{α−ν}'s is not): sticking-lowest;
    # outside them it is on the far side: slipping-lowest on {COR}_{α+ν}
    assert fa.paper_regime(0.5 * (lo + hi), alpha, nu, c, a) == "stick"
    assert fa.paper_regime(hi + 2 * DEG, alpha, nu, c, a) == "slip+"
    assert fa.paper_regime(lo - 2 * DEG, alpha, nu, c, a) == "slip+"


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

    # the fence line, moved by dx along +x, moves by dx·sin α along n
    dx_num = (float(rot(c[None], -h)[0] @ n) - float(c @ n)) / (h * math.sin(alpha))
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
    """Independent: Mason's voting theorem in primitives.fence_geometry (sense 0 ⇔ translation possible)."""
    from primitives.fence_geometry import voting_sense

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
])
def test_bad_input_names_the_argument(kwargs, field):
    args = dict(part=RECT, orientation=0.3, fence_angle=math.pi / 2, mu_c=0.2)
    args.update(kwargs)
    with pytest.raises(InputError) as ei:
        fa.fence_alignment(**args)
    assert ei.value.field.split(".")[0].split("[")[0] == field
