"""Tests of primitives/fence_geometry.py against independent brute force."""
import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st

from primitives.errors import InputError
from primitives.fence.geometry import (
    beta,
    contact_breakpoints,
    contact_index,
    contact_point,
    fence_geometry,
    fence_normal,
    fence_offset,
    fence_tangent,
    flush_edges,
    flush_orientation,
    force_angle_range,
    hull_at,
    part_cm,
    part_radius,
    psi,
    vertices_at,
)


@st.composite
def polygons(draw):
    n = draw(st.integers(3, 10))
    pts = draw(st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=n, max_size=n))
    hull = shapely.MultiPoint(pts).convex_hull
    assume(hull.geom_type == "Polygon" and hull.area > 0.05)
    # make it non-convex sometimes: push one hull vertex towards the centroid
    v = np.asarray(hull.exterior.coords)[:-1]
    if draw(st.booleans()) and len(v) >= 4:
        i = draw(st.integers(0, len(v) - 1))
        c = v.mean(axis=0)
        v = v.copy()
        v[i] = c + 0.4 * (v[i] - c)
        p = shapely.Polygon(v)
        assume(p.is_valid and p.area > 0.05 and p.covers(p.centroid))
    return v


alphas = st.floats(0.1, math.pi - 0.1)
thetas = st.floats(0, 2 * math.pi)


def brute_contact(verts, cm, theta, alpha):
    """First vertex met: the polygon vertex minimising n̂·v (ties: an edge is flush)."""
    v = verts - cm
    c, s = math.cos(theta), math.sin(theta)
    R = np.array([[c, -s], [s, c]])
    pv = v @ R.T
    h = pv @ fence_normal(alpha)
    return pv[int(np.argmin(h))], float(np.min(h)), np.sort(h)


@given(polygons(), thetas, alphas)
def test_contact_matches_brute_force(verts, theta, alpha):
    g = fence_geometry(verts)
    cm = np.array(g.cm)
    cb, hmin, hs = brute_contact(verts, cm, theta, alpha)
    assume(hs[1] - hs[0] > 1e-9)   # away from an edge-flush tie
    c = contact_point(verts, theta, alpha)
    assert np.allclose(c, cb, atol=1e-12)
    assert math.isclose(float(fence_offset(verts, theta, alpha)), -hmin, abs_tol=1e-12)
    # β is the clockwise angle from +x to the line contact -> CM
    b = float(beta(verts, theta, alpha))
    d = -cb / np.linalg.norm(cb)
    assert np.allclose(d, [math.cos(-b), math.sin(-b)], atol=1e-9)
    # ψ = π/2 − α − β (mod 2π) and |ψ| ≤ π/2 (the CM is on the part's side)
    p = float(psi(verts, theta, alpha))
    assert abs(p) <= math.pi / 2 + 1e-12
    assert math.isclose(math.cos(p - (math.pi / 2 - alpha - b)), 1.0, abs_tol=1e-9)


@given(polygons(), thetas, alphas)
def test_one_degree_rotation_changes_beta_by_one_degree(verts, theta, alpha):
    f = flush_edges(verts, theta, alpha)
    d = math.radians(1.0)
    # stay with the same contact vertex (rotate towards whichever flush edge is further away)
    if float(f.cw_rotation) > d + 1e-6:
        f2 = flush_edges(verts, theta - d, alpha)  # clockwise by 1°
        assert int(f2.contact) == int(f.contact)
        assert math.isclose(float(f2.beta - f.beta), d, abs_tol=1e-9)
    if float(f.ccw_rotation) > d + 1e-6:
        f2 = flush_edges(verts, theta + d, alpha)  # counter-clockwise by 1°
        assert int(f2.contact) == int(f.contact)
        assert math.isclose(float(f2.beta - f.beta), -d, abs_tol=1e-9)


