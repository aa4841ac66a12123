"""The fence layout of a plan, for the shop floor: data (``layout`` in the plan JSON) and DXF, SVG, PNG drawings.

Frames
------
*Table* plans (fences pushed across a table): the table frame of the plan.
Each fence is drawn at the end of its push (where it stops, against the
part), its start position and the path of its reference point beside it.

*Conveyor* plans (fences with a ``side``): the **floor frame**. The plan's
beliefs live in the belt's frame (the belt moves along +x, so a fixed fence
moves along −x in it, :class:`primitives.fence.push.FencePush`). The floor
frame is the belt frame at the moment the first push starts; a fence that
starts pushing after the belt has advanced ``s`` (the travel of the earlier
pushes of that object) stands, fixed, at its belt-frame start segment
shifted by ``(s, 0)``. The part's final pose is shifted by the whole
advance.

Where the geometry comes from
-----------------------------
:func:`fence_segments` reads every fence from the step's own fence record
(``detail["fence"]``, ``docs/plan-schema.md``): its front segment at the
start and the end of the push, its length and the length it requires. The
layout adds only its display order and, on a conveyor, the belt's advance.
A plan file without that record (written before plans carried one) has its
fences recomputed from ``params`` (``direction``, ``angle``, ``side``,
``gamma``, ``fence_length``), ``pusher_path`` (the path of the middle of the
front segment), ``travel`` and the beliefs before and after the step, as
below.

Length. Where the plan fixes ``fence_length`` that is the length drawn.
Otherwise the length is derived as :meth:`FencePush.apply` sizes it:
``required = (t_hi − t_lo) + T·|cos α|``, where ``[t_lo, t_hi]`` is the span,
along the fence, of every possible CM position before and after the push
(the positions after are those before widened by the guaranteed tangential
drift) grown by the part's circumradius on both sides, and ``T·|cos α|`` is
the fence's own motion along its line during the travel ``T``; the fence
drawn is ``required + R/2`` long (the planner's margin), centred on the
reference point. Every point of the part stays within the fence's span at
every moment of the push, so a fence may be extended along its line (e.g. to
a belt rail) without touching the part anywhere else.

Examples
--------
>>> import math
>>> s = FenceSegment(step=1, object=0, mode="table", start=(0.0, -1.0), end=(0.0, 1.0), length=2.0,
...                  required_length=1.5, length_source="derived", line_angle_deg=90.0, motion_deg=0.0,
...                  gamma_deg=None, side=None, travel=3.0, belt_advance=0.0, start_of_push=((-3.0, -1.0), (-3.0, 1.0)),
...                  reference=(0.0, 0.0))
>>> s.label
'1: 90.0°'
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import Point

from primitives.errors import InputError

from ..wkt import exact_wkt

__all__ = ["FenceSegment", "PartPose", "Layout", "fence_segments", "plan_layout", "layout_dict", "layout_summary",
           "write_layout", "check_layout_path", "LAYOUT_FORMATS", "render_layout_png"]

LAYOUT_FORMATS = (".dxf", ".svg", ".png")


@dataclass(frozen=True)
class FenceSegment:
    """One fence of the layout (layout frame, the plan's units; angles in degrees, counter-clockwise).

    Attributes
    ----------
    step, object : int
        The plan step (1-based) and the object it pushes.
    mode : {"conveyor", "table"}
    start, end : (float, float)
        The fence's front segment as drawn: fixed (conveyor), or at the end of its push (table).
    length, required_length : float
        The length drawn, and the least length that keeps every contact of the push on the fence.
    length_source : {"plan", "derived"}
        The plan's ``fence_length``, or derived from the beliefs (module docstring).
    line_angle_deg : float
        Direction of the segment from ``start`` to ``end``, in [0, 180).
    motion_deg : float
        Direction of the fence's motion (table); for a conveyor, of its motion relative to the belt (180).
    gamma_deg, side
        Conveyor: the angle to the belt and the side the fence is anchored on.
    travel : float
        The fence's advance during the push (relative to the belt for a conveyor).
    belt_advance : float
        Conveyor: how far the belt has moved when this push starts (0 for a table).
    start_of_push : ((float, float), (float, float))
        The segment when the push starts (equal to ``start, end`` for a conveyor).
    reference : (float, float)
        The reference point of the drawn segment (its middle), which the plan's ``pusher_path`` follows.
    """

    step: int
    object: int
    mode: str
    start: tuple[float, float]
    end: tuple[float, float]
    length: float
    required_length: float
    length_source: str
    line_angle_deg: float
    motion_deg: float
    gamma_deg: float | None
    side: str | None
    travel: float
    belt_advance: float
    start_of_push: tuple[tuple[float, float], tuple[float, float]]
    reference: tuple[float, float]

    @property
    def text_angle_deg(self) -> float:
        """The segment's direction turned into (−90°, 90°], for upright labels."""
        a = self.line_angle_deg
        return a - 180.0 if a > 90.0 else a

    @property
    def label(self) -> str:
        """``"<step>: <angle>°"`` (the angle to the belt and the side for a conveyor fence)."""
        if self.mode == "conveyor" and self.gamma_deg is not None:
            return f"{self.step}: {self.gamma_deg:.1f}° {self.side}"
        return f"{self.step}: {self.line_angle_deg:.1f}°"

    def to_dict(self) -> dict:
        return {
            "step": self.step, "object": self.object, "mode": self.mode, "label": self.label,
            "start": list(self.start), "end": list(self.end), "length": self.length,
            "required_length": self.required_length, "length_source": self.length_source,
            "line_angle_deg": self.line_angle_deg, "motion_deg": self.motion_deg, "gamma_deg": self.gamma_deg,
            "side": self.side, "travel": self.travel, "belt_advance": self.belt_advance,
            "start_of_push": [list(self.start_of_push[0]), list(self.start_of_push[1])],
            "reference": list(self.reference),
        }


@dataclass(frozen=True)
class PartPose:
    """The part at its guaranteed final pose: the outline at each possible orientation (up to symmetry), drawn
    with its CM at ``position`` (the centroid of the possible CM positions, ``positions``)."""

    object: int
    position: tuple[float, float]
    orientations_deg: tuple[float, ...]
    outlines: tuple[tuple[tuple[float, float], ...], ...]
    holes: tuple[tuple[tuple[float, float], ...], ...]
    positions: Any     # shapely geometry

    def to_dict(self) -> dict:
        return {"object": self.object, "position": list(self.position),
                "orientations_deg": list(self.orientations_deg),
                "outlines": [[list(p) for p in ring] for ring in self.outlines],
                "holes": [[list(p) for p in ring] for ring in self.holes],
                "positions": exact_wkt(self.positions)}


@dataclass(frozen=True)
class Layout:
    """Everything a layout drawing shows, in ``units``."""

    units: str
    mode: str                                        # "conveyor", "table" or "none" (no fence step)
    fences: tuple[FenceSegment, ...]
    parts: tuple[PartPose, ...]
    belt_edges: tuple[tuple[tuple[float, float], tuple[float, float]], ...] = ()
    belt_direction_deg: float | None = None
    table: tuple[float, float, float, float] | None = None
    obstacles: tuple[tuple[tuple[float, float], ...], ...] = ()
    notes: tuple[str, ...] = field(default_factory=tuple)
    name: str = ""
    arrivals: tuple[Any, ...] = ()                   # each object's initial occupancy (any orientation)

    def to_dict(self) -> dict:
        return {
            "units": self.units, "mode": self.mode,
            "frame": ("floor: the belt frame when the first push starts; the belt moves along +x, fences are fixed"
                      if self.mode == "conveyor" else "table"),
            "fences": [f.to_dict() for f in self.fences],
            "parts": [p.to_dict() for p in self.parts],
            "belt": None if self.belt_direction_deg is None else {
                "edges": [[list(a), list(b)] for a, b in self.belt_edges], "direction_deg": self.belt_direction_deg},
            "table": None if self.table is None else list(self.table),
            "obstacles": [[list(p) for p in ring] for ring in self.obstacles],
            "arrivals": [exact_wkt(g) for g in self.arrivals],
            "notes": list(self.notes),
        }

    def extent(self) -> tuple[float, float, float, float]:
        pts = []
        for f in self.fences:
            pts += [f.start, f.end, *f.start_of_push]
        for p in self.parts:
            for ring in p.outlines:
                pts += list(ring)
        for a, b in self.belt_edges:
            pts += [a, b]
        for g in self.arrivals:
            if not g.is_empty:
                pts += [g.bounds[:2], g.bounds[2:]]
        if not pts and self.table is not None:   # the table is drawn, but the view is the fences' and the part's
            pts += [self.table[:2], self.table[2:]]
        if not pts:
            return (0.0, 0.0, 1.0, 1.0)
        a = np.asarray(pts, dtype=float)
        return (float(a[:, 0].min()), float(a[:, 1].min()), float(a[:, 0].max()), float(a[:, 1].max()))


# --------------------------------------------------------------------------- from a plan
def _tangent_span(geom, direction: float, alpha: float) -> tuple[float, float]:
    """Span of a geometry's vertices along the fence line (fence frame tangent (cos α, sin α), world ← by
    ``direction``)."""
    c = np.asarray(shapely.get_coordinates(geom), dtype=float)
    t = np.array([math.cos(direction + alpha), math.sin(direction + alpha)])
    s = c @ t
    return float(s.min()), float(s.max())


def _required_length(before, after, direction: float, alpha: float, travel: float) -> float:
    """The least fence length that keeps every contact of the push on the fence (module docstring)."""
    R = float(before.radius)
    b_lo, b_hi = _tangent_span(before.positions, direction, alpha)
    a_lo, a_hi = _tangent_span(after.positions, direction, alpha)
    lo, hi = min(b_lo, a_lo) - R, max(b_hi, a_hi) + R
    return (hi - lo) + abs(travel * math.cos(alpha))


def _deg(x: float) -> float:
    return math.degrees(x)


def fence_segments(plan) -> list[FenceSegment]:
    """The fences of a plan's ``fence_push`` steps, in the layout frame (module docstring).

    Parameters
    ----------
    plan : planner.api.Plan
        A plan (its steps, ``initial`` beliefs and ``units``).

    Returns
    -------
    list of FenceSegment
        One per fence step, in step order.

    References
    ----------
    Peshkin & Sanderson (1986), Part 2, section 4 (a fence aligning a part).
    """
    out: list[FenceSegment] = []
    belief = {i: b for i, b in enumerate(plan.initial)}
    advance: dict[int, float] = {}
    for k, st in enumerate(plan.steps, start=1):
        before = belief.get(st.object)
        belief[st.object] = st.belief
        if st.family != "fence_push" or st.pusher_path is None or before is None:
            continue
        p = st.params
        d, alpha = float(p["direction"]), float(p["angle"])
        T = float(st.travel)
        conveyor = p.get("side") is not None
        t_hat = np.array([math.cos(d + alpha), math.sin(d + alpha)])
        coords = np.asarray(st.pusher_path.coords, dtype=float)[:, :2]
        ref0, ref1 = coords[0], coords[-1]
        rec = (getattr(st, "detail", None) or {}).get("fence")
        if rec is not None:                               # the fence the plan file states
            need, L = float(rec["required_length"]), float(rec["length"])
            src = "plan" if p.get("fence_length") is not None else "derived"
            front0 = np.asarray(rec["front_start"], dtype=float)
            front1 = np.asarray(rec["front_end"], dtype=float)
        else:                                             # an older plan file: recomputed
            need = _required_length(before, st.belief, d, alpha, T)
            if p.get("fence_length") is not None:
                L, src = float(p["fence_length"]), "plan"
            else:
                L, src = need + 0.5 * float(before.radius), "derived"
            front0 = np.array([ref0 - 0.5 * L * t_hat, ref0 + 0.5 * L * t_hat])
            front1 = np.array([ref1 - 0.5 * L * t_hat, ref1 + 0.5 * L * t_hat])
        s0 = advance.get(st.object, 0.0) if conveyor else 0.0
        shift = np.array([s0, 0.0])
        seg0 = (front0[0] + shift, front0[1] + shift)
        if conveyor:
            ref, seg = ref0 + shift, seg0                 # fixed on the floor
            advance[st.object] = s0 + T
        else:
            ref, seg = ref1, (front1[0], front1[1])
        a, b = seg
        ang = _deg(math.atan2(b[1] - a[1], b[0] - a[0])) % 360.0
        if ang >= 180.0 - 1e-12:
            a, b, ang = b, a, ang - 180.0
            seg0 = (seg0[1], seg0[0])
        out.append(FenceSegment(
            step=k, object=int(st.object), mode="conveyor" if conveyor else "table",
            start=(float(a[0]), float(a[1])), end=(float(b[0]), float(b[1])), length=float(L),
            required_length=float(need), length_source=src, line_angle_deg=float(max(ang, 0.0)),
            motion_deg=_deg(d) % 360.0, gamma_deg=None if p.get("gamma") is None else _deg(float(p["gamma"])),
            side=p.get("side"), travel=T, belt_advance=float(s0),
            start_of_push=((float(seg0[0][0]), float(seg0[0][1])), (float(seg0[1][0]), float(seg0[1][1]))),
            reference=(float(ref[0]), float(ref[1]))))
    return out


def _part_rings(shape, holes_part):
    """(exterior ring, hole rings) of the part in its own frame (CM at the origin)."""
    from primitives.geometry import Disk

    if isinstance(shape, Disk):
        ring = list(Point(0, 0).buffer(shape.radius, quad_segs=32).exterior.coords)[:-1]
    else:
        ring = list(shape.exterior.coords)[:-1]
    return ring, [list(map(tuple, h)) for h in holes_part or []]


def _pose(i, belief, advance, holes_part) -> PartPose:
    ring, holes = _part_rings(belief.shape, holes_part)
    pos = belief.positions
    if advance:
        pos = affinity.translate(pos, advance, 0.0)
    c = pos.centroid if not pos.is_empty else Point(0, 0)
    if belief.is_disk:
        ths = [0.0]
    else:
        period = 2 * math.pi / max(int(belief.symmetry), 1)
        ths = sorted({round(float(s) % period, 12) for s, _ in belief.orientations.intervals()})
        if not ths:
            ths = [0.0]
    outs, hs = [], []
    for th in ths:
        cs, sn = math.cos(th), math.sin(th)

        def place(pts, cs=cs, sn=sn):
            return tuple((float(c.x + cs * x - sn * y), float(c.y + sn * x + cs * y)) for x, y in pts)

        outs.append(place(ring))
        hs.extend(place(h) for h in holes)
    return PartPose(i, (float(c.x), float(c.y)), tuple(math.degrees(t) for t in ths), tuple(outs), tuple(hs), pos)


def _belt_edges(belt, x0: float, x1: float, notes: list):
    """The belt's two edges between x0 and x1 (a belt along x), or those of its rotated strip."""
    if belt is None or belt.is_empty:
        return (), None
    rect = belt.minimum_rotated_rectangle
    cs = np.asarray(rect.exterior.coords)[:4]
    sides = [(cs[i], cs[(i + 1) % 4]) for i in range(4)]
    sides.sort(key=lambda s: -float(np.hypot(*(s[1] - s[0]))))
    (a, b) = sides[0]
    ang = math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) % 180.0
    if min(ang, 180.0 - ang) > 1e-6:
        notes.append(f"the scenario's belt runs at {ang:.3g}°, but conveyor fences take the belt along +x; "
                     "the belt is drawn as given")
        return tuple((tuple(map(float, s[0])), tuple(map(float, s[1]))) for s in sides[:2]), ang
    y0, y1 = float(belt.bounds[1]), float(belt.bounds[3])
    return (((x0, y0), (x1, y0)), ((x0, y1), (x1, y1))), 0.0


