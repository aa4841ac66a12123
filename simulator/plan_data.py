"""Reading a plan file as plain data, for the replay (``docs/plan-schema.md`` is the reference).

The verifier reads the JSON document itself -- geometry from WKT, arcs as
``[start, end]`` radians counter-clockwise -- and builds nothing from the
planner, so what it checks is what the file states. Every step must be of a
family the simulator executes (``fence_push``, ``push_aside``,
``spiral_herd``); anything else makes the file invalid
(:class:`primitives.errors.InputError`, exit status 2 on the command line),
never a verification result.

Fence steps are executed from their ``fence`` record (front segment at the
start, length, travel); a file without one (written before the record
existed) has its fence reconstructed as the primitive places it -- the front
line just behind the belief's occupancy, advancing the step's travel -- with
an unbounded length, and the reconstruction is listed in
:attr:`PlanSpec.notes`.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["FAMILIES", "BeliefSpec", "FenceRecord", "StepSpec", "GoalSpec", "PlanSpec", "read_plan_data",
           "load_plan_data"]

FAMILIES = ("fence_push", "push_aside", "spiral_herd")
SCHEMA = "sensorless-plan"


def _err(field_, reason):
    from primitives.errors import InputError

    return InputError(field_, reason)


def load_plan_data(plan) -> dict:
    """Plain-data view of a plan: a plan object (``to_json()``), its JSON text, or the parsed dict."""
    if isinstance(plan, dict):
        return plan
    if isinstance(plan, (str, bytes)):
        try:
            return json.loads(plan)
        except json.JSONDecodeError as exc:
            raise _err("(plan)", f"not JSON: {exc}") from None
    if hasattr(plan, "to_json"):
        return json.loads(plan.to_json())
    raise _err("(plan)", f"cannot read a plan from {type(plan).__name__}")


@dataclass(frozen=True)
class BeliefSpec:
    """A guaranteed belief: possible CM positions (world frame) and orientations.

    ``orientations`` are arcs ``(start, end)`` in radians (None for a disk); ``pieces``, when the
    plan states them, ties each final orientation to the positions possible with it.
    """

    positions: Any
    orientations: tuple | None
    pieces: tuple | None = None


@dataclass(frozen=True)
class FenceRecord:
    """A fence push as the plan states it (world frame)."""

    direction: float
    angle: float
    length: float
    travel: float
    front_start: np.ndarray          # (2, 2): low end, high end (along the front edge's tangent)
    stated: bool                     # False: reconstructed for a file without the record
    required_length: float = math.nan

    def fence_frame(self):
        """``(h0, t_lo, t_hi)`` of the front edge at the start, in the fence frame (world rotated by -direction)."""
        c, s = math.cos(self.direction), math.sin(self.direction)
        p = self.front_start @ np.array([[c, -s], [s, c]])         # rotate by -direction
        nh = np.array([math.sin(self.angle), -math.cos(self.angle)])
        ah = np.array([math.cos(self.angle), math.sin(self.angle)])
        t = p @ ah
        lo, hi = (0, 1) if t[0] <= t[1] else (1, 0)
        h0 = float(0.5 * (p[0] @ nh + p[1] @ nh))
        if not math.isfinite(self.length):
            return h0, -math.inf, math.inf
        return h0, float(t[lo]), float(t[hi])


@dataclass(frozen=True)
class StepSpec:
    index: int
    object: int
    family: str
    params: dict
    pusher_path: np.ndarray | None
    belief: BeliefSpec
    bounds: dict
    fence: FenceRecord | None = None
    excluded: tuple = ()


@dataclass(frozen=True)
class GoalSpec:
    """The goal a successful plan claims to reach: positions (world), orientation arcs, or a unique
    orientation (up to the part's symmetry) within ``unique`` radians."""

    positions: Any = None
    orientations: tuple | None = None
    unique: float | None = None


@dataclass(frozen=True)
class PlanSpec:
    """A plan as the verifier reads it."""

    name: str
    polygon: np.ndarray | None
    radius: float | None
    mu_c: tuple
    declared_symmetry: int
    initial: tuple
    steps: tuple
    notes: tuple = field(default_factory=tuple)
    success: bool = True
    goal: GoalSpec = field(default_factory=GoalSpec)

    @property
    def is_disk(self) -> bool:
        return self.radius is not None and self.polygon is None


def _geom(text, where):
    import shapely

    if not isinstance(text, str):
        raise _err(where, "must be WKT text")
    try:
        g = shapely.from_wkt(text)
    except Exception as exc:  # shapely raises GEOSException subclasses
        raise _err(where, f"invalid WKT: {exc}") from None
    if g is None or g.is_empty:
        raise _err(where, "empty geometry")
    return g


def _arcs(val, where):
    if val is None:
        return None
    try:
        arcs = tuple((float(a), float(b)) for a, b in val)
    except (TypeError, ValueError):
        raise _err(where, "must be a list of [start, end] arcs (radians)") from None
    if not all(math.isfinite(a) and math.isfinite(b) for a, b in arcs):
        raise _err(where, "arcs must be finite")
    return arcs


def _belief(d, where, disk):
    if not isinstance(d, dict) or "positions" not in d:
        raise _err(where, "must be a belief {positions, orientations}")
    pos = _geom(d["positions"], f"{where}.positions")
    ori = None if disk else _arcs(d.get("orientations"), f"{where}.orientations")
    pieces = None
    if d.get("pieces") is not None:
        pieces = tuple((float(p["orientation"]), _geom(p["positions"], f"{where}.pieces"))
                       for p in d["pieces"])
    return BeliefSpec(pos, ori, pieces)


def _value(b):
    v = b.get("value") if isinstance(b, dict) else b
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _fence_record(st, where):
    rec = st.get("fence") or (st.get("detail") or {}).get("fence")
    if rec is None:
        return None
    try:
        seg = np.asarray(rec["front_start"], dtype=float)
        length = float(rec["length"]) if rec.get("length") not in (None, "inf") else math.inf
        out = FenceRecord(direction=float(rec["direction"]), angle=float(rec["angle"]), length=length,
                          travel=float(rec["travel"]), front_start=seg, stated=True,
                          required_length=_value(rec.get("required_length", math.nan)))
    except (KeyError, TypeError, ValueError) as exc:
        raise _err(f"{where}.fence", f"malformed fence record: {exc!r}") from None
    if seg.shape != (2, 2) or not np.all(np.isfinite(seg)):
        raise _err(f"{where}.fence.front_start", "must be two finite points [[x, y], [x, y]]")
    if not (0.0 < out.angle < math.pi) or out.travel < 0 or not out.length > 0:
        raise _err(f"{where}.fence", "angle must lie in (0, pi), travel >= 0 and length > 0")
    return out


def _reconstruct_fence(params, bounds, belief_before, radius, where):
    """The fence as FencePush places it: front line just behind the occupancy, unbounded length."""
    import shapely

    d = float(params["direction"])
    al = float(params.get("angle", math.pi / 2))
    nh = np.array([math.sin(al), -math.cos(al)])
    ah = np.array([math.cos(al), math.sin(al)])
    coords = np.asarray(shapely.get_coordinates(belief_before.positions))
    c, s = math.cos(d), math.sin(d)
    Xf = coords @ np.array([[c, -s], [s, c]])
    h0 = float((Xf @ nh).min() - radius)
    travel = params.get("travel")
    T = float(travel) if travel is not None else _value(bounds.get("required_travel", math.nan))
    if not math.isfinite(T):
        raise _err(f"{where}.params.travel", "the fence's travel is neither stated nor given by bounds.required_travel")
    p = h0 * nh
    world = np.array([[c, -s], [s, c]])
    seg = np.stack([world @ (p - ah), world @ (p + ah)])
    return FenceRecord(direction=d, angle=al, length=math.inf, travel=T, front_start=seg, stated=False)


def read_plan_data(data) -> PlanSpec:
    """Validate a plan document and read it into a :class:`PlanSpec`.

    Raises
    ------
    primitives.errors.InputError
        If the document is not a plan, a step is of a family the simulator does not execute, or a
        field the replay needs is missing or malformed.
    """
    data = load_plan_data(data)
    if not isinstance(data, dict) or data.get("schema") != SCHEMA:
        raise _err("schema", f"not a {SCHEMA} document")
    if data.get("version") != 1:
        raise _err("version", f"unsupported plan version {data.get('version')!r}; this verifier reads 1")
    part = data.get("part") or {}
    polygon = radius = None
    if "radius" in part:
        radius = float(part["radius"])
        if not (radius > 0 and math.isfinite(radius)):
            raise _err("part.radius", "must be a positive number")
    elif "polygon" in part:
        from .shape import polygon_ccw

        polygon = np.asarray(part["polygon"], dtype=float)
        polygon_ccw(polygon)            # validates
        radius = float(np.max(np.hypot(polygon[:, 0], polygon[:, 1])))
    else:
        raise _err("part", "must give a polygon or a radius")
    try:
        lo, hi = (float(x) for x in data["mu_c"])
    except (KeyError, TypeError, ValueError):
        raise _err("mu_c", "must be [min, max]") from None
    if not (0 <= lo <= hi and math.isfinite(hi)):
        raise _err("mu_c", f"must satisfy 0 <= min <= max, got {[lo, hi]}")
    disk = polygon is None
    initial = data.get("initial")
    if not initial:
        raise _err("initial", "the plan states no initial belief")
    init = tuple(_belief(b, f"initial[{i}]", disk) for i, b in enumerate(initial))
    steps_in = data.get("steps")
    if not steps_in:
        raise _err("steps", "the plan has no steps to verify")
    notes = []
    before = list(init)
    steps = []
    for i, st in enumerate(steps_in):
        where = f"steps[{i}]"
        if not isinstance(st, dict):
            raise _err(where, "must be an object")
        fam = st.get("family")
        if fam not in FAMILIES:
            raise _err(f"{where}.family", f"unknown primitive family {fam!r}; the simulator executes {list(FAMILIES)}")
        try:
            obj = int(st.get("object", 0))
        except (TypeError, ValueError):
            raise _err(f"{where}.object", "must be an integer") from None
        if not 0 <= obj < len(init):
            raise _err(f"{where}.object", f"no object {obj} in the plan ({len(init)} objects)")
        params = dict(st.get("params") or {})
        bounds = {k: _value(v) for k, v in (st.get("bounds") or {}).items()}
        belief = _belief(st.get("belief"), f"{where}.belief", disk)
        path = None
        if st.get("pusher_path") is not None:
            path = np.asarray(_geom(st["pusher_path"], f"{where}.pusher_path").coords, dtype=float)
        fence = None
        if fam == "fence_push":
            if "direction" not in params:
                raise _err(f"{where}.params.direction", "a fence step must state its direction")
            fence = _fence_record(st, where)
            if fence is None:
                fence = _reconstruct_fence(params, st.get("bounds") or {}, before[obj], radius, where)
                notes.append(f"step {i}: no fence record in the file; fence reconstructed from the belief "
                             f"(front line behind the occupancy, travel {fence.travel:.6g}, unbounded length)")
        elif path is None or len(path) < 2:
            raise _err(f"{where}.pusher_path", f"a {fam} step must state its pusher path")
        excl = st.get("excluded_orientations")
        if excl is None:
            excl = (st.get("detail") or {}).get("excluded_orientations")
        excluded = _arcs(excl, f"{where}.excluded_orientations") or ()
        if not excluded and "excluded_orientations" in bounds and bounds["excluded_orientations"] > 0:
            notes.append(f"step {i}: the plan excludes orientations but does not list them; "
                         "starts are not kept out of them")
        steps.append(StepSpec(i, obj, fam, params, path, belief, bounds, fence, excluded))
        before[obj] = belief
    g = data.get("goal") or {}
    goal = GoalSpec(positions=_geom(g["positions"], "goal.positions") if g.get("positions") else None,
                    orientations=None if disk else _arcs(g.get("orientations"), "goal.orientations"),
                    unique=None if disk or g.get("unique_orientation") is None else float(g["unique_orientation"]))
    return PlanSpec(name=str(data.get("name", "")), polygon=polygon, radius=radius, mu_c=(lo, hi),
                    declared_symmetry=int(data.get("symmetry", 1) or 1), initial=init, steps=tuple(steps),
                    notes=tuple(notes), success=bool(data.get("success", True)), goal=goal)
