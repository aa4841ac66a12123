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
                 "belief": belief, "bounds": {name: Bound.to_dict()}, "message": str}],
      "stats": {...}, "report": {...}
    }

where a *belief* is ``{"positions": WKT, "orientations": [[a, b], ...]}``
(radians; the shape, friction and symmetry are the document's). Geometry is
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

__all__ = ["SCHEMA", "VERSION", "plan_to_dict", "plan_from_dict", "plan_to_json", "plan_from_json",
           "atomic_write", "format_plan", "read_plan"]

SCHEMA = "sensorless-plan"
VERSION = 1


# --------------------------------------------------------------------------- atoms
from planner.io import atomic_write  # noqa: E402,F401  (re-exported)


def _num(x: float):
    x = float(x)
    return x if math.isfinite(x) else str(x)


def _unnum(x) -> float:
    return float(x)


def _wkt(g) -> str | None:
    if g is None:
        return None
    return shapely.to_wkt(g, rounding_precision=-1, trim=True)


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


def _belief(b: Belief) -> dict:
    return {"positions": _wkt(b.positions), "orientations": b.orientations.to_list()}


def _unbelief(d, shape, mu, sym) -> Belief:
    return Belief(shape, _unwkt(d["positions"]), ArcSet.from_list(d["orientations"]) if not isinstance(shape, Disk)
                  else ArcSet.full(), mu, sym)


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
        "status": plan.status,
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
            "positions": _wkt(plan.goal_positions),
            "orientations": None if plan.goal_orientations is None else plan.goal_orientations.to_list(),
            "unique_orientation": plan.goal_unique_orientation,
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
                "belief": _belief(s.belief),
                "bounds": {k: v.to_dict() for k, v in s.bounds.items()},
                "message": s.message,
            }
            for s in plan.steps
        ],
        "stats": _clean(plan.stats),
        "report": _clean(plan.report),
        "assumptions": list(plan.assumptions),
    }


