"""Push-aside of a disk by a point (section 5): closed forms, exact bounds, the primitive.

Recorded measurements (a = 1; printed by ``python -m pytest -s tests/primitives/test_push_aside.py``)
are summarised in the final report of the module :mod:`primitives.disk.push_aside`.
"""
import math

import numpy as np
import pytest
import shapely
from scipy.integrate import quad

from primitives.contract import Belief, Status
from primitives.disk.push_aside import PushAside, encounter_range, kind_I_onset, neglected_effects, push_aside_bounds
from primitives.disk.rates import BETA_MIN, advance_rate, eq23, rate_table, sketch_rates
from primitives.errors import InputError
from primitives.geometry import Disk

HALF = math.pi / 2


# ----------------------------------------------------------------------------- closed forms, no sketch
def test_eq23_is_integral_of_corrected_eq22():
    # eq. 23 = int_beta^{pi/2} (sin b + (1 + cos^2 b)/sin b) db, computed independently by quad
    for b in (0.05, 0.3, math.pi / 4, 1.2, 1.55):
        v, _ = quad(lambda x: math.sin(x) + (1 + math.cos(x) ** 2) / math.sin(x), b, HALF, epsabs=1e-13)
        assert abs(v - eq23(b)) < 1e-10


def test_eq22_as_printed_is_not_the_derivative_of_eq23():
    # As printed, dx = a dβ sin β + (1 + cos²β)/sin β: for a != 1 the second term does not scale with a
    # (and lacks dβ); the integral of the printed form with a = 2 differs from eq. 23 with a = 2.
    a, b = 2.0, math.pi / 4
    printed, _ = quad(lambda x: a * math.sin(x) + (1 + math.cos(x) ** 2) / math.sin(x), b, HALF)
    corrected, _ = quad(lambda x: a * (math.sin(x) + (1 + math.cos(x) ** 2) / math.sin(x)), b, HALF)
    assert abs(corrected - eq23(b, a)) < 1e-10
    assert abs(printed - eq23(b, a)) > 0.1


def test_tipline_point_gives_corrected_eq22():
    # eq. 20: COR at x = -cos b, y = (sin^2 b - 2)/sin b (unit disk); eq. 19 with tan θ = x/y
    for b in np.linspace(0.1, 1.5, 8):
        r = np.array([[-math.cos(b), (math.sin(b) ** 2 - 2) / math.sin(b)]])
        tan_theta = r[0, 0] / r[0, 1]
        assert abs(tan_theta - math.cos(b) * math.sin(b) / (1 + math.cos(b) ** 2)) < 1e-12  # eq. 21
        assert abs(advance_rate(r, b)[0] - 2 / math.sin(b)) < 1e-12


def test_advance_rate_on_sticking_line_is_distance_to_line_of_motion():
    b = 0.7
    ys = np.linspace(-3, -0.1, 7)
    r = np.stack([np.full_like(ys, -math.cos(b)), ys], axis=1)
    assert np.allclose(advance_rate(r, b), math.sin(b) - ys)


def test_tabulated_integration_reproduces_eq23():
    t = rate_table(0.0, 0.25, "tipline")
    b = np.array([BETA_MIN, 0.01, 0.2, 0.7, 1.3, HALF - 1e-3])
    v, err = t.integral("advance_max", b)
    assert np.all(np.abs(v - eq23(b)) <= err)
    assert np.all(err < 1e-6)
    rot, rerr = t.integral("spin_max", b)
    assert np.all(np.abs(rot - (HALF - b)) <= rerr)


def test_frictionless_translation_closed_form():
    # mu = 0: pure translation along the contact normal (Mason): dx/dβ = a / sin β, x = a ln cot(β/2), no rotation
    b = push_aside_bounds(0.5, 0.0, 2.0)
    exact = 2.0 * math.log(1 / math.tan(0.25))
    assert b.encounter_min <= exact <= b.encounter_max
    assert b.encounter_max - b.encounter_min < 1e-5
    assert b.rotation_max == 0.0 and b.rotation_min == 0.0


