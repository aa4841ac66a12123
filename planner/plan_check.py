"""Plan files are validated like scenarios: one function, :func:`check_plan`, used by ``show`` and ``verify``.

A plan file is input like any other: it may be truncated, hand-edited or
hostile. Before a plan is shown or verified, :func:`check_plan` checks

* the file: a regular UTF-8 file within the limits of :mod:`planner.limits`, JSON;
* the schema: ``schema = "sensorless-plan"``, a supported ``version``, every
  required key with the right type, finite numbers (``"inf"`` only for the
  cost and travel of a plan without success, and for unbounded bounds),
  at most :data:`~planner.limits.MAX_STEPS` steps;
* the geometry: the part a simple polygon (at most
  :data:`~planner.limits.MAX_VERTICES` vertices) with its CM inside, or a disk; the
  friction interval; the declared symmetry, verified against the polygon
  (:func:`primitives.geometry.check_symmetry`); every WKT geometry parses, is
  valid and finite;
* the families: each step's family is known and its parameters are complete
  and valid (the primitive is rebuilt from them);
* the beliefs: each step, applied to the belief before it (the initial belief
  or the object's previous step), gives an outcome whose guaranteed belief the
  step's stored belief contains; the plan's final beliefs are its last steps'
  beliefs; a successful plan's final beliefs lie in its goal; the plan's cost
  and travel are the sums of its steps'.

Whatever fails is an :class:`~primitives.errors.InputError` naming the file,
the field path (``steps[2].params.angle``) and the reason: exit 2, not a
verification result.

Examples
--------
>>> import json
>>> check_plan({"schema": "sensorless-plan", "version": 99}, "p.json")
Traceback (most recent call last):
...
primitives.errors.InputError: p.json: version: unsupported plan version 99; this build reads 1
"""
from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

import shapely
from shapely.errors import GEOSException

from primitives.arcs import ArcSet
from primitives.contract import Belief, Bound, ErrorDirection, Guarantee
from primitives.errors import InputError
from primitives.geometry import Disk, as_polygon, check_mu, check_symmetry

from .families import FAMILIES
from .limits import MAX_STEPS, MAX_TRIALS, MAX_VERTICES, check_nesting, read_text_file
from .serialize import SCHEMA, VERSION

__all__ = ["check_plan", "check_plan_text", "read_checked_plan", "check_verify_request", "StepCheck"]

_MAX_PLAN_NUMBER = 1e12  # a plan's numbers: the scenario's (planner.limits.MAX_MAGNITUDE) and what they make
_STATUSES = ("success", "no_plan", "node_limit", "time_limit", "depth_limit", "replan_limit")


@dataclasses.dataclass(frozen=True)
class StepCheck:
    """What the recomputation of one step found (for the summary)."""

    fence_length: float | None = None
    required_fence_length: float | None = None


class _Ctx:
    def __init__(self, source: str | None):
        self.source = source

    def fail(self, field: str, reason: str):
        raise InputError(field, reason, self.source)


# ------------------------------------------------------------------ atoms
def _obj(ctx, d, field, keys=()) -> dict:
    if not isinstance(d, dict):
        ctx.fail(field or "(top level)", f"must be a JSON object, got {_kind(d)}")
    for k in keys:
        if k not in d:
            ctx.fail(f"{field}.{k}" if field else k, "required key is missing")
    return d


def _kind(v) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "true/false", type(None): "null"}.get(
        type(v), f"the number {v!r}" if isinstance(v, (int, float)) else type(v).__name__)


def _num(ctx, v, field, allow_inf: bool = False, lo: float | None = None) -> float:
    if isinstance(v, str) and allow_inf and v == "inf":
        return math.inf
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        ctx.fail(field, f"must be a number, got {_kind(v)}")
    x = float(v)
    if not math.isfinite(x):
        ctx.fail(field, f"must be a finite number, got {v!r}")
    if abs(x) > _MAX_PLAN_NUMBER:
        ctx.fail(field, f"{x:g} is beyond the limit of {_MAX_PLAN_NUMBER:g} in magnitude")
    if lo is not None and x < lo:
        ctx.fail(field, f"must be at least {lo:g}, got {x:g}")
    return x


