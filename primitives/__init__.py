"""Guaranteed pushing primitives and the mechanics they rest on.

The mechanics follow Peshkin & Sanderson, *The Motion of a Pushed, Sliding
Object, Part 2: Contact Friction* (1986); equation numbers in docstrings refer
to that paper. This package knows nothing of :mod:`planner`.

Names are imported lazily so that ``import primitives`` stays cheap.
"""
from __future__ import annotations

import importlib

_EXPORTS = {
    # foundation
    "InputError": "errors",
    "Disk": "geometry",
    "ArcSet": "arcs",
    "Belief": "contract",
    "Outcome": "contract",
    "Bound": "contract",
    "Guarantee": "contract",
    "ErrorDirection": "contract",
    "Status": "contract",
    "Primitive": "contract",
    # COR locus (frictionless) and paper closed forms
    "cor_locus": "locus",
    "CORLocus": "locus",
    "r_tip": "paper",
    "tip_line": "paper",
    "tip_curvature": "paper",
    # COR sketch with contact friction
    "cor_sketch": "sketch",
    "CORSketch": "sketch",
    # fence push (section 4)
    "fence_alignment": "alignment",
    "AlignmentBound": "alignment",
    "fence_push_map": "fence_map",
    "FencePushMap": "fence_map",
    "FencePush": "fence",
    # disk primitives (sections 5 and 6)
    "push_aside_bounds": "push_aside",
    "PushAsideBound": "push_aside",
    "PushAside": "push_aside",
    "critical_radius": "herding",
    "limiting_radius": "herding",
    "herding_radii": "herding",
    "SpiralHerd": "herding",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    mod = _EXPORTS.get(name)
    if mod is None:
        raise AttributeError(f"module 'primitives' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{mod}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return __all__
