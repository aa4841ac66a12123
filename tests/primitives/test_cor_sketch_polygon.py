"""Tests of the COR sketch for polygon support regions (primitives.mechanics.sketch.polygon)."""
import math

import numpy as np
import pytest
from oracles.polygon_sketch_reference import LegacyPolygonCORSketch
from scipy.optimize import fsolve, nnls
from shapely.geometry import Point, Polygon

from primitives.errors import InputError
from primitives.geometry import Disk
from primitives.mechanics.sketch.disk import CORSketch
from primitives.mechanics.sketch.factory import cor_sketch
from primitives.mechanics.sketch.polygon import PolygonCORSketch

RECT = [(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)]
DIRS = [(math.cos(t), math.sin(t)) for t in np.linspace(0, 2 * math.pi, 6, endpoint=False)]


def _ngon(n):
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    return np.c_[np.cos(t), np.sin(t)]


def _rect_case():
    # a corner of the 2x1 rectangle (rotated by 0.3) pushed by a fence at alpha = pi/2, as in fence_alignment
    th = 0.3
    R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    pv = np.array(RECT) @ R.T
    c = pv[np.argmin(pv[:, 0])]
    return c, math.pi / 2, (0.0, 0.2), Polygon(pv)


@pytest.fixture(scope="module")
def rect_sketch():
    c, al, mu, P = _rect_case()
    return PolygonCORSketch(c, al, mu, P)


@pytest.fixture(scope="module")
def ngon_sketch():
    b = 0.7
    return PolygonCORSketch((-math.cos(b), math.sin(b)), math.pi / 2 - b, (0.1, 0.4), _ngon(64))


def test_inputs():
    with pytest.raises(InputError) as e:
        PolygonCORSketch((-1.0, 0.0), 1.0, 0.2, Disk(1.0))
    assert e.value.field == "support"
    with pytest.raises(InputError) as e:
        PolygonCORSketch((-1.0, 0.0), 4.0, 0.2, RECT)
    assert e.value.field == "edge_angle"
    with pytest.raises(InputError) as e:
        PolygonCORSketch((-1.0, 0.0), 1.0, 0.2, [(1, 1), (2, 1), (2, 2)])   # CM outside
    assert e.value.field == "support"


def test_membership_inside_disk_sketch(rect_sketch):
    """Every proven COR of the polygon sketch is in the circumscribed-disk sketch (exact closed form)."""
    rng = np.random.default_rng(1)
    sk = rect_sketch
    P = np.vstack([rng.uniform(-3, 3, (30, 2)),
                   np.c_[np.full(10, sk.contact[0]), rng.uniform(-15, 2, 10)]])   # the sticking line too
    inside = sk.contains(P)
    assert np.any(inside)
    assert np.all(sk.disk.contains(P[inside]))


def _check_bounded(sk):
    for w in DIRS:
        for mx in (True, False):
            e = sk.extreme_linear(w, maximize=mx)
            d = sk.disk.extreme_linear(w, maximize=mx)
            if mx:
                assert e.value + e.error <= d.value + d.error + 1e-12
            else:
                assert e.value - e.error >= d.value - d.error - 1e-12
            # the reported point is a proven COR (by the base or the 4x column pool)
            if np.all(np.isfinite(e.point)) and e.mode.startswith("slip"):
                assert max(sk.margin(e.point), sk.margin(e.point, pool_factor=4)) >= 0


def test_extremes_bounded_by_disk(rect_sketch):
    _check_bounded(rect_sketch)
    st, dst = rect_sketch.stick, rect_sketch.disk.stick
    assert dst[0] <= st[0] <= st[1] <= dst[1]


def test_fine_polygon_approaches_disk(ngon_sketch):
    """A 64-gon with circumradius 1 contains the disk of radius cos(pi/64), so its true sketch lies between
    the two disks' sketches: the padded extremes must reach the inner disk's and stay below the outer's."""
    sk = ngon_sketch
    inner = CORSketch(sk.contact, sk.edge_angle, sk.mu, Disk(math.cos(math.pi / 64)))
    for w in DIRS:
        e = sk.extreme_linear(w)
        lo, hi = inner.extreme_linear(w), sk.disk.extreme_linear(w)
        if not math.isfinite(hi.value):
            continue
        assert e.value + e.error <= hi.value + hi.error + 1e-12
        # the LP and ray sampling err inward; the padding must cover it up to a small slack (1e-3 of the size)
        assert e.value + e.error >= lo.value - 1e-3 * sk.scale, (w, e, lo.value)
        assert abs(e.value - hi.value) <= 0.01 * max(1.0, abs(hi.value))


