"""Tests of the fence orientation map (primitives/fence_map.py).

The μ = 0 map is checked against an independent push function computed from
the radius function on a dense grid (steepest descent, Goldberg 1993); the
friction cases are derived by hand in the comments.
"""
import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from primitives.arcs import ArcSet
from primitives.errors import InputError
from primitives.fence.geometry import fence_geometry, fence_normal, force_angle_range, voting_sense
from primitives.fence.push_map import fence_push_map

D = math.radians


# ------------------------------------------------------------ helpers
def radius_function(verts, alpha, thetas):
    """r(θ) = distance from the CM (origin) to the fence line touching the part at orientation θ,
    computed from the raw (possibly non-convex) vertex list, without the hull."""
    n = fence_normal(alpha)
    c, s = np.cos(thetas)[:, None], np.sin(thetas)[:, None]
    x = c * verts[:, 0] - s * verts[:, 1]
    y = s * verts[:, 0] + c * verts[:, 1]
    return np.max(-(x * n[0] + y * n[1]), axis=1)


def descend(r, i):
    """Walk on the periodic grid to the neighbour with smaller r until a local minimum."""
    N = len(r)
    for _ in range(N):
        left, right = r[(i - 1) % N], r[(i + 1) % N]
        if left < r[i] and left <= right:
            i = (i - 1) % N
        elif right < r[i]:
            i = (i + 1) % N
        else:
            return i
    raise AssertionError("no local minimum")


def circ_dist(a, b):
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


@st.composite
def convex_polygons(draw):
    n = draw(st.integers(3, 12))
    pts = np.array(draw(st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=n, max_size=n)))
    hull = shapely.MultiPoint([tuple(p) for p in pts]).convex_hull
    assume(hull.geom_type == "Polygon" and hull.area > 0.05)
    v = np.asarray(hull.exterior.coords)[:-1]
    return v - np.array(hull.centroid.coords[0])


@st.composite
def star_polygons(draw):
    """Non-convex (generally) polygons, star-shaped about the origin."""
    n = draw(st.integers(4, 14))
    radii = np.array(draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n)))
    jitter = np.array(draw(st.lists(st.floats(-0.3, 0.3), min_size=n, max_size=n)))
    ang = (np.arange(n) + 0.5 + jitter) * 2 * math.pi / n
    v = np.stack([radii * np.cos(ang), radii * np.sin(ang)], axis=1)
    poly = shapely.Polygon(v)
    assume(poly.is_valid and poly.area > 0.05)
    c = np.array(poly.centroid.coords[0])
    assume(poly.buffer(-1e-3).covers(shapely.Point(c)))
    return v - c


# ------------------------------------------------------------ μ = 0: the classical push function
def _check_push_function(verts, alpha):
    m = fence_push_map(verts, alpha, 0.0)
    N = 20000
    grid = np.arange(N) * 2 * math.pi / N
    # skip configurations the grid oracle cannot resolve: a foot of the perpendicular within 1e-3 rad
    # of an edge end (a local minimum of r only a few grid steps deep) or two breakpoints within 10 steps
    g = fence_geometry(verts, m.geometry.cm)
    assume(np.min(np.abs(np.concatenate([g.psi_a, g.psi_b]))) > 1e-3)
    bp_all = np.sort(m.breakpoints)
    assume(np.min(np.diff(np.append(bp_all, bp_all[0] + 2 * math.pi))) > 10 * 2 * math.pi / N)
    r = radius_function(verts, alpha, grid)
    h = 2 * math.pi / N
    # stable orientations = local minima of the radius function
    mins = [i for i in range(N) if r[i] < r[i - 1] and r[i] <= r[(i + 1) % N]]
    finals = m.final_orientations
    assert len(mins) == len(finals), (np.degrees(grid[mins]), np.degrees(finals))
    for i in mins:
        assert min(circ_dist(grid[i], f) for f in finals) <= 2 * h
    rng = np.random.default_rng(0)
    bps = m.breakpoints
    for i0 in rng.integers(0, N, 60):
        th = grid[i0]
        if min(circ_dist(th, b) for b in bps) < 5 * h:
            continue  # near a breakpoint the grid cannot resolve the basin
        out = m(th)
        assert len(out) == 1 and not m.is_unbounded(th)
        j = descend(r, i0)
        assert circ_dist(grid[j], out[0]) <= 2 * h, (math.degrees(th), math.degrees(grid[j]), math.degrees(out[0]))


