"""The human-readable summary of a plan (printed by ``sensorless plan`` and ``sensorless show``).

Everything is in the user's terms: angles in degrees, lengths with the
scenario's unit, numbers rounded to four significant digits, orientation sets
folded onto one symmetry period (each orientation once), each step said as what
is built or done ("fence 2: right side of the belt, 30° to the belt, length ≥
14.2 cm; the part travels 44.7 cm").

Examples
--------
>>> import math
>>> from primitives.arcs import ArcSet
>>> format_orientations(ArcSet.from_arcs([(math.radians(15), math.radians(15)),
...                                       (math.radians(195), math.radians(195))]), 2)
'15° (mod 180°)'
>>> fmt_num(44.99999999999999), fmt_num(0.000123456), fmt_num(123456.7)
('45', '0.0001235', '1.235e+05')
"""
from __future__ import annotations

import math
import re
from collections.abc import Sequence

from primitives.arcs import ArcSet
from primitives.contract import Belief, Bound

__all__ = ["format_plan", "headline", "format_orientations", "format_positions", "format_symmetry", "describe_step", "fmt_num",
           "fmt_deg"]

_TWO_PI = 2 * math.pi


def fmt_num(x: float, digits: int = 4) -> str:
    """``x`` rounded to ``digits`` significant digits, without trailing zeros."""
    if x is None:
        return "none"
    x = float(x)
    if not math.isfinite(x):
        return "unbounded" if x > 0 else ("-inf" if x < 0 else "not computed")
    if x == 0:
        return "0"
    s = f"{x:.{digits}g}"
    if "e" in s:
        m, e = s.split("e")
        m = m.rstrip("0").rstrip(".") if "." in m else m
        return f"{m}e{e}"
    return s.rstrip("0").rstrip(".") if "." in s else s


def fmt_deg(rad: float, digits: int = 4) -> str:
    """Radians as degrees, rounded (``-0`` as ``0``)."""
    d = math.degrees(float(rad))
    if abs(d) < 1e-9:
        d = 0.0
    return fmt_num(round(d, 6), digits) + "°"


def _len(x: float, units: str) -> str:
    u = f" {units}" if units and units != "unit" else ""
    return fmt_num(x) + u


def format_symmetry(k: int) -> str:
    """``"2-fold symmetric (orientations modulo 180°)"``."""
    return "no rotational symmetry" if k <= 1 else f"{k}-fold symmetric (orientations modulo {360.0 / k:g}°)"


def format_orientations(arcs: ArcSet, symmetry: int = 1) -> str:
    """Orientation arcs in degrees, folded onto one period of the symmetry, each once."""
    if arcs.is_full:
        return "any"
    k = max(int(symmetry), 1)
    period = _TWO_PI / k
    if arcs.measure >= period - 1e-9:
        folded = arcs.modulo(period) if k > 1 else arcs
        if folded.is_full:
            return "any"
    items = []
    for s, m in arcs.arcs:
        if m >= period - 1e-12:
            return "any"
        a = math.fmod(s, period)
        a = a + period if a < 0 else a
        if period - a < 1e-9:
            a = 0.0
        items.append((round(a, 9), round(m, 9)))
    items = sorted(set(items))
    merged: list[list[float]] = []
    for a, m in items:
        if merged and a <= merged[-1][0] + merged[-1][1] + 1e-9:
            merged[-1][1] = max(merged[-1][1], a + m - merged[-1][0])
        else:
            merged.append([a, m])
    parts = []
    for a, m in merged:
        if m < 1e-9:
            parts.append(fmt_deg(a))
        else:
            lo, hi = fmt_deg(a), fmt_deg(a + m)
            if lo == hi:
                lo, hi = fmt_deg(a, 7), fmt_deg(a + m, 7)
            parts.append(f"{lo} to {hi}")
    text = ", ".join(parts) if parts else "none"
    return text + (f" (mod {360.0 / k:g}°)" if k > 1 else "")


def _box(g, units: str) -> str:
    x0, y0, x1, y1 = g.bounds
    return f"x {fmt_num(x0)} to {fmt_num(x1)}, y {fmt_num(y0)} to {fmt_num(y1)}" + (
        f" {units}" if units and units != "unit" else "")


