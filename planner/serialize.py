"""Plan files: a versioned JSON schema, atomic writes, and the text summary.

Document layout (``schema = "sensorless-plan"``, ``version = 1``)::

    {
      "schema": "sensorless-plan", "version": 1,
      "name": ..., "units": ..., "seed": ..., "objective": "steps" | "travel",
      "success": bool, "status": str, "message": str,
      "cost": number | "inf", "travel": number | "inf",
      "part": {"polygon": [[x, y], ...]} | {"radius": r},
      "mu_c": [min, max], "symmetry": k,
      "initial": [belief, ...], "final": [belief, ...], "best_measure": [...],
      "goal": {"positions": WKT | null, "orientations": [[a, b], ...] | null,
               "unique_orientation": tolerance | null},
      "workspace": {"bounds": [..] | null, "obstacles": [WKT, ...], "belt": WKT | null},
      "pusher_radius": r,
      "steps": [{"object": i, "family": str, "params": {...},
                 "pusher_path": WKT | null, "transit": WKT | null,
                 "transit_length": x, "cost": x, "travel": x,
                 "belief": belief, "bounds": {name: Bound.to_dict()}, "message": str,
                 "fence": {...},                      # fence steps: the fence record (below)
                 "excluded_orientations": [[a, b], ...]}],   # starts the step does not cover (world, radians)
      "stats": {...}, "report": {...}, "assumptions": [str, ...], "notes": [str, ...],
      "part_outline": {...} | null,    # where an outline file's part came from (planner.cad.Outline.to_dict)
      "layout": {...} | null           # the fence layout (planner.cad.layout.Layout.to_dict); null without fences
    }

where a *belief* is ``{"positions": WKT, "orientations": [[a, b], ...]}``
(radians; the shape, friction and symmetry are the document's), after a
fence step also ``"pieces": [{"orientation": a, "positions": WKT}, ...]``
(each guaranteed final orientation with the positions possible with it).
A fence step's ``fence`` record is
:func:`primitives.fence.push.FencePush`'s ``Outcome.detail["fence"]``: the
front segment at the start and the end of the push (world frame, low end
first along ``tangent``), ``length``, ``required_length`` (the least length
keeping every contact on the fence), ``travel`` (resolved), ``direction``,
``angle``, ``normal``, ``tangent`` and the reference point the step's
``pusher_path`` follows (the segment's midpoint). ``docs/plan-schema.md``
documents every key with its frame. Geometry is
WKT at full precision; arcs are ``[start, end]`` lists in radians.
Non-finite numbers are written as the strings ``"inf"``, ``"-inf"``, ``"nan"``.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import shapely
from shapely.geometry import Polygon

from primitives.arcs import ArcSet
from primitives.contract import Belief, Bound
from primitives.errors import InputError
from primitives.geometry import Disk

from .cad.layout import layout_dict
from .query import PlanQuery
from .search.problem import Goal, SearchSettings
from .search.result import SearchStatus
from .wkt import exact_wkt
from .workspace import Workspace

__all__ = ["SCHEMA", "VERSION", "plan_to_dict", "plan_from_dict", "plan_to_json", "plan_from_json",
           "read_plan_file"]

SCHEMA = "sensorless-plan"
VERSION = 1


# --------------------------------------------------------------------------- atoms

def _num(x: float):
    x = float(x)
    return x if math.isfinite(x) else str(x)


def _unnum(x) -> float:
    return float(x)


def _wkt(g) -> str | None:
    return exact_wkt(g)


def _unwkt(s):
    return None if s is None else shapely.from_wkt(s)


def _clean(obj):
    """Make ``obj`` JSON-safe: tuples to lists, non-finite floats to strings, geometry to WKT."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, float):
        return _num(obj)
    if isinstance(obj, Bound):
        return obj.to_dict()
    if hasattr(obj, "geom_type"):
        return _wkt(obj)
    if hasattr(obj, "item") and callable(obj.item):  # numpy scalar
        return _clean(obj.item())
    if hasattr(obj, "tolist"):
        return _clean(obj.tolist())
    if hasattr(obj, "value") and isinstance(obj.value, str):  # enums
        return obj.value
    return obj