@given(convex_polygons(), st.sampled_from([math.pi / 2, D(60), D(120), D(35)]))
@settings(max_examples=25)
def test_mu0_push_function_convex(verts, alpha):
    _check_push_function(verts, alpha)


@given(star_polygons(), st.sampled_from([math.pi / 2, D(70)]))
@settings(max_examples=20)
def test_mu0_push_function_nonconvex(verts, alpha):
    _check_push_function(verts, alpha)


def test_mu0_unbounded_only_at_isolated_points():
    # at μ = 0 the only starts that may translate for ever are the isolated unstable equilibria
    m = fence_push_map([(0, 0), (3, 0), (2.5, 1), (0.2, 1.4)], D(75), 0.0)
    assert not m.piece_unbounded.any()
    assert m.point_unbounded.any()
    assert m.unbounded_set().measure == 0.0


# ------------------------------------------------------------ friction
def test_perpendicular_fence_is_friction_independent():
    # α = 90° ⇒ γ0 = 0 ⇒ φ* = clip(0, −ν, ν) = 0 for every μ: same map for all μ
    v = [(0, 0), (3, 0), (2.5, 1), (0.2, 1.4)]
    a = fence_push_map(v, math.pi / 2, 0.0)
    b = fence_push_map(v, math.pi / 2, (0.0, 2.0))
    assert np.allclose(a.breakpoints, b.breakpoints)
    assert a.piece_finals == b.piece_finals
    assert force_angle_range(math.pi / 2, 3.0) == (0.0, 0.0)


def test_flush_stability_changes_with_friction():
    # Hand derivation. Rectangle [-2, 2] x [-0.5, 0.5] (CM at the origin), fence α = 60°, so the
    # pushing direction is γ0 = 90° − 60° = 30° from the fence normal and φ* = min(30°, atan μ).
    # Long edge flush (distance 0.5 from the CM, half-length 2): its endpoints are seen from the
    # CM at ψ_a, ψ_b = ∓atan(2/0.5) = ∓75.96°, so it is stable for every μ. Short edge flush
    # (distance 2, half-length 0.5): ψ = ∓atan(0.5/2) = ∓14.04°. Stable iff φ* ≤ 14.04°, i.e.
    # μ ≤ tan(14.04°) = 0.25; for larger μ the part rolls on (clockwise, φ* > ψ_b) to a long edge.
    v = [(-2, -0.5), (2, -0.5), (2, 0.5), (-2, 0.5)]
    g = fence_geometry(v)
    short = [j for j in range(4) if abs(g.heights[j] - 2) < 1e-12]
    long_ = [j for j in range(4) if abs(g.heights[j] - 0.5) < 1e-12]
    assert np.allclose(np.degrees(g.psi_b[short]), math.degrees(math.atan(0.25)))
    for mu, short_stable in [(0.0, True), (0.2, True), ((0.3, 0.5), False)]:
        m = fence_push_map(v, D(60), mu)
        fin = set(e for f in m.piece_finals for e in f)
        assert set(long_) <= fin
        assert (set(short) <= fin) == short_stable, mu
    # an interval containing both regimes gives both outcomes from one start
    m = fence_push_map(v, D(60), (0.0, 0.5))
    m1 = fence_push_map(v, D(60), 0.0)
    th_short = m.edge_orientations[short[0]]
    th = th_short + D(5)          # a start just ccw of the short edge's flush orientation
    assert len(m1(th)) == 1
    both = m(th)
    assert len(both) >= 2 and any(circ_dist(t, th_short) < 1e-9 for t in both)


def test_stable_at_mu0_unstable_both_ways_not_possible_for_perpendicular():
    # for α = 90° stability is the classical foot-of-perpendicular test (derived in the module docstring)
    v = [(0, 0), (4, 0), (4, 0.3), (0, 3)]
    g = fence_geometry(v)
    m = fence_push_map(v, math.pi / 2, (0.0, 1.0))
    stable = {j for j in range(g.n) if g.psi_a[j] <= 0 <= g.psi_b[j]}
    fin = set(e for f in m.piece_finals for e in f)
    assert fin == stable