def format_positions(g, units: str = "") -> str:
    """Where the CM may be: a point, a segment, a few segments or a region, with its extent."""
    u = f" {units}" if units and units != "unit" else ""
    gt = g.geom_type
    if gt == "Point":
        return f"at ({fmt_num(g.x)}, {fmt_num(g.y)}){u}"
    if gt == "LineString":
        (x0, y0), (x1, y1) = g.coords[0][:2], g.coords[-1][:2]
        return (f"on a segment of length {fmt_num(g.length)}{u} from ({fmt_num(x0)}, {fmt_num(y0)}) "
                f"to ({fmt_num(x1)}, {fmt_num(y1)})")
    if gt in ("MultiPoint", "MultiLineString", "GeometryCollection"):
        import shapely

        parts = [p for p in getattr(g, "geoms", [])]
        uniq = len({shapely.to_wkb(shapely.normalize(p)) for p in parts}) or 1
        what = {"MultiPoint": "points", "MultiLineString": "segments"}.get(gt, "pieces")
        if uniq == 1:
            return format_positions(parts[0], units)
        return f"on {uniq} {what} within {_box(g, units)}"
    return f"in a region of area {fmt_num(g.area)}{'' if not u else u + '²'} within {_box(g, units)}"


def _fmt_belief(b: Belief, units: str = "") -> str:
    s = f"position {format_positions(b.positions, units)}"
    if not b.is_disk:
        s += f"; orientation {format_orientations(b.orientations, b.symmetry)}"
    return s


_ANGLE_BOUNDS = ("rotation", "orientation", "angle", "beta")
_LABELS = {"max_push_distance": "push distance at most", "min_push_distance": "push distance at least",
           "tangential_drift": "drift along the fence at most", "max_rotation": "rotation at most",
           "required_travel": "travel needed", "excluded_orientations": "starts excluded"}


_RAD = re.compile(r"(\d+(?:\.\d+)?(?:e[-+]?\d+)?) rad\b")


def degrees_in_text(text: str) -> str:
    """Radian amounts in a primitive's note said in degrees (``1.75e-06 rad`` -> ``0.0001°``)."""
    text = text.replace("; measure in radians", "").replace(" (radians)", "")
    return _RAD.sub(lambda m: fmt_deg(float(m.group(1))), text)


_COUNT_BOUNDS = ("revolutions", "count", "number", "steps")


def _fmt_bound(name: str, b: Bound, units: str = "") -> str:
    angular = any(w in name for w in _ANGLE_BOUNDS) and "deg" not in name
    count = any(w in name for w in _COUNT_BOUNDS)
    v = fmt_deg(b.value) if angular and math.isfinite(b.value) else (
        fmt_num(b.value) if angular or count or not math.isfinite(b.value) else _len(b.value, units))
    kind = "GUARANTEED" if b.guaranteed else "not guaranteed"
    err = ""
    if b.error:
        e = fmt_deg(b.error) if angular else fmt_num(b.error, 2)
        err = f" ±{e} ({b.direction.value})"
    text = degrees_in_text(b.note).strip().rstrip(";").strip() if b.note else ""
    note = f" — {text}" if text else ""
    label = _LABELS.get(name) or re.sub(r"_eq(\d+)$", r" (eq. \1)", name).replace("_", " ")
    return f"{label} {v}{err} [{b.guarantee.value}, {kind}]{note}"


def describe_step(step, units: str = "", fence_number: int | None = None, fence_length: float | None = None,
                  required_length: float | None = None) -> str:
    """One step in the user's terms (degrees, lengths with units)."""
    p = dict(step.params)
    u = units
    if step.family == "fence_push":
        n = f"fence {fence_number}" if fence_number else "fence"
        given = p.get("fence_length")
        if given is not None:
            length = f"length {_len(given, u)}"
        elif required_length is not None and fence_length is not None:
            length = f"length ≥ {_len(required_length, u)} ({fmt_num(fence_length)} as planned)"
        elif fence_length is not None:
            length = f"length ≥ {_len(fence_length, u)}"
        else:
            length = "length: long enough"
        if p.get("side") is not None and p.get("gamma") is not None:
            return (f"{n}: {p['side']} side of the belt, {fmt_deg(p['gamma'])} to the belt, {length}; "
                    f"the part travels {_len(step.travel, u)}")
        return (f"{n}: a table fence pushing towards {fmt_deg(p.get('direction', 0.0))}, its front edge at "
                f"{fmt_deg(p.get('angle', math.pi / 2))} to its motion, {length}; it advances {_len(step.travel, u)}")
    if step.family == "push_aside" and {"start", "direction", "length"} <= set(p):
        x, y = p["start"]
        return (f"push aside: a stroke from ({fmt_num(x)}, {fmt_num(y)}) towards {fmt_deg(p['direction'])}, "
                f"{_len(p['length'], u)} long")
    if step.family == "spiral_herd" and {"center", "start_radius", "final_radius"} <= set(p):
        x, y = p["center"]
        return (f"spiral herd: about ({fmt_num(x)}, {fmt_num(y)}) from radius {_len(p['start_radius'], u)} "
                f"in to {_len(p['final_radius'], u)}; the pusher travels {_len(step.travel, u)}")
    return f"{step.family}({_fmt_params(p)})"