def _conveyor_conflicts(plan, fences) -> list[str]:
    """What a floor layout of conveyor fences must be checked for, beyond the plan.

    The plan treats each conveyor fence as acting alone over its travel; on the floor every fence stands all
    the time. Reported: fences that cross, and fences that the part may touch at the start or the end of
    another fence's push (its possible positions grown by its circumradius, in the floor frame). Between those
    moments the part's path is not checked here."""
    out = []
    segs = [shapely.LineString([f.start, f.end]) for f in fences]
    for i in range(len(fences)):
        for j in range(i + 1, len(fences)):
            if fences[i].object == fences[j].object and segs[i].intersects(segs[j]):
                x = segs[i].intersection(segs[j]).representative_point()
                out.append(f"fences {fences[i].step} and {fences[j].step} cross at ({x.x:.4g}, {x.y:.4g}): "
                           "not buildable as drawn")
    by_step = {f.step: f for f in fences}
    belief = {i: b for i, b in enumerate(plan.initial)}
    for k, st in enumerate(plan.steps, start=1):
        before = belief.get(st.object)
        belief[st.object] = st.belief
        f = by_step.get(k)
        if f is None or before is None:
            continue
        at = [affinity.translate(before.occupancy(), f.belt_advance, 0.0),
              affinity.translate(st.belief.occupancy(), f.belt_advance + f.travel, 0.0)]
        for g, seg in zip(fences, segs):
            if g.step != k and g.object == f.object and any(seg.intersects(a) for a in at):
                out.append(f"at the start or end of push {k} the part may touch fence {g.step}")
    if fences:
        out.append("the plan treats each conveyor fence as acting alone over its travel and releasing the part at "
                   "its end; on the floor every fence stands all the time: check that the part leaves each fence "
                   "(sliding past its end) before it meets the next")
    return out