# ------------------------------------------------------------------ brute force (independent mechanics)
def _wrench(xs, ps, r, s):
    """Friction force and moment about the CM of point loads ``ps`` at ``xs`` rotating about ``r`` with sense ``s``."""
    d = xs - r
    n = np.hypot(d[:, 0], d[:, 1])
    v = s * np.c_[-d[:, 1], d[:, 0]] / n[:, None]          # unit velocity directions
    F = -(ps[:, None] * v)
    return F.sum(0), float(np.sum(xs[:, 0] * F[:, 1] - xs[:, 1] * F[:, 0]))


def _balance(xs, ps, c, f, r, s):
    """Residual of the quasi-static balance with the pusher force lambda f at c, lambda = -F . f."""
    F, tau = _wrench(xs, ps, r, s)
    cf = c[0] * F[1] - c[1] * F[0]
    return np.array([F[0] * f[1] - F[1] * f[0], tau - cf]), -float(F @ f)


def _brute_cors(sk, poly, rng, n_support=25, n_start=6):
    """CORs produced by random point-load supports on ``poly`` (centroid at the CM) with forces from the admissible set, kept
    when the pusher kinematics agree (sense of omega, slip direction): each is a possible COR."""
    c = sk.contact
    phi0, (nlo, nhi) = sk.edge_angle - math.pi / 2, sk.nu
    minx, miny, maxx, maxy = poly.bounds
    out = []
    verts = np.asarray(poly.exterior.coords)[:-1]
    for i_sup in range(n_support):
        if i_sup % 2 == 0:
            # interior loads, balanced by one load near the CM (the centroid must be the CM, the origin)
            k = int(rng.integers(1, 5))
            xs = []
            while len(xs) < k:
                q = rng.uniform((minx, miny), (maxx, maxy))
                if poly.covers(Point(*q)):
                    xs.append(q)
            xs = np.array(xs)
            ps = rng.uniform(0.05, 1.0, k)
            m = ps @ xs
            p_b = max(float(np.hypot(*m)) / 0.3, 1e-3)
            xb = -m / p_b
            if not poly.covers(Point(*xb)):
                continue
            xs = np.vstack([xs, xb])
            ps = np.append(ps, p_b)
        else:
            # loads on the boundary (vertices and edge points), the extreme distributions: non-negative
            # weights with centroid at the CM by NNLS
            j = rng.integers(0, len(verts), 4)
            tt = rng.uniform(0, 1, 4)[:, None]
            xs = np.vstack([verts[rng.integers(0, len(verts), 2)],
                            verts[j] * (1 - tt) + verts[(j + 1) % len(verts)] * tt])
            A = np.vstack([xs.T, np.ones(len(xs))])
            ps, resid = nnls(A, np.array([0.0, 0.0, 1.0]))
            if resid > 1e-9:
                continue
            keep = ps > 1e-9
            xs, ps = xs[keep], ps[keep]
        for mode in ("up", "down", "stick"):
            for s in (-1, 1):
                for _ in range(n_start):
                    if mode == "stick":
                        x0 = np.array([rng.uniform(-15, 5), rng.uniform(-nhi, nhi)])

                        def res(z):
                            f = np.array([math.cos(phi0 + z[1]), math.sin(phi0 + z[1])])
                            return _balance(xs, ps, c, f, np.array([c[0], z[0]]), s)[0]

                        z, info, ier, _ = fsolve(res, x0, full_output=True)
                        if ier != 1 or abs(z[1]) > nhi or np.max(np.abs(res(z))) > 1e-9:
                            continue
                        f = np.array([math.cos(phi0 + z[1]), math.sin(phi0 + z[1])])
                        r = np.array([c[0], z[0]])
                    else:
                        nu = rng.uniform(nlo, nhi)
                        phi = phi0 - nu if mode == "up" else phi0 + nu
                        f = np.array([math.cos(phi), math.sin(phi)])
                        x0 = rng.uniform(-6, 6, 2)
                        r, info, ier, _ = fsolve(lambda z: _balance(xs, ps, c, f, z, s)[0], x0, full_output=True)
                        if ier != 1 or np.max(np.abs(_balance(xs, ps, c, f, r, s)[0])) > 1e-9:
                            continue
                    if _balance(xs, ps, c, f, r, s)[1] <= 0 or np.min(np.hypot(*(xs - r).T)) < 1e-6:
                        continue
                    # pusher kinematics: omega = -sin(alpha) / ((c - r) . alpha_hat) must have sign s, and
                    # the slip u = (r_x - c_x) / ((c - r) . alpha_hat) must match the mode
                    pr = float((c - r) @ sk.alpha_hat)
                    if abs(pr) < 1e-9 or np.sign(-math.sin(sk.edge_angle) / pr) != s:
                        continue
                    u = (r[0] - c[0]) / pr
                    if (mode == "up" and not u > 1e-9) or (mode == "down" and not u < -1e-9):
                        continue
                    out.append((r, mode))
    return out


