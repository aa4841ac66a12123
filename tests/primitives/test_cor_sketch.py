"""Tests of the COR sketch with contact friction (primitives.mechanics.sketch), section 3 of the paper.

The independent reference is a brute-force sketch: force directions sampled
densely over the cone (sticking CORs) or over the nu interval at the matching
cone edge (slipping CORs), each tested with the closed-form locus and the
consistency rule (kinematic sense and slip direction). Its sampling can only
*miss* CORs, so "brute => sketch" is a hard soundness check; the converse is
checked with a much finer sampling.

Eq. 24 experiment (point pushing a unit disk, single friction value, see
``test_eq24_onset_of_kind_I``). ``beta_I`` is where kind I begins (the tip of
{COR}_{alpha+nu} crosses the sticking line) and ``beta_edge`` where the lower
sticking endpoint starts to come from the cone-edge locus {COR}_{alpha+nu}
instead of an interior force direction (so the tip-line approximation of
section 5.1.1 stops applying), both in degrees:

    mu_c   atan(2 mu_c)   beta_I    beta_edge
    0.10      11.310      11.310     11.351
    0.25      26.565      26.565     27.085
    0.50      45.000      45.000     47.375
    1.00      63.435      63.435     69.527
    2.00      75.964      75.964     85.972

So eq. 24 is exact for the tip crossing (its derivation), but the lower
sticking endpoint leaves the tip line later, by 0.04 to 10 degrees.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from primitives import InputError
from primitives.contract import ErrorDirection
from primitives.geometry import Disk
from primitives.mechanics.locus.disk import DiskLocus, disk_locus_margin
from primitives.mechanics.sketch.disk import KIND_MODES, CORSketch, arc_feasible
from primitives.mechanics.sketch.factory import cor_sketch


# ----------------------------------------------------------------- brute force
def _locus_member_many(r, c, phis, a=1.0):
    f = np.stack([np.cos(phis), np.sin(phis)], 1)
    m = f[:, 0] * c[1] - f[:, 1] * c[0]
    n = np.stack([-f[:, 1], f[:, 0]], 1) * np.sign(m)[:, None]
    d = np.abs(m)
    ok = disk_locus_margin(f @ r, n @ r, d, a) <= 0
    return ok & (d > 0), -np.sign(m)


def _brute(sk, r, K=2001):
    """Consistency rule by sampling: r is possible iff some sampled admissible force makes it a COR."""
    c = sk.contact
    p = float((c - r) @ sk.alpha_hat)
    if p == 0:
        return False
    s = -np.sign(p)                       # sign of omega from the pusher's normal velocity
    dx = r[0] - c[0]
    lo, hi = sk.nu
    if dx == 0:                           # sticking: anywhere in the cone of half-angle nu_max
        phis = np.linspace(sk.phi0 - hi, sk.phi0 + hi, K)
    else:                                 # slipping: the cone edge opposing the slip, nu in the interval
        up = -s * np.sign(dx) > 0
        nus = np.linspace(lo, hi, K)
        phis = sk.phi0 - nus if up else sk.phi0 + nus
    ok, sense = _locus_member_many(r, c, phis, sk.radius)
    return bool(np.any(ok & (sense == s)))


def _disk_push(beta, a=1.0):
    """A point moving along +x pushing a disk: c = a(-cos b, sin b), edge = tangent, alpha = pi/2 - b."""
    return (a * np.array([-math.cos(beta), math.sin(beta)]), math.pi / 2 - beta)


# ----------------------------------------------------------------- basics
def test_friction_cone_sticking_line_and_inputs():
    sk = cor_sketch((-0.5, 0.5), 1.2, 0.25)
    assert sk.mu == (0.0, 0.25)
    assert sk.nu == (0.0, pytest.approx(math.atan(0.25)))
    lo, hi = sk.friction_cone
    assert lo == pytest.approx(1.2 - math.atan(0.25) - math.pi / 2)
    assert hi == pytest.approx(1.2 + math.atan(0.25) - math.pi / 2)
    assert sk.sticking_line_x == -0.5
    assert isinstance(sk, CORSketch)
    with pytest.raises(InputError) as e:
        cor_sketch((-0.5, 0.5), 0.0, 0.25)
    assert e.value.field == "edge_angle"
    with pytest.raises(InputError):
        cor_sketch((-0.5, 0.5), 1.0, -0.1)
    with pytest.raises(InputError):
        cor_sketch((-0.5, 0.5), 1.0, (0.3, 0.1))
    with pytest.raises(InputError):
        cor_sketch((0.0, 0.0), 1.0, 0.1)
    with pytest.raises(AttributeError):
        sk.edge_angle = 1.0


# ----------------------------------------------------------------- grazing contact, eq. 32
@pytest.mark.parametrize("mu", [0.1, 0.25, 0.5, 1.0, 2.0])
@pytest.mark.parametrize("a", [1.0, 2.0])
def test_grazing_sticking_lower_end(mu, a):
    """beta -> pi/2: the lower end of the sticking locus is y = -a min(mu, 1); b_inf = a + |y| (eq. 32)."""
    beta = math.pi / 2 - 1e-6
    c, al = _disk_push(beta, a)
    sk = cor_sketch(c, al, mu, Disk(a))
    y_low, y_high = sk.stick
    # the 1e-6 offset from grazing moves the end by O(1e-6 a)
    assert y_low == pytest.approx(-a * min(mu, 1.0), abs=5e-6 * a)
    b_inf = a - y_low
    assert b_inf == pytest.approx(a * (1 + mu) if mu <= 1 else 2 * a, abs=5e-6 * a)
    assert sk.rotation_sense in ("cw", "either")


def test_sticking_endpoints_exact():
    """Endpoints to 1e-9: just inside is a sticking COR, just outside is not; and they are not above the
    lowest point of densely sampled elementary loci on the sticking line (the union's exact minimum)."""
    for beta, mu in ((0.6, 0.5), (1.0, 0.3), (1.3, 1.0), (0.3, 0.2)):
        c, al = _disk_push(beta)
        sk = cor_sketch(c, al, mu)
        y0, y1 = sk.stick
        eps = 1e-9 * sk.scale
        assert sk._stick_ok([y0 + eps, y1 - eps]).all()
        assert not sk._stick_ok([y0 - eps, y1 + eps]).any()
        # brute: min over sampled cone directions of the locus' lowest point on the line (cw part)
        lo, hi = sk.friction_cone

        def lowest(phi):
            L = sk.locus(phi)
            if L.unbounded or L.sense != -1:
                return math.inf
            ends = [t0 for t0, _ in L.line_intervals((sk.sticking_line_x, 0.0), (0.0, 1.0)) if t0 < c[1]]
            return min(ends) if ends else math.inf

        phis = np.linspace(lo, hi, 401)
        vals = np.array([lowest(p) for p in phis])
        i = int(np.argmin(vals))
        ymin = vals[i]
        if 0 < i < len(phis) - 1:
            res = minimize_scalar(lowest, bounds=(phis[i - 1], phis[i + 1]), method="bounded",
                                  options={"xatol": 1e-12})
            ymin = min(ymin, res.fun)
        assert y0 <= ymin + 1e-12
        assert y0 >= ymin - 1e-8


def test_tipline_approximation_is_above_the_exact_end():
    """Section 3.5: each locus dips slightly below the tip line, so the exact lower end is at or below it."""
    n_applied = 0
    for beta in np.linspace(0.15, 1.3, 12):
        for mu in (0.3, 1.0, 2.0):
            c, al = _disk_push(beta)
            sk = cor_sketch(c, al, (mu, mu))
            tl = sk.stick_tipline_low
            if math.isnan(tl):
                continue
            n_applied += 1
            assert sk.stick[0] <= tl + 1e-12
            assert sk.stick[0] >= tl - 0.2
    assert n_applied > 5


# ----------------------------------------------------------------- kinds A-I
CANONICAL = {   # contact left of the CM, clockwise (figure 3-6 as drawn); found by a scan, kinds stable nearby
    "A": ((-0.53, -0.13), 2.97, 0.1),
    "B": ((-0.09, 0.33), 2.63, 0.3),
    "C": ((-0.24, 0.43), 1.90, 0.1),
    "D": ((-0.62, 0.36), 1.58, 0.5),
    "E": ((-0.65, 0.67), 1.15, 0.3),
    "F": ((-0.10, 0.60), 0.79, 0.1),
    "G": ((-0.92, 0.07), 1.64, 1.0),
    "H": ((-0.33, 0.59), 1.27, 1.0),
    "I": ((-0.32, 0.65), 0.78, 0.5),
}

REFLECTED = [   # (kind, mirrored, ccw, contact, alpha, mu)
    ("A", False, True, (-0.89, -0.23), 1.3, 0.3), ("A", True, False, (0.69, -0.26), 2.9, 0.5),
    ("A", True, True, (0.87, 0.11), 0.81, 0.3), ("B", False, True, (-0.12, -0.95), 0.56, 0.5),
    ("B", True, False, (0.62, -0.69), 2.2, 1.0), ("B", True, True, (0.36, 0.74), 0.77, 0.3),
    ("D", False, True, (-0.82, -0.39), 1.53, 0.3), ("D", True, False, (0.35, -0.88), 1.73, 1.0),
    ("E", True, True, (0.01, 0.45), 1.67, 1.0), ("F", True, False, (0.05, -0.63), 1.29, 0.1),
    ("G", False, True, (-0.62, -0.15), 1.72, 0.5), ("G", True, False, (0.69, -0.22), 1.55, 1.0),
    ("G", True, True, (0.41, 0.23), 1.75, 1.0), ("H", False, True, (-0.37, -0.7), 2.15, 1.0),
    ("H", True, False, (0.45, -0.76), 0.63, 1.0), ("H", True, True, (0.48, 0.35), 2.11, 0.5),
    ("I", False, True, (-0.27, -0.17), 2.1, 0.1), ("I", True, False, (0.47, -0.85), 0.73, 0.5),
    ("I", True, True, (0.26, 0.87), 2.82, 0.5),
]


@pytest.mark.parametrize("kind", sorted(CANONICAL))
def test_each_kind_with_its_modes(kind):
    c, al, mu = CANONICAL[kind]
    sk = cor_sketch(c, al, (mu, mu))
    assert sk.kind == kind
    assert not sk.mirrored and not sk.ccw
    # figure 3-6: A must slip up, B and D stick or slip up, G must stick, H and I stick or slip down
    assert sk.modes == KIND_MODES[kind]
    assert sk.rotation_sense == "cw"
    cp, cm = sk.configurations
    order = "PSOW"
    assert order.index(cp) <= order.index(cm)    # the tip of {COR}_{a+nu} is not left of that of {COR}_{a-nu}


@pytest.mark.parametrize("case", REFLECTED, ids=lambda t: f"{t[0]}-m{int(t[1])}-c{int(t[2])}")
def test_reflected_kinds(case):
    kind, mirrored, ccw, c, al, mu = case
    sk = cor_sketch(c, al, (mu, mu))
    assert (sk.kind, sk.mirrored, sk.ccw) == (kind, mirrored, ccw)
    # a horizontal reflection exchanges slipping up and down; the vertical one does not
    assert sk.modes == sk.expected_modes()


def test_point_pushing_disk_is_G_H_or_I():
    """Section 5: {COR}_{alpha-nu} is wrapped, so the sketch is G, H or I: a sticking locus, no slip up."""
    for beta in np.linspace(0.1, 1.5, 15):
        for mu in (0.1, 0.5, 2.0):
            c, al = _disk_push(beta)
            sk = cor_sketch(c, al, (mu, mu))
            assert sk.kind in ("G", "H", "I")
            assert sk.configurations[1] == "W"
            assert sk.modes["slip_up"] == "impossible"
            assert sk.modes["stick"] in ("possible", "certain")


# ----------------------------------------------------------------- eq. 24
@pytest.mark.parametrize("mu,beta_edge_deg", [(0.1, 11.351), (0.25, 27.085), (0.5, 47.375), (1.0, 69.527),
                                               (2.0, 85.972)])
def test_eq24_onset_of_kind_I(mu, beta_edge_deg):
    def sk(b):
        c, al = _disk_push(b)
        return cor_sketch(c, al, (mu, mu))

    # kind I begins where the tip of {COR}_{alpha+nu} crosses the sticking line: bisection on beta
    lo, hi = 0.02, math.pi / 2 - 0.02
    assert sk(lo).kind != "I" and sk(hi).kind == "I"
    for _ in range(40):
        m = 0.5 * (lo + hi)
        lo, hi = (lo, m) if sk(m).kind == "I" else (m, hi)
    beta_I = math.degrees(hi)
    assert beta_I == pytest.approx(math.degrees(math.atan(2 * mu)), abs=1e-6)

    # the lower sticking endpoint comes from the cone-edge locus only from beta_edge on
    def gap(b):
        s = sk(b)
        iv = s.locus_down.line_intervals((s.sticking_line_x, 0.0), (0.0, 1.0))
        return min(t0 for t0, _ in iv) - s.stick[0]

    be = math.radians(beta_edge_deg)
    assert gap(be - math.radians(0.02)) > 1e-9
    assert gap(be + math.radians(0.02)) <= 1e-9


# ----------------------------------------------------------------- membership vs brute force
def test_membership_against_brute_force():
    rng = np.random.default_rng(1)
    n_in = 0
    for _ in range(60):
        c = rng.uniform(-1.2, 1.2, 2)
        if np.hypot(*c) < 0.1:
            continue
        al = rng.uniform(0.05, math.pi - 0.05)
        mu = tuple(sorted(rng.choice([0.0, 0.05, 0.2, 0.5, 1.0, 2.0], 2)))
        sk = cor_sketch(c, al, mu)
        P = rng.uniform(-3, 3, (40, 2))
        P[:12, 0] = c[0]                     # on the sticking line
        got = sk.contains(P)
        for r, v in zip(P, got):
            b = _brute(sk, r)
            if b:
                assert v, (c, al, mu, r)     # soundness: never miss a sampled possible COR
            elif v:
                assert _brute(sk, r, K=100001), (c, al, mu, r)
        n_in += int(got.sum())
    assert n_in > 100


@settings(max_examples=30)
@given(st.floats(0.05, 1.5), st.floats(0.0, 1.0), st.floats(0.0, 1.5))
def test_membership_property_point_pushing_disk(beta, mu_lo, dmu):
    c, al = _disk_push(beta)
    sk = cor_sketch(c, al, (mu_lo, mu_lo + dmu))
    rng = np.random.default_rng(int(beta * 1e6) % 2 ** 31)
    P = rng.uniform(-2.5, 2.5, (30, 2))
    P[:8, 0] = c[0]
    got = sk.contains(P)
    for r, v in zip(P, got):
        if _brute(sk, r, K=801):
            assert v


def test_contains_scalar_and_stick_consistency():
    c, al = _disk_push(1.0)
    sk = cor_sketch(c, al, 0.3)
    y0, y1 = sk.stick
    assert isinstance(sk.contains((c[0], 0.5 * (y0 + y1))), bool)
    assert sk.contains((c[0], 0.5 * (y0 + y1)))
    assert not sk.contains((c[0], y0 - 1e-6))
    assert not sk.contains(c)                          # the contact itself is never a COR


# ----------------------------------------------------------------- friction interval
def test_union_over_the_friction_interval():
    c, al = _disk_push(1.0)
    s_union = cor_sketch(c, al, (0.0, 0.5))
    rng = np.random.default_rng(0)
    P = rng.uniform(-3, 3, (20000, 2))
    U = s_union.contains(P)
    for mu in (0.0, 0.1, 0.25, 0.4, 0.5):
        s_mu = cor_sketch(c, al, (mu, mu))
        inside = s_mu.contains(P)
        assert np.all(U[inside])
        if s_mu.stick is not None:        # (at mu = 0 the push through the CM only translates)
            lo, hi = s_mu.stick
            ul, uh = s_union.stick
            assert ul <= lo + 1e-12 and uh >= hi - 1e-12
    # witness: a COR possible at mu = 0.1 but not in the paper's sketch at mu_max = 0.5 alone
    s01, s05 = cor_sketch(c, al, (0.1, 0.1)), cor_sketch(c, al, (0.5, 0.5))
    w = np.array([-0.93414013, -0.41820761])
    assert s01.contains(w) and not s05.contains(w) and s_union.contains(w)
    assert _brute(s01, w) and not _brute(s05, w, K=20001)
    assert s01.kinematics(w[None])[1][0] == -1         # it slips down, at the cone edge alpha + nu(0.1)


def test_translation_and_rotation_sense():
    c, al = _disk_push(1.0)
    # mu = 0 is in the interval: the frictionless push through the CM translates the disk (section 5.2.1)
    sk0 = cor_sketch(c, al, 0.3)
    assert sk0.translation_possible and sk0.translation_mode == "slip_down"
    assert sk0.extreme_linear((0.0, 1.0)).value == math.inf
    sk1 = cor_sketch(c, al, (0.05, 0.3))
    assert not sk1.translation_possible
    assert sk1.rotation_sense == "cw"
    assert math.isfinite(sk1.extreme_linear((0.0, 1.0)).value)
    # a contact on the CM's horizontal line, friction cone containing +x: sticking translation
    sk2 = cor_sketch((-1.0, 0.0), 1.2, 1.0)
    assert sk2.translation_mode == "stick"
    # Mason's voting theorem: the pusher's line of motion and the two cone edges vote, two agree, so the
    # sense is unique for any single mu: never "either" in a scan of pushes
    rng = np.random.default_rng(8)
    for _ in range(40):
        cc = rng.uniform(-1.2, 1.2, 2)
        if np.hypot(*cc) < 0.2:
            continue
        s = cor_sketch(cc, rng.uniform(0.1, 3.0), (0.5, 0.5))
        assert s.rotation_sense in ("cw", "ccw", "none")
        if s.stick is not None and s.locus_up.sense == s.locus_down.sense != 0:
            assert s.rotation_sense == ("cw" if s.locus_up.sense < 0 else "ccw")


def test_rotation_sense_either_over_a_friction_interval():
    """Over mu in [0, 1] both senses occur: CORs of each sense, confirmed by the brute-force rule."""
    sk = cor_sketch((-0.48, -0.4), 2.5, (0.0, 1.0))
    assert sk.rotation_sense == "either"
    rng = np.random.default_rng(12)
    P = rng.uniform(-3.5, 3.5, (3000, 2))
    P[:300, 0] = sk.sticking_line_x
    inside = sk.contains(P)
    senses = set()
    for r in P[inside][:400]:
        if _brute(sk, r):
            senses.add(int(sk.kinematics(r[None])[0][0]))
    assert senses == {-1, 1}
    # with a single friction value the voting theorem leaves one sense
    assert cor_sketch((-0.48, -0.4), 2.5, (1.0, 1.0)).rotation_sense in ("cw", "ccw")


def test_slip_geometries():
    c, al = _disk_push(1.0)
    sk = cor_sketch(c, al, (0.1, 0.3))
    assert sk.slip_up.is_empty
    assert not sk.slip_down.is_empty and sk.slip_down.area > 0
    # its points are possible (interior points of the polygon, away from its chord error)
    pts = np.asarray(sk.slip_down.representative_point().coords)
    assert sk.contains(pts[0])
    sk_a = cor_sketch(*CANONICAL["A"][:2], CANONICAL["A"][2])
    assert sk_a.stick is None and sk_a.slip_down.is_empty and not sk_a.slip_up.is_empty


# ----------------------------------------------------------------- extremes
def _brute_extreme(sk, fn, n=400, R=3.0):
    xs = np.linspace(-R, R, n)
    X, Y = np.meshgrid(xs, xs)
    P = np.stack([X.ravel(), Y.ravel()], 1)
    P = P[sk.contains(P)]
    vals = [fn(P)] if len(P) else []
    for lo, hi in sk.stick_intervals:
        ys = np.linspace(max(lo, -1e3), min(hi, 1e3), 2001)
        vals.append(fn(np.stack([np.full_like(ys, sk.sticking_line_x), ys], 1)))
    return max(float(np.max(v)) for v in vals)


@pytest.mark.parametrize("kind", ["A", "C", "E", "G", "I"])
def test_extreme_fence_rate_against_brute_force(kind):
    c, al, mu = CANONICAL[kind]
    sk = cor_sketch(c, al, (0.5 * mu, mu))
    ah = sk.alpha_hat
    cc = sk.contact

    def rate(P):   # fence advance per unit rotation: -((c - r) . alpha_hat) / sin(alpha)
        return -((cc[None, :] - P) @ ah) / math.sin(al)

    ext = sk.extreme(lambda P: -rate(P), maximize=False)     # min of -rate = -(max of rate)
    brute = _brute_extreme(sk, rate)
    ext_max = sk.extreme(rate)
    assert ext_max.value >= brute - 1e-9
    assert ext_max.value <= brute + 0.05
    assert ext.value == pytest.approx(-ext_max.value, rel=1e-6, abs=1e-9)
    assert ext_max.mode in ("stick", "slip_up", "slip_down")
    if ext_max.mode == "stick":
        assert ext_max.point[0] == sk.sticking_line_x


def test_extreme_linear_matches_stick_endpoints():
    c, al = _disk_push(0.6)
    sk = cor_sketch(c, al, (0.4, 0.5))
    lo = sk.extreme_linear((0.0, -1.0))       # the lowest possible COR
    assert lo.value >= -sk.stick[0] - 1e-12
    # the reported endpoint is rounded outward by ~1e-12; just inside it is a possible COR
    assert sk.contains(lo.point + [0.0, 1e-9], line_tol=1e-12)
    hi = sk.extreme_linear((0.0, 1.0), maximize=False)
    assert hi.value <= sk.stick[0] + 1e-12
    assert isinstance(lo.direction, ErrorDirection)


def test_arc_feasible_matches_locus_membership():
    """For a zero-width arc, arc_feasible is exactly membership in {COR}_phi with its sense."""
    rng = np.random.default_rng(4)
    for _ in range(20):
        c = rng.uniform(-1.5, 1.5, 2)
        phi = rng.uniform(-math.pi, math.pi)
        L = DiskLocus(c, (math.cos(phi), math.sin(phi)))
        if L.unbounded:
            continue
        P = rng.uniform(-4, 4, (500, 2))
        got = arc_feasible(P, np.full(500, L.sense), np.full(500, phi), np.full(500, phi), c, 1.0)
        m = L.margin(P)
        clear = np.abs(m) > 1e-9
        assert np.array_equal(got[clear], (m <= 0)[clear])
        # the other sense never
        got2 = arc_feasible(P, np.full(500, -L.sense), np.full(500, phi), np.full(500, phi), c, 1.0)
        assert not got2.any()