def plan_layout(plan, holes: list | None = None) -> Layout:
    """The layout of a plan: fences, final poses, belt or table.

    Parameters
    ----------
    plan : planner.api.Plan
    holes : list of rings, optional
        The part's holes in its own frame (CM at the origin), for drawing; default
        ``plan.query.part_outline["holes"]`` when the part came from an outline file.

    Returns
    -------
    Layout
    """
    fences = fence_segments(plan)
    notes: list[str] = []
    mode = "none" if not fences else ("conveyor" if all(f.mode == "conveyor" for f in fences) else "table")
    if fences and mode == "table" and any(f.mode == "conveyor" for f in fences):
        notes.append("the plan mixes conveyor and table fences: all are drawn in the plan's frame")
    for k, st in enumerate(plan.steps, start=1):
        if st.family != "fence_push":
            notes.append(f"step {k} ({st.family}) is not a fence: not drawn")
    if holes is None:
        q = getattr(plan, "query", None)
        holes = ((getattr(q, "part_outline", None) or {}).get("holes") or [])
    adv: dict[int, float] = {}
    if mode == "conveyor":
        for f in fences:
            adv[f.object] = f.belt_advance + f.travel
    parts = tuple(_pose(i, b, adv.get(i, 0.0), holes) for i, b in enumerate(plan.final)) if plan.success else ()
    if not plan.success:
        notes.append("no plan: no final pose drawn")
    if mode == "conveyor" and len(plan.initial) > 1:
        notes.append("several objects: each object's fences are placed by its own belt advance")
    ws = plan.workspace
    edges, bdir = (), None
    lay = Layout(plan.units, mode, tuple(fences), parts, notes=tuple(notes), name=plan.name,
                 arrivals=tuple(b.occupancy() for b in plan.initial))
    if mode == "conveyor":
        x0, _, x1, _ = lay.extent()
        margin = 0.05 * max(x1 - x0, 1e-9)
        edges, bdir = _belt_edges(ws.belt, x0 - margin, x1 + margin, notes)
        if ws.belt is None:
            notes.append("the scenario gives no [workspace.belt]: belt edges not drawn, direction +x")
            bdir = 0.0
        else:
            for k, st in enumerate(plan.steps, start=1):
                if st.family == "fence_push" and not ws.belt.buffer(1e-9).covers(st.belief.occupancy()):
                    notes.append(f"step {k}: the part may reach beyond the belt's edge")
        notes.extend(_conveyor_conflicts(plan, fences))
    return Layout(plan.units, mode, tuple(fences), parts, edges, bdir,
                  None if ws.bounds is None else tuple(float(v) for v in ws.bounds),
                  tuple(tuple(map(tuple, np.asarray(o.exterior.coords)[:-1].tolist())) for o in ws.obstacles
                        if hasattr(o, "exterior")),
                  tuple(notes), plan.name, tuple(b.occupancy() for b in plan.initial))


