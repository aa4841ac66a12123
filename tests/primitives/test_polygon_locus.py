"""The polygon-support COR locus (primitives.mechanics.locus.polygon).

Checks:
* every distribution on a polygon is one on its circumscribed disk, so the
  polygon locus lies inside the disk locus (closed form, primitives.mechanics.locus);
* a fine regular polygon inscribed in a disk converges to the disk locus;
* every boundary vertex and every certificate is a genuine COR (independent replay);
* the outward-padded region contains points an independent, finer dense LP accepts.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon
from test_cor_lp import admissible, replay

from primitives.errors import InputError
from primitives.geometry import Disk, circumradius
from primitives.mechanics.locus.disk import DiskLocus
from primitives.mechanics.locus.factory import cor_locus
from primitives.mechanics.locus.membership import lp_contains_many
from primitives.mechanics.locus.polygon import PolygonLocus

SQUARE = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
# an L-shaped (non-convex) part, CM at the origin of its frame
L_SHAPE = np.array([(0, 0), (3, 0), (3, 1.5), (1.5, 1.5), (1.5, 3), (0, 3)], float)
L_SHAPE = L_SHAPE - Polygon(L_SHAPE).centroid.coords[0]

CASES = [
    (SQUARE, (-0.5, -0.5), (0.0, 1.0)),
    (SQUARE, (1.0, 0.3), (-1.0, 0.2)),
    (L_SHAPE.tolist(), tuple(L_SHAPE[1]), (-0.3, 1.0)),
]


@pytest.fixture(scope="module", params=range(len(CASES)), ids=["square", "square-side", "L-shape"])
def locus(request):
    poly, c, f = CASES[request.param]
    return PolygonLocus(c, f, poly, n_rays=32)


def test_dispatch_and_interface():
    loc = cor_locus((-0.5, -0.5), (0.0, 1.0), SQUARE)
    assert isinstance(loc, PolygonLocus)
    assert loc.sense == -1  # c x f = -0.5 < 0: clockwise
    assert not loc.unbounded
    b = loc.boundary(32) if loc.n_rays == 32 else None
    assert b is None or b.shape == (32, 2)


def test_inside_circumscribed_disk_locus(locus):
    a = circumradius(locus.support)
    disk = DiskLocus(locus.contact, locus.force_dir, Disk(a))
    b = locus.boundary(32)
    # boundary vertices are proven CORs of the polygon, hence of the disk (1e-9 slack for rounding)
    R = disk.radial(b / np.hypot(b[:, 0], b[:, 1])[:, None])
    assert np.all(np.hypot(b[:, 0], b[:, 1]) <= R * (1 + 1e-9) + 1e-12)
    assert np.hypot(*locus.tip) <= disk.tip_distance * (1 + 1e-9)
    # ccw ring
    x, y = b[:, 0], b[:, 1]
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0


def test_vertices_are_certified(locus):
    poly = locus.support
    b = locus.boundary(32)
    for r in b[::4]:
        cert = locus.support_for(r)
        admissible(cert, lambda w, tol: poly.exterior.distance(shapely.Point(w)) <= 1e-9
                   and poly.buffer(1e-9).covers(shapely.Point(w)))
        assert replay(locus.contact, locus.force_dir, r, cert) <= 1e-9


def test_star_shaped_and_outer_region(locus):
    b = locus.boundary(32)
    # inner points along the rays are members (the radial method assumes star-shapedness)
    inner = lp_contains_many(locus.contact, locus.force_dir, locus.support, 0.6 * b[::3])
    assert inner.all()
    # just outside each vertex: what a finer, independent dense LP accepts lies in the padded region
    probe = b * (1 + 2e-3)
    fine = lp_contains_many(locus.contact, locus.force_dir, locus.support, probe, n_boundary=256, n_friction=256)
    outer = locus.outer()
    for p, ok in zip(probe, fine):
        if ok:
            assert outer.covers(shapely.Point(p))
    # well outside: rejected by the LP and outside the padded region
    far = b * (1 + 0.1) + 0.05 * circumradius(locus.support) * b / np.hypot(b[:, 0], b[:, 1])[:, None]
    assert not lp_contains_many(locus.contact, locus.force_dir, locus.support, far[::4]).any()
    assert locus.error >= 0 and math.isfinite(locus.error)


def test_maximize_and_line_intervals(locus):
    b = locus.boundary(32)
    w = np.array([0.3, -1.0])
    ext = locus.maximize(w)
    value, point = ext
    assert value >= float(np.max(b @ w)) - 1e-12
    assert math.isclose(value, float(point @ w), rel_tol=1e-12, abs_tol=1e-12)
    assert lp_contains_many(locus.contact, locus.force_dir, locus.support, point[None, :] * (1 - 1e-3))[0]
    # a line through the CM: one interval containing 0, ends proven members
    ivs = locus.line_intervals((0.0, 0.0), (1.0, 0.25))
    assert len(ivs) >= 1
    t0, t1 = ivs[0]
    assert t0 < 0 < t1
    d = np.array([1.0, 0.25])
    assert lp_contains_many(locus.contact, locus.force_dir, locus.support, np.array([t0 * d, t1 * d]) * (1 - 1e-3)).all()


def test_fine_regular_polygon_converges_to_disk():
    c, f = (-0.4, -0.6), (0.2, 1.0)
    disk = DiskLocus(c, f, Disk(1.0))
    for k, tol in ((16, 6e-2), (64, 6e-3)):
        ang = 2 * math.pi * np.arange(k) / k
        poly = np.column_stack([np.cos(ang), np.sin(ang)])
        loc = PolygonLocus(c, f, poly, n_rays=16)
        b = loc.boundary(24)
        u = b / np.hypot(b[:, 0], b[:, 1])[:, None]
        R = disk.radial(u)
        rb = np.hypot(b[:, 0], b[:, 1])
        assert np.all(rb <= R * (1 + 1e-9))  # inscribed polygon: a subset
        # inscribed k-gon loses at most ~1 - cos(pi/k) of the radius (times the locus' magnification)
        assert np.max((R - rb) / R) <= tol, (k, np.max((R - rb) / R))


def test_bad_polygons():
    with pytest.raises(InputError, match="not simple"):
        PolygonLocus((1.0, 0.0), (0.0, 1.0), [(0, 0), (2, 2), (2, 0), (0, 2)])  # bow tie
    with pytest.raises(InputError, match="outside"):
        PolygonLocus((1.0, 0.0), (0.0, 1.0), [(1, 1), (2, 1), (2, 2), (1, 2)])
    with pytest.raises(InputError, match="contact"):
        PolygonLocus((0.0, 0.0), (0.0, 1.0), SQUARE)
    with pytest.raises(InputError, match="polygon"):
        PolygonLocus((1.0, 0.0), (0.0, 1.0), Disk(1.0))


@pytest.mark.parametrize("k", [0, pytest.param(1, marks=pytest.mark.slow), 2],
                         ids=["square", "square-side", "L-shape"])   # the square's other side: slow tier
def test_dense_simplex_matches_column_generation(k, monkeypatch):
    """The interval ends by the dense simplex (primitives.lp.small, the default) and by column generation
    (HiGHS) give the same boundary within the root-finding tolerance plus the stopping rules of both LPs."""
    import primitives.mechanics.locus.polygon as pl

    poly, c, f = CASES[k]
    radii = {}
    for flag in (True, False):
        monkeypatch.setattr(pl, "_USE_SMALL", flag)
        pl._boundary_cached.cache_clear()
        pl._SHARED.clear()
        radii[flag] = PolygonLocus(c, f, poly, n_rays=32).boundary_data().radii
    pl._boundary_cached.cache_clear()
    pl._SHARED.clear()
    a = circumradius(Polygon(poly))
    # tol (1e-5 a) on each side, plus about 1e-5 a for the early stops of the two LPs
    assert np.max(np.abs(radii[True] - radii[False])) <= 3e-5 * a, np.abs(radii[True] - radii[False]).max()


def _seeded_polygon_cases(n: int, seed: int):
    """``n`` (polygon, contact, force) triples: star-shaped polygons about their centroid (the CM, moved to the
    origin), a contact on the boundary, a force direction pointing into the part's half-plane side."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        k = int(rng.integers(3, 9))
        t = np.sort(rng.uniform(0.0, 2 * math.pi, k))
        rad = rng.uniform(0.4, 1.6, k)
        P = np.column_stack([rad * np.cos(t), rad * np.sin(t)])
        poly = Polygon(P)
        if not poly.is_valid or poly.area < 0.2:
            continue
        P = P - np.array(poly.centroid.coords[0])
        poly = Polygon(P)
        if not poly.contains(shapely.Point(0.0, 0.0)):
            continue
        c = np.array(poly.exterior.interpolate(float(rng.uniform(0.0, poly.exterior.length))).coords[0])
        ang = math.atan2(-c[1], -c[0]) + rng.uniform(-1.2, 1.2)       # roughly towards the CM
        out.append((P.tolist(), tuple(float(x) for x in c), (math.cos(ang), math.sin(ang))))
    return out