@given(polygons(), thetas, alphas)
def test_flush_edges_against_brute_force_rotation(verts, theta, alpha):
    # rotate in small steps about the CM until the support set has two vertices (an edge flush),
    # then compare with the closed-form flush edge, orientation and β_final
    g = fence_geometry(verts)
    f = flush_edges(g, theta, alpha)
    n = fence_normal(alpha)
    for sense, rot, th_f, edge, bfin in ((-1, f.cw_rotation, f.cw_theta, f.cw_edge, f.cw_beta_final),
                                         (+1, f.ccw_rotation, f.ccw_theta, f.ccw_edge, f.ccw_beta_final)):
        rot = float(rot)
        th_end = theta + sense * rot
        H = hull_at(g, th_end)
        h = H @ n
        j = int(edge)
        # the edge's two vertices both touch the fence line at the flush orientation
        assert math.isclose(h[j], h.min(), abs_tol=1e-9) and math.isclose(h[(j + 1) % g.n], h.min(), abs_tol=1e-9)
        # and no smaller rotation in that sense makes any hull edge flush (sample)
        for t in np.linspace(0, rot, 50)[1:-1]:
            hh = np.sort(hull_at(g, theta + sense * t) @ n)
            assert hh[1] - hh[0] > 1e-12
        assert math.isclose(math.cos(float(th_f) - th_end), 1.0, abs_tol=1e-12)
        # β_final with the same contact vertex
        k = int(f.contact)
        cf = H[k]
        assert math.isclose(math.cos(float(bfin) - math.atan2(cf[1], -cf[0])), 1.0, abs_tol=1e-9)
        assert math.isclose(float(flush_orientation(g, j, alpha)), float(th_f) % (2 * math.pi), abs_tol=1e-9) or \
            math.isclose(abs(float(flush_orientation(g, j, alpha)) - float(th_f)), 2 * math.pi, abs_tol=1e-9)


@given(polygons(), alphas)
def test_contact_breakpoints_are_where_the_contact_changes(verts, alpha):
    g = fence_geometry(verts)
    bp = contact_breakpoints(g, alpha)
    assert len(bp) == g.n and np.all(np.diff(bp) > 0)
    eps = 1e-7
    for b in bp:
        assert int(contact_index(g, b - eps, alpha)) != int(contact_index(g, b + eps, alpha))
    mids = 0.5 * (bp + np.roll(bp, -1))
    mids[-1] += math.pi
    k = contact_index(g, mids, alpha)
    assert len(set(k.tolist())) == g.n  # every hull vertex is the contact on exactly one piece


def test_vectorised_shapes_and_fixed_values():
    sq = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    th = np.linspace(0, 1, 7).reshape(7, 1)
    assert vertices_at(sq, th).shape == (7, 1, 4, 2)
    assert contact_point(sq, th, 1.0).shape == (7, 1, 2)
    # α = 90°, θ = 0: the fence (moving +x) is flush with the left side of the square, x = −1
    assert math.isclose(float(fence_offset(sq, 0.0, math.pi / 2)), 1.0)
    assert np.allclose(fence_normal(math.pi / 2), [1.0, 0.0]) and np.allclose(fence_tangent(0.0), [1.0, 0.0])
    assert part_cm(sq).tolist() == [0.0, 0.0]
    assert math.isclose(part_radius(sq), math.sqrt(2))
    assert math.isclose(part_radius([(0, 0), (2, 0), (2, 1), (0, 1)], cm=(0, 0)), math.sqrt(5))
    # non-convex: the notch vertex never touches a fence
    notch = [(0, 0), (2, 0), (2, 2), (1, 1.5), (0, 2)]
    g = fence_geometry(notch)
    assert g.n == 4 and len(g.vertices) == 5


def test_force_angle_range_monotone_in_mu():
    a = math.radians(50)
    g0 = math.pi / 2 - a  # 40°
    assert force_angle_range(a, 0.0) == (0.0, 0.0)
    lo, hi = force_angle_range(a, (0.2, 0.5))
    assert math.isclose(lo, math.atan(0.2)) and math.isclose(hi, math.atan(0.5))
    lo, hi = force_angle_range(a, (0.2, 5.0))   # cone wider than γ0: the push direction sticks
    assert math.isclose(hi, g0)
    lo, hi = force_angle_range(math.radians(130), (0.2, 0.5))  # mirror
    assert math.isclose(lo, -math.atan(0.5)) and math.isclose(hi, -math.atan(0.2))


def test_geometry_input_errors():
    with pytest.raises(InputError) as e:
        fence_geometry([(0, 0), (1, 0)])
    assert e.value.field == "part"
    with pytest.raises(InputError) as e:
        fence_geometry([(0, 0), (1, 0), (0, 1)], cm=(3, 3))
    assert e.value.field == "cm"
    with pytest.raises(InputError) as e:
        contact_index([(0, 0), (1, 0), (0, 1)], 0.0, math.pi)
    assert e.value.field == "fence_angle"