def layout_dict(plan) -> dict | None:
    """``plan_layout(plan).to_dict()``, or None for a plan without fence steps (the plan JSON's ``layout``)."""
    if not any(s.family == "fence_push" for s in plan.steps):
        return None
    return plan_layout(plan).to_dict()


def layout_summary(plan) -> list[str]:
    """Lines for the plan summary: each fence where it stands, its angle and its length, in the plan's units."""
    lay = plan_layout(plan)
    u = lay.units
    frame = "floor frame, belt along +x" if lay.mode == "conveyor" else "table frame, fences at the end of their push"
    out = [f"  fence layout ({frame}; {u}):"]
    for f in lay.fences:
        where = f"after a belt advance of {f.belt_advance:.4g}" if f.mode == "conveyor" else (
            f"moving at {f.motion_deg:.1f}° by {f.travel:.4g}")
        out.append(f"      fence {f.label}: length {f.length:.4g} ({f.length_source}; at least {f.required_length:.4g}) "
                   f"from ({f.start[0]:.4g}, {f.start[1]:.4g}) to ({f.end[0]:.4g}, {f.end[1]:.4g}), at "
                   f"{f.line_angle_deg:.1f}°, {where}")
    out.extend(f"      note: {n}" for n in lay.notes)
    return out


# --------------------------------------------------------------------------- output
def check_layout_path(path, field: str = "--layout") -> Path:
    """Check an output path before planning: a known suffix, the ``cad`` extra for DXF, a writable place."""
    p = Path(path)
    suf = p.suffix.lower()
    if suf not in LAYOUT_FORMATS:
        raise InputError(field, f"must end in .dxf, .svg or .png, got {p.name!r}", str(path))
    if suf == ".dxf":
        from .outline import require_cad

        require_cad("ezdxf", "writing a DXF layout", field)
    if p.is_dir():
        raise InputError(field, "is a directory", str(path))
    d = p.parent if str(p.parent) else Path(".")
    while not d.exists():
        d = d.parent
    if not d.is_dir() or not os.access(d, os.W_OK | os.X_OK):
        raise InputError(field, f"cannot write in {str(d)!r}", str(path))
    return p


