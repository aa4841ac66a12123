"""Drawing a plan: one column per stage, the scene zoomed to the part and the fence, the orientation belief as a ring.

Each stage (the start, then the guaranteed belief after each step) gets a
scene panel and, for a polygonal part, an orientation ring beneath it:

* the scene is zoomed to the part and the fence (or the pusher's stroke):
  the part drawn at each of its possible orientations (folded onto one
  symmetry period) in the middle of its possible positions (the belief is a
  product: every position with every orientation), the region of
  possible centres of mass, the fence at the end of its push (its front edge
  at the length it needs), the pusher path and the transit before it, the
  goal region, obstacles, and in conveyor mode the belt with its direction of
  motion;
* the ring shows the possible orientations (red) on a 360° circle, with the
  goal orientations (green) where the goal sets them.

One legend for the figure; the title wraps instead of being cut off. Units
label the axes. Matplotlib's backend is never chosen here (the CLI and the
tests run headless with ``MPLBACKEND=Agg``); the figure is drawn off-screen
and written atomically (:func:`planner.io.save_figure`).
"""
from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np

from ..summary import fmt_deg, fmt_num, format_orientations, headline

__all__ = ["plot_plan"]

_MAX_PANELS = 12
_NCOLS = 4
_PART = "tab:blue"
_CM = "tab:purple"
_FENCE = "black"
_PATH = "tab:orange"
_TRANSIT = "tab:olive"
_GOAL = "tab:green"
_ORIENT = "tab:red"


def _geoms(geom):
    if geom is None or geom.is_empty:
        return []
    return list(geom.geoms) if hasattr(geom, "geoms") else [geom]


def _flat(geom) -> list:
    """The points, lines and polygons of ``geom``, collections flattened."""
    out = []
    for g in _geoms(geom):
        if g.geom_type in ("Point", "LineString", "LinearRing", "Polygon"):
            out.append(g)
        else:
            out += _flat(g)
    return out


def _draw_geom(ax, geom, **kw):
    """``geom`` (or a list of geometries) as at most three artists: its points, its lines, its polygons.

    The polygons go into one :class:`~matplotlib.collections.PolyCollection` and the lines into one
    :class:`~matplotlib.collections.LineCollection` (one draw call each, however many pieces).
    """
    from matplotlib.collections import LineCollection, PolyCollection

    parts = [g for x in (geom if isinstance(geom, list) else [geom]) for g in _flat(x)]
    edge = kw.get("edgecolor", "k")
    pts = [(g.x, g.y) for g in parts if g.geom_type == "Point"]
    if pts:
        xy = np.asarray(pts)
        ax.plot(xy[:, 0], xy[:, 1], "o", ms=kw.get("ms", 3), color=edge, zorder=kw.get("zorder", 3))
    lines = [np.asarray(g.coords)[:, :2] for g in parts if g.geom_type in ("LineString", "LinearRing")]
    if lines:
        ax.add_collection(LineCollection(lines, colors=edge, linewidths=kw.get("lw", 1.0), zorder=kw.get("zorder", 3),
                                         capstyle="round"), autolim=False)
    polys = [np.asarray(g.exterior.coords)[:, :2] for g in parts if g.geom_type == "Polygon"]
    if polys:
        ax.add_collection(PolyCollection(polys, closed=True, facecolors=kw.get("facecolor", "none"), edgecolors=edge,
                                         linewidths=kw.get("lw", 1.0), alpha=kw.get("alpha", 1.0),
                                         linestyles=kw.get("ls", "-"), hatch=kw.get("hatch"),
                                         zorder=kw.get("zorder", 1)), autolim=False)


def _arrow(ax, line, color, ls="-", lw=1.4, zorder=4, scale: float = 1.0):
    """The path, and a short arrowhead at its end (clipped to the axes like the path)."""
    if line is None or line.is_empty:
        return
    xy = np.asarray(line.coords)[:, :2]
    ax.plot(xy[:, 0], xy[:, 1], color=color, ls=ls, lw=lw, zorder=zorder)
    d = xy[-1] - xy[-2] if len(xy) >= 2 else np.zeros(2)
    n = float(np.hypot(*d))
    if n > 0:
        _head(ax, xy[-1] - d / n * min(n, 0.04 * scale), xy[-1], color, lw, zorder)


def _head(ax, start, end, color, lw, zorder):
    """An arrow from ``start`` to ``end`` with a filled head (a bare patch, no annotation text)."""
    from matplotlib.patches import FancyArrowPatch

    ax.add_patch(FancyArrowPatch(tuple(start), tuple(end), arrowstyle="-|>", color=color, lw=lw, mutation_scale=10,
                                 zorder=zorder))