def test_rolling_polygon_is_unbounded():
    # Regular hexagon: ψ_a, ψ_b = ∓30° for every edge. With α = 45° (γ0 = 45°) and μ = 1 (ν = 45°),
    # φ* = 45° > 30°: no edge is stable, the hexagon rolls along the fence for ever.
    ang = np.arange(6) * math.pi / 3
    v = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    m = fence_push_map(v, D(45), (1.0, 1.0))
    assert m.piece_unbounded.all()
    assert not m.bounded(ArcSet.from_arcs([(0.1, 0.2)]))
    # with μ ≤ tan 30° = 0.577 every edge is stable again
    m = fence_push_map(v, D(45), (0.5, 0.5))
    assert not m.piece_unbounded.all()


def test_ambiguous_sense_contains_both_edges():
    # Square, fence α = 60°, μ ∈ [0, 0.5]: φ* sweeps [0, atan 0.5] = [0, 26.57°]. A contact vertex
    # with ψ in that range can turn either way (and translate): both adjacent edges are candidates
    # and the piece is unbounded.
    v = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    m = fence_push_map(v, D(60), 0.5)
    lo, hi = m.phi_range
    assert lo == 0.0 and math.isclose(hi, math.atan(0.5))
    amb = np.flatnonzero(m.piece_cw & m.piece_ccw)
    assert len(amb) == 4
    for i in amb:
        assert m.piece_unbounded[i] and m.piece_translation[i]
        assert len(m.piece_finals[i]) == 2
        k = m.piece_contact[i]
        assert set(m.piece_finals[i]) == {k, (k - 1) % 4}
    # the ambiguous band has width hi − lo in θ for each vertex
    assert math.isclose(m.unbounded_set().measure, 4 * (hi - lo), rel_tol=1e-9)


def test_voting_sense_matches_brute_force_votes():
    # brute force: count the three votes directly from moments about the CM
    rng = np.random.default_rng(3)
    for _ in range(300):
        alpha = rng.uniform(0.2, math.pi - 0.2)
        mu = rng.uniform(0, 1.5)
        c = rng.normal(size=2)
        n = fence_normal(alpha)
        if -(c @ n) <= 0:
            c = c - 2 * (c @ n) * n  # put the CM on the part's side of the fence
        nu = math.atan(mu)
        rot = lambda v, a: np.array([math.cos(a) * v[0] - math.sin(a) * v[1], math.sin(a) * v[0] + math.cos(a) * v[1]])
        votes = [np.sign(c[0] * f[1] - c[1] * f[0]) for f in (np.array([1.0, 0.0]), rot(n, nu), rot(n, -nu))]
        expect = int(np.sign(sum(votes)))
        m = -c
        psi = math.atan2(n[0] * m[1] - n[1] * m[0], n @ m)
        assert voting_sense(psi, alpha, (mu, mu)) == expect


# ------------------------------------------------------------ images of arc sets
def test_image_straddling_breakpoints():
    v = [(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)]
    m = fence_push_map(v, math.pi / 2, 0.0)
    eq = math.atan(0.5)   # unstable equilibrium between the edge at 0 and the one at 90°
    inside = m.image(ArcSet.from_arcs([(0.05, eq - 0.05)]))
    assert [round(math.degrees(s), 9) for s, _ in inside.arcs] == [0.0]
    straddle = m.image(ArcSet.from_arcs([(eq - 0.05, eq + 0.05)]))
    assert sorted(round(math.degrees(s), 9) for s, _ in straddle.arcs) == [0.0, 90.0]
    assert not m.bounded(ArcSet.from_arcs([(eq - 0.05, eq + 0.05)]))
    assert m.bounded(ArcSet.from_arcs([(0.05, eq - 0.05)]))
    # an arc wrapping through 0 (a flush orientation: the edge stays flush)
    wrap = m.image(ArcSet.from_arcs([(-0.1, 0.1)]))
    assert [round(math.degrees(s), 9) for s, _ in wrap.arcs] == [0.0]
    # a point at the flush orientation maps to itself
    assert [round(s, 9) for s, _ in m.image(ArcSet.point(0.0)).arcs] == [0.0]
    # the full circle reaches every stable edge
    assert m.image(ArcSet.full()).arcs == ArcSet.from_arcs([(t, t) for t in m.final_orientations]).arcs


