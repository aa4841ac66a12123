"""Adversarial trials: starts, supports and frictions chosen to approach a step's bounds.

An adversarial trial of :func:`simulator.replay.verify_plan` attacks one step:
it starts there, from a state of the belief the plan guarantees before that
step, and its world is chosen, from the step's geometry alone (never from the
plan's numbers or the primitives' code), where the step's guarantees are
hardest to keep:

* **starts** -- a fence step: next to the neighbourhoods of the unstable
  equilibria the plan excludes (just outside them: the slowest covered starts),
  at the ends of the orientation arcs, at the extreme points of the position
  region; a push-aside stroke: the possible position nearest its line (the
  longest encounter) or farthest from it (the shortest); a spiral: the possible
  position farthest from its centre;
* **supports** -- the extreme distributions of the COR locus (two boundary points
  on a line through the CM, or a point mass with the boundary point opposite,
  ``cor-locus-notes.md`` "Exact reduction"), or a state-dependent worst case
  (:mod:`simulator.policy`) that picks, at every instant, the extreme support
  maximising (or minimising) the step's rate;
* **frictions** -- the ends of the interval, or the worst interior point the
  policy found.

The choice is drawn from the trial's own random generator, so a trial is
reproducible from ``(seed, trial)`` alone.
"""
from __future__ import annotations

import math

import numpy as np

from .sampling import sample_supports

__all__ = ["choose"]


def _vertices(geom):
    import shapely

    return np.asarray(shapely.get_coordinates(geom), dtype=float)


def _fence_start(rng, spec, step, belief, obj):
    """Orientation next to an excluded equilibrium or at an arc end; position at an extreme point."""
    desc = {}
    if spec.is_disk:
        obj["X"] = _vertices(belief.positions)[int(rng.integers(len(_vertices(belief.positions))))]
        desc["start"] = "extreme position"
        return desc
    u = rng.uniform()
    if step.excluded and u < 0.6:
        s, e = step.excluded[int(rng.integers(len(step.excluded)))]
        eps = float(10 ** rng.uniform(-9, -6))
        th = e + eps if rng.uniform() < 0.5 else s - eps
        desc["start"] = f"next to an excluded equilibrium (outside by {eps:.2g} rad)"
        obj["theta"] = float(th)
        geom = belief.positions
    elif belief.pieces:
        th, geom = belief.pieces[int(rng.integers(len(belief.pieces)))]
        obj["theta"] = float(th)
        desc["start"] = "a guaranteed final orientation of the previous step"
    else:
        arcs = [a for a in belief.orientations]
        s, e = arcs[int(rng.integers(len(arcs)))]
        if e - s >= 2 * math.pi - 1e-12:
            obj["theta"] = float(rng.uniform(0, 2 * math.pi))
            desc["start"] = "uniform orientation (full circle)"
        else:
            obj["theta"] = float(s if rng.uniform() < 0.5 else e)
            desc["start"] = "an end of an orientation arc"
        geom = belief.positions
    V = _vertices(geom)
    if rng.uniform() < 0.5:
        obj["X"] = V[int(rng.integers(len(V)))]
        desc["position"] = "extreme point"
    return desc


def _line_offsets(path, pts):
    d = path[-1] - path[0]
    L = float(np.hypot(*d))
    u = d / L
    rel = pts - path[0]
    return rel[:, 0] * u[1] * -1 + rel[:, 1] * u[0]


def _point_start(rng, spec, step, belief, obj, objective=None):
    V = _vertices(belief.positions)
    if step.family == "push_aside":
        h = np.abs(_line_offsets(step.pusher_path, V))
        near = objective == "max" if objective is not None else rng.uniform() < 0.7
        j = int(np.argmin(h) if near else np.argmax(h))
        obj["X"] = V[j]
        return {"start": "the possible position nearest the stroke's line" if near else
                "the possible position farthest from the stroke's line"}
    C = np.asarray(step.params.get("center", (0.0, 0.0)), dtype=float)
    j = int(np.argmax(np.hypot(*(V - C).T)))
    obj["X"] = V[j]
    obj["theta"] = float(rng.uniform(0, 2 * math.pi))
    return {"start": "the possible position farthest from the spiral's centre"}


def policy_for(spec, step, objective):
    """The worst-case policy of a step for ``objective`` ("max" or "min"), shared per process."""
    from .policy import FencePolicy, PointPolicy, cached_policy
    from .sampling import region
    from .shape import part_shape

    if step.family == "fence_push":
        if spec.is_disk:
            return None
        disk = step.params.get("support", "disk") != "footprint"
        reg = region(spec.radius) if disk else region(spec.polygon)
        return cached_policy(FencePolicy, part_shape(spec.polygon), float(step.fence.angle), reg,
                             tuple(spec.mu_c), objective)
    return cached_policy(PointPolicy, float(spec.radius), tuple(spec.mu_c), objective)


def choose(rng, spec, si, beliefs, objs, k, reg, cache=None) -> dict:
    """Make the trial's world adversarial for step ``si`` (modifies ``objs`` in place); returns its description.

    Half the adversarial trials of a step get a worst-case policy for its largest number (push
    distance, encounter length), a quarter one for its least, a quarter a fixed extreme support
    (a spiral herd: always fixed extreme supports). A polygon's fence step: 42 % the largest push
    distance, 22 % the least, 6 % each the largest drift along the fence in either direction, 24 %
    a fixed extreme support.
    The fence's support region is the one its bound was computed for (``params["support"]``: the
    circumscribed disk, a superset of the footprint, unless "footprint").
    """
    step = spec.steps[si]
    o = step.object
    obj = objs[o]
    belief = beliefs[o]
    u = rng.uniform()
    objective = "max" if u < 0.5 else "min" if u < 0.75 else None
    if step.family == "fence_push" and not spec.is_disk:
        # a polygon's fence step: its tangential drift is attacked too (either sign)
        # (a drift policy's world costs several times a push-distance one to simulate: few of them)
        objective = ("max" if u < 0.42 else "min" if u < 0.64 else "drift_max" if u < 0.7 else
                     "drift_min" if u < 0.76 else None)
    if step.family == "spiral_herd":
        # a herd's claims along its path are attacked by simulator.attack.attack_herding (the critical
        # condition per revolution); here its worst starts meet fixed extreme supports
        objective = None
    if step.family == "fence_push":
        desc = _fence_start(rng, spec, step, belief, obj)
    else:
        desc = _point_start(rng, spec, step, belief, obj, objective)
    policy = policy_for(spec, step, objective) if objective is not None else None
    W, P = sample_supports(rng, reg, 1, k, "adversarial")
    obj["W"], obj["P"] = W[0], P[0]
    lo, hi = spec.mu_c
    v = rng.uniform()
    obj["mu"] = float(lo if v < 0.4 else hi if v < 0.8 else rng.uniform(lo, hi))
    if policy is not None:
        obj["support"] = f"worst-case policy ({policy.name})"
        desc["policy"] = policy.name
    else:
        obj["support"] = "extreme (certificate family)"
        desc["mu"] = obj["mu"]
    desc.update({"step": int(si), "family": step.family, "support": obj["support"]})
    return {"describe": desc, "policy": policy}