def _belief(b: Belief, pieces=None) -> dict:
    out = {"positions": _wkt(b.positions), "orientations": b.orientations.to_list()}
    if pieces:
        out["pieces"] = [{"orientation": _num(p["orientation"]), "positions": _wkt(p["positions"])} for p in pieces]
    return out


def _unbelief(d, shape, mu, sym) -> Belief:
    return Belief(shape, _unwkt(d["positions"]), ArcSet.from_list(d["orientations"]) if not isinstance(shape, Disk)
                  else ArcSet.full(), mu, sym)


def _step_extras(s) -> dict:
    """The records an independent replay needs beside a step's parameters (``docs/plan-schema.md``)."""
    det = s.detail or {}
    out = {}
    if det.get("fence") is not None:
        out["fence"] = _clean(det["fence"])
    if det.get("excluded_orientations"):
        out["excluded_orientations"] = _clean(det["excluded_orientations"])
    return out


def _undetail(s) -> dict:
    """A step's ``detail`` from a plan file: the fence record, pieces and excluded orientations."""
    det = {}
    if s.get("fence") is not None:
        det["fence"] = s["fence"]
    if s.get("excluded_orientations"):
        det["excluded_orientations"] = s["excluded_orientations"]
    pieces = (s.get("belief") or {}).get("pieces")
    if pieces:
        det["pieces"] = [{"orientation": _unnum(p["orientation"]), "positions": _unwkt(p["positions"])} for p in pieces]
    return det


def _shape(shape) -> dict:
    if isinstance(shape, Disk):
        return {"radius": shape.radius}
    return {"polygon": [list(c) for c in list(shape.exterior.coords)[:-1]]}


def _unshape(d):
    if "radius" in d:
        return Disk(float(d["radius"]))
    return Polygon(d["polygon"])


# --------------------------------------------------------------------------- plan
def plan_to_dict(plan) -> dict:
    """The plan as a JSON-able dict (schema above)."""
    b0 = plan.initial[0]
    ws = plan.workspace
    return {
        "schema": SCHEMA,
        "version": VERSION,
        "name": plan.name,
        "units": plan.units,
        "seed": plan.seed,
        "objective": plan.objective,
        "success": plan.success,
        "status": getattr(plan.status, "value", plan.status),
        "message": plan.message,
        "cost": _num(plan.cost),
        "travel": _num(plan.travel),
        "part": _shape(b0.shape),
        "mu_c": list(b0.mu_c),
        "symmetry": b0.symmetry,
        "initial": [_belief(b) for b in plan.initial],
        "final": [_belief(b) for b in plan.final],
        "best_measure": _clean(list(plan.best_measure)),
        "goal": {
            "positions": _wkt(plan.goal.positions),
            "orientations": None if plan.goal.orientations is None else plan.goal.orientations.to_list(),
            "unique_orientation": plan.goal.unique_orientation,
        },
        "workspace": {
            "bounds": None if ws.bounds is None else list(ws.bounds),
            "obstacles": [_wkt(o) for o in ws.obstacles],
            "belt": _wkt(ws.belt),
        },
        "pusher_radius": plan.pusher_radius,
        "steps": [
            {
                "object": s.object,
                "family": s.family,
                "params": _clean(dict(s.params)),
                "pusher_path": _wkt(s.pusher_path),
                "transit": _wkt(s.transit),
                "transit_length": _num(s.transit_length),
                "cost": _num(s.cost),
                "travel": _num(s.travel),
                "belief": _belief(s.belief, (s.detail or {}).get("pieces")),
                "bounds": {k: v.to_dict() for k, v in s.bounds.items()},
                "message": s.message,
                **_step_extras(s),
            }
            for s in plan.steps
        ],
        "stats": _clean(plan.stats),
        "report": _clean(plan.report),
        "assumptions": list(plan.assumptions),
        "notes": list(getattr(plan.query, "notes", ()) or ()),
        "part_outline": _clean(plan.query.part_outline),
        "layout": _clean(layout_dict(plan)),
    }