@pytest.mark.parametrize("bad", [dict(beta=0.0), dict(beta=2.0), dict(beta=float("nan")), dict(radius=0.0),
                                 dict(radius=-1.0), dict(mu_c=-0.1), dict(mu_c=float("nan")), dict(beta=1e-5)])
def test_bad_input(bad):
    args = dict(beta=0.5, mu_c=0.25, radius=1.0)
    args.update(bad)
    with pytest.raises(InputError):
        push_aside_bounds(**args)


def test_primitive_bad_input():
    with pytest.raises(InputError):
        PushAside((0, float("nan")), 0.0, 1.0)
    with pytest.raises(InputError):
        PushAside((0, 0), 0.0, 0.0)
    with pytest.raises(InputError):
        PushAside((0, 0), float("inf"), 1.0)


# ----------------------------------------------------------------------------- exact bounds (sketch)
BETAS = [0.1, 0.3, math.pi / 4, 1.0, 1.3, 1.5]
MUS = [0.1, 0.25, 0.5, 1.0]


@pytest.mark.parametrize("mu", [0.25, 1.0])
def test_exact_min_le_max_and_rates_positive(mu):
    for b in BETAS:
        r = sketch_rates(b, 0.0, mu)
        assert 0 < r.advance_min <= r.advance_max
        assert r.spin_min <= r.spin_max
        res = push_aside_bounds(b, mu, 1.0)
        assert 0 <= res.encounter_min <= res.encounter_max
        assert 0 <= res.rotation_min <= res.rotation_max


@pytest.mark.parametrize("mu", [(0.0, 0.25), (0.1, 0.5)])
def test_theta_extremes_at_sticking_endpoints(mu):
    # The paper (section 5.1) says the extremes of θ over the whole sketch (slipping loci included) occur at the
    # sticking-locus endpoints. Production rates rely on it; check it with CORSketch.extreme over the whole sketch.
    for b in (0.15, 0.9, 1.45):
        fast = sketch_rates(b, mu[0], mu[1])
        whole = sketch_rates(b, mu[0], mu[1], whole=True)
        assert abs(whole.advance_max - fast.advance_max) < 1e-7, (b, mu, whole, fast)
        assert abs(whole.advance_min - fast.advance_min) < 1e-7, (b, mu, whole, fast)
        # the rotation-rate structure: max exactly 1 (sticking), min from the leftmost COR (0 with mu_lo = 0)
        assert abs(whole.spin_max - fast.spin_max) < 1e-7
        if mu[0] == 0.0:
            assert whole.spin_min < 1e-5
        else:
            assert abs(whole.spin_min - fast.spin_min) < 1e-7


def test_eq23_signed_error_pattern():
    # notes: eq. 23 above the exact maximum for small mu, below it for mu near 1
    rows = []
    for mu in (0.1, 0.25, 0.5, 1.0):
        for b in (0.2, math.pi / 4, 1.2):
            exact, err = rate_table(0.0, mu).integral("advance_max", b)   # the unpadded exact maximum
            e = float(eq23(b) - exact)
            assert abs(e) > err, "the sign must be resolved by the stated quadrature error"
            rows.append((mu, b, e))
    print("\n mu    beta   eq23 - exact_max")
    for mu, b, e in rows:
        print(f" {mu:4.2f}  {b:5.3f}  {e:+.5f}")
    small = [e for mu, b, e in rows if mu <= 0.5]
    big = [e for mu, b, e in rows if mu == 1.0]
    assert all(e > 0 for e in small)     # eq. 23 too high for mu <= 0.5 (sketch I dominates)
    assert all(e < 0 for e in big)       # eq. 23 too low for mu = 1 (only the tip dip remains)