def _text_height(lay: Layout) -> float:
    x0, y0, x1, y1 = lay.extent()
    return 0.02 * max(x1 - x0, y1 - y0, 1e-9)


def _belt_arrow(lay: Layout):
    """``(tail, head)`` of the belt-direction arrow, below the drawing, or None."""
    if lay.belt_direction_deg is None:
        return None
    x0, y0, x1, _ = lay.extent()
    h = _text_height(lay)
    L = 0.1 * max(x1 - x0, 1e-9)
    th = math.radians(lay.belt_direction_deg)
    tail = (x0, y0 - 4 * h)
    return tail, (tail[0] + L * math.cos(th), tail[1] + L * math.sin(th))


def _draw_extent(lay: Layout):
    x0, y0, x1, y1 = lay.extent()
    arrow = _belt_arrow(lay)
    if arrow is not None:
        y0 = min(y0, arrow[0][1] - 2 * _text_height(lay))
    return x0, y0, x1, y1


def _dxf_bytes(lay: Layout) -> bytes:
    from .outline import require_cad
    from .units import dxf_unit_code, is_length_unit, length_unit

    ezdxf = require_cad("ezdxf", "writing a DXF layout", "--layout")
    from ezdxf.enums import TextEntityAlignment

    doc = ezdxf.new("R2010", setup=True)
    code = dxf_unit_code(lay.units)
    doc.header["$INSUNITS"] = code
    if is_length_unit(lay.units):
        doc.header["$MEASUREMENT"] = 0 if length_unit(lay.units) in ("in", "ft", "yd", "mil", "uin", "mi") else 1
    for name, color, lt in (("BELT", 8, "CONTINUOUS"), ("BELT_DIRECTION", 8, "CONTINUOUS"), ("FENCES", 1, "CONTINUOUS"),
                            ("FENCE_LABELS", 1, "CONTINUOUS"), ("FENCE_START", 1, "DASHED"),
                            ("FENCE_PATH", 9, "DASHED"), ("PART", 5, "CONTINUOUS"), ("PART_HOLES", 5, "CONTINUOUS"),
                            ("CM_REGION", 3, "CONTINUOUS"), ("ARRIVAL", 8, "DASHED"), ("TABLE", 8, "CONTINUOUS"),
                            ("OBSTACLES", 8, "CONTINUOUS")):
        doc.layers.add(name, color=color, linetype=lt)
    msp = doc.modelspace()
    h = _text_height(lay)
    for f in lay.fences:
        msp.add_line(f.start, f.end, dxfattribs={"layer": "FENCES"})
        mid = (0.5 * (f.start[0] + f.end[0]), 0.5 * (f.start[1] + f.end[1]))
        t = msp.add_text(f.label, height=h, dxfattribs={"layer": "FENCE_LABELS", "rotation": f.text_angle_deg})
        t.set_placement(mid, align=TextEntityAlignment.BOTTOM_CENTER)
        if f.mode == "table":
            msp.add_line(*f.start_of_push, dxfattribs={"layer": "FENCE_START"})
            a = f.start_of_push
            ref0 = (0.5 * (a[0][0] + a[1][0]), 0.5 * (a[0][1] + a[1][1]))
            msp.add_line(ref0, f.reference, dxfattribs={"layer": "FENCE_PATH"})
    for a, b in lay.belt_edges:
        msp.add_line(a, b, dxfattribs={"layer": "BELT"})
    arrow = _belt_arrow(lay)
    if arrow is not None:
        o, e = arrow
        L = math.hypot(e[0] - o[0], e[1] - o[1])
        th = math.radians(lay.belt_direction_deg)
        msp.add_line(o, e, dxfattribs={"layer": "BELT_DIRECTION"})
        for s in (+1, -1):
            ah = th + math.pi + s * math.radians(25)
            msp.add_line(e, (e[0] + 0.3 * L * math.cos(ah), e[1] + 0.3 * L * math.sin(ah)),
                         dxfattribs={"layer": "BELT_DIRECTION"})
        msp.add_text("belt", height=h, dxfattribs={"layer": "BELT_DIRECTION"}).set_placement(
            (e[0] + h, e[1]), align=TextEntityAlignment.MIDDLE_LEFT)
    for p in lay.parts:
        for ring in p.outlines:
            msp.add_lwpolyline(ring, close=True, dxfattribs={"layer": "PART"})
        for ring in p.holes:
            msp.add_lwpolyline(ring, close=True, dxfattribs={"layer": "PART_HOLES"})
        _dxf_geometry(msp, p.positions, "CM_REGION", h)
    for g in lay.arrivals:
        _dxf_geometry(msp, g, "ARRIVAL", h)
    if lay.table is not None:
        x0, y0, x1, y1 = lay.table
        msp.add_lwpolyline([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], close=True, dxfattribs={"layer": "TABLE"})
    for ring in lay.obstacles:
        msp.add_lwpolyline(ring, close=True, dxfattribs={"layer": "OBSTACLES"})
    import io

    buf = io.StringIO()
    doc.write(buf)
    return buf.getvalue().encode("utf-8")