def _orientations(belief, limit: int = 12) -> list[float]:
    """Orientations to draw the part at: each point of the set once modulo the symmetry, a few per arc."""
    k = max(belief.symmetry, 1)
    period = 2 * math.pi / k
    out = []
    for s, m in belief.orientations.arcs:
        if m < 1e-9:
            out.append(math.fmod(s, period))
        else:
            n = max(2, min(6, int(math.ceil(6 * m / period)) + 1))
            out += [math.fmod(t, period) for t in np.linspace(s, s + min(m, period), n)]
    uniq = []
    for t in sorted(x % period for x in out):
        if not uniq or t - uniq[-1] > 1e-6:
            uniq.append(t)
    return uniq[:limit]


def _anchors(positions) -> list[tuple[float, float]]:
    """Where to draw the part: the middle of each possible-position segment, or a region's representative point."""
    pts = []
    for g in _geoms(positions):
        if g.geom_type == "Point":
            pts.append((g.x, g.y))
        elif g.geom_type == "LineString":
            m = g.interpolate(0.5, normalized=True)
            pts.append((m.x, m.y))
        else:
            c = g.representative_point()
            pts.append((c.x, c.y))
    uniq = []
    for p in pts:
        if all(math.hypot(p[0] - q[0], p[1] - q[1]) > 1e-9 for q in uniq):
            uniq.append(p)
    return uniq[:6]


def _draw_belief(ax, belief):
    from matplotlib.patches import Circle
    from shapely import affinity

    _draw_geom(ax, belief.positions, facecolor=_CM, edgecolor=_CM, alpha=0.35, lw=2.0, zorder=5, ms=3)
    anchors = _anchors(belief.positions)
    if belief.is_disk:
        _draw_geom(ax, [affinity.translate(belief.shape.polygon, *a) for a in anchors], edgecolor=_PART, lw=0.9,
                   zorder=2)
        if belief.positions.geom_type not in ("Point", "LineString", "MultiLineString", "MultiPoint"):
            _draw_geom(ax, belief.occupancy(), facecolor=_PART, edgecolor=_PART, alpha=0.08, lw=0.5, zorder=1)
        return
    thetas = _orientations(belief)
    full = belief.orientations.measure >= 2 * math.pi / max(belief.symmetry, 1) - 1e-9
    if full:
        _draw_geom(ax, [affinity.translate(belief.shape, *a).buffer(0) for a in anchors], facecolor="none",
                   edgecolor=_PART, lw=0.9, zorder=2)
        for a in anchors:
            ax.add_patch(Circle(a, belief.radius, facecolor=_PART, edgecolor=_PART, alpha=0.08, lw=0.5, ls="--",
                                zorder=1))
        return
    rotated = [affinity.rotate(belief.shape, th, origin=(0, 0), use_radians=True) for th in thetas]
    _draw_geom(ax, [affinity.translate(p, *a) for a in anchors for p in rotated], facecolor=_PART, edgecolor=_PART,
               alpha=0.25 if len(thetas) > 1 else 0.45, lw=0.9, zorder=2)


def _fence_segment(step, length):
    """The fence's front edge at the end of its push: centred on the path's end, at direction + angle."""
    from shapely.geometry import LineString

    p = step.params
    if step.family != "fence_push" or step.pusher_path is None or length is None:
        return None
    end = np.asarray(step.pusher_path.coords[-1][:2])
    th = float(p.get("direction", 0.0)) + float(p.get("angle", math.pi / 2))
    t = np.array([math.cos(th), math.sin(th)]) * 0.5 * float(length)
    return LineString([end - t, end + t])


def _conveyor(step) -> bool:
    return step not in (None, "best") and step.family == "fence_push" and step.params.get("side") is not None


def _conveyor_families(plan) -> bool:
    """A plan of conveyor fences (also when it has no step yet): fence_push without table directions."""
    fams = getattr(plan.query, "families", ()) or ()
    return any(f.name == "fence_push" and "directions" not in dict(f.params) for f in fams)


def _extent(geoms, pad: float = 0.15):
    import shapely

    gs = [g for g in geoms if g is not None and not g.is_empty]
    x0, y0, x1, y1 = shapely.union_all(gs).bounds
    w, h = x1 - x0, y1 - y0
    s = max(w, h, 1e-9)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    half = 0.5 * s * (1 + 2 * pad)
    hw, hh = max(half, 0.5 * w * (1 + 2 * pad)), max(half * 0.75, 0.5 * h * (1 + 2 * pad))
    return cx - hw, cy - hh, cx + hw, cy + hh


