"""Soundness attacks: the independent simulator against every guarantee of the primitives.

Tolerances (stated in :mod:`simulator.attack`): a simulated quantity violates
a bound only if it passes it by more than ``SIM_RTOL`` = 1e-4 relative plus
``SIM_ATOL`` times the radius; a simulated COR is outside the sketch only if
it is farther than ``1e-7 a`` from every point the sketch's exact
``contains`` accepts (simulated CORs are accurate to ~1e-10). The tightness
ratios (worst observed / bound) are printed (``pytest -s``) and recorded as
test properties.
"""
from __future__ import annotations

import importlib
import math

import numpy as np
import pytest
import shapely

import primitives.mechanics.sketch as cor_sketch_mod  # noqa: E402
from simulator.attack import (
    SIM_RTOL,
    attack_cor_sketch,
    attack_fence,
    attack_herding,
    attack_push_aside,
    sample_in_region,
)
from simulator.integrate import simulate_point
from simulator.sampling import region, sample_supports

# (contact, edge angle, friction): fence corners, point pushes of a disk (c on the rim, the tangent
# edge alpha = pi/2 - beta), contacts outside the disk, mirrored and counter-clockwise cases.
SKETCH_CASES = [
    ((-math.cos(1.0), math.sin(1.0)), math.pi / 2 - 1.0, 0.3),
    ((-math.cos(0.3), math.sin(0.3)), math.pi / 2 - 0.3, (0.1, 0.5)),
    ((0.0, 1.0), 0.3, 0.5),
    ((-0.5, 0.5), math.pi / 3, (0.1, 0.4)),
    ((-0.7, 0.2), 2.0, 0.25),
    ((0.3, 0.9), 1.2, 1.0),
    ((-1.5, 0.3), math.pi / 2, 0.2),
    ((-0.6, -0.7), 1.9, (0.0, 0.8)),
]


@pytest.fixture(scope="module")
def sketch_attacks():
    out = []
    for i, (c, al, mu) in enumerate(SKETCH_CASES):
        sk = cor_sketch_mod.cor_sketch(c, al, mu)
        out.append(attack_cor_sketch(c, al, mu, 1.0, n=12500, seed=100 + i, sketch=sk))
    return out


@pytest.mark.slow
def test_simulated_cors_lie_in_the_cor_sketch(sketch_attacks):
    """10^5 sampled worlds (8 sketches x 12 500, plus refinement rounds): zero CORs outside."""
    total = 0
    for (c, al, mu), rep in zip(SKETCH_CASES, sketch_attacks):
        total += rep.n_worlds
        assert rep.observed["converged"]
        assert rep.success, (c, al, mu, rep.violations[:2])
        print(f"sketch c={tuple(round(x, 3) for x in c)} alpha={al:.3f} mu={mu}: {rep.n_worlds} worlds, "
              f"modes {rep.observed['modes']}, translations {rep.observed['translations']}")
    assert total >= 100_000


def _certificate_world(c, al, mu_hi, r):
    """A support that makes ``r`` a COR, from the locus's certificate (an *input* world only)."""
    from primitives.geometry import Disk
    from primitives.mechanics.locus.factory import cor_locus

    nu = math.atan(mu_hi)
    phi0 = al - math.pi / 2
    for ph in np.linspace(phi0 - nu, phi0 + nu, 81):
        L = cor_locus(c, (math.cos(ph), math.sin(ph)), Disk(1.0))
        if bool(L.contains(r)):
            cert = L.support_for(r)
            W = np.vstack([cert.points, r[None]])
            P = np.append(cert.loads, cert.cor_mass)
            return W, P
    return None