def _int(ctx, v, field, lo: int, hi: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        ctx.fail(field, f"must be an integer from {lo} to {hi}, got {_kind(v)}")
    return v


def _str(ctx, v, field) -> str:
    if not isinstance(v, str):
        ctx.fail(field, f"must be a string, got {_kind(v)}")
    return v


def _geom(ctx, v, field, kinds: tuple[str, ...] | None = None, nullable: bool = False):
    if v is None and nullable:
        return None
    if not isinstance(v, str):
        ctx.fail(field, f"must be a WKT geometry string, got {_kind(v)}")
    try:
        g = shapely.from_wkt(v)
    except (GEOSException, ValueError, TypeError) as exc:
        ctx.fail(field, f"not a valid WKT geometry ({' '.join(str(exc).split())[:120]})")
    if g is None or g.is_empty:
        ctx.fail(field, "geometry is empty")
    if kinds is not None and g.geom_type not in kinds:
        ctx.fail(field, f"must be a {' or '.join(kinds)}, got a {g.geom_type}")
    coords = shapely.get_coordinates(g)
    if len(coords) > 50 * MAX_VERTICES:
        ctx.fail(field, f"has {len(coords)} vertices; the limit is {50 * MAX_VERTICES}")
    if not all(math.isfinite(float(x)) for x in coords.ravel()):
        ctx.fail(field, "geometry has non-finite coordinates")
    if coords.size and float(abs(coords).max()) > _MAX_PLAN_NUMBER:
        ctx.fail(field, f"coordinates beyond the limit of {_MAX_PLAN_NUMBER:g} in magnitude")
    if not g.is_valid:
        ctx.fail(field, f"geometry is not valid ({shapely.is_valid_reason(g)})")
    return g


def _arcs(ctx, v, field) -> ArcSet:
    if not isinstance(v, list) or not v:
        ctx.fail(field, "must be a non-empty list of [start, end] arcs (radians)")
    if len(v) > 100 * MAX_VERTICES:
        ctx.fail(field, f"has {len(v)} arcs; the limit is {100 * MAX_VERTICES}")
    pairs = []
    for i, a in enumerate(v):
        if not isinstance(a, list) or len(a) != 2:
            ctx.fail(f"{field}[{i}]", "must be a [start, end] pair")
        lo, hi = (_num(ctx, x, f"{field}[{i}]") for x in a)
        if hi < lo or hi - lo > 2 * math.pi + 1e-9 or abs(lo) > 1e3:
            ctx.fail(f"{field}[{i}]", f"not an arc: [{math.degrees(lo):.6g}°, {math.degrees(hi):.6g}°]")
        pairs.append((lo, hi))
    return ArcSet.from_arcs(pairs)


# ------------------------------------------------------------------ parts of the document
def _part(ctx, d):
    p = _obj(ctx, d.get("part"), "part")
    if "radius" in p:
        return Disk(_num(ctx, p["radius"], "part.radius", lo=1e-300))
    if "polygon" not in p:
        ctx.fail("part", "needs polygon or radius")
    verts = p["polygon"]
    if not isinstance(verts, list) or len(verts) > MAX_VERTICES:
        ctx.fail("part.polygon", f"must be a list of at most {MAX_VERTICES} [x, y] vertices")
    for i, v in enumerate(verts):
        if not isinstance(v, list) or len(v) != 2:
            ctx.fail(f"part.polygon[{i}]", "must be an [x, y] pair")
        for x in v:
            _num(ctx, x, f"part.polygon[{i}]")
    try:
        poly = as_polygon(verts, "part.polygon")
    except InputError as exc:
        raise exc.with_source(ctx.source) from None
    if not poly.covers(shapely.Point(0, 0)):
        ctx.fail("part.polygon", "the centre of mass (the origin of the part's frame) lies outside the part")
    return poly


def _belief(ctx, d, field, shape, mu, sym) -> Belief:
    _obj(ctx, d, field, ("positions",) if isinstance(shape, Disk) else ("positions", "orientations"))
    pos = _geom(ctx, d["positions"], f"{field}.positions")
    orient = ArcSet.full() if isinstance(shape, Disk) else _arcs(ctx, d["orientations"], f"{field}.orientations")
    return Belief(shape, pos, orient, mu, sym)


def _bounds(ctx, d, field) -> dict[str, Bound]:
    _obj(ctx, d, field)
    out = {}
    for k, v in d.items():
        f = f"{field}.{k}"
        _obj(ctx, v, f, ("value", "guarantee", "guaranteed"))
        val = _num(ctx, v["value"], f + ".value", allow_inf=True)
        try:
            g = Guarantee(v["guarantee"])
            di = ErrorDirection(v.get("direction", "exact"))
        except ValueError:
            ctx.fail(f, "unknown guarantee or error direction")
        if not isinstance(v["guaranteed"], bool):
            ctx.fail(f + ".guaranteed", "must be true or false")
        out[k] = Bound(val, g, v["guaranteed"], _num(ctx, v.get("error", 0.0), f + ".error", lo=0.0), di,
                       _str(ctx, v.get("note", ""), f + ".note"))
    return out


def _primitive(ctx, fam: str, params, field):
    """Rebuild the step's primitive from its family and parameters (complete and valid)."""
    spec = FAMILIES.get(fam)
    if spec is None:
        ctx.fail(f"{field}.family", f"unknown primitive family {fam!r}; known: {sorted(FAMILIES)}")
    try:
        cls = spec.load()
    except InputError as exc:
        ctx.fail(f"{field}.family", exc.reason)
    _obj(ctx, params, f"{field}.params")
    if dataclasses.is_dataclass(cls):
        fields_ = {f.name: f for f in dataclasses.fields(cls) if f.init}
        for k in params:
            if k not in fields_:
                ctx.fail(f"{field}.params.{k}", f"not a parameter of {fam}; it takes {sorted(fields_)}")
        for name in fields_:
            if name not in params:
                ctx.fail(f"{field}.params.{name}", "required parameter is missing (a plan records every parameter)")
    _param_types(ctx, cls, params, field)
    kw = {k: (tuple(tuple(x) if isinstance(x, list) else x for x in v) if isinstance(v, list) else v)
          for k, v in params.items()}
    for k, v in params.items():
        if isinstance(v, float) and not math.isfinite(v):
            ctx.fail(f"{field}.params.{k}", f"must be finite, got {v!r}")
    try:
        make = getattr(cls, "from_params", None)
        return make(kw) if callable(make) else cls(**kw)
    except InputError as exc:
        ctx.fail(f"{field}.params.{exc.field}", exc.reason)
    except (TypeError, ValueError) as exc:
        ctx.fail(f"{field}.params", f"cannot rebuild the {fam} primitive ({' '.join(str(exc).split())[:160]})")


def _accepts(tp, v) -> bool | None:
    """Whether ``v`` (a JSON value) fits the annotation ``tp``; None where the annotation is not understood."""
    import types
    import typing

    origin = typing.get_origin(tp)
    if tp is typing.Any:
        return True
    if origin in (typing.Union, getattr(types, "UnionType", ())):
        answers = [_accepts(a, v) for a in typing.get_args(tp)]
        return True if any(a is True for a in answers) else (None if None in answers else False)
    if tp is type(None):
        return v is None
    if tp is float:
        return isinstance(v, (int, float)) and not isinstance(v, bool)
    if tp is int:
        return isinstance(v, int) and not isinstance(v, bool)
    if tp is str:
        return isinstance(v, str)
    if tp is bool:
        return isinstance(v, bool)
    if origin in (tuple, list) or tp in (tuple, list):
        if not isinstance(v, list):
            return False
        args = [a for a in typing.get_args(tp) if a is not Ellipsis]
        if not args:
            return True
        if origin is tuple and Ellipsis not in typing.get_args(tp) and len(args) != len(v):
            return False
        checks = [_accepts(args[i] if origin is tuple and Ellipsis not in typing.get_args(tp) else args[0], x)
                  for i, x in enumerate(v)]
        return False if False in checks else (None if None in checks else True)
    return None


def _param_types(ctx, cls, params, field):
    """Each parameter's JSON value against the primitive's field annotation (where it is a plain type)."""
    import typing

    try:
        hints = typing.get_type_hints(cls)
    except Exception:  # noqa: BLE001 - annotations that do not evaluate: the constructor still checks
        return
    for k, v in params.items():
        if k in hints and _accepts(hints[k], v) is False:
            ctx.fail(f"{field}.params.{k}", f"must be {getattr(hints[k], '__name__', None) or hints[k]}, "
                                            f"got {_kind(v)}")


def _tol(b: Belief) -> float:
    x0, y0, x1, y1 = b.positions.bounds
    return 1e-7 * max(1.0, b.radius, abs(x0), abs(y0), abs(x1), abs(y1))


def _recompute(ctx, prim, before: Belief, stored: Belief, field) -> StepCheck:
    try:
        out = prim.apply(before)
    except InputError as exc:
        ctx.fail(f"{field}.params", f"the primitive rejects the belief before it: {exc.reason}")
    if not out.success:
        ctx.fail(field, f"the step has no guaranteed outcome from the belief before it ({out.status.value}: "
                        f"{out.message})")
    if not stored.covers(out.belief, tol=_tol(out.belief)):
        ctx.fail(f"{field}.belief", "does not contain the guaranteed outcome of the step applied to the belief "
                                    "before it (the plan was changed, or made by another version)")
    length = out.detail.get("fence_length") if isinstance(out.detail, dict) else None
    if length is None:
        return StepCheck()
    # a fence of unstated length is planned 0.5 R longer than it needs (primitives.fence.push)
    given = getattr(prim, "fence_length", None)
    need = float(length) if given is not None else max(float(length) - 0.5 * before.radius, 0.0)
    return StepCheck(fence_length=float(length), required_fence_length=need)


def _same_belief(a: Belief, b: Belief) -> bool:
    t = _tol(a)
    return a.covers(b, tol=t) and b.covers(a, tol=t)


# ------------------------------------------------------------------ the check
def check_plan(d: Any, source: str | None = None, recompute: bool = True, progress=None):
    """Validate a plan document (a parsed plan file) and return ``(plan, step_checks)``.

    Parameters
    ----------
    d : object
        The parsed JSON document.
    source : str, optional
        The file, for the messages.
    recompute : bool
        Re-apply each step to the belief before it (the belief-consistency check).
    progress : callable, optional
        Called as ``progress(i, n)`` before step ``i`` of ``n`` is re-applied.

    Returns
    -------
    (planner.result.Plan, list of StepCheck)

    Raises
    ------
    InputError
        Naming ``source``, the field path and the reason.
    """
    from .result import Plan

    ctx = _Ctx(source)
    _obj(ctx, d, "", ("schema", "version"))
    if d.get("schema") != SCHEMA:
        ctx.fail("schema", f"not a {SCHEMA} document (schema {d.get('schema')!r})")
    if d.get("version") != VERSION:
        ctx.fail("version", f"unsupported plan version {d.get('version')!r}; this build reads {VERSION}")
    _obj(ctx, d, "", ("objective", "success", "status", "message", "cost", "travel", "part", "mu_c", "symmetry",
                      "initial", "final", "goal", "workspace", "steps"))
    shape = _part(ctx, d)
    mu_raw = d["mu_c"]
    if not isinstance(mu_raw, list) or len(mu_raw) != 2:
        ctx.fail("mu_c", "must be a [min, max] pair")
    try:
        mu = check_mu(tuple(_num(ctx, x, f"mu_c[{i}]") for i, x in enumerate(mu_raw)))
    except InputError as exc:
        ctx.fail("mu_c", exc.reason)
    from primitives.geometry import MAX_SYMMETRY

    sym = _int(ctx, d["symmetry"], "symmetry", 1, MAX_SYMMETRY)
    if not isinstance(shape, Disk) and sym > 1:
        try:
            check_symmetry(shape, sym, "symmetry")
        except InputError as exc:
            ctx.fail("symmetry", exc.reason)
    if d["objective"] not in ("steps", "travel"):
        ctx.fail("objective", f"must be 'steps' or 'travel', got {d['objective']!r}")
    if not isinstance(d["success"], bool):
        ctx.fail("success", "must be true or false")
    if d["status"] not in _STATUSES or (d["status"] == "success") != d["success"]:
        ctx.fail("status", f"must be one of {list(_STATUSES)}, and 'success' exactly when success is true")
    _str(ctx, d["message"], "message")
    for k in ("name", "units"):
        if k in d:
            _str(ctx, d[k], k)
    if "seed" in d:
        _int(ctx, d["seed"], "seed", 0, 2**63)
    success = d["success"]
    cost = _num(ctx, d["cost"], "cost", allow_inf=not success, lo=0.0)
    travel = _num(ctx, d["travel"], "travel", allow_inf=not success, lo=0.0)
    for k in ("initial", "final"):
        if not isinstance(d[k], list) or not d[k] or len(d[k]) > MAX_STEPS:
            ctx.fail(k, f"must be a non-empty list of at most {MAX_STEPS} beliefs")
    initial = [_belief(ctx, b, f"initial[{i}]", shape, mu, sym) for i, b in enumerate(d["initial"])]
    final = [_belief(ctx, b, f"final[{i}]", shape, mu, sym) for i, b in enumerate(d["final"])]
    if len(final) != len(initial):
        ctx.fail("final", f"has {len(final)} beliefs for {len(initial)} objects")
    _goal_and_workspace(ctx, d)
    steps_raw = d["steps"]
    if not isinstance(steps_raw, list) or len(steps_raw) > MAX_STEPS:
        ctx.fail("steps", f"must be a list of at most {MAX_STEPS} steps")
    current = list(initial)
    checks = []
    sum_cost = sum_travel = 0.0
    for i, s in enumerate(steps_raw):
        f = f"steps[{i}]"
        _obj(ctx, s, f, ("object", "family", "params", "belief", "bounds", "cost"))
        obj = _int(ctx, s["object"], f + ".object", 0, len(initial) - 1)
        prim = _primitive(ctx, _str(ctx, s["family"], f + ".family"), s["params"], f)
        belief = _belief(ctx, s["belief"], f + ".belief", shape, mu, sym)
        _bounds(ctx, s["bounds"], f + ".bounds")
        c = _num(ctx, s["cost"], f + ".cost", lo=0.0)
        t = _num(ctx, s.get("travel", 0.0), f + ".travel", lo=0.0)
        tl = _num(ctx, s.get("transit_length", 0.0), f + ".transit_length", lo=0.0)
        _geom(ctx, s.get("pusher_path"), f + ".pusher_path", ("LineString",), nullable=True)
        _geom(ctx, s.get("transit"), f + ".transit", ("LineString",), nullable=True)
        _fence_record(ctx, s.get("fence"), f + ".fence")
        if progress is not None and recompute:
            progress(i, len(steps_raw))
        checks.append(_recompute(ctx, prim, current[obj], belief, f) if recompute else StepCheck())
        current[obj] = belief
        sum_cost += c
        sum_travel += t + tl
        _str(ctx, s.get("message", ""), f + ".message")
    if success:
        _check_success(ctx, d, current, final, cost, travel, sum_cost, sum_travel)
    _extras(ctx, d)
    try:
        plan = Plan.from_dict(d, source)
    except InputError as exc:
        raise (exc if exc.source else exc.with_source(source)) from None
    return plan, checks


def _fence_record(ctx, rec, field):
    """A fence step's fence record (read by the layout and the summary): its numbers, points and segments."""
    if rec is None:
        return
    _obj(ctx, rec, field)
    for k in ("direction", "angle", "length", "required_length", "travel"):
        if k in rec:
            _num(ctx, rec[k], f"{field}.{k}")

    def point(v, f):
        if not isinstance(v, list) or len(v) != 2:
            ctx.fail(f, f"must be a point [x, y], got {_kind(v)}")
        for j, x in enumerate(v):
            _num(ctx, x, f"{f}[{j}]")

    for k in ("normal", "tangent", "reference_start", "reference_end"):
        if k in rec:
            point(rec[k], f"{field}.{k}")
    for k in ("front_start", "front_end"):           # the front edge's segment at the start and the end
        if k in rec:
            if not isinstance(rec[k], list) or len(rec[k]) != 2:
                ctx.fail(f"{field}.{k}", f"must be a segment [[x, y], [x, y]], got {_kind(rec[k])}")
            for j, v in enumerate(rec[k]):
                point(v, f"{field}.{k}[{j}]")


def _extras(ctx, d):
    """What the summary reads besides the plan proper: search statistics, report, notes, assumptions."""
    st = d.get("stats", {})
    _obj(ctx, st, "stats")
    for k, v in st.items():
        if k in ("expanded", "generated", "pruned", "duplicates", "applied", "previews", "replans", "verified_steps"):
            _int(ctx, v, f"stats.{k}", 0, 2**62)
        elif k == "time":
            _num(ctx, v, "stats.time", lo=0.0)
        elif k == "discarded":
            _obj(ctx, v, "stats.discarded")
            for kk, vv in v.items():
                _int(ctx, vv, f"stats.discarded.{kk}", 0, 2**62)
    _obj(ctx, d.get("report", {}), "report")
    for k in ("part_outline", "layout"):  # written by planner.cad (issue 16); read by the summary
        v = d.get(k)
        if v is not None:
            _obj(ctx, v, k)
    notes = (d.get("part_outline") or {}).get("notes", [])
    if not isinstance(notes, list) or not all(isinstance(x, str) for x in notes):
        ctx.fail("part_outline.notes", "must be a list of strings")
    for k in ("notes", "assumptions"):
        v = d.get(k, [])
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            ctx.fail(k, "must be a list of strings")
    bm = d.get("best_measure", [])
    if not isinstance(bm, list):
        ctx.fail("best_measure", "must be a list")
    for i, x in enumerate(bm):
        _num(ctx, x, f"best_measure[{i}]", allow_inf=True)


def _goal_and_workspace(ctx, d):
    g = _obj(ctx, d["goal"], "goal", ("positions", "orientations"))
    _geom(ctx, g["positions"], "goal.positions", nullable=True)
    if g["orientations"] is not None:
        _arcs(ctx, g["orientations"], "goal.orientations")
    if g.get("unique_orientation") is not None:
        _num(ctx, g["unique_orientation"], "goal.unique_orientation", lo=0.0)
    ws = _obj(ctx, d["workspace"], "workspace", ("bounds", "obstacles"))
    b = ws["bounds"]
    if b is not None:
        if not isinstance(b, list) or len(b) != 4:
            ctx.fail("workspace.bounds", "must be [xmin, ymin, xmax, ymax] or null")
        x0, y0, x1, y1 = (_num(ctx, v, "workspace.bounds") for v in b)
        if not (x0 < x1 and y0 < y1):
            ctx.fail("workspace.bounds", "need xmin < xmax and ymin < ymax")
    if not isinstance(ws["obstacles"], list) or len(ws["obstacles"]) > MAX_VERTICES:
        ctx.fail("workspace.obstacles", "must be a list of WKT polygons")
    for i, o in enumerate(ws["obstacles"]):
        _geom(ctx, o, f"workspace.obstacles[{i}]", ("Polygon", "MultiPolygon"))
    _geom(ctx, ws.get("belt"), "workspace.belt", ("Polygon", "MultiPolygon"), nullable=True)
    if "pusher_radius" in d:
        _num(ctx, d["pusher_radius"], "pusher_radius", lo=0.0)


def _check_success(ctx, d, current, final, cost, travel, sum_cost, sum_travel):
    """A successful plan: its final beliefs are its last steps' and lie in its goal; totals add up."""
    from .search.problem import Goal

    for i, (a, b) in enumerate(zip(current, final)):
        if not _same_belief(a, b):
            ctx.fail(f"final[{i}]", "is not the belief after the object's last step")
    if abs(cost - sum_cost) > 1e-6 * max(1.0, sum_cost):
        ctx.fail("cost", f"is {cost:g}, but the steps' costs add up to {sum_cost:g}")
    if abs(travel - sum_travel) > 1e-6 * max(1.0, sum_travel):
        ctx.fail("travel", f"is {travel:g}, but the steps' travel and transits add up to {sum_travel:g}")
    g = d["goal"]
    goal = Goal(shapely.from_wkt(g["positions"]) if g["positions"] else None,
                ArcSet.from_list(g["orientations"]) if g["orientations"] is not None else None,
                g.get("unique_orientation"))
    if not all(goal.contains(b) for b in final):
        ctx.fail("final", "a successful plan's final belief does not lie in its goal")


def check_plan_text(text: str, source: str | None = None, recompute: bool = True, progress=None):
    """:func:`check_plan` of a JSON text (nesting checked before parsing)."""
    check_nesting(text, "json", source)
    try:
        d = json.loads(text, parse_constant=lambda c: c)  # NaN/Infinity stay strings: refused as numbers
    except json.JSONDecodeError as exc:
        raise InputError("(file)", f"not JSON: {exc}", source) from None
    except (RecursionError, ValueError) as exc:
        raise InputError("(file)", f"not a usable JSON document ({type(exc).__name__})", source) from None
    return check_plan(d, source, recompute, progress)


def read_checked_plan(path, recompute: bool = True, with_checks: bool = False, progress=None):
    """Read and check a plan file (:func:`check_plan`); the :class:`~planner.result.Plan`
    (and the step checks, with ``with_checks``)."""
    text = read_text_file(path, what="plan file")
    plan, checks = check_plan_text(text, str(path), recompute, progress)
    return (plan, checks) if with_checks else plan


def check_verify_request(target, trials: int | None = None, replay: int | None = None, seed: int | None = None):
    """What ``sensorless verify`` is asked, checked before any work: the limits of ``--trials``
    and ``--replay`` (:data:`~planner.limits.MAX_TRIALS`), the target a regular file within the
    limits, a non-negative ``--seed``, and a plan file (``.json``) checked in full (:func:`check_plan`).

    Returns the checked :class:`~planner.result.Plan` for a plan file, None for a scenario.

    Examples
    --------
    >>> check_verify_request("plan.json", trials=10**12)
    Traceback (most recent call last):
    ...
    primitives.errors.InputError: --trials: must be from 1 to 1000000, got 1000000000000
    """
    if trials is not None and not 1 <= int(trials) <= MAX_TRIALS:
        raise InputError("--trials", f"must be from 1 to {MAX_TRIALS}, got {trials}")
    if seed is not None and not 0 <= int(seed) < 2**63:
        raise InputError("--seed", f"must be a non-negative integer below 2**63, got {seed}")
    if replay is not None and not 0 <= int(replay) < MAX_TRIALS:
        raise InputError("--replay", f"must be a trial number from 0 to {MAX_TRIALS - 1}, got {replay}")
    from pathlib import Path

    p = Path(target)
    text = read_text_file(p, what="plan or scenario file")
    if p.suffix.lower() != ".json":
        return None
    plan, _ = check_plan_text(text, str(p))
    return plan