@given(convex_polygons(), st.floats(0, 2 * math.pi), st.floats(0.0, 1.0), st.floats(0, 0.8))
@settings(max_examples=30)
def test_image_is_union_of_pointwise_values(verts, s, length, mu):
    m = fence_push_map(verts, D(70), mu)
    arc = ArcSet.from_arcs([(s, s + length)])
    img = m.image(arc)
    pts = np.linspace(s, s + length, 200)
    for th in pts:
        for t in m(th):
            assert img.contains(t, tol=1e-9)


def test_call_is_vectorised_and_deterministic():
    v = [(0, 0), (3, 0), (2.5, 1), (0.2, 1.4)]
    m = fence_push_map(v, D(70), (0.1, 0.4))
    th = np.linspace(0, 2 * math.pi, 50)
    out = m(th)
    assert out.shape == (50,)
    assert list(out) == [m(t) for t in th]
    m2 = fence_push_map(np.array(v, dtype=float), D(70), (0.1, 0.4))
    assert np.array_equal(m.breakpoints, m2.breakpoints) and m.piece_finals == m2.piece_finals


def test_input_errors():
    v = [(0, 0), (1, 0), (0, 1)]
    with pytest.raises(InputError) as e:
        fence_push_map(v, 0.0, 0.1)
    assert e.value.field == "fence_angle"
    with pytest.raises(InputError) as e:
        fence_push_map(v, 1.0, -0.1)
    assert e.value.field == "mu_c"
    with pytest.raises(InputError) as e:
        fence_push_map(v, 1.0, 0.1, support="table")
    assert e.value.field == "support"
    with pytest.raises(InputError) as e:
        fence_push_map(v, 1.0, 0.1, cm=(5, 5))
    assert e.value.field == "cm"


def test_voting_sense_agrees_with_cor_sketch():
    # The map's rotation sense comes from the voting theorem; the COR sketch derives it from the
    # consistent CORs. They must agree for random contacts, fences and friction intervals.
    from primitives.geometry import Disk
    from primitives.mechanics.sketch.factory import cor_sketch
    rng = np.random.default_rng(1)
    for _ in range(40):
        alpha = rng.uniform(0.3, math.pi - 0.3)
        lo = rng.uniform(0, 0.4)
        hi = lo + rng.uniform(0, 0.6)
        c = rng.normal(size=2) * 0.6
        n = fence_normal(alpha)
        if -(c @ n) <= 0:
            c = c - 2 * (c @ n) * n
        a = max(1.0, 1.01 * float(np.linalg.norm(c)))
        m = -c
        psi = math.atan2(n[0] * m[1] - n[1] * m[0], n @ m)
        v = int(voting_sense(psi, alpha, (lo, hi)))
        s = cor_sketch(c, alpha, (lo, hi), Disk(a)).rotation_sense
        assert s in {1: ("ccw",), -1: ("cw",), 0: ("either", "none")}[v], (alpha, lo, hi, c)
    # exactly through the CM at α = 90°: translation only
    s = cor_sketch(np.array([-1.0, 0.0]), math.pi / 2, 0.3, Disk(1.0)).rotation_sense
    assert int(voting_sense(0.0, math.pi / 2, 0.3)) == 0 and s in ("either", "none")


def test_edge_unstable_at_mu0_stable_for_moderate_mu():
    # Hand derivation ("vice versa" of test_flush_stability_changes_with_friction). Triangle with its
    # centroid at the origin and bottom edge on y = −1 from x = tan 0.1 to x = tan 0.5: seen from the CM
    # its ends lie at ψ_a = 0.1, ψ_b = 0.5 rad from its outward normal, so at μ = 0 (φ* = 0 < ψ_a) the
    # foot of the perpendicular misses the edge: unstable. On a 60° fence γ0 = 30° = 0.5236 rad and
    # φ* = min(γ0, atan μ): μ = 0.2 gives φ* = 0.1974 ∈ [0.1, 0.5] (stable); μ = 0.6 gives φ* = γ0 =
    # 0.5236 > 0.5 (unstable again, clockwise).
    xa, xb = math.tan(0.1), math.tan(0.5)
    v = [(xa, -1.0), (xb, -1.0), (-(xa + xb), 2.0)]
    g = fence_geometry(v)
    j = int(np.argmin(np.abs(g.normal_angles - 1.5 * math.pi)))
    assert np.allclose([g.psi_a[j], g.psi_b[j]], [0.1, 0.5])
    finals = lambda mu: set(e for f in fence_push_map(v, D(60), mu).piece_finals for e in f)  # noqa: E731
    assert j not in finals(0.0)
    assert j in finals((0.2, 0.2))
    assert j not in finals((0.6, 0.6))
    assert j in finals((0.0, 0.6))   # the interval holds both regimes