def _circle_arc(s: float, m: float, r: float, n: int) -> np.ndarray:
    """``n`` points of the arc of radius ``r`` from angle ``s`` over ``m`` (radians, counter-clockwise from +x)."""
    t = np.linspace(s, s + m, n)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def _ring(fig, spec, belief, goal):
    """The orientation belief as arcs on a circle (0° to the right, counter-clockwise), in the grid cell ``spec``.

    Drawn on the figure itself, without axes (no axis, spine or tick artists to build): a circle of radius 1
    in a frame centred on the cell, scaled so that a square of half-width 1.2 fills the cell's shorter side,
    the angle labels beside it; one line collection a colour. Call it once the subplot parameters are final.
    """
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D
    from matplotlib.transforms import Affine2D

    box = spec.get_position(fig)
    w, h = fig.get_size_inches()
    scale = 0.5 * min(box.width * w, box.height * h) / 1.2          # inches per ring unit
    frame = Affine2D().scale(scale).translate((box.x0 + 0.5 * box.width) * w, (box.y0 + 0.5 * box.height) * h)
    frame = frame + fig.dpi_scale_trans
    for deg, (x, y), ha, va in ((0, (1.3, 0), "left", "center"), (90, (0, 1.3), "center", "bottom"),
                                (180, (-1.3, 0), "right", "center"), (270, (0, -1.3), "center", "top")):
        fig.text(x, y, f"{deg}°", fontsize=6, ha=ha, va=va, transform=frame)
    fig.add_artist(Line2D(*_circle_arc(0.0, 2 * math.pi, 1.0, 361).T, color="0.8", lw=3, transform=frame))
    lines = []
    if goal is not None and goal.orientations is not None:
        g = goal.orientations.modulo(2 * math.pi / belief.symmetry) if belief.symmetry > 1 else goal.orientations
        arcs = [_circle_arc(s, max(m, 0.02), 1.12, 30) for s, m in g.arcs]
        lines.append(LineCollection(arcs, colors=_GOAL, linewidths=3, capstyle="butt"))
    ticks = [np.array([[0.75 * math.cos(s), 0.75 * math.sin(s)], [1.1 * math.cos(s), 1.1 * math.sin(s)]])
             for s, m in belief.orientations.arcs if m < 1e-9]
    arcs = [_circle_arc(s, m, 1.0, max(3, int(90 * m / math.pi))) for s, m in belief.orientations.arcs if m >= 1e-9]
    if ticks:
        lines.append(LineCollection(ticks, colors=_ORIENT, linewidths=2))
    if arcs:
        lines.append(LineCollection(arcs, colors=_ORIENT, linewidths=4, capstyle="butt"))
    for lc in lines:
        lc.set_transform(frame)
        fig.add_artist(lc)


def _title(k: int, step, belief, n_objects: int, obj: int, units: str, fence_no: int | None) -> str:
    if step is None:
        head = "start"
    elif step == "best":
        head = "best belief reached (no plan)"
    else:
        p = step.params
        if step.family == "fence_push" and p.get("side") is not None and p.get("gamma") is not None:
            head = f"{k}. fence {fence_no}: {p['side']}, {fmt_deg(p['gamma'])} to the belt"
        elif step.family == "fence_push":
            head = f"{k}. fence {fence_no}: towards {fmt_deg(p.get('direction', 0.0))}"
        else:
            head = f"{k}. {step.family.replace('_', ' ')}"
    if n_objects > 1:
        head += f" (object {obj})"
    if belief.is_disk:
        area = belief.positions.area
        sub = f"centre region area {fmt_num(area)}" if area > 0 else "centre on a point or line"
    else:
        sub = "orientation " + format_orientations(belief.orientations, belief.symmetry)
    return head + "\n" + textwrap.shorten(sub, 60, placeholder=" ...")