def test_brute_force_cors_inside_sketch(rect_sketch):
    sk = rect_sketch
    rng = np.random.default_rng(7)
    cors = _brute_cors(sk, sk.support, rng)
    assert len(cors) >= 10, len(cors)
    R = np.array([r for r, _ in cors])
    assert np.all(sk.disk.contains(R, line_tol=1e-9))        # sanity of the brute force itself
    tol = 1e-9 * sk.scale
    for w in DIRS:
        e = sk.extreme_linear(w)
        assert np.all(R @ np.array(w) <= e.value + e.error + tol), w
    st = sk.stick
    ys = [r[1] for r, m in cors if m == "stick"]
    if ys:
        assert st[0] - tol <= min(ys) and max(ys) <= st[1] + tol


def test_fence_footprint_tighter_than_disk():
    from primitives.fence.alignment import fence_alignment

    if not isinstance(cor_sketch((-1.0, -0.5), 1.5, 0.2, Polygon(RECT)), PolygonCORSketch):
        pytest.skip("cor_sketch does not dispatch polygon supports")
    # a short push (0.05 rad of rotation) at a single friction value keeps the number of LP-based sketches small
    r = fence_alignment(RECT, 0.05, math.pi / 2, (0.2, 0.2), support="footprint")
    assert r.guaranteed
    assert r.exact_min <= r.footprint_min <= r.footprint_max <= r.exact_max
    assert "disk-support bound" not in r.bounds["footprint_max"].note
    # the footprint's extreme CORs are strictly inside the disk's (measured: about 4% on the maximum here;
    # the rectangle's corners reach the circumscribed circle, so the far sticking COR moves little)
    assert r.footprint_max < r.exact_max
    assert r.footprint_min > r.exact_min


# ------------------------------------------------------------------ fast path against the legacy path
@pytest.fixture(scope="module")
def rect_pair():
    c, al, mu, P = _rect_case()
    return PolygonCORSketch(c, al, mu, P), LegacyPolygonCORSketch(c, al, mu, P)


# both LPs stop early by at most this much in angle (cor_lp._CG_STALL, lp_small._STALL_REL: 1e-6 relative in b)
_STALL_RAD = 1e-5


def test_fast_margin_against_legacy(rect_pair):
    """Same pool: the dense simplex's force interval is the column generation's up to both stopping rules, so a
    COR the legacy LP proves with some depth is proven by the fast one, and the margins agree."""
    fast, old = rect_pair
    rng = np.random.default_rng(4)
    P = np.vstack([rng.uniform(-3, 3, (40, 2)), np.c_[np.full(10, fast.contact[0]), rng.uniform(-15, 2, 10)]])
    n_in = 0
    for r in P:
        mf, mo = fast.margin(r), old.margin(r)
        if mo > -math.pi:
            assert mf >= mo - _STALL_RAD, (r, mf, mo)
        if mo >= _STALL_RAD:
            assert mf >= 0
            n_in += 1
    assert n_in >= 5


@pytest.mark.slow
def test_fast_extremes_cover_legacy(rect_pair):
    """The fast search (Newton on the margin, parabolic refinement in angle, per-mode disk caps) reports a padded
    extreme at least as far out as the legacy search's proven value: it errs only outward relative to it."""
    fast, old = rect_pair
    tol = 1e-9 * fast.scale
    for w in DIRS[::2]:
        for mx in (True, False):
            e, d = fast.extreme_linear(w, maximize=mx), old.extreme_linear(w, maximize=mx)
            if not math.isfinite(d.value):
                assert e.value == d.value
                continue
            if mx:
                assert e.value + e.error >= d.value - tol, (w, e, d)
            else:
                assert e.value - e.error <= d.value + tol, (w, e, d)
    # the sticking locus: the fast (outward-rounded) ends contain the legacy's proven ends
    ef, eo = fast._stick_ends, old._stick_ends
    if eo is not None:
        assert ef is not None
        assert fast.stick[0] <= eo[0][0] + tol and fast.stick[1] >= eo[1][0] - tol