def test_adversarial_worlds_reach_the_sticking_ends(sketch_attacks, record_property):
    """Adversarial supports come within 2% of the sticking locus's lower end (where the sketch has one).

    Two attackers: the sampled adversarial/refined worlds of the attack, and worlds built from the
    frictionless locus's support certificate for a point 0.1% inside the end (used as initial worlds
    only; the motion is the simulator's own). The closer of the two must be within 2%, and the
    simulated certificate world must stick on the sticking line within the sketch's sticking intervals.
    """
    from simulator.attack import sketch_worlds

    checked = 0
    for (c, al, mu), rep in zip(SKETCH_CASES, sketch_attacks):
        if "stick_low" not in rep.bounds or not math.isfinite(rep.bounds["stick_low"]):
            continue
        low = rep.bounds["stick_low"]
        gap = rep.tightness["stick_low_gap"]
        assert rep.observed["stick_y_min"] >= low - 1e-7   # soundness, again
        mu_hi = mu if np.ndim(mu) == 0 else mu[1]
        r = np.array([c[0], low * (1 - 1e-3) if low < 0 else low * (1 + 1e-3)])
        world = _certificate_world(c, al, mu_hi, r)
        gap_cert = math.inf
        if world is not None:
            m = sketch_worlds(c, al, np.array([mu_hi]), world[0][None], world[1][None])
            sk = cor_sketch_mod.cor_sketch(c, al, mu)
            # the force sits on the cone's edge there: stick, or slip with the COR a hair off the line
            if abs(m.cor[0, 0] - c[0]) <= 1e-6:
                assert any(lo - 1e-7 <= m.cor[0, 1] <= hi + 1e-7 for lo, hi in sk.stick_intervals)
                gap_cert = abs(m.cor[0, 1] - low) / abs(low)
        best = min(gap, gap_cert)
        record_property(f"stick_low_gap_{checked}", float(best))
        print(f"sticking lower end {low:.6g}: sampled worlds reach {rep.observed['stick_y_min']:.6g} "
              f"(gap {100 * gap:.3f}%), certificate world gap {100 * gap_cert:.3f}%")
        assert best <= 0.02, (c, al, mu, rep.observed, rep.bounds)
        checked += 1
    assert checked >= 4


# ------------------------------------------------------------------------------------------- fence
RECT = np.array([(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)])
TRI = np.array([(-1.0, -0.6), (1.2, -0.4), (-0.2, 1.0)])
TRI = TRI - TRI.mean(axis=0)

FENCE_CASES = [("rect", RECT, 0.3, math.pi / 2, 0.2), ("triangle", TRI, 0.5, 1.9, (0.0, 0.4))]


@pytest.mark.slow
@pytest.mark.parametrize("name,part,theta,alpha,mu", FENCE_CASES, ids=[c[0] for c in FENCE_CASES])
def test_fence_alignment_distances_within_bounds(name, part, theta, alpha, mu, record_property):
    fa = importlib.import_module("primitives.fence.alignment")
    bound = fa.fence_alignment(part, theta, alpha, mu)
    if not bound.guaranteed:
        pytest.skip("no finite guarantee for this configuration")
    rep = attack_fence(part, theta, alpha, mu, n=250, seed=7, bound=bound, kind="adversarial",
                       refine_rounds=2, refine_keep=12, refine_size=6)
    assert rep.success, rep.violations[:2]
    assert rep.observed["unaligned"] == 0
    # every simulated part turned by exactly the rotation the bound integrates over
    assert rep.observed["rotation_abs_max"] == pytest.approx(rep.bounds["rotation"], abs=1e-7)
    record_property("tightness_max", float(rep.tightness["max"]))
    record_property("tightness_min", float(rep.tightness["min"]))
    print(f"fence {name}: worst distance {rep.observed['distance_max']:.6g} / exact_max {rep.bounds['max']:.6g} "
          f"= {rep.tightness['max']:.4f}; fastest {rep.observed['distance_min']:.6g} vs exact_min "
          f"{rep.bounds['min']:.6g} (ratio {rep.tightness['min']:.4f})")
    # the worst-case policy worlds reach the exact maximum (the bound is attained, within 1%)
    assert rep.tightness["max"] >= 0.99


SMALL_RECT = [(-0.1, -0.05), (0.1, -0.05), (0.1, 0.05), (-0.1, 0.05)]


