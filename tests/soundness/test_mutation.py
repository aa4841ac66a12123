"""Soundness mutations: each guaranteed number made 5% unsound must be caught by its attack.

For every guaranteed number -- a fence's exact maximum and minimum push distance (disk support), its
footprint maximum, a push-aside encounter's length and the disk's rotation (from
``push_aside_bounds`` and from ``encounter_range``, the path ``PushAside`` uses, whose final positions
are attacked too), a spiral herd's steps and final radius -- the primitive is patched to report the
number 5% on the unsound side (a maximum times 0.95, a minimum times 1.05, a herding step 5% larger,
the herd's lookahead removed) and the same attack that passes on the true number must report a
violation. A control run on the unpatched number must pass (the attack is calibrated, not merely
strict).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import shapely

import primitives.disk.herding as herding
import primitives.disk.push_aside as pa
import primitives.fence.alignment as fa
from simulator.attack import attack_fence, attack_herding, attack_push_aside, attack_push_aside_outcome

RECT = np.array([(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)])
TRI = np.array([(-1.0, -0.6), (1.2, -0.4), (-0.2, 1.0)])
TRI = TRI - TRI.mean(axis=0)
UNSOUND = 0.05


def _scaled(obj, **factors):
    """A copy of a frozen result with some numbers scaled (and its ``bounds`` mapping left as is)."""
    return dataclasses.replace(obj, **{k: getattr(obj, k) * f for k, f in factors.items()})


# ------------------------------------------------------------------------------------------------ fence
FENCE = {
    "exact_max": (TRI, 0.5, 1.9, (0.0, 0.4), "disk", {"exact_max": 1 - UNSOUND}, "distance_max"),
    "exact_min": (TRI, 0.5, 1.9, (0.0, 0.4), "disk", {"exact_min": 1 + UNSOUND}, "distance_min"),
    "footprint_max": (RECT, 0.3, math.pi / 2, 0.2, "footprint", {"footprint_max": 1 - UNSOUND}, "distance_max"),
}


@pytest.mark.parametrize("name", list(FENCE))
def test_fence_mutation_is_caught(name, monkeypatch):
    part, theta, alpha, mu, support, factors, quantity = FENCE[name]
    true = fa.fence_alignment(part, theta, alpha, mu, support=support)
    control = attack_fence(part, theta, alpha, mu, n=40, seed=7, bound=true, support=support, kind="adversarial",
                           refine_rounds=1, refine_keep=6, refine_size=4)
    assert control.success, control.violations[:2]
    real = fa.fence_alignment
    monkeypatch.setattr(fa, "fence_alignment", lambda *a, **k: _scaled(real(*a, **k), **factors))
    bad = fa.fence_alignment(part, theta, alpha, mu, support=support)
    rep = attack_fence(part, theta, alpha, mu, n=40, seed=7, bound=bad, support=support, kind="adversarial",
                       refine_rounds=1, refine_keep=6, refine_size=4)
    assert not rep.success and any(v.quantity == quantity for v in rep.violations), (name, rep.tightness)


# ------------------------------------------------------------------------------------------------ push-aside
BETA, MU_PA = 0.8, (0.1, 0.5)          # mu_min > 0: the minimum rotation is not trivially 0

# The push-aside attacks of a control and of its mutations simulate the same worlds (the same seed, the
# same stroke: its length follows the encounter maximum only beyond 8 radii, and the policies' tables are
# shared): the bound decides the verdict, not the motion. The simulations are deterministic, so each is
# run once per process and handed again to the attacks that ask for it with the same arguments.
_SIMULATED: dict = {}


def _frozen(v):
    if isinstance(v, np.ndarray):
        return ("array", v.shape, v.dtype.str, v.tobytes())
    if isinstance(v, (list, tuple)):
        return tuple(_frozen(x) for x in v)
    if isinstance(v, (int, float, str, bool, type(None))):
        return v
    return ("object", id(v))             # a policy: cached_policy hands the same object for the same tables


@pytest.fixture
def same_simulations(monkeypatch):
    import simulator.attack as attack

    real = attack.simulate_point

    def simulate_point(*args, **kwargs):
        key = (_frozen(args), tuple(sorted((k, _frozen(v)) for k, v in kwargs.items())))
        hit = _SIMULATED.get(key)
        if hit is None:
            hit = _SIMULATED[key] = (real(*args, **kwargs), args, kwargs)   # the arguments keep the ids alive
        return hit[0]

    monkeypatch.setattr(attack, "simulate_point", simulate_point)
PA_CASES = {
    "encounter_max": ({"encounter_max": 1 - UNSOUND}, ("max",)),
    "encounter_min": ({"encounter_min": 1 + UNSOUND}, ("min",)),
    "rotation_max": ({"rotation_max": 1 - UNSOUND}, ("rotation_max",)),
    "rotation_min": ({"rotation_min": 1 + UNSOUND}, ("rotation_min",)),
}


def _pa_attack(bound, objectives):
    return attack_push_aside(BETA, MU_PA, 1.0, n=24, seed=3, refine_rounds=1, refine_keep=4, refine_size=4,
                             bound=bound, policies=objectives)


def _pa_path(path):
    if path == "bounds":
        return pa.push_aside_bounds(BETA, MU_PA, 1.0)
    return pa.encounter_range(BETA, MU_PA, 1.0, rotation=True)


@pytest.mark.parametrize("path", ["bounds", pytest.param("range", marks=pytest.mark.slow)])
def test_push_aside_control_passes_on_both_paths(path, same_simulations):
    assert _pa_attack(_pa_path(path), True).success


def test_push_aside_paths_state_the_same_numbers():
    """The fast tier's control of the ``encounter_range`` path: its four numbers are those of
    ``push_aside_bounds`` or looser (so the attack that passes on the one passes on the other: the stroke's
    length follows the encounter maximum, which is the same), and a 5% unsound mutation of either is not."""
    from simulator.attack import _pa_bounds

    b, r = _pa_bounds(_pa_path("bounds")), _pa_bounds(_pa_path("range"))
    assert r["encounter_max"] == b["encounter_max"]
    assert r["encounter_min"] <= b["encounter_min"] and r["rotation_min"] <= b["rotation_min"]
    assert r["rotation_max"] >= b["rotation_max"]
    for name, (factors, _) in PA_CASES.items():
        bad = r[name] * next(iter(factors.values()))
        assert (bad < b[name]) if name.endswith("max") else (bad > b[name]), name


@pytest.mark.parametrize("name", list(PA_CASES))
def test_push_aside_bounds_mutation_is_caught(name, monkeypatch, same_simulations):
    factors, objectives = PA_CASES[name]
    real = pa.push_aside_bounds
    monkeypatch.setattr(pa, "push_aside_bounds", lambda *a, **k: _scaled(real(*a, **k), **factors))
    rep = _pa_attack(pa.push_aside_bounds(BETA, MU_PA, 1.0), objectives)
    assert not rep.success and any(v.quantity == name for v in rep.violations), (name, rep.tightness)


_RANGE_INDEX = {"encounter_min": 0, "encounter_max": 1, "rotation_min": 2, "rotation_max": 3}


def _mutated_range(real, index, factor):
    def encounter_range(beta0, mu, radius=1.0, rotation=False):
        out = list(real(beta0, mu, radius, rotation=True))
        out[index] = out[index] * factor
        return tuple(out) if rotation else (out[0], out[1])
    return encounter_range


@pytest.mark.parametrize("name", list(PA_CASES))
def test_encounter_range_mutation_is_caught(name, monkeypatch, same_simulations):
    """The path PushAside uses: ``encounter_range`` made 5% unsound, attacked directly."""
    factors, objectives = PA_CASES[name]
    monkeypatch.setattr(pa, "encounter_range", _mutated_range(pa.encounter_range, _RANGE_INDEX[name],
                                                              next(iter(factors.values()))))
    rep = _pa_attack(pa.encounter_range(BETA, MU_PA, 1.0, rotation=True), objectives)
    assert not rep.success and any(v.quantity == name for v in rep.violations), (name, rep.tightness)


def _stroke_outcome():
    """A stroke past a belief whose nearest disk is met at beta ~ 0.3 and farthest at ~0.64 (away from
    head-on, where the per-strip rounding of PushAside is a small fraction of an encounter)."""
    from primitives.contract import Belief
    from primitives.geometry import Disk

    belief = Belief.make(Disk(1.0), shapely.box(-0.3, 0.3, 0.3, 0.6), mu_c=MU_PA)
    prim = pa.PushAside((-4.0, 0.0), 0.0, 12.0)
    out = prim.apply(belief)
    assert out.success, out.message
    return belief, out


@pytest.mark.parametrize("name,factor", [("encounter_max", 1 - UNSOUND), ("encounter_min", 1 + UNSOUND)])
def test_push_aside_outcome_mutation_is_caught(name, factor, monkeypatch, same_simulations):
    """PushAside.apply with ``encounter_range`` 5% unsound: its final positions miss simulated disks."""
    belief, out = _stroke_outcome()
    path = np.asarray(out.pusher_path.coords)
    control = attack_push_aside_outcome(path, 1.0, belief.positions, out.belief.positions, MU_PA, n=12, seed=4)
    assert control.success, control.violations[:2]
    monkeypatch.setattr(pa, "encounter_range", _mutated_range(pa.encounter_range, _RANGE_INDEX[name], factor))
    _, bad = _stroke_outcome()
    rep = attack_push_aside_outcome(path, 1.0, belief.positions, bad.belief.positions, MU_PA, n=12, seed=4)
    assert not rep.success, (name, rep.observed, rep.bounds)


# ------------------------------------------------------------------------------------------------ herding
HERD = ((0.0, 0.0), 12.0, 2.0, (0.0, 0.25))


def _herd_steps():
    h = herding.SpiralHerd(*HERD)
    return attack_herding(h, 1.0, shapely.Point(0, 0).buffer(10.0), trajectories=False)


def test_herding_control_passes():
    rep = _herd_steps()
    assert rep.success, rep.violations[:2]
    assert 0.9 < rep.observed["step_ratio_max"] <= 1.0


def test_herding_step_mutation_is_caught(monkeypatch):
    """Every step of the deployed schedule 5% larger."""
    real = herding.herding_radii

    def larger(*a, **k):
        b = real(*a, **k)
        g = -np.diff(b)
        return np.concatenate([[b[0]], b[0] - np.cumsum((1 + UNSOUND) * g)])

    monkeypatch.setattr(herding, "herding_radii", larger)
    rep = _herd_steps()
    assert not rep.success and any(v.quantity == "herding_step" for v in rep.violations), rep.observed


def test_herding_lookahead_mutation_is_caught(monkeypatch):
    """The schedule built without its lookahead (steps about 10% larger) while encounters still span revolutions."""
    real = herding.herding_radii

    def no_lookahead(*a, **k):
        k["lookahead"] = 0
        return real(*a, **k)

    monkeypatch.setattr(herding, "herding_radii", no_lookahead)
    rep = _herd_steps()
    assert not rep.success and any(v.quantity == "herding_step" for v in rep.violations), rep.observed


def test_herding_final_radius_mutation_is_caught(monkeypatch):
    """SpiralHerd.apply reporting its final radius 5% small."""
    from primitives.contract import Belief, Outcome
    from primitives.geometry import Disk

    belief = Belief.make(Disk(1.0), shapely.Point(0, 0).buffer(10.0), mu_c=(0.0, 0.25))

    def final_bound():
        out = herding.SpiralHerd(*HERD).apply(belief)
        assert out.success, out.message
        return out.bounds["final_radius"].value

    h = herding.SpiralHerd(*HERD)
    ok = attack_herding(h, 1.0, belief.positions, n=6, seed=2, claims=False, bound_final=final_bound())
    assert ok.success, ok.violations[:2]
    real = herding.SpiralHerd.apply

    def smaller(self, b):
        out = real(self, b)
        bounds = dict(out.bounds)
        bounds["final_radius"] = dataclasses.replace(bounds["final_radius"],
                                                     value=(1 - UNSOUND) * bounds["final_radius"].value)
        return Outcome(out.status, out.message, out.belief, out.pusher_path, out.cost, bounds, out.swept_region,
                       out.pusher_swept, out.detail, out.pusher_body)

    monkeypatch.setattr(herding.SpiralHerd, "apply", smaller)
    rep = attack_herding(h, 1.0, belief.positions, n=6, seed=2, claims=False, bound_final=final_bound())
    assert not rep.success and any(v.quantity == "final_radius" for v in rep.violations)


# ------------------------------------------------------------------------------------------------ fence drift
def test_fence_drift_mutation_is_caught(monkeypatch):
    """FencePush's tangential drift (primitives.fence.drift) made 5% small on both sides: the worst-case
    drift policies of the verifier (simulator.policy, drift_max / drift_min) leave it, and not the true one.

    Figure 4-1's setting (1 x sqrt(3) rectangle, 15 deg, 70 deg fence, mu in [0, 0.25]), as fence_align.toml.
    """
    import math

    import primitives.fence.drift as fd
    from primitives.arcs import ArcSet
    from primitives.contract import Belief
    from primitives.fence.push import FencePush, clear_caches
    from primitives.geometry import Polygon
    from simulator.fence import FenceSpec, simulate_fence_push
    from simulator.policy import FencePolicy, cached_policy
    from simulator.sampling import region
    from simulator.shape import part_shape

    rect = np.array([(0, 0), (1, 0), (1, math.sqrt(3)), (0, math.sqrt(3))]) - np.array([0.5, math.sqrt(3) / 2])
    theta, alpha, mu = math.radians(15), math.radians(70), (0.0, 0.25)

    def outcome():
        clear_caches()
        b = Belief.make(Polygon(rect), shapely.Point(0, 0), orientations=ArcSet([(theta, 0.0)]), mu_c=mu)
        out = FencePush(direction=0.0, angle=alpha).apply(b)
        assert out.success, out.message
        return out

    out = outcome()
    T = out.bounds["required_travel"].value
    a = float(np.max(np.hypot(*rect.T)))
    drifts = []
    for objective in ("drift_max", "drift_min"):
        pol = cached_policy(FencePolicy, part_shape(rect), alpha, region(a), mu, objective)
        run = simulate_fence_push(rect, np.zeros((1, 2)), np.array([theta]), FenceSpec(alpha, -a, -50.0, 50.0, T),
                                  np.zeros((1, 3, 2)), np.full((1, 3), 1 / 3), np.array([mu[1]]), support_policy=pol)
        assert run.status[0] == 0, run.reason
        drifts.append(float(run.final_cm[0] @ np.array([math.cos(alpha), math.sin(alpha)])))
    observed = max(abs(d) for d in drifts)
    tol = 1e-6
    assert observed <= out.bounds["tangential_drift"].value + tol
    real = fd.fence_drift
    monkeypatch.setattr(fd, "fence_drift", lambda *a, **k: (lambda r: ((1 - UNSOUND) * r[0], (1 - UNSOUND) * r[1],
                                                                       r[2]))(real(*a, **k)))
    bad = outcome()
    assert observed > bad.bounds["tangential_drift"].value + tol, (drifts, bad.bounds["tangential_drift"].value)
    clear_caches()