@pytest.mark.parametrize("mu", [0.25, 1.0])
def test_neglected_effects_signs(mu):
    eff = neglected_effects(mu)
    print(f"\n mu={mu}: sketch-I effect {eff['sketch_I']:+.5f}, tip dip {eff['tip_dip']:+.5f}, "
          f"first beta of kind I {eff['beta_I']:.4f} vs eq. 24 atan(2 mu) = {math.atan(2 * mu):.4f}")
    # The dip of the curved tip below the tip line (kinds G, H) makes eq. 23 too low: confirmed for every mu.
    assert eff["tip_dip"] > 0
    # Sketch I makes eq. 23 too high (section 5.1.2): confirmed for mu <= 0.5, REFUTED for mu >= 1, where the
    # lower sticking end in kind I stays on or below the tip line (at grazing both are at y = -a, since
    # y_low = -a min(mu, 1) and the tip line is at -a(1 + cos^2 b)/sin b = -a there).
    if mu <= 0.5:
        assert eff["sketch_I"] > 0
    else:
        assert eff["sketch_I"] <= 1e-9
    # eq. 24: kind I (tip of {COR}_{alpha+nu} left of the sticking line) begins at tan(beta) = 2 mu
    onset = kind_I_onset(mu, tol=1e-4)
    assert abs(onset - math.atan(2 * mu)) < 2e-4


@pytest.mark.parametrize("mu", [0.25, 1.0])
def test_rotation_bounds(mu):
    for b in BETAS:
        res = push_aside_bounds(b, mu, 1.0)
        # sticking is always possible: the maximum is exactly pi/2 - beta (eq. 25 read in radians)
        assert abs(res.rotation_max - (HALF - b)) < 1e-6
        assert res.bounds["rotation_eq25"].guaranteed
        assert res.rotation_min < res.rotation_max
        assert abs(res.eq25_arc_length - (HALF - b)) < 1e-12
    z = push_aside_bounds(0.4, 0.0, 1.0)
    assert z.rotation_max == 0 and z.rotation_min == 0


@pytest.mark.parametrize("mu", [0.1, 0.5, 0.3, pytest.param(0.2, marks=pytest.mark.slow),
                                pytest.param(0.4, marks=pytest.mark.slow)])
def test_interval_contains_endpoint_frictions(mu):
    # the bound over [0.1, 0.5] must contain the bounds at each friction of the interval taken as [mu, mu]:
    # its two ends and interior points (the motion is not monotone in friction; the fast tier takes the ends
    # and the middle)
    b = np.array([0.3, 1.0])
    wlo, whi, wrlo, wrhi = encounter_range(b, (0.1, 0.5), rotation=True)
    nlo, nhi, nrlo, nrhi = encounter_range(b, (mu, mu), rotation=True)
    assert np.all(whi >= nhi - 1e-9), mu
    assert np.all(wlo <= nlo + 1e-9), mu
    # rotations: both are padded quadratures of the same exact maximum pi/2 - beta; within their padding
    assert np.all(wrhi >= nrhi - 1e-6) and np.all(wrhi >= HALF - b - 1e-12), mu
    assert np.all(wrlo <= nrlo + 1e-6), mu
    if mu == 0.3:
        # and the interval is strictly wider than an interior friction alone (so the test can fail)
        assert np.any(whi > nhi + 1e-6) or np.any(wlo < nlo - 1e-6)


def _sample_cor(sk, beta, rng, mode):
    """A possible COR of the sketch picked by a selection rule: a random point of the sticking segment, or a
    random exact member of the sketch (rejection sampling in the down-slipping region's bounding box)."""
    lo, hi = sk.stick
    if mode == "stick" or rng.random() < 0.5:
        y = lo + (hi - lo) * rng.random()
        return np.array([-math.cos(beta), y])
    g = sk.slip_down
    if not g.is_empty:
        x0, y0, x1, y1 = g.bounds
        x0, y0 = max(x0, -60.0), max(y0, -60.0)
        P = rng.uniform([x0, y0], [x1, y1], (400, 2))
        ok = P[sk.contains(P)]
        if len(ok):
            return ok[rng.integers(len(ok))]
    return np.array([-math.cos(beta), lo + (hi - lo) * rng.random()])