@pytest.mark.slow
@pytest.mark.parametrize("part,theta,alpha,mu", [
    (RECT, 0.3, math.pi / 2, 0.2),
    # the case: the 0.2 x 0.1 rectangle at 108.45 deg on a 60 deg fence, mu_c <= 0.25 (footprint bound
    # 0.2331, disk 0.2667; MuJoCo observed 0.1865, this attack reaches about 0.207)
    (SMALL_RECT, math.radians(108.45), math.radians(60), 0.25),
    # a known friction of 0 on a 90 deg fence, the start 1e-4 deg past the unstable equilibrium where the
    # contact corner is level with the CM: a translation at the phase's start (footprint 13.993, disk 14.102;
    # the attack reaches 13.977)
    (RECT, -math.atan(0.5) + math.radians(1e-4), math.pi / 2, 0.0),
], ids=["2x1-rect", "issue-rect-108.45", "2x1-rect-mu0-next-to-translation"])
def test_footprint_alignment_distances_within_bounds(part, theta, alpha, mu, record_property):
    """(4) and (5) against simulations whose supports lie in the part's own footprint: every
    simulated alignment is within [exact_min, footprint_max] (the footprint bound is LP-based and
    integrated with G3-K7, so it gets its own attack)."""
    fa = importlib.import_module("primitives.fence.alignment")
    bound = fa.fence_alignment(part, theta, alpha, mu, support="footprint")
    assert bound.guaranteed and bound.footprint_max <= bound.exact_max
    rep = attack_fence(part, theta, alpha, mu, n=150, seed=11, bound=bound, support="footprint",
                       kind="adversarial", refine_rounds=2, refine_keep=10, refine_size=6)
    assert rep.success, rep.violations[:2]
    assert rep.observed["unaligned"] == 0
    record_property("tightness_footprint_max", float(rep.tightness["max"]))
    print(f"footprint: worst distance {rep.observed['distance_max']:.6g} / footprint_max {rep.bounds['max']:.6g} "
          f"= {rep.tightness['max']:.4f}")
    assert rep.tightness["max"] >= 0.98           # the attack gets near the bound: it can fail


# ------------------------------------------------------------------------------------------- push-aside
@pytest.mark.slow
@pytest.mark.parametrize("beta,mu", [(0.3, 0.25), (0.8, (0.1, 0.5)), (1.3, 0.25)])
def test_push_aside_encounters_within_bounds(beta, mu, record_property):
    pa = importlib.import_module("primitives.disk.push_aside")
    rep = attack_push_aside(beta, mu, 1.0, n=60, seed=3, refine_rounds=1, refine_keep=6, refine_size=4,
                            bound=pa.push_aside_bounds(beta, mu, 1.0))
    assert rep.success, rep.violations[:2]
    assert rep.detail["unfinished"] == 0
    for k, v in rep.tightness.items():
        record_property(k, float(v))
    # the policy worlds reach both encounter bounds and the rotation maximum (pi/2 - beta, sticking)
    assert rep.tightness["encounter_max"] >= 0.98 and rep.tightness["encounter_min"] >= 0.98
    assert rep.tightness["rotation_max"] >= 0.99
    print(f"push-aside beta={beta} mu={mu}: observed {rep.observed}, bounds {rep.bounds}, tightness "
          f"{ {k: round(v, 4) for k, v in rep.tightness.items()} }")


# ------------------------------------------------------------------------------------------- herding
@pytest.mark.slow
def test_spiral_herding_never_loses_the_disk(record_property):
    herding = importlib.import_module("primitives.disk.herding")
    h = herding.SpiralHerd((0.0, 0.0), 4.0, 1.6, 0.25)
    rep = attack_herding(h, 1.0, shapely.Point(0, 0).buffer(2.9), n=6, seed=5)
    assert rep.success, rep.violations[:2]
    assert rep.observed["encounters_max"] >= 2
    assert rep.observed["final_dist_max"] <= rep.bounds["final"] * (1 + SIM_RTOL)
    record_property("tightness_final", float(rep.tightness["final"]))
    print(f"spiral herding: final distance <= {rep.observed['final_dist_max']:.6g} (bound {rep.bounds['final']:.6g}), "
          f"encounters up to {rep.observed['encounters_max']}")


# ------------------------------------------------------------------------------------------- apply(belief)
def _in(geom, pts, tol):
    g = geom.buffer(tol)
    return shapely.contains_xy(g, pts[:, 0], pts[:, 1])


@pytest.mark.slow
def test_push_aside_apply_outcome_contains_simulated_states():
    from primitives.contract import Belief
    from primitives.disk.push_aside import PushAside
    from primitives.geometry import Disk

    belief = Belief.make(Disk(1.0), shapely.box(-0.5, 0.3, 0.5, 0.7), mu_c=0.25)
    prim = PushAside((-4.0, 0.0), 0.0, 10.0)
    out = prim.apply(belief)
    assert out.success, out.message
    rng = np.random.default_rng(21)
    n = 60
    X0 = sample_in_region(rng, belief.positions, n)
    W, P = sample_supports(rng, region(1.0), n, 8, "mixed")
    mu = rng.uniform(0, 0.25, n)
    mu[:2] = (0.0, 0.25)
    path = np.asarray(out.pusher_path.coords)
    r = simulate_point(1.0, path, X0, rng.uniform(0, 2 * math.pi, n), W, P, mu)
    assert r.converged.all() and np.all(r.encounters == 1)
    assert _in(out.belief.positions, r.final_cm, 1e-6).all()
    assert _in(out.swept_region, X0, 1e-9).all()


