"""The plan file's layout as JSON Schema, with its frames and conventions.

``sensorless schema --plan`` prints :func:`plan_json_schema`. The schema is
the machine-readable form of ``docs/plan-schema.md`` (the same keys, frames
and units); :mod:`planner.serialize` writes documents that validate against
it, and :mod:`simulator.plan_data` is the verifier's independent reader of
the same layout.

Conventions (stated in the schema's ``description`` too): lengths in the
part's own units; angles in radians, counter-clockwise positive; points and
geometry in the world frame (the belt's frame for conveyor plans); the part
frame has the centre of mass at the origin, a part-frame point ``p`` lies at
``CM + R(theta) p``; geometry is WKT; an orientation arc is ``[start, end]``
with ``0 <= end - start <= 2 pi`` read counter-clockwise; non-finite numbers
are the strings ``"inf"``, ``"-inf"``, ``"nan"``.

References
----------
.. [1] docs/plan-schema.md (the same layout, for people).
"""
from __future__ import annotations

import copy

__all__ = ["plan_json_schema", "CONVENTIONS"]

CONVENTIONS = (
    "Lengths are in the part's own units ('units' is a label only). Angles are radians, counter-clockwise "
    "positive (scenario files use degrees). Every point and geometry is in the world frame (for conveyor plans "
    "the belt's frame: the belt moves along world +x, so a fixed fence moves along -x in it). The part frame is "
    "part.polygon's, with the centre of mass (CM) at the origin: a pose is the CM's world position and the "
    "orientation theta, and a part-frame point p lies at CM + R(theta) p. Geometry is WKT at full precision. An "
    "orientation arc is [start, end] with 0 <= end - start <= 2 pi, read counter-clockwise; one orientation is "
    "[a, a]. Non-finite numbers are the strings 'inf', '-inf', 'nan'. The declared 'symmetry' is the planner's; "
    "a verifier computes the symmetry from part.polygon and compares orientations modulo 2 pi / k of that.")

_NUM = {"anyOf": [{"type": "number"}, {"enum": ["inf", "-inf", "nan"]}],
        "description": "a number; non-finite as the string 'inf', '-inf' or 'nan'"}
_WKT = {"type": "string", "description": "WKT geometry, world frame"}
_WKT_OR_NULL = {"anyOf": [_WKT, {"type": "null"}]}
_POINT = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
_SEGMENT = {"type": "array", "items": _POINT, "minItems": 2, "maxItems": 2,
            "description": "a segment [[x, y], [x, y]], world frame, its low end first along 'tangent'"}
_ARC = {"type": "array", "items": _NUM, "minItems": 2, "maxItems": 2,
        "description": "orientation arc [start, end], radians, counter-clockwise, 0 <= end - start <= 2 pi"}
_ARCS = {"type": "array", "items": _ARC}

_BELIEF = {
    "type": "object",
    "description": "every possible CM position (world frame) and orientation (radians; ignored for a disk)",
    "required": ["positions", "orientations"],
    "properties": {
        "positions": _WKT,
        "orientations": _ARCS,
        "pieces": {
            "type": "array",
            "description": "after a fence step: each guaranteed final orientation (world frame) with the positions "
                           "possible with that orientation; the belief's positions are their union",
            "items": {"type": "object", "required": ["orientation", "positions"],
                      "properties": {"orientation": _NUM, "positions": _WKT}},
        },
    },
}

_BOUND = {
    "type": "object",
    "description": "a number with its guarantee: guaranteed true means sound for every support distribution and "
                   "every friction in mu_c (a maximum never under-reported, a minimum never over-reported); "
                   "error and direction state the numerical error and its sense",
    "required": ["value", "guaranteed"],
    "properties": {"value": _NUM, "guarantee": {"type": ["string", "null"]}, "guaranteed": {"type": "boolean"},
                   "error": _NUM, "direction": {"type": ["string", "null"]}, "note": {"type": ["string", "null"]}},
}

_FENCE = {
    "type": "object",
    "description": "a fence step's fence (FencePush's Outcome.detail['fence']); every point world frame. The fence "
                   "is a straight segment of zero thickness: its front edge and its two ends touch parts",
    "required": ["frame", "direction", "angle", "normal", "tangent", "front_start", "front_end", "length",
                 "required_length", "travel", "reference", "reference_start", "reference_end"],
    "properties": {
        "frame": {"const": "world"},
        "direction": {"type": "number", "description": "world angle of the fence's motion (radians)"},
        "angle": {"type": "number", "description": "alpha in (0, pi): the front edge's angle to the motion"},
        "normal": dict(_POINT, description="unit normal of the front edge into the parts: the world image of "
                                           "(sin alpha, -cos alpha)"),
        "tangent": dict(_POINT, description="unit vector along the front edge: the world image of "
                                            "(cos alpha, sin alpha)"),
        "front_start": dict(_SEGMENT, description="the front segment when the push starts (low end first along "
                                                  "tangent)"),
        "front_end": dict(_SEGMENT, description="the front segment when the push ends (front_start moved by travel "
                                                "along direction)"),
        "length": {"type": "number", "description": "the front segment's length"},
        "length_source": {"type": "string"},
        "required_length": {"type": "number", "description": "the least length keeping every contact on the fence "
                                                             "through the whole push"},
        "travel": {"type": "number", "description": "the fence's advance (resolved, never null)"},
        "reference": {"type": "string", "description": "the point pusher_path follows: the front segment's midpoint"},
        "reference_start": _POINT,
        "reference_end": _POINT,
        "fence_frame": {"type": "object", "description": "the same fence in the fence frame (the world rotated by "
                                                         "-direction, the fence moving along +x): h0 and "
                                                         "contact_t_range"},
    },
}

