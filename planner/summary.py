"""The human-readable summary of a plan (printed by ``sensorless plan`` and ``sensorless show``)."""
from __future__ import annotations

import math

from primitives.arcs import ArcSet
from primitives.contract import Belief, Bound

__all__ = ["format_plan"]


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
    lines.extend(f"  {n}" for n in ((plan.query.part_outline or {}).get("notes") or []))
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
        if any(s.family == "fence_push" for s in plan.steps):
            from .cad.layout import layout_summary

            lines.extend(layout_summary(plan))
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
