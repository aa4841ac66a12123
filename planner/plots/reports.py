"""Figures of a scenario's ``[report]`` analyses (:mod:`planner.reports`)."""
from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..families import get_family
from ..reports import fence_alignment_result, report_params
from .fence import plot_fence_alignment
from .herding import plot_critical_radius, plot_push_aside, plot_spiral_performance

if TYPE_CHECKING:
    from ..query import PlanQuery
    from ..result import Plan

__all__ = ["plot_reports"]


def _plot_fence_alignment(query, plan, path) -> list[Any]:
    r, _ = fence_alignment_result(query, dict(query.report["fence_alignment"]))
    out = path.with_name(f"{path.stem}.fence_alignment{path.suffix}")
    plot_fence_alignment(r, query.part, out)
    return [out]


def _plot_spiral_herding(query, plan, path) -> list[Any]:
    p = report_params("spiral_herding", dict(query.report["spiral_herding"]),
                       {"start_radius": 100.0, "final_factor": 1.01, "mu_values": [0.1, 0.25, 0.5, 1.0]})
    b0 = query.objects[0]
    f64 = path.with_name(f"{path.stem}.fig6-4{path.suffix}")
    f67 = path.with_name(f"{path.stem}.fig6-7{path.suffix}")
    plot_critical_radius(f64, mu_values=tuple(p["mu_values"]), radius=b0.radius)
    plot_spiral_performance(f67, mu_c=b0.mu_c, radius=b0.radius, start=float(p["start_radius"]),
                            final_factor=float(p["final_factor"]))
    return [f64, f67]


def _plot_push_aside(query, plan, path) -> list[Any]:
    out = []
    cls = get_family("push_aside")
    belief = plan.initial[0]
    for k, s in enumerate(plan.steps):
        if s.family != "push_aside":
            continue
        prim = cls(**{kk: (tuple(v) if isinstance(v, list) else v) for kk, v in s.params.items()})
        f = path.with_name(f"{path.stem}.push_aside{k + 1}{path.suffix}")
        plot_push_aside(prim.apply(belief), belief, f)
        out.append(f)
        belief = s.belief
    return out


REPORT_PLOTS: dict[str, Callable[[PlanQuery, Plan, Any], list[Any]]] = {
    "fence_alignment": _plot_fence_alignment,
    "spiral_herding": _plot_spiral_herding,
    "push_aside": _plot_push_aside,
}


def plot_reports(query, plan, path) -> list[Path]:
    """Draw the figures of the scenario's ``[report]`` analyses beside ``path``.

    Each analysis goes to ``<stem>.<analysis>.<suffix>`` (e.g.
    ``plan.fence_alignment.png``), written atomically. Returns the files.
    """
    path = Path(path)
    out = []
    for name in (query.report or {}):
        fn = REPORT_PLOTS.get(name)
        if fn is None:
            continue
        out += fn(query, plan, path)
    return out