@pytest.mark.slow
def test_spiral_herd_apply_outcome_contains_simulated_states():
    from primitives.contract import Belief
    from primitives.disk.herding import SpiralHerd
    from primitives.geometry import Disk

    belief = Belief.make(Disk(1.0), shapely.Point(0.5, 0.0).buffer(1.5), mu_c=(0.0, 0.25))
    prim = SpiralHerd((0.0, 0.0), 4.2, 1.6, 0.25)
    out = prim.apply(belief)
    assert out.success, out.message
    rng = np.random.default_rng(22)
    n = 4
    X0 = sample_in_region(rng, belief.positions, n)
    W, P = sample_supports(rng, region(1.0), n, 8, "mixed")
    mu = rng.uniform(0, 0.25, n)
    r = simulate_point(1.0, np.asarray(out.pusher_path.coords), X0, 0.0, W, P, mu, origin=(0.0, 0.0))
    assert _in(out.belief.positions, r.final_cm, 1e-4).all()
    assert np.all(r.max_dist <= 4.2 - 1.0 + 1e-9)


def test_fence_push_apply_outcome_contains_simulated_states():
    """FencePush.apply's outcome against whole simulated pushes by the fence its detail["fence"] states."""
    from primitives.arcs import ArcSet
    from primitives.contract import Belief
    from primitives.fence.push import FencePush
    from simulator.fence import FenceSpec, simulate_fence_push
    from simulator.replay import angle_distance

    belief = Belief.make(TRI, shapely.box(0, 0, 1, 0.5), ArcSet.from_arcs([(0.2, 0.5)]), mu_c=0.2)
    prim = FencePush(direction=0.3, angle=math.pi / 2)
    out = prim.apply(belief)
    assert out.success, out.message
    rec = out.detail["fence"]
    d, al = rec["direction"], rec["angle"]
    c, s_ = math.cos(d), math.sin(d)
    R = np.array([[c, -s_], [s_, c]])
    seg = np.asarray(rec["front_start"]) @ R           # world -> fence frame
    nh, ah = np.array([math.sin(al), -math.cos(al)]), np.array([math.cos(al), math.sin(al)])
    f = FenceSpec(al, float(seg[0] @ nh), float(seg[0] @ ah), float(seg[1] @ ah), rec["travel"])
    assert f.length == pytest.approx(rec["length"]) and rec["length"] >= rec["required_length"]
    rng = np.random.default_rng(23)
    n = 40
    X0 = sample_in_region(rng, belief.positions, n)
    th0 = rng.uniform(0.2, 0.5, n)
    W, P = sample_supports(rng, region(TRI), n, 8, "mixed")
    mu = rng.uniform(0, 0.2, n)
    mu[:2] = (0.0, 0.2)
    run = simulate_fence_push(TRI, X0 @ R, th0 - d, f, W, P, mu)
    assert np.all(run.status == 0) and run.aligned.all() and not run.slid_off.any()
    X = run.final_cm @ R.T
    assert _in(out.belief.positions, X, 1e-6).all()
    assert np.all(angle_distance(run.final_theta + d, out.belief.orientations.intervals()) <= 1e-6)
    assert np.nanmax(run.push_distance) <= out.bounds["max_push_distance"].value * (1 + SIM_RTOL)
    used = np.nanmax(run.contact_span[:, 1]) - np.nanmin(run.contact_span[:, 0])
    assert used <= out.bounds["required_fence_length"].value


# ------------------------------------------------------------------------------------------- slow sweep
@pytest.mark.slow
def test_fence_alignment_large_sweep():
    """1 500 mixed worlds plus refinement on one configuration (vectorised quadrature)."""
    fa = importlib.import_module("primitives.fence.alignment")
    bound = fa.fence_alignment(RECT, 0.3, math.pi / 2, 0.2)
    rep = attack_fence(RECT, 0.3, math.pi / 2, 0.2, n=1500, seed=11, bound=bound, kind="mixed",
                       refine_rounds=1, refine_keep=16, refine_size=8)
    assert rep.success, rep.violations[:2]
    print(f"fence sweep: {rep.n_worlds} worlds, tightness {rep.tightness}")
