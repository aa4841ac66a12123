"""Extra analyses a scenario asks for (``[report]``): the paper's numbers beside the guarantees, and their figures.

``fence_alignment``: the five alignment numbers of section 4
(:func:`primitives.fence.fence_alignment`); ``push_aside``: the encounter
bounds of section 5; ``spiral_herding``: the limiting radius and the spirals
of section 6. :func:`run_reports` computes them; :func:`planner.plots.reports.plot_reports` draws them.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import shapely

from primitives.contract import Bound, ErrorDirection, Guarantee
from primitives.disk.herding import eq32, herding_radii, limiting_radius
from primitives.disk.push_aside import push_aside_bounds
from primitives.errors import InputError
from primitives.fence.alignment import fence_alignment
from primitives.geometry import check_finite

from .query import PlanQuery

__all__ = ["run_reports", "REPORTS", "fence_alignment_result", "report_params"]


def run_reports(query: PlanQuery, workers: int = 1) -> dict[str, Any]:
    """Run the scenario's extra analyses (``[report]``) and return JSON-able results.

    ``fence_alignment``: the five alignment numbers of
    :func:`primitives.fence.alignment.fence_alignment` (paper approximation,
    paper bound, exact max over the disk support, footprint max, exact min),
    each a :class:`~primitives.contract.Bound` dict with its provenance.
    """
    out: dict[str, Any] = {}
    for name, params in query.report.items():
        fn = REPORTS.get(name)
        if fn is None:
            raise InputError(f"report.{name}", "unknown analysis")
        out[name] = fn(query, dict(params), workers)
    return out


def report_params(name: str, params: dict, allowed: dict[str, Any]) -> dict:
    out = dict(allowed)
    for k, v in params.items():
        if k not in allowed:
            raise InputError(f"report.{name}.{k}", f"unknown parameter; allowed: {sorted(allowed)}")
        out[k] = v
    return out


_ALIGNMENTS: dict[tuple, Any] = {}


def _alignment(part_wkb: bytes, orientation: float, fence_angle: float, mu: tuple[float, float], support: str,
               rtol: float, workers: int = 1):
    """fence_alignment, memoised on everything but ``workers`` (the report and its plot share it)."""
    key = (part_wkb, orientation, fence_angle, mu, support, rtol)
    if key not in _ALIGNMENTS:
        if len(_ALIGNMENTS) >= 16:
            _ALIGNMENTS.clear()
        part = shapely.from_wkb(part_wkb)
        _ALIGNMENTS[key] = fence_alignment(part, orientation, fence_angle, mu, support=support, cm=(0.0, 0.0),
                                           rtol=rtol, workers=workers)
    return _ALIGNMENTS[key]


def fence_alignment_result(query: PlanQuery, params: dict, workers: int = 1):
    p = report_params("fence_alignment", params, {"orientation": None, "fence_angle": 90.0,
                                                   "support": "footprint", "rtol": 1e-6})
    if p["orientation"] is None:
        raise InputError("report.fence_alignment.orientation", "required: the part's orientation (degrees) "
                         "in the fence frame at first contact")
    if query.objects[0].is_disk:
        raise InputError("report.fence_alignment", "needs a polygonal part")
    th = math.radians(check_finite(p["orientation"], "report.fence_alignment.orientation"))
    al = math.radians(check_finite(p["fence_angle"], "report.fence_alignment.fence_angle"))
    if p["support"] not in ("disk", "footprint"):
        raise InputError("report.fence_alignment.support", f"must be 'disk' or 'footprint', got {p['support']!r}")
    note = ""
    try:
        r = _alignment(shapely.to_wkb(query.part), th, al, query.mu_c, p["support"], float(p["rtol"]), workers)
    except (InputError, NotImplementedError) as exc:
        if p["support"] != "footprint":
            raise
        note = f"footprint support unavailable ({exc}); disk support only"
        r = _alignment(shapely.to_wkb(query.part), th, al, query.mu_c, "disk", float(p["rtol"]))
    return r, note


def _report_fence_alignment(query: PlanQuery, params: dict, workers: int = 1) -> dict:
    """The five alignment numbers of section 4 with their provenance."""
    r, note = fence_alignment_result(query, params, workers)
    out: dict[str, Any] = {}
    for key in ("paper_approx", "paper_bound", "exact_max", "footprint_max", "exact_min"):
        b = r.bounds.get(key)
        if b is None:
            b = Bound(math.nan, Guarantee.EXACT_NUMERIC, False, note="not computed" + (f": {note}" if note else ""))
        out[key] = b.to_dict()
    out["beta_initial_deg"] = math.degrees(r.beta_initial)
    out["beta_final_deg"] = math.degrees(r.beta_final)
    out["rotation_sense"] = r.rotation_sense
    out["guaranteed"] = bool(r.guaranteed)
    if note:
        out["note"] = note
    return out


def _report_spiral_herding(query: PlanQuery, params: dict, workers: int = 1) -> dict:
    """Limiting radius (exact beside eq. 32) and the revolutions of the sound too-slow spiral."""
    p = report_params("spiral_herding", params, {"start_radius": 100.0, "final_factor": 1.01,
                                                  "mu_values": [0.1, 0.25, 0.5, 1.0]})
    b0 = query.objects[0]
    if not b0.is_disk:
        raise InputError("report.spiral_herding", "needs a disk part")
    a = b0.radius
    binf = limiting_radius(b0.mu_c, a)
    slow = herding_radii(b0.mu_c, a, float(p["start_radius"]) * a, float(p["final_factor"]) * binf, kind="too_slow")
    fast = herding_radii(b0.mu_c, a, float(p["start_radius"]) * a, float(p["final_factor"]) * binf, kind="too_fast")
    return {
        "limiting_radius": Bound(binf, Guarantee.EXACT_NUMERIC, True, 1e-9 * a, ErrorDirection.UNKNOWN,
                                 "b_inf from the COR sketch at beta -> pi/2 over the friction interval").to_dict(),
        "limiting_radius_eq32": Bound(eq32(b0.mu_c, a), Guarantee.PAPER_BOUND, False, note="eq. 32").to_dict(),
        "revolutions_too_slow": len(slow),
        "revolutions_too_fast": len(fast),
        "start_radius": float(p["start_radius"]) * a,
        "final_radius": float(p["final_factor"]) * binf,
    }


def _report_push_aside(query: PlanQuery, params: dict, workers: int = 1) -> dict:
    """Encounter-length bounds of section 5 at given collision parameters (degrees)."""
    p = report_params("push_aside", params, {"betas": [10.0, 30.0, 60.0]})
    b0 = query.objects[0]
    if not b0.is_disk:
        raise InputError("report.push_aside", "needs a disk part")
    out: dict[str, Any] = {}
    for beta in p["betas"]:
        r = push_aside_bounds(math.radians(float(beta)), b0.mu_c, b0.radius)
        out[f"beta={float(beta):g}deg"] = {k: v.to_dict() for k, v in getattr(r, "bounds", {}).items()} or str(r)
    return out


REPORTS: dict[str, Callable[[PlanQuery, dict, int], Any]] = {  # (query, params, workers)
    "fence_alignment": _report_fence_alignment,
    "spiral_herding": _report_spiral_herding,
    "push_aside": _report_push_aside,
}

