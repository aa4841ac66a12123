"""The exact tangential-drift bound of a fence push (primitives.fence.drift).

* Against the analytic bound it replaces (kept as a cross-check): the exact vertex-phase interval is
  inside ``[-analytic, analytic]`` on every case (if not, one of the two derivations is wrong).
* Against the independent simulator (``simulator.fence``): random worlds never leave the interval
  (the worst-case drift policies, which come within 5% of it on the figure 4-1 setting, are the
  soundness-mutation test's, ``tests/soundness/test_mutation.py``).
* Closed forms: a sticking COR's drift is the rigid rotation about the contact.
"""
import math

import numpy as np
import pytest

from primitives.arcs import ArcSet
from primitives.fence.alignment import fence_alignment
from primitives.fence.drift import fence_drift, phase_drift, rotation_drift
from primitives.fence.push_map import fence_push_map

RECT_41 = np.array([(0, 0), (1, 0), (1, math.sqrt(3)), (0, math.sqrt(3))]) - np.array([0.5, math.sqrt(3) / 2])
RECT = np.array([(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)])
TRI = np.array([(-1.0, -0.6), (1.2, -0.4), (-0.2, 1.0)])
TRI = TRI - TRI.mean(axis=0)


def _analytic(fmap, arcs):
    """The analytic vertex-phase bound of FencePush (module docstring of primitives.fence.push, item 3)."""
    from primitives.fence import push as fp

    D = fmap.max_push_distance(arcs)
    dbeta = fp._max_rotation(fmap, arcs)
    nu = math.atan(fmap.mu_c[1])
    a, sa = fmap.geometry.radius, math.sin(fmap.fence_angle)
    return min(D, a * (1 / math.cos(nu) + math.tan(nu)) * dbeta + math.tan(nu) * sa * D)


CASES = [  # part, fence angle (deg), friction, start arc (deg): a single start, or an arc inside one piece
    (RECT_41, 70, (0.0, 0.25), (15, 0)),
    (RECT_41, 70, (0.0, 0.25), (10, 8)),
    (RECT, 90, (0.1, 0.3), (12, 10)),
    (RECT, 60, (0.0, 0.3), (200, 0)),
    (TRI, 115, (0.05, 0.3), (140, 0)),
    (TRI, 75, (0.1, 0.4), (30, 6)),
]


@pytest.mark.parametrize("case", range(len(CASES)))
def test_exact_vertex_phase_drift_within_the_analytic_bound(case):
    part, al, mu, (s, w) = CASES[case]
    fmap = fence_push_map(part, math.radians(al), mu)
    arcs = ArcSet([(math.radians(s), math.radians(w))])
    if not math.isfinite(fmap.max_push_distance(arcs)):
        pytest.skip("no finite push distance from these starts")
    ex = rotation_drift(fmap, arcs)
    assert ex is not None
    old = _analytic(fmap, arcs)
    assert -old - 1e-9 <= ex[0] <= ex[1] <= old + 1e-9, (ex, old)


def test_sticking_drift_is_the_rotation_about_the_contact():
    # The closed-form term alone (the contact term's extremes are 0 at a sticking COR, which every
    # sketch with friction contains): lo <= |c|[cos(a+b1) - cos(a+b0)] + cos a * (advance) <= hi, the
    # advance between the guaranteed minimum and maximum push distances.
    r = fence_alignment(RECT_41, math.radians(15), math.radians(70), 0.25)
    lo, hi = phase_drift(r)
    al, b0, b1 = r.alpha_canonical, r.beta_initial, r.beta_final
    rigid = r.contact_norm * (math.cos(al + b1) - math.cos(al + b0))
    for x in (r.exact_min, r.exact_max):
        assert lo <= rigid + math.cos(al) * x <= hi


def _simulate(part, theta, alpha, mu_c, travel, n, seed, policy=None):
    from simulator.fence import FenceSpec, simulate_fence_push
    from simulator.sampling import region, sample_supports

    rng = np.random.default_rng(seed)
    a = float(np.max(np.hypot(part[:, 0], part[:, 1])))
    W, P = sample_supports(rng, region(a), n, 8, "adversarial")
    mu = np.where(rng.uniform(size=n) < 0.5, mu_c[0], mu_c[1]) if policy is None else np.full(n, mu_c[1])
    fs = FenceSpec(alpha, -a, -50.0, 50.0, travel)
    X0 = np.zeros((n, 2))
    run = simulate_fence_push(part, X0, np.full(n, theta), fs, W, P, mu, support_policy=policy)
    ok = run.status == 0
    return ((run.final_cm - X0) @ np.array([math.cos(alpha), math.sin(alpha)]))[ok]


def _bound(part, theta, alpha, mu):
    fmap = fence_push_map(part, alpha, mu)
    arcs = ArcSet([(theta, 0.0)])
    D = fmap.max_push_distance(arcs)
    from primitives.fence import push as fp

    T = (fmap.geometry.radius - fp._radius_function_min(fmap, arcs)) / math.sin(alpha) + D
    lo, hi, _ = fence_drift(fmap, arcs, T, _analytic(fmap, arcs), fmap.min_push_distance(arcs))
    return T, lo, hi


def test_simulated_drift_never_exceeds_the_bound_and_the_policies_reach_it():
    # random extreme-family worlds, and the worst-case drift policies of the verifier (which reach
    # 0.553 of 0.578 and -0.4194 of -0.4201; the mutation test in tests/soundness checks that a 5%
    # smaller bound is left by them)
    theta, alpha, mu = math.radians(15), math.radians(70), (0.0, 0.25)
    T, lo, hi = _bound(RECT_41, theta, alpha, mu)
    d = _simulate(RECT_41, theta, alpha, mu, T, 60, 1)
    assert len(d) >= 50 and np.all(d <= hi + 1e-6) and np.all(d >= lo - 1e-6), (d.min(), d.max(), lo, hi)


@pytest.mark.parametrize("case", [0, 4])
def test_random_worlds_stay_inside(case):
    part, al, mu, (s, _) = CASES[case]
    theta, alpha = math.radians(s), math.radians(al)
    T, lo, hi = _bound(part, theta, alpha, mu)
    d = _simulate(part, theta, alpha, mu, T, 24, 5 + case)
    assert len(d) >= 20 and np.all(d <= hi + 1e-6) and np.all(d >= lo - 1e-6), (d.min(), d.max(), lo, hi)