def test_compiled_polygon_lp_matches_the_small_simplex(monkeypatch):
    """Both interval ends from the compiled PolygonLP (the default on polygons) against each end by the five-row
    simplex of primitives.lp.small (the reference path), on 10 seeded polygons, 16 rays each: the same boundary
    within the root-finding tolerance of both (1e-5 a each) plus their stopping rules, and every vertex of the
    fast path a genuine COR (independent replay of its support, as test_vertices_are_certified)."""
    import primitives.mechanics.locus.polygon as pl

    if pl._compiled is None:
        pytest.skip("the compiled extension is not built")
    worst = 0.0
    for poly, c, f in _seeded_polygon_cases(10, 5):
        radii = {}
        for flag in (True, False):
            monkeypatch.setattr(pl, "_USE_POLYGON_LP", flag)
            pl._boundary_cached.cache_clear()
            pl._SHARED.clear()
            loc = PolygonLocus(c, f, poly, n_rays=16)
            radii[flag] = loc.boundary_data().radii
            if flag:
                support = loc.support
                for p in loc.boundary_data().points[::8]:
                    cert = loc.support_for(p)
                    admissible(cert, lambda w, tol, S=support: S.exterior.distance(shapely.Point(w)) <= 1e-9
                               and S.buffer(1e-9).covers(shapely.Point(w)))
                    assert replay(c, f, p, cert) <= 1e-9
        a = circumradius(Polygon(poly))
        worst = max(worst, float(np.max(np.abs(radii[True] - radii[False]))) / a)
    pl._boundary_cached.cache_clear()
    pl._SHARED.clear()
    assert worst <= 3e-5, worst


@pytest.mark.parametrize("case", [0, 2], ids=["square", "L-shape"])
def test_stated_error_holds_against_the_lp_membership_oracle(case):
    """The bench's 128-ray boundary (Newton steps from interpolated guesses, both force-interval
    ends from one polygon LP) against the independent dense LP oracle: just inside every 8th vertex
    is a member, and beyond the vertex by the stated ``error`` (plus 1e-3 a) is not. A boundary 5%
    short of the true one (radii × 0.95) would be a member there: the check can fail."""
    poly, c, f = CASES[case]
    loc = PolygonLocus(c, f, poly, n_rays=128)
    b = loc.boundary_data()
    a = circumradius(loc.support)
    idx = np.arange(0, 128, 8)
    idx = idx[~b.clipped[idx]]
    assert len(idx) >= 12
    u = b.points[idx] / b.radii[idx, None]
    inside = lp_contains_many(c, f, poly, b.points[idx] * (1 - 1e-3), n_boundary=256, n_friction=256)
    beyond = lp_contains_many(c, f, poly, (b.radii[idx, None] + loc.error + 1e-3 * a) * u,
                              n_boundary=256, n_friction=256)
    assert inside.all()
    assert not beyond.any()
    assert 0.0 < loc.error < 0.05 * a