def _brute_encounter(beta0, mu, rng, steps=120, mode="any"):
    """Integrate eq. 19 from beta0 to pi/2 with CORs drawn from the sketch (midpoint rule on a graded grid)."""
    from primitives.mechanics.sketch.factory import cor_sketch

    w = np.linspace(math.log(math.tan(beta0 / 2)), 0.0, steps + 1)
    bs = 2 * np.arctan(np.exp(w))
    x = 0.0
    rot = 0.0
    for b0, b1 in zip(bs[:-1], bs[1:]):
        bm = 0.5 * (b0 + b1)
        sk = cor_sketch((-math.cos(bm), math.sin(bm)), HALF - bm, mu, Disk(1.0))
        r = _sample_cor(sk, bm, rng, mode)
        x += advance_rate(r[None, :], bm)[0] * (b1 - b0)
        rot += math.cos(bm) / abs(r[0]) * (b1 - b0)
    return x, rot


def test_brute_force_trajectories_inside_bounds():
    rng = np.random.default_rng(7)
    for beta0, mu in ((0.4, 0.25), (1.0, 0.5), (0.7, 1.0)):
        res = push_aside_bounds(beta0, mu, 1.0)
        for _ in range(1):
            x, rot = _brute_encounter(beta0, mu, rng, steps=40)
            # the midpoint rule with piecewise-constant COR choice is itself a possible motion law up to O(h^2)
            assert res.encounter_min - 1e-3 <= x <= res.encounter_max + 1e-3
            assert res.rotation_min - 1e-3 <= rot <= res.rotation_max + 1e-3


# ----------------------------------------------------------------------------- the primitive
def _belief(poly, mu=0.25, a=1.0):
    return Belief.make(Disk(a), poly, mu_c=mu)


def test_misses_region_is_infeasible():
    b = _belief(shapely.box(0, 5, 2, 6))
    out = PushAside((-3.0, 0.0), 0.0, 10.0).apply(b)
    assert out.status is Status.INFEASIBLE
    assert "does not meet" in out.message


def test_start_inside_a_disk_is_infeasible():
    b = _belief(shapely.box(0, 0, 2, 0.5))
    out = PushAside((0.5, 0.2), 0.0, 10.0).apply(b)
    assert out.status is Status.INFEASIBLE


def test_straddling_region_is_unbounded_with_band():
    b = _belief(shapely.box(2, -0.3, 3, 0.3))
    out = PushAside((-2.0, 0.0), 0.0, 30.0).apply(b)
    assert out.status is Status.UNBOUNDED
    band = out.detail["offending_band"]
    assert any(lo < 0 < hi for lo, hi in band)


def test_stroke_too_short_is_unbounded():
    b = _belief(shapely.box(2, 0.2, 3, 0.6))
    out = PushAside((-2.0, 0.0), 0.0, 5.0).apply(b)
    assert out.status is Status.UNBOUNDED
    assert "may not finish" in out.message


def test_region_contains_brute_force_outcomes():
    rng = np.random.default_rng(3)
    a, mu = 1.0, 0.25
    region = shapely.box(1.0, 0.15, 2.5, 1.6)     # above the stroke line, some centres out of reach (h > a)
    bel = _belief(region, mu, a)
    stroke = PushAside((-2.0, 0.0), 0.0, 30.0)
    out = stroke.apply(bel)
    assert out.status is Status.OK, out.message
    assert out.cost == 30.0
    fin = out.belief.positions
    # untouched centres stay where they are
    assert fin.covers(shapely.box(1.0, 1.01, 2.5, 1.6))
    # met centres: final point from a sampled trajectory
    for _ in range(4):
        s = 1.0 + 1.5 * rng.random()
        h = 0.15 + 0.84 * rng.random()
        beta0 = math.asin(h / a)
        x, _ = _brute_encounter(beta0, mu, rng, steps=30)
        touch = s - math.sqrt(a * a - h * h)
        final = shapely.Point(touch + x, a)
        assert fin.buffer(2e-3).covers(final)
        assert out.swept_region.covers(shapely.Point(s, h))
    # the guaranteed region is much smaller than the initial one in the met band
    assert fin.area < region.area