def _dxf_geometry(msp, g, layer, h):
    """Points as small circles, lines as polylines, polygons as closed polylines."""
    for part in getattr(g, "geoms", [g]):
        if part.is_empty:
            continue
        if part.geom_type == "Point":
            msp.add_circle((part.x, part.y), 0.15 * h, dxfattribs={"layer": layer})
        elif part.geom_type == "LineString":
            msp.add_lwpolyline(list(part.coords), dxfattribs={"layer": layer})
        elif part.geom_type == "Polygon":
            msp.add_lwpolyline(list(part.exterior.coords)[:-1], close=True, dxfattribs={"layer": layer})
        elif hasattr(part, "geoms"):
            _dxf_geometry(msp, part, layer, h)


def _svg_text(lay: Layout) -> str:
    from xml.sax.saxutils import escape

    from .units import is_length_unit, length_unit

    x0, y0, x1, y1 = _draw_extent(lay)
    h = _text_height(lay)
    pad = 4 * h
    X0, Y0, W, H = x0 - pad, y0 - pad, (x1 - x0) + 2 * pad, (y1 - y0) + 2 * pad
    unit = length_unit(lay.units) if is_length_unit(lay.units) else None
    size = f'width="{W:.6g}{unit}" height="{H:.6g}{unit}" ' if unit in ("mm", "cm", "in", "pt", "pc") else ""
    sw = 0.15 * h

    def pt(p):
        return f"{p[0]:.9g},{-p[1]:.9g}"

    out = [f'<?xml version="1.0" encoding="UTF-8"?>\n<svg xmlns="http://www.w3.org/2000/svg" {size}'
           f'viewBox="{X0:.9g} {-(Y0 + H):.9g} {W:.9g} {H:.9g}">',
           f"<title>{escape(lay.name or 'fence layout')} ({escape(lay.units)})</title>",
           f'<g fill="none" stroke-linecap="round" stroke-width="{sw:.4g}">']
    if lay.table is not None:
        a, b, c, d = lay.table
        out.append(f'<polygon id="table" points="{pt((a, b))} {pt((c, b))} {pt((c, d))} {pt((a, d))}" stroke="#888"/>')
    for i, ring in enumerate(lay.obstacles):
        out.append(f'<polygon id="obstacle{i}" points="{" ".join(pt(p) for p in ring)}" fill="#ddd" stroke="#888"/>')
    for i, (a, b) in enumerate(lay.belt_edges):
        out.append(f'<line id="belt_edge{i}" x1="{a[0]:.9g}" y1="{-a[1]:.9g}" x2="{b[0]:.9g}" y2="{-b[1]:.9g}" '
                   'stroke="#777"/>')
    for g in lay.arrivals:
        for q in getattr(g, "geoms", [g]):
            if q.geom_type == "Polygon":
                out.append(f'<polygon class="arrival" points="{" ".join(pt(c) for c in q.exterior.coords[:-1])}" '
                           f'stroke="#999" stroke-dasharray="{3 * sw:.4g}"/>')
    for f in lay.fences:
        if f.mode == "table":
            a, b = f.start_of_push
            out.append(f'<line class="fence-start" x1="{a[0]:.9g}" y1="{-a[1]:.9g}" x2="{b[0]:.9g}" y2="{-b[1]:.9g}" '
                       f'stroke="#c00" stroke-dasharray="{3 * sw:.4g}" opacity="0.5"/>')
        out.append(f'<line id="fence{f.step}" class="fence" x1="{f.start[0]:.9g}" y1="{-f.start[1]:.9g}" '
                   f'x2="{f.end[0]:.9g}" y2="{-f.end[1]:.9g}" stroke="#c00" stroke-width="{3 * sw:.4g}">'
                   f"<title>step {f.step}: length {f.length:.6g} {escape(lay.units)}</title></line>")
    for p in lay.parts:
        for ring in p.outlines:
            out.append(f'<polygon class="part" points="{" ".join(pt(q) for q in ring)}" stroke="#1f5fbf" '
                       'fill="#1f5fbf" fill-opacity="0.15"/>')
        for ring in p.holes:
            out.append(f'<polygon class="hole" points="{" ".join(pt(q) for q in ring)}" stroke="#1f5fbf" '
                       'fill="white"/>')
    out.append("</g>")
    out.append(f'<g font-family="sans-serif" font-size="{h:.4g}" fill="#333">')
    for f in lay.fences:
        mx, my = 0.5 * (f.start[0] + f.end[0]), 0.5 * (f.start[1] + f.end[1])
        out.append(f'<text x="{mx:.9g}" y="{-my:.9g}" text-anchor="middle" '
                   f'transform="rotate({-f.text_angle_deg:.6g} {mx:.9g} {-my:.9g}) translate(0 {-0.5 * h:.4g})">'
                   f"{escape(f.label)}</text>")
    arrow = _belt_arrow(lay)
    if arrow is not None:
        (ox, oy), (ex, ey) = arrow
        out.append(f'<line id="belt_direction" x1="{ox:.9g}" y1="{-oy:.9g}" x2="{ex:.9g}" y2="{-ey:.9g}" '
                   f'stroke="#777" stroke-width="{sw:.4g}"/>')
        out.append(f'<text x="{ex + h:.9g}" y="{-ey:.9g}" dominant-baseline="middle">belt →</text>')
    out.append("</g></svg>\n")
    return "\n".join(out)