_STEP = {
    "type": "object",
    "required": ["object", "family", "params", "pusher_path", "travel", "belief", "bounds"],
    "properties": {
        "object": {"type": "integer", "minimum": 0, "description": "index into 'initial' of the object acted on"},
        "family": {"type": "string", "description": "'fence_push', 'push_aside' or 'spiral_herd'; a verifier "
                                                    "refuses any other family (the file is invalid)"},
        "params": {"type": "object", "description": "the primitive's parameters (radians); travel null means the "
                                                    "least travel guaranteeing the result, resolved in 'travel'"},
        "pusher_path": dict(_WKT_OR_NULL, description="LineString, world frame, traversed at unit speed from its "
                                                      "first point: the pusher point, or for a fence its reference "
                                                      "point (the front segment's midpoint)"),
        "transit": _WKT_OR_NULL,
        "transit_length": _NUM,
        "cost": _NUM,
        "travel": dict(_NUM, description="the pusher's advance during the step (resolved)"),
        "belief": dict(_BELIEF, description="the belief guaranteed after the step"),
        "bounds": {"type": "object", "additionalProperties": _BOUND,
                   "description": "fence_push: max_push_distance, min_push_distance, tangential_drift, max_rotation, "
                                  "required_travel, required_fence_length; push_aside: encounter_max_used, "
                                  "encounter_min_used; spiral_herd: final_radius"},
        "message": {"type": "string"},
        "fence": _FENCE,
        "excluded_orientations": dict(_ARCS, description="world-frame orientation arcs of starts not covered by the "
                                                         "step's guarantee"),
    },
}

_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "sensorless-plan, version 1",
    "description": CONVENTIONS,
    "type": "object",
    "required": ["schema", "version", "success", "status", "part", "mu_c", "initial", "final", "steps"],
    "properties": {
        "schema": {"const": "sensorless-plan"},
        "version": {"const": 1},
        "name": {"type": "string"},
        "units": {"type": "string"},
        "seed": {"type": "integer"},
        "objective": {"enum": ["steps", "travel"]},
        "success": {"type": "boolean"},
        "status": {"type": "string"},
        "message": {"type": "string"},
        "cost": _NUM,
        "travel": _NUM,
        "part": {"description": "the part: its polygon (part frame, CM at the origin) or a disk's radius",
                 "oneOf": [{"type": "object", "required": ["polygon"],
                            "properties": {"polygon": {"type": "array", "items": _POINT, "minItems": 3}}},
                           {"type": "object", "required": ["radius"], "properties": {"radius": {"type": "number"}}}]},
        "mu_c": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2,
                 "description": "[min, max]: the pusher-part friction interval every guarantee covers"},
        "symmetry": {"type": "integer", "minimum": 1, "description": "declared rotational symmetry (not trusted)"},
        "initial": {"type": "array", "items": _BELIEF, "description": "one belief per object before the first step"},
        "final": {"type": "array", "items": _BELIEF, "description": "one belief per object after the last step"},
        "best_measure": {"type": "array"},
        "goal": {"type": "object", "properties": {"positions": _WKT_OR_NULL,
                                                  "orientations": {"anyOf": [_ARCS, {"type": "null"}]},
                                                  "unique_orientation": {"anyOf": [_NUM, {"type": "null"}]}}},
        "workspace": {"type": "object"},
        "pusher_radius": _NUM,
        "steps": {"type": "array", "items": _STEP, "description": "the plan, in execution order"},
        "stats": {"type": "object"},
        "report": {"type": "object"},
        "assumptions": {"type": "array", "items": {"type": "string"},
                        "description": "what the guarantee does not cover"},
        "notes": {"type": "array", "items": {"type": "string"}},
        "part_outline": {"type": ["object", "null"]},
        "layout": {"type": ["object", "null"]},
    },
}


def plan_json_schema() -> dict:
    """The plan file's layout (``sensorless-plan``, version 1) as a JSON Schema (draft 2020-12).

    Returns
    -------
    dict
        A fresh copy; its ``description`` states the units, frames and conventions.

    Examples
    --------
    >>> s = plan_json_schema()
    >>> s["properties"]["schema"]["const"], "radians" in s["description"]
    ('sensorless-plan', True)
    >>> sorted(s["properties"]["steps"]["items"]["properties"]["fence"]["required"])[:3]
    ['angle', 'direction', 'frame']

    References
    ----------
    .. [1] docs/plan-schema.md
    """
    return copy.deepcopy(_SCHEMA)