def test_world_frame_rotated_stroke_and_mirror_side():
    bel = _belief(shapely.box(-0.5, -1.5, 0.5, -0.2), 0.25)    # below a stroke along +y? use direction pi/2
    # stroke along +y at x = 0.8: centres have offset h = -(x - 0.8)... left normal of +y is -x
    p = PushAside((0.8, -6.0), math.pi / 2, 12.0)
    out = p.apply(bel)
    assert out.status is Status.OK, out.message
    # every final centre lies at distance >= a from the stroke line x = 0.8 (or untouched)
    c = np.asarray(shapely.get_coordinates(out.belief.positions))
    assert np.all(np.abs(c[:, 0] - 0.8) >= 1.0 - 1e-6 - 1e-3)


def test_candidates_are_ok():
    bel = _belief(shapely.Point(0, 0).buffer(1.0), 0.25)
    cands = list(PushAside.candidates(bel, n_directions=4))
    assert len(cands) == 8
    ok = [c.apply(bel) for c in cands[:2]]
    assert all(o.status is Status.OK for o in ok), [o.message for o in ok]
    for o in ok:
        assert o.belief.positions.area < bel.positions.area


def test_candidates_with_starts_and_corridor():
    bel = _belief(shapely.box(0, 0.3, 2, 0.8), 0.25)
    c1 = list(PushAside.candidates(bel, directions=[0.0], starts=[(-2.0, 0.0)]))
    assert len(c1) == 1 and c1[0].start == (-2.0, 0.0)
    assert c1[0].apply(bel).status is Status.OK
    corridor = shapely.box(-5, -1, 30, 0.25)
    c2 = list(PushAside.candidates(bel, directions=[0.0, math.pi / 2], corridor=corridor))
    assert c2 and all(corridor.buffer(1e-9).covers(p.pusher_path) for p in c2)


def test_tabulated_integral_against_adaptive_quadrature():
    # independent of the table: scipy quad on the sketch's exact lower sticking end (critical_radius is the
    # same rate, evaluated afresh at every abscissa), split at the kind-I onset tan(beta) = 2 mu
    from primitives.disk.herding import critical_radius

    mu, b0 = 0.25, 0.3
    exact, err = rate_table(0.0, mu).integral("advance_max", b0)
    f = lambda b: float(critical_radius(b, mu, 1.0))
    bI = math.atan(2 * mu)
    q1, e1 = quad(f, b0, bI, epsabs=1e-8, limit=60)
    q2, e2 = quad(f, bI, HALF - 1e-7, epsabs=1e-8, limit=60)
    q = q1 + q2 + 1e-7 * f(HALF - 1e-7)
    assert abs(q - float(exact)) <= float(err) + e1 + e2, (q, float(exact), float(err))


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_used_encounters_are_those_of_the_beliefs_own_extreme_offsets(side):
    # A box of centres at |h| in [0.317, 0.583] (not on a strip edge: strips are 1/96 wide). Every met centre
    # has |h| in that range, so the largest guaranteed encounter is encounter_range's max at the nearest
    # offset (x_max decreases with |h|) and the smallest is its min at the farthest: the stroke's bounds must
    # be exactly those, not the ones at the enclosing strips' edges (looser by up to a strip's width).
    a, mu = 1.0, (0.1, 0.5)
    h_near, h_far = 0.317, 0.583
    lo, hi = sorted((side * h_near, side * h_far))
    out = PushAside((-4.0, 0.0), 0.0, 14.0).apply(_belief(shapely.box(-0.3, lo, 0.3, hi), mu, a))
    assert out.status is Status.OK, out.message
    _, x_max = encounter_range(math.asin(h_near / a), mu, a)
    x_min, _ = encounter_range(math.asin(h_far / a), mu, a)
    assert out.bounds["encounter_max_used"].value == pytest.approx(float(x_max), rel=1e-12)
    assert out.bounds["encounter_min_used"].value == pytest.approx(float(x_min), rel=1e-12)