def _stages(plan):
    stages = [(None, b, i) for i, b in enumerate(plan.initial)]
    stages += [(s, s.belief, s.object) for s in plan.steps]
    if not plan.success:
        stages += [("best", b, i) for i, b in enumerate(plan.final)]
    if len(stages) > _MAX_PANELS:
        stages = stages[:_MAX_PANELS // 2] + stages[-(_MAX_PANELS // 2):]
    return stages


def _fence_lengths(plan, step_checks):
    if step_checks is not None:
        return [getattr(c, "fence_length", None) for c in step_checks]
    if not any(s.family == "fence_push" and s.params.get("fence_length") is None for s in plan.steps):
        return [s.params.get("fence_length") for s in plan.steps]
    try:
        from ..plan_check import check_plan

        _, checks = check_plan(plan.to_dict(), None)
        return [c.fence_length for c in checks]
    except Exception:  # noqa: BLE001 - a picture without the fence length is still a picture
        return [None] * len(plan.steps)


def _scene(ax, plan, step, belief, before, fence, obj, current):
    ws = plan.workspace
    R = belief.radius
    # zoom to the part: its possible places with a margin, the fence if it is of the part's size
    # (a longer fence is clipped; its length is in the summary), a pusher's stroke likewise
    geoms = [belief.occupancy().buffer(1.5 * R)]
    if fence is not None and fence.length <= 8 * R:
        geoms.append(fence)
    if step not in (None, "best") and step.family != "fence_push" and step.pusher_path is not None:
        if step.pusher_path.length <= 20 * R:
            geoms.append(step.pusher_path)
        if before is not None and before.occupancy().distance(belief.occupancy()) <= 10 * R:
            geoms.append(before.occupancy())
    if plan.goal.positions is not None and step in (None, "best"):
        geoms.append(plan.goal.positions)
    x0, y0, x1, y1 = _extent(geoms)
    conveyor = _conveyor(step) or (step in (None, "best") and any(_conveyor(s) for s in plan.steps)) or (
        step in (None, "best") and _conveyor_families(plan))
    if conveyor:
        ax.axhspan(y0 - 1e9, y1 + 1e9, color="0.93", zorder=0)
        for yy in np.linspace(y0, y1, 4)[1:-1]:
            _head(ax, (x0 + 0.7 * (x1 - x0), yy), (x0 + 0.9 * (x1 - x0), yy), "0.7", 1.0, 0)
    if ws.belt is not None:
        _draw_geom(ax, ws.belt, facecolor="0.93", edgecolor="0.75", lw=0.6, zorder=0)
    if ws.bounds is not None:
        bx0, by0, bx1, by1 = ws.bounds
        ax.plot([bx0, bx1, bx1, bx0, bx0], [by0, by0, by1, by1, by0], color="0.3", lw=1.0, zorder=1)
    for o in ws.obstacles:
        _draw_geom(ax, o, facecolor="0.55", edgecolor="0.3", zorder=1)
    if plan.goal.positions is not None:
        _draw_geom(ax, plan.goal.positions, facecolor=_GOAL, edgecolor=_GOAL, alpha=0.2, zorder=1)
    for j, b in enumerate(current):
        if j != obj:
            _draw_geom(ax, b.occupancy(), facecolor="0.85", edgecolor="0.6", alpha=0.6, lw=0.5, zorder=1)
    if step not in (None, "best"):
        view = max(x1 - x0, y1 - y0)
        if step.transit is not None:
            _arrow(ax, step.transit, _TRANSIT, ls="--", lw=1.0, scale=view)
        if not _conveyor(step):
            _arrow(ax, step.pusher_path, _PATH, scale=view)
        if fence is not None:
            _draw_geom(ax, fence, edgecolor=_FENCE, lw=3.0, zorder=6)
    _draw_belief(ax, belief)
    ax.set_aspect("equal")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    from matplotlib.ticker import FixedLocator, MaxNLocator

    # six ticks an axis at most, and only those in view (the limits are final: the box adjusts to the
    # aspect): legible labels, and a tick is costly to lay out (each is two lines and two texts)
    for axis, lo, hi in ((ax.xaxis, x0, x1), (ax.yaxis, y0, y1)):
        t = MaxNLocator(nbins=5, steps=[1, 2, 2.5, 5, 10]).tick_values(lo, hi)
        axis.set_major_locator(FixedLocator(t[(t >= lo) & (t <= hi)]))
    ax.tick_params(labelsize=6)
    u = plan.units if plan.units and plan.units != "unit" else "units"
    ax.set_xlabel(f"x ({u})", fontsize=6, labelpad=1)
    ax.set_ylabel(f"y ({u})", fontsize=6, labelpad=1)
    return conveyor


def _legend(fig, plan, conveyor: bool, polygonal: bool, ncol: int = 4) -> int:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    part = "the part, at its possible orientations" if polygonal else "the part"
    h = [Patch(facecolor=_PART, edgecolor=_PART, alpha=0.35, label=part),
         Line2D([], [], color=_CM, lw=2.5, alpha=0.6, label="possible centres of mass")]
    if any(s.family == "fence_push" for s in plan.steps):
        h.append(Line2D([], [], color=_FENCE, lw=3, label="fence (front edge, at the end of its push)"))
    if any(s.family != "fence_push" or s.params.get("side") is None for s in plan.steps):
        h.append(Line2D([], [], color=_PATH, lw=1.4, label="pusher path"))
    if any(s.transit is not None for s in plan.steps):
        h.append(Line2D([], [], color=_TRANSIT, lw=1.0, ls="--", label="transit"))
    if conveyor:
        h.append(Patch(facecolor="0.93", edgecolor="0.7", label="belt (moves →)"))
    if plan.goal.positions is not None:
        h.append(Patch(facecolor=_GOAL, alpha=0.3, label="goal region"))
    if plan.workspace.obstacles:
        h.append(Patch(facecolor="0.55", label="obstacle (where in view)"))
    if polygonal:
        h.append(Line2D([], [], color=_ORIENT, lw=3, label="possible orientations (ring)"))
        if plan.goal.orientations is not None:
            h.append(Line2D([], [], color=_GOAL, lw=3, label="goal orientations (ring)"))
    fig.legend(handles=h, loc="lower center", ncol=min(ncol, len(h)), fontsize=7, frameon=False)
    return int(math.ceil(len(h) / min(ncol, len(h))))


def plot_plan(plan, path, step_checks=None) -> Path:
    """Draw ``plan`` (a :class:`planner.result.Plan`) to ``path`` (PNG or SVG), atomically.

    Parameters
    ----------
    plan : planner.result.Plan
    path : str or Path
        Output file; the suffix picks the format (``.png`` or ``.svg``).
    step_checks : list of planner.plan_check.StepCheck, optional
        The recomputed steps (for each fence's length); recomputed here when not given.

    Returns
    -------
    Path
        The file written.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from planner import load_scenario, plan
    >>> result = plan(load_scenario("scenarios/fence_orient_rectangle.toml"))
    >>> out = plot_plan(result, pathlib.Path(tempfile.mkdtemp()) / "plan.png")
    >>> out.suffix, out.stat().st_size > 0
    ('.png', True)
    """
    from matplotlib.figure import Figure

    from planner.io import figure_format, save_figure

    path = Path(path)
    figure_format(path)
    stages = _stages(plan)
    polygonal = not plan.initial[0].is_disk
    lengths = _fence_lengths(plan, step_checks)
    n = len(stages)
    ncols = n if n <= _NCOLS + 1 else _NCOLS
    nrows = int(math.ceil(n / ncols))
    rows = [3.0, 1.0] * nrows if polygonal else [3.0] * nrows
    width = max(3.3 * ncols, 7.5)
    legend_cols = 4 if width >= 12 else 2
    height = sum(rows) * 0.95 + 1.6
    fig = Figure(figsize=(width, height))            # no pyplot: no backend, no global figure state
    gs = fig.add_gridspec(len(rows), ncols, height_ratios=rows, hspace=0.55, wspace=0.3)
    current = list(plan.initial)
    before = {i: b for i, b in enumerate(plan.initial)}
    conveyor_any = False
    fence_no = 0
    rings = []
    for k, (step, belief, obj) in enumerate(stages):
        r, c = divmod(k, ncols)
        ax = fig.add_subplot(gs[(2 * r) if polygonal else r, c])
        fence = None
        if step not in (None, "best"):
            idx = plan.steps.index(step)
            if step.family == "fence_push":
                fence_no = sum(1 for s in plan.steps[:idx + 1] if s.family == "fence_push")
            fence = _fence_segment(step, lengths[idx] if idx < len(lengths) else None)
            current[obj] = belief
        conveyor_any |= _scene(ax, plan, step, belief, before.get(obj), fence, obj, current)
        number = k - len(plan.initial) + 1
        # y given: the title is placed above the box without measuring every tick label for overlaps
        ax.set_title(_title(number, step, belief, len(plan.initial), obj, plan.units, fence_no), fontsize=7.5, y=1.0)
        if polygonal:
            rings.append((gs[2 * r + 1, c], belief))
        if step not in (None, "best"):
            before[obj] = belief
    status = "plan" if plan.success else "NO PLAN"
    title = f"{plan.name or 'plan'} — {status}: {headline(plan)}"
    wrapped = textwrap.wrap(title, int(12 * width))
    fig.suptitle("\n".join(wrapped), fontsize=9)
    legend_rows = _legend(fig, plan, conveyor_any, polygonal, legend_cols)
    title_lines = len(wrapped)
    fig.subplots_adjust(left=0.06, right=0.98, top=1 - (0.35 + 0.2 * title_lines) / height,
                        bottom=(0.35 + 0.17 * legend_rows) / height + 0.03)
    for spec, belief in rings:               # the cells' places are final now
        _ring(fig, spec, belief, plan.goal)
    return save_figure(fig, path, dpi=110)