def render_layout_png(lay: Layout, path, dpi: int = 130):
    """Draw the layout with matplotlib and write it (PNG or SVG by suffix) atomically (the command line
    defaults the backend to Agg)."""
    import matplotlib.pyplot as plt

    from planner.io import save_figure

    x0, y0, x1, y1 = _draw_extent(lay)
    w = max(x1 - x0, 1e-9)
    hgt = max(y1 - y0, 1e-9)
    fig, ax = plt.subplots(figsize=(9, max(3.0, min(9.0, 9 * hgt / w + 1.2))))
    if lay.table is not None:
        a, b, c, d = lay.table
        ax.plot([a, c, c, a, a], [b, b, d, d, b], color="0.6", lw=0.8, label="table")
    for ring in lay.obstacles:
        r = np.asarray(ring + (ring[0],))
        ax.fill(r[:, 0], r[:, 1], color="0.85", ec="0.6")
    for i, (a, b) in enumerate(lay.belt_edges):
        ax.plot([a[0], b[0]], [a[1], b[1]], color="0.45", lw=1.2, label="belt edges" if i == 0 else None)
    h = _text_height(lay)
    for j, g in enumerate(lay.arrivals):
        for q in getattr(g, "geoms", [g]):
            if q.geom_type == "Polygon":
                c = np.asarray(q.exterior.coords)
                ax.plot(c[:, 0], c[:, 1], color="0.5", lw=0.8, ls="--",
                        label="arriving part (any orientation)" if j == 0 else None)
    arrow = _belt_arrow(lay)
    if arrow is not None:
        ax.annotate("", xy=arrow[1], xytext=arrow[0], arrowprops=dict(arrowstyle="->", color="0.35", lw=1.2))
        ax.text(arrow[1][0] + h, arrow[1][1], "belt", va="center", color="0.35")
    for i, f in enumerate(lay.fences):
        if f.mode == "table":
            a, b = f.start_of_push
            ax.plot([a[0], b[0]], [a[1], b[1]], color="tab:red", lw=1, ls="--", alpha=0.5,
                    label="fence at start" if i == 0 else None)
            ax.annotate("", xy=f.reference, xytext=((a[0] + b[0]) / 2, (a[1] + b[1]) / 2),
                        arrowprops=dict(arrowstyle="->", color="tab:red", alpha=0.5, lw=0.8))
        ax.plot([f.start[0], f.end[0]], [f.start[1], f.end[1]], color="tab:red", lw=3, solid_capstyle="butt",
                label="fences (guaranteed length)" if i == 0 else None)
        mx, my = 0.5 * (f.start[0] + f.end[0]), 0.5 * (f.start[1] + f.end[1])
        ang = math.radians(f.text_angle_deg)
        ax.text(mx - 0.6 * h * math.sin(ang), my + 0.6 * h * math.cos(ang), f"{f.label}, {f.length:.4g} {lay.units}",
                rotation=f.text_angle_deg, rotation_mode="anchor", ha="center", va="bottom", fontsize=8,
                color="darkred", bbox=dict(fc="white", ec="none", alpha=0.75, pad=0.5))
    for j, p in enumerate(lay.parts):
        for k, ring in enumerate(p.outlines):
            r = np.asarray(ring + (ring[0],))
            ax.fill(r[:, 0], r[:, 1], color="tab:blue", alpha=0.25, ec="tab:blue",
                    label="part at its guaranteed final pose" if j == 0 and k == 0 else None)
        for ring in p.holes:
            r = np.asarray(ring + (ring[0],))
            ax.fill(r[:, 0], r[:, 1], color="white", ec="tab:blue", lw=0.8)
        for g in getattr(p.positions, "geoms", [p.positions]):
            if g.geom_type == "LineString":
                c = np.asarray(g.coords)
                ax.plot(c[:, 0], c[:, 1], color="tab:green", lw=1.5)
            elif g.geom_type == "Point":
                ax.plot([g.x], [g.y], "+", color="tab:green")
    ax.set_aspect("equal")
    pad = 3 * h
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_xlabel(f"x ({lay.units})")
    ax.set_ylabel(f"y ({lay.units})")
    ax.set_title((lay.name + ": " if lay.name else "") + ("conveyor layout (floor frame)" if lay.mode == "conveyor"
                                                          else "fence layout"))
    ax.legend(loc="best", fontsize=7)
    ax.grid(True, lw=0.3, alpha=0.5)
    _inset_part(ax, lay)
    return save_figure(fig, path, dpi=dpi, bbox_inches="tight")