def _legacy_proven(sk, e, w, maximize):
    """The legacy extreme's value at its proven COR (for the sticking part: at the proven ends, before the
    outward rounding that its value includes)."""
    if e.mode != "stick":
        return e.value
    (l0, _), (h0, _) = sk._stick_ends
    v = np.c_[np.full(33, sk.sticking_line_x), np.linspace(l0, h0, 33)] @ np.asarray(w)
    return float(v.max() if maximize else v.min())


@pytest.mark.parametrize("shape,theta,alpha,mu,t,maximize", [
    ("hept", 1.3, 75.0, (0.1, 0.4), 3.44, True),     # the best angle at a kink of the outermost value
    ("tri", -0.2, 100.0, (0.05, 0.2), 0.30, True),    # attained on the sticking locus
    ("L", 0.4, 70.0, (0.0, 0.3), 0.30, False),
])
@pytest.mark.slow
def test_fast_extremes_cover_legacy_other_shapes(shape, theta, alpha, mu, t, maximize):
    hept = [(math.cos(s) * (1.0 + 0.25 * math.sin(3 * s)), math.sin(s) * (1.0 + 0.25 * math.sin(3 * s)))
            for s in np.linspace(0, 2 * math.pi, 7, endpoint=False)]
    lsh = np.array([(0, 0), (3, 0), (3, 1.5), (1.5, 1.5), (1.5, 3), (0, 3)], float)
    tri = np.array([(-1.0, -0.6), (1.2, -0.4), (-0.1, 1.0)])
    poly = {"hept": np.array(hept), "L": lsh - Polygon(lsh).centroid.coords[0],
            "tri": tri - Polygon(tri).centroid.coords[0]}[shape]
    P = poly @ np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]]).T
    c = P[np.argmin(P[:, 0])]
    fast = PolygonCORSketch(c, math.radians(alpha), mu, Polygon(P))
    old = LegacyPolygonCORSketch(c, math.radians(alpha), mu, Polygon(P))
    w = (math.cos(t), math.sin(t))
    e, d = fast.extreme_linear(w, maximize=maximize), old.extreme_linear(w, maximize=maximize)
    ref = _legacy_proven(old, d, w, maximize)
    tol = 1e-9 * fast.scale
    if maximize:
        assert e.value + e.error >= ref - tol, (e, d, ref)
    else:
        assert e.value - e.error <= ref + tol, (e, d, ref)


def test_slip_beyond_asks_only_for_slipping_cors_above_a_value():
    """``slip_beyond`` returns a slipping extreme above the given value or "none": never a sticking COR,
    never a value at or below it, and, asked below everything, the best slipping value of the sketch."""
    c, al, _, P = _rect_case()
    w = np.array([math.cos(al), math.sin(al)])
    checked = 0
    sk = PolygonCORSketch(c, al, (0.0, 0.6), P)
    for maximize in (True, False):
        sgn = 1.0 if maximize else -1.0
        full = sk.extreme_linear(w, maximize)
        low = sk.extreme_linear(w, maximize, slip_beyond=-sgn * 1e9)
        if low.mode == "none":                    # no slipping COR at all: the extreme sticks
            assert full.mode == "stick"
            continue
        checked += 1
        assert low.mode in ("slip_up", "slip_down")
        if full.mode in ("slip_up", "slip_down"):
            assert low.value == pytest.approx(full.value, rel=1e-9, abs=1e-12)
        else:
            assert sgn * low.value <= sgn * full.value + full.error + 1e-12
        high = sk.extreme_linear(w, maximize, slip_beyond=low.value + sgn * 1.0)
        assert high.mode == "none" and math.isnan(high.value)
    assert checked >= 1


def test_modes_are_those_the_slipping_search_proves(rect_sketch):
    """``modes`` (what ``sensorless sketch --polygon`` prints): a slipping mode is possible where the shipped
    search proves a COR of it, and the sticking mode where the sticking locus is not empty."""
    sk = rect_sketch
    m = sk.modes
    assert set(m) == {"stick", "slip_up", "slip_down"}
    assert set(m.values()) <= {"impossible", "possible", "certain"}
    for up, name in ((True, "slip_up"), (False, "slip_down")):
        proven = sk._slip_extreme_fast(lambda P: -np.hypot(P[:, 0], P[:, 1]), up) is not None
        assert (m[name] != "impossible") == (proven or sk.translation_mode == name), name
    assert (m["stick"] != "impossible") == (sk.stick is not None or sk.translation_mode == "stick")
