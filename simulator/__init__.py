"""An independent quasi-static pushing simulator that tries to break the guarantees.

It shares no mechanics with :mod:`primitives`: the instantaneous motion is
derived here from the principle of maximum dissipation (Coulomb friction at
every support point, a Coulomb contact at the pusher), integrated with error
control, and driven by sampled concrete worlds (support distributions and
frictions) to attack every bound the primitives report.
"""
from __future__ import annotations

import importlib

_EXPORTS = {
    # instantaneous motion
    "Mode": "quasistatic",
    "Motion": "quasistatic",
    "solve_motion": "quasistatic",
    "cor_of_twist": "quasistatic",
    # integration
    "simulate_fence": "integrate",
    "simulate_point": "integrate",
    "FenceRun": "integrate",
    "PointRun": "integrate",
    # worlds
    "sample_supports": "sampling",
    "region": "sampling",
    # attacks on the bounds
    "attack_cor_sketch": "attack",
    "attack_fence": "attack",
    "attack_push_aside": "attack",
    "attack_herding": "attack",
    "AttackReport": "attack",
    "Violation": "attack",
    # whole plans
    "verify_plan": "replay",
    "replay_trial": "replay",
    "replay_world": "replay",
    "VerifyReport": "replay",
    "animate_plan": "animate",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    mod = _EXPORTS.get(name)
    if mod is None:
        raise AttributeError(f"module 'simulator' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{mod}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return __all__