def _inset_part(ax, lay: Layout):
    """A close-up of the part at its final pose (with its holes and the last fence), when it is small in the view."""
    if not lay.parts or not lay.parts[0].outlines:
        return
    p = lay.parts[0]
    ring = np.asarray(p.outlines[0])
    size = float(np.ptp(ring, axis=0).max())
    x0, y0, x1, y1 = _draw_extent(lay)
    if size > 0.15 * max(x1 - x0, y1 - y0):
        return
    ins = ax.inset_axes([0.76, 0.04, 0.22, 0.34])
    for ring in p.outlines:
        r = np.asarray(ring + (ring[0],))
        ins.fill(r[:, 0], r[:, 1], color="tab:blue", alpha=0.25, ec="tab:blue")
    for ring in p.holes:
        r = np.asarray(ring + (ring[0],))
        ins.fill(r[:, 0], r[:, 1], color="white", ec="tab:blue", lw=0.8)
    ins.plot([p.position[0]], [p.position[1]], "+", color="tab:green")
    last = [f for f in lay.fences if f.object == p.object]
    if last:
        f = last[-1]
        ins.plot([f.start[0], f.end[0]], [f.start[1], f.end[1]], color="tab:red", lw=3)
    c = np.asarray(p.position)
    ins.set_xlim(c[0] - 0.8 * size, c[0] + 0.8 * size)
    ins.set_ylim(c[1] - 0.8 * size, c[1] + 0.8 * size)
    ins.set_aspect("equal")
    ins.tick_params(labelsize=6)
    ins.set_title(f"final pose ({', '.join(f'{t:.0f}°' for t in p.orientations_deg)})", fontsize=7)


def write_layout(lay: Layout, path) -> Path:
    """Write the layout as DXF (ezdxf), SVG (plain text) or PNG (matplotlib), atomically, by ``path``'s suffix."""
    from planner.io import atomic_write

    p = check_layout_path(path)
    suf = p.suffix.lower()
    if suf == ".dxf":
        return atomic_write(p, _dxf_bytes(lay))
    if suf == ".svg":
        return atomic_write(p, _svg_text(lay))
    return render_layout_png(lay, p)
