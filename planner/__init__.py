"""Sensorless plans: a search over beliefs that composes guaranteed primitives.

Public entry points (imported lazily)::

    from planner import load_scenario, plan
    query = load_scenario("scenarios/fence_orient_rectangle.toml")
    result = plan(query)
"""
from __future__ import annotations

import importlib

_EXPORTS = {
    "plan": "api",
    "load_scenario": "api",
    "PlanQuery": "api",
    "Plan": "api",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    mod = _EXPORTS.get(name)
    if mod is None:
        raise AttributeError(f"module 'planner' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{mod}", __name__), name)
    globals()[name] = value
    return value
