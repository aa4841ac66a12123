"""The LP oracle (primitives.mechanics.locus.membership) against the disk closed form and against an
independent replay of the balance equations.

The closed form (primitives.mechanics.locus.DiskLocus) and the LP are computed in
unrelated ways (a cubic per ray vs. linear programming over boundary samples),
so agreement is a real check of both. The replay below is written from the
equations of the problem statement (cor-locus-notes.md), not from the LP code.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primitives.errors import InputError
from primitives.geometry import Disk
from primitives.mechanics.locus.certificate import support_for_lp
from primitives.mechanics.locus.disk import DiskLocus
from primitives.mechanics.locus.force_interval import force_interval_lp
from primitives.mechanics.locus.membership import lp_contains, lp_contains_many


# ----------------------------------------------------------------- helpers
def replay(c, f, r, cert):
    """Independent check of a certificate from the balance equations.

    Returns the largest error of: centroid sum p_i w_i + q r = 0 and
    (f, c x f) = lam (sum p_i (v_i, w_i x v_i) + (phi, r x phi)),
    v_i = s perp(w_i - r)/|w_i - r|, s = sign((c - r) x f).
    """
    c = np.asarray(c, float)
    f = np.asarray(f, float) / np.hypot(*f)
    r = np.asarray(r, float)
    s = np.sign((c[0] - r[0]) * f[1] - (c[1] - r[1]) * f[0])
    assert cert.sense == s
    W = np.asarray(cert.points, float).reshape(-1, 2)
    p = np.asarray(cert.loads, float)
    q = float(cert.cor_mass)
    phi = np.asarray(cert.cor_friction, float)
    D = W - r
    n = np.hypot(D[:, 0], D[:, 1])
    V = s * np.column_stack([-D[:, 1], D[:, 0]]) / n[:, None]
    force = (p[:, None] * V).sum(axis=0) + phi
    moment = float(np.sum(p * (W[:, 0] * V[:, 1] - W[:, 1] * V[:, 0]))) + (r[0] * phi[1] - r[1] * phi[0])
    centroid = (p[:, None] * W).sum(axis=0) + q * r
    wrench = cert.lam * np.array([force[0], force[1], moment])
    target = np.array([f[0], f[1], c[0] * f[1] - c[1] * f[0]])
    return max(float(np.max(np.abs(centroid))), float(np.max(np.abs(wrench - target))))


def admissible(cert, inside, tol=1e-12):
    assert np.all(np.asarray(cert.loads) >= 0)
    assert cert.cor_mass >= 0
    assert abs(float(np.sum(cert.loads)) + cert.cor_mass - 1.0) <= 1e-12
    assert np.hypot(*cert.cor_friction) <= cert.cor_mass * (1 + 1e-12) + 1e-15
    assert cert.lam > 0
    for w in np.asarray(cert.points).reshape(-1, 2):
        assert inside(w, tol)


def case(contact_angle, contact_r, force_angle, a):
    c = contact_r * np.array([math.cos(contact_angle), math.sin(contact_angle)])
    f = np.array([math.cos(force_angle), math.sin(force_angle)])
    return c, f, Disk(a)


def distance_to_force_line(c, f):
    return abs(c[0] * f[1] - c[1] * f[0])


cases = st.tuples(
    st.floats(-math.pi, math.pi), st.floats(0.2, 1.6), st.floats(-math.pi, math.pi), st.sampled_from([0.5, 1.0, 2.0])
).filter(lambda t: distance_to_force_line(*case(*t)[:2]) > 0.08 * t[1] and distance_to_force_line(*case(*t)[:2]) > 0.05 * t[3])


# ----------------------------------------------------------------- membership
@settings(max_examples=12)
@given(cases, st.integers(0, 10_000))
def test_membership_agrees_with_closed_form_away_from_boundary(params, seed):
    c, f, disk = case(*params)
    loc = DiskLocus(c, f, disk)
    rng = np.random.default_rng(seed)
    th = rng.uniform(-math.pi, math.pi, 8)
    u = np.column_stack([np.cos(th), np.sin(th)])
    R = loc.radial(u)
    k = rng.uniform(0.2, 1.8, 8)
    pts = (k * R)[:, None] * u
    got = lp_contains_many(c, f, disk, pts)
    exact = loc.contains(pts)
    far = np.abs(k - 1.0) > 0.02  # a thin band around the boundary is left out
    assert np.array_equal(got[far], exact[far]), (pts[far], got[far], exact[far])


@settings(max_examples=10)
@given(cases, st.integers(0, 10_000))
def test_lp_errs_inward(params, seed):
    """Every COR the LP accepts is in the closed-form locus (up to 1e-9), also right at the boundary."""
    c, f, disk = case(*params)
    loc = DiskLocus(c, f, disk)
    rng = np.random.default_rng(seed)
    th = rng.uniform(-math.pi, math.pi, 10)
    u = np.column_stack([np.cos(th), np.sin(th)])
    R = loc.radial(u)
    k = 1.0 + rng.uniform(-0.01, 0.01, 10)  # inside the band where errors would show
    pts = (k * R)[:, None] * u
    got = lp_contains_many(c, f, disk, pts)
    for p, g, rad in zip(pts, got, R):
        if g:
            assert np.hypot(*p) <= rad * (1 + 1e-9) + 1e-9, (p, rad)


@settings(max_examples=8)
@given(cases)
def test_lp_boundary_distance_matches_closed_form(params):
    """Radial bisection on the dense LP lands within 1e-2 relative (and never outside) of the closed form;
    the column-generation margin used by PolygonLocus lands within 1e-4."""
    from primitives.mechanics.locus.membership import LPSettings
    from primitives.mechanics.locus.polygon import _margin, _solve_ray
    from primitives.mechanics.support import support_key

    c, f, disk = case(*params)
    loc = DiskLocus(c, f, disk)
    th = math.atan2(-(c @ np.array([-f[1], f[0]])) * -f[0], 1.0)  # any direction; the tip side is checked too
    for ang in (th, th + 2.0, th + 4.0):
        u = np.array([math.cos(ang), math.sin(ang)])
        R = float(loc.radial(u[None, :])[0])
        if not math.isfinite(R):
            continue
        lo, hi = 0.0, 1.5 * R
        for _ in range(12):
            m = 0.5 * (lo + hi)
            lo, hi = (m, hi) if lp_contains(c, f, disk, m * u) else (lo, m)
        assert lo <= R * (1 + 1e-9)
        assert lo >= R * (1 - 1e-2) - 1e-3 * disk.radius
        key = support_key(disk)
        phi_f = math.atan2(f[1], f[0])
        h0 = _margin(c, f, phi_f, key, np.zeros(2), LPSettings())[0]
        t_in, t_out, _ = _solve_ray(c, f, phi_f, key, u, 1.5 * R + 1e-6, LPSettings(), 1e-6 * disk.radius,
                                    0.9 * R, h0, 0.05 * R)
        assert t_in <= R * (1 + 1e-9) + 1e-12
        assert abs(t_in - R) <= 1e-4 * disk.radius


def test_known_points():
    # contact (-0.5, -0.5), force +y: force line x = -0.5, d = 0.5, tip at a^2/d = 2 on +x (eq. 1)
    c, f, disk = (-0.5, -0.5), (0.0, 1.0), Disk(1.0)
    assert lp_contains(c, f, disk, (0.0, 0.0))
    assert lp_contains(c, f, disk, (1.98, 0.0))
    assert not lp_contains(c, f, disk, (2.02, 0.0))
    assert not lp_contains(c, f, disk, (-0.5, 0.3))  # on the force line
    assert not lp_contains(c, f, disk, (-1.0, 0.0))  # beyond the force line


# ----------------------------------------------------------------- certificates
@settings(max_examples=12)
@given(cases, st.floats(-math.pi, math.pi), st.floats(0.05, 0.95))
def test_certificates_replay(params, ang, frac):
    c, f, disk = case(*params)
    loc = DiskLocus(c, f, disk)
    u = np.array([math.cos(ang), math.sin(ang)])
    R = float(loc.radial(u[None, :])[0])
    r = frac * R * u
    cert = support_for_lp((c, f, disk), r)
    a = disk.radius
    admissible(cert, lambda w, tol: np.hypot(*w) <= a * (1 + tol))
    assert replay(c, f, r, cert) <= 1e-9
    assert cert.residual <= 1e-9
    if np.hypot(*r) > a:
        assert cert.cor_mass == 0.0  # no COR point mass outside the support


def test_certificate_rejects_outside_points():
    with pytest.raises(InputError, match="not in the COR locus"):
        support_for_lp(((-0.5, -0.5), (0.0, 1.0), Disk(1.0)), (3.0, 0.0))
    with pytest.raises(InputError, match="force line"):
        support_for_lp(((-0.5, -0.5), (0.0, 1.0), Disk(1.0)), (-0.5, 2.0))


def test_bad_input():
    with pytest.raises(InputError, match="contact"):
        lp_contains((0.0, 0.0), (0.0, 1.0), Disk(1.0), (0.1, 0.1))
    with pytest.raises(InputError, match="force_dir"):
        lp_contains((0.5, 0.0), (0.0, 0.0), Disk(1.0), (0.1, 0.1))
    with pytest.raises(InputError, match="r"):
        lp_contains((0.5, 0.0), (0.0, 1.0), Disk(1.0), (math.nan, 0.1))
    with pytest.raises(InputError, match="support"):
        lp_contains((0.5, 0.0), (0.0, 1.0), [(1, 1), (2, 1), (2, 2)], (0.1, 0.1))


# ----------------------------------------------------------------- force interval
def _closed_form_interval(c, disk, r, sense, mid):
    """Ends of {phi : r in DiskLocus(c, phi)} by bisection on the closed form, around ``mid``."""
    def inside(phi):
        f = np.array([math.cos(phi), math.sin(phi)])
        m = (c[0] - r[0]) * f[1] - (c[1] - r[1]) * f[0]
        return m * sense > 0 and bool(DiskLocus(c, f, disk).contains(r))

    grid = mid + np.linspace(-math.pi / 2, math.pi / 2, 721)[1:-1]
    ok = np.array([inside(p) for p in grid])
    if not ok.any():
        return None
    i0, i1 = np.nonzero(ok)[0][[0, -1]]
    assert ok[i0:i1 + 1].all(), "the compatible force set is not an interval"

    def edge(a, b):  # a inside, b outside
        for _ in range(50):
            m = 0.5 * (a + b)
            a, b = (m, b) if inside(m) else (a, m)
        return a

    lo = grid[i0] if i0 == 0 else edge(grid[i0], grid[i0 - 1])
    hi = grid[i1] if i1 == len(grid) - 1 else edge(grid[i1], grid[i1 + 1])
    return lo, hi


@pytest.mark.parametrize("r", [(0.3, -0.2), (1.5, 0.1), (0.9, 0.6), (-0.2, 0.7)])
def test_force_interval_matches_closed_form(r):
    c = np.array([-0.5, -0.5])
    disk = Disk(1.0)
    r = np.array(r)
    for sense in (1, -1):
        fi = force_interval_lp(c, disk, r, sense=sense)
        ref = _closed_form_interval(c, disk, r, sense, fi.mid)
        if ref is None:
            assert not fi.feasible
            continue
        assert fi.feasible
        # inward only (up to the closed-form bisection), and close
        assert fi.lo >= ref[0] - 1e-6 and fi.hi <= ref[1] + 1e-6
        assert fi.lo - ref[0] <= 1e-4 and ref[1] - fi.hi <= 1e-4
        # the dense LP errs inward too, more than column generation
        dense = force_interval_lp(c, disk, r, sense=sense, method="dense")
        assert dense.lo >= fi.lo - 1e-9 and dense.hi <= fi.hi + 1e-9


def test_force_interval_antipodal_and_membership():
    c = np.array([0.4, -0.6])
    disk = Disk(1.0)
    r = np.array([0.2, 0.5])
    a = force_interval_lp(c, disk, r, sense=1)
    b = force_interval_lp(c, disk, r, sense=-1)
    assert a.feasible == b.feasible
    if a.feasible:
        assert math.isclose((b.lo - a.lo) % (2 * math.pi), math.pi, abs_tol=1e-6)
        assert math.isclose((b.hi - a.hi) % (2 * math.pi), math.pi, abs_tol=1e-6)
    for fi in (a, b):
        if not fi.feasible:
            continue
        phi = 0.5 * (fi.lo + fi.hi)
        assert lp_contains(c, (math.cos(phi), math.sin(phi)), disk, r)
        out = fi.hi + 0.05
        if out < fi.mid + math.pi / 2:
            assert not lp_contains(c, (math.cos(out), math.sin(out)), disk, r, n_boundary=384, n_friction=384)