def _fmt_params(params) -> str:
    out = []
    for k, v in params.items():
        if isinstance(v, float):
            out.append(f"{k}={fmt_num(v)}")
        elif isinstance(v, (list, tuple)) and all(isinstance(x, (int, float)) for x in v):
            out.append(f"{k}=[{', '.join(fmt_num(x) for x in v)}]")
        else:
            out.append(f"{k}={v}")
    return ", ".join(out)


def _fmt_goal(plan) -> str:
    g = plan.goal
    parts = []
    if g.positions is not None:
        parts.append(f"position {format_positions(g.positions, plan.units)}")
    b = plan.initial[0]
    if not b.is_disk:
        k = b.symmetry
        if g.unique_orientation is not None:
            parts.append("one known orientation" + (f" (up to the {k}-fold symmetry)" if k > 1 else ""))
        elif g.orientations is not None:
            parts.append(f"orientation {format_orientations(g.orientations, k)}")
    return "; ".join(parts) or "any state"


def _fmt_measure(plan) -> str:
    """The remaining uncertainty of the best belief: its orientations (how many, or how wide, up to symmetry),
    and from the search's measure the area outside the goal and the distance to it."""
    out = []
    b = plan.final[0] if plan.final else None
    if b is not None and not b.is_disk:
        k = max(b.symmetry, 1)
        period = _TWO_PI / k
        folded = b.orientations.modulo(period) if k > 1 else b.orientations
        width = sum(m for _, m in folded.arcs) / k if k > 1 else folded.measure
        if width < 1e-9:
            n = len(format_orientations(b.orientations, k).split(","))
            out.append(f"{n} possible orientation{'s' if n != 1 else ''}" + (" (up to symmetry)" if k > 1 else ""))
        else:
            out.append(f"orientations spread over {fmt_deg(min(width, period))}")
    best = list(plan.best_measure or [])
    for i, name in ((1, "area outside the goal"), (2, "distance to the goal")):
        if i < len(best):
            try:
                x = float(best[i])
            except (TypeError, ValueError):
                continue
            out.append(f"{name} {fmt_num(x) if i == 1 else _len(x, plan.units)}")
    return ", ".join(out)


def _fmt_report(name: str, rep, units: str) -> list[str]:
    lines = [f"  report {name}:"]
    if not isinstance(rep, dict):
        return lines + [f"      {rep}"]
    for k, v in rep.items():
        if isinstance(v, dict) and "guarantee" in v:
            lines.append("      " + _fmt_bound(k, Bound.from_dict(v), units))
        elif isinstance(v, dict):
            lines += [f"      {k}:"] + ["    " + x for x in _fmt_report(k, v, units)[1:]]
        elif isinstance(v, float):
            lines.append(f"      {k.replace('_deg', '').replace('_', ' ')} = "
                         f"{fmt_num(v) + '°' if k.endswith('_deg') else fmt_num(v)}")
        else:
            lines.append(f"      {k.replace('_', ' ')} = {v}")
    return lines


def headline(plan) -> str:
    """The plan's first line: found (steps, cost, what is guaranteed) or why not."""
    if not plan.success:
        return plan.message
    n = len(plan.steps)
    objs = f" over {len(plan.initial)} objects" if len(plan.initial) > 1 else ""
    cost = "" if plan.objective == "steps" else f", {plan.objective} cost {_len(plan.cost, plan.units)}"
    under = " (but for the assumptions below)" if _assumptions(plan) else ""
    return f"plan found: {n} step{'s' if n != 1 else ''}{cost}{objs}, guaranteed{under} for every support " \
           f"distribution and every friction in the interval"