def test_bound_at_a_flush_orientation_is_the_limit_from_the_side_of_its_contact():
    """Where an edge is flush two vertices touch the fence; naming the one the part turns about gives
    the bound for the start exactly there, the limit of the bounds from that vertex's side (the
    push map's worst starts at piece ends and chain phases are taken this way, not 1e-9 inside)."""
    import primitives.fence.alignment as fa
    from primitives.fence.geometry import contact_index, flush_edges

    # a bar with short, unstable end edges: the part turns away from them about either end vertex
    part = [(-2, -0.3), (1.6, -0.3), (2.1, -0.05), (2.1, 0.05), (1.6, 0.3), (-2, 0.3)]
    alpha, mu = math.radians(75), 0.1
    g = fence_geometry(part)
    th = [float(x) for x in fence_push_map(part, alpha, mu).edge_orientations]   # every edge flush
    compared = 0
    for t in th:
        for side in (-1.0, 1.0):
            k = int(contact_index(g, t + side * 1e-4, alpha))
            exact = fa.fence_alignment(part, t, alpha, mu, contact_vertex=k)
            near = [fa.fence_alignment(part, t + side * d, alpha, mu) for d in (1e-4, 1e-6)]
            if not (exact.guaranteed and all(r.guaranteed for r in near)) or exact.exact_max == 0.0:
                continue
            if any(r.contact_vertex != k or r.rotation_sense != exact.rotation_sense for r in near):
                continue
            assert near[0].exact_max <= near[1].exact_max + 1e-9 <= exact.exact_max + 2e-9
            assert exact.exact_max - near[1].exact_max <= 1e-4 * exact.exact_max
            compared += 1
    assert compared >= 2
    # a vertex that does not touch the fence there is refused
    k = int(contact_index(g, th[0] + 1e-4, alpha))
    with pytest.raises(InputError) as ei:
        flush_edges(g, th[0], alpha, contact=(k + 2) % g.n)
    assert ei.value.field == "contact"


def test_min_push_distance_is_the_near_end_minimum_and_bounds_the_arc():
    """Within a one-sense piece the part passes through every start nearer its final edge, so the
    minimum over an arc of starts is the exact minimum from its near end: no start of the arc has a
    smaller exact minimum, and a simulated world never aligns sooner."""
    import primitives.fence.alignment as fa
    from simulator.attack import attack_fence

    part = [(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)]
    alpha, mu = math.radians(75), 0.15
    m = fence_push_map(part, alpha, mu)
    i = next(j for j in range(m.n_pieces) if m.piece_cw[j] != m.piece_ccw[j] and not m.piece_unbounded[j]
             and not m.piece_translation[j])
    b, e = float(m.breakpoints[i]), float(m.piece_ends[i])
    lo, hi = b + 0.3 * (e - b), b + 0.7 * (e - b)
    d = m.min_push_distance(ArcSet.from_arcs([(lo, hi)]))
    near, far = (lo, hi) if m.piece_cw[i] else (hi, lo)
    assert d == pytest.approx(fa.fence_alignment(part, near, alpha, mu).exact_min, rel=1e-12)
    assert d > 0
    for t in np.linspace(lo, hi, 5):
        assert fa.fence_alignment(part, float(t), alpha, mu).exact_min >= d - 1e-9
    bound = fa.fence_alignment(part, far, alpha, mu)
    rep = attack_fence(np.array(part), far, alpha, mu, n=60, seed=3, bound=bound, kind="adversarial",
                       refine_rounds=1, refine_keep=6, refine_size=4)
    assert rep.success and rep.observed["distance_min"] >= d - 1e-9
    # a covered flush orientation makes the bound trivial
    assert m.min_push_distance(ArcSet.from_arcs([(b, hi)])) == 0.0