def plan_from_dict(d: dict, source: str | None = None) -> dict:
    """The constructor arguments of a :class:`~planner.result.Plan` from :func:`plan_to_dict` output.

    Returns a dict of the plan's fields, with ``steps`` a list of dicts of
    :class:`~planner.result.PlanStep` fields and ``query`` the
    :class:`~planner.query.PlanQuery` the document records (objects, goal,
    settings, name and units; no families or report parameters).
    :meth:`planner.result.Plan.from_dict` builds the plan from it.

    Raises
    ------
    InputError
        If the document is not a plan of a supported version, or is malformed.
    """
    if not isinstance(d, dict) or d.get("schema") != SCHEMA:
        raise InputError("schema", f"not a {SCHEMA} document", source)
    if d.get("version") != VERSION:
        raise InputError("version", f"unsupported plan version {d.get('version')!r}; this build reads {VERSION}", source)
    try:
        shape = _unshape(d["part"])
        mu = tuple(float(v) for v in d["mu_c"])
        sym = int(d["symmetry"])
        steps = [
            dict(object=int(s["object"]), family=s["family"], params=s["params"], pusher_path=_unwkt(s["pusher_path"]),
                 transit=_unwkt(s["transit"]), transit_length=_unnum(s["transit_length"]), cost=_unnum(s["cost"]),
                 belief=_unbelief(s["belief"], shape, mu, sym),
                 bounds={k: Bound.from_dict(v) for k, v in s["bounds"].items()}, message=s.get("message", ""),
                 travel=_unnum(s.get("travel", 0.0)), detail=_undetail(s))
            for s in d["steps"]
        ]
        ws = d["workspace"]
        g = d["goal"]
        initial = tuple(_unbelief(b, shape, mu, sym) for b in d["initial"])
        workspace = Workspace(None if ws["bounds"] is None else tuple(ws["bounds"]),
                              tuple(_unwkt(o) for o in ws["obstacles"]), _unwkt(ws.get("belt")))
        goal = Goal(_unwkt(g["positions"]),
                    None if g["orientations"] is None else ArcSet.from_list(g["orientations"]),
                    g.get("unique_orientation"))
        settings = SearchSettings(objective=d["objective"], workspace=workspace,
                                  pusher_radius=float(d.get("pusher_radius", 0.0)))
        query = PlanQuery(objects=initial, goal=goal, settings=settings, seed=int(d.get("seed", 0)),
                          name=d.get("name", ""), units=d.get("units", "unit"), source=source,
                          notes=tuple(str(n) for n in d.get("notes", []) if isinstance(n, str)),
                          part_outline=d.get("part_outline"))
        return dict(
            success=bool(d["success"]), status=SearchStatus(d["status"]), message=d["message"], steps=steps,
            cost=_unnum(d["cost"]), travel=_unnum(d["travel"]), initial=initial,
            final=tuple(_unbelief(b, shape, mu, sym) for b in d["final"]), query=query, seed=int(d.get("seed", 0)),
            best_measure=list(d.get("best_measure", [])), stats=d.get("stats", {}), report=d.get("report", {}),
            assumptions=list(d.get("assumptions", [])))
    except (KeyError, TypeError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError("(plan)", f"malformed plan document: {exc!r}", source) from None


def plan_to_json(plan, indent: int | None = None) -> str:
    return json.dumps(plan_to_dict(plan), indent=indent, allow_nan=False)


def plan_from_json(text: str, source: str | None = None) -> dict:
    """:func:`plan_from_dict` of a JSON text."""
    try:
        d = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError("(file)", f"not JSON: {exc}", source) from None
    return plan_from_dict(d, source)


def read_plan_file(path) -> dict:
    """:func:`plan_from_dict` of a plan file written by ``sensorless plan --out``."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError("(file)", f"cannot read: {exc.strerror or exc}", str(path)) from None
    return plan_from_json(text, str(path))