def _assumptions(plan) -> list[str]:
    """The plan's assumptions in degrees: its own (an outline's, say) and the steps' ``excluded_*`` bounds
    that are not guaranteed."""
    out = [degrees_in_text(a) for a in plan.assumptions if not _STEP_ASSUMPTION.match(a)]
    for k, st in enumerate(plan.steps, start=1):
        for name, bd in st.bounds.items():
            if name.startswith("excluded") and not bd.guaranteed:
                out.append(f"step {k}: {fmt_deg(bd.value)} of starting orientations — {degrees_in_text(bd.note)}")
    return out


_STEP_ASSUMPTION = re.compile(r"step \d+ \([a-z_]+\): excluded")


def format_plan(plan, step_checks: Sequence | None = None) -> str:
    """The human-readable summary printed by ``sensorless plan`` and ``sensorless show``.

    ``step_checks`` (from :func:`planner.plan_check.check_plan`) adds what only the
    recomputed outcomes know, such as each fence's length.
    """
    u = plan.units
    lines = [f"{plan.name or 'plan'}: {headline(plan)}"]
    b0 = plan.initial[0]
    mu = b0.mu_c
    if b0.is_disk:
        part = f"a disk of radius {_len(b0.radius, u)}"
    else:
        x0, y0, x1, y1 = b0.shape.bounds
        part = (f"a {len(b0.shape.exterior.coords) - 1}-gon of {fmt_num(x1 - x0)} × {fmt_num(y1 - y0)}"
                f"{'' if u in ('', 'unit') else ' ' + u}, {format_symmetry(b0.symmetry)}")
    lines.append(f"  part: {part}; friction mu_c in [{fmt_num(mu[0])}, {fmt_num(mu[1])}]; objective: {plan.objective}")
    lines.extend(f"  {n}" for n in ((getattr(plan.query, "part_outline", None) or {}).get("notes") or []))
    for note in getattr(plan.query, "notes", ()) or ():
        lines.append(f"  note: {note}")
    lines.append(f"  goal: {_fmt_goal(plan)}")
    for i, b in enumerate(plan.initial):
        who = f"object {i} " if len(plan.initial) > 1 else ""
        lines.append(f"  start {who}: {_fmt_belief(b, u)}".replace(" :", ":"))
    fences = 0
    for n, s in enumerate(plan.steps, start=1):
        who = f" [object {s.object}]" if len(plan.initial) > 1 else ""
        fences += s.family == "fence_push"
        check = step_checks[n - 1] if step_checks is not None and n - 1 < len(step_checks) else None
        desc = describe_step(s, u, fences if s.family == "fence_push" else None,
                             getattr(check, "fence_length", None), getattr(check, "required_fence_length", None))
        lines.append(f"  step {n}{who}: {desc}")
        if s.transit is not None and s.transit_length > 0:
            lines.append(f"      the pusher first moves {_len(s.transit_length, u)} to the start (transit)")
        for k, bd in s.bounds.items():
            lines.append("      " + _fmt_bound(k, bd, u))
        lines.append(f"      guaranteed after: {_fmt_belief(s.belief, u)}")
    for a in _assumptions(plan):
        lines.append(f"  ASSUMPTION (not covered by the guarantee): {a}")
    if plan.success:
        lines.append(f"  total: {len(plan.steps)} step(s), {plan.objective} cost {fmt_num(plan.cost)}, "
                     f"pusher travel {_len(plan.travel, u)}")
        if any(s.family == "fence_push" for s in plan.steps):
            from .cad.layout import layout_summary

            lines.extend(layout_summary(plan))
    else:
        for i, b in enumerate(plan.final):
            who = f"object {i} " if len(plan.final) > 1 else ""
            lines.append(f"  best {who}belief reached: {_fmt_belief(b, u)}")
        if plan.best_measure or plan.final:
            lines.append(f"  remaining uncertainty: {_fmt_measure(plan)}")
    st = plan.stats
    if st:
        disc = st.get("discarded") or {}
        d = (", candidates discarded: " + ", ".join(f"{v} {k}" for k, v in sorted(disc.items()))) if disc else ""
        e = int(st.get("expanded", 0) or 0)
        lines.append(f"  search: {e} belief{'s' if e != 1 else ''} expanded, {st.get('generated', 0)} generated, "
                     f"{st.get('pruned', 0)} pruned{d}; {fmt_num(float(st.get('time', 0.0)), 3)} s")
    for name, rep in (plan.report or {}).items():
        lines += _fmt_report(name, rep, u)
    return "\n".join(lines)