def plan_from_dict(d: dict, source: str | None = None):
    """Rebuild a :class:`~planner.api.Plan` from :func:`plan_to_dict` output.

    Raises
    ------
    InputError
        If the document is not a plan of a supported version.
    """
    from .api import Plan, PlanStep
    from .search import Workspace

    if not isinstance(d, dict) or d.get("schema") != SCHEMA:
        raise InputError("schema", f"not a {SCHEMA} document", source)
    if d.get("version") != VERSION:
        raise InputError("version", f"unsupported plan version {d.get('version')!r}; this build reads {VERSION}", source)
    try:
        shape = _unshape(d["part"])
        mu = tuple(float(v) for v in d["mu_c"])
        sym = int(d["symmetry"])
        steps = [
            PlanStep(int(s["object"]), s["family"], s["params"], _unwkt(s["pusher_path"]), _unwkt(s["transit"]),
                     _unnum(s["transit_length"]), _unnum(s["cost"]), _unbelief(s["belief"], shape, mu, sym),
                     {k: Bound.from_dict(v) for k, v in s["bounds"].items()}, s.get("message", ""),
                     _unnum(s.get("travel", 0.0)))
            for s in d["steps"]
        ]
        ws = d["workspace"]
        g = d["goal"]
        return Plan(
            success=bool(d["success"]), status=d["status"], message=d["message"], steps=steps,
            cost=_unnum(d["cost"]), objective=d["objective"], travel=_unnum(d["travel"]),
            initial=tuple(_unbelief(b, shape, mu, sym) for b in d["initial"]),
            final=tuple(_unbelief(b, shape, mu, sym) for b in d["final"]),
            best_measure=list(d.get("best_measure", [])), stats=d.get("stats", {}),
            goal_positions=_unwkt(g["positions"]),
            goal_orientations=None if g["orientations"] is None else ArcSet.from_list(g["orientations"]),
            goal_unique_orientation=g.get("unique_orientation"),
            workspace=Workspace(None if ws["bounds"] is None else tuple(ws["bounds"]),
                                tuple(_unwkt(o) for o in ws["obstacles"]), _unwkt(ws.get("belt"))),
            pusher_radius=float(d.get("pusher_radius", 0.0)), seed=int(d.get("seed", 0)),
            name=d.get("name", ""), units=d.get("units", "unit"), report=d.get("report", {}),
            assumptions=list(d.get("assumptions", [])))
    except (KeyError, TypeError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError("(plan)", f"malformed plan document: {exc!r}", source) from None


def plan_to_json(plan, indent: int | None = None) -> str:
    return json.dumps(plan_to_dict(plan), indent=indent, allow_nan=False)


def plan_from_json(text: str, source: str | None = None):
    try:
        d = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError("(file)", f"not JSON: {exc}", source) from None
    return plan_from_dict(d, source)


def read_plan(path):
    """Read a plan file written by ``sensorless plan --out``."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError("(file)", f"cannot read: {exc.strerror or exc}", str(path)) from None
    return plan_from_json(text, str(path))


# --------------------------------------------------------------------------- text
def _fmt_arcs(arcs: ArcSet) -> str:
    if arcs.is_full:
        return "any"
    parts = []
    for a, b in arcs.intervals():
        if abs(b - a) < 1e-9:
            parts.append(f"{math.degrees(a):.2f}°")
        else:
            parts.append(f"[{math.degrees(a):.2f}°, {math.degrees(b):.2f}°]")
    return ", ".join(parts) if parts else "none"


def _fmt_pos(g) -> str:
    if g.geom_type == "Point":
        return f"point ({g.x:.4g}, {g.y:.4g})"
    x0, y0, x1, y1 = g.bounds
    return f"{g.geom_type.lower()} of area {g.area:.4g} in [{x0:.4g}, {x1:.4g}]×[{y0:.4g}, {y1:.4g}]"


def _fmt_belief(b: Belief) -> str:
    s = f"positions: {_fmt_pos(b.positions)}"
    if not b.is_disk:
        s += f"; orientations: {_fmt_arcs(b.orientations)}"
        if b.symmetry > 1:
            s += f" (mod {360.0 / b.symmetry:g}°)"
    return s


def _fmt_bound(name: str, b: Bound) -> str:
    v = f"{b.value:.6g}" if math.isfinite(b.value) else str(b.value)
    kind = "GUARANTEED" if b.guaranteed else "not guaranteed"
    err = f" ±{b.error:.2g} ({b.direction.value})" if b.error else ""
    note = f" — {b.note}" if b.note else ""
    return f"{name} = {v}{err} [{b.guarantee.value}, {kind}]{note}"


def _fmt_params(params) -> str:
    out = []
    for k, v in params.items():
        if isinstance(v, float):
            out.append(f"{k}={v:.6g}")
        else:
            out.append(f"{k}={v}")
    return ", ".join(out)


def format_plan(plan) -> str:
    """The human-readable summary printed by ``sensorless plan``."""
    lines = []
    title = plan.name or "plan"
    lines.append(f"{title}: {plan.message}")
    mu = plan.initial[0].mu_c
    lines.append(f"  friction mu_c in [{mu[0]:g}, {mu[1]:g}]; objective: {plan.objective}; units: {plan.units}")
    for i, b in enumerate(plan.initial):
        who = f"object {i} " if len(plan.initial) > 1 else ""
        lines.append(f"  initial {who}belief: {_fmt_belief(b)}")
    for n, s in enumerate(plan.steps, start=1):
        who = f" [object {s.object}]" if len(plan.initial) > 1 else ""
        lines.append(f"  step {n}{who}: {s.family}({_fmt_params(s.params)})")
        if s.transit is not None and s.transit_length > 0:
            lines.append(f"      transit before it: length {s.transit_length:.4g}")
        lines.append(f"      pusher travel {s.travel:.4g}; edge cost {s.cost:.4g}")
        for k, bd in s.bounds.items():
            lines.append("      " + _fmt_bound(k, bd))
        lines.append(f"      guaranteed after: {_fmt_belief(s.belief)}")
    for a in plan.assumptions:
        lines.append(f"  ASSUMPTION (not covered by the guarantee): {a}")
    if plan.success:
        lines.append(f"  total cost ({plan.objective}): {plan.cost:.6g}; total pusher travel: {plan.travel:.6g}")
    else:
        for i, b in enumerate(plan.final):
            who = f"object {i} " if len(plan.final) > 1 else ""
            lines.append(f"  best {who}belief reached: {_fmt_belief(b)}")
        if plan.best_measure:
            lines.append(f"  remaining uncertainty (orientation, area outside goal, distance to goal): "
                         f"{plan.best_measure}")
    st = plan.stats
    if st:
        lines.append(f"  search: {st.get('expanded', 0)} expanded, {st.get('generated', 0)} generated, "
                     f"{st.get('pruned', 0)} pruned, discarded {st.get('discarded', {})}, "
                     f"{float(st.get('time', 0.0)):.3g} s")
    for name, rep in (plan.report or {}).items():
        lines.append(f"  report {name}:")
        if isinstance(rep, dict):
            for k, v in rep.items():
                if isinstance(v, dict) and "guarantee" in v:
                    lines.append("      " + _fmt_bound(k, Bound.from_dict(v)))
                else:
                    lines.append(f"      {k} = {v}")
    return "\n".join(lines)
